//! The crate's one error type.

use core::fmt;

/// Which input of a controller or inference call was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Signal {
    /// The force/torque error `e`.
    Error,
    /// The normalised error `ē` given to an inference engine.
    NormalisedError,
    /// The normalised change of error `dē` given to an inference engine.
    NormalisedChange,
    /// One axis of a wrench (0 = Fx … 5 = Mz).
    WrenchAxis(u8),
}

/// Everything that can go wrong in this crate. No variant is ever produced by a panic.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum FuzzyError {
    /// An input sample was NaN or infinite. The controller state is left unchanged.
    NonFinite {
        /// Which input.
        signal: Signal,
        /// The offending value.
        value: f64,
    },
    /// A partition's centres are not strictly increasing, not finite, or do not start at −1 and end at +1.
    InvalidPartition {
        /// Index of the first centre that broke the rule.
        index: u8,
        /// Its value.
        value: f64,
    },
    /// A gain is NaN or infinite.
    InvalidGain {
        /// `"kp"`, `"ki"` or `"kx"`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A limit is not finite, negative where it must not be, or `u_min > u_max`.
    InvalidLimit {
        /// `"du_max"`, `"u_min"` or `"u_max"`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A wrench axis index outside 0..6.
    AxisOutOfRange {
        /// The requested index.
        axis: usize,
    },
}

impl fmt::Display for FuzzyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FuzzyError::NonFinite { signal, value } => {
                write!(f, "non-finite input {signal:?} = {value}; expected a finite number")
            }
            FuzzyError::InvalidPartition { index, value } => write!(
                f,
                "invalid membership partition: centre {index} = {value}; expected finite, strictly \
                 increasing centres from -1 to 1"
            ),
            FuzzyError::InvalidGain { name, value } => {
                write!(f, "invalid gain {name} = {value}; expected a finite number")
            }
            FuzzyError::InvalidLimit { name, value } => write!(
                f,
                "invalid limit {name} = {value}; expected finite, du_max >= 0 and u_min <= 0 <= u_max"
            ),
            FuzzyError::AxisOutOfRange { axis } => {
                write!(f, "wrench axis {axis} out of range; expected 0..6 (Fx Fy Fz Mx My Mz)")
            }
        }
    }
}

impl core::error::Error for FuzzyError {}
