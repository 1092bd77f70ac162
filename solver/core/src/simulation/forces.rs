//! The force evaluation of a step: the cell grid, the per-particle pressures, the loop
//! configuration the equations read, and the fluid and boundary interaction loops
//! ([`crate::equations::interaction`]) with their outputs.

use super::*;

impl<D: Dim> Simulation<D> {
    /// Sort both sets by cell and build the cell starts.
    pub(super) fn build_grid(&mut self) -> Result<()> {
        let t0 = Instant::now();
        let Some((lo, hi)) = self.fluid.bounds() else { return Err(self.fail(FailureKind::NoFluid)) };
        let mut grid = CellGrid::plan(D::D, self.consts.support as f64, lo, hi, &self.setup.periodicity)?;
        let (order, cells, start, _) = grid.sort_set(&self.fluid.pos, D::D);
        self.fluid.permute(&order);
        self.dfsph.permute(&order);
        grid.fluid_cell = cells;
        grid.fluid_start = start;
        let (order, cells, start, inside) = grid.sort_set(&self.bound.pos, D::D);
        self.bound.permute(&order);
        grid.bound_cell = cells;
        grid.bound_start = start;
        grid.bound_active = inside;
        self.grid = grid;
        self.xyz_f.fill(&self.fluid.pos);
        self.xyz_b.fill(&self.bound.pos);
        self.times.neighbours += t0.elapsed().as_secs_f64();
        Ok(())
    }

    pub(super) fn loop_config(&self) -> LoopConfig<D::V> {
        let c = &self.consts;
        let p = &self.setup.physics;
        let g = p.gravity;
        let (viscosity, sps) = match p.viscosity {
            Viscosity::Artificial { alpha } => (LoopViscosity::Artificial((alpha as Real) * c.c0 * c.h), false),
            Viscosity::Laminar { nu, sps, .. } => (LoopViscosity::Laminar(4.0 * nu as Real * c.mass), sps),
        };
        let no_slip = matches!(p.viscosity, Viscosity::Laminar { no_slip: true, .. });
        let delta = match p.density_diffusion {
            DensityDiffusion::None => LoopDelta::None,
            DensityDiffusion::Molteni2009 { delta } => LoopDelta::Molteni(2.0 * delta as Real * c.h * c.c0 * c.mass),
            DensityDiffusion::Fourtakas2019 { delta } => {
                LoopDelta::Fourtakas(2.0 * delta as Real * c.h * c.c0 * c.mass)
            }
        };
        let mode = p.shifting.mode;
        let zone_gradient = self.setup.open_boundaries.iter().any(|z| z.gradient_outlet());
        LoopConfig {
            mass: c.mass,
            eta2: c.eta2,
            h: c.h,
            rho0: c.rho0,
            rho0_over_b: c.rho0 / c.b,
            inv_gamma: 1.0 / c.gamma,
            gravity: D::narrow(D::P::from3(g)),
            viscosity,
            sps,
            delta,
            shifting: mode != ShiftingMode::None || zone_gradient,
            shift_fixed: mode == ShiftingMode::Full,
            shift_moving: matches!(mode, ShiftingMode::Full | ShiftingMode::IgnoreFixed),
            track_nearest: self.setup.checks.penetration_fraction > 0.0,
            no_slip,
            hydro_taylor: {
                let gm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt() as Real;
                c.rho0 / c.b * gm * c.support < 0.02
            },
            zone_gradient,
            tensile: p.tensile_correction,
            inv_w_dp: {
                let dp = c.dp;
                1.0 / match self.setup.numerics.kernel {
                    KernelKind::CubicSpline => CubicSpline::new(c.h, D::D).w(dp),
                    KernelKind::WendlandC2 => WendlandC2::new(c.h, D::D).w(dp),
                }
            },
            sheets: !self.bound.sheet.is_empty(),
        }
    }

    /// Set moving boundary velocities from their bodies, compute pressures, run both loops.
    pub(super) fn interact(&mut self) -> Result<()> {
        D::interact_sim(self)
    }

    pub(super) fn run_loops<K: Kernel>(&mut self, cfg: &LoopConfig<D::V>, k: &K, body_moving: &[bool], body_zone: &[bool]) {
        if cfg.no_slip {
            self.ghost_vel.resize(self.grid.bound_active, D::V::ZERO);
            interaction::ghost_velocities::<D, K>(k, &self.grid, &self.fluid, &self.bound, &mut self.ghost_vel);
        }
        let views = views!(self, body_moving, body_zone);
        if self.force_gather {
            interaction::fluid_loop_gather::<D, K>(cfg, k, views, &mut self.fluid_out);
        } else {
            interaction::fluid_loop::<D, K>(cfg, k, views, &mut self.fluid_out);
        }
        let tb = Instant::now();
        interaction::bound_loop::<D, K>(cfg, k, views, &mut self.bound_out);
        self.times.boundary_loop += tb.elapsed().as_secs_f64();
    }
}
