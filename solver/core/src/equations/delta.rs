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
/// `coef` is `2 delta h c0 m`; `drho` the (possibly hydrostatic-corrected) `rho_a - rho_b`;
/// `inv_r2e = 1/(r^2 + eta^2)`, `inv_rho_b = 1/rho_b`.
#[inline(always)]
pub(crate) fn term(coef: Real, drho: Real, rdotgrad: Real, inv_r2e: Real, inv_rho_b: Real) -> Real {
    coef * drho * rdotgrad * inv_r2e * inv_rho_b
}

/// The hydrostatic density difference `rho_a^H - rho_b^H = rho0 ((1 + x)^(1/gamma) - 1)` with
/// `x = rho0 g . r_ab / B`.
///
/// Within a kernel support `|x| <= rho0 |g| 2h / B`, about 2e-3 in a dam break, so the
/// third-order Taylor expansion used for `|x| < 0.02` is exact to f32 rounding
/// (truncation ~ x^4 / gamma < 2e-8) and saves a `powf` per pair (a fifth of the whole loop).
#[inline(always)]
pub(crate) fn hydrostatic_drho(rho0: Real, rho0_over_b: Real, inv_gamma: Real, g_dot_rab: Real) -> Real {
    let x = rho0_over_b * g_dot_rab;
    if x.abs() < 0.02 {
        let a = inv_gamma;
        let c2 = a * (a - 1.0) * 0.5;
        let c3 = c2 * (a - 2.0) * (1.0 / 3.0);
        return rho0 * x * (a + x * (c2 + x * c3));
    }
    if x <= -1.0 {
        return -rho0;
    }
    rho0 * ((1.0 + x).powf(inv_gamma) - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_branch_matches_powf() {
        for &x in &[-0.019f32, -1e-3, -1e-6, 0.0, 2e-4, 5e-3, 0.0199] {
            let g = x / 0.01; // rho0_over_b = 0.01
            let t = hydrostatic_drho(1000.0, 0.01, 1.0 / 7.0, g);
            let e = 1000.0 * ((1.0f64 + x as f64).powf(1.0 / 7.0) - 1.0);
            assert!((t as f64 - e).abs() <= 1e-6 * 1000.0, "x={x}: {t} vs {e}");
        }
    }
}
