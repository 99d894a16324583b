//! Forward and inverse kinematics of a URDF arm: the URDF for FK, fitted OPW for IK, limits checked.

use std::f64::consts::TAU;

use crate::opw::{wrap, OpwFit, OpwParams};
use crate::robot::{Joints, Pose, Robot};
use crate::CadError;

/// A robot ready for planning.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// The URDF chain.
    pub robot: Robot,
    /// The fitted closed-form solver.
    pub opw: OpwFit,
    /// Smallest |sin θ5| accepted (wrist singularity margin). Default sin 2°.
    pub wrist_margin: f64,
    /// Smallest horizontal distance of the wrist centre from the base axis (m; shoulder singularity
    /// margin). Default 0.05.
    pub shoulder_margin_m: f64,
}

/// A pose as `[x, y, z mm, rx, ry, rz deg]`.
pub(crate) fn describe(p: &Pose) -> String {
    let [x, y, z, rx, ry, rz] = nx100::pose::mm_deg_from_pose(p);
    format!("[{x:.3}, {y:.3}, {z:.3} mm, {rx:.3}, {ry:.3}, {rz:.3} deg]")
}

impl Kinematics {
    /// Fits `params` to `robot`.
    pub fn new(robot: Robot, params: OpwParams) -> Result<Kinematics, CadError> {
        let opw = OpwFit::fit(&robot, params)?;
        Ok(Kinematics::with_fit(robot, opw))
    }

    /// Derives the OPW lengths from the URDF's joint axes and fits them (any ortho-parallel 6R arm
    /// with a spherical wrist).
    pub fn from_urdf(robot: Robot) -> Result<Kinematics, CadError> {
        let opw = OpwFit::derive(&robot)?;
        Ok(Kinematics::with_fit(robot, opw))
    }

    fn with_fit(robot: Robot, opw: OpwFit) -> Kinematics {
        Kinematics {
            robot,
            opw,
            wrist_margin: 2f64.to_radians().sin(),
            shoulder_margin_m: 0.05,
        }
    }

    /// Flange pose for `q`.
    pub fn fk(&self, q: &Joints) -> Pose {
        self.robot.fk(q)
    }

    /// Every solution for flange pose `p` within the joint limits (each joint wrapped by ±2π into its
    /// range where possible), excluding configurations inside the singularity margins.
    pub fn ik_all(&self, p: &Pose, hint: &Joints) -> Vec<Joints> {
        let (solutions, n) = self.ik_valid(p, hint);
        solutions[..n].to_vec()
    }

    /// [`ik_all`](Self::ik_all) without the heap: the first `n` of the array.
    fn ik_valid(&self, p: &Pose, hint: &Joints) -> ([Joints; 8], usize) {
        let target = p * self.opw.tool.inverse();
        let hint_opw = self.opw.to_opw(hint);
        let mut out = [[0.0; 6]; 8];
        let mut n = 0;
        // The solver gives the two wrists of an arm side by side, θ5 and −θ5 (or the same
        // singular θ5 twice): one sine decides both.
        let mut pair_sin5: Option<f64> = None;
        for (i, sol) in self
            .opw
            .params
            .ik(&target, hint_opw[3])
            .into_iter()
            .enumerate()
        {
            let Some(sol) = sol else {
                pair_sin5 = None;
                continue;
            };
            let sin5 = match (i % 2, pair_sin5) {
                (1, Some(s)) => s,
                _ => sol[4].sin().abs(),
            };
            pair_sin5 = Some(sin5);
            if sin5 < self.wrist_margin {
                continue;
            }
            let q = self.opw.from_opw(&sol);
            if let Some(q) = self.fit_limits(&q, hint) {
                out[n] = q;
                n += 1;
            }
        }
        (out, n)
    }

    /// Each joint moved by a multiple of 2π into its limits, nearest to `hint`; `None` if impossible.
    fn fit_limits(&self, q: &Joints, hint: &Joints) -> Option<Joints> {
        let mut r = [0.0; 6];
        for i in 0..6 {
            let j = &self.robot.joints[i];
            let base = wrap(q[i]);
            let mut best: Option<f64> = None;
            for k in -2..=2 {
                let v = base + k as f64 * TAU;
                if v >= j.lower - 1e-12
                    && v <= j.upper + 1e-12
                    && best.is_none_or(|b| (v - hint[i]).abs() < (b - hint[i]).abs())
                {
                    best = Some(v);
                }
            }
            r[i] = best?;
        }
        Some(r)
    }

    /// The solution closest (max-norm in joint space) to `previous`; a clear error if none is valid.
    pub fn ik(&self, p: &Pose, previous: &Joints) -> Result<Joints, CadError> {
        if !(p.translation.vector.iter().all(|v| v.is_finite())
            && p.rotation.coords.iter().all(|v| v.is_finite()))
        {
            return Err(CadError::NonFinite {
                what: "target pose".into(),
            });
        }
        let target = p * self.opw.tool.inverse();
        let c = target.translation.vector
            - target.rotation * nalgebra::Vector3::z() * self.opw.params.c4;
        if (c.x * c.x + c.y * c.y).sqrt() < self.shoulder_margin_m {
            return Err(CadError::Unreachable {
                pose: describe(p),
                reason: format!(
                    "the wrist centre is {:.0} mm from the base axis, within the shoulder \
                     singularity's {:.0} mm margin (move the part or the robot base sideways)",
                    (c.x * c.x + c.y * c.y).sqrt() * 1e3,
                    self.shoulder_margin_m * 1e3
                ),
            });
        }
        let (all, n) = self.ik_valid(p, previous);
        all[..n]
            .iter()
            .copied()
            .min_by(|a, b| {
                let d = |q: &Joints| {
                    q.iter()
                        .zip(previous)
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0, f64::max)
                };
                d(a).total_cmp(&d(b))
            })
            .ok_or_else(|| CadError::Unreachable {
                pose: describe(p),
                reason: self.why_unreachable(p, previous),
            })
    }

    /// Why the closed-form solver found no valid configuration for flange pose `p`, with what
    /// would help: out of the arm's reach (by how far), the wrist straight (θ5 against the
    /// margin), or a joint past its limit (which, where, by how much).
    pub fn why_unreachable(&self, p: &Pose, hint: &Joints) -> String {
        let target = p * self.opw.tool.inverse();
        let o = &self.opw.params;
        let raw = o.ik(&target, self.opw.to_opw(hint)[3]);
        if raw.iter().all(Option::is_none) {
            // The wrist centre against the arm's reach from the shoulder, front and back.
            let c = target.translation.vector - target.rotation * nalgebra::Vector3::z() * o.c4;
            let rho = (c.x * c.x + c.y * c.y - o.b * o.b).max(0.0).sqrt();
            let dz = c.z - o.c1;
            let k = (o.a2 * o.a2 + o.c3 * o.c3).sqrt();
            let (near, far) = ((o.c2 - k).abs(), o.c2 + k);
            let beyond = |s: f64| {
                if s > far {
                    s - far
                } else if s < near {
                    near - s
                } else {
                    0.0
                }
            };
            let front = ((rho - o.a1).powi(2) + dz * dz).sqrt();
            let back = ((rho + o.a1).powi(2) + dz * dz).sqrt();
            let (s, by) = [front, back]
                .into_iter()
                .map(|s| (s, beyond(s)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap_or((front, 0.0));
            let side = if s > far { "beyond" } else { "inside" };
            return format!(
                "out of reach: the wrist centre is {:.0} mm from the shoulder, {:.0} mm {side} \
                 the arm's {:.0}-{:.0} mm (move the part or the robot base, or change the tool length)",
                s * 1e3,
                by * 1e3,
                near * 1e3,
                far * 1e3
            );
        }
        let margin_deg = self.wrist_margin.asin().to_degrees();
        let mut singular: Option<f64> = None;
        // (largest violation in degrees, joint, its angle, lower, upper)
        let mut best: Option<(f64, usize, f64, f64, f64)> = None;
        for sol in raw.iter().flatten() {
            let theta5 = sol[4].sin().abs().asin().to_degrees();
            if sol[4].sin().abs() < self.wrist_margin {
                singular = Some(singular.map_or(theta5, |s: f64| s.min(theta5)));
                continue;
            }
            let q = self.opw.from_opw(sol);
            let mut worst = (0.0, 0usize, 0.0, 0.0, 0.0);
            for (i, j) in self.robot.joints.iter().enumerate() {
                let v = (-2..=2)
                    .map(|k| wrap(q[i]) + f64::from(k) * TAU)
                    .min_by(|a, b| {
                        let out = |v: f64| (j.lower - v).max(v - j.upper).max(0.0);
                        out(*a).total_cmp(&out(*b))
                    })
                    .unwrap_or(q[i]);
                let out = (j.lower - v).max(v - j.upper).max(0.0).to_degrees();
                if out > worst.0 {
                    worst = (
                        out,
                        i,
                        v.to_degrees(),
                        j.lower.to_degrees(),
                        j.upper.to_degrees(),
                    );
                }
            }
            if best.is_none_or(|b| worst.0 < b.0) {
                best = Some(worst);
            }
        }
        let mut parts = Vec::new();
        if let Some((by, i, v, lo, hi)) = best {
            parts.push(format!(
                "joint {} would be at {v:.1} deg, {by:.1} deg past its limits {lo:.1}..{hi:.1} deg \
                 in the configuration nearest to them (approach the part from another side, or \
                 move the robot base)",
                i + 1
            ));
        }
        if let Some(theta5) = singular {
            parts.push(format!(
                "the wrist is {theta5:.2} deg from straight (theta5; the margin is {margin_deg:.1} \
                 deg) in the other configurations: a pose a few degrees off vertical, or the part \
                 or the base moved sideways, takes the wrist off the singularity"
            ));
        }
        parts.join("; ")
    }
}
