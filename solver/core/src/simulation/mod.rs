//! The simulation: particle state, bodies and the time loop.
//!
//! State (particles, bodies, time) is separate from the algorithm (`equations`, `neighbours`);
//! [`Simulation::step`] advances one time step and returns what happened.

use std::collections::HashMap;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bodies::{Body, BodyMotionKind};
use crate::equations::interaction::{self, BoundOut, Coords, FluidOut, LoopConfig, LoopDelta, LoopViscosity};
use crate::error::{Result, SolverError};
use crate::events::{Event, FailureKind};
use crate::kernels::{CubicSpline, Kernel, KernelKind, WendlandC2};
use crate::math::{cross3, rotate3, Dim, Real, VectorOps};
use crate::neighbours::{CellGrid, Periodicity};
use crate::params::{Checks, Constants, DensityDiffusion, Integrator, Numerics, Physics, ShiftingMode, TimeStep, Viscosity};
use crate::particles::ParticleSet;

/// Index of a body in [`Simulation::bodies`].
pub type BodyId = usize;

/// The loops' read-only views of a simulation's fields (a macro, so that the borrows are of
/// fields and the loops' outputs can be borrowed mutably beside them).
macro_rules! views {
    ($s:expr, $moving:expr, $zone:expr) => {
        interaction::Views {
            grid: &$s.grid,
            fluid: &$s.fluid,
            bound: &$s.bound,
            press_f: &$s.press_f,
            press_b: &$s.press_b,
            inv_rho_f: &$s.inv_rho_f,
            inv_rho_b: &$s.inv_rho_b,
            xyz_f: &$s.xyz_f,
            xyz_b: &$s.xyz_b,
            ghost_vel: &$s.ghost_vel,
            body_moving: $moving,
            body_zone: $zone,
        }
    };
}

/// Everything needed to build a [`Simulation`] apart from particles and bodies.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    /// Physical parameters.
    pub physics: Physics,
    /// Numerical parameters.
    pub numerics: Numerics,
    /// Failure detection.
    pub checks: Checks,
    /// Periodic axes.
    pub periodicity: Periodicity,
    /// Fluid particles outside this box (m) are removed and counted. Periodic axes ignore it.
    pub domain: ([f64; 3], [f64; 3]),
    /// Inlet and outlet zones (see `crate::open_boundary`).
    #[serde(default)]
    pub open_boundaries: Vec<crate::open_boundary::OpenBoundarySpec>,
}

/// Wall-clock seconds spent per phase (accumulated over all steps).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// Cell grid and reordering.
    pub neighbours: f64,
    /// Interaction loops (fluid and boundary).
    pub interactions: f64,
    /// Of which the boundary loop.
    pub boundary_loop: f64,
    /// Time step, integration, motion, loads and checks.
    pub integration: f64,
}

/// What one step did.
#[derive(Clone, Debug, Default)]
pub struct StepInfo {
    /// Time after the step (s).
    pub time: f64,
    /// The step taken (s).
    pub dt: f64,
    /// Step number after the step.
    pub step: u64,
    /// Events (particles lost, ...).
    pub events: Vec<Event>,
}

/// Persistent integrator state that must survive a checkpoint.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub(crate) struct Clock {
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    pub lost: usize,
    pub initial_fluid: usize,
    pub next_id: u32,
}

/// A WCSPH simulation in `D` dimensions.
#[derive(Clone, Debug)]
pub struct Simulation<D: Dim> {
    setup: Setup,
    consts: Constants,
    /// Fluid particles.
    pub(crate) fluid: ParticleSet<D>,
    /// Boundary particles of all bodies.
    pub(crate) bound: ParticleSet<D>,
    /// Bodies, indexed by [`BodyId`].
    pub(crate) bodies: Vec<Body>,
    pub(crate) clock: Clock,
    grid: CellGrid,
    pub(crate) fluid_out: Vec<FluidOut<D>>,
    /// Run the gather form of the fluid loop even where the symmetric one applies (tests).
    pub(crate) force_gather: bool,
    /// Open-boundary zone states, indexed like `Setup::open_boundaries`.
    pub(crate) open: Vec<crate::open_boundary::OpenBoundaryState>,
    bound_out: Vec<BoundOut<D>>,
    press_f: Vec<Real>,
    press_b: Vec<Real>,
    inv_rho_f: Vec<Real>,
    inv_rho_b: Vec<Real>,
    ghost_vel: Vec<D::V>,
    xyz_f: Coords,
    xyz_b: Coords,
    times: PhaseTimes,
}

impl<D: Dim> Simulation<D> {
    /// A new, empty simulation. Validates nothing beyond what the types guarantee: scenes are
    /// validated by `crate::scene`; programmatic callers get an error on absurd values.
    pub fn new(setup: Setup) -> Result<Self> {
        let n = &setup.numerics;
        if !(n.dp > 0.0 && n.dp.is_finite()) {
            return Err(SolverError::InvalidArgument(format!("dp = {} must be positive", n.dp)));
        }
        let consts = Constants::new(D::D, &setup.physics, n);
        if !(consts.c0 > 0.0 && consts.c0.is_finite()) {
            return Err(SolverError::InvalidArgument(format!("sound speed c0 = {} must be positive", consts.c0)));
        }
        Ok(Self {
            consts,
            setup,
            fluid: ParticleSet::default(),
            bound: ParticleSet::default(),
            bodies: Vec::new(),
            clock: Clock::default(),
            grid: CellGrid::default(),
            fluid_out: Vec::new(),
            force_gather: false,
            open: Vec::new(),
            bound_out: Vec::new(),
            press_f: Vec::new(),
            press_b: Vec::new(),
            inv_rho_f: Vec::new(),
            inv_rho_b: Vec::new(),
            ghost_vel: Vec::new(),
            xyz_f: Coords::default(),
            xyz_b: Coords::default(),
            times: PhaseTimes::default(),
        })
    }

    /// The setup this simulation was built from.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Derived constants (h, mass, c0, B, ...).
    pub fn constants(&self) -> &Constants {
        &self.consts
    }

    /// Add a body; its particles are added with [`Simulation::add_boundary`].
    pub fn add_body(&mut self, name: &str, kind: BodyMotionKind, center: [f64; 3], axis: [f64; 3]) -> Result<BodyId> {
        if self.bodies.len() >= u16::MAX as usize {
            return Err(SolverError::InvalidArgument("too many bodies".into()));
        }
        if self.bodies.iter().any(|b| b.name == name) {
            return Err(SolverError::InvalidArgument(format!("duplicate body name `{name}`")));
        }
        let axis = if D::D == 2 { [0.0, 0.0, 1.0] } else { axis };
        self.bodies.push(Body::new(name, kind, center, axis));
        Ok(self.bodies.len() - 1)
    }

    /// Add fluid particles at `positions` (m) with velocity `vel` and density rho0.
    pub fn add_fluid(&mut self, positions: &[[f64; 3]], vel: [f64; 3]) {
        let v = D::narrow(D::P::from3(vel));
        for p in positions {
            let id = self.clock.next_id;
            self.clock.next_id += 1;
            self.fluid.push(D::P::from3(*p), v, self.consts.rho0, id, 0);
        }
        self.clock.initial_fluid = self.fluid.len();
    }

    /// Add boundary particles of `body` at `positions` (m).
    pub fn add_boundary(&mut self, body: BodyId, positions: &[[f64; 3]]) -> Result<()> {
        let Some(b) = self.bodies.get_mut(body) else {
            return Err(SolverError::InvalidArgument(format!("no body {body}")));
        };
        b.particle_count += positions.len();
        for p in positions {
            let id = self.clock.next_id;
            self.clock.next_id += 1;
            self.bound.push(D::P::from3(*p), D::V::ZERO, self.consts.rho0, id, body as u16);
        }
        Ok(())
    }

    /// Give the fluid and the boundary particles the hydrostatic density of a still free
    /// surface at height `surface` along gravity (m), plus a uniform pressure `p0` (Pa), so that
    /// a column starts near equilibrium: `rho = rho0 (1 + (rho0 |g| depth + p0) / B)^(1/gamma)`.
    /// Without gravity only `p0` is applied.
    pub fn set_hydrostatic_density(&mut self, surface: f64, p0: f64) {
        self.set_hydrostatic_density_with(|_| surface, |_| surface, p0);
    }

    /// [`Simulation::set_hydrostatic_density`] with a surface per fluid particle (`fluid_surface`,
    /// one height per particle of [`Simulation::fluid`], m along -g; `-inf` for none): waters at
    /// rest at different levels, like a reservoir and the thin bed in front of its gate. Each
    /// boundary particle takes the surface of the nearest fluid particle within the kernel's
    /// support, so a wall starts at the pressure of the water beside it; one farther from
    /// every fluid particle takes `far_surface`.
    pub fn set_hydrostatic_density_by_particle(&mut self, fluid_surface: &[f64], far_surface: f64, p0: f64) -> Result<()> {
        if fluid_surface.len() != self.fluid.len() {
            return Err(SolverError::InvalidArgument(format!(
                "{} surface heights for {} fluid particles",
                fluid_surface.len(),
                self.fluid.len()
            )));
        }
        // Fluid particles bucketed in cubes of the support: the nearest within it lies in the
        // 3^D cubes around a boundary particle.
        let r = self.consts.support as f64;
        let cell = |a: [f64; 3]| [(a[0] / r).floor() as i64, (a[1] / r).floor() as i64, (a[2] / r).floor() as i64];
        let mut buckets: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for (i, p) in self.fluid.pos64.iter().enumerate() {
            buckets.entry(cell(p.to3())).or_default().push(i);
        }
        let z_reach = if D::D == 3 { -1..=1 } else { 0..=0 };
        let offsets: Vec<[i64; 3]> =
            z_reach.flat_map(|dz| (-1..=1).flat_map(move |dy| (-1..=1).map(move |dx| [dx, dy, dz]))).collect();
        let bound_surface: Vec<f64> = self
            .bound
            .pos64
            .iter()
            .map(|p| {
                let a = p.to3();
                let c = cell(a);
                let mut best = (r * r, far_surface);
                let near = offsets.iter().filter_map(|o| buckets.get(&[c[0] + o[0], c[1] + o[1], c[2] + o[2]])).flatten();
                for &j in near {
                    let b = self.fluid.pos64[j].to3();
                    let d2 = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
                    if d2 < best.0 {
                        best = (d2, fluid_surface[j]);
                    }
                }
                best.1
            })
            .collect();
        self.set_hydrostatic_density_with(|i| fluid_surface[i], |i| bound_surface[i], p0);
        Ok(())
    }

    fn set_hydrostatic_density_with(&mut self, fluid_surface: impl Fn(usize) -> f64, bound_surface: impl Fn(usize) -> f64, p0: f64) {
        let g = self.setup.physics.gravity;
        let gm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if gm == 0.0 {
            self.set_uniform_pressure(p0);
            return;
        }
        let up = [-g[0] / gm, -g[1] / gm, -g[2] / gm];
        let c = self.consts;
        let surfaces: [&dyn Fn(usize) -> f64; 2] = [&fluid_surface, &bound_surface];
        for (set, surface) in [&mut self.fluid, &mut self.bound].into_iter().zip(surfaces) {
            for (i, p) in set.pos64.iter().enumerate() {
                let a = p.to3();
                let height = up[0] * a[0] + up[1] * a[1] + up[2] * a[2];
                let depth = (surface(i) - height).max(0.0);
                let rho = c.density_for_pressure(c.rho0 as f64 * gm * depth + c.p_background as f64 + p0) as Real;
                set.rho[i] = rho;
                set.rho_prev[i] = rho;
            }
        }
    }

    /// Set every fluid and boundary particle to the density of pressure `p` (Pa, on top of the
    /// background pressure); both Verlet levels are set.
    pub fn set_uniform_pressure(&mut self, p: f64) {
        let c = self.consts;
        let rho = c.density_for_pressure(p + c.p_background as f64) as Real;
        for set in [&mut self.fluid, &mut self.bound] {
            set.rho.fill(rho);
            set.rho_prev.fill(rho);
        }
    }

    /// Set the fluid density from a function of position (kg/m^3), for custom initial
    /// conditions; both Verlet levels are set.
    pub fn set_fluid_density_with(&mut self, f: impl Fn([f64; 3]) -> f64) {
        for i in 0..self.fluid.len() {
            let r = f(self.fluid.pos64[i].to3()) as Real;
            self.fluid.rho[i] = r;
            self.fluid.rho_prev[i] = r;
        }
    }

    /// Evaluate the right-hand sides at the current state without advancing: for every fluid
    /// particle `(id, acceleration (m/s^2), drho/dt (kg/m^3/s))`. Particles are reordered by
    /// cell (as in every step), nothing else changes. For diagnostics and tests.
    pub fn evaluate_rates(&mut self) -> Result<Vec<(u32, [f64; 3], f64)>> {
        self.interact()?;
        Ok(self
            .fluid
            .id
            .iter()
            .zip(&self.fluid_out)
            .map(|(id, o)| {
                let a = o.ace.to3();
                (*id, [a[0] as f64, a[1] as f64, a[2] as f64], o.ar as f64)
            })
            .collect())
    }

    /// Prescribe a body's motion from the next step on: angular velocity about its axis (rad/s)
    /// and translational velocity (m/s).
    pub fn set_body_motion(&mut self, body: BodyId, omega: f64, velocity: [f64; 3]) -> Result<()> {
        let Some(b) = self.bodies.get_mut(body) else {
            return Err(SolverError::InvalidArgument(format!("no body {body}")));
        };
        if b.kind != BodyMotionKind::Moving {
            return Err(SolverError::InvalidArgument(format!("body `{}` is fixed", b.name)));
        }
        if !omega.is_finite() || velocity.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::InvalidArgument(format!("non-finite motion for body `{}`", b.name)));
        }
        b.omega = omega;
        b.velocity = velocity;
        Ok(())
    }

    /// Find a body by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The bodies (loads from the last step).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Fluid particles.
    pub fn fluid(&self) -> &ParticleSet<D> {
        &self.fluid
    }

    /// Boundary particles.
    pub fn boundary(&self) -> &ParticleSet<D> {
        &self.bound
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.clock.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.clock.step
    }

    /// The last step size (s).
    pub fn dt(&self) -> f64 {
        self.clock.dt
    }

    /// Fluid particles removed so far because they left the domain.
    pub fn particles_lost(&self) -> usize {
        self.clock.lost
    }

    /// Accumulated wall time per phase.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// Mean number of neighbours per fluid particle in the last interaction.
    pub fn mean_neighbours(&self) -> f64 {
        if self.fluid_out.is_empty() {
            return 0.0;
        }
        self.fluid_out.iter().map(|o| o.neighbours as f64).sum::<f64>() / self.fluid_out.len() as f64
    }

    /// Pressure of a density (Pa), by the scene's equation of state.
    pub fn pressure_of(&self, rho: Real) -> Real {
        self.consts.pressure(rho)
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<StepInfo> {
        D::step_sim(self)
    }

    /// [`Simulation::step`], reached through [`Dim::step_sim`].
    pub(crate) fn step_impl(&mut self) -> Result<StepInfo> {
        if self.fluid.is_empty() {
            return Err(self.fail(FailureKind::NoFluid));
        }
        let mut events = Vec::new();
        match self.setup.numerics.integrator {
            Integrator::Verlet { euler_every } => self.step_verlet(euler_every)?,
            Integrator::Symplectic => self.step_symplectic()?,
        }
        let t0 = Instant::now();
        self.remove_escaped(&mut events)?;
        self.update_open_boundaries(self.clock.dt);
        self.check_state()?;
        self.times.integration += t0.elapsed().as_secs_f64();
        Ok(StepInfo { time: self.clock.time, dt: self.clock.dt, step: self.clock.step, events })
    }

    fn fail(&self, kind: FailureKind) -> SolverError {
        SolverError::Blowup { time: self.clock.time, step: self.clock.step, kind }
    }

    /// Sort both sets by cell and build the cell starts.
    fn build_grid(&mut self) -> Result<()> {
        let t0 = Instant::now();
        let Some((lo, hi)) = self.fluid.bounds() else { return Err(self.fail(FailureKind::NoFluid)) };
        let mut grid = CellGrid::plan(D::D, self.consts.support as f64, lo, hi, &self.setup.periodicity)?;
        let (order, cells, start, _) = grid.sort_set(&self.fluid.pos, D::D);
        self.fluid.permute(&order);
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

    fn loop_config(&self) -> LoopConfig<D::V> {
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
        }
    }

    /// Set moving boundary velocities from their bodies, compute pressures, run both loops.
    fn interact(&mut self) -> Result<()> {
        D::interact_sim(self)
    }

    /// [`Simulation::interact`], reached through [`Dim::interact_sim`].
    pub(crate) fn interact_impl(&mut self) -> Result<()> {
        self.build_grid()?;
        let t0 = Instant::now();
        // Prescribed boundary velocities (the commanded motion applies from this step on).
        for i in 0..self.bound.len() {
            let b = &self.bodies[self.bound.body[i] as usize];
            if b.kind == BodyMotionKind::Moving && !b.open_boundary {
                let v = b.point_velocity(self.bound.pos64[i].to3());
                self.bound.vel[i] = D::narrow(D::P::from3(v));
            }
        }
        let c = self.consts;
        self.press_f.resize(self.fluid.len(), 0.0);
        self.inv_rho_f.resize(self.fluid.len(), 0.0);
        self.fluid.rho.par_iter().zip(self.press_f.par_iter_mut().zip(self.inv_rho_f.par_iter_mut())).for_each(
            |(r, (p, i))| {
                *p = c.pressure(*r);
                *i = 1.0 / *r;
            },
        );
        let na = self.grid.bound_active;
        self.press_b.resize(self.bound.len(), 0.0);
        self.inv_rho_b.resize(self.bound.len(), 0.0);
        self.bound.rho[..na].par_iter().zip(self.press_b[..na].par_iter_mut().zip(self.inv_rho_b[..na].par_iter_mut())).for_each(
            |(r, (p, i))| {
                *p = c.pressure(*r);
                *i = 1.0 / *r;
            },
        );
        self.fluid_out.resize(self.fluid.len(), FluidOut::default());
        self.bound_out.resize(na, BoundOut::default());
        let cfg = self.loop_config();
        let body_moving: Vec<bool> =
            self.bodies.iter().map(|b| b.kind == BodyMotionKind::Moving || b.open_boundary).collect();
        let body_zone = self.gradient_zone_bodies();
        match self.setup.numerics.kernel {
            KernelKind::CubicSpline => self.run_loops(&cfg, &CubicSpline::new(c.h, D::D), &body_moving, &body_zone),
            KernelKind::WendlandC2 => self.run_loops(&cfg, &WendlandC2::new(c.h, D::D), &body_moving, &body_zone),
        }
        if cfg.zone_gradient {
            self.apply_zone_pressures();
        }
        self.times.interactions += t0.elapsed().as_secs_f64();
        Ok(())
    }

    fn run_loops<K: Kernel>(&mut self, cfg: &LoopConfig<D::V>, k: &K, body_moving: &[bool], body_zone: &[bool]) {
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

    /// The step size from the last interaction.
    fn choose_dt(&self) -> Result<f64> {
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

    /// Shifting displacement of fluid particle `i` for a step `dt` (m), Lind et al. (2012):
    /// `dr = -A h |u| dt grad C`, scaled by the free-surface factor (Mokos 2014): zero where
    /// div r < A_FST, a linear ramp (div r - A_FST)/(A_FSM - A_FST) up to the bulk value A_FSM.
    fn shift_of(&self, i: usize, dt: f64, a_coef: Real, afst: Real, afsm: Real) -> D::V {
        let o = &self.fluid_out[i];
        let fsc = if o.divr < afst {
            0.0
        } else if o.divr < afsm {
            (o.divr - afst) / (afsm - afst)
        } else {
            1.0
        };
        let speed = self.fluid.vel[i].length_squared().sqrt();
        o.gradc * (-a_coef * self.consts.h * speed * dt as Real * fsc)
    }

    /// Shifting displacements of all fluid particles for a step `dt` (empty without shifting).
    fn shifts(&self, dt: f64) -> Vec<D::V> {
        match self.shifting_constants() {
            Some((a, fst, fsm)) => (0..self.fluid.len()).into_par_iter().map(|i| self.shift_of(i, dt, a, fst, fsm)).collect(),
            None => Vec::new(),
        }
    }

    /// The density changes the shifts make when they enter continuity (see
    /// `Shifting::continuity`): one per fluid particle and one per active boundary particle;
    /// both empty when off or without shifts.
    fn shift_densities(&self, shifts: &[D::V]) -> (Vec<Real>, Vec<Real>) {
        if !self.setup.physics.shifting.continuity || shifts.is_empty() {
            return (Vec::new(), Vec::new());
        }
        let mut df = vec![0.0; self.fluid.len()];
        let mut db = vec![0.0; self.grid.bound_active.min(self.bound_out.len())];
        let body_zone = self.gradient_zone_bodies();
        let views = views!(self, &[], &body_zone);
        let (m, h, zg) = (self.consts.mass, self.consts.h, body_zone.iter().any(|z| *z));
        match self.setup.numerics.kernel {
            KernelKind::CubicSpline => {
                interaction::shift_continuity::<D, _>(&CubicSpline::new(h, D::D), m, views, zg, shifts, &mut df, &mut db)
            }
            KernelKind::WendlandC2 => {
                interaction::shift_continuity::<D, _>(&WendlandC2::new(h, D::D), m, views, zg, shifts, &mut df, &mut db)
            }
        }
        (df, db)
    }

    fn shifting_constants(&self) -> Option<(Real, Real, Real)> {
        let s = &self.setup.physics.shifting;
        if s.mode == ShiftingMode::None {
            return None;
        }
        let (dfst, dfsm) = if D::D == 3 { (2.75, 3.0) } else { (1.5, 2.0) };
        Some((
            s.coefficient as Real,
            s.free_surface_threshold.unwrap_or(dfst) as Real,
            s.free_surface_bulk.unwrap_or(dfsm) as Real,
        ))
    }

    fn step_verlet(&mut self, euler_every: u32) -> Result<()> {
        self.interact()?;
        let t0 = Instant::now();
        let dt = self.choose_dt()?;
        self.accumulate_loads();
        let euler = euler_every > 0 && (self.clock.step + 1) % euler_every as u64 == 0;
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

    fn step_symplectic(&mut self) -> Result<()> {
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
        let mut start_by_id = vec![D::P::ZERO; self.clock.next_id as usize];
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
    fn integrate_boundary_density(&mut self, f: impl Fn(Real, Real, Real) -> (Real, Real) + Sync) {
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
    fn add_boundary_density(&mut self, d: &[Real], prev: bool) {
        let rho0 = self.consts.rho0;
        let b = &mut self.bound;
        b.rho.par_iter_mut().zip(b.rho_prev.par_iter_mut()).zip(d.par_iter()).for_each(|((r, rp), d)| {
            *r = (*r + *d).max(rho0);
            if prev {
                *rp = (*rp + *d).max(rho0);
            }
        });
    }

    /// Prescribed rigid motion of moving bodies over `dt`, exact rotation in f64.
    fn move_bodies(&mut self, dt: f64) {
        let bodies = &mut self.bodies;
        let b = &mut self.bound;
        for (i, p) in b.pos64.iter_mut().enumerate() {
            let body = &bodies[b.body[i] as usize];
            if body.kind != BodyMotionKind::Moving {
                continue;
            }
            let a = p.to3();
            let c = body.center;
            let rel = [a[0] - c[0], a[1] - c[1], a[2] - c[2]];
            let rot = rotate3(rel, body.axis, body.omega * dt);
            let v = body.velocity;
            *p = D::P::from3([
                c[0] + rot[0] + v[0] * dt,
                c[1] + rot[1] + v[1] * dt,
                c[2] + rot[2] + v[2] * dt,
            ]);
        }
        for body in bodies.iter_mut().filter(|b| b.kind == BodyMotionKind::Moving) {
            body.angle += body.omega * dt;
            for k in 0..3 {
                body.center[k] += body.velocity[k] * dt;
            }
        }
    }

    /// Wrap periodic axes, refresh f32 positions, update SPS stresses, advance the clock.
    fn finish_step(&mut self, dt: f64) {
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
        self.clock.time += dt;
        self.clock.dt = dt;
        self.clock.step += 1;
    }

    /// The fluid's load on boundary particle `i` (of [`Simulation::boundary`], in its current
    /// order) in the last step (N; N/m in 2D), zero for a particle the last interaction did not
    /// reach (outside the domain, or created since, like fluid an outlet took into its buffer).
    pub fn boundary_load(&self, i: usize) -> [f64; 3] {
        let m = self.consts.mass as f64;
        self.bound_out.get(i).map_or([0.0; 3], |o| o.ace.to3().map(|a| a as f64 * m))
    }

    /// Sum force and torque of the fluid on each body from the boundary loop, sequentially in
    /// particle order (deterministic).
    fn accumulate_loads(&mut self) {
        for b in self.bodies.iter_mut() {
            b.force = [0.0; 3];
            b.torque = [0.0; 3];
        }
        let m = self.consts.mass as f64;
        for (i, o) in self.bound_out.iter().enumerate() {
            let a = o.ace.to3();
            if a == [0.0; 3] {
                continue;
            }
            let body = &mut self.bodies[self.bound.body[i] as usize];
            let f = [a[0] as f64 * m, a[1] as f64 * m, a[2] as f64 * m];
            let p = self.bound.pos64[i].to3();
            let r = [p[0] - body.center[0], p[1] - body.center[1], p[2] - body.center[2]];
            let t = cross3(r, f);
            for k in 0..3 {
                body.force[k] += f[k];
                body.torque[k] += t[k];
            }
        }
    }

    /// Keep only the boundary particles `keep` (ascending indices), with their interaction
    /// outputs, so that `bound_out[i]` (the loads that snapshots write) still belongs to
    /// `bound[i]`.
    pub(crate) fn retain_bound(&mut self, keep: &[u32]) {
        let out: Vec<BoundOut<D>> = keep.iter().map(|&i| self.bound_out.get(i as usize).copied().unwrap_or_default()).collect();
        self.bound.permute(keep);
        self.bound_out = out;
    }

    /// Keep only the fluid particles `keep` (ascending indices), with their interaction
    /// outputs, so that `fluid_out[i]` still belongs to `fluid[i]`.
    pub(crate) fn retain_fluid(&mut self, keep: &[u32]) {
        let out: Vec<FluidOut<D>> = keep.iter().map(|&i| self.fluid_out.get(i as usize).copied().unwrap_or_default()).collect();
        self.fluid.permute(keep);
        self.fluid_out = out;
    }

    /// Remove fluid particles that left the domain (periodic axes excepted).
    fn remove_escaped(&mut self, events: &mut Vec<Event>) -> Result<()> {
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
        self.clock.lost += count;
        events.push(Event::ParticlesLost { time: self.clock.time, step: self.clock.step, count, first_particle });
        let allowed = (self.setup.checks.max_lost_fraction * self.clock.initial_fluid as f64).floor() as usize;
        if self.clock.lost > allowed {
            return Err(self.fail(FailureKind::TooManyParticlesLost { lost: self.clock.lost, allowed }));
        }
        if self.fluid.is_empty() {
            return Err(self.fail(FailureKind::NoFluid));
        }
        Ok(())
    }

    /// NaN/inf, density band and penetration checks on the fluid.
    fn check_state(&self) -> Result<()> {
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
        let (min, max) = (lo * rho0, hi * rho0);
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

    /// Particle-scale density noise: the `q`-quantile over fluid particles of
    /// `|rho_a - <rho>_a| / rho0`, where `<rho>_a` is the Shepard kernel average of the
    /// neighbours' densities (the particle itself excluded). Hydrostatic and other smooth
    /// density variations cancel; the checkerboard noise that density diffusion removes does
    /// not. Uses the cell grid of the last step (particles have moved less than 0.2 h since).
    pub fn density_noise_quantile(&self, q: f64) -> f64 {
        if self.fluid.is_empty() || self.grid.fluid_cell.len() != self.fluid.len() {
            return 0.0;
        }
        let kernel = CubicSpline::new(self.consts.h, D::D);
        let s2 = self.consts.support * self.consts.support;
        let rho0 = self.consts.rho0 as f64;
        let f = &self.fluid;
        let grid = &self.grid;
        let mut d: Vec<f64> = (0..f.len())
            .into_par_iter()
            .map(|a| {
                let rows = grid.rows::<D>(grid.fluid_cell[a], &grid.fluid_start);
                let (mut sw, mut sr) = (0.0f64, 0.0f64);
                for r in 0..rows.len {
                    let (s, e) = rows.ranges[r];
                    for b in s as usize..e as usize {
                        if b == a {
                            continue;
                        }
                        let r2 = (f.pos[a] - (f.pos[b] + rows.shifts[r])).length_squared();
                        if r2 < s2 {
                            let w = kernel.w(r2.sqrt()) as f64 / f.rho[b] as f64;
                            sw += w;
                            sr += w * f.rho[b] as f64;
                        }
                    }
                }
                if sw > 0.0 {
                    (f.rho[a] as f64 - sr / sw).abs() / rho0
                } else {
                    0.0
                }
            })
            .collect();
        let k = ((d.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
        let (_, v, _) = d.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
        *v
    }

    /// Total kinetic energy of the fluid (J; J/m in 2D).
    pub fn kinetic_energy(&self) -> f64 {
        let m = self.consts.mass as f64;
        self.fluid.vel.iter().map(|v| 0.5 * m * v.length_squared() as f64).sum()
    }

    /// Angular momentum of the fluid about `c` (kg m^2/s; per metre in 2D), in f64.
    pub fn fluid_angular_momentum(&self, c: [f64; 3]) -> [f64; 3] {
        let m = self.consts.mass as f64;
        let mut l = [0.0; 3];
        for (p, v) in self.fluid.pos64.iter().zip(&self.fluid.vel) {
            let a = p.to3();
            let r = [a[0] - c[0], a[1] - c[1], a[2] - c[2]];
            let vv = v.to3();
            let t = cross3(r, [vv[0] as f64 * m, vv[1] as f64 * m, vv[2] as f64 * m]);
            for k in 0..3 {
                l[k] += t[k];
            }
        }
        l
    }

    /// Per-particle pressure of the fluid (Pa), in storage order.
    pub fn fluid_pressures(&self) -> Vec<Real> {
        self.fluid.rho.iter().map(|&r| self.consts.pressure(r)).collect()
    }
}

#[cfg(test)]
mod loop_tests {
    use super::*;
    use crate::math::{SymTensor, D2, D3};
    use crate::params::{DensityDiffusion, Shifting, ShiftingMode, Viscosity};

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A jittered block of fluid with random velocities and densities on a boundary floor.
    fn block<D: Dim>(viscosity: Viscosity, delta: DensityDiffusion) -> Simulation<D> {
        let dp = 0.01;
        let n = if D::D == 3 { [22usize, 18, 16] } else { [90, 70, 1] };
        let mut setup = Setup::default();
        setup.numerics.dp = dp;
        setup.physics.viscosity = viscosity;
        setup.physics.density_diffusion = delta;
        setup.physics.shifting = Shifting { mode: ShiftingMode::Full, coefficient: 2.0, free_surface_threshold: None, free_surface_bulk: None, continuity: false };
        setup.physics.speed_ref = 1.0;
        setup.checks.penetration_fraction = 0.0;
        setup.domain = ([-1.0; 3], [2.0; 3]);
        let mut sim = Simulation::<D>::new(setup).expect("sim");
        let mut seed = 5u64;
        let mut fluid = Vec::new();
        for i in 0..n[0] {
            for j in 0..n[1] {
                for k in 0..n[2] {
                    let mut p = [(i as f64 + 0.5) * dp, (j as f64 + 0.5) * dp, if D::D == 3 { (k as f64 + 0.5) * dp } else { 0.0 }];
                    for c in p.iter_mut().take(D::D) {
                        *c += 0.2 * dp * (lcg(&mut seed) - 0.5);
                    }
                    fluid.push(p);
                }
            }
        }
        sim.add_fluid(&fluid, [0.0; 3]);
        let floor = sim.add_body("floor", BodyMotionKind::Fixed, [0.0; 3], [0.0, 0.0, 1.0]).expect("body");
        let up = D::D - 1;
        let mut wall = Vec::new();
        for i in 0..n[0] {
            for k in 0..n[2] {
                for l in 1..3 {
                    let mut p = [(i as f64 + 0.5) * dp, 0.0, (k as f64 + 0.5) * dp];
                    p[up] = -(l as f64) * dp;
                    if D::D == 2 {
                        p[2] = 0.0;
                    }
                    wall.push(p);
                }
            }
        }
        sim.add_boundary(floor, &wall).expect("wall");
        for i in 0..sim.fluid.len() {
            let mut v = [0.0f64; 3];
            for c in v.iter_mut().take(D::D) {
                *c = lcg(&mut seed) - 0.5;
            }
            sim.fluid.vel[i] = D::V::from3([v[0] as f32, v[1] as f32, v[2] as f32]);
            sim.fluid.rho[i] = (1000.0 + 10.0 * (lcg(&mut seed) - 0.5)) as f32;
        }
        sim
    }

    /// The symmetric fluid loop (each pair once, shares scattered) gives what the gather loop
    /// (each particle all its pairs) gives, for every output, to float rounding: same pairs,
    /// equal and opposite forces, the other side's diffusion, shifting and strain terms.
    fn symmetric_equals_gather<D: Dim>(viscosity: Viscosity, delta: DensityDiffusion) {
        let mut sim = block::<D>(viscosity, delta);
        assert!(sim.fluid.len() >= interaction::SYMMETRIC_MIN, "too small for the symmetric loop");
        sim.force_gather = true;
        sim.interact().expect("gather");
        let gather = sim.fluid_out.clone();
        sim.force_gather = false;
        sim.interact().expect("symmetric");
        let sym = &sim.fluid_out;
        let scale = |f: &dyn Fn(&FluidOut<D>) -> f32| gather.iter().map(|o| f(o).abs()).fold(0.0f32, f32::max);
        type Field<D> = (&'static str, Box<dyn Fn(&FluidOut<D>) -> f32>);
        let fields: Vec<Field<D>> = vec![
            ("ace", Box::new(|o: &FluidOut<D>| o.ace.length_squared().sqrt())),
            ("ar", Box::new(|o: &FluidOut<D>| o.ar)),
            ("gradc", Box::new(|o: &FluidOut<D>| o.gradc.length_squared().sqrt())),
            ("divr", Box::new(|o: &FluidOut<D>| o.divr)),
            ("strain", Box::new(|o: &FluidOut<D>| o.strain.components().iter().map(|c| c.abs()).sum())),
            ("min_bd2", Box::new(|o: &FluidOut<D>| o.min_bd2.min(1.0))),
        ];
        let mut compared = 0;
        for (name, f) in &fields {
            let s = scale(f.as_ref());
            for (i, (g, y)) in gather.iter().zip(sym).enumerate() {
                let d = match *name {
                    "ace" => (g.ace - y.ace).length_squared().sqrt(),
                    "gradc" => (g.gradc - y.gradc).length_squared().sqrt(),
                    "strain" => g.strain.components().iter().zip(y.strain.components()).map(|(a, b)| (a - b).abs()).sum(),
                    _ => (f(g) - f(y)).abs(),
                };
                assert!(d <= 2e-4 * s.max(1e-12), "{name} of particle {i}: gather {} symmetric {} (scale {s})", f(g), f(y));
                compared += 1;
            }
        }
        for (i, (g, y)) in gather.iter().zip(sym).enumerate() {
            assert_eq!(g.nearest, y.nearest, "nearest boundary particle of {i}");
        }
        // Kept with one particle of each pair: only the total and the maximum count.
        let total = |v: &[FluidOut<D>]| v.iter().map(|o| o.neighbours as u64).sum::<u64>();
        assert_eq!(total(&gather), total(sym), "total neighbour count");
        let vmax = |v: &[FluidOut<D>]| v.iter().map(|o| o.visc).fold(0.0f32, f32::max);
        assert_eq!(vmax(&gather), vmax(sym), "largest viscous dt term");
        assert!(compared > 0);
    }

    #[test]
    fn symmetric_loop_equals_gather_3d_laminar_sps_fourtakas_shifting() {
        symmetric_equals_gather::<D3>(
            Viscosity::Laminar { nu: 1e-3, sps: true, smagorinsky: 0.12, blin: 0.0066, no_slip: false },
            DensityDiffusion::Fourtakas2019 { delta: 0.1 },
        );
    }

    #[test]
    fn symmetric_loop_equals_gather_2d_artificial_molteni_shifting() {
        symmetric_equals_gather::<D2>(Viscosity::Artificial { alpha: 0.1 }, DensityDiffusion::Molteni2009 { delta: 0.1 });
    }

    /// The tensile correction adds to each particle's acceleration exactly Monaghan's term,
    /// `-sum_b m (W_ab/W(dp))^4 (R_a + R_b) grad_a W_ab` with `R = P/rho^2 (0.01 if P > 0,
    /// else -0.2)`, over its fluid and wall neighbours (brute force, f64), in the gather and
    /// the symmetric loop, and the walls take the reaction. (That it changes nothing when off
    /// is what the benchmark's state hashes show.)
    fn tensile_term_as_monaghans<D: Dim>(kernel_kind: KernelKind) {
        for gather in [true, false] {
            let mut sim = block::<D>(
                Viscosity::Laminar { nu: 1e-3, sps: true, smagorinsky: 0.12, blin: 0.0066, no_slip: false },
                DensityDiffusion::Molteni2009 { delta: 0.1 },
            );
            sim.setup.numerics.kernel = kernel_kind;
            sim.force_gather = gather;
            sim.interact().expect("off");
            let (off_f, off_b) = (sim.fluid_out.clone(), sim.bound_out.clone());
            sim.setup.physics.tensile_correction = true;
            sim.interact().expect("on");
            let c = sim.consts;
            let (cs, wc) = (CubicSpline::new(c.h, D::D), WendlandC2::new(c.h, D::D));
            let (w, gf) = (
                |r: f64| match kernel_kind {
                    KernelKind::CubicSpline => cs.w(r as Real) as f64,
                    KernelKind::WendlandC2 => wc.w(r as Real) as f64,
                },
                |r: f64| match kernel_kind {
                    KernelKind::CubicSpline => cs.grad_factor(r as Real) as f64,
                    KernelKind::WendlandC2 => wc.grad_factor(r as Real) as f64,
                },
            );
            let w_dp = w(c.dp as f64);
            let r_of = |rho: f32| {
                let (p, rho) = (c.pressure(rho) as f64, rho as f64);
                p / (rho * rho) * if p > 0.0 { 0.01 } else { -0.2 }
            };
            let na = sim.grid.bound_active;
            let pts: Vec<([f64; 3], f64)> = (sim.fluid.pos.iter().zip(&sim.fluid.rho))
                .chain(sim.bound.pos[..na].iter().zip(&sim.bound.rho[..na]))
                .map(|(p, rho)| (p.to3().map(|x| x as f64), r_of(*rho)))
                .collect();
            let nf = sim.fluid.len();
            let support = c.support as f64;
            // Expected change for particle a: over fluid neighbours (and walls, for a fluid a).
            let expected = |a: usize| {
                let (pa, ra) = pts[a];
                let mut d = [0.0f64; 3];
                let others = if a < nf { 0..pts.len() } else { 0..nf };
                for b in others {
                    let (pb, rb) = pts[b];
                    let dr = [pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]];
                    let r = (dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]).sqrt();
                    if b == a || r >= support {
                        continue;
                    }
                    let fab = (w(r) / w_dp).powi(4);
                    for k in 0..3 {
                        d[k] -= c.mass as f64 * fab * (ra + rb) * dr[k] * gf(r);
                    }
                }
                d
            };
            let got = |a: usize| {
                let (on, off) = if a < nf { (sim.fluid_out[a].ace, off_f[a].ace) } else { (sim.bound_out[a - nf].ace, off_b[a - nf].ace) };
                let (on, off) = (on.to3(), off.to3());
                [(on[0] - off[0]) as f64, (on[1] - off[1]) as f64, (on[2] - off[2]) as f64]
            };
            let all: Vec<([f64; 3], [f64; 3])> = (0..pts.len()).map(|a| (expected(a), got(a))).collect();
            let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let scale = all.iter().map(|(e, _)| norm(*e)).fold(0.0, f64::max);
            assert!(scale > 1e-4, "the block must have pairs close enough for the term to matter: {scale}");
            for (a, (e, g)) in all.iter().enumerate() {
                let err = norm([e[0] - g[0], e[1] - g[1], e[2] - g[2]]);
                assert!(err <= 0.02 * scale, "{kernel_kind:?} gather={gather} particle {a} (fluid: {}): expected {e:?}, got {g:?}", a < nf);
            }
        }
    }

    #[test]
    fn tensile_correction_adds_monaghans_term_3d_cubic() {
        tensile_term_as_monaghans::<D3>(KernelKind::CubicSpline);
    }

    #[test]
    fn tensile_correction_adds_monaghans_term_2d_wendland() {
        tensile_term_as_monaghans::<D2>(KernelKind::WendlandC2);
    }

    /// Summation density `sum_b m W_ab` over all fluid and boundary particles (brute force, f64
    /// positions) at every fluid and every boundary particle.
    fn summation_densities<D: Dim>(sim: &Simulation<D>) -> (Vec<f64>, Vec<f64>) {
        let (c, w) = (CubicSpline::new(sim.consts.h, D::D), WendlandC2::new(sim.consts.h, D::D));
        let kernel = sim.setup.numerics.kernel;
        let k = |r: Real| match kernel {
            KernelKind::CubicSpline => c.w(r),
            KernelKind::WendlandC2 => w.w(r),
        };
        let m = sim.consts.mass as f64;
        let all: Vec<[f64; 3]> = sim.fluid.pos64.iter().chain(&sim.bound.pos64).map(|p| p.to3()).collect();
        let at = |q: [f64; 3]| {
            all.iter()
                .map(|p| {
                    let r = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                    m * k(r as Real) as f64
                })
                .sum::<f64>()
        };
        (sim.fluid.pos64.iter().map(|p| at(p.to3())).collect(), sim.bound.pos64.iter().map(|p| at(p.to3())).collect())
    }

    /// The density change `shift_continuity` gives for small shifts is the change of the
    /// summation density that moving the particles by them makes, at fluid and wall particles
    /// alike (first order in the shift: shifts of 0.1 % of a spacing, tolerance 2 % of the
    /// largest change).
    #[test]
    fn shifts_in_continuity_change_density_as_the_summation_density_changes() {
        let mut sim = block::<D2>(Viscosity::Artificial { alpha: 0.1 }, DensityDiffusion::None);
        sim.setup.physics.shifting.continuity = true;
        sim.interact().expect("interact");
        let dp = sim.setup.numerics.dp;
        let mut seed = 11u64;
        let shifts: Vec<<D2 as Dim>::V> = (0..sim.fluid.len())
            .map(|_| {
                let (x, y) = (lcg(&mut seed) - 0.5, lcg(&mut seed) - 0.5);
                <D2 as Dim>::V::from3([(2e-3 * dp * x) as f32, (2e-3 * dp * y) as f32, 0.0])
            })
            .collect();
        let (df, db) = sim.shift_densities(&shifts);
        assert_eq!((df.len(), db.len()), (sim.fluid.len(), sim.grid.bound_active));
        let (f0, b0) = summation_densities(&sim);
        for (p, s) in sim.fluid.pos64.iter_mut().zip(&shifts) {
            *p += <D2 as Dim>::widen(*s);
        }
        let (f1, b1) = summation_densities(&sim);
        let scale = df.iter().chain(&db).map(|d| d.abs() as f64).fold(0.0, f64::max);
        assert!(scale > 0.1, "the shifts change no density ({scale})");
        for (i, d) in df.iter().enumerate() {
            let fd = f1[i] - f0[i];
            assert!((fd - *d as f64).abs() < 0.02 * scale, "fluid {i}: summation changes by {fd:.5}, the pass gives {d:.5} (scale {scale:.4})");
        }
        for (i, d) in db.iter().enumerate() {
            let fd = b1[i] - b0[i];
            assert!((fd - *d as f64).abs() < 0.02 * scale, "wall {i}: summation changes by {fd:.5}, the pass gives {d:.5} (scale {scale:.4})");
        }
    }

    /// The per-particle loads that snapshots write sum to the body loads.
    #[test]
    fn boundary_loads_sum_to_the_body_force() {
        let mut sim = block::<D2>(Viscosity::Artificial { alpha: 0.1 }, DensityDiffusion::Molteni2009 { delta: 0.1 });
        sim.step().expect("step");
        let mut sum = [0.0f64; 3];
        for i in 0..sim.bound.len() {
            let f = sim.boundary_load(i);
            for k in 0..3 {
                sum[k] += f[k];
            }
        }
        let body = sim.bodies[0].force;
        assert!(body[1].abs() > 1.0, "the floor carries the block ({body:?})");
        for k in 0..3 {
            assert!((sum[k] - body[k]).abs() <= 1e-9 * body[1].abs(), "component {k}: particles {sum:?}, body {body:?}");
        }
    }
}
