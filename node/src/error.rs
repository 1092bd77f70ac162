//! The node's one error type.

use std::path::PathBuf;

/// Every way the node can fail. Variants carry the file, field or topic involved so that the
/// CLI can report them without string parsing.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },

    /// A node config file is not valid TOML or does not match the schema.
    #[error("{file}: {message}")]
    ConfigSyntax {
        /// The config file.
        file: String,
        /// The parser's message (names the field and line).
        message: String,
    },

    /// A config value is out of range or inconsistent with the scene.
    #[error("{file}: field `{field}` = {value}: {allowed}")]
    ConfigValue {
        /// The config file.
        file: String,
        /// Dotted path of the field, e.g. `command.max_rpm`.
        field: String,
        /// The offending value.
        value: String,
        /// What is allowed.
        allowed: String,
    },

    /// The solver rejected the scene or failed while running.
    #[error(transparent)]
    Solver(#[from] pumpsph_core::SolverError),

    /// Lockstep mode waited longer than the configured timeout for the controller.
    #[error(
        "lockstep timeout: no speed command on {topic} within {timeout_s} s (wall clock) after \
         the state for t = {sim_time:.6} s was published; the plant stopped"
    )]
    LockstepTimeout {
        /// The command topic waited on.
        topic: String,
        /// Simulated time of the state awaiting an answer.
        sim_time: f64,
        /// The configured timeout (wall seconds).
        timeout_s: f64,
    },

    /// The MCAP library reported an error.
    #[error("MCAP {path}: {source}")]
    Mcap {
        /// The recording.
        path: PathBuf,
        /// The library error.
        #[source]
        source: mcap::McapError,
    },

    /// A recording holds something the node cannot interpret.
    #[error("{path}: {reason}")]
    Recording {
        /// The recording.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },

    /// A ROS 2 (DDS) entity could not be created or used.
    #[error("ROS 2: {0}")]
    Ros2(String),

    /// A Zenoh session, publisher or subscriber could not be created or used.
    #[error("Zenoh: {0}")]
    Zenoh(String),

    /// A plot could not be drawn.
    #[error("plot {path}: {reason}")]
    Plot {
        /// The output file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },

    /// An internal channel or thread ended unexpectedly.
    #[error("internal: {0}")]
    Internal(String),
}

impl NodeError {
    /// Shorthand for [`NodeError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), source }
    }

    /// Shorthand for [`NodeError::Mcap`].
    pub fn mcap(path: impl Into<PathBuf>, source: mcap::McapError) -> Self {
        Self::Mcap { path: path.into(), source }
    }
}

/// Result alias of the node.
pub type Result<T, E = NodeError> = std::result::Result<T, E>;
