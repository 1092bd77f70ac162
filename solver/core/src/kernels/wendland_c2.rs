//! Wendland C2 kernel, Wendland (1995), Adv. Comput. Math. 4:389.
//!
//! With q = r/h: `W = aD (1 - q/2)^4 (2q + 1)` for 0 <= q < 2;
//! aD = 7/(4 pi h^2) in 2D, 21/(16 pi h^3) in 3D.
//! `dW/dr = -5 aD q (1 - q/2)^3 / h`, so `(dW/dr)/r = -5 aD (1 - q/2)^3 / h^2`.

use super::Kernel;
use crate::math::Real;

/// The Wendland C2 kernel with precomputed constants.
#[derive(Clone, Copy, Debug)]
pub struct WendlandC2 {
    h: Real,
    inv_h: Real,
    a_d: Real,
}

impl Kernel for WendlandC2 {
    fn new(h: Real, dim: usize) -> Self {
        let pi = std::f32::consts::PI;
        let a_d = if dim == 2 { 7.0 / (4.0 * pi * h * h) } else { 21.0 / (16.0 * pi * h * h * h) };
        Self { h, inv_h: 1.0 / h, a_d }
    }

    #[inline(always)]
    fn h(&self) -> Real {
        self.h
    }

    #[inline(always)]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            self.a_d * t2 * t2 * (2.0 * q + 1.0)
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn grad_factor(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            -5.0 * self.a_d * self.inv_h * self.inv_h * t * t * t
        } else {
            0.0
        }
    }

    const USES_INV_R: bool = false;

    #[inline(always)]
    fn grad_factor_branchless(&self, r: Real, _inv_r: Real) -> Real {
        let t = (1.0 - 0.5 * r * self.inv_h).max(0.0);
        -5.0 * self.a_d * self.inv_h * self.inv_h * t * t * t
    }

    #[inline(always)]
    fn w_branchless(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        self.a_d * t2 * t2 * (2.0 * q + 1.0)
    }
}
