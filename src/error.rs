//! The root crate's error type.

use std::path::PathBuf;

/// Errors of the runtime, recorder, reports and plots.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A configuration file or string was not valid TOML for the expected structure.
    #[error("{path}: {message}")]
    Config {
        /// Where the configuration came from.
        path: String,
        /// What was wrong (includes the field name).
        message: String,
    },
    /// A configuration value is out of its allowed range.
    #[error("config field `{field}` = {value}: expected {expected}")]
    ConfigValue {
        /// Dotted field name.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// The controller crate rejected a value.
    #[error("controller: {0}")]
    Fuzzy(#[from] fuzzy_pi::FuzzyError),
    /// Writing or reading an MCAP log failed.
    #[error("{path}: MCAP: {message}")]
    Mcap {
        /// The log file.
        path: PathBuf,
        /// The decoder's or encoder's message.
        message: String,
    },
    /// A log was readable but lacks something a report needs.
    #[error("{path}: {message}")]
    Log {
        /// The log file.
        path: PathBuf,
        /// What is missing or malformed (channel, message index).
        message: String,
    },
    /// The sensor stream (iceoryx2) failed.
    #[error("sensor stream `{service}`: {message}")]
    Stream {
        /// Service name.
        service: String,
        /// What failed.
        message: String,
    },
    /// The cell (plant or robot link) failed.
    #[error("cell: {message}")]
    Cell {
        /// What failed.
        message: String,
    },
    /// Drawing a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// The PNG being drawn.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Result alias for this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}
