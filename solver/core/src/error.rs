//! The solver's one error type. Every fallible public function returns [`Result`].
//!
//! Variants carry structured fields (file, field, allowed range, time, step, particle) so that
//! the node and the CLI can report them without string parsing.

use std::path::PathBuf;

/// Result alias used throughout the solver.
pub type Result<T, E = SolverError> = std::result::Result<T, E>;

/// Every way the solver can fail. The solver never panics on user input or on a blow-up;
/// it returns one of these.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// A scene file is not valid TOML or does not match the schema (unknown field, wrong type).
    #[error("{file}: {message}")]
    SceneSyntax {
        /// The scene file (or `<string>` when parsed from memory).
        file: String,
        /// The parser's message; it names the field and the line.
        message: String,
    },

    /// A scene value is out of its allowed range or inconsistent with others.
    #[error("{file}: field `{field}` = {value}: {allowed}")]
    SceneValue {
        /// The scene file.
        file: String,
        /// Dotted path of the field, e.g. `numerics.cfl`.
        field: String,
        /// The offending value as written.
        value: String,
        /// What is allowed, e.g. `must be in (0, 1]`.
        allowed: String,
    },

    /// A mesh file (STL or VTK) is malformed or unsupported.
    #[error("{path}: {reason}")]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong, with a line or byte offset where known.
        reason: String,
    },

    /// A checkpoint file is corrupt, truncated, or from an incompatible version.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },

    /// The simulation became invalid (NaN, density out of band, body penetrated, ...).
    #[error("simulation failed at t = {time:.6} s (step {step}): {kind}")]
    Blowup {
        /// Simulated time of the failure.
        time: f64,
        /// Step number of the failure.
        step: u64,
        /// What happened, with the particle involved.
        kind: crate::events::FailureKind,
    },

    /// An API call was given arguments that do not make sense (wrong body id, empty geometry).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}

impl SolverError {
    /// Shorthand for an [`SolverError::Io`] error.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), source }
    }

    /// Shorthand for a [`SolverError::Mesh`] error.
    pub fn mesh(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::Mesh { path: path.into(), reason: reason.into() }
    }
}
