//! What the live cell needs of a robot controller, for either protocol: HSES
//! ([`nx100::client::Client`]) or the NX100's Ethernet Server ([`nx100::es_client::EsClient`]).
//! Poses are TCP poses in the controller's base frame (m, rad); moves are linear and absolute.

use cellctl_runtime::cell::Pose;
use nx100::client::Client;
use nx100::es_client::EsClient;
use nx100::pose::{mm_deg_from_pose, pose_from_mm_deg};
use nx100::reply::Status;

use crate::livecell::VACUUM_IO_BYTE;

/// A robot-link error, its source kept.
pub type LinkError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// A controller the live cell commands.
pub trait RobotLink {
    /// The controller's address, for messages.
    fn describe(&self) -> String;
    /// The status words (HSES 0x72 / ES RSTATS).
    fn status(&mut self) -> Result<Status, LinkError>;
    /// Servo power.
    fn servo(&mut self, on: bool) -> Result<(), LinkError>;
    /// Command hold.
    fn hold(&mut self, on: bool) -> Result<(), LinkError>;
    /// The measured TCP in the base frame.
    fn measured_tcp(&mut self) -> Result<Pose, LinkError>;
    /// A linear move of the TCP to `pose` at `speed_mm_s` (base frame, absolute).
    fn move_linear(&mut self, pose: &Pose, speed_mm_s: f64) -> Result<(), LinkError>;
    /// The vacuum valve (network input byte 2701 bit 0).
    fn set_vacuum(&mut self, on: bool) -> Result<(), LinkError>;
}

fn out_of_range(pose: &Pose, speed: f64) -> LinkError {
    format!(
        "move to {:?} at {speed} mm/s: out of range",
        mm_deg_from_pose(pose)
    )
    .into()
}

impl RobotLink for Client {
    fn describe(&self) -> String {
        format!("HSES {}", self.robot_addr())
    }
    fn status(&mut self) -> Result<Status, LinkError> {
        Ok(Client::status(self)?)
    }
    fn servo(&mut self, on: bool) -> Result<(), LinkError> {
        Ok(Client::servo(self, on)?)
    }
    fn hold(&mut self, on: bool) -> Result<(), LinkError> {
        Ok(Client::hold(self, on)?)
    }
    fn measured_tcp(&mut self) -> Result<Pose, LinkError> {
        Ok(crate::livecell::pose_of(&self.position(true)?))
    }
    fn move_linear(&mut self, pose: &Pose, speed_mm_s: f64) -> Result<(), LinkError> {
        let m = nx100::command::MoveCartesian::base_mm_deg(
            &mm_deg_from_pose(pose),
            speed_mm_s,
            false,
            false,
        )
        .ok_or_else(|| out_of_range(pose, speed_mm_s))?;
        Ok(self.move_cartesian(m)?)
    }
    fn set_vacuum(&mut self, on: bool) -> Result<(), LinkError> {
        Ok(self.write_io(VACUUM_IO_BYTE, u8::from(on))?)
    }
}

impl RobotLink for EsClient {
    fn describe(&self) -> String {
        format!("Ethernet Server {}", self.addr())
    }
    fn status(&mut self) -> Result<Status, LinkError> {
        Ok(EsClient::status(self)?)
    }
    fn servo(&mut self, on: bool) -> Result<(), LinkError> {
        Ok(EsClient::servo(self, on)?)
    }
    fn hold(&mut self, on: bool) -> Result<(), LinkError> {
        Ok(EsClient::hold(self, on)?)
    }
    fn measured_tcp(&mut self) -> Result<Pose, LinkError> {
        let (p, _) = self.position()?;
        Ok(pose_from_mm_deg(&p))
    }
    fn move_linear(&mut self, pose: &Pose, speed_mm_s: f64) -> Result<(), LinkError> {
        if !(speed_mm_s.is_finite() && speed_mm_s > 0.0) {
            return Err(out_of_range(pose, speed_mm_s));
        }
        Ok(self.move_to(&mm_deg_from_pose(pose), speed_mm_s, false, 0)?)
    }
    fn set_vacuum(&mut self, on: bool) -> Result<(), LinkError> {
        Ok(self.write_io(VACUUM_IO_BYTE, u8::from(on))?)
    }
}
