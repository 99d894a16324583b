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

fn describe(p: &Pose) -> String {
    let t = p.translation.vector * 1000.0;
    let (r, pi, y) = p.rotation.euler_angles();
    format!(
        "[{:.3}, {:.3}, {:.3} mm, {:.3}, {:.3}, {:.3} deg]",
        t.x,
        t.y,
        t.z,
        r.to_degrees(),
        pi.to_degrees(),
        y.to_degrees()
    )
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
                    "wrist centre within {:.0} mm of the base axis (shoulder singularity)",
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
                reason: "no solution within the joint limits and singularity margins".into(),
            })
    }
}
