//! The robot's position servo behind its command link: a transport delay, then either a streaming
//! interpolator (each new setpoint replaces the one in progress: taken on the controller's
//! interpolation cycle and reached linearly over one cycle, followed by a first-order lag) or a move-and-wait executor (one move at a
//! time with the controller's acceleration and speed limits; "running" stays set until the move has
//! settled in position, and a move sent while running is refused, as a controller answers a busy
//! request).

use std::collections::VecDeque;

use nalgebra::Translation3;

use crate::scene::{MoveProfile, ServoConfig, ServoMotion};
use crate::Pose;

/// A move accepted by a move-and-wait servo.
#[derive(Debug, Clone, Copy)]
struct Move {
    /// When the controller starts executing it (s).
    start_s: f64,
    target: Pose,
    /// Set when the move starts: the pose it started from, its length (m) and duration (s).
    from: Option<(Pose, f64, f64)>,
}

/// Delay line + interpolator/executor + lag.
#[derive(Debug, Clone)]
pub struct Servo {
    cfg: ServoConfig,
    queue: VecDeque<(f64, Pose)>,
    /// Interpolation of a streaming servo: from `from` at `from_t_s` to `target` over one cycle.
    from: Pose,
    from_t_s: f64,
    target: Pose,
    pose: Pose,
    alpha: f64,
    /// Next interpolation instant of a streaming servo (s).
    next_cycle_s: f64,
    current: Option<Move>,
    /// A move-and-wait servo is running until this time (s).
    busy_until_s: f64,
    refused: u64,
}

/// Rotation travel counted as this many metres per radian when timing a move (a 0.1 m lever).
const ROTATION_LEVER_M: f64 = 0.1;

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
            from: start,
            from_t_s: 0.0,
            target: start,
            pose: start,
            alpha,
            next_cycle_s: 0.0,
            current: None,
            busy_until_s: f64::NEG_INFINITY,
            refused: 0,
        }
    }

    /// A command issued at `t_s` reaches the controller at `t_s + delay`. A move-and-wait servo
    /// refuses it (returns false) while it is running.
    pub fn command(&mut self, t_s: f64, pose: Pose) -> bool {
        match self.cfg.motion {
            ServoMotion::Replace => {
                self.queue.push_back((t_s + self.cfg.delay_s, pose));
                true
            }
            ServoMotion::MoveAndWait(_) => {
                if self.running(t_s) {
                    self.refused += 1;
                    return false;
                }
                let start_s = t_s + self.cfg.delay_s;
                self.current = Some(Move {
                    start_s,
                    target: pose,
                    from: None,
                });
                // Running from the moment the move is accepted until it has settled.
                self.busy_until_s = f64::INFINITY;
                true
            }
        }
    }

    /// Whether a move-and-wait servo is running at `t_s` (always false for a streaming one).
    pub fn running(&self, t_s: f64) -> bool {
        match self.cfg.motion {
            ServoMotion::Replace => false,
            ServoMotion::MoveAndWait(_) => t_s + 1e-9 < self.busy_until_s,
        }
    }

    /// Moves refused because the servo was running.
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// Advances to time `t_s` by one step; returns the new pose.
    pub fn step(&mut self, t_s: f64) -> Pose {
        match self.cfg.motion {
            ServoMotion::Replace => self.step_stream(t_s),
            ServoMotion::MoveAndWait(p) => self.step_move(t_s, p),
        }
    }

    fn step_stream(&mut self, t_s: f64) -> Pose {
        // Half a step of tolerance so a delay that is a whole number of steps is exact.
        let cycle = self.cfg.command_period_s;
        if cycle <= 0.0 || t_s + 1e-9 >= self.next_cycle_s {
            let mut newest = None;
            while let Some(&(due, p)) = self.queue.front() {
                if due > t_s + 1e-9 {
                    break;
                }
                newest = Some(p);
                self.queue.pop_front();
            }
            if let Some(p) = newest {
                // The interpolator moves from where its setpoint is now to the new one over one
                // cycle (a first-order hold), so the setpoint's velocity has no jumps.
                self.from = self.setpoint(t_s);
                self.target = p;
                self.from_t_s = t_s;
            }
            if cycle > 0.0 {
                while self.next_cycle_s <= t_s + 1e-9 {
                    self.next_cycle_s += cycle;
                }
            }
        }
        let sp = self.setpoint(t_s);
        let v = self.pose.translation.vector
            + (sp.translation.vector - self.pose.translation.vector) * self.alpha;
        let r = self
            .pose
            .rotation
            .try_slerp(&sp.rotation, self.alpha, 1e-12)
            .unwrap_or(sp.rotation);
        self.pose = Pose::from_parts(Translation3::from(v), r);
        self.pose
    }

    /// The interpolator's setpoint at `t_s`.
    fn setpoint(&self, t_s: f64) -> Pose {
        let cycle = self.cfg.command_period_s;
        let s = if cycle > 0.0 {
            ((t_s - self.from_t_s) / cycle).clamp(0.0, 1.0)
        } else {
            1.0
        };
        if s >= 1.0 {
            return self.target;
        }
        blend(&self.from, &self.target, s)
    }

    fn step_move(&mut self, t_s: f64, p: MoveProfile) -> Pose {
        let Some(mut m) = self.current else {
            return self.pose;
        };
        if t_s + 1e-9 < m.start_s {
            return self.pose;
        }
        let (from, length_m, duration_s) = match m.from {
            Some(f) => f,
            None => {
                let d = (m.target.translation.vector - self.pose.translation.vector).norm();
                let a = self.pose.rotation.angle_to(&m.target.rotation) * ROTATION_LEVER_M;
                let length = d.max(a);
                let f = (self.pose, length, p.duration_s(length));
                m.from = Some(f);
                f
            }
        };
        let t = t_s - m.start_s;
        if t >= duration_s {
            self.pose = m.target;
            self.current = None;
            self.busy_until_s = m.start_s + duration_s + p.settle_s;
        } else {
            let s = if length_m > 0.0 {
                p.distance_at(length_m, t) / length_m
            } else {
                1.0
            };
            self.pose = blend(&from, &m.target, s);
            self.current = Some(m);
        }
        self.pose
    }

    /// The servo's current pose (what the robot's encoders report).
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Commands received but not yet applied.
    pub fn in_flight(&self) -> usize {
        self.queue.len() + usize::from(self.current.is_some())
    }
}

/// The pose a fraction `s` of the way from `a` to `b` (lerp and slerp); for antipodal rotations,
/// which have no unique slerp, the rotation of `b`.
fn blend(a: &Pose, b: &Pose, s: f64) -> Pose {
    a.try_lerp_slerp(b, s, 1e-12).unwrap_or_else(|| {
        Pose::from_parts(
            Translation3::from(a.translation.vector.lerp(&b.translation.vector, s)),
            b.rotation,
        )
    })
}

impl MoveProfile {
    /// Time a move of `length_m` takes with this profile's acceleration and speed (s): a
    /// trapezoidal velocity profile, triangular when the move is too short to reach the speed.
    pub fn duration_s(&self, length_m: f64) -> f64 {
        let (a, v) = (self.accel_m_s2, self.speed_m_s);
        if length_m <= 0.0 {
            0.0
        } else if length_m <= v * v / a {
            2.0 * (length_m / a).sqrt()
        } else {
            length_m / v + v / a
        }
    }

    /// Distance covered `t_s` after the start of a move of `length_m` (m).
    pub fn distance_at(&self, length_m: f64, t_s: f64) -> f64 {
        let (a, v) = (self.accel_m_s2, self.speed_m_s);
        let total = self.duration_s(length_m);
        if t_s >= total {
            return length_m;
        }
        let t_acc = if length_m <= v * v / a {
            0.5 * total
        } else {
            v / a
        };
        let v_peak = a * t_acc;
        if t_s < t_acc {
            0.5 * a * t_s * t_s
        } else if t_s <= total - t_acc {
            0.5 * a * t_acc * t_acc + v_peak * (t_s - t_acc)
        } else {
            let r = total - t_s;
            length_m - 0.5 * a * r * r
        }
    }
}
