//! A six-axis arm as the emulated controller's robot (`nx100::emulator::RobotModel`): the
//! kinematics of a URDF behind `cellctl emulate --robot hp6|URDF`. Here, not in nx100, so that the
//! protocol crate needs no CAD.

use nalgebra::{Translation3, Vector3};
use nx100::emulator::robot::{linear_speed_mm_s, rotation_speed_deg_s};
use nx100::emulator::{MotionError, MoveKind, MoveSpec, MoveTarget, RobotModel};
use nx100::hses::units::Speed;
use nx100::pose::{mm_deg_from_pose, pose_from_mm_deg};

use crate::{Joints, Kinematics, Pose};

enum ArmMotion {
    Idle,
    Joint {
        from: Joints,
        to: Joints,
        duration_s: f64,
        t_s: f64,
    },
    Linear {
        from: Pose,
        to: Pose,
        duration_s: f64,
        t_s: f64,
    },
}

/// A six-axis arm (the cadpath kinematics of a URDF): joint moves interpolate the joints, linear
/// moves interpolate the flange pose and solve IK every step. Pulses are joint angles times
/// `pulses_per_deg` (controller parameters that are not public: the default of 1000 pulses per
/// degree is a stand-in, documented as such).
pub struct ArmRobot {
    kin: Kinematics,
    q: Joints,
    /// Pulses per degree of each axis.
    pub pulses_per_deg: [f64; 6],
    motion: ArmMotion,
    fault: Option<String>,
}

impl ArmRobot {
    /// Default pulses per degree (a stand-in; real values come from the controller).
    pub const DEFAULT_PULSES_PER_DEG: f64 = 1000.0;

    /// An arm at joints `q` (radians).
    pub fn new(kin: Kinematics, q: Joints) -> ArmRobot {
        ArmRobot {
            kin,
            q,
            pulses_per_deg: [Self::DEFAULT_PULSES_PER_DEG; 6],
            motion: ArmMotion::Idle,
            fault: None,
        }
    }
    /// Current joints (radians).
    pub fn joints(&self) -> Joints {
        self.q
    }
    fn joint_speeds(&self) -> [f64; 6] {
        std::array::from_fn(|i| self.kin.robot.joints[i].velocity)
    }
}

impl RobotModel for ArmRobot {
    fn describe(&self) -> String {
        format!("6-axis arm `{}`", self.kin.robot.name)
    }
    /// The flange in the controller's robot frame (`docs/jbi.md` §7), as 0x75 reports it.
    fn cartesian(&self) -> [f64; 6] {
        mm_deg_from_pose(&self.kin.robot.to_robot_frame(&self.kin.fk(&self.q)))
    }
    fn pulses(&self) -> [i32; 8] {
        std::array::from_fn(|i| {
            if i < 6 {
                (self.q[i].to_degrees() * self.pulses_per_deg[i]).round() as i32
            } else {
                0
            }
        })
    }
    fn start(&mut self, m: &MoveSpec) -> Result<(), MotionError> {
        let (target_q, target_pose) = match m.target {
            MoveTarget::Cartesian(c) => {
                // Cartesian targets are in the robot frame; the model moves in the URDF's.
                let pose = self.kin.robot.from_robot_frame(&pose_from_mm_deg(&c));
                let q = self
                    .kin
                    .ik(&pose, &self.q)
                    .map_err(|e| MotionError::Unreachable(e.to_string()))?;
                (q, pose)
            }
            MoveTarget::Pulse(p) => {
                let q: Joints =
                    std::array::from_fn(|i| (p[i] as f64 / self.pulses_per_deg[i]).to_radians());
                for (i, j) in self.kin.robot.joints.iter().enumerate() {
                    if q[i] < j.lower - 1e-9 || q[i] > j.upper + 1e-9 {
                        return Err(MotionError::Unreachable(format!(
                            "axis {} at {:.3}° is outside [{:.3}°, {:.3}°]",
                            i + 1,
                            q[i].to_degrees(),
                            j.lower.to_degrees(),
                            j.upper.to_degrees()
                        )));
                    }
                }
                (q, self.kin.fk(&q))
            }
        };
        let vmax = self.joint_speeds();
        let joint_time = |frac: f64| -> f64 {
            (0..6).fold(0.0f64, |t, i| {
                t.max((target_q[i] - self.q[i]).abs() / (vmax[i] * frac))
            })
        };
        let here = self.kin.fk(&self.q);
        let dist_mm = (target_pose.translation.vector - here.translation.vector).norm() * 1000.0;
        let ang_deg = here.rotation.angle_to(&target_pose.rotation).to_degrees();
        self.motion = match m.kind {
            MoveKind::Joint => {
                let duration_s = match m.speed {
                    Speed::JointHundredthPct(p) if p > 0 => joint_time(p as f64 / 10_000.0),
                    Speed::JointHundredthPct(_) => {
                        return Err(MotionError::Speed("joint speed 0".into()))
                    }
                    s => (dist_mm / linear_speed_mm_s(s)?)
                        .max(ang_deg / rotation_speed_deg_s(s))
                        .max(joint_time(1.0)),
                };
                ArmMotion::Joint {
                    from: self.q,
                    to: target_q,
                    duration_s,
                    t_s: 0.0,
                }
            }
            MoveKind::Linear => {
                let v = match m.speed {
                    Speed::JointHundredthPct(p) => p as f64 / 10_000.0 * 1500.0,
                    s => linear_speed_mm_s(s)?,
                };
                if v <= 0.0 {
                    return Err(MotionError::Speed("speed 0".into()));
                }
                ArmMotion::Linear {
                    from: here,
                    to: target_pose,
                    duration_s: (dist_mm / v)
                        .max(ang_deg / rotation_speed_deg_s(m.speed))
                        .max(joint_time(1.0)),
                    t_s: 0.0,
                }
            }
        };
        Ok(())
    }
    fn step(&mut self, dt_s: f64) {
        match &mut self.motion {
            ArmMotion::Idle => {}
            ArmMotion::Joint {
                from,
                to,
                duration_s,
                t_s,
            } => {
                *t_s = (*t_s + dt_s).min(*duration_s);
                let s = if *duration_s > 0.0 {
                    *t_s / *duration_s
                } else {
                    1.0
                };
                self.q = std::array::from_fn(|i| from[i] + (to[i] - from[i]) * s);
                if s >= 1.0 {
                    self.motion = ArmMotion::Idle;
                }
            }
            ArmMotion::Linear {
                from,
                to,
                duration_s,
                t_s,
            } => {
                *t_s = (*t_s + dt_s).min(*duration_s);
                let s = if *duration_s > 0.0 {
                    *t_s / *duration_s
                } else {
                    1.0
                };
                let tr: Vector3<f64> =
                    from.translation.vector + (to.translation.vector - from.translation.vector) * s;
                let rot = from.rotation.slerp(&to.rotation, s);
                let p = Pose::from_parts(Translation3::from(tr), rot);
                let done = s >= 1.0;
                match self.kin.ik(&p, &self.q) {
                    Ok(q) => self.q = q,
                    Err(e) => {
                        self.fault = Some(format!("linear move left the workspace: {e}"));
                        self.motion = ArmMotion::Idle;
                        return;
                    }
                }
                if done {
                    self.motion = ArmMotion::Idle;
                }
            }
        }
    }
    fn moving(&self) -> bool {
        !matches!(self.motion, ArmMotion::Idle)
    }
    fn stop(&mut self) {
        self.motion = ArmMotion::Idle;
    }
    fn take_fault(&mut self) -> Option<String> {
        self.fault.take()
    }
}

impl std::fmt::Debug for ArmRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmRobot")
            .field("q", &self.q)
            .field("pulses_per_deg", &self.pulses_per_deg)
            .finish_non_exhaustive()
    }
}
