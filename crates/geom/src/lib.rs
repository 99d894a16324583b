//! The pose and the solid primitives every cellctl crate shares, so that the planner, the robot
//! protocol, the runtime and the simulator speak of one type each (nalgebra only; no other
//! dependency, so the smallest crate can use it).

#![forbid(unsafe_code)]

/// A rigid transform: a frame's pose in its parent (SI units: metres, radians).
pub type Pose = nalgebra::Isometry3<f64>;

/// A solid primitive, centred on its pose; a cylinder's axis is its local Z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// A box of these edge lengths (m).
    Box {
        /// x, y, z edge lengths.
        size_m: [f64; 3],
    },
    /// A cylinder.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Height (m).
        height_m: f64,
    },
}
