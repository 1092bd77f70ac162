//! Time integrators: Verlet (Euler every N steps) and symplectic (predictor-corrector), the
//! boundary particles' density (dynamic boundary condition, never below rho0) and the end of
//! a step (periodic wrap, SPS stresses, time and step count). A new scheme is a new `step_*` here and an
//! [`crate::params::Integrator`] variant.

use super::*;

impl<D: Dim> Simulation<D> {
    pub(super) fn step_verlet(&mut self, euler_every: u32) -> Result<()> {
        self.interact()?;
        let t0 = Instant::now();
        let dt = self.choose_dt()?;
        self.accumulate_loads();
        let euler = euler_every > 0 && (self.run.step + 1) % euler_every as u64 == 0;
        let dtr = dt as Real;
        let half_dt2 = 0.5 * dt * dt;
        let shifts = self.shifts(dt);
        let (drho_f, drho_b) = self.shift_densities(&shifts);
        let out = &self.fluid_out;
        let f = &mut self.fluid;
        f.pos64
            .par_iter_mut()
            .zip(f.vel.par_iter_mut())
            .zip(f.vel_prev.par_iter_mut())
            .zip(f.rho.par_iter_mut())
            .zip(f.rho_prev.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((((p, v), vp), r), rp))| {
                let o = &out[i];
                let mut dpos = D::widen(*v) * dt + D::widen(o.ace) * half_dt2;
                if let Some(s) = shifts.get(i) {
                    dpos += D::widen(*s);
                }
                *p += dpos;
                let (vn, rn) = if euler {
                    (*v + o.ace * dtr, *r + o.ar * dtr)
                } else {
                    (*vp + o.ace * (2.0 * dtr), *rp + o.ar * (2.0 * dtr))
                };
                // The shift moved the particle now: both densities of the leapfrog follow it.
                let ds = drho_f.get(i).copied().unwrap_or(0.0);
                *vp = *v;
                *v = vn;
                *rp = *r + ds;
                *r = rn + ds;
            });
        self.integrate_boundary_density(|r, rp, ar| {
            let rn = if euler { r + ar * dtr } else { rp + ar * 2.0 * dtr };
            (rn, r)
        });
        self.add_boundary_density(&drho_b, true);
        self.move_bodies(dt);
        self.finish_step(dt);
        self.times.integration += t0.elapsed().as_secs_f64();
        Ok(())
    }

    pub(super) fn step_symplectic(&mut self) -> Result<()> {
        // Predictor: half step with the forces at n.
        self.interact()?;
        let t0 = Instant::now();
        let dt = self.choose_dt()?;
        self.accumulate_loads();
        let half = 0.5 * dt;
        let halfr = half as Real;
        let out = &self.fluid_out;
        let f = &mut self.fluid;
        let start_pos: Vec<D::P> = f.pos64.clone();
        f.pos64
            .par_iter_mut()
            .zip(f.vel.par_iter_mut())
            .zip(f.vel_prev.par_iter_mut())
            .zip(f.rho.par_iter_mut())
            .zip(f.rho_prev.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((((p, v), vp), r), rp))| {
                let o = &out[i];
                *vp = *v;
                *rp = *r;
                *p += D::widen(*v) * half;
                *v += o.ace * halfr;
                *r += o.ar * halfr;
            });
        self.integrate_boundary_density(|r, _rp, ar| (r + ar * halfr, r));
        self.move_bodies(half);
        self.fluid.sync_positions();
        self.bound.sync_positions();
        self.times.integration += t0.elapsed().as_secs_f64();
        // The predictor moved particles: the interaction re-sorts them, so carry the start
        // positions along by original id.
        let mut start_by_id = vec![D::P::ZERO; self.run.next_id as usize];
        for (i, id) in self.fluid.id.iter().enumerate() {
            start_by_id[*id as usize] = start_pos[i];
        }
        // Corrector with the forces at n + 1/2.
        self.interact()?;
        let t1 = Instant::now();
        let shifts = self.shifts(dt);
        let (drho_f, drho_b) = self.shift_densities(&shifts);
        let dtr = dt as Real;
        let out = &self.fluid_out;
        let f = &mut self.fluid;
        let ids = &f.id;
        f.pos64
            .par_iter_mut()
            .zip(f.vel.par_iter_mut())
            .zip(f.vel_prev.par_iter())
            .zip(f.rho.par_iter_mut())
            .zip(f.rho_prev.par_iter())
            .enumerate()
            .for_each(|(i, ((((p, v), vp), r), rp))| {
                let o = &out[i];
                let v_new = *vp + o.ace * dtr;
                let eps = -(o.ar / *r) * dtr;
                let r_new = *rp * (2.0 - eps) / (2.0 + eps);
                let mut pn = start_by_id[ids[i] as usize] + D::widen(v_new + *vp) * half;
                if let Some(s) = shifts.get(i) {
                    pn += D::widen(*s);
                }
                *p = pn;
                *v = v_new;
                *r = r_new + drho_f.get(i).copied().unwrap_or(0.0);
            });
        // Boundary density corrector from the start-of-step value.
        self.integrate_boundary_density(|r, rp, ar| {
            let eps = -(ar / r) * dtr;
            (rp * (2.0 - eps) / (2.0 + eps), rp)
        });
        self.add_boundary_density(&drho_b, false);
        self.move_bodies(half);
        self.finish_step(dt);
        self.times.integration += t1.elapsed().as_secs_f64();
        Ok(())
    }

    /// Update boundary densities of the active boundary particles with `f(rho, rho_prev, ar)
    /// -> (rho_new, rho_prev_new)`, never below rho0 (Crespo et al. 2007).
    pub(super) fn integrate_boundary_density(&mut self, f: impl Fn(Real, Real, Real) -> (Real, Real) + Sync) {
        let rho0 = self.consts.rho0;
        let na = self.grid.bound_active.min(self.bound_out.len());
        let out = &self.bound_out;
        let b = &mut self.bound;
        b.rho[..na].par_iter_mut().zip(b.rho_prev[..na].par_iter_mut()).enumerate().for_each(|(i, (r, rp))| {
            let (rn, rpn) = f(*r, *rp, out[i].ar);
            *r = rn.max(rho0);
            *rp = rpn.max(rho0);
        });
    }

    /// Add `d` to the densities of the first `d.len()` boundary particles (and to their
    /// previous densities with `prev`), never below rho0, as `integrate_boundary_density`.
    pub(super) fn add_boundary_density(&mut self, d: &[Real], prev: bool) {
        let rho0 = self.consts.rho0;
        let b = &mut self.bound;
        b.rho.par_iter_mut().zip(b.rho_prev.par_iter_mut()).zip(d.par_iter()).for_each(|((r, rp), d)| {
            *r = (*r + *d).max(rho0);
            if prev {
                *rp = (*rp + *d).max(rho0);
            }
        });
    }

    /// Wrap periodic axes, refresh f32 positions, update SPS stresses, advance time and step count.
    pub(super) fn finish_step(&mut self, dt: f64) {
        let per = self.setup.periodicity;
        for set in [&mut self.fluid, &mut self.bound] {
            for k in 0..D::D {
                if let Some((lo, hi)) = per.axes[k] {
                    let l = hi - lo;
                    for p in set.pos64.iter_mut() {
                        let x = p.get(k);
                        if x < lo || x >= hi {
                            let w = x - l * ((x - lo) / l).floor();
                            p.set(k, if w >= hi { lo } else { w });
                        }
                    }
                }
            }
            set.sync_positions();
        }
        if let Viscosity::Laminar { sps: true, smagorinsky, blin, .. } = self.setup.physics.viscosity {
            let dp = self.consts.dp;
            let smag = (smagorinsky as Real * dp).powi(2);
            let bl = blin as Real * dp * dp;
            let out = &self.fluid_out;
            // Only the fluid that was interacted keeps its order: out[i] matches fluid[i].
            self.fluid.tau.par_iter_mut().enumerate().for_each(|(i, t)| {
                *t = crate::equations::sps_dalrymple2006::tau_over_rho(&out[i].strain, smag, bl);
            });
        }
        self.run.time += dt;
        self.run.dt = dt;
        self.run.step += 1;
    }
}
