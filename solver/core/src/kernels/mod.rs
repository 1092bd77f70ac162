//! Smoothing kernels. One trait, static dispatch: the interaction loops are generic over
//! [`Kernel`], so each choice is its own monomorphised loop.

mod cubic_spline;
mod wendland_c2;

pub use cubic_spline::CubicSpline;
pub use wendland_c2::WendlandC2;

use crate::math::Real;

/// A radially symmetric smoothing kernel with compact support `2h`.
pub trait Kernel: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Build for smoothing length `h` in `dim` (2 or 3) dimensions.
    fn new(h: Real, dim: usize) -> Self;
    /// Smoothing length h (m).
    fn h(&self) -> Real;
    /// Support radius (m): the kernel vanishes for r >= `support()`.
    #[inline(always)]
    fn support(&self) -> Real {
        2.0 * self.h()
    }
    /// Kernel value W(r) (1/m^D).
    fn w(&self, r: Real) -> Real;
    /// `(dW/dr) / r` (1/m^(D+2)), so that `grad_a W_ab = grad_factor(r) * r_ab`.
    /// Finite as r -> 0 for both kernels here.
    fn grad_factor(&self, r: Real) -> Real;
    /// Whether [`Kernel::grad_factor_branchless`] reads `inv_r` (the vectorised loop then
    /// folds `1/r` into the one division it makes per pair).
    const USES_INV_R: bool;
    /// The same value computed without branches (both polynomial pieces and a select), for the
    /// vectorised loops. Requires `r > 0`; `inv_r` must be `1/r` if [`Kernel::USES_INV_R`],
    /// and is ignored otherwise.
    fn grad_factor_branchless(&self, r: Real, inv_r: Real) -> Real;
    /// [`Kernel::w`] without branches (for the vectorised loops); `r >= 0`.
    fn w_branchless(&self, r: Real) -> Real;
}

/// Kernel selection as written in scene files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Cubic spline (Monaghan & Lattanzio 1985), the paper's kernel.
    CubicSpline,
    /// Wendland C2 (Wendland 1995), DualSPHysics's default.
    WendlandC2,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrate W over the plane/space on a fine lattice (midpoint rule).
    fn integrate<K: Kernel>(k: &K, dim: usize) -> (f64, f64) {
        let h = k.h() as f64;
        let n = 200i64;
        let step = 4.0 * h / n as f64;
        let mut sum = 0.0;
        let mut grad_x_moment = 0.0; // integral of x * dW/dx, should be -1
        let zr = if dim == 3 { -n / 2..n / 2 } else { 0..1 };
        for i in -n / 2..n / 2 {
            for j in -n / 2..n / 2 {
                for k3 in zr.clone() {
                    let x = (i as f64 + 0.5) * step;
                    let y = (j as f64 + 0.5) * step;
                    let z = if dim == 3 { (k3 as f64 + 0.5) * step } else { 0.0 };
                    let r = (x * x + y * y + z * z).sqrt();
                    let vol = step.powi(dim as i32);
                    sum += k.w(r as Real) as f64 * vol;
                    grad_x_moment += x * x * k.grad_factor(r as Real) as f64 * vol;
                }
            }
        }
        (sum, grad_x_moment)
    }

    fn check<K: Kernel>(dim: usize) {
        let k = K::new(0.1, dim);
        let (sum, gm) = integrate(&k, dim);
        assert!((sum - 1.0).abs() < 2e-3, "{k:?} {dim}D: integral of W = {sum}");
        // integral of x dW/dx = -integral of W = -1 (by parts).
        assert!((gm + 1.0).abs() < 5e-3, "{k:?} {dim}D: integral x dW/dx = {gm}");
        assert_eq!(k.w(0.2001), 0.0);
        assert_eq!(k.w_branchless(0.2001), 0.0);
        assert_eq!(k.w_branchless(0.0), k.w(0.0));
        assert_eq!(k.grad_factor(0.2001), 0.0);
        // Gradient factor equals a finite difference of W.
        for &r in &[0.03f32, 0.07, 0.1, 0.13, 0.17, 0.19] {
            let e = 2e-4f32;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e) / r;
            let an = k.grad_factor(r);
            assert!((k.grad_factor_branchless(r, 1.0 / r) - an).abs() <= 1e-5 * an.abs(), "branchless form differs at r={r}");
            assert!((k.w_branchless(r) - k.w(r)).abs() <= 1e-6 * k.w(0.0), "branchless W differs at r={r}");
            assert!((fd - an).abs() <= 3e-3 * an.abs().max(1.0), "{k:?} r={r}: fd {fd} an {an}");
            assert!(an < 0.0, "kernel must decrease");
        }
    }

    #[test]
    fn cubic_spline_normalised_and_gradient_consistent_2d_3d() {
        check::<CubicSpline>(2);
        check::<CubicSpline>(3);
    }

    #[test]
    fn wendland_normalised_and_gradient_consistent_2d_3d() {
        check::<WendlandC2>(2);
        check::<WendlandC2>(3);
    }
}
