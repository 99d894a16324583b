//! A cell described in `cell.toml` → pick and place frames → checked moves → an INFORM job.
//!
//! Parts are given in the cell file as primitive solids with poses (this is the stand-in for a CAD
//! assembly until glTF/STL import lands). Roles come from name patterns (`cup*` pick, `target*`
//! place, obstacles listed), pairing is by name order.

use std::path::Path;

use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::jbi::{Inst, Job, Rectan, Target};
use crate::robot::{Joints, Pose};
use crate::{CadError, Kinematics, OpwParams, Robot};

/// A part's solid, in its own frame with the origin at the bottom centre and Z up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Shape {
    /// Upright cylinder.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Height (m).
        height_m: f64,
    },
    /// Box.
    Box {
        /// Size x, y, z (m).
        size_m: [f64; 3],
    },
    /// A frame without a solid (a place target).
    Frame,
}

impl Shape {
    fn height(&self) -> f64 {
        match self {
            Shape::Cylinder { height_m, .. } => *height_m,
            Shape::Box { size_m } => size_m[2],
            Shape::Frame => 0.0,
        }
    }
}

/// One part of the cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// Name (roles match it).
    pub name: String,
    /// Solid.
    pub shape: Shape,
    /// Position of the bottom centre in the robot base frame (m).
    pub xyz_m: [f64; 3],
    /// Orientation, fixed-axis roll-pitch-yaw (degrees).
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

/// Roles by name pattern (`*` matches any run of characters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Roles {
    /// Parts to pick.
    pub pick: String,
    /// Place targets.
    pub place: String,
    /// Obstacles.
    pub obstacles: Vec<String>,
}

impl Default for Roles {
    fn default() -> Self {
        Roles {
            pick: "cup*".into(),
            place: "target*".into(),
            obstacles: vec!["table*".into(), "fixture*".into(), "obstacle*".into()],
        }
    }
}

/// Motion settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Motion {
    /// Approach and retreat distance along the tool axis (mm).
    pub approach_mm: f64,
    /// Linear speed for approach, pick, place, retreat (mm/s).
    pub linear_mm_s: f64,
    /// Joint speed for transfers (% of maximum).
    pub joint_pct: f64,
    /// Vacuum dwell after switching (s).
    pub dwell_s: f64,
    /// Vacuum output number (OT#).
    pub vacuum_output: u16,
    /// Home joint configuration (degrees).
    pub home_deg: [f64; 6],
}

impl Default for Motion {
    fn default() -> Self {
        Motion {
            approach_mm: 80.0,
            linear_mm_s: 100.0,
            joint_pct: 25.0,
            dwell_s: 0.3,
            vacuum_output: 1,
            home_deg: [0.0; 6],
        }
    }
}

/// The robot entry of the cell file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// URDF path, relative to the cell file; empty = the shipped HP6.
    pub urdf: String,
    /// OPW lengths; default the HP6's.
    pub opw: Option<[f64; 7]>,
    /// TCP offset from the flange along the flange Z (m).
    pub tcp_z_m: f64,
}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec {
            urdf: String::new(),
            opw: None,
            tcp_z_m: 0.10,
        }
    }
}

/// The cell file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// Job name.
    #[serde(default = "default_job")]
    pub job: String,
    /// Robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// Roles.
    #[serde(default)]
    pub roles: Roles,
    /// Motion.
    #[serde(default)]
    pub motion: Motion,
    /// Parts.
    pub part: Vec<PartSpec>,
}

fn default_job() -> String {
    "PICKPLC".into()
}

/// Glob with `*` only.
pub fn matches(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let mut rest = name;
    for (i, p) in parts.iter().enumerate() {
        if i == 0 {
            let Some(r) = rest.strip_prefix(p) else {
                return false;
            };
            rest = r;
        } else if i == parts.len() - 1 {
            return rest.ends_with(p);
        } else {
            let Some(k) = rest.find(p) else { return false };
            rest = &rest[k + p.len()..];
        }
    }
    true
}

fn part_pose(p: &PartSpec) -> Result<Pose, CadError> {
    if p.xyz_m.iter().chain(&p.rpy_deg).any(|v| !v.is_finite()) {
        return Err(CadError::NonFinite {
            what: format!("part `{}` pose", p.name),
        });
    }
    let [r, pi, y] = p.rpy_deg.map(f64::to_radians);
    Ok(Pose::from_parts(
        Translation3::new(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]),
        UnitQuaternion::from_euler_angles(r, pi, y),
    ))
}

/// A planned move.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Move {
    /// `joint` or `linear`.
    pub kind: &'static str,
    /// TCP [x, y, z mm, rx, ry, rz deg].
    pub tcp: [f64; 6],
    /// Joint values (degrees).
    pub joints_deg: [f64; 6],
}

/// A part's frames.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartPlan {
    /// Part name.
    pub name: String,
    /// Target name.
    pub target: String,
    /// Pick TCP [mm, deg].
    pub pick: [f64; 6],
    /// Place TCP [mm, deg].
    pub place: [f64; 6],
}

/// The plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Parts and their frames.
    pub parts: Vec<PartPlan>,
    /// Moves in order.
    pub moves: Vec<Move>,
    /// Estimated cycle time (s): joint moves at the joint speed limit × `joint_pct`, linear moves at
    /// `linear_mm_s`, plus dwells (no acceleration phases).
    pub cycle_time_s: f64,
    /// The INFORM job.
    #[serde(skip)]
    pub job: Job,
}

fn mm_deg(p: &Pose) -> [f64; 6] {
    let t = p.translation.vector * 1000.0;
    let (r, pi, y) = p.rotation.euler_angles();
    // Rounded to 1 nm / 1e-9 degree so JSON and job files show 290, not 290.00000000000006.
    let clean = |v: f64| {
        let r = (v * 1e6).round() / 1e6;
        if r == 0.0 {
            0.0
        } else {
            r
        }
    };
    [
        t.x,
        t.y,
        t.z,
        r.to_degrees(),
        pi.to_degrees(),
        y.to_degrees(),
    ]
    .map(clean)
}

/// Reads and plans a cell file.
pub fn plan_file(path: &Path) -> Result<Plan, CadError> {
    let text = std::fs::read_to_string(path).map_err(|e| CadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let spec: CellSpec = toml::from_str(&text).map_err(|e| CadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let robot = if spec.robot.urdf.is_empty() {
        Robot::from_urdf_str(crate::HP6_URDF, "motoman_hp6.urdf (built in)", None)?
    } else {
        Robot::from_urdf_file(&dir.join(&spec.robot.urdf), None)?
    };
    let params = spec.robot.opw.map_or(OpwParams::HP6, |o| OpwParams {
        a1: o[0],
        a2: o[1],
        b: o[2],
        c1: o[3],
        c2: o[4],
        c3: o[5],
        c4: o[6],
    });
    plan(&spec, &Kinematics::new(robot, params)?)
}

/// Plans `spec` for `kin`.
pub fn plan(spec: &CellSpec, kin: &Kinematics) -> Result<Plan, CadError> {
    let mut picks: Vec<&PartSpec> = spec
        .part
        .iter()
        .filter(|p| matches(&spec.roles.pick, &p.name))
        .collect();
    let mut places: Vec<&PartSpec> = spec
        .part
        .iter()
        .filter(|p| matches(&spec.roles.place, &p.name))
        .collect();
    picks.sort_by(|a, b| a.name.cmp(&b.name));
    places.sort_by(|a, b| a.name.cmp(&b.name));
    for p in &spec.part {
        let known = matches(&spec.roles.pick, &p.name)
            || matches(&spec.roles.place, &p.name)
            || spec.roles.obstacles.iter().any(|o| matches(o, &p.name));
        if !known {
            return Err(CadError::Urdf {
                source_name: "cell".into(),
                message: format!(
                    "part `{}` matches no role (pick `{}`, place `{}`, obstacles {:?})",
                    p.name, spec.roles.pick, spec.roles.place, spec.roles.obstacles
                ),
            });
        }
    }
    if picks.is_empty() || picks.len() != places.len() {
        return Err(CadError::Urdf {
            source_name: "cell".into(),
            message: format!(
                "{} parts to pick and {} place targets; expected the same number, at least one",
                picks.len(),
                places.len()
            ),
        });
    }
    let m = &spec.motion;
    let tcp_offset = Pose::translation(0.0, 0.0, spec.robot.tcp_z_m);
    let home: Joints = m.home_deg.map(f64::to_radians);
    kin.robot.check_limits(&home)?;
    let mut q = home;
    let mut moves = Vec::new();
    let mut positions = Vec::new();
    let mut insts = vec![Inst::Comment("GENERATED BY CELLCTL".into())];
    let mut cycle = 0.0;
    let mut go = |kind: &'static str,
                  tcp: Pose,
                  label: &str,
                  q: &mut Joints,
                  insts: &mut Vec<Inst>|
     -> Result<(), CadError> {
        let flange = tcp * tcp_offset.inverse();
        let next = kin.ik(&flange, q).map_err(|e| match e {
            CadError::Unreachable { pose, reason } => CadError::Unreachable {
                pose: format!("{label} {pose}"),
                reason,
            },
            other => other,
        })?;
        cycle += if kind == "joint" {
            kin.robot
                .joints
                .iter()
                .zip(next.iter().zip(q.iter()))
                .map(|(j, (a, b))| (a - b).abs() / (j.velocity * m.joint_pct / 100.0))
                .fold(0.0, f64::max)
        } else {
            let a = kin.fk(q) * tcp_offset;
            (tcp.translation.vector - a.translation.vector).norm() * 1000.0 / m.linear_mm_s
        };
        *q = next;
        let rconf = figure(&next);
        let pos = positions.len();
        // Store exactly what the job file will say: mm to 3 decimals, degrees to 4.
        let v = mm_deg(&tcp);
        let values: [f64; 6] = std::array::from_fn(|i| {
            let scale = if i < 3 { 1e3 } else { 1e4 };
            let r = (v[i] * scale).round() / scale;
            if r == 0.0 {
                0.0
            } else {
                r
            }
        });
        positions.push(Rectan {
            values,
            rconf,
            tool: 1,
        });
        insts.push(if kind == "joint" {
            Inst::MovJ {
                pos,
                vj_pct: m.joint_pct,
                pl: Some(3),
            }
        } else {
            Inst::MovL {
                pos,
                v_mm_s: m.linear_mm_s,
                pl: Some(0),
            }
        });
        moves.push(Move {
            kind,
            tcp: mm_deg(&tcp),
            joints_deg: next.map(f64::to_degrees),
        });
        Ok(())
    };
    let home_tcp = kin.fk(&home) * tcp_offset;
    go("joint", home_tcp, "home", &mut q, &mut insts)?;
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let mut parts = Vec::new();
    for (part, target) in picks.iter().zip(&places) {
        let pp = part_pose(part)?;
        let tp = part_pose(target)?;
        let h = part.shape.height();
        // Pick: centre of the top face, tool Z into the face (along the part's −Z).
        let top = pp * Point3::new(0.0, 0.0, h);
        let pick = Pose::from_parts(Translation3::from(top.coords), pp.rotation * down);
        // Place: the target origin marks the part's bottom centre; TCP = origin + height along its Z.
        let at = tp * Point3::new(0.0, 0.0, h);
        let place = Pose::from_parts(Translation3::from(at.coords), tp.rotation * down);
        let up = |p: &Pose| p * Pose::translation(0.0, 0.0, -m.approach_mm * 1e-3);
        insts.push(Inst::Comment(
            format!("PICK {}", part.name.to_uppercase())
                .chars()
                .take(32)
                .collect(),
        ));
        go(
            "joint",
            up(&pick),
            &format!("above {}", part.name),
            &mut q,
            &mut insts,
        )?;
        go(
            "linear",
            pick,
            &format!("pick {}", part.name),
            &mut q,
            &mut insts,
        )?;
        insts.push(Inst::Dout {
            output: m.vacuum_output,
            on: true,
        });
        insts.push(Inst::Timer { t_s: m.dwell_s });
        go(
            "linear",
            up(&pick),
            &format!("lift {}", part.name),
            &mut q,
            &mut insts,
        )?;
        insts.push(Inst::Comment(
            format!("PLACE ON {}", target.name.to_uppercase())
                .chars()
                .take(32)
                .collect(),
        ));
        go(
            "joint",
            up(&place),
            &format!("above {}", target.name),
            &mut q,
            &mut insts,
        )?;
        go(
            "linear",
            place,
            &format!("place {}", part.name),
            &mut q,
            &mut insts,
        )?;
        insts.push(Inst::Dout {
            output: m.vacuum_output,
            on: false,
        });
        insts.push(Inst::Timer { t_s: m.dwell_s });
        go(
            "linear",
            up(&place),
            &format!("retreat {}", target.name),
            &mut q,
            &mut insts,
        )?;
        parts.push(PartPlan {
            name: part.name.clone(),
            target: target.name.clone(),
            pick: mm_deg(&pick),
            place: mm_deg(&place),
        });
    }
    go("joint", home_tcp, "home", &mut q, &mut insts)?;
    cycle += 2.0 * m.dwell_s * parts.len() as f64;
    let job = Job {
        name: spec.job.clone(),
        date: "2026/01/01 00:00".into(),
        comment: Some("CELLCTL PICK AND PLACE".into()),
        positions,
        instructions: insts,
    };
    job.validate(Target::Dx100)?;
    Ok(Plan {
        parts,
        moves,
        cycle_time_s: cycle,
        job,
    })
}

/// RCONF figure of a solution (docs/jbi.md §4.2). Uncertain mapping, documented: flip from the
/// sign of B (q5 relative to flange-down), lower arm when the U joint is negative, front always
/// (this planner only accepts front solutions from the closest-configuration search), R/T/S ≥ 180°.
fn figure(q: &Joints) -> [u8; 6] {
    let ge180 = |v: f64| u8::from(v >= std::f64::consts::PI);
    [
        u8::from(q[4] >= 0.0),
        u8::from(q[2] < 0.0),
        0,
        ge180(q[3]),
        ge180(q[5]),
        ge180(q[0]),
    ]
}
