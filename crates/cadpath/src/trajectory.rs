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
        self.samples(kin, rate_hz).collect()
    }

    /// The samples of [`sample`](Self::sample) one at a time, without holding them: a checker
    /// or a writer goes through a long trajectory in constant memory. After an error it yields
    /// nothing more.
    pub fn samples<'a>(&'a self, kin: &'a Kinematics, rate_hz: f64) -> Samples<'a> {
        let dt = 1.0 / rate_hz.max(1e-3);
        Samples {
            traj: self,
            kin,
            dt,
            n: (self.duration_s() / dt).ceil() as usize,
            k: 0,
            seg: 0,
            q_prev: None,
            done: self.segments.is_empty(),
        }
    }
}

/// The iterator of [`Trajectory::samples`].
pub struct Samples<'a> {
    traj: &'a Trajectory,
    kin: &'a Kinematics,
    dt: f64,
    n: usize,
    k: usize,
    seg: usize,
    /// The joints of the sample before (the IK's closest-solution reference).
    q_prev: Option<Joints>,
    done: bool,
}

impl std::fmt::Debug for Samples<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Samples")
            .field("next", &self.k)
            .field("last", &self.n)
            .field("segment", &self.seg)
            .finish_non_exhaustive()
    }
}

impl Samples<'_> {
    fn start_joints(&self) -> Result<Joints, CadError> {
        match self.traj.segments.first().map(|s| &s.segment) {
            Some(Segment::Joint { from, .. }) | Some(Segment::Dwell { at: from }) => Ok(*from),
            Some(Segment::Linear { from, .. }) => self
                .kin
                .ik(&(from * self.traj.tcp_offset.inverse()), &[0.0; 6]),
            None => Ok([0.0; 6]),
        }
    }

    fn point(&mut self) -> Result<TrajPoint, CadError> {
        let (traj, kin) = (self.traj, self.kin);
        let q_prev = match self.q_prev {
            Some(q) => q,
            None => self.start_joints()?,
        };
        let t = (self.k as f64 * self.dt).min(traj.duration_s());
        while self.seg + 1 < traj.segments.len()
            && t > traj.segments[self.seg].t0_s + traj.segments[self.seg].duration_s
        {
            self.seg += 1;
        }
        let s = &traj.segments[self.seg];
        let u = if s.duration_s > 0.0 {
            scale((t - s.t0_s) / s.duration_s)
        } else {
            1.0
        };
        let (tcp, q) = match &s.segment {
            Segment::Joint { from, to } => {
                let q: Joints = std::array::from_fn(|i| from[i] + (to[i] - from[i]) * u);
                (kin.fk(&q) * traj.tcp_offset, q)
            }
            Segment::Dwell { at } => (kin.fk(at) * traj.tcp_offset, *at),
            Segment::Linear { from, to } => {
                let tr = from.translation.vector.lerp(&to.translation.vector, u);
                let rot = from
                    .rotation
                    .try_slerp(&to.rotation, u, 1e-12)
                    .unwrap_or(to.rotation);
                let tcp = Pose::from_parts(Translation3::from(tr), rot);
                (tcp, kin.ik(&(tcp * traj.tcp_offset.inverse()), &q_prev)?)
            }
        };
        self.q_prev = Some(q);
        Ok(TrajPoint {
            t_s: t,
            tcp,
            joints: q,
            vacuum: s.vacuum,
            segment: self.seg,
        })
    }
}

impl Iterator for Samples<'_> {
    type Item = Result<TrajPoint, CadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done || self.k > self.n {
            return None;
        }
        let p = self.point();
        self.k += 1;
        self.done = p.is_err();
        Some(p)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = if self.done {
            0
        } else {
            (self.n + 1).saturating_sub(self.k)
        };
        (0, Some(left))
    }
}
