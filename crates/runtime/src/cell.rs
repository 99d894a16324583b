//! The seam between the runtime and the world: a simulated plant or the live cell.
//!
//! Frames and signs (documented once, used everywhere):
//! - Poses are TCP poses in the robot base frame (right-handed, Z up), SI units.
//! - The F/T sensor frame has the tool's axes (Z out of the flange) and its origin on the flange.
//! - A raw [`WrenchSample`] follows the usual F/T-sensor convention: it is the external load acting on
//!   the tool, in the sensor frame. A tool hanging straight down reads +m·g on Fz; pushing the tool
//!   tip against a surface below reads negative Fz.
//! - The controller works on the *contact wrench* (see [`crate::conditioning`]): the wrench the tool
//!   applies to its environment after tare and gravity compensation. Pressing down with 5 N is
//!   Fz = +5 N, so e = f_d − f_a > 0 asks for more pressure and a positive correction moves the TCP
//!   along +axis of the sensor frame, which increases the contact force.

use nalgebra::Isometry3;

/// A TCP pose in the robot base frame.
pub type Pose = Isometry3<f64>;

/// One raw F/T sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchSample {
    /// Sensor sequence number (increments per sample; gaps mean lost samples).
    pub seq: u64,
    /// Sample time, ns on the run's clock.
    pub t_ns: u64,
    /// Fx Fy Fz (N), Mx My Mz (N·m): the external load on the tool, in the sensor frame.
    pub wrench: [f64; 6],
}

/// What the runtime drives each base tick.
pub trait Cell {
    /// Advances the cell to base tick `tick` (a simulated plant integrates `dt_s`; hardware polls).
    fn tick(&mut self, tick: u64, dt_s: f64) -> crate::Result<()>;
    /// The newest sensor sample since the last call, if any.
    fn latest_wrench(&mut self) -> Option<WrenchSample>;
    /// The measured TCP pose.
    fn measured_tcp(&self) -> Pose;
    /// Commands the TCP to `pose`; `seq` identifies the command for acknowledgement.
    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> crate::Result<()>;
    /// Highest command sequence number the robot has acknowledged.
    fn acked_seq(&self) -> Option<u64>;
    /// Sets a digital output (e.g. the vacuum valve).
    fn set_output(&mut self, output: u16, on: bool) -> crate::Result<()>;
}
