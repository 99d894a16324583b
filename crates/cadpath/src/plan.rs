//! A cell described in `cell.toml` → pick and place frames → checked moves → an INFORM job.
//!
//! Parts are given in the cell file as primitive solids with poses (this is the stand-in for a CAD
//! assembly until glTF/STL import lands). Roles come from name patterns (`cup*` pick, `target*`
//! place, obstacles listed), pairing is by name order.
//!
//! (Longer than 600 lines: the plan's types, the role assignment, the move-by-move `Planner`, the
//! collision check of the swept path and the kinematics loading; the schema is in `spec`.)

use std::path::Path;

use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::collision::{self, CellSolids, Placement, Solid, Tool};
use crate::jbi::{Inst, Job, Rectan, Target};
use crate::robot::{Joints, Pose};
pub use crate::spec::{
    matches, parts_from_assembly, resolved_parts, CellSpec, Motion, PartSpec, RobotSpec, Roles,
    Shape, Unit, Unmatched,
};
use crate::spec::{part_pose, read_resolved, read_spec};
use crate::trajectory::{Segment, Timed, Trajectory};
use crate::{CadError, Kinematics, OpwParams, Robot};

/// A planned move.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Move {
    /// `joint` or `linear`.
    pub kind: &'static str,
    /// TCP [x, y, z mm, rx, ry, rz deg] in the controller's robot frame.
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
    /// Pick TCP [mm, deg] in the controller's robot frame.
    pub pick: [f64; 6],
    /// Place TCP [mm, deg] in the controller's robot frame.
    pub place: [f64; 6],
    /// Pick TCP [mm, deg] in the URDF root frame (the mounting face: the cell's own frame).
    #[serde(skip)]
    pub pick_mount: [f64; 6],
    /// Place TCP [mm, deg] in the URDF root frame.
    #[serde(skip)]
    pub place_mount: [f64; 6],
    /// Where the part came from, for an imported part: its glTF node, or its STEP instance,
    /// product and which name it goes by (instance name or path).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub origin: Option<String>,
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
    /// The timed trajectory (sample it with [`Trajectory::sample`]), in the URDF root frame.
    #[serde(skip)]
    pub trajectory: Trajectory,
    /// Which frame `parts`, `moves` and the job's positions are in.
    pub frame: String,
    /// The robot frame in the URDF root frame (mounting face → robot frame).
    #[serde(skip)]
    pub robot_frame: Pose,
    /// How the flange frame was found.
    pub flange: String,
    /// The controller tool number of the job's positions (`///TOOL`).
    pub tool: u8,
    /// The tool file to enter on the controller for that number: the TCP in the flange frame,
    /// X Y Z (mm) Rx Ry Rz (deg).
    pub tool_file: [f64; 6],
    /// Parts that matched no role, and what `roles.unmatched` made of them.
    pub unmatched: Vec<Unmatch>,
    /// The solids the trajectory was checked against, and where each part stood when.
    #[serde(skip)]
    pub solids: CellSolids,
    /// Per trajectory segment, the part carried (index into `solids.parts`).
    #[serde(skip)]
    pub carried: Vec<Option<usize>>,
}

impl Plan {
    /// `pose` (URDF root frame, as the trajectory's samples are) in the controller's robot frame.
    pub fn in_robot_frame(&self, pose: &Pose) -> Pose {
        self.robot_frame.inverse() * pose
    }

    /// The trajectory sampled at `rate_hz` as CSV: `t_s`, the TCP (mm, degrees) in the
    /// controller's robot frame, the joints (degrees) and the vacuum (0/1).
    pub fn trajectory_csv(&self, kin: &Kinematics, rate_hz: f64) -> Result<String, CadError> {
        let mut out = Vec::new();
        self.write_trajectory_csv(kin, rate_hz, &mut out)
            .map_err(|e| match e {
                CsvError::Plan(e) => e,
                CsvError::Write(e) => CadError::Cell {
                    message: format!("trajectory CSV: {e}"),
                },
            })?;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }

    /// [`trajectory_csv`](Self::trajectory_csv) written to `out` one sample at a time, without
    /// holding the sampled trajectory.
    pub fn write_trajectory_csv(
        &self,
        kin: &Kinematics,
        rate_hz: f64,
        out: &mut impl std::io::Write,
    ) -> Result<(), CsvError> {
        out.write_all(
            b"t_s,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,vacuum\n",
        )?;
        for s in self.trajectory.samples(kin, rate_hz) {
            let s = s?;
            let tcp = self.in_robot_frame(&s.tcp);
            let [x, y, z, rx, ry, rz] = nx100::pose::mm_deg_from_pose(&tcp);
            let q = s.joints.map(f64::to_degrees);
            writeln!(
                out,
                "{:.4},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{}",
                s.t_s,
                x,
                y,
                z,
                rx,
                ry,
                rz,
                q[0],
                q[1],
                q[2],
                q[3],
                q[4],
                q[5],
                u8::from(s.vacuum)
            )?;
        }
        Ok(())
    }
}

/// Why the trajectory CSV could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// A sample could not be computed (IK failed on a linear segment).
    #[error(transparent)]
    Plan(#[from] CadError),
    /// The output failed.
    #[error("writing the trajectory CSV: {0}")]
    Write(#[from] std::io::Error),
}

fn mm_deg(p: &Pose) -> [f64; 6] {
    // Rounded to 1 nm / 1e-9 degree so JSON and job files show 290, not 290.00000000000006.
    let clean = |v: f64| {
        let r = (v * 1e6).round() / 1e6;
        if r == 0.0 {
            0.0
        } else {
            r
        }
    };
    nx100::pose::mm_deg_from_pose(p).map(clean)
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

/// The parts of a cell by role.
struct Roled<'a> {
    picks: Vec<&'a PartSpec>,
    places: Vec<&'a PartSpec>,
    obstacles: Vec<&'a PartSpec>,
    /// Parts that matched no role, and what became of them.
    unmatched: Vec<Unmatch>,
}

/// A part that matched no role.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Unmatch {
    /// The part.
    pub name: String,
    /// Where it came from (a glTF node path), if imported.
    pub origin: Option<String>,
    /// `obstacle` or `ignored`.
    pub treated_as: &'static str,
}

/// The parts to pick and the targets to place them on, paired: by `[pairs]` when the cell gives
/// them, else by name order; the obstacles; and what `roles.unmatched` made of the rest.
fn assign_roles(spec: &CellSpec) -> Result<Roled<'_>, CadError> {
    let mut picks: Vec<&PartSpec> = spec
        .part
        .iter()
        .filter(|p| p.answers(&spec.roles.pick))
        .collect();
    let mut places: Vec<&PartSpec> = spec
        .part
        .iter()
        .filter(|p| p.answers(&spec.roles.place))
        .collect();
    picks.sort_by(|a, b| a.name.cmp(&b.name));
    places.sort_by(|a, b| a.name.cmp(&b.name));
    if !spec.pairs.is_empty() {
        let mut paired = Vec::with_capacity(picks.len());
        for p in &picks {
            let t = spec.pairs.get(&p.name).ok_or_else(|| CadError::Cell {
                message: format!("part `{}` has no entry in [pairs]", p.name),
            })?;
            let target = places
                .iter()
                .find(|x| &x.name == t)
                .ok_or_else(|| CadError::Cell {
                    message: format!("[pairs] {} = `{t}`: no place target of that name", p.name),
                })?;
            paired.push(*target);
        }
        places = paired;
    }
    let mut obstacles = Vec::new();
    let mut unmatched = Vec::new();
    for p in &spec.part {
        let obstacle = spec.roles.obstacles.iter().any(|o| p.answers(o));
        let known = p.answers(&spec.roles.pick) || p.answers(&spec.roles.place) || obstacle;
        if obstacle {
            obstacles.push(p);
        }
        if known {
            continue;
        }
        let solid = p.shape != Shape::Frame;
        let treated_as = match spec.roles.unmatched {
            Unmatched::Error => {
                return Err(CadError::Cell {
                    message: format!(
                        "{} matches no role (pick `{}`, place `{}`, obstacles {:?}; roles.unmatched = \"error\")",
                        p.describe(),
                        spec.roles.pick,
                        spec.roles.place,
                        spec.roles.obstacles
                    ),
                })
            }
            Unmatched::Obstacle if solid => {
                obstacles.push(p);
                "obstacle"
            }
            Unmatched::Obstacle | Unmatched::Ignore => "ignored",
        };
        unmatched.push(Unmatch {
            name: p.name.clone(),
            origin: p.origin.clone(),
            treated_as,
        });
    }
    if picks.is_empty() || picks.len() != places.len() {
        return Err(CadError::Cell {
            message: format!(
                "{} parts to pick and {} place targets; expected the same number, at least one",
                picks.len(),
                places.len()
            ),
        });
    }
    Ok(Roled {
        picks,
        places,
        obstacles,
        unmatched,
    })
}

/// How a move interpolates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MoveKind {
    /// Joint interpolation (`MOVJ`).
    Joint,
    /// Linear TCP interpolation (`MOVL`).
    Linear,
}

impl MoveKind {
    /// `joint` or `linear`.
    pub fn name(self) -> &'static str {
        match self {
            MoveKind::Joint => "joint",
            MoveKind::Linear => "linear",
        }
    }
}

/// Builds the plan move by move: solves each TCP target from the current joints, times the
/// segment, and writes the job's position and instruction beside it, so the trajectory and the job
/// cannot disagree. Remembers, per segment, which part is carried, and where each part stood over
/// which segments (for the collision check): a placement ends when its part is picked and a new
/// one starts when it is released, so the record grows with the moves, not moves × parts.
struct Planner<'a> {
    kin: &'a Kinematics,
    tool: u8,
    motion: &'a Motion,
    tcp_offset: Pose,
    q: Joints,
    moves: Vec<Move>,
    positions: Vec<Rectan>,
    insts: Vec<Inst>,
    segments: Vec<Timed>,
    seg_held: Vec<Option<usize>>,
    held: Option<usize>,
    /// The part carried during the last segment noted.
    was_held: Option<usize>,
    /// Where each part stands (or last stood).
    located: Vec<Pose>,
    /// The segment from which each standing part has stood where it stands.
    since: Vec<usize>,
    placements: Vec<Placement>,
}

impl<'a> Planner<'a> {
    fn end_s(&self) -> f64 {
        self.segments
            .last()
            .map_or(0.0, |s: &Timed| s.t0_s + s.duration_s)
    }

    /// Records the carried part of the segment just added, and closes or opens placements
    /// where that changed.
    fn note_segment(&mut self) {
        let idx = self.segments.len() - 1;
        self.seg_held.push(self.held);
        if self.was_held != self.held {
            if let Some(released) = self.was_held {
                self.since[released] = idx;
            }
            if let Some(picked) = self.held {
                self.placements.push(Placement {
                    part: picked,
                    pose: self.located[picked],
                    segments: self.since[picked]..idx,
                });
            }
            self.was_held = self.held;
        }
    }

    /// The placements, those still standing closed at the end of the plan.
    fn finish_placements(&mut self) -> Vec<Placement> {
        let end = self.segments.len();
        let mut all = std::mem::take(&mut self.placements);
        for (part, (pose, &since)) in self.located.iter().zip(&self.since).enumerate() {
            if self.held != Some(part) {
                all.push(Placement {
                    part,
                    pose: *pose,
                    segments: since..end,
                });
            }
        }
        all
    }

    /// A move of `kind` to `tcp`, labelled `label` in errors and the trajectory.
    fn go(&mut self, kind: MoveKind, tcp: Pose, label: &str, vacuum: bool) -> Result<(), CadError> {
        let (kin, m) = (self.kin, self.motion);
        let flange = tcp * self.tcp_offset.inverse();
        let next = kin.ik(&flange, &self.q).map_err(|e| match e {
            CadError::Unreachable { pose, reason } => CadError::Unreachable {
                pose: format!(
                    "{label}: TCP {} in the controller's robot frame (as `plan --json` reports \
                     poses; the flange {pose} in the URDF's base frame)",
                    crate::kinematics::describe(&kin.robot.to_robot_frame(&tcp))
                ),
                reason,
            },
            other => other,
        })?;
        let t0_s = self.end_s();
        let q = self.q;
        let (segment, duration_s) = match kind {
            MoveKind::Joint => (
                Segment::Joint { from: q, to: next },
                Trajectory::joint_duration(kin, &q, &next, m.joint_pct),
            ),
            MoveKind::Linear => {
                let from = kin.fk(&q) * self.tcp_offset;
                (
                    Segment::Linear { from, to: tcp },
                    Trajectory::linear_duration(&from, &tcp, m.linear_mm_s * 1e-3),
                )
            }
        };
        self.segments.push(Timed {
            segment,
            t0_s,
            duration_s,
            vacuum,
            label: label.to_string(),
        });
        self.q = next;
        let pos = self.positions.len();
        // Store exactly what the job file will say: mm to 3 decimals, degrees to 4, in the
        // controller's robot frame.
        let in_robot = kin.robot.to_robot_frame(&tcp);
        let v = mm_deg(&in_robot);
        let values: [f64; 6] = std::array::from_fn(|i| {
            let scale = if i < 3 { 1e3 } else { 1e4 };
            let r = (v[i] * scale).round() / scale;
            if r == 0.0 {
                0.0
            } else {
                r
            }
        });
        self.positions.push(Rectan {
            values,
            pulse: false,
            rconf: figure(&next),
            tool: self.tool,
        });
        self.insts.push(match kind {
            MoveKind::Joint => Inst::MovJ {
                pos,
                vj_pct: m.joint_pct,
                pl: Some(3),
            },
            MoveKind::Linear => Inst::MovL {
                pos,
                v_mm_s: m.linear_mm_s,
                pl: Some(0),
            },
        });
        self.moves.push(Move {
            kind: kind.name(),
            tcp: mm_deg(&in_robot),
            joints_deg: next.map(f64::to_degrees),
        });
        self.note_segment();
        Ok(())
    }

    /// A dwell at the current joints (vacuum switching): the output, the timer and the segment.
    fn switch_vacuum(&mut self, on: bool, label: String) {
        let m = self.motion;
        self.insts.push(Inst::Dout {
            output: m.vacuum_output,
            on,
        });
        self.insts.push(Inst::Timer { t_s: m.dwell_s });
        let t0_s = self.end_s();
        self.segments.push(Timed {
            segment: Segment::Dwell { at: self.q },
            t0_s,
            duration_s: m.dwell_s,
            vacuum: on,
            label,
        });
        self.note_segment();
    }

    fn comment(&mut self, text: String) {
        self.insts.push(Inst::Comment(
            text.to_uppercase().chars().take(32).collect(),
        ));
    }

    /// Picks `part` (index `pi`) and places it on `target`: above, down, grip, lift, above the
    /// target, down, release, retreat.
    fn pick_and_place(
        &mut self,
        pi: usize,
        part: &PartSpec,
        target: &PartSpec,
    ) -> Result<PartPlan, CadError> {
        let m = self.motion;
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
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
        let name = &part.name;
        self.comment(format!("PICK {name}"));
        self.go(MoveKind::Joint, up(&pick), &format!("above {name}"), false)?;
        self.go(MoveKind::Linear, pick, &format!("pick {name}"), false)?;
        self.held = Some(pi);
        self.switch_vacuum(true, format!("grip {name}"));
        self.go(MoveKind::Linear, up(&pick), &format!("lift {name}"), true)?;
        self.comment(format!("PLACE ON {}", target.name));
        let above = format!("above {}", target.name);
        self.go(MoveKind::Joint, up(&place), &above, true)?;
        // The release pose presses `press_mm` beyond the CAD contact into the tool's compliance.
        let pressed = place * Pose::translation(0.0, 0.0, m.press_mm * 1e-3);
        self.go(MoveKind::Linear, pressed, &format!("place {name}"), true)?;
        self.held = None;
        self.located[pi] = tp;
        if let Some(n) = m.release_input {
            self.insts.push(Inst::Other(format!("WAIT IN#({n})=ON")));
        }
        self.switch_vacuum(false, format!("release {name}"));
        let back = format!("retreat {}", target.name);
        self.go(MoveKind::Linear, retreat(&place), &back, false)?;
        Ok(PartPlan {
            name: part.name.clone(),
            target: target.name.clone(),
            pick: mm_deg(&self.kin.robot.to_robot_frame(&pick)),
            place: mm_deg(&self.kin.robot.to_robot_frame(&place)),
            pick_mount: mm_deg(&pick),
            place_mount: mm_deg(&place),
            origin: part.origin.clone(),
        })
    }
}

/// The solids of the collision check: the obstacles, the parts and where they stood.
fn cell_solids(
    spec: &CellSpec,
    obstacles: &[&PartSpec],
    picks: &[&PartSpec],
    placements: Vec<Placement>,
) -> Result<CellSolids, CadError> {
    let solid = |p: &&PartSpec| {
        Ok(Solid {
            name: p.name.clone(),
            shape: p.shape,
            pose: part_pose(p)?,
        })
    };
    Ok(CellSolids {
        tool: Tool {
            length_m: spec.robot.tcp_z_m,
            radius_m: spec.robot.tool_radius_m,
        },
        obstacles: obstacles
            .iter()
            .map(solid)
            .collect::<Result<_, CadError>>()?,
        parts: picks.iter().map(solid).collect::<Result<_, CadError>>()?,
        placements,
    })
}

/// The rate at which the swept path is checked (Hz).
pub const CHECK_RATE_HZ: f64 = 100.0;

/// Plans `spec` for `kin`: home, then each part picked and placed, then home; the swept path
/// checked for collisions; the INFORM job validated.
pub fn plan(spec: &CellSpec, kin: &Kinematics) -> Result<Plan, CadError> {
    let plan = plan_unchecked(spec, kin)?;
    let labels: Vec<String> = plan
        .trajectory
        .segments
        .iter()
        .map(|s| s.label.clone())
        .collect();
    collision::check(
        plan.trajectory.samples(kin, CHECK_RATE_HZ),
        &labels,
        &plan.carried,
        &plan.solids,
    )?;
    Ok(plan)
}

/// [`plan`] without the collision check of the swept path (every pose still solved within the
/// limits, the job still validated): for comparing collision checkers on the same plan. Such a
/// plan may run the robot into the cell.
pub fn plan_unchecked(spec: &CellSpec, kin: &Kinematics) -> Result<Plan, CadError> {
    let roled = assign_roles(spec)?;
    let (picks, places) = (&roled.picks, &roled.places);
    let m = &spec.motion;
    let tcp_offset = Pose::translation(0.0, 0.0, spec.robot.tcp_z_m);
    let home: Joints = m.home_deg.map(f64::to_radians);
    kin.robot.check_limits(&home)?;
    let mut pl = Planner {
        kin,
        tool: spec.robot.tool,
        motion: m,
        tcp_offset,
        q: home,
        moves: Vec::new(),
        positions: Vec::new(),
        insts: vec![Inst::Comment("GENERATED BY CELLCTL".into())],
        segments: Vec::new(),
        seg_held: Vec::new(),
        held: None,
        was_held: None,
        located: picks
            .iter()
            .map(|p| part_pose(p))
            .collect::<Result<_, _>>()?,
        since: vec![0; picks.len()],
        placements: Vec::new(),
    };
    let home_tcp = kin.fk(&home) * tcp_offset;
    pl.go(MoveKind::Joint, home_tcp, "home", false)?;
    let mut parts = Vec::new();
    for (pi, (part, target)) in picks.iter().zip(places).enumerate() {
        parts.push(pl.pick_and_place(pi, part, target)?);
    }
    pl.go(MoveKind::Joint, home_tcp, "home", false)?;
    let placements = pl.finish_placements();
    let trajectory = Trajectory {
        segments: pl.segments,
        tcp_offset,
    };
    let solids = cell_solids(spec, &roled.obstacles, picks, placements)?;
    let (moves, positions, insts) = (pl.moves, pl.positions, pl.insts);
    let job = Job {
        name: spec.job.clone(),
        date: "2026/01/01 00:00".into(),
        comment: Some("CELLCTL PICK AND PLACE".into()),
        positions,
        kept: Default::default(),
        instructions: insts,
    };
    job.validate(Target::Dx100)?;
    Ok(Plan {
        parts,
        moves,
        cycle_time_s: trajectory.duration_s(),
        job,
        trajectory,
        frame: format!("robot frame: {}", kin.robot.frame_rule),
        robot_frame: kin.robot.robot_frame,
        flange: kin.robot.flange_rule.to_string(),
        tool: spec.robot.tool,
        tool_file: [0.0, 0.0, spec.robot.tcp_z_m * 1e3, 0.0, 0.0, 0.0],
        unmatched: roled.unmatched,
        solids,
        carried: pl.seg_held,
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
    let (text, name, mesh_dir) = match robot_urdf {
        Some(urdf) => (
            read_urdf(urdf)?,
            urdf.display().to_string(),
            Some(crate::visual::base_dir(urdf)),
        ),
        None if spec.robot.urdf.is_empty() => (
            crate::HP6_URDF.to_string(),
            "motoman_hp6.urdf (built in)".to_string(),
            None,
        ),
        None => {
            let p = dir.join(&spec.robot.urdf);
            let mesh_dir = Some(crate::visual::base_dir(&p));
            (read_urdf(&p)?, p.display().to_string(), mesh_dir)
        }
    };
    let r = &spec.robot;
    let mut robot =
        Robot::from_urdf_str_in(&text, &name, r.flange_link.as_deref(), mesh_dir.as_deref())?;
    if let Some(axis) = &r.tool_axis {
        robot.set_tool_axis(&tool_axis(axis)?)?;
    }
    if let Some(frame) = &r.frame {
        robot.set_robot_frame(frame.clone(), &text)?;
    }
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

fn read_urdf(path: &Path) -> Result<String, CadError> {
    std::fs::read_to_string(path).map_err(|source| CadError::Read {
        path: path.display().to_string(),
        source,
    })
}

/// `x`, `-x`, `y`, `-y`, `z`, `-z` as a unit vector.
fn tool_axis(name: &str) -> Result<Vector3<f64>, CadError> {
    Ok(match name.trim() {
        "x" | "+x" => Vector3::x(),
        "-x" => -Vector3::x(),
        "y" | "+y" => Vector3::y(),
        "-y" => -Vector3::y(),
        "z" | "+z" => Vector3::z(),
        "-z" => -Vector3::z(),
        other => {
            return Err(CadError::Cell {
                message: format!("robot.tool_axis = `{other}`: expected x, -x, y, -y, z or -z"),
            })
        }
    })
}

/// The kinematics `path` plans with (see [`plan_file_with_robot`]).
pub fn kinematics_for(path: &Path, robot_urdf: Option<&Path>) -> Result<Kinematics, CadError> {
    let (spec, dir) = read_spec(path)?;
    load_kinematics(&spec, &dir, robot_urdf)
}
