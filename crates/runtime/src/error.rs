//! The runtime's error type.

use std::path::PathBuf;

/// Errors of the runtime: configuration, the recorder and logs, and the cell it drives.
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
    /// The cell (plant or robot link) failed.
    #[error("cell: {message}")]
    Cell {
        /// What failed, and where.
        message: String,
        /// The underlying error (robot link, sensor stream, physics), when there is one.
        #[source]
        source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
    },
}

/// Result alias for this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A cell error without an underlying error.
    pub fn cell(message: impl Into<String>) -> Error {
        Error::Cell {
            message: message.into(),
            source: None,
        }
    }

    /// A cell error caused by `source`.
    pub fn cell_from(
        message: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Error {
        Error::Cell {
            message: message.into(),
            source: Some(Box::new(source)),
        }
    }

    /// A file error.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// `e` and its sources, joined by ": " (for messages that are kept as text, like a run's outcome).
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut next = e.source();
    while let Some(cause) = next {
        s.push_str(": ");
        s.push_str(&cause.to_string());
        next = cause.source();
    }
    s
}
