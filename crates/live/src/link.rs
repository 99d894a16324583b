//! What the live cell needs of a robot controller, on top of [`nx100::robot::Robot`] (HSES or the
//! NX100's Ethernet Server, whichever reaches it): the TCP as a pose in metres and radians, a
//! linear absolute move to a pose, the vacuum valve.

use cellctl_runtime::cell::Pose;
use nx100::pose::{mm_deg_from_pose, pose_from_mm_deg};
pub use nx100::robot::{Robot, RobotError};

use cellctl_runtime::config::Io;

/// A robot-link error.
pub type LinkError = RobotError;

/// The live cell's view of a [`Robot`]: poses in the base frame (m, rad).
pub trait RobotLink: Robot {
    /// The measured TCP in the base frame.
    fn measured_tcp(&mut self) -> Result<Pose, LinkError> {
        Ok(pose_from_mm_deg(&self.tcp_mm_deg()?.0))
    }
    /// A linear move of the TCP to `pose` at `speed_mm_s` (base frame, absolute).
    fn move_linear(&mut self, pose: &Pose, speed_mm_s: f64) -> Result<(), LinkError> {
        self.move_to(&mm_deg_from_pose(pose), speed_mm_s, false)
    }
    /// The vacuum valve, wired as `io` says (a network input byte and bit; by default byte 2701
    /// bit 0).
    fn set_vacuum(&mut self, io: &Io, on: bool) -> Result<(), LinkError> {
        self.write_io(io.vacuum_byte, io.vacuum_value(on))
    }
}

impl<R: Robot + ?Sized> RobotLink for R {}
