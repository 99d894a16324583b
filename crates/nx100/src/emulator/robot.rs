//! The emulator's robot: a trait so that any motion model (a point here; an arm's kinematics from
//! cadpath, the rapier plant from the lab — handed in from above) can stand behind the HSES state
//! machine.

use crate::hses::units::Speed;
pub use crate::pose::{cartesian_pulses, mm_deg_from_pose, pose_from_mm_deg};

/// How the tool moves to the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoveKind {
    /// Joint interpolation (MOVJ, 0x8A/0x8B instance 1).
    Joint,
    /// Straight line of the TCP (MOVL, instance 2/3).
    Linear,
}

/// A motion target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MoveTarget {
    /// Flange pose in the robot base frame: X Y Z (mm), Rx Ry Rz (degrees, fixed axes X, Y, Z).
    Cartesian([f64; 6]),
    /// Axis positions in encoder pulses.
    Pulse([i32; 8]),
}

/// One commanded motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveSpec {
    /// Interpolation.
    pub kind: MoveKind,
    /// Target.
    pub target: MoveTarget,
    /// Speed as commanded.
    pub speed: Speed,
    /// A job's move step, which a controller runs from rest to rest at its acceleration: a robot
    /// model that models acceleration ramps it (the lab's plant does; the point and the arm models
    /// move at the commanded speed either way). An HSES move command (which a streaming client
    /// replaces every cycle) is not ramped.
    pub ramped: bool,
}

/// Why a motion cannot be done.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// No joint solution within the limits.
    #[error("target unreachable: {0}")]
    Unreachable(String),
    /// The speed is zero or not usable for this move.
    #[error("speed not usable: {0}")]
    Speed(String),
}

/// A robot the emulator drives. `step` advances simulated time; the emulator calls it from one
/// thread at a time (it holds the controller lock).
pub trait RobotModel: Send {
    /// A short description for logs.
    fn describe(&self) -> String;
    /// Axis names of the pulse (`cartesian = false`) or cartesian group, as 0x74 reports them.
    fn axis_names(&self, cartesian: bool) -> [&'static str; 8] {
        if cartesian {
            ["X", "Y", "Z", "Rx", "Ry", "Rz", "", ""]
        } else {
            ["S", "L", "U", "R", "B", "T", "", ""]
        }
    }
    /// Flange pose in the base frame: mm and degrees.
    fn cartesian(&self) -> [f64; 6];
    /// Axis positions in pulses.
    fn pulses(&self) -> [i32; 8];
    /// Starts (or replaces) a motion.
    fn start(&mut self, m: &MoveSpec) -> Result<(), MotionError>;
    /// Advances by `dt_s` seconds.
    fn step(&mut self, dt_s: f64);
    /// Whether a motion is in progress.
    fn moving(&self) -> bool;
    /// Stops where it is (hold, servo off, alarm).
    fn stop(&mut self);
    /// An I/O byte changed (HSES write or job DOUT): lets a model drive a gripper from an output.
    fn io_changed(&mut self, byte: u16, value: u8) {
        let _ = (byte, value);
    }
    /// A fault that arose during motion (e.g. the path left the workspace), taken once.
    fn take_fault(&mut self) -> Option<String> {
        None
    }
}

/// Nominal maximum TCP speed used for joint-percent speeds on the point robot (mm/s).
pub const POINT_MAX_MM_S: f64 = 1000.0;

fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// A Cartesian point robot: the flange pose moves straight to the target at the commanded
/// speed. Its "pulses" are the pose in 1 µm / 0.0001° steps, so pulse and cartesian reads agree.
#[derive(Debug, Clone)]
pub struct PointRobot {
    pose: [f64; 6],
    from: [f64; 6],
    delta: [f64; 6],
    duration_s: f64,
    t_s: f64,
}

impl PointRobot {
    /// A point robot at `pose` (mm, degrees).
    pub fn new(pose: [f64; 6]) -> PointRobot {
        PointRobot {
            pose,
            from: pose,
            delta: [0.0; 6],
            duration_s: 0.0,
            t_s: 0.0,
        }
    }
}

/// The TCP speed a move's speed asks for (mm/s); a joint speed as a share of the point robot's
/// maximum.
pub fn linear_speed_mm_s(speed: Speed) -> Result<f64, MotionError> {
    let v = match speed {
        Speed::LinearTenthMmS(v) => v as f64 / 10.0,
        Speed::JointHundredthPct(p) => p as f64 / 10_000.0 * POINT_MAX_MM_S,
        // Orientation speed: the translation follows at the nominal maximum.
        Speed::RotationTenthDegS(_) => POINT_MAX_MM_S,
    };
    if v > 0.0 {
        Ok(v)
    } else {
        Err(MotionError::Speed("speed 0".into()))
    }
}

/// The orientation speed a move's speed asks for (deg/s).
pub fn rotation_speed_deg_s(speed: Speed) -> f64 {
    match speed {
        Speed::RotationTenthDegS(v) if v > 0 => v as f64 / 10.0,
        Speed::JointHundredthPct(p) => (p as f64 / 10_000.0 * 180.0).max(1e-3),
        _ => 180.0,
    }
}

impl RobotModel for PointRobot {
    fn describe(&self) -> String {
        "cartesian point robot".into()
    }
    fn cartesian(&self) -> [f64; 6] {
        self.pose
    }
    fn pulses(&self) -> [i32; 8] {
        cartesian_pulses(&self.pose)
    }
    fn start(&mut self, m: &MoveSpec) -> Result<(), MotionError> {
        let target = match m.target {
            MoveTarget::Cartesian(t) => t,
            MoveTarget::Pulse(p) => {
                std::array::from_fn(|i| p[i] as f64 / if i < 3 { 1000.0 } else { 10_000.0 })
            }
        };
        let v = linear_speed_mm_s(m.speed)?;
        let vr = rotation_speed_deg_s(m.speed);
        let mut delta = [0.0; 6];
        for i in 0..6 {
            delta[i] = if i < 3 {
                target[i] - self.pose[i]
            } else {
                wrap_deg(target[i] - self.pose[i])
            };
        }
        let dist = (delta[0].powi(2) + delta[1].powi(2) + delta[2].powi(2)).sqrt();
        let ang = delta[3..].iter().fold(0.0f64, |a, d| a.max(d.abs()));
        self.from = self.pose;
        self.delta = delta;
        self.duration_s = (dist / v).max(ang / vr);
        self.t_s = 0.0;
        if self.duration_s == 0.0 {
            self.pose = target;
        }
        Ok(())
    }
    fn step(&mut self, dt_s: f64) {
        if !self.moving() {
            return;
        }
        self.t_s = (self.t_s + dt_s).min(self.duration_s);
        let s = self.t_s / self.duration_s;
        for i in 0..6 {
            self.pose[i] = self.from[i] + self.delta[i] * s;
            if i >= 3 {
                self.pose[i] = wrap_deg(self.pose[i]);
            }
        }
    }
    fn moving(&self) -> bool {
        self.t_s < self.duration_s
    }
    fn stop(&mut self) {
        self.duration_s = self.t_s;
    }
}
