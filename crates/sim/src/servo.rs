//! The robot's position servo: a transport delay (the command link) then a first-order lag per
//! coordinate (translation; rotation by slerp).

use std::collections::VecDeque;

use nalgebra::Translation3;

use crate::scene::ServoConfig;
use crate::Pose;

/// Delay line + first-order lag.
#[derive(Debug, Clone)]
pub struct Servo {
    cfg: ServoConfig,
    queue: VecDeque<(f64, Pose)>,
    target: Pose,
    pose: Pose,
    alpha: f64,
}

impl Servo {
    /// A servo at rest at `start`, stepping every `dt_s`.
    pub fn new(cfg: ServoConfig, start: Pose, dt_s: f64) -> Servo {
        let alpha = if cfg.lag_s > 0.0 {
            1.0 - (-dt_s / cfg.lag_s).exp()
        } else {
            1.0
        };
        Servo {
            cfg,
            queue: VecDeque::new(),
            target: start,
            pose: start,
            alpha,
        }
    }

    /// A command issued at `t_s` reaches the servo at `t_s + delay`.
    pub fn command(&mut self, t_s: f64, pose: Pose) {
        self.queue.push_back((t_s + self.cfg.delay_s, pose));
    }

    /// Advances to time `t_s` by one step; returns the new pose.
    pub fn step(&mut self, t_s: f64) -> Pose {
        // Half a step of tolerance so a delay that is a whole number of steps is exact.
        while let Some(&(due, p)) = self.queue.front() {
            if due > t_s + 1e-9 {
                break;
            }
            self.target = p;
            self.queue.pop_front();
        }
        let v = self.pose.translation.vector
            + (self.target.translation.vector - self.pose.translation.vector) * self.alpha;
        let r = self
            .pose
            .rotation
            .try_slerp(&self.target.rotation, self.alpha, 1e-12)
            .unwrap_or(self.target.rotation);
        self.pose = Pose::from_parts(Translation3::from(v), r);
        self.pose
    }

    /// The servo's current pose (what the robot's encoders report).
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Commands received but not yet applied.
    pub fn in_flight(&self) -> usize {
        self.queue.len()
    }
}
