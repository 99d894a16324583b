//! The nominal path the loop follows: time-stamped TCP poses (from CAD, via cadpath) plus the
//! vacuum state, sampled at any time.

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::cell::Pose;

/// One sample of a nominal path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Nominal TCP pose.
    pub pose: Pose,
    /// Vacuum output state wanted at this point.
    pub vacuum: bool,
}

/// A nominal path, sampled by the runtime at the controller rate.
pub trait NominalPath {
    /// Total duration (s).
    fn duration_s(&self) -> f64;
    /// The point at time `t_s` (clamped to [0, duration]).
    fn sample(&self, t_s: f64) -> PathPoint;
    /// Whether `t_s` lies in the guarded part of the path, where contact is expected and detected.
    /// Outside it a contact is a collision, which the force limit of the safety monitor handles.
    fn guarded(&self, t_s: f64) -> bool {
        let _ = t_s;
        true
    }
    /// Whether the path expects contact (a placement, a search): one that ends without it ends as
    /// [`EndReason::NoContact`](crate::record::EndReason::NoContact), not as complete.
    fn expects_contact(&self) -> bool {
        true
    }
}

/// A waypoint of a [`Waypoints`] path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Time at which the TCP is here (s, increasing).
    pub t_s: f64,
    /// TCP pose.
    pub pose: Pose,
    /// Vacuum from this waypoint on.
    pub vacuum: bool,
    /// How the segment *ending* at this waypoint is timed.
    pub interp: Interp,
}

/// Time scaling of a path segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interp {
    /// Minimum-jerk: zero velocity and acceleration at both ends.
    #[default]
    MinJerk,
    /// Constant speed: for guarded moves, so the contact speed does not depend on where the contact is.
    Linear,
}

/// Piecewise-linear translation and slerped rotation between time-stamped waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    points: Vec<Waypoint>,
    /// Contact detection is armed from this time on (0 = the whole path).
    guard_from_s: f64,
    expects_contact: bool,
}

impl Waypoints {
    /// The waypoints.
    pub fn points(&self) -> &[Waypoint] {
        &self.points
    }

    /// A path that expects no contact (free motion): its end without contact is complete.
    pub fn without_contact(mut self) -> Self {
        self.expects_contact = false;
        self
    }

    /// Arms contact detection only from `t_s` on: the guarded approach. Before it the motion is a
    /// transfer, where inertial forces (and, on a shared host, scheduling stalls that make the
    /// motion jerky) must not be taken for a contact.
    pub fn guarded_from(mut self, t_s: f64) -> Self {
        self.guard_from_s = t_s.max(0.0);
        self
    }

    /// A path through TCP positions (m) with the tool pointing down, each reached at its time (s).
    pub fn down_through(points: &[([f64; 3], f64, Interp)], vacuum: bool) -> crate::Result<Self> {
        let down = tool_down();
        Waypoints::new(
            points
                .iter()
                .map(|&(p, t_s, interp)| Waypoint {
                    t_s,
                    pose: Pose::from_parts(Translation3::new(p[0], p[1], p[2]), down),
                    vacuum,
                    interp,
                })
                .collect(),
        )
    }

    /// A path through `points`; times must be finite and non-decreasing, and there must be one point
    /// at least.
    pub fn new(points: Vec<Waypoint>) -> crate::Result<Self> {
        if points.is_empty() {
            return Err(crate::Error::ConfigValue {
                field: "path",
                value: "no waypoints".into(),
                expected: "at least one waypoint",
            });
        }
        for (i, w) in points.windows(2).enumerate() {
            if !(w[1].t_s.is_finite() && w[1].t_s >= w[0].t_s) {
                return Err(crate::Error::ConfigValue {
                    field: "path.t_s",
                    value: format!("waypoint {}: {} after {}", i + 1, w[1].t_s, w[0].t_s),
                    expected: "finite, non-decreasing times",
                });
            }
        }
        Ok(Waypoints {
            points,
            guard_from_s: 0.0,
            expects_contact: true,
        })
    }

    /// A straight vertical approach with the tool pointing down: from `start` (m) down to
    /// `start − depth_m·Z` at constant `speed_m_s`, then dwelling there for `dwell_s`.
    pub fn vertical_approach(start: [f64; 3], depth_m: f64, speed_m_s: f64, dwell_s: f64) -> Self {
        let down = tool_down();
        let p0 = Pose::from_parts(Translation3::new(start[0], start[1], start[2]), down);
        let p1 = Pose::from_parts(
            Translation3::new(start[0], start[1], start[2] - depth_m),
            down,
        );
        let t1 = depth_m.abs() / speed_m_s.max(1e-9);
        Waypoints {
            points: vec![
                Waypoint {
                    t_s: 0.0,
                    pose: p0,
                    vacuum: true,
                    interp: Interp::MinJerk,
                },
                Waypoint {
                    t_s: t1,
                    pose: p1,
                    vacuum: true,
                    interp: Interp::Linear,
                },
                Waypoint {
                    t_s: t1 + dwell_s.max(0.0),
                    pose: p1,
                    vacuum: true,
                    interp: Interp::Linear,
                },
            ],
            guard_from_s: 0.0,
            expects_contact: true,
        }
    }
}

/// The orientation with the tool Z pointing straight down (base −Z): 180° about base X.
pub fn tool_down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

impl NominalPath for Waypoints {
    fn duration_s(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.t_s)
    }
    fn guarded(&self, t_s: f64) -> bool {
        t_s >= self.guard_from_s
    }
    fn expects_contact(&self) -> bool {
        self.expects_contact
    }
    fn sample(&self, t_s: f64) -> PathPoint {
        let pts = &self.points;
        let first = pts[0];
        if t_s.is_nan() || t_s <= first.t_s {
            return PathPoint {
                pose: first.pose,
                vacuum: first.vacuum,
            };
        }
        let i = pts.partition_point(|w| w.t_s <= t_s);
        if i >= pts.len() {
            let last = pts[pts.len() - 1];
            return PathPoint {
                pose: last.pose,
                vacuum: last.vacuum,
            };
        }
        let (a, b) = (pts[i - 1], pts[i]);
        let span = b.t_s - a.t_s;
        let s = if span > 0.0 {
            (t_s - a.t_s) / span
        } else {
            1.0
        };
        // Minimum-jerk time scaling: zero velocity and acceleration at every waypoint, so a path
        // through waypoints never asks the servo for a velocity step (which the F/T sensor would
        // see as an inertial force and take for contact).
        let s = match b.interp {
            Interp::MinJerk => s * s * s * (10.0 - 15.0 * s + 6.0 * s * s),
            Interp::Linear => s,
        };
        let tr = a
            .pose
            .translation
            .vector
            .lerp(&b.pose.translation.vector, s);
        let rot = a
            .pose
            .rotation
            .try_slerp(&b.pose.rotation, s, 1e-12)
            .unwrap_or(a.pose.rotation);
        PathPoint {
            pose: Pose::from_parts(Translation3::from(tr), rot),
            vacuum: a.vacuum,
        }
    }
}
