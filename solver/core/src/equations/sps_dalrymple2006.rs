//! Sub-Particle-Scale turbulence, Dalrymple & Rogers (2006), Coastal Eng. 53:141.
//!
//! `tau_ij / rho = nu_t (2 S_ij - 2/3 S_kk delta_ij) - 2/3 C_I Delta^2 |S|^2 delta_ij`,
//! `nu_t = (C_s Delta)^2 |S|`, `|S| = sqrt(2 S_ij S_ij)`, Delta = dp; the momentum equation gains
//! `sum_b m_b (tau_a/rho_a^2 + tau_b/rho_b^2) . grad_a W_ab`. As in DualSPHysics, the stress used
//! in a step is computed from the strain rate of the previous step, which saves a pass.

use crate::math::{Real, SymTensor};

/// `tau/rho` from the strain-rate tensor `s` (components as in [`SymTensor::components`]).
pub(crate) fn tau_over_rho<T: SymTensor>(s: &T, smag_dp2: Real, blin_dp2: Real) -> T {
    let c = s.components();
    let (diag, off): (&[usize], &[usize]) = if T::N == 3 { (&[0, 2], &[1]) } else { (&[0, 3, 5], &[1, 2, 4]) };
    let mut ss = 0.0; // S_ij S_ij
    for &i in diag {
        ss += c[i] * c[i];
    }
    for &i in off {
        ss += 2.0 * c[i] * c[i];
    }
    let s_mag2 = 2.0 * ss; // |S|^2
    let nu_t = smag_dp2 * s_mag2.sqrt();
    let trace: Real = diag.iter().map(|&i| c[i]).sum();
    let iso = -(2.0 / 3.0) * nu_t * trace - (2.0 / 3.0) * blin_dp2 * s_mag2;
    let mut out = T::default();
    let o = out.components_mut();
    for (k, v) in o.iter_mut().enumerate() {
        *v = 2.0 * nu_t * c[k];
    }
    for &i in diag {
        o[i] += iso;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Sym2;

    #[test]
    fn pure_shear_gives_eddy_viscosity_stress() {
        // u = g y: S_xy = g/2, |S| = g; tau_xy/rho = 2 nu_t S_xy = nu_t g.
        let g = 10.0;
        let s = Sym2([0.0, g / 2.0, 0.0]);
        let smag = 0.12f32 * 0.12 * 0.01 * 0.01;
        let t = tau_over_rho(&s, smag, 0.0);
        let nu_t = smag * g;
        assert!((t.0[1] - nu_t * g).abs() < 1e-9);
        assert!(t.0[0].abs() < 1e-12 && t.0[2].abs() < 1e-12);
    }
}
