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
            sheet_g: &$s.sheet_g,
            body_moving: $moving,
            body_zone: $zone,
        }
    };
}

mod checks;
mod dfsph;
mod diagnostics;
mod forces;
mod integrators;
mod motion;
mod sheets;
mod shifting;
mod time_step;

pub use dfsph::DfsphReport;
pub(crate) use dfsph::DfsphCheckpoint;

#[cfg(test)]
mod tests;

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

/// The run's scalar state beside the particles, all of which a checkpoint must carry: time,
/// step count and last step, the fluid particles lost and built, and the next particle id.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub(crate) struct RunState {
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The last step (s).
    pub dt: f64,
    /// Fluid particles removed so far (left the domain).
    pub lost: usize,
    /// Fluid particles at the start, the base of the lost-particle limit.
    pub initial_fluid: usize,
    /// The id the next created particle gets (inlets create particles).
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
    pub(crate) run: RunState,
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
    /// The effective gravity at each active sheet particle (empty without sheets).
    sheet_g: Vec<D::V>,
    xyz_f: Coords,
    xyz_b: Coords,
    times: PhaseTimes,
    /// The DFSPH scheme's per-particle state (empty under WCSPH).
    pub(crate) dfsph: dfsph::DfsphState,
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
            run: RunState::default(),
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
            sheet_g: Vec::new(),
            xyz_f: Coords::default(),
            xyz_b: Coords::default(),
            times: PhaseTimes::default(),
            dfsph: dfsph::DfsphState::default(),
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
            let id = self.run.next_id;
            self.run.next_id += 1;
            self.fluid.push(D::P::from3(*p), v, self.consts.rho0, id, 0);
        }
        self.run.initial_fluid = self.fluid.len();
    }

    /// Add boundary particles of `body` at `positions` (m).
    pub fn add_boundary(&mut self, body: BodyId, positions: &[[f64; 3]]) -> Result<()> {
        let Some(b) = self.bodies.get_mut(body) else {
            return Err(SolverError::InvalidArgument(format!("no body {body}")));
        };
        b.particle_count += positions.len();
        for p in positions {
            let id = self.run.next_id;
            self.run.next_id += 1;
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
        self.run.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.run.step
    }

    /// The last step size (s).
    pub fn dt(&self) -> f64 {
        self.run.dt
    }

    /// Fluid particles removed so far because they left the domain.
    pub fn particles_lost(&self) -> usize {
        self.run.lost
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

    /// Pressure of a density (Pa), by the scene's equation of state (WCSPH).
    pub fn pressure_of(&self, rho: Real) -> Real {
        self.consts.pressure(rho)
    }

    /// Pressure of fluid particle `i` (Pa): by the equation of state under WCSPH, the last
    /// pressure solve's under DFSPH (the equation of state before the first step).
    #[inline]
    pub fn fluid_pressure(&self, i: usize) -> Real {
        match self.dfsph.pressure.get(i) {
            Some(&p) if self.is_incompressible() => p,
            _ => self.consts.pressure(self.fluid.rho[i]),
        }
    }

    /// Whether the scheme is incompressible (DFSPH): pressure does not follow density.
    pub fn is_incompressible(&self) -> bool {
        matches!(self.setup.numerics.integrator, Integrator::Dfsph(_))
    }

    /// The DFSPH solvers' iterations and errors (None under WCSPH).
    pub fn solver_report(&self) -> Option<DfsphReport> {
        self.is_incompressible().then_some(self.dfsph.report)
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
            Integrator::Dfsph(p) => self.step_dfsph(p)?,
        }
        let t0 = Instant::now();
        self.remove_escaped(&mut events)?;
        self.update_open_boundaries(self.run.dt);
        self.check_state()?;
        self.times.integration += t0.elapsed().as_secs_f64();
        Ok(StepInfo { time: self.run.time, dt: self.run.dt, step: self.run.step, events })
    }

    pub(super) fn fail(&self, kind: FailureKind) -> SolverError {
        SolverError::Blowup { time: self.run.time, step: self.run.step, kind }
    }

    /// [`Simulation::interact`], reached through [`Dim::interact_sim`].
    pub(crate) fn interact_impl(&mut self) -> Result<()> {
        self.build_grid()?;
        let t0 = Instant::now();
        self.set_boundary_velocities();
        self.set_sheet_gravity();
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

    /// Prescribed boundary velocities (the commanded motion applies from this step on).
    pub(super) fn set_boundary_velocities(&mut self) {
        for i in 0..self.bound.len() {
            let b = &self.bodies[self.bound.body[i] as usize];
            if b.kind == BodyMotionKind::Moving && !b.open_boundary {
                let v = b.point_velocity(self.bound.pos64[i].to3());
                self.bound.vel[i] = D::narrow(D::P::from3(v));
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
        self.dfsph.permute(keep);
        self.fluid_out = out;
    }

}
