//! Dimension-erased access to a simulation, for callers that pick 2D or 3D at run time (the
//! node, the CLI). Hot loops stay monomorphised inside; only this outer layer is `dyn`.

use std::io::Write;

use crate::bodies::Body;
use crate::error::Result;
use crate::math::{Dim, VectorOps};
use crate::measure::{ProbeValue, Section, SectionValue};
use crate::particles::ParticleSet;
use crate::simulation::{BodyId, PhaseTimes, Setup, Simulation, StepInfo};

/// A simulation of either dimension.
pub type AnySimulation = Box<dyn DynSimulation>;

/// What callers outside the solver need, object-safe.
pub trait DynSimulation: Send {
    /// 2 or 3.
    fn dim(&self) -> usize;
    /// The setup.
    fn setup(&self) -> &Setup;
    /// Advance one step.
    fn step(&mut self) -> Result<StepInfo>;
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// Steps taken.
    fn step_count(&self) -> u64;
    /// Last step (s).
    fn dt(&self) -> f64;
    /// Bodies with their loads.
    fn bodies(&self) -> &[Body];
    /// Body by name.
    fn body_id(&self, name: &str) -> Option<BodyId>;
    /// Prescribe motion (rad/s about the body axis, m/s).
    fn set_body_motion(&mut self, body: BodyId, omega: f64, velocity: [f64; 3]) -> Result<()>;
    /// Interpolate at a point (a probe in the fluid).
    fn probe(&self, point: [f64; 3]) -> ProbeValue;
    /// Interpolate at a point as a probe of `mode` (in the fluid, or on a wall).
    fn probe_in(&self, point: [f64; 3], mode: crate::measure::ProbeMode) -> ProbeValue;
    /// Evaluate a section.
    fn section(&self, s: &Section) -> SectionValue;
    /// Fluid particle count.
    fn fluid_count(&self) -> usize;
    /// Boundary particle count.
    fn boundary_count(&self) -> usize;
    /// Fluid particles lost so far.
    fn particles_lost(&self) -> usize;
    /// Phase timings.
    fn phase_times(&self) -> PhaseTimes;
    /// Mean neighbours per fluid particle.
    fn mean_neighbours(&self) -> f64;
    /// Bytes of particle storage per particle.
    fn bytes_per_particle(&self) -> usize;
    /// Fluid kinetic energy (J).
    fn kinetic_energy(&self) -> f64;
    /// Write a VTK snapshot (legacy binary polydata) of all particles.
    fn write_vtk(&self, w: &mut dyn Write) -> std::io::Result<()>;
    /// Write a checkpoint.
    fn write_checkpoint(&self, w: &mut dyn Write) -> std::io::Result<()>;
    /// Replace the state with a checkpoint's (same scene).
    fn read_checkpoint(&mut self, bytes: &[u8], path: &std::path::Path) -> Result<()>;
    /// Fingerprint of the full state (for determinism checks).
    fn state_hash(&self) -> u64;
    /// Fluid positions (m), velocities (m/s) and densities (kg/m^3), widened to 3 components.
    fn fluid_snapshot(&self) -> FluidSnapshot;
    /// Fluid density as a fraction of rho0: the `q`-quantile of |rho/rho0 - 1| (0 <= q <= 1).
    fn density_deviation_quantile(&self, q: f64) -> f64;
    /// Particle-scale density noise (see [`Simulation::density_noise_quantile`]).
    fn density_noise_quantile(&self, q: f64) -> f64;
    /// Boundary particle positions (m) with their body index.
    fn boundary_positions(&self) -> Vec<([f64; 3], u16)>;
    /// Open-boundary zones: name, kind and state.
    fn open_boundary_states(&self) -> Vec<(String, crate::open_boundary::ZoneKind, crate::open_boundary::OpenBoundaryState)>;
    /// The incompressible scheme's solver iterations and errors (None under WCSPH).
    fn solver_report(&self) -> Option<crate::simulation::DfsphReport>;
}

/// A copy of the fluid state for post-processing.
#[derive(Clone, Debug, Default)]
pub struct FluidSnapshot {
    /// Positions (m).
    pub pos: Vec<[f64; 3]>,
    /// Velocities (m/s).
    pub vel: Vec<[f64; 3]>,
    /// Densities (kg/m^3).
    pub rho: Vec<f64>,
}

impl<D: Dim> DynSimulation for Simulation<D> {
    fn dim(&self) -> usize {
        D::D
    }
    fn setup(&self) -> &Setup {
        Simulation::setup(self)
    }
    fn step(&mut self) -> Result<StepInfo> {
        Simulation::step(self)
    }
    fn time(&self) -> f64 {
        Simulation::time(self)
    }
    fn step_count(&self) -> u64 {
        Simulation::step_count(self)
    }
    fn dt(&self) -> f64 {
        Simulation::dt(self)
    }
    fn bodies(&self) -> &[Body] {
        Simulation::bodies(self)
    }
    fn body_id(&self, name: &str) -> Option<BodyId> {
        Simulation::body_id(self, name)
    }
    fn set_body_motion(&mut self, body: BodyId, omega: f64, velocity: [f64; 3]) -> Result<()> {
        Simulation::set_body_motion(self, body, omega, velocity)
    }
    fn probe(&self, point: [f64; 3]) -> ProbeValue {
        crate::measure::probe(self, point)
    }
    fn probe_in(&self, point: [f64; 3], mode: crate::measure::ProbeMode) -> ProbeValue {
        crate::measure::probe_in(self, point, mode)
    }
    fn section(&self, s: &Section) -> SectionValue {
        crate::measure::section(self, s)
    }
    fn fluid_count(&self) -> usize {
        self.fluid().len()
    }
    fn boundary_count(&self) -> usize {
        self.boundary().len()
    }
    fn particles_lost(&self) -> usize {
        Simulation::particles_lost(self)
    }
    fn phase_times(&self) -> PhaseTimes {
        Simulation::phase_times(self)
    }
    fn mean_neighbours(&self) -> f64 {
        Simulation::mean_neighbours(self)
    }
    fn bytes_per_particle(&self) -> usize {
        ParticleSet::<D>::bytes_per_particle()
    }
    fn kinetic_energy(&self) -> f64 {
        Simulation::kinetic_energy(self)
    }
    fn write_vtk(&self, w: &mut dyn Write) -> std::io::Result<()> {
        crate::io::vtk::write_particles(self, w)
    }
    fn write_checkpoint(&self, w: &mut dyn Write) -> std::io::Result<()> {
        crate::io::checkpoint::write(self, w)
    }
    fn read_checkpoint(&mut self, bytes: &[u8], path: &std::path::Path) -> Result<()> {
        crate::io::checkpoint::read_into(self, bytes, path)
    }
    fn state_hash(&self) -> u64 {
        crate::io::checkpoint::state_hash(self)
    }
    fn fluid_snapshot(&self) -> FluidSnapshot {
        let f = self.fluid();
        FluidSnapshot {
            pos: f.pos64.iter().map(|p| p.to3()).collect(),
            vel: f.vel.iter().map(|v| v.to3().map(|x| x as f64)).collect(),
            rho: f.rho.iter().map(|r| *r as f64).collect(),
        }
    }
    fn density_noise_quantile(&self, q: f64) -> f64 {
        Simulation::density_noise_quantile(self, q)
    }
    fn boundary_positions(&self) -> Vec<([f64; 3], u16)> {
        let b = self.boundary();
        b.pos64.iter().zip(&b.body).map(|(p, k)| (p.to3(), *k)).collect()
    }
    fn open_boundary_states(&self) -> Vec<(String, crate::open_boundary::ZoneKind, crate::open_boundary::OpenBoundaryState)> {
        self.open_boundaries().map(|(s, st)| (s.name.clone(), s.kind, st.clone())).collect()
    }
    fn solver_report(&self) -> Option<crate::simulation::DfsphReport> {
        Simulation::solver_report(self)
    }
    fn density_deviation_quantile(&self, q: f64) -> f64 {
        let rho0 = self.constants().rho0 as f64;
        // Under DFSPH a density below rho0 is a support short of fluid (a free surface), not
        // expansion: only compression counts.
        let incompressible = self.is_incompressible();
        let mut d: Vec<f64> = self
            .fluid()
            .rho
            .iter()
            .map(|r| {
                let x = *r as f64 / rho0 - 1.0;
                if incompressible { x.max(0.0) } else { x.abs() }
            })
            .collect();
        if d.is_empty() {
            return 0.0;
        }
        let k = ((d.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
        let (_, v, _) = d.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
        *v
    }
}
