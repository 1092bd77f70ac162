//! Laminar viscosity, Lo & Shao (2002), Appl. Ocean Res. 24:275 (Morris et al. 1997 form):
//! `dv_a/dt += sum_b m_b [4 nu0 (r_ab . grad_a W_ab) / ((rho_a + rho_b)(r_ab^2 + eta^2))] v_ab`.
//! Returns the scalar factor that multiplies `v_ab`.

use crate::math::Real;

/// `m_b 4 nu0 (r_ab . grad W) / ((rho_a + rho_b)(r^2 + eta^2))`; `inv_r2e = 1/(r^2 + eta^2)`.
#[inline(always)]
pub(crate) fn factor(mass_4nu: Real, rdotgrad: Real, inv_r2e: Real, rho_a: Real, rho_b: Real) -> Real {
    mass_4nu * rdotgrad * inv_r2e / (rho_a + rho_b)
}
