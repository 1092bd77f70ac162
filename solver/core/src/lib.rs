//! # pumpsph-core
//!
//! Weakly compressible SPH (WCSPH) in the form DualSPHysics implements it, in 2D and 3D from one
//! source: cubic spline and Wendland kernels, Tait equation of state, delta-SPH density
//! diffusion (Molteni & Colagrossi 2009, Fourtakas et al. 2019), artificial or laminar + SPS
//! viscosity (Dalrymple & Rogers 2006), dynamic boundary particles (Crespo et al. 2007) with
//! prescribed body motion, particle shifting (Lind et al. 2012), Verlet or symplectic time
//! integration with a variable step, body loads, open boundaries, probes and flow sections,
//! checkpoints and VTK snapshots.
//!
//! Where things live: an equation in [`equations`], a time integrator in
//! [`simulation::integrators`], the boundary treatment of fixed and moving walls in
//! [`simulation::forces`] and [`equations::interaction`], inlets and outlets in
//! [`open_boundary`], a body's prescribed motion and loads in [`simulation::motion`].
//!
//! The crate reads no files but checkpoints, does no async and no network I/O; writers take a
//! `Write`. Scenes (TOML) are built into a [`Simulation`] by `pumpsph-scene`. See
//! ARCHITECTURE.md.

pub mod bodies;
pub mod dynamic;
pub mod equations;
pub mod error;
pub mod events;
pub mod io;
pub mod kernels;
pub mod math;
pub mod measure;
pub mod neighbours;
pub mod open_boundary;
pub mod params;
pub mod particles;
pub mod simulation;
pub mod validate;

pub use dynamic::{DynSimulation, FluidSnapshot};
pub use error::{Result, SolverError};

/// The solver's version (recorded in MCAP metadata and checkpoints).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
pub use math::{Dim, D2, D3};
pub use simulation::{BodyId, Setup, Simulation, StepInfo};
