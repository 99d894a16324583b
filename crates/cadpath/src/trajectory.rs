//! Time-parameterised trajectories through planned moves, sampled at any rate.
//!
//! Every segment uses minimum-jerk time scaling (zero velocity and acceleration at both ends, so the
//! F/T sensor sees no step in inertial load). Its duration is chosen so the peak speed — 1.875× the
//! mean for this profile — stays within the limit: each joint's speed limit × the job's joint-speed
//! percentage for joint moves, the linear speed for linear moves. Linear segments interpolate the TCP
//! in Cartesian space (slerp for orientation) and solve IK at every sample, closest to the previous.

use nalgebra::Translation3;

use crate::robot::{Joints, Pose};
use crate::{CadError, Kinematics};

/// Peak / mean speed of the minimum-jerk profile.
pub const MIN_JERK_PEAK: f64 = 1.875;

/// One segment of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub enum Segment {
    /// Joint-interpolated move.
    Joint {
        /// Start joints.
        from: Joints,
        /// End joints.
        to: Joints,
    },
    /// Straight TCP line.
    Linear {
        /// Start TCP.
        from: Pose,
        /// End TCP.
        to: Pose,
    },
    /// Standing still (vacuum switching, dwell).
    Dwell {
        /// Joints held.
        at: Joints,
    },
}

/// A timed segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Timed {
    /// The motion.
    pub segment: Segment,
    /// Start time (s).
    pub t0_s: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Vacuum during this segment.
    pub vacuum: bool,
    /// What the segment does (for errors and logs).
    pub label: String,
}

/// One sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajPoint {
    /// Time (s).
    pub t_s: f64,
    /// TCP pose (base frame).
    pub tcp: Pose,
    /// Joints (rad).
    pub joints: Joints,
    /// Vacuum output.
    pub vacuum: bool,
    /// Index of the segment.
    pub segment: usize,
}

/// A trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Segments in order.
    pub segments: Vec<Timed>,
    /// TCP offset from the flange.
    pub tcp_offset: Pose,
}

fn scale(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

impl Trajectory {
    /// Total duration (s).
    pub fn duration_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.t0_s + s.duration_s)
    }

    /// Duration of a joint move within `kin`'s speed limits × `pct` %.
    pub fn joint_duration(kin: &Kinematics, from: &Joints, to: &Joints, pct: f64) -> f64 {
        kin.robot
            .joints
            .iter()
            .zip(from.iter().zip(to))
            .map(|(j, (a, b))| MIN_JERK_PEAK * (a - b).abs() / (j.velocity * pct / 100.0))
            .fold(0.0, f64::max)
    }

    /// Duration of a linear move at `speed_m_s`.
    pub fn linear_duration(from: &Pose, to: &Pose, speed_m_s: f64) -> f64 {
        MIN_JERK_PEAK * (to.translation.vector - from.translation.vector).norm() / speed_m_s
    }

    /// Samples every `1/rate_hz` s from 0 to the end (inclusive), solving IK on linear segments.
    pub fn sample(&self, kin: &Kinematics, rate_hz: f64) -> Result<Vec<TrajPoint>, CadError> {
        let dt = 1.0 / rate_hz.max(1e-3);
        let n = (self.duration_s() / dt).ceil() as usize;
        let mut out = Vec::with_capacity(n + 1);
        let mut seg = 0;
        let mut q_prev = match self.segments.first().map(|s| &s.segment) {
            Some(Segment::Joint { from, .. }) | Some(Segment::Dwell { at: from }) => *from,
            Some(Segment::Linear { from, .. }) => {
                kin.ik(&(from * self.tcp_offset.inverse()), &[0.0; 6])?
            }
            None => return Ok(out),
        };
        for k in 0..=n {
            let t = (k as f64 * dt).min(self.duration_s());
            while seg + 1 < self.segments.len()
                && t > self.segments[seg].t0_s + self.segments[seg].duration_s
            {
                seg += 1;
            }
            let s = &self.segments[seg];
            let u = if s.duration_s > 0.0 {
                scale((t - s.t0_s) / s.duration_s)
            } else {
                1.0
            };
            let (tcp, q) = match &s.segment {
                Segment::Joint { from, to } => {
                    let q: Joints = std::array::from_fn(|i| from[i] + (to[i] - from[i]) * u);
                    (kin.fk(&q) * self.tcp_offset, q)
                }
                Segment::Dwell { at } => (kin.fk(at) * self.tcp_offset, *at),
                Segment::Linear { from, to } => {
                    let tr = from.translation.vector.lerp(&to.translation.vector, u);
                    let rot = from
                        .rotation
                        .try_slerp(&to.rotation, u, 1e-12)
                        .unwrap_or(to.rotation);
                    let tcp = Pose::from_parts(Translation3::from(tr), rot);
                    (tcp, kin.ik(&(tcp * self.tcp_offset.inverse()), &q_prev)?)
                }
            };
            q_prev = q;
            out.push(TrajPoint {
                t_s: t,
                tcp,
                joints: q,
                vacuum: s.vacuum,
                segment: seg,
            });
        }
        Ok(out)
    }
}
