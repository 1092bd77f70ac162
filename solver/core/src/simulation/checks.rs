//! Failure checks after each step: particles leaving the domain (removed and counted, up to
//! the lost-particle limit) and the state checks (NaN, density and velocity bounds,
//! penetration).

use super::*;

impl<D: Dim> Simulation<D> {
    /// Remove fluid particles that left the domain (periodic axes excepted).
    pub(super) fn remove_escaped(&mut self, events: &mut Vec<Event>) -> Result<()> {
        let (lo, hi) = self.setup.domain;
        let per = self.setup.periodicity;
        let inside = |p: &D::P| {
            (0..D::D).all(|k| per.axes[k].is_some() || (p.get(k) >= lo[k] && p.get(k) <= hi[k]))
        };
        let first_out = self.fluid.pos64.par_iter().position_first(|p| !inside(p));
        let Some(first) = first_out else { return Ok(()) };
        let keep: Vec<u32> = (0..self.fluid.len() as u32).filter(|&i| inside(&self.fluid.pos64[i as usize])).collect();
        let count = self.fluid.len() - keep.len();
        let first_particle = self.fluid.id[first];
        self.retain_fluid(&keep);
        self.run.lost += count;
        events.push(Event::ParticlesLost { time: self.run.time, step: self.run.step, count, first_particle });
        let allowed = (self.setup.checks.max_lost_fraction * self.run.initial_fluid as f64).floor() as usize;
        if self.run.lost > allowed {
            return Err(self.fail(FailureKind::TooManyParticlesLost { lost: self.run.lost, allowed }));
        }
        if self.fluid.is_empty() {
            return Err(self.fail(FailureKind::NoFluid));
        }
        Ok(())
    }

    /// NaN/inf, density band and penetration checks on the fluid.
    pub(super) fn check_state(&self) -> Result<()> {
        let f = &self.fluid;
        let bad = (0..f.len()).into_par_iter().find_first(|&i| {
            !f.rho[i].is_finite() || f.pos[i].to3().iter().chain(f.vel[i].to3().iter()).any(|x| !x.is_finite())
        });
        if let Some(i) = bad {
            let quantity = if !f.rho[i].is_finite() {
                "density"
            } else if f.pos[i].to3().iter().any(|x| !x.is_finite()) {
                "position"
            } else {
                "velocity"
            };
            return Err(self.fail(FailureKind::NonFinite { particle: f.id[i], quantity: quantity.into() }));
        }
        let rho0 = self.consts.rho0 as f64;
        let [lo, hi] = self.setup.checks.density_band;
        // Under DFSPH the density is a kernel sum: a splash or a free surface lacks
        // neighbours and reads low by geometry, not by tension, so only the upper bound (the
        // solver's failure to hold rho0) applies.
        let min = if self.is_incompressible() { f64::NEG_INFINITY } else { lo * rho0 };
        let max = hi * rho0;
        if let Some(i) = f.rho.par_iter().position_first(|&r| (r as f64) < min || (r as f64) > max) {
            return Err(self.fail(FailureKind::DensityOutOfBand { particle: f.id[i], density: f.rho[i] as f64, min, max }));
        }
        let frac = self.setup.checks.penetration_fraction;
        if frac > 0.0 {
            let thr = (frac * self.consts.dp as f64) as Real;
            let thr2 = thr * thr;
            // Buffer particles of open boundaries are fluid-like: coming close to one is no penetration.
            let open = |o: &FluidOut<D>| {
                self.bound.body.get(o.nearest as usize).is_some_and(|&b| self.bodies[b as usize].open_boundary)
            };
            if let Some(i) = self.fluid_out.par_iter().position_first(|o| o.min_bd2 < thr2 && !open(o)) {
                let o = &self.fluid_out[i];
                let body = self
                    .bound
                    .body
                    .get(o.nearest as usize)
                    .and_then(|&b| self.bodies.get(b as usize))
                    .map(|b| b.name.clone())
                    .unwrap_or_default();
                return Err(self.fail(FailureKind::BodyPenetrated {
                    particle: f.id.get(i).copied().unwrap_or(0),
                    body,
                    distance: (o.min_bd2 as f64).sqrt(),
                    threshold: thr as f64,
                }));
            }
        }
        Ok(())
    }
}
