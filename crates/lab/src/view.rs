//! The cell and its planned motion as a Foxglove 3D scene (`cellctl plan --record PLAN.mcap`).
//!
//! Written with the project's MCAP writer (chunked, zstd; the same plan gives the same bytes) in
//! Foxglove's well-known protobuf schemas, typed by the `foxglove` crate:
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | per sample: `world` → each joint's frame (named after the URDF joint, after its rotation) → the flange → `tcp`; and once `world` → `robot_frame` (the controller's robot frame, in which the job's positions are) |
//! | `/scene` | `foxglove.SceneUpdate` | at 0 s the cell (obstacles, fixtures, table as boxes and cylinders), the parts where they start, the robot's links (the URDF's visuals with their mesh files embedded when every mesh resolves, else cylinders; [`RobotLook`] says which) in the joint frames, the TCP path as a line strip, pick (green) and place (blue) poses as arrows along the tool axis; then each part again whenever it is gripped (from then in the `tcp` frame) or set down |
//!
//! `world` is the URDF's root frame, the frame the trajectory is planned in.

use std::path::Path;

use cadpath::collision::{CellSolids, Solid};
use cadpath::kinematics::Kinematics;
use cadpath::plan::{Plan, Shape};
use cadpath::trajectory::TrajPoint;
use cadpath::visual::Geometry;
use cellctl_runtime::cell::Solid as SolidPrimitive;
use cellctl_runtime::record::{fg_pose, push_solid};
use foxglove::messages::{
    line_primitive, ArrowPrimitive, Color, CylinderPrimitive, FrameTransform, FrameTransforms,
    LinePrimitive, ModelPrimitive, Point3, Pose as FgPose, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
};
use foxglove::Encode;
use nalgebra::{Translation3, UnitQuaternion, Vector3 as V3};
use nx100::pose::{pose_from_mm_deg, Pose};

use crate::{Error, Result};

/// The frame the trajectory and the cell are in.
pub const WORLD: &str = "world";
/// The tool centre point's frame.
pub const TCP: &str = "tcp";
/// The controller's robot frame.
pub const ROBOT_FRAME: &str = "robot_frame";

/// What [`write_plan_scene`] wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlanScene {
    /// Messages written (all topics).
    pub messages: u64,
    /// Trajectory samples (one `/tf` message each).
    pub samples: usize,
    /// Entities in the first scene update.
    pub entities: usize,
    /// The robot's links as the URDF's visuals (their meshes embedded), or as cylinders.
    pub robot: RobotLook,
}

/// How the plan scene draws the robot.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "as")]
pub enum RobotLook {
    /// The URDF's visuals: `meshes` mesh files embedded, `primitives` boxes, cylinders, spheres.
    Visuals {
        /// Mesh files embedded.
        meshes: usize,
        /// Other visual shapes.
        primitives: usize,
    },
    /// Cylinders along the links, because the URDF has no visuals or these mesh URIs did not
    /// resolve to files (or are in a format the 3D panel does not draw).
    Cylinders {
        /// The URIs not found or not drawable.
        unresolved: Vec<String>,
    },
}

fn stamp(t_s: f64) -> Timestamp {
    let ns = (t_s.max(0.0) * 1e9).round() as u64;
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn transform(t_s: f64, parent: &str, child: &str, p: &Pose) -> FrameTransform {
    let FgPose {
        position,
        orientation,
    } = fg_pose(p);
    FrameTransform {
        timestamp: Some(stamp(t_s)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: position,
        rotation: orientation,
    }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn entity(t_s: f64, frame: &str, id: String) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(t_s)),
        frame_id: frame.into(),
        id,
        frame_locked: true,
        ..Default::default()
    }
}

/// A solid (pose = its bottom centre) as a primitive of `e`, at `at` in `e`'s frame.
fn add_solid(e: &mut SceneEntity, shape: &Shape, at: &Pose, rgba: Option<Color>) {
    let (solid, h) = match *shape {
        Shape::Box { size_m } => (SolidPrimitive::Box { size_m }, size_m[2]),
        Shape::Cylinder { radius_m, height_m } => {
            (SolidPrimitive::Cylinder { radius_m, height_m }, height_m)
        }
        Shape::Frame => return,
    };
    push_solid(
        e,
        &solid,
        &(at * Translation3::new(0.0, 0.0, h / 2.0)),
        rgba,
    );
}

/// A cylinder from the frame's origin to `to` (in that frame), or nothing if `to` is the origin.
fn link_cylinder(to: &V3<f64>, diameter_m: f64, rgba: Option<Color>) -> Option<CylinderPrimitive> {
    let len = to.norm();
    if len < 1e-6 {
        return None;
    }
    let rot = UnitQuaternion::rotation_between(&V3::z(), to)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&V3::x_axis(), std::f64::consts::PI));
    let centre = Pose::from_parts(Translation3::from(to / 2.0), rot);
    Some(CylinderPrimitive {
        pose: Some(fg_pose(&centre)),
        size: Some(Vector3 {
            x: diameter_m,
            y: diameter_m,
            z: len,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: rgba,
    })
}

/// An arrow whose head ends at `tcp`, pointing along the tool axis (the TCP's Z).
fn tool_arrow(tcp: &Pose, rgba: Option<Color>) -> ArrowPrimitive {
    const LEN_M: f64 = 0.06;
    // The arrow points along its +X: turn +X onto +Z and step back by its length.
    let x_to_z = UnitQuaternion::from_axis_angle(&V3::y_axis(), -std::f64::consts::FRAC_PI_2);
    let tail = tcp * Translation3::new(0.0, 0.0, -LEN_M) * x_to_z;
    ArrowPrimitive {
        pose: Some(fg_pose(&tail)),
        shaft_length: LEN_M * 0.7,
        shaft_diameter: 0.004,
        head_length: LEN_M * 0.3,
        head_diameter: 0.012,
        color: rgba,
    }
}

struct Out {
    writer: mcap::Writer<std::io::BufWriter<std::fs::File>>,
    path: std::path::PathBuf,
    buf: Vec<u8>,
    sequence: u32,
    messages: u64,
}

impl Out {
    fn channel<M: Encode>(&mut self, topic: &str) -> Result<u16> {
        let schema = M::get_schema().ok_or_else(|| self.err(format!("{topic}: no schema")))?;
        let sid = self
            .writer
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .map_err(|e| self.err(e.to_string()))?;
        let enc = M::get_message_encoding();
        self.writer
            .add_channel(sid, topic, &enc, &Default::default())
            .map_err(|e| self.err(e.to_string()))
    }

    fn write<M: Encode>(&mut self, channel: u16, t_s: f64, msg: &M) -> Result<()> {
        self.buf.clear();
        msg.encode(&mut self.buf)
            .map_err(|e| self.err(format!("encoding: {e}")))?;
        let ns = (t_s.max(0.0) * 1e9).round() as u64;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        let r = self.writer.write_to_known_channel(&header, &self.buf);
        r.map_err(|e| self.err(e.to_string()))?;
        self.messages += 1;
        Ok(())
    }

    fn err(&self, message: String) -> Error {
        Error::Runtime(cellctl_runtime::Error::Mcap {
            path: self.path.clone(),
            message,
        })
    }
}

/// Where part `i` is at the start of segment `s`: `Some(pose)` standing there, `None` carried.
fn part_at(solids: &CellSolids, i: usize, s: usize) -> Option<Pose> {
    solids
        .placements
        .iter()
        .find(|p| p.part == i && p.segments.contains(&s))
        .map(|p| p.pose)
}

fn part_entity(t_s: f64, solid: &Solid, frame: &str, at: &Pose) -> SceneEntity {
    let mut e = entity(t_s, frame, format!("part/{}", solid.name));
    add_solid(&mut e, &solid.shape, at, color(0.95, 0.55, 0.15, 1.0));
    e
}

/// The first scene update: the cell, the parts where they start, the robot's links, the TCP path
/// through `samples`, the pick and place poses.
fn first_scene(
    plan: &Plan,
    kin: &Kinematics,
    samples: &[TrajPoint],
) -> Result<(SceneUpdate, RobotLook)> {
    let robot = &kin.robot;
    let solids = &plan.solids;
    let mut first = SceneUpdate::default();
    for o in &solids.obstacles {
        let mut e = entity(0.0, WORLD, format!("cell/{}", o.name));
        add_solid(&mut e, &o.shape, &o.pose, color(0.6, 0.6, 0.62, 0.9));
        first.entities.push(e);
    }
    for (i, p) in solids.parts.iter().enumerate() {
        let at = part_at(solids, i, 0).unwrap_or(p.pose);
        first.entities.push(part_entity(0.0, p, WORLD, &at));
    }
    let (links, look) = robot_entities(kin)?;
    first.entities.extend(links);
    let mut tool = entity(0.0, &robot.flange_link, "robot/tool".into());
    tool.cylinders.extend(link_cylinder(
        &plan.trajectory.tcp_offset.translation.vector,
        2.0 * solids.tool.radius_m.max(0.005),
        color(0.3, 0.3, 0.3, 1.0),
    ));
    first.entities.push(tool);
    let mut strip = entity(0.0, WORLD, "path".into());
    strip.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: Some(fg_pose(&Pose::identity())),
        thickness: 2.0,
        scale_invariant: true,
        points: samples
            .iter()
            .map(|s| {
                let t = s.tcp.translation.vector;
                Point3 {
                    x: t.x,
                    y: t.y,
                    z: t.z,
                }
            })
            .collect(),
        color: color(0.9, 0.2, 0.2, 1.0),
        ..Default::default()
    });
    first.entities.push(strip);
    let mut poses = entity(0.0, WORLD, "poses".into());
    for p in &plan.parts {
        poses.arrows.push(tool_arrow(
            &pose_from_mm_deg(&p.pick_mount),
            color(0.1, 0.7, 0.2, 1.0),
        ));
        poses.arrows.push(tool_arrow(
            &pose_from_mm_deg(&p.place_mount),
            color(0.15, 0.3, 0.9, 1.0),
        ));
    }
    first.entities.push(poses);
    Ok((first, look))
}

const LINK_COLOR: Color = Color {
    r: 0.2,
    g: 0.35,
    b: 0.75,
    a: 1.0,
};

/// The chain frame a link or joint rides in: `world` for the root, else the joint's name.
fn chain_frame(kin: &Kinematics, joint: Option<usize>) -> &str {
    joint
        .and_then(|j| kin.robot.joints.get(j))
        .map_or(WORLD, |j| j.name.as_str())
}

/// The robot's links: the URDF's visuals when every mesh among them resolved to a file the 3D
/// panel draws (embedded, so the scene needs no files beside it), else cylinders along the
/// links.
fn robot_entities(kin: &Kinematics) -> Result<(Vec<SceneEntity>, RobotLook)> {
    let robot = &kin.robot;
    let mut unresolved = Vec::new();
    let (mut meshes, mut primitives) = (0, 0);
    let mut out = Vec::with_capacity(robot.links.len());
    let color = Some(LINK_COLOR);
    for l in &robot.links {
        let mut e = entity(
            0.0,
            chain_frame(kin, l.joint),
            format!("robot/link/{}", l.link),
        );
        for v in &l.visuals {
            let solid = match &v.geometry {
                Geometry::Mesh { uri, file, scale } => {
                    let drawable = file
                        .as_deref()
                        .and_then(|f| Some((f, cadpath::visual::media_type(f)?)));
                    let Some((file, media_type)) = drawable else {
                        unresolved.push(uri.clone());
                        continue;
                    };
                    let data = std::fs::read(file).map_err(|e| Error::io(file, e))?;
                    e.models.push(ModelPrimitive {
                        pose: Some(fg_pose(&v.origin)),
                        scale: Some(Vector3 {
                            x: scale[0],
                            y: scale[1],
                            z: scale[2],
                        }),
                        color,
                        override_color: true,
                        url: String::new(),
                        media_type: media_type.into(),
                        data: data.into(),
                    });
                    meshes += 1;
                    continue;
                }
                Geometry::Sphere { radius_m } => {
                    let d = 2.0 * radius_m;
                    e.spheres.push(SpherePrimitive {
                        pose: Some(fg_pose(&v.origin)),
                        size: Some(Vector3 { x: d, y: d, z: d }),
                        color,
                    });
                    primitives += 1;
                    continue;
                }
                Geometry::Box { size_m } => SolidPrimitive::Box { size_m: *size_m },
                Geometry::Cylinder { radius_m, length_m } => SolidPrimitive::Cylinder {
                    radius_m: *radius_m,
                    height_m: *length_m,
                },
            };
            push_solid(&mut e, &solid, &v.origin, color);
            primitives += 1;
        }
        out.push(e);
    }
    if out.is_empty() || !unresolved.is_empty() {
        return Ok((link_cylinders(kin), RobotLook::Cylinders { unresolved }));
    }
    Ok((out, RobotLook::Visuals { meshes, primitives }))
}

/// The robot as cylinders from each joint's frame to the next, then to the flange.
fn link_cylinders(kin: &Kinematics) -> Vec<SceneEntity> {
    let robot = &kin.robot;
    let mut out = Vec::new();
    let link_color = Some(LINK_COLOR);
    for (i, j) in robot.joints.iter().enumerate() {
        let frame = chain_frame(kin, i.checked_sub(1));
        let mut e = entity(0.0, frame, format!("robot/{}", j.name));
        e.cylinders.extend(link_cylinder(
            &j.origin.translation.vector,
            0.08,
            link_color,
        ));
        out.push(e);
    }
    if let Some(last) = robot.joints.last() {
        let mut e = entity(0.0, &last.name, "robot/flange".into());
        e.cylinders.extend(link_cylinder(
            &robot.flange.translation.vector,
            0.07,
            link_color,
        ));
        out.push(e);
    }
    out
}

/// Each part again, in time order, at each segment where it is gripped (then in the TCP frame,
/// where the grip held it) or set down (in the world).
fn part_updates(plan: &Plan, samples: &[TrajPoint]) -> Vec<(f64, SceneEntity)> {
    let solids = &plan.solids;
    let tcp_at = |t: f64| -> Option<Pose> {
        let k = samples
            .partition_point(|s| s.t_s < t)
            .min(samples.len().checked_sub(1)?);
        Some(samples[k].tcp)
    };
    let mut updates: Vec<(f64, SceneEntity)> = Vec::new();
    for (i, p) in solids.parts.iter().enumerate() {
        let mut was = part_at(solids, i, 0).or(Some(p.pose));
        for (s, seg) in plan.trajectory.segments.iter().enumerate().skip(1) {
            let now = part_at(solids, i, s);
            match (was, now, tcp_at(seg.t0_s)) {
                (Some(before), None, Some(tcp)) => {
                    let rel = tcp.inverse() * before;
                    updates.push((seg.t0_s, part_entity(seg.t0_s, p, TCP, &rel)));
                }
                (b, Some(at), _) if b != Some(at) => {
                    updates.push((seg.t0_s, part_entity(seg.t0_s, p, WORLD, &at)));
                }
                _ => {}
            }
            was = now;
        }
    }
    updates.sort_by(|a, b| a.0.total_cmp(&b.0));
    updates
}

/// The robot's frames at one sample: world → the joints → the flange → the TCP.
fn robot_frames(kin: &Kinematics, plan: &Plan, s: &TrajPoint) -> FrameTransforms {
    let robot = &kin.robot;
    let mut frames = Vec::with_capacity(robot.joints.len() + 2);
    for (i, (j, &q)) in robot.joints.iter().zip(&s.joints).enumerate() {
        let parent = if i == 0 {
            WORLD
        } else {
            robot.joints[i - 1].name.as_str()
        };
        let local = j.origin * UnitQuaternion::from_axis_angle(&j.axis, q);
        frames.push(transform(s.t_s, parent, &j.name, &local));
    }
    if let Some(last) = robot.joints.last() {
        frames.push(transform(
            s.t_s,
            &last.name,
            &robot.flange_link,
            &robot.flange,
        ));
    }
    frames.push(transform(
        s.t_s,
        &robot.flange_link,
        TCP,
        &plan.trajectory.tcp_offset,
    ));
    FrameTransforms { transforms: frames }
}

/// Writes the scene of `plan` (planned with `kin`), its motion sampled at `rate_hz`, to `path`.
pub fn write_plan_scene(
    plan: &Plan,
    kin: &Kinematics,
    rate_hz: f64,
    path: &Path,
) -> Result<PlanScene> {
    if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 1000.0) {
        return Err(Error::Value {
            field: "record rate",
            value: rate_hz.to_string(),
            expected: "0 < rate <= 1000 Hz",
        });
    }
    let samples = plan
        .trajectory
        .sample(kin, rate_hz)
        .map_err(|source| Error::Cad {
            path: path.to_path_buf(),
            source: Box::new(source),
        })?;
    let mut out = Out {
        writer: cellctl_runtime::recorder::create_writer(path)?,
        path: path.to_path_buf(),
        buf: Vec::new(),
        sequence: 0,
        messages: 0,
    };
    let tf = out.channel::<FrameTransforms>("/tf")?;
    let scene = out.channel::<SceneUpdate>("/scene")?;
    let (first, robot) = first_scene(plan, kin, &samples)?;
    let entities = first.entities.len();
    let robot_frame = transform(0.0, WORLD, ROBOT_FRAME, &plan.robot_frame);
    out.write(
        tf,
        0.0,
        &FrameTransforms {
            transforms: vec![robot_frame],
        },
    )?;
    out.write(scene, 0.0, &first)?;
    let mut pending = part_updates(plan, &samples).into_iter().peekable();
    let one = |e: SceneEntity| SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    };
    for s in &samples {
        out.write(tf, s.t_s, &robot_frames(kin, plan, s))?;
        while let Some((t, e)) = pending.next_if(|(t, _)| *t <= s.t_s) {
            out.write(scene, t, &one(e))?;
        }
    }
    for (t, e) in pending {
        out.write(scene, t, &one(e))?;
    }
    let messages = out.messages;
    out.writer.finish().map_err(|e| out.err(e.to_string()))?;
    Ok(PlanScene {
        messages,
        samples: samples.len(),
        entities,
        robot,
    })
}
