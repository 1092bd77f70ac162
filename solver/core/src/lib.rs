//! # pumpsph-solver
//!
//! Weakly compressible SPH (WCSPH) in the form DualSPHysics implements it, in 2D and 3D from one
//! source: cubic spline and Wendland kernels, Tait equation of state, delta-SPH density
//! diffusion (Molteni & Colagrossi 2009, Fourtakas et al. 2019), artificial or laminar + SPS
//! viscosity (Dalrymple & Rogers 2006), dynamic boundary particles (Crespo et al. 2007) with
//! prescribed body motion, particle shifting (Lind et al. 2012), Verlet or symplectic time
//! integration with a variable step, body loads, probes and flow sections.
//!
//! The crate does no async and no network I/O; writers take a `Write`. See ARCHITECTURE.md.

pub mod analytic;
pub mod bodies;
mod defaults;
pub mod equations;
pub mod error;
pub mod events;
pub mod geometry;
pub mod io;
pub mod kernels;
pub mod math;
pub mod measure;
pub mod neighbours;
pub mod open_boundary;
pub mod params;
pub mod particles;
pub mod runner;
pub mod scene;
pub mod simulation;
pub mod study;

pub use error::{Result, SolverError};

/// The solver's version (recorded in MCAP metadata and checkpoints).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
pub use math::{Dim, D2, D3};
pub use simulation::{BodyId, Setup, Simulation, StepInfo};
