//! A serial 6R arm read from URDF: the joint chain from the root link to the flange, forward
//! kinematics and limits.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::CadError;

/// A pose (base frame, metres).
pub type Pose = Isometry3<f64>;

/// Joint values of a 6-axis arm (rad).
pub type Joints = [f64; 6];

/// One revolute joint of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Fixed transform from the previous joint's frame (after its rotation) to this joint's frame,
    /// including any fixed joints in between.
    pub origin: Pose,
    /// Rotation axis in this joint's frame (unit).
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit (rad).
    pub lower: f64,
    /// Upper limit (rad).
    pub upper: f64,
    /// Speed limit (rad/s).
    pub velocity: f64,
}

/// The arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// URDF robot name.
    pub name: String,
    /// The six revolute joints, base to wrist.
    pub joints: Vec<Joint>,
    /// Fixed transform from the last joint's frame to the flange link.
    pub flange: Pose,
    /// Name of the flange link.
    pub flange_link: String,
}

fn urdf_pose(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0;
    let [r, pi, yw] = p.rpy.0;
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, yw),
    )
}

impl Robot {
    /// Reads a URDF file. `flange_link` names the tip (default `tool0`, else the chain's last link).
    pub fn from_urdf_file(
        path: &std::path::Path,
        flange_link: Option<&str>,
    ) -> Result<Robot, CadError> {
        let text = std::fs::read_to_string(path).map_err(|source| CadError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Robot::from_urdf_str(&text, &path.display().to_string(), flange_link)
    }

    /// Parses URDF text; `source_name` names it in errors.
    #[allow(
        clippy::too_many_lines,
        reason = "the chain walk from base to flange with its checks, each naming the joint or link"
    )]
    pub fn from_urdf_str(
        text: &str,
        source_name: &str,
        flange_link: Option<&str>,
    ) -> Result<Robot, CadError> {
        let err = |message: String| CadError::Urdf {
            source_name: source_name.to_string(),
            message,
        };
        let urdf = urdf_rs::read_from_string(text).map_err(|e| err(e.to_string()))?;
        let children: std::collections::BTreeSet<&str> =
            urdf.joints.iter().map(|j| j.child.link.as_str()).collect();
        let roots: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !children.contains(n))
            .collect();
        let [root] = roots.as_slice() else {
            return Err(err(format!("expected one root link, found {roots:?}")));
        };
        let tip = match flange_link {
            Some(t) => t.to_string(),
            None if urdf.links.iter().any(|l| l.name == "tool0") => "tool0".to_string(),
            None => String::new(),
        };
        // Walk from the root; at each link there must be exactly one child joint until the tip.
        let mut link = root.to_string();
        let mut pending = Pose::identity();
        let mut joints = Vec::new();
        loop {
            if !tip.is_empty() && link == tip {
                break;
            }
            let next: Vec<&urdf_rs::Joint> = urdf
                .joints
                .iter()
                .filter(|j| j.parent.link == link)
                .collect();
            let j = match next.as_slice() {
                [] if tip.is_empty() => break,
                [] => {
                    return Err(err(format!(
                        "link `{link}` has no child joint on the way to `{tip}`"
                    )))
                }
                [j] => *j,
                many => {
                    // A branch: follow the one that leads to the tip.
                    let leading: Vec<&urdf_rs::Joint> = many
                        .iter()
                        .copied()
                        .filter(|j| leads_to(&urdf, &j.child.link, &tip))
                        .collect();
                    match leading.as_slice() {
                        [j] => *j,
                        _ => {
                            return Err(err(format!(
                                "link `{link}` branches and no single branch reaches `{tip}`"
                            )))
                        }
                    }
                }
            };
            let origin = pending * urdf_pose(&j.origin);
            match j.joint_type {
                urdf_rs::JointType::Fixed => pending = origin,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    let a = Vector3::from(j.axis.xyz.0);
                    let axis = Unit::try_new(a, 1e-12)
                        .ok_or_else(|| err(format!("joint `{}`: zero axis", j.name)))?;
                    let (lower, upper) = if j.joint_type == urdf_rs::JointType::Continuous {
                        (-std::f64::consts::TAU, std::f64::consts::TAU)
                    } else {
                        (j.limit.lower, j.limit.upper)
                    };
                    if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
                        return Err(err(format!(
                            "joint `{}`: limits [{lower}, {upper}] are not a range",
                            j.name
                        )));
                    }
                    joints.push(Joint {
                        name: j.name.clone(),
                        origin,
                        axis,
                        lower,
                        upper,
                        velocity: if j.limit.velocity > 0.0 {
                            j.limit.velocity
                        } else {
                            1.0
                        },
                    });
                    pending = Pose::identity();
                }
                ref other => {
                    return Err(err(format!(
                        "joint `{}`: type {other:?}; expected revolute or fixed",
                        j.name
                    )))
                }
            }
            link = j.child.link.clone();
        }
        if joints.len() != 6 {
            return Err(err(format!(
                "found {} revolute joints from `{root}` to `{link}`; expected 6",
                joints.len()
            )));
        }
        Ok(Robot {
            name: urdf.name,
            joints,
            flange: pending,
            flange_link: link,
        })
    }

    /// The flange pose in the base frame for joint values `q` (rad).
    pub fn fk(&self, q: &Joints) -> Pose {
        let mut t = Pose::identity();
        for (j, &qi) in self.joints.iter().zip(q) {
            t = t * j.origin * UnitQuaternion::from_axis_angle(&j.axis, qi);
        }
        t * self.flange
    }

    /// Checks `q` against the joint limits.
    pub fn check_limits(&self, q: &Joints) -> Result<(), CadError> {
        for (j, &v) in self.joints.iter().zip(q) {
            if !(v >= j.lower - 1e-12 && v <= j.upper + 1e-12) {
                return Err(CadError::JointLimit {
                    joint: j.name.clone(),
                    value: v,
                    min: j.lower,
                    max: j.upper,
                });
            }
        }
        Ok(())
    }
}

fn leads_to(urdf: &urdf_rs::Robot, link: &str, tip: &str) -> bool {
    if link == tip {
        return true;
    }
    urdf.joints
        .iter()
        .filter(|j| j.parent.link == link)
        .any(|j| leads_to(urdf, &j.child.link, tip))
}
