//! The variable time step: CFL on the sound speed and the flow, the force limit and the
//! viscous-diffusion limit.

use super::*;

impl<D: Dim> Simulation<D> {
    /// The step size from the last interaction.
    pub(super) fn choose_dt(&self) -> Result<f64> {
        let dt = match self.setup.numerics.time_step {
            TimeStep::Fixed { dt } => dt,
            TimeStep::Variable { cfl } => {
                let h = self.consts.h;
                let (fmax, vmax) = self
                    .fluid_out
                    .par_iter()
                    .map(|o| (o.ace.length_squared(), o.visc))
                    .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
                let vmax_b = self.bound_out.par_iter().map(|o| o.visc).reduce(|| 0.0, Real::max);
                let fmax = (fmax as f64).sqrt();
                let dt_f = if fmax > 0.0 { (h as f64 / fmax).sqrt() } else { f64::INFINITY };
                let dt_cv = h as f64 / (self.consts.c0 as f64 + vmax.max(vmax_b) as f64);
                // Viscous diffusion limit (Morris, Fox & Zhu 1997, eq. 42): dt <= 0.125 h^2 / nu.
                // The acoustic and force limits above ignore it; it governs at low Reynolds number.
                let dt_nu = match self.setup.physics.viscosity {
                    Viscosity::Laminar { nu, .. } if nu > 0.0 => 0.125 * (h as f64).powi(2) / nu,
                    _ => f64::INFINITY,
                };
                (cfl * dt_f.min(dt_cv)).min(dt_nu)
            }
        };
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN step must fail too
        if !(dt >= self.setup.numerics.dt_min) {
            return Err(self.fail(FailureKind::TimeStepCollapsed { dt, min: self.setup.numerics.dt_min }));
        }
        Ok(dt)
    }
}
