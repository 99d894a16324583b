//! The cell file's schema (`cell.toml`: parts, roles, pairs, motion, robot) and how a cell file is
//! read and resolved: a bare glTF assembly gets the default spec, assembly nodes and meshes become
//! parts in the robot base frame.

use std::path::Path;

use nalgebra::{Point3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::robot::Pose;
use crate::CadError;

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
    pub(crate) fn height(&self) -> f64 {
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
    /// Where the part came from, for messages (`glTF node `cell/rack/cup1``); none for parts
    /// written in the cell file.
    #[serde(skip)]
    pub origin: Option<String>,
    /// The other names roles match besides `name`: a STEP instance's product name and path.
    #[serde(skip)]
    pub aliases: Vec<String>,
}

impl PartSpec {
    /// Whether the role pattern `pattern` matches the part: its name, or one of its aliases.
    pub fn answers(&self, pattern: &str) -> bool {
        matches(pattern, &self.name) || self.aliases.iter().any(|a| matches(pattern, a))
    }

    /// `part `name`` and, for an imported part, where it came from.
    pub fn describe(&self) -> String {
        match &self.origin {
            Some(o) => format!("part `{}` ({o})", self.name),
            None => format!("part `{}`", self.name),
        }
    }
}

pub(crate) fn frame() -> Shape {
    Shape::Frame
}

/// An output number: an integer, refused with its range when it is not one.
fn output_number<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u16, D::Error> {
    let v = i64::deserialize(d)?;
    u16::try_from(v)
        .ok()
        .filter(|n| (1..=4096).contains(n))
        .ok_or_else(|| {
            serde::de::Error::custom(format!("{v}: expected an output number OT#(1)-OT#(4096)"))
        })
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
    /// What a part that matches no role is: `obstacle` (solids; frames are ignored), `ignore`,
    /// or `error`.
    pub unmatched: Unmatched,
}

/// The policy for parts that match no role.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unmatched {
    /// Solids are obstacles for the collision check; frames are ignored.
    #[default]
    Obstacle,
    /// Left out of planning.
    Ignore,
    /// Refused with an error naming the part.
    Error,
}

impl Default for Roles {
    fn default() -> Self {
        Roles {
            pick: "cup*".into(),
            place: "target*".into(),
            obstacles: vec!["table*".into(), "fixture*".into(), "obstacle*".into()],
            unmatched: Unmatched::Obstacle,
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
    #[serde(deserialize_with = "output_number")]
    pub vacuum_output: u16,
    /// How far the place pose goes beyond the CAD contact, along the tool axis into the tool's
    /// compliance (mm): at the CAD contact itself a correct cell reads about 0 N, so a supervisor
    /// can tell "placed" from "nothing there" only if the tool presses a little (the default
    /// bellows: 2 N/mm, so 2.5 mm is 5 N).
    pub press_mm: f64,
    /// A general input (IN#) the job waits for before each release (`WAIT IN#(n)=ON` before the
    /// vacuum goes off): `cellctl run --job` sets it once the force shows the contact, so a missing
    /// surface keeps the part. Needs `press_mm` > 0.
    pub release_input: Option<u16>,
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
            press_mm: 0.0,
            release_input: None,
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
    /// The controller's robot frame, which job positions are in: `"base_link"` (the URDF root),
    /// a link name, or `{ xyz_m = [x, y, z] }` from the root. Default: the URDF's `base` link, else
    /// the S axis at the L-axis height (`docs/jbi.md` §7).
    pub frame: Option<crate::robot::RobotFrame>,
    /// The flange link (default `tool0`, else the chain's last link).
    pub flange_link: Option<String>,
    /// The flange normal in the flange link's frame, when the URDF's is wrong: `x`, `-x`, `y`,
    /// `-y`, `z` or `-z`. Default: the last joint's axis, pointing away from the wrist centre.
    pub tool_axis: Option<String>,
    /// The controller's tool number of the TCP (`///TOOL n`, 0–63; 0 is the bare flange).
    pub tool: u8,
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
            frame: None,
            flange_link: None,
            tool_axis: None,
            tool: 1,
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
    /// A glTF or STEP assembly (relative to the cell file) whose named nodes (instances) are the
    /// parts.
    #[serde(default)]
    pub assembly: Option<String>,
    /// Up axis of the assembly file (default: Y for glTF, Z for STEP).
    #[serde(default)]
    pub up_axis: Option<crate::assembly::UpAxis>,
    /// Length unit of the assembly file (glTF; a STEP file carries its own).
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
        .filter(|n| !n.group)
        .map(|n| {
            let mut p = part_of_node(n);
            match &n.step {
                Some(s) => {
                    let by = if s.named_by_path {
                        format!("named by its path: instance name `{}` repeats", s.instance)
                    } else {
                        "named by its instance name".to_string()
                    };
                    p.origin = Some(format!(
                        "STEP instance `{}` of product `{}`, {by}",
                        n.path, s.product
                    ));
                    p.aliases = vec![s.product.clone(), n.path.clone()];
                }
                None => p.origin = Some(format!("glTF node `{}`", n.path)),
            }
            p
        })
        .collect()
}

fn part_of_node(n: &crate::assembly::AssemblyNode) -> PartSpec {
    {
        match n.aabb {
            Some((lo, hi)) => PartSpec {
                name: n.name.clone(),
                shape: Shape::Box {
                    size_m: [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
                },
                mesh: None,
                xyz_m: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]],
                rpy_deg: [0.0; 3],
                quat_xyzw: None,
                origin: None,
                aliases: Vec::new(),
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
                    origin: None,
                    aliases: Vec::new(),
                }
            }
        }
    }
}

pub(crate) fn default_job() -> String {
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

pub(crate) fn part_pose(p: &PartSpec) -> Result<Pose, CadError> {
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
pub(crate) fn box_part(name: &str, lo: [f64; 3], hi: [f64; 3]) -> PartSpec {
    PartSpec {
        name: name.to_string(),
        shape: Shape::Box {
            size_m: [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
        },
        mesh: None,
        xyz_m: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]],
        rpy_deg: [0.0; 3],
        quat_xyzw: None,
        origin: None,
        aliases: Vec::new(),
    }
}

/// Resolves mesh parts into boxes and moves every part from the cell frame into the robot base frame.
pub(crate) fn resolve_parts(spec: &mut CellSpec, dir: &Path, scale: f64) -> Result<(), CadError> {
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
                let mut b = box_part(&p.name, lo, hi);
                b.origin.clone_from(&p.origin);
                out.push(b);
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
pub(crate) fn robot_base(r: &RobotSpec) -> Result<Pose, CadError> {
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

/// Reads a cell file, or makes the default spec for a bare assembly; returns it with its directory.
pub(crate) fn read_spec(path: &Path) -> Result<(CellSpec, std::path::PathBuf), CadError> {
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("gltf") | Some("glb")) || crate::step::is_step(path) {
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
    let text = std::fs::read_to_string(path).map_err(|source| CadError::Read {
        path: path.display().to_string(),
        source,
    })?;
    let spec: CellSpec = toml::from_str(&text).map_err(|source| CadError::Toml {
        path: path.display().to_string(),
        source,
    })?;
    spec.validate(&path.display().to_string())?;
    Ok((spec, dir))
}

/// A value outside what it may be, in cell file `path`.
fn bad_field(path: &str, field: &str, value: String, expected: &str) -> CadError {
    CadError::Field {
        path: path.to_string(),
        field: field.to_string(),
        value,
        expected: expected.to_string(),
    }
}

fn in_range(
    path: &str,
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    expected: &str,
) -> Result<(), CadError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad_field(path, field, format!("{v}"), expected))
    }
}

fn all_finite(path: &str, field: &str, v: &[f64]) -> Result<(), CadError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(bad_field(path, field, format!("{v:?}"), "finite numbers"))
    }
}

impl CellSpec {
    /// Checks every value against what it may be, naming the file, the field and the value: a
    /// bad value is refused where the user wrote it, not later in the job it would make.
    pub fn validate(&self, path: &str) -> Result<(), CadError> {
        let m = &self.motion;
        in_range(
            path,
            "motion.approach_mm",
            m.approach_mm,
            0.1,
            1000.0,
            "0.1-1000 mm, the approach above the part along the tool axis",
        )?;
        if let Some(r) = m.retreat_mm {
            in_range(
                path,
                "motion.retreat_mm",
                r,
                0.1,
                1000.0,
                "0.1-1000 mm, the retreat after placing",
            )?;
        }
        in_range(
            path,
            "motion.linear_mm_s",
            m.linear_mm_s,
            0.1,
            1500.0,
            "0.1-1500 mm/s (a job's V= range)",
        )?;
        in_range(
            path,
            "motion.joint_pct",
            m.joint_pct,
            0.01,
            100.0,
            "0.01-100 % of the joints' maximum speed (a job's VJ= range)",
        )?;
        in_range(
            path,
            "motion.dwell_s",
            m.dwell_s,
            0.01,
            655.35,
            "0.01-655.35 s (a job's TIMER range)",
        )?;
        if !(1..=4096).contains(&m.vacuum_output) {
            return Err(bad_field(
                path,
                "motion.vacuum_output",
                m.vacuum_output.to_string(),
                "an output number OT#(1)-OT#(4096)",
            ));
        }
        in_range(
            path,
            "motion.press_mm",
            m.press_mm,
            0.0,
            20.0,
            "0-20 mm beyond the CAD contact, within the tool's compliance",
        )?;
        if let Some(n) = m.release_input {
            if !(1..=4096).contains(&n) {
                return Err(bad_field(
                    path,
                    "motion.release_input",
                    n.to_string(),
                    "an input number IN#(1)-IN#(4096)",
                ));
            }
            if m.press_mm <= 0.0 {
                return Err(bad_field(
                    path,
                    "motion.release_input",
                    n.to_string(),
                    "motion.press_mm > 0 with it: at the CAD contact itself the force is about 0 N, \
                     so the supervisor could never see the contact and set the input",
                ));
            }
        }
        all_finite(path, "motion.home_deg", &m.home_deg)?;
        let r = &self.robot;
        in_range(
            path,
            "robot.tcp_z_m",
            r.tcp_z_m,
            1e-3,
            1.0,
            "0.001-1 m: the TCP along the flange's +Z (the tool's length)",
        )?;
        in_range(
            path,
            "robot.tool_radius_m",
            r.tool_radius_m,
            0.0,
            0.5,
            "0-0.5 m, the tool's radius for the collision check",
        )?;
        all_finite(path, "robot.base_xyz_m", &r.base_xyz_m)?;
        all_finite(path, "robot.base_rpy_deg", &r.base_rpy_deg)?;
        self.validate_parts(path)
    }

    fn validate_parts(&self, path: &str) -> Result<(), CadError> {
        for (i, p) in self.part.iter().enumerate() {
            let field = |f: &str| format!("part[{i}] `{}`.{f}", p.name);
            all_finite(path, &field("xyz_m"), &p.xyz_m)?;
            all_finite(path, &field("rpy_deg"), &p.rpy_deg)?;
            if let Some(q) = p.quat_xyzw {
                let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if !(n.is_finite() && n > 1e-9) {
                    return Err(bad_field(
                        path,
                        &field("quat_xyzw"),
                        format!("{q:?}"),
                        "a quaternion x, y, z, w of non-zero length",
                    ));
                }
            }
            let positive = |f: &str, v: f64| {
                in_range(
                    path,
                    &field(f),
                    v,
                    1e-6,
                    100.0,
                    "a size > 0 and at most 100 m",
                )
            };
            match p.shape {
                Shape::Cylinder { radius_m, height_m } => {
                    positive("shape.radius_m", radius_m)?;
                    positive("shape.height_m", height_m)?;
                }
                Shape::Box { size_m } => {
                    for (k, v) in size_m.iter().enumerate() {
                        positive(&format!("shape.size_m[{k}]"), *v)?;
                    }
                }
                Shape::Frame => {}
            }
        }
        Ok(())
    }
}

/// The parts of a cell file in the robot base frame (assembly, meshes and base pose resolved),
/// and the index of the first part to pick (the one a plan's `parts[0]` describes).
pub fn resolved_parts(path: &Path) -> Result<(Vec<PartSpec>, usize), CadError> {
    let (spec, _) = read_resolved(path)?;
    let mut picks: Vec<(usize, &PartSpec)> = spec
        .part
        .iter()
        .enumerate()
        .filter(|(_, p)| p.answers(&spec.roles.pick))
        .collect();
    picks.sort_by(|a, b| a.1.name.cmp(&b.1.name));
    let first = picks
        .first()
        .map(|(i, _)| *i)
        .ok_or_else(|| CadError::Cell {
            message: format!("no part matches the pick pattern `{}`", spec.roles.pick),
        })?;
    Ok((spec.part.clone(), first))
}

/// Reads a cell file and resolves its parts: the assembly's nodes, inline and mesh parts, all in the
/// robot base frame.
pub(crate) fn read_resolved(path: &Path) -> Result<(CellSpec, std::path::PathBuf), CadError> {
    let (mut spec, dir) = read_spec(path)?;
    let scale = if spec.unit == Unit::Mm { 1e-3 } else { 1.0 };
    if let Some(a) = &spec.assembly {
        let bare = crate::step::is_step(path)
            || path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
        let file = if bare {
            path.to_path_buf()
        } else {
            dir.join(a)
        };
        let nodes = if crate::step::is_step(&file) {
            crate::step::load(&file, spec.up_axis.unwrap_or(crate::assembly::UpAxis::Z))?
        } else {
            crate::assembly::load(&file, spec.up_axis.unwrap_or_default(), scale)?
        };
        let mut parts = parts_from_assembly(&nodes);
        parts.append(&mut spec.part);
        spec.part = parts;
    }
    resolve_parts(&mut spec, &dir, scale)?;
    Ok((spec, dir))
}
