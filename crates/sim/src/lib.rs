//! The simulated robot cell: a rapier (f64) plant the runtime drives when no robot is attached.
//!
//! - The **flange** is a kinematic body that follows the commanded TCP pose through a transport delay
//!   and a first-order servo lag ([`ServoConfig`]), like an industrial position-controlled arm.
//! - The **F/T sensor** is a stiff 6-axis spring-damper joint between the flange and the gripper (a
//!   dynamic body). The reading is the spring's force on the gripper, reported in the usual sensor
//!   convention (external load on the tool, sensor frame; a tool hanging down reads +m·g on Fz), with
//!   configurable bias, Gaussian noise and quantisation. It is *not* read from the obstacle's contact.
//! - The **suction gripper** grasps a cup with a stiff spring joint when the vacuum is on and a cup's top
//!   centre is within reach and aligned; the grasp breaks above the pull, shear or peel limit and is
//!   released when the vacuum goes off.
//! - **Compliant obstacles** (the hammer, a wall) are dynamic bodies on a prismatic joint whose
//!   force-based motor is a spring-damper of the scenario's stiffness to a fixed base, so the
//!   environment stiffness is exact and spans decades without touching the contact solver. Contacts
//!   themselves are made nearly rigid (see [`PlantConfig::contact_natural_frequency_hz`]).
//!
//! Why f64: at 10⁶ N/m a 5 N contact deflects the obstacle by 5 µm; in f32 at 1 m from the origin a
//! position resolves only ~0.1 µm and spring forces computed from pose differences pick up ~0.1 N of
//! rounding noise. The test `f64_resolves_micrometre_deflections` pins this.
//!
//! Step: one physics step per sensor sample, 1/8000 s by default; the joint springs are integrated
//! implicitly by rapier, so the stiffest setting (10⁶ N/m environment, 10⁷ N/m sensor) is stable at
//! that step (tested in `tests/physics.rs`).
//!
//! Frames: the world frame is the cell's, Z up, metres. Poses at this crate's boundary are nalgebra
//! `Isometry3<f64>`; rapier's glam types stay inside.

mod convert;
mod error;
mod layout;
mod plant;
mod scene;
mod servo;

pub use error::SimError;
pub use plant::{BodyKind, BodyView, Plant, SplitMix64, WrenchReading, STROKE_TOLERANCE_M};
pub use scene::{
    Bellows, CupSpec, Mount, MoveProfile, ObstacleShape, ObstacleSpec, PlantConfig, SensorConfig,
    ServoConfig, ServoMotion, SuctionConfig, TableSpec, ToolSpec,
};
pub use servo::Servo;

/// A pose in the cell, and a body's solid: the workspace's one type each.
pub use cellctl_geom::{Pose, Solid};
