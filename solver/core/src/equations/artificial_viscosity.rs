//! Artificial viscosity, Monaghan (1992), Annu. Rev. Astron. Astrophys. 30:543.
//!
//! For approaching pairs (`v_ab . r_ab < 0`):
//! `Pi_ab = -alpha cbar_ab mu_ab / rhobar_ab`, `mu_ab = h v_ab.r_ab / (r_ab^2 + eta^2)`,
//! and `dv_a/dt -= sum_b m_b Pi_ab grad_a W_ab`. Returns the factor `m_b Pi_ab`.

use crate::math::Real;

/// `m_b Pi_ab` for one pair (zero for separating pairs).
#[inline(always)]
/// `inv_r2e = 1 / (r^2 + eta^2)`.
pub(crate) fn pi_ab(alpha_c0_h: Real, mass: Real, dvdr: Real, inv_r2e: Real, rho_a: Real, rho_b: Real) -> Real {
    if dvdr < 0.0 {
        // cbar = c0 (constant sound speed), so alpha cbar h is one constant.
        let mu = dvdr * inv_r2e;
        mass * (-alpha_c0_h * mu) / (0.5 * (rho_a + rho_b))
    } else {
        0.0
    }
}
