//! A cell described in `cell.toml` → pick and place frames → checked moves → an INFORM job.
//!
//! Parts are given in the cell file as primitive solids with poses (this is the stand-in for a CAD
//! assembly until glTF/STL import lands). Roles come from name patterns (`cup*` pick, `target*`
//! place, obstacles listed), pairing is by name order.

use std::path::Path;

use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::collision::{self, Solid, Tool};
use crate::jbi::{Inst, Job, Rectan, Target};
use crate::robot::{Joints, Pose};
use crate::trajectory::{Segment, Timed, Trajectory};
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
    /// Solid (default: a frame without a solid, e.g. a place target).
    #[serde(default = "frame")]
    pub shape: Shape,
    /// An STL or OBJ file (relative to the cell file, in the cell's `unit`) giving the solid instead
    /// of `shape`; the part's bounding box in the robot frame is used.
    #[serde(default)]
    pub mesh: Option<String>,
    /// Position of the part frame (m): the bottom centre for `shape`, the mesh origin for `mesh`.
    pub xyz_m: [f64; 3],
    /// Orientation, fixed-axis roll-pitch-yaw (degrees).
    #[serde(default)]
    pub rpy_deg: [f64; 3],
    /// Orientation as a quaternion x, y, z, w (instead of `rpy_deg`).
    #[serde(default)]
    pub quat_xyzw: Option<[f64; 4]>,
}

fn frame() -> Shape {
    Shape::Frame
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
    /// Retreat distance after placing (mm); default: the approach distance.
    pub retreat_mm: Option<f64>,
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
            approach_mm: 150.0,
            retreat_mm: None,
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
    /// OPW lengths a1, a2, b, c1, c2, c3, c4 (m); default: measured from the URDF.
    pub opw: Option<[f64; 7]>,
    /// TCP offset from the flange along the flange Z (m).
    pub tcp_z_m: f64,
    /// Radius of the tool body for the collision check (m).
    pub tool_radius_m: f64,
    /// Robot base position in the cell/assembly frame (m).
    pub base_xyz_m: [f64; 3],
    /// Robot base orientation in the cell/assembly frame (roll-pitch-yaw, degrees).
    pub base_rpy_deg: [f64; 3],
}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec {
            urdf: String::new(),
            opw: None,
            tcp_z_m: 0.10,
            tool_radius_m: 0.02,
            base_xyz_m: [0.0; 3],
            base_rpy_deg: [0.0; 3],
        }
    }
}

/// Length unit of an assembly file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unit {
    /// Metres (glTF's own).
    #[default]
    M,
    /// Millimetres (some CAD exports).
    Mm,
}

/// The cell file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// Job name.
    #[serde(default = "default_job")]
    pub job: String,
    /// A glTF assembly (relative to the cell file) whose named nodes are the parts.
    #[serde(default)]
    pub assembly: Option<String>,
    /// Up axis of the assembly file.
    #[serde(default)]
    pub up_axis: crate::assembly::UpAxis,
    /// Length unit of the assembly file.
    #[serde(default)]
    pub unit: Unit,
    /// Robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// Roles.
    #[serde(default)]
    pub roles: Roles,
    /// Motion.
    #[serde(default)]
    pub motion: Motion,
    /// Parts given inline (primitive solids or STL/OBJ meshes), in addition to the assembly's.
    #[serde(default)]
    pub part: Vec<PartSpec>,
    /// Explicit pairing part → target; default: by name order.
    #[serde(default)]
    pub pairs: std::collections::BTreeMap<String, String>,
}

impl CellSpec {
    /// Defaults for a bare assembly file: default roles, the shipped HP6, the default suction tool.
    pub fn for_assembly(file_name: &str) -> CellSpec {
        CellSpec {
            job: default_job(),
            assembly: Some(file_name.to_string()),
            up_axis: Default::default(),
            unit: Unit::M,
            robot: RobotSpec::default(),
            roles: Roles::default(),
            motion: Motion::default(),
            part: Vec::new(),
            pairs: Default::default(),
        }
    }
}

/// Turns assembly nodes into parts: mesh nodes become boxes of their bounding box (bottom centre at
/// the box's bottom face), nodes without a mesh become frames (place targets).
pub fn parts_from_assembly(nodes: &[crate::assembly::AssemblyNode]) -> Vec<PartSpec> {
    nodes
        .iter()
        .map(|n| match n.aabb {
            Some((lo, hi)) => PartSpec {
                name: n.name.clone(),
                shape: Shape::Box {
                    size_m: [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
                },
                mesh: None,
                xyz_m: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]],
                rpy_deg: [0.0; 3],
                quat_xyzw: None,
            },
            None => {
                let t = n.pose.translation.vector;
                let (r, p, y) = n.pose.rotation.euler_angles();
                PartSpec {
                    name: n.name.clone(),
                    shape: Shape::Frame,
                    mesh: None,
                    xyz_m: [t.x, t.y, t.z],
                    rpy_deg: [r.to_degrees(), p.to_degrees(), y.to_degrees()],
                    quat_xyzw: None,
                }
            }
        })
        .collect()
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
    let q = p.quat_xyzw.unwrap_or([0.0, 0.0, 0.0, 1.0]);
    if p.xyz_m
        .iter()
        .chain(&p.rpy_deg)
        .chain(&q)
        .any(|v| !v.is_finite())
    {
        return Err(CadError::NonFinite {
            what: format!("part `{}` pose", p.name),
        });
    }
    let rot = match p.quat_xyzw {
        Some([x, y, z, w]) => UnitQuaternion::try_new(nalgebra::Quaternion::new(w, x, y, z), 1e-12)
            .ok_or_else(|| CadError::NonFinite {
                what: format!("part `{}` quaternion (zero length)", p.name),
            })?,
        None => {
            let [r, pi, y] = p.rpy_deg.map(f64::to_radians);
            UnitQuaternion::from_euler_angles(r, pi, y)
        }
    };
    Ok(Pose::from_parts(
        Translation3::new(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]),
        rot,
    ))
}

/// A bounding box in the robot frame as a box part standing at its bottom centre.
fn box_part(name: &str, lo: [f64; 3], hi: [f64; 3]) -> PartSpec {
    PartSpec {
        name: name.to_string(),
        shape: Shape::Box {
            size_m: [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
        },
        mesh: None,
        xyz_m: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]],
        rpy_deg: [0.0; 3],
        quat_xyzw: None,
    }
}

/// Resolves mesh parts into boxes and moves every part from the cell frame into the robot base frame.
fn resolve_parts(spec: &mut CellSpec, dir: &Path, scale: f64) -> Result<(), CadError> {
    let base = robot_base(&spec.robot)?;
    let to_robot = base.inverse();
    let mut out = Vec::with_capacity(spec.part.len());
    for p in &spec.part {
        let pose = part_pose(p)?;
        match &p.mesh {
            Some(file) => {
                let mut lo = [f64::MAX; 3];
                let mut hi = [f64::MIN; 3];
                for v in crate::mesh::vertices(&dir.join(file))? {
                    let w = to_robot * pose * Point3::new(v[0] * scale, v[1] * scale, v[2] * scale);
                    for i in 0..3 {
                        lo[i] = lo[i].min(w[i]);
                        hi[i] = hi[i].max(w[i]);
                    }
                }
                out.push(box_part(&p.name, lo, hi));
            }
            None => {
                let r = to_robot * pose;
                let t = r.translation.vector;
                let (a, b, c) = r.rotation.euler_angles();
                out.push(PartSpec {
                    xyz_m: [t.x, t.y, t.z],
                    rpy_deg: [a.to_degrees(), b.to_degrees(), c.to_degrees()],
                    quat_xyzw: None,
                    ..p.clone()
                });
            }
        }
    }
    spec.part = out;
    Ok(())
}

/// Where the robot base is in the cell (assembly) frame.
fn robot_base(r: &RobotSpec) -> Result<Pose, CadError> {
    if r.base_xyz_m
        .iter()
        .chain(&r.base_rpy_deg)
        .any(|v| !v.is_finite())
    {
        return Err(CadError::NonFinite {
            what: "robot base pose".into(),
        });
    }
    let [a, b, c] = r.base_rpy_deg.map(f64::to_radians);
    Ok(Pose::from_parts(
        Translation3::new(r.base_xyz_m[0], r.base_xyz_m[1], r.base_xyz_m[2]),
        UnitQuaternion::from_euler_angles(a, b, c),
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
    /// Cycle time of the timed trajectory (s): minimum-jerk segments whose peak speed is the joint
    /// speed limit × `joint_pct` or `linear_mm_s`, plus the vacuum dwells.
    pub cycle_time_s: f64,
    /// The INFORM job.
    #[serde(skip)]
    pub job: Job,
    /// The timed trajectory (sample it with [`Trajectory::sample`]).
    #[serde(skip)]
    pub trajectory: Trajectory,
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
    plan_file_with_robot(path, None)
}

/// Reads and plans a cell file (`.toml`, or a bare `.gltf`/`.glb` with default roles); `robot`
/// overrides the cell's URDF.
pub fn plan_file_with_robot(path: &Path, robot_urdf: Option<&Path>) -> Result<Plan, CadError> {
    let (spec, dir) = read_resolved(path)?;
    let kin = load_kinematics(&spec, &dir, robot_urdf)?;
    plan(&spec, &kin)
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
    if !spec.pairs.is_empty() {
        let mut paired = Vec::with_capacity(picks.len());
        for p in &picks {
            let t = spec.pairs.get(&p.name).ok_or_else(|| CadError::Urdf {
                source_name: "cell".into(),
                message: format!("part `{}` has no entry in [pairs]", p.name),
            })?;
            let target = places
                .iter()
                .find(|x| &x.name == t)
                .ok_or_else(|| CadError::Urdf {
                    source_name: "cell".into(),
                    message: format!("[pairs] {} = `{t}`: no place target of that name", p.name),
                })?;
            paired.push(*target);
        }
        places = paired;
    }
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
    let mut segments: Vec<Timed> = Vec::new();
    let mut seg_held: Vec<Option<usize>> = Vec::new();
    let mut seg_located: Vec<Vec<Pose>> = Vec::new();
    let mut go = |kind: &'static str,
                  tcp: Pose,
                  label: &str,
                  q: &mut Joints,
                  insts: &mut Vec<Inst>,
                  segments: &mut Vec<Timed>,
                  vacuum: bool|
     -> Result<(), CadError> {
        let flange = tcp * tcp_offset.inverse();
        let next = kin.ik(&flange, q).map_err(|e| match e {
            CadError::Unreachable { pose, reason } => CadError::Unreachable {
                pose: format!("{label} {pose}"),
                reason,
            },
            other => other,
        })?;
        let t0_s = segments
            .last()
            .map_or(0.0, |s: &Timed| s.t0_s + s.duration_s);
        let (segment, duration_s) = if kind == "joint" {
            (
                Segment::Joint { from: *q, to: next },
                Trajectory::joint_duration(kin, q, &next, m.joint_pct),
            )
        } else {
            let from = kin.fk(q) * tcp_offset;
            (
                Segment::Linear { from, to: tcp },
                Trajectory::linear_duration(&from, &tcp, m.linear_mm_s * 1e-3),
            )
        };
        segments.push(Timed {
            segment,
            t0_s,
            duration_s,
            vacuum,
            label: label.to_string(),
        });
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
    let mut located: Vec<Pose> = picks
        .iter()
        .map(|p| part_pose(p))
        .collect::<Result<_, _>>()?;
    let mut held: Option<usize> = None;
    let dwell = |segments: &mut Vec<Timed>, q: &Joints, vacuum: bool, label: String| {
        let t0_s = segments
            .last()
            .map_or(0.0, |s: &Timed| s.t0_s + s.duration_s);
        segments.push(Timed {
            segment: Segment::Dwell { at: *q },
            t0_s,
            duration_s: m.dwell_s,
            vacuum,
            label,
        });
    };
    // A dwell (vacuum switching) at the current joints, with the carried part and the part
    // locations it happens with.
    macro_rules! stand {
        ($vac:expr, $label:expr) => {{
            dwell(&mut segments, &q, $vac, $label);
            seg_held.push(held);
            seg_located.push(located.clone());
        }};
    }
    macro_rules! mv {
        ($kind:expr, $tcp:expr, $label:expr, $vac:expr) => {{
            go(
                $kind,
                $tcp,
                &$label,
                &mut q,
                &mut insts,
                &mut segments,
                $vac,
            )?;
            seg_held.push(held);
            seg_located.push(located.clone());
        }};
    }
    mv!("joint", home_tcp, String::from("home"), false);
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let mut parts = Vec::new();
    for (pi, (part, target)) in picks.iter().zip(&places).enumerate() {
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
        let retreat = |p: &Pose| {
            p * Pose::translation(0.0, 0.0, -m.retreat_mm.unwrap_or(m.approach_mm) * 1e-3)
        };
        insts.push(Inst::Comment(
            format!("PICK {}", part.name.to_uppercase())
                .chars()
                .take(32)
                .collect(),
        ));
        mv!("joint", up(&pick), format!("above {}", part.name), false);
        mv!("linear", pick, format!("pick {}", part.name), false);
        insts.push(Inst::Dout {
            output: m.vacuum_output,
            on: true,
        });
        insts.push(Inst::Timer { t_s: m.dwell_s });
        held = Some(pi);
        stand!(true, format!("grip {}", part.name));
        mv!("linear", up(&pick), format!("lift {}", part.name), true);
        insts.push(Inst::Comment(
            format!("PLACE ON {}", target.name.to_uppercase())
                .chars()
                .take(32)
                .collect(),
        ));
        mv!("joint", up(&place), format!("above {}", target.name), true);
        mv!("linear", place, format!("place {}", part.name), true);
        insts.push(Inst::Dout {
            output: m.vacuum_output,
            on: false,
        });
        insts.push(Inst::Timer { t_s: m.dwell_s });
        held = None;
        located[pi] = tp;
        stand!(false, format!("release {}", part.name));
        mv!(
            "linear",
            retreat(&place),
            format!("retreat {}", target.name),
            false
        );
        parts.push(PartPlan {
            name: part.name.clone(),
            target: target.name.clone(),
            pick: mm_deg(&pick),
            place: mm_deg(&place),
        });
    }
    mv!("joint", home_tcp, String::from("home"), false);
    let trajectory = Trajectory {
        segments,
        tcp_offset,
    };
    // Collision check of the swept path at 100 Hz.
    let samples = trajectory.sample(kin, 100.0)?;
    let labels: Vec<String> = trajectory
        .segments
        .iter()
        .map(|s| s.label.clone())
        .collect();
    let obstacles: Vec<Solid> = spec
        .part
        .iter()
        .filter(|p| spec.roles.obstacles.iter().any(|o| matches(o, &p.name)))
        .map(|p| {
            Ok(Solid {
                name: p.name.clone(),
                shape: p.shape,
                pose: part_pose(p)?,
            })
        })
        .collect::<Result<_, CadError>>()?;
    let solids: Vec<Solid> = picks
        .iter()
        .map(|p| {
            Ok(Solid {
                name: p.name.clone(),
                shape: p.shape,
                pose: part_pose(p)?,
            })
        })
        .collect::<Result<_, CadError>>()?;
    let held_at: Vec<Option<usize>> = samples.iter().map(|s| seg_held[s.segment]).collect();
    let located_at: Vec<Vec<Pose>> = samples
        .iter()
        .map(|s| seg_located[s.segment].clone())
        .collect();
    let tool = Tool {
        length_m: spec.robot.tcp_z_m,
        radius_m: spec.robot.tool_radius_m,
    };
    collision::check(
        &samples,
        &labels,
        &tool,
        &obstacles,
        &solids,
        &held_at,
        &located_at,
    )?;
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
        cycle_time_s: trajectory.duration_s(),
        job,
        trajectory,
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

/// The kinematics a cell plans with: `robot_urdf`, else the cell's URDF, else the shipped HP6;
/// OPW lengths from the cell file if given, else measured from the URDF's axes.
fn load_kinematics(
    spec: &CellSpec,
    dir: &Path,
    robot_urdf: Option<&Path>,
) -> Result<Kinematics, CadError> {
    let robot = match robot_urdf {
        Some(urdf) => Robot::from_urdf_file(urdf, None)?,
        None if spec.robot.urdf.is_empty() => {
            Robot::from_urdf_str(crate::HP6_URDF, "motoman_hp6.urdf (built in)", None)?
        }
        None => Robot::from_urdf_file(&dir.join(&spec.robot.urdf), None)?,
    };
    match spec.robot.opw {
        Some(o) => Kinematics::new(
            robot,
            OpwParams {
                a1: o[0],
                a2: o[1],
                b: o[2],
                c1: o[3],
                c2: o[4],
                c3: o[5],
                c4: o[6],
            },
        ),
        None => Kinematics::from_urdf(robot),
    }
}

/// The kinematics `path` plans with (see [`plan_file_with_robot`]).
pub fn kinematics_for(path: &Path, robot_urdf: Option<&Path>) -> Result<Kinematics, CadError> {
    let (spec, dir) = read_spec(path)?;
    load_kinematics(&spec, &dir, robot_urdf)
}

/// Reads a cell file, or makes the default spec for a bare assembly; returns it with its directory.
fn read_spec(path: &Path) -> Result<(CellSpec, std::path::PathBuf), CadError> {
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("gltf") | Some("glb")) {
        if !path.exists() {
            return Err(CadError::Io {
                path: path.display().to_string(),
                message: "no such file".into(),
            });
        }
        let name = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        return Ok((CellSpec::for_assembly(&name), dir));
    }
    let text = std::fs::read_to_string(path).map_err(|e| CadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let spec = toml::from_str(&text).map_err(|e| CadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok((spec, dir))
}

/// The parts of a cell file in the robot base frame (assembly, meshes and base pose resolved),
/// and the index of the first part to pick (the one a plan's `parts[0]` describes).
pub fn resolved_parts(path: &Path) -> Result<(Vec<PartSpec>, usize), CadError> {
    let (spec, _) = read_resolved(path)?;
    let mut picks: Vec<(usize, &PartSpec)> = spec
        .part
        .iter()
        .enumerate()
        .filter(|(_, p)| matches(&spec.roles.pick, &p.name))
        .collect();
    picks.sort_by(|a, b| a.1.name.cmp(&b.1.name));
    let first = picks
        .first()
        .map(|(i, _)| *i)
        .ok_or_else(|| CadError::Urdf {
            source_name: "cell".into(),
            message: format!("no part matches the pick pattern `{}`", spec.roles.pick),
        })?;
    Ok((spec.part.clone(), first))
}

/// Reads a cell file and resolves its parts: the assembly's nodes, inline and mesh parts, all in the
/// robot base frame.
fn read_resolved(path: &Path) -> Result<(CellSpec, std::path::PathBuf), CadError> {
    let (mut spec, dir) = read_spec(path)?;
    let scale = if spec.unit == Unit::Mm { 1e-3 } else { 1.0 };
    if let Some(a) = &spec.assembly {
        let bare = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
        let file = if bare {
            path.to_path_buf()
        } else {
            dir.join(a)
        };
        let nodes = crate::assembly::load(&file, spec.up_axis, scale)?;
        let mut parts = parts_from_assembly(&nodes);
        parts.append(&mut spec.part);
        spec.part = parts;
    }
    resolve_parts(&mut spec, &dir, scale)?;
    Ok((spec, dir))
}
