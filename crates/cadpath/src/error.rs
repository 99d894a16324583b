//! The cadpath crate's error type.

/// Everything that can go wrong reading a robot, solving its kinematics or handling a job.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CadError {
    /// A file is missing or its contents are not what was expected (mesh or assembly format).
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A cell file is not valid TOML for the cell schema.
    #[error("{path}: {source}")]
    Toml {
        /// The cell file.
        path: String,
        /// The parser's error (names the field and its position).
        #[source]
        source: toml::de::Error,
    },
    /// A value in a cell file outside what it may be.
    #[error("{path}: {field} = {value}: expected {expected}")]
    Field {
        /// The cell file.
        path: String,
        /// The field (`motion.linear_mm_s`, `part[2].xyz_m`).
        field: String,
        /// The value given.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// The cell's parts, roles or pairs do not make a task.
    #[error("cell: {message}")]
    Cell {
        /// What is wrong, naming the part, target or pattern.
        message: String,
    },
    /// The URDF is malformed or not a serial 6R arm.
    #[error("URDF {source_name}: {message}")]
    Urdf {
        /// File name (or "string").
        source_name: String,
        /// What is wrong, naming the joint or link.
        message: String,
    },
    /// A joint value is outside its limits.
    #[error("joint {joint} = {value:.6} rad outside [{min:.6}, {max:.6}]")]
    JointLimit {
        /// Joint name.
        joint: String,
        /// Value (rad).
        value: f64,
        /// Lower limit (rad).
        min: f64,
        /// Upper limit (rad).
        max: f64,
    },
    /// No inverse-kinematics solution within the limits.
    #[error("pose {pose} is unreachable: {reason}")]
    Unreachable {
        /// The pose, in mm and degrees.
        pose: String,
        /// Why.
        reason: String,
    },
    /// The OPW parameters do not reproduce the URDF's forward kinematics.
    #[error("OPW parameters do not fit URDF {robot}: {message}")]
    OpwMismatch {
        /// Robot name.
        robot: String,
        /// Details.
        message: String,
    },
    /// A JBI job is malformed.
    #[error(transparent)]
    Jbi(#[from] nx100::jbi::JbiError),
    /// The swept path collides.
    #[error("move {segment} ({label}) collides at t = {time_s:.3} s: {moving} hits `{obstacle}`")]
    Collision {
        /// Index of the move.
        segment: usize,
        /// What the move does.
        label: String,
        /// Time into the trajectory (s).
        time_s: f64,
        /// `tool` or `held <part>`.
        moving: String,
        /// The part hit.
        obstacle: String,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which value.
        what: String,
    },
}
