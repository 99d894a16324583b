//! The live cell's error type.

use std::path::PathBuf;

/// Errors of the live cell's I/O.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The runtime failed (configuration, log, force loop).
    #[error(transparent)]
    Runtime(#[from] cellctl_runtime::Error),
    /// The task could not be planned (the planner's error as it said it).
    #[error(transparent)]
    Plan(cellctl_runtime::task::PlanError),
    /// The robot link failed or the controller refused.
    #[error("robot: {0}")]
    Robot(#[from] nx100::hses::client::ClientError),
    /// The sensor stream (iceoryx2) failed.
    #[error("sensor stream `{service}`: {message}")]
    Stream {
        /// Service name.
        service: String,
        /// What failed.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The Net F/T sensor failed.
    #[error(transparent)]
    NetFt(#[from] crate::netft::NetFtError),
    /// Measuring the robot link failed.
    #[error(transparent)]
    Probe(#[from] crate::probe::ProbeError),
    /// A recorded run cannot be replayed.
    #[error("{path}: {message}")]
    Replay {
        /// The log.
        path: PathBuf,
        /// What is wrong (channel, message index).
        message: String,
    },
    /// An argument is out of its range, or the cell is not in a state to start.
    #[error("{what}: expected {expected}")]
    Invalid {
        /// The argument and its value, or the state found.
        what: String,
        /// What is needed.
        expected: String,
    },
    /// Something did not happen within its deadline.
    #[error("{what} (waited {waited_s} s)")]
    Timeout {
        /// What was waited for.
        what: String,
        /// How long.
        waited_s: f64,
    },
}

/// Result alias for this crate.
pub type Result<T> = std::result::Result<T, Error>;
