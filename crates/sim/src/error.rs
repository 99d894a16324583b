//! The sim crate's error type.

/// What can go wrong building or running the plant.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scene parameter is out of range.
    #[error("scene parameter `{field}` = {value}: expected {expected}")]
    Parameter {
        /// Dotted field name.
        field: String,
        /// The value given.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// The simulation produced a non-finite state (it diverged).
    #[error("simulation diverged at t = {time_s} s: {what} is not finite")]
    Diverged {
        /// Simulated time.
        time_s: f64,
        /// Which quantity.
        what: &'static str,
    },
}
