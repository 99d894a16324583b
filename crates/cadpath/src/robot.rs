//! A serial 6R arm read from URDF: the joint chain from the root link to the flange, forward
//! kinematics and limits, the controller's robot frame and the flange frame.
//!
//! Frames (`docs/jbi.md` §7): FK is in the URDF's root link (`base_link`, the mounting face). The
//! controller's robot frame — what job positions and reported positions are in — is on the S axis
//! at the L-axis height: the URDF's `base` link when it has one, else computed from the joints.
//! The flange is `tool0` when present; otherwise the last link, with its Z replaced by the flange
//! normal (the last joint's axis, pointing away from the wrist centre) where the two disagree.

use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};

use crate::CadError;

/// A pose (base frame, metres): the workspace's one alias, nx100's.
pub use nx100::pose::Pose;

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

/// How the controller's robot frame was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameRule {
    /// The URDF's link of this name (ROS-Industrial's `base`).
    Link(String),
    /// On the S axis at the height of the L axis, computed from the joints.
    LAxisHeight,
    /// The URDF's root link itself (`robot.frame = "base_link"`).
    Root,
    /// An offset given in the cell file.
    Offset,
}

impl std::fmt::Display for FrameRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FrameRule::Link(l) => write!(f, "the URDF link `{l}`"),
            FrameRule::LAxisHeight => {
                f.write_str("on the S axis at the L-axis height (from the URDF)")
            }
            FrameRule::Root => f.write_str("the URDF root link (mounting face)"),
            FrameRule::Offset => f.write_str("the offset given in the cell file"),
        }
    }
}

/// How the flange frame was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FlangeRule {
    /// The link `tool0` (or the one named by `robot.flange_link`).
    Link(String),
    /// The last link of the chain; its Z is the flange normal.
    LastLink(String),
    /// The last link with its Z replaced by the flange normal, which disagreed with it.
    LastLinkNormal(String),
    /// The last link with the tool axis given in the cell file.
    ToolAxis(String),
}

impl std::fmt::Display for FlangeRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FlangeRule::Link(l) => write!(f, "the URDF link `{l}`"),
            FlangeRule::LastLink(l) => {
                write!(f, "the last link `{l}` (its Z is the flange normal)")
            }
            FlangeRule::LastLinkNormal(l) => write!(
                f,
                "the last link `{l}` with Z along the last joint's axis, away from the wrist centre"
            ),
            FlangeRule::ToolAxis(l) => write!(f, "the last link `{l}` with the given tool axis"),
        }
    }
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
    /// How the flange frame was found.
    pub flange_rule: FlangeRule,
    /// The controller's robot frame in the URDF root frame (mounting face → robot frame).
    pub robot_frame: Pose,
    /// How the robot frame was found.
    pub frame_rule: FrameRule,
    /// The visuals of the links from the root to the flange (links without any left out).
    pub links: Vec<crate::visual::LinkVisuals>,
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
        let dir = crate::visual::base_dir(path);
        Robot::from_urdf_str_in(&text, &path.display().to_string(), flange_link, Some(&dir))
    }

    /// Parses URDF text; `source_name` names it in errors. Its mesh files are not looked for
    /// (there is no directory to start from): [`Robot::from_urdf_file`] does.
    pub fn from_urdf_str(
        text: &str,
        source_name: &str,
        flange_link: Option<&str>,
    ) -> Result<Robot, CadError> {
        Robot::from_urdf_str_in(text, source_name, flange_link, None)
    }

    /// Parses URDF text read from a file in `mesh_dir`, where its mesh URIs are looked for
    /// ([`crate::visual::resolve`]); `None`: they are not.
    #[allow(
        clippy::too_many_lines,
        reason = "the chain walk from base to flange with its checks, each naming the joint or link"
    )]
    pub fn from_urdf_str_in(
        text: &str,
        source_name: &str,
        flange_link: Option<&str>,
        mesh_dir: Option<&std::path::Path>,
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
        let mut joints: Vec<Joint> = Vec::new();
        let mut links = Vec::new();
        loop {
            // This link rides in the last revolute joint's frame, `pending` from it.
            if let Some(l) = urdf.links.iter().find(|l| l.name == link) {
                if !l.visual.is_empty() {
                    links.push(crate::visual::LinkVisuals {
                        link: link.clone(),
                        joint: joints.len().checked_sub(1),
                        visuals: l
                            .visual
                            .iter()
                            .map(|v| crate::visual::Visual {
                                origin: pending * urdf_pose(&v.origin),
                                geometry: crate::visual::geometry(&v.geometry, mesh_dir),
                            })
                            .collect(),
                    });
                }
            }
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
                    // A branch: follow the one that leads to the tip, or without a tip the one
                    // that holds joints (not a frame such as `base` fixed beside the arm).
                    let leading: Vec<&urdf_rs::Joint> = many
                        .iter()
                        .copied()
                        .filter(|j| {
                            if tip.is_empty() {
                                moves_below(&urdf, j)
                            } else {
                                leads_to(&urdf, &j.child.link, &tip)
                            }
                        })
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
        let mut robot = Robot {
            name: urdf.name.clone(),
            joints,
            flange: pending,
            flange_rule: FlangeRule::Link(link.clone()),
            flange_link: link,
            robot_frame: Pose::identity(),
            frame_rule: FrameRule::LAxisHeight,
            links,
        };
        if tip.is_empty() {
            robot.flange_from_last_joint();
        }
        match fixed_pose(&urdf, root, "base") {
            Some(p) => {
                robot.robot_frame = p;
                robot.frame_rule = FrameRule::Link("base".into());
            }
            None => robot.robot_frame = robot.l_axis_frame().map_err(err)?,
        }
        Ok(robot)
    }

    /// The frame on the S axis at the L-axis height (zero pose), axes as the root link's.
    fn l_axis_frame(&self) -> Result<Pose, String> {
        let s = self.joints[0].origin;
        let l = s * self.joints[1].origin;
        let p1 = s.translation.vector;
        let a1 = s.rotation * self.joints[0].axis.into_inner();
        let h = l.translation.vector.z;
        if a1.z.abs() < 0.5 {
            return Err(format!(
                "joint `{}` (S) is not vertical; give `robot.frame` in the cell file",
                self.joints[0].name
            ));
        }
        let on_axis = p1 + a1 * ((h - p1.z) / a1.z);
        Ok(Pose::translation(on_axis.x, on_axis.y, on_axis.z))
    }

    /// Without `tool0`: the flange normal is the last joint's axis, signed to point away from the
    /// wrist centre (the origin of joint 5); where the last link's Z disagrees with it, the flange
    /// frame is turned so that Z is the normal and X the last link's Z projected across it (what
    /// ROS-Industrial's `tool0` is on Motoman arms).
    fn flange_from_last_joint(&mut self) {
        let q = [0.0; 6];
        let mut t = Pose::identity();
        let mut wrist = Pose::identity();
        for (i, j) in self.joints.iter().enumerate() {
            t *= j.origin;
            if i == 4 {
                wrist = t;
            }
            t *= UnitQuaternion::from_axis_angle(&j.axis, q[i]);
        }
        let last = t; // the last joint's frame, after its rotation
        let flange0 = last * self.flange;
        let mut n = last.rotation * self.joints[5].axis.into_inner();
        let away = flange0.translation.vector - wrist.translation.vector;
        if away.norm() > 1e-6 && away.dot(&n) < 0.0 {
            n = -n;
        }
        let z = flange0.rotation * Vector3::z();
        let name = self.flange_link.clone();
        if z.dot(&n) > 1.0 - 1e-9 {
            self.flange_rule = FlangeRule::LastLink(name);
            return;
        }
        self.flange *= rotation_with_z(&(flange0.rotation.inverse() * n));
        self.flange_rule = FlangeRule::LastLinkNormal(name);
    }

    /// Replaces the flange's Z by `axis` (in the flange link's frame), as `robot.tool_axis` asks.
    pub fn set_tool_axis(&mut self, axis: &Vector3<f64>) -> Result<(), CadError> {
        let n = Unit::try_new(*axis, 1e-9).ok_or_else(|| CadError::Cell {
            message: "robot.tool_axis: a zero vector; expected x, -x, y, -y, z or -z".into(),
        })?;
        let rule_link = self.flange_link.clone();
        // Undo a normal already applied: the axis is given in the link's own frame.
        if matches!(self.flange_rule, FlangeRule::LastLinkNormal(_)) {
            self.flange = Pose::from_parts(self.flange.translation, UnitQuaternion::identity());
        }
        self.flange *= rotation_with_z(&n.into_inner());
        self.flange_rule = FlangeRule::ToolAxis(rule_link);
        Ok(())
    }

    /// Sets the robot frame from the cell file: `base_link` (the root), a link name, or an offset.
    pub fn set_robot_frame(&mut self, frame: RobotFrame, urdf_text: &str) -> Result<(), CadError> {
        match frame {
            RobotFrame::Link(name) if name == "base_link" || name == "root" => {
                self.robot_frame = Pose::identity();
                self.frame_rule = FrameRule::Root;
            }
            RobotFrame::Link(name) => {
                let urdf = urdf_rs::read_from_string(urdf_text).map_err(|e| CadError::Urdf {
                    source_name: self.name.clone(),
                    message: e.to_string(),
                })?;
                let children: std::collections::BTreeSet<&str> =
                    urdf.joints.iter().map(|j| j.child.link.as_str()).collect();
                let root = urdf
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .find(|n| !children.contains(n))
                    .unwrap_or("");
                self.robot_frame =
                    fixed_pose(&urdf, root, &name).ok_or_else(|| CadError::Cell {
                        message: format!(
                            "robot.frame = `{name}`: no link of that name fixed to the root `{root}`"
                        ),
                    })?;
                self.frame_rule = FrameRule::Link(name);
            }
            RobotFrame::Offset { xyz_m } => {
                self.robot_frame = Pose::translation(xyz_m[0], xyz_m[1], xyz_m[2]);
                self.frame_rule = FrameRule::Offset;
            }
        }
        Ok(())
    }

    /// `pose` (URDF root frame) in the controller's robot frame.
    pub fn to_robot_frame(&self, pose: &Pose) -> Pose {
        self.robot_frame.inverse() * pose
    }

    /// `pose` (controller's robot frame) in the URDF root frame.
    pub fn from_robot_frame(&self, pose: &Pose) -> Pose {
        self.robot_frame * pose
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

/// The robot frame as the cell file may give it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum RobotFrame {
    /// `"base_link"` (the URDF root) or a link fixed to the root.
    Link(String),
    /// An offset from the URDF root (m).
    Offset {
        /// X Y Z (m).
        xyz_m: [f64; 3],
    },
}

/// A rotation whose Z is `n` (unit, in the current frame) and whose X is the current Z projected
/// across `n` (or the current X when `n` is along the current Z).
fn rotation_with_z(n: &Vector3<f64>) -> Pose {
    let z = n.normalize();
    let ez = Vector3::z();
    let mut x = ez - z * ez.dot(&z);
    if x.norm() < 1e-9 {
        let ex = Vector3::x();
        x = ex - z * ex.dot(&z);
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let m = nalgebra::Matrix3::from_columns(&[x, y, z]);
    let r = nalgebra::Rotation3::from_matrix_unchecked(m);
    Pose::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// The pose of `link` in the frame of `root` when only fixed joints join them.
fn fixed_pose(urdf: &urdf_rs::Robot, root: &str, link: &str) -> Option<Pose> {
    let mut pose = Pose::identity();
    let mut at = link.to_string();
    while at != root {
        let j = urdf.joints.iter().find(|j| j.child.link == at)?;
        if j.joint_type != urdf_rs::JointType::Fixed {
            return None;
        }
        pose = urdf_pose(&j.origin) * pose;
        at = j.parent.link.clone();
    }
    urdf.links.iter().any(|l| l.name == link).then_some(pose)
}

/// Whether joint `j` or any joint below it moves.
fn moves_below(urdf: &urdf_rs::Robot, j: &urdf_rs::Joint) -> bool {
    j.joint_type != urdf_rs::JointType::Fixed
        || urdf
            .joints
            .iter()
            .filter(|c| c.parent.link == j.child.link)
            .any(|c| moves_below(urdf, c))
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
