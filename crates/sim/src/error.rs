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
    /// The bellows was compressed past its stroke: the tool model's stop did not hold, so the
    /// plant's answer would not be the tool's.
    #[error(
        "plant invariant broken at t = {time_s} s: bellows compressed {:.3} mm, its stroke is {:.3} mm (+{:.3} mm solver tolerance)",
        compression_m * 1e3, stroke_m * 1e3, tolerance_m * 1e3
    )]
    StrokeExceeded {
        /// Simulated time.
        time_s: f64,
        /// The compression (m).
        compression_m: f64,
        /// The bellows' stroke (m).
        stroke_m: f64,
        /// The solver's allowance past it (m).
        tolerance_m: f64,
    },
}
