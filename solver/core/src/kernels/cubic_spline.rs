//! Cubic spline kernel, Monaghan & Lattanzio (1985), A&A 149:135.
//!
//! With q = r/h: `W = aD (1 - 1.5 q^2 + 0.75 q^3)` for 0 <= q < 1,
//! `W = aD 0.25 (2 - q)^3` for 1 <= q < 2, 0 beyond;
//! aD = 10/(7 pi h^2) in 2D, 1/(pi h^3) in 3D.

use super::Kernel;
use crate::math::Real;

/// The cubic B-spline kernel with precomputed constants.
#[derive(Clone, Copy, Debug)]
pub struct CubicSpline {
    h: Real,
    inv_h: Real,
    a_d: Real,
}

impl Kernel for CubicSpline {
    fn new(h: Real, dim: usize) -> Self {
        let pi = std::f32::consts::PI;
        let a_d = if dim == 2 { 10.0 / (7.0 * pi * h * h) } else { 1.0 / (pi * h * h * h) };
        Self { h, inv_h: 1.0 / h, a_d }
    }

    #[inline(always)]
    fn h(&self) -> Real {
        self.h
    }

    #[inline(always)]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q < 1.0 {
            self.a_d * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.a_d * 0.25 * t * t * t
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn grad_factor(&self, r: Real) -> Real {
        // dW/dr = aD/h (-3 q + 2.25 q^2) for q < 1; -0.75 aD/h (2-q)^2 for 1 <= q < 2.
        // Divided by r = q h; the q < 1 branch divides analytically to stay finite at r = 0.
        let q = r * self.inv_h;
        let c = self.a_d * self.inv_h * self.inv_h;
        if q < 1.0 {
            c * (-3.0 + 2.25 * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -0.75 * c * t * t / q
        } else {
            0.0
        }
    }

    const USES_INV_R: bool = true;

    #[inline(always)]
    fn grad_factor_branchless(&self, r: Real, inv_r: Real) -> Real {
        let q = r * self.inv_h;
        let c = self.a_d * self.inv_h * self.inv_h;
        let t = (2.0 - q).max(0.0);
        let inner = c * (-3.0 + 2.25 * q);
        // 1/q = h/r, with 1/r from the caller (no division here).
        let outer = -0.75 * c * t * t * self.h * inv_r;
        if q < 1.0 {
            inner
        } else {
            outer
        }
    }

    #[inline(always)]
    fn w_branchless(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let t = (2.0 - q).max(0.0);
        let inner = 1.0 - 1.5 * q * q + 0.75 * q * q * q;
        let outer = 0.25 * t * t * t;
        self.a_d * if q < 1.0 { inner } else { outer }
    }
}
