//! The lab's error type.

use std::path::PathBuf;

/// Errors of experiments, reports and plots.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The runtime failed (configuration, log, cell).
    #[error(transparent)]
    Runtime(#[from] cellctl_runtime::Error),
    /// A run's extra sink (the live view) could not be opened.
    #[error("live view: {0}")]
    Sink(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A cell file could not be planned.
    #[error("{path}: {source}")]
    Cad {
        /// The cell file.
        path: PathBuf,
        /// What the planner said.
        #[source]
        source: Box<cadpath::CadError>,
    },
    /// The plan of a cell file lacks what a scenario needs.
    #[error("{path}: {message}")]
    CellPlan {
        /// The cell file.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
    /// The rapier plant rejected its configuration or failed to step.
    #[error("plant: {0}")]
    Plant(#[from] cellsim::SimError),
    /// Drawing a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// The PNG being drawn.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// The planned job did not run on the emulated controller.
    #[error("job {job} on the emulated controller: {message}")]
    Emulated {
        /// The job.
        job: String,
        /// What went wrong.
        message: String,
    },
    /// A study trial's inputs (a JSON object) name an unknown input or give a bad value.
    #[error("{origin}: `{key}`: {message}")]
    TrialInput {
        /// The file (or `-`) the inputs came from.
        origin: String,
        /// The input's name.
        key: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A value given to an experiment is outside its range.
    #[error("{field} = {value}: expected {expected}")]
    Value {
        /// The argument or field.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
}

/// Result alias for this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A file error.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}
