//! Closed-form inverse kinematics of ortho-parallel 6R arms with a spherical wrist (OPW).
//!
//! The canonical OPW arm (Brandstötter, Angerer, Hofbaur, 2014) stands straight up in its zero pose:
//! flange(θ) = Rz(θ1)·T(a1, 0, c1)·Ry(θ2)·T(0, 0, c2)·Ry(θ3)·T(a2, b, c3)·Rz(θ4)·Ry(θ5)·Rz(θ6)·T(0, 0, c4).
//! A real arm's URDF differs by a sign and an offset per joint and a fixed flange rotation:
//! θ = sign ⊙ q + offset and FK_urdf(q) = flange_opw(θ)·tool. [`OpwFit::fit`] finds sign, offset
//! and tool for given parameters by checking the URDF's own forward kinematics, so parameters that
//! do not describe the URDF are rejected instead of silently giving wrong joints.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::robot::{Joints, Pose, Robot};
use crate::CadError;

/// The seven OPW lengths (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpwParams {
    /// Shoulder offset from the base axis.
    pub a1: f64,
    /// Elbow offset.
    pub a2: f64,
    /// Lateral offset.
    pub b: f64,
    /// Shoulder height.
    pub c1: f64,
    /// Upper arm length.
    pub c2: f64,
    /// Forearm length (elbow axis to wrist centre).
    pub c3: f64,
    /// Wrist centre to flange.
    pub c4: f64,
}

impl OpwParams {
    /// The Motoman HP6 (docs/hp6.md; c3 = 0.640 as in the shipped URDF).
    pub const HP6: OpwParams = OpwParams {
        a1: 0.150,
        a2: -0.155,
        b: 0.0,
        c1: 0.450,
        c2: 0.570,
        c3: 0.640,
        c4: 0.095,
    };

    /// Flange pose of the canonical arm.
    pub fn fk(&self, t: &Joints) -> Pose {
        let rz = |a: f64| {
            Pose::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a),
            )
        };
        let ry = |a: f64| {
            Pose::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a),
            )
        };
        let tr = |x: f64, y: f64, z: f64| {
            Pose::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
        };
        rz(t[0])
            * tr(self.a1, 0.0, self.c1)
            * ry(t[1])
            * tr(0.0, 0.0, self.c2)
            * ry(t[2])
            * tr(self.a2, self.b, self.c3)
            * rz(t[3])
            * ry(t[4])
            * rz(t[5])
            * tr(0.0, 0.0, self.c4)
    }

    /// All (up to 8) canonical solutions for flange pose `p`; `None` where a branch has no real
    /// solution. Wrist-singular branches (sin θ5 ≈ 0) put θ4 = `wrist_hint` and solve θ6 for it.
    pub fn ik(&self, p: &Pose, wrist_hint: f64) -> [Option<Joints>; 8] {
        let r = p.rotation.to_rotation_matrix();
        let m = r.matrix();
        let ez = Vector3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]);
        let c = p.translation.vector - ez * self.c4;
        let (a1, a2, b, c1, c2, c3) = (self.a1, self.a2, self.b, self.c1, self.c2, self.c3);
        let mut out = [None; 8];
        let rho2 = c.x * c.x + c.y * c.y - b * b;
        if rho2 < 0.0 {
            return out;
        }
        let nx1 = rho2.sqrt() - a1;
        let dz = c.z - c1;
        let s1_2 = nx1 * nx1 + dz * dz;
        let s2_2 = (nx1 + 2.0 * a1).powi(2) + dz * dz;
        let k2 = a2 * a2 + c3 * c3;
        let (s1, s2, k) = (s1_2.sqrt(), s2_2.sqrt(), k2.sqrt());
        let base = c.y.atan2(c.x);
        let offset1 = b.atan2(nx1 + a1);
        let t1_front = base - offset1;
        let t1_back = base + offset1 - PI;
        let psi3 = a2.atan2(c3);
        let acos = |x: f64| {
            if (-1.0..=1.0).contains(&x) {
                Some(x.acos())
            } else {
                None
            }
        };
        // (θ1, shoulder angle β, elbow angle γ, direction φ of the wrist centre, front?)
        let arms = [
            (
                t1_front,
                acos((s1_2 + c2 * c2 - k2) / (2.0 * s1 * c2)),
                acos((s1_2 - c2 * c2 - k2) / (2.0 * c2 * k)),
                nx1.atan2(dz),
                true,
            ),
            (
                t1_back,
                acos((s2_2 + c2 * c2 - k2) / (2.0 * s2 * c2)),
                acos((s2_2 - c2 * c2 - k2) / (2.0 * c2 * k)),
                (nx1 + 2.0 * a1).atan2(dz),
                false,
            ),
        ];
        let mut idx = 0;
        for (t1, beta, gamma, phi, front) in arms {
            let (s1t, c1t) = t1.sin_cos();
            for elbow in [1.0, -1.0] {
                let (Some(beta), Some(gamma)) = (beta, gamma) else {
                    idx += 2;
                    continue;
                };
                let t2 = if front {
                    -elbow * beta + phi
                } else {
                    -elbow * beta - phi
                };
                let t3 = elbow * gamma - psi3;
                let (s23, c23) = (t2 + t3).sin_cos();
                let e = |i: usize, j: usize| m[(i, j)];
                let m33 = e(0, 2) * s23 * c1t + e(1, 2) * s23 * s1t + e(2, 2) * c23;
                let m13 = e(0, 2) * c23 * c1t + e(1, 2) * c23 * s1t - e(2, 2) * s23;
                let m23 = e(1, 2) * c1t - e(0, 2) * s1t;
                let m32 = e(0, 1) * s23 * c1t + e(1, 1) * s23 * s1t + e(2, 1) * c23;
                let m31 = e(0, 0) * s23 * c1t + e(1, 0) * s23 * s1t + e(2, 0) * c23;
                let m11 = e(0, 0) * c23 * c1t + e(1, 0) * c23 * s1t - e(2, 0) * s23;
                let m21 = e(1, 0) * c1t - e(0, 0) * s1t;
                let s5 = (m13 * m13 + m23 * m23).sqrt();
                // Both wrists of this arm from the same three angles.
                let wrists = if s5 < 1e-10 {
                    // Wrist singular: only θ4 ± θ6 is defined.
                    let t4 = wrist_hint;
                    let w = if m33 > 0.0 {
                        [t1, t2, t3, t4, 0.0, m21.atan2(m11) - t4]
                    } else {
                        [t1, t2, t3, t4, PI, t4 - (-m21).atan2(-m11)]
                    };
                    [w, w]
                } else {
                    let t5 = s5.atan2(m33);
                    let t4 = m23.atan2(m13);
                    let t6 = m32.atan2(-m31);
                    [
                        [t1, t2, t3, t4, t5, t6],
                        [t1, t2, t3, t4 + PI, -t5, t6 - PI],
                    ]
                };
                for sol in wrists {
                    out[idx] = Some(sol);
                    idx += 1;
                }
            }
        }
        out
    }
}

/// OPW parameters fitted to a URDF: θ = sign ⊙ q + offset, FK_urdf(q) = fk_opw(θ)·tool.
#[derive(Debug, Clone, PartialEq)]
pub struct OpwFit {
    /// The lengths.
    pub params: OpwParams,
    /// Joint direction of each URDF joint relative to the canonical arm (±1).
    pub sign: [f64; 6],
    /// Canonical angle at URDF zero (rad).
    pub offset: [f64; 6],
    /// Canonical flange → URDF flange.
    pub tool: Pose,
}

/// Wraps an angle into (−π, π].
pub fn wrap(a: f64) -> f64 {
    // `rem_euclid` is a libm `fmod`; within one turn either side of zero its result is known
    // (`a`, or `a + TAU` for negative `a`, exactly as `rem_euclid` rounds it), and that is where
    // the solver's angles lie.
    let r = if (0.0..TAU).contains(&a) {
        a
    } else if a < 0.0 && a > -TAU {
        a + TAU
    } else {
        a.rem_euclid(TAU)
    };
    if r > PI {
        r - TAU
    } else {
        r
    }
}

fn pose_err(a: &Pose, b: &Pose) -> f64 {
    (a.translation.vector - b.translation.vector).norm() + a.rotation.angle_to(&b.rotation)
}

impl OpwFit {
    /// Finds sign, offset (multiples of 90°) and tool so that `params` reproduce `robot`'s forward
    /// kinematics at test configurations to 1e-9.
    pub fn fit(robot: &Robot, params: OpwParams) -> Result<OpwFit, CadError> {
        let tests: [Joints; 3] = [
            [0.3, -0.4, 0.5, 0.7, -0.6, 0.2],
            [-1.1, 0.8, -0.3, -0.5, 1.2, -2.0],
            [2.0, 0.2, 1.1, 2.5, 0.4, 1.0],
        ];
        let urdf_zero = robot.fk(&[0.0; 6]);
        let urdf_tests: Vec<Pose> = tests.iter().map(|q| robot.fk(q)).collect();
        let quarter = [0.0, FRAC_PI_2, PI, -FRAC_PI_2];
        for code in 0..(64 * 4096) {
            let mut sign = [1.0; 6];
            let mut offset = [0.0; 6];
            for i in 0..6 {
                if (code >> i) & 1 == 1 {
                    sign[i] = -1.0;
                }
                offset[i] = quarter[(code >> (6 + 2 * i)) & 3];
            }
            let tool = params.fk(&offset).inverse() * urdf_zero;
            let ok = tests.iter().zip(&urdf_tests).all(|(q, want)| {
                let t: Joints = std::array::from_fn(|i| sign[i] * q[i] + offset[i]);
                pose_err(&(params.fk(&t) * tool), want) < 1e-9
            });
            if ok {
                return Ok(OpwFit {
                    params,
                    sign,
                    offset,
                    tool,
                });
            }
        }
        Err(CadError::OpwMismatch {
            robot: robot.name.clone(),
            message: format!("no joint sign/offset (multiples of 90°) makes {params:?} reproduce the URDF's forward kinematics"),
        })
    }

    /// URDF joints → canonical angles.
    pub fn to_opw(&self, q: &Joints) -> Joints {
        std::array::from_fn(|i| self.sign[i] * q[i] + self.offset[i])
    }

    /// Canonical angles → URDF joints (not yet wrapped into limits).
    pub fn from_opw(&self, t: &Joints) -> Joints {
        std::array::from_fn(|i| self.sign[i] * (t[i] - self.offset[i]))
    }
}

/// An axis line at the URDF zero configuration.
struct Line {
    p: Vector3<f64>,
    d: Vector3<f64>,
}

fn axis_lines(robot: &Robot) -> Vec<Line> {
    let mut t = Pose::identity();
    robot
        .joints
        .iter()
        .map(|j| {
            t *= j.origin;
            Line {
                p: t.translation.vector,
                d: (t.rotation * j.axis.into_inner()).normalize(),
            }
        })
        .collect()
}

/// Closest points of two lines (parameters along each); `None` if parallel.
fn closest(a: &Line, b: &Line) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let w = a.p - b.p;
    let (aa, bb, ab) = (a.d.dot(&a.d), b.d.dot(&b.d), a.d.dot(&b.d));
    let den = aa * bb - ab * ab;
    if den.abs() < 1e-12 {
        return None;
    }
    let s = (ab * b.d.dot(&w) - bb * a.d.dot(&w)) / den;
    let t = (aa * b.d.dot(&w) - ab * a.d.dot(&w)) / den;
    Some((a.p + a.d * s, b.p + b.d * t))
}

fn dist_point_line(x: &Vector3<f64>, l: &Line) -> f64 {
    (x - l.p).cross(&l.d).norm()
}

/// OPW lengths measured from the URDF's joint axes at its zero configuration (up to the signs of
/// a1, a2 and b, which the fit decides). Errors if the arm is not ortho-parallel with a spherical
/// wrist.
pub fn derive_lengths(robot: &Robot) -> Result<OpwParams, CadError> {
    let bad = |message: String| CadError::OpwMismatch {
        robot: robot.name.clone(),
        message,
    };
    let l = axis_lines(robot);
    let z = Vector3::z();
    if l[0].d.cross(&z).norm() > 1e-9 || l[0].p.x.hypot(l[0].p.y) > 1e-9 {
        return Err(bad(format!(
            "joint `{}` is not the vertical axis through the base origin",
            robot.joints[0].name
        )));
    }
    if l[1].d.cross(&l[2].d).norm() > 1e-9 || l[1].d.dot(&z).abs() > 1e-9 {
        return Err(bad(
            "joints 2 and 3 are not parallel and horizontal (not an ortho-parallel arm)".into(),
        ));
    }
    let (w, w2) =
        closest(&l[3], &l[4]).ok_or_else(|| bad("wrist axes 4 and 5 are parallel".into()))?;
    if (w - w2).norm() > 1e-6 || dist_point_line(&w, &l[5]) > 1e-6 {
        return Err(bad(
            "wrist axes 4, 5 and 6 do not intersect (not a spherical wrist)".into(),
        ));
    }
    let flange = robot.fk(&[0.0; 6]).translation.vector;
    let c4 = (flange - w).norm();
    let c2 = dist_point_line(&l[2].p, &l[1]);
    let k = dist_point_line(&w, &l[2]);
    let a2 = match closest(&l[2], &l[3]) {
        Some((x, y)) => (x - y).norm(),
        None => dist_point_line(&l[3].p, &l[2]),
    };
    let c3 = (k * k - a2 * a2).max(0.0).sqrt();
    // Shoulder: the point of axis 2 closest to axis 1.
    let (_, p2) = closest(&l[0], &l[1]).ok_or_else(|| bad("axes 1 and 2 are parallel".into()))?;
    let c1 = p2.z;
    let a1 = p2.x.hypot(p2.y);
    let b = w.dot(&l[1].d).abs() - p2.dot(&l[1].d).abs();
    Ok(OpwParams {
        a1,
        a2,
        b: b.abs(),
        c1,
        c2,
        c3,
        c4,
    })
}

impl OpwFit {
    /// Derives the lengths from the URDF, then fits signs and offsets, trying both signs of the
    /// offsets a1, a2 and b.
    pub fn derive(robot: &Robot) -> Result<OpwFit, CadError> {
        let m = derive_lengths(robot)?;
        let mut last = None;
        for sa1 in [1.0, -1.0] {
            for sa2 in [-1.0, 1.0] {
                for sb in [1.0, -1.0] {
                    if (sa1 < 0.0 && m.a1 == 0.0)
                        || (sa2 > 0.0 && m.a2 == 0.0)
                        || (sb < 0.0 && m.b == 0.0)
                    {
                        continue;
                    }
                    let p = OpwParams {
                        a1: sa1 * m.a1,
                        a2: sa2 * m.a2,
                        b: sb * m.b,
                        ..m
                    };
                    match OpwFit::fit(robot, p) {
                        Ok(f) => return Ok(f),
                        Err(e) => last = Some(e),
                    }
                }
            }
        }
        Err(last.unwrap_or_else(|| CadError::OpwMismatch {
            robot: robot.name.clone(),
            message: "no candidate parameters".into(),
        }))
    }
}
