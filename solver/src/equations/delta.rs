//! Density diffusion ("delta-SPH").
//!
//! Molteni & Colagrossi (2009), Comput. Phys. Commun. 180:861:
//! `D_a += delta h c0 * 2 sum_b (rho_a - rho_b) (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) * m_b / rho_b`
//! with `r_ab = r_a - r_b`. Since `r_ab . grad_a W_ab < 0`, a particle denser than its
//! neighbours loses density: the term is `delta h c0` times an SPH Laplacian of density.
//! (Written with `rho_b - rho_a`, as some texts do, it is only right with `r_ab = r_b - r_a`;
//! the test `density_bump_decays_under_delta` fails with the wrong sign.)
//!
//! Fourtakas, Dominguez, Vacondio & Rogers (2019), Comput. Fluids 190:346: the same with the
//! hydrostatic density difference removed,
//! `rho_a - rho_b  ->  (rho_a - rho_b) - rho0 ((1 + rho0 g.r_ab / B)^(1/gamma) - 1)`,
//! so that a fluid at hydrostatic rest is not diffused, which allows applying it next to walls.

use crate::math::Real;

/// The Molteni/Fourtakas contribution of one pair to `D_a`.
/// `coef` is `2 delta h c0 m`; `drho` the (possibly hydrostatic-corrected) `rho_a - rho_b`.
#[inline(always)]
pub(crate) fn term(coef: Real, drho: Real, rdotgrad: Real, r2: Real, eta2: Real, rho_b: Real) -> Real {
    coef * drho * rdotgrad / ((r2 + eta2) * rho_b)
}

/// The hydrostatic density difference `rho_a^H - rho_b^H` for `g . r_ab` (m^2/s^2).
#[inline(always)]
pub(crate) fn hydrostatic_drho(rho0: Real, rho0_over_b: Real, inv_gamma: Real, g_dot_rab: Real) -> Real {
    let x = 1.0 + rho0_over_b * g_dot_rab;
    if x <= 0.0 {
        return -rho0;
    }
    rho0 * (x.powf(inv_gamma) - 1.0)
}
