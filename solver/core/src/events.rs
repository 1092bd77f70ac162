//! Typed events and failure kinds the solver reports instead of producing garbage.

use serde::{Deserialize, Serialize};

/// Why a simulation stopped being valid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum FailureKind {
    /// A fluid particle's position, velocity or density became NaN or infinite.
    NonFinite {
        /// Original id of the particle.
        particle: u32,
        /// Which quantity: "position", "velocity", "density", "acceleration".
        quantity: String,
    },
    /// A density left the configured band `[min, max]` (kg/m^3).
    DensityOutOfBand {
        /// Original id of the particle.
        particle: u32,
        /// Its density (kg/m^3).
        density: f64,
        /// The band's lower end.
        min: f64,
        /// The band's upper end.
        max: f64,
    },
    /// A fluid particle came closer to a boundary particle than the penetration threshold.
    BodyPenetrated {
        /// Original id of the fluid particle.
        particle: u32,
        /// Name of the body.
        body: String,
        /// Distance to the nearest boundary particle (m).
        distance: f64,
        /// The threshold (m).
        threshold: f64,
    },
    /// The time step fell below the configured minimum (s).
    TimeStepCollapsed {
        /// The step that would have been taken (s).
        dt: f64,
        /// The configured minimum (s).
        min: f64,
    },
    /// More fluid particles left the domain than the configured fraction allows.
    TooManyParticlesLost {
        /// Particles lost so far.
        lost: usize,
        /// The allowed number.
        allowed: usize,
    },
    /// No fluid particles remain.
    NoFluid,
    /// A pressure solve of the incompressible scheme stopped at its iteration cap with its
    /// error far above its tolerance.
    SolverNotConverged {
        /// Which solve ("constant density", "divergence").
        solver: String,
        /// Iterations taken.
        iterations: u32,
        /// Its final error (fraction of rho0).
        error: f64,
        /// Its tolerance (fraction of rho0).
        tolerance: f64,
    },
}

impl std::fmt::Display for FailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFinite { particle, quantity } => {
                write!(f, "{quantity} of particle {particle} is not finite")
            }
            Self::DensityOutOfBand { particle, density, min, max } => write!(
                f,
                "density {density:.3} kg/m^3 of particle {particle} outside [{min}, {max}]"
            ),
            Self::BodyPenetrated { particle, body, distance, threshold } => write!(
                f,
                "fluid particle {particle} penetrated body `{body}`: {distance:.3e} m < {threshold:.3e} m"
            ),
            Self::TimeStepCollapsed { dt, min } => {
                write!(f, "time step {dt:.3e} s fell below the minimum {min:.3e} s")
            }
            Self::TooManyParticlesLost { lost, allowed } => {
                write!(f, "{lost} fluid particles left the domain (allowed {allowed})")
            }
            Self::NoFluid => write!(f, "no fluid particles remain"),
            Self::SolverNotConverged { solver, iterations, error, tolerance } => write!(
                f,
                "the {solver} solve did not converge: error {:.3} % of rho0 after {iterations} iterations (tolerance {:.3} %)",
                100.0 * error,
                100.0 * tolerance
            ),
        }
    }
}

/// Something worth reporting that did not stop the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Event {
    /// Fluid particles left the domain this step and were removed.
    ParticlesLost {
        /// Simulated time (s).
        time: f64,
        /// Step number.
        step: u64,
        /// How many left this step.
        count: usize,
        /// Original id of the first one.
        first_particle: u32,
    },
}
