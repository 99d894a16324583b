//! What the loop records: fixed-size, `Copy` records (no allocation in the control task), their
//! encoding on named MCAP channels (protobuf, [`proto`]; JSON for the events), and a digest over
//! the encoded stream for determinism checks.
//!
//! (Longer than 600 lines: every record the loop emits with its JSON message and schema, one
//! channel each, so the log format is in one place.)

use fuzzy_pi::Step;
use serde::{Deserialize, Serialize};
use sha2::{Digest as _, Sha256};

pub mod proto;

use crate::cell::{BodyRole, Pose, Scene, Solid};
use crate::safety::{Fault, FaultCause};

/// The loop's operating mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Collecting tare samples at the start pose.
    Taring,
    /// Following the nominal path; the controller is idle.
    FreeMotion,
    /// In contact: nominal point frozen, the wrench controller corrects it.
    ForceControl,
    /// A fault latched: holding or backing off, then the run ends.
    Stopping,
}

/// Something that happened once.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Event {
    /// The tare finished with this bias (external-load convention).
    Tare {
        /// Bias per axis.
        bias: [f64; 6],
    },
    /// The mode changed.
    Mode {
        /// New mode.
        mode: Mode,
    },
    /// Contact detected (the filtered force magnitude, N).
    Contact {
        /// |F| when contact was declared.
        force_n: f64,
    },
    /// An unexpected contact on a transfer ([`crate::collision`]), and the reaction taken.
    Collision {
        /// |F| when declared (N).
        force_n: f64,
        /// The part of |F| the planned motion explains (N).
        explained_n: f64,
        /// What the loop does about it.
        reaction: crate::config::CollisionReaction,
    },
    /// The path entered its guarded part: the approach through the band where contact can happen.
    Guarded,
    /// First touch: the controlled axis's force passed 10 % of its setpoint (N).
    Touch {
        /// Force on the controlled axis.
        force_n: f64,
    },
    /// The gain schedule changed: the stiffness it uses and the integral gain per step.
    Schedule {
        /// k̂ (or the prior before it is measured), N/m.
        stiffness_n_per_m: f64,
        /// Whether k̂ is measured (false: the stiffest-contact prior).
        measured: bool,
        /// g, mm/N per controller step.
        step_gain_mm_per_n: f64,
    },
    /// The oscillation guard backed the gain off.
    GainBackoff {
        /// The gain factor now in force.
        factor: f64,
    },
    /// The vacuum output changed.
    Vacuum {
        /// New state.
        on: bool,
    },
    /// A safety fault latched.
    Fault {
        /// Cause.
        cause: FaultCause,
        /// Offending value.
        value: f64,
        /// Limit.
        limit: f64,
        /// Axis, where it applies.
        axis: Option<u8>,
    },
    /// The run ended.
    End {
        /// Why.
        reason: EndReason,
    },
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// The nominal path finished without contact, on a path that expects none.
    PathComplete,
    /// The path expected contact and finished without it: the robot held at the path's end, the
    /// part kept (a surface lower than the CAD band, or a cell that is not the planned one).
    NoContact,
    /// Contact was held for the configured time.
    ContactHeld,
    /// Contact was held and the part released.
    Released,
    /// An unexpected contact on a transfer was complied with: the force held at its setpoint for
    /// the hold time, the part kept, the robot held there.
    CollisionHeld,
    /// A safety fault stopped the run.
    Fault,
    /// The time limit was reached.
    TimeLimit,
    /// The cell reported an error.
    CellError,
}

crate::named_enum!(Mode, "mode", {
    Taring => "taring",
    FreeMotion => "free-motion",
    ForceControl => "force-control",
    Stopping => "stopping",
});

crate::named_enum!(EndReason, "end", {
    PathComplete => "path-complete",
    NoContact => "no-contact",
    ContactHeld => "contact-held",
    Released => "released",
    CollisionHeld => "collision-held",
    Fault => "fault",
    TimeLimit => "time-limit",
    CellError => "cell-error",
});

impl From<Fault> for Event {
    fn from(f: Fault) -> Event {
        Event::Fault {
            cause: f.cause,
            value: f.value,
            limit: f.limit,
            axis: f.axis,
        }
    }
}

/// One recorded item. `t_ns` is the run time of the tick that produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Record {
    /// A raw sensor sample (external load on the tool, sensor frame).
    RawWrench {
        /// Time.
        t_ns: u64,
        /// Sensor sequence number.
        seq: u64,
        /// Fx Fy Fz Mx My Mz.
        wrench: [f64; 6],
    },
    /// The conditioned, filtered contact wrench the controller sees.
    FilteredWrench {
        /// Time.
        t_ns: u64,
        /// Fx Fy Fz Mx My Mz.
        wrench: [f64; 6],
    },
    /// Controller setpoint and selection.
    Setpoint {
        /// Time.
        t_ns: u64,
        /// f_d per axis.
        setpoint: [f64; 6],
        /// Force-controlled axes.
        selection: [bool; 6],
    },
    /// Controller internals per axis.
    Controller {
        /// Time.
        t_ns: u64,
        /// Mode.
        mode: Mode,
        /// e, de, Δu, u per axis (u in mm / degrees).
        steps: [Step; 6],
    },
    /// A TCP pose: commanded, measured or nominal.
    Tcp {
        /// Time.
        t_ns: u64,
        /// Which one.
        which: TcpKind,
        /// Pose in the base frame.
        pose: Pose,
    },
    /// Scheduler timing.
    Scheduler {
        /// Time.
        t_ns: u64,
        /// Lateness of this tick (ns).
        lateness_ns: u64,
        /// Overruns so far.
        overruns: u64,
        /// Skipped ticks so far.
        skipped: u64,
        /// Records the recorder dropped so far.
        dropped: u64,
    },
    /// An event.
    Event {
        /// Time.
        t_ns: u64,
        /// What.
        event: Event,
    },
    /// Where body `body` of the cell's [`Scene`] is (world frame), every [`SCENE_PERIOD_NS`].
    Body {
        /// Time.
        t_ns: u64,
        /// Index into the scene's bodies.
        body: u16,
        /// Pose in the scene's world frame.
        pose: Pose,
    },
}

/// How often the loop records the scene's body poses and the log shows the contact-force arrow:
/// 50 Hz, a view's frame rate; the numbers are on the 1 kHz channels.
pub const SCENE_PERIOD_NS: u64 = 20_000_000;

/// Length of the contact-force arrow per newton (m/N): 10 mm per N, so the paper's 5 N setpoint
/// is a 5 cm arrow.
pub const ARROW_M_PER_N: f64 = 0.01;

/// The arrow's longest (m): a hard impact still fits the view.
pub const ARROW_MAX_M: f64 = 0.3;

/// Below this contact force (N) no arrow is drawn (the tare's noise).
pub const ARROW_MIN_N: f64 = 0.2;

/// Which TCP pose a [`Record::Tcp`] carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TcpKind {
    /// Sent to the robot.
    Commanded,
    /// Read back from the robot.
    Measured,
    /// The CAD path point before correction.
    Nominal,
}

/// Where a channel's schema comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SchemaSource {
    /// The project's protobuf messages ([`proto::descriptor_set`]).
    Cellctl,
    /// `foxglove.PoseInFrame`, from the Foxglove SDK.
    PoseInFrame,
    /// `foxglove.FrameTransform`, from the Foxglove SDK.
    FrameTransform,
    /// `foxglove.FrameTransforms`, from the Foxglove SDK.
    FrameTransforms,
    /// `foxglove.SceneUpdate`, from the Foxglove SDK.
    SceneUpdate,
    /// The events' JSON schema.
    EventJson,
}

/// One MCAP channel of a run log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    /// Topic.
    pub topic: &'static str,
    /// Schema name (the message type).
    pub schema_name: &'static str,
    /// `protobuf` or `jsonschema`.
    pub schema_encoding: &'static str,
    /// `protobuf` or `json`.
    pub message_encoding: &'static str,
    source: SchemaSource,
}

impl Channel {
    const fn cellctl(topic: &'static str, schema_name: &'static str) -> Channel {
        Channel {
            topic,
            schema_name,
            schema_encoding: "protobuf",
            message_encoding: "protobuf",
            source: SchemaSource::Cellctl,
        }
    }
    const fn sdk(topic: &'static str, schema_name: &'static str, source: SchemaSource) -> Channel {
        Channel {
            topic,
            schema_name,
            schema_encoding: "protobuf",
            message_encoding: "protobuf",
            source,
        }
    }
    const fn pose(topic: &'static str) -> Channel {
        Channel::sdk(topic, "foxglove.PoseInFrame", SchemaSource::PoseInFrame)
    }

    /// The schema's bytes: a serialised `FileDescriptorSet` for protobuf channels, a JSON schema
    /// for the events.
    pub fn schema(&self) -> Vec<u8> {
        use foxglove::Encode as _;
        let sdk = |s: Option<foxglove::Schema>| s.map(|s| s.data.into_owned()).unwrap_or_default();
        match self.source {
            SchemaSource::Cellctl => proto::descriptor_set(),
            SchemaSource::PoseInFrame => sdk(foxglove::messages::PoseInFrame::get_schema()),
            SchemaSource::FrameTransform => sdk(foxglove::messages::FrameTransform::get_schema()),
            SchemaSource::FrameTransforms => sdk(foxglove::messages::FrameTransforms::get_schema()),
            SchemaSource::SceneUpdate => sdk(foxglove::messages::SceneUpdate::get_schema()),
            SchemaSource::EventJson => EVENT_SCHEMA.as_bytes().to_vec(),
        }
    }
}

/// Index of `/wrench/raw` in [`CHANNELS`].
pub const RAW: usize = 0;
/// Index of `/wrench/filtered`.
pub const FILTERED: usize = 1;
/// Index of `/setpoint`.
pub const SETPOINT: usize = 2;
/// Index of `/controller`.
pub const CONTROLLER: usize = 3;
/// Index of `/tcp/commanded`.
pub const TCP_COMMANDED: usize = 4;
/// Index of `/tcp/measured`.
pub const TCP_MEASURED: usize = 5;
/// Index of `/tcp/nominal`.
pub const TCP_NOMINAL: usize = 6;
/// Index of `/scheduler`.
pub const SCHEDULER: usize = 7;
/// Index of `/events`.
pub const EVENTS: usize = 8;
/// Index of `/tf`.
pub const TF: usize = 9;
/// Index of `/scene`.
pub const SCENE: usize = 10;
/// Index of `/scene/tf`.
pub const SCENE_TF: usize = 11;
/// Index of `/scene/contact`.
pub const CONTACT: usize = 12;

/// The channels of a run log, in the order [`LogEncoder`] numbers them. Every one is protobuf
/// except `/events` (rare, and a tagged union: JSON with a JSON schema). The TCP poses, `/tf`
/// and the scene's channels are Foxglove's well-known schemas, so its 3D panel shows the cell,
/// the measured TCP moving and the contact force.
pub const CHANNELS: [Channel; 13] = [
    Channel::cellctl("/wrench/raw", "cellctl.WrenchBatch"),
    Channel::cellctl("/wrench/filtered", "cellctl.Wrench"),
    Channel::cellctl("/setpoint", "cellctl.Setpoint"),
    Channel::cellctl("/controller", "cellctl.Controller"),
    Channel::pose("/tcp/commanded"),
    Channel::pose("/tcp/measured"),
    Channel::pose("/tcp/nominal"),
    Channel::cellctl("/scheduler", "cellctl.Scheduler"),
    Channel {
        topic: "/events",
        schema_name: "cellctl.Event",
        schema_encoding: "jsonschema",
        message_encoding: "json",
        source: SchemaSource::EventJson,
    },
    Channel::sdk(
        "/tf",
        "foxglove.FrameTransform",
        SchemaSource::FrameTransform,
    ),
    Channel::sdk("/scene", "foxglove.SceneUpdate", SchemaSource::SceneUpdate),
    Channel::sdk(
        "/scene/tf",
        "foxglove.FrameTransforms",
        SchemaSource::FrameTransforms,
    ),
    Channel::sdk(
        "/scene/contact",
        "foxglove.SceneUpdate",
        SchemaSource::SceneUpdate,
    ),
];

/// Raw samples per `/wrench/raw` message in a recorded log: one control tick's worth at 8 kHz
/// and a 1 kHz loop. One message per sample made the log's per-message costs (MCAP's message
/// header and its index entry, 47 bytes) larger than the sample itself.
pub const RAW_BATCH: usize = 8;

const EVENT_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Event","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""kind":{"type":"string"}}}"#
);

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Time {
    sec: u64,
    nsec: u32,
}

impl Time {
    fn from_ns(t: u64) -> Time {
        Time {
            sec: t / 1_000_000_000,
            nsec: (t % 1_000_000_000) as u32,
        }
    }
}

/// JSON body of `/events`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct EventMsg {
    timestamp: Time,
    /// The event.
    #[serde(flatten)]
    pub event: Event,
}

impl Record {
    /// Run time (ns).
    pub fn t_ns(&self) -> u64 {
        match *self {
            Record::RawWrench { t_ns, .. }
            | Record::FilteredWrench { t_ns, .. }
            | Record::Setpoint { t_ns, .. }
            | Record::Controller { t_ns, .. }
            | Record::Tcp { t_ns, .. }
            | Record::Scheduler { t_ns, .. }
            | Record::Event { t_ns, .. }
            | Record::Body { t_ns, .. } => t_ns,
        }
    }
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Taring => "taring",
        Mode::FreeMotion => "free-motion",
        Mode::ForceControl => "force-control",
        Mode::Stopping => "stopping",
    }
}

fn fg_time(t_ns: u64) -> foxglove::messages::Timestamp {
    // u32 seconds: 136 years of run time.
    foxglove::messages::Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32)
}

/// A pose as Foxglove's message.
pub fn fg_pose(p: &Pose) -> foxglove::messages::Pose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    foxglove::messages::Pose {
        position: Some(foxglove::messages::Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        }),
        orientation: Some(foxglove::messages::Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }),
    }
}

fn vector3(x: f64, y: f64, z: f64) -> Option<proto::Vector3> {
    Some(proto::Vector3 { x, y, z })
}

/// Turns records into log messages: the one encoder behind the recorder, the stream digest and
/// the live view, so all three see the same bytes.
///
/// Raw samples are gathered into `/wrench/raw` batches of `raw_batch`; a batch is logged at its
/// first sample's time when it is full, or by [`LogEncoder::flush`] at the end of the run. The
/// messages it keeps between records are there for their allocations (a message's repeated
/// fields are refilled, not rebuilt).
#[derive(Clone)]
pub struct LogEncoder {
    buf: Vec<u8>,
    raw_batch: usize,
    raw: proto::WrenchBatch,
    setpoint: proto::Setpoint,
    controller: proto::Controller,
    pose: foxglove::messages::PoseInFrame,
    tf: foxglove::messages::FrameTransform,
    /// world → base, then world → each body of the scene.
    scene_tf: foxglove::messages::FrameTransforms,
    contact: foxglove::messages::SceneUpdate,
    next_arrow_ns: u64,
}

/// The run log's root frame when the cell has a scene: the scene's world.
pub const WORLD_FRAME: &str = "world";
/// The robot base frame, the frame of every TCP pose.
pub const BASE_FRAME: &str = "base";
/// The measured TCP's frame.
pub const TCP_FRAME: &str = "tcp";

/// The frame of the scene's body `name`.
pub fn body_frame(name: &str) -> String {
    format!("body/{name}")
}

fn role_color(role: BodyRole) -> Option<foxglove::messages::Color> {
    let (r, g, b, a) = match role {
        BodyRole::Fixed => (0.6, 0.6, 0.62, 1.0),
        BodyRole::Tool => (0.3, 0.3, 0.32, 1.0),
        BodyRole::Part => (0.95, 0.55, 0.15, 0.9),
        BodyRole::Obstacle => (0.7, 0.2, 0.15, 1.0),
    };
    Some(foxglove::messages::Color { r, g, b, a })
}

/// Adds `solid`, centred on `at` (in `e`'s frame), to `e` as a cube or a cylinder primitive.
pub fn push_solid(
    e: &mut foxglove::messages::SceneEntity,
    solid: &Solid,
    at: &Pose,
    color: Option<foxglove::messages::Color>,
) {
    use foxglove::messages::{CubePrimitive, CylinderPrimitive, Vector3};
    let pose = Some(fg_pose(at));
    match *solid {
        Solid::Box { size_m: [x, y, z] } => e.cubes.push(CubePrimitive {
            pose,
            size: Some(Vector3 { x, y, z }),
            color,
        }),
        Solid::Cylinder { radius_m, height_m } => e.cylinders.push(CylinderPrimitive {
            pose,
            size: Some(Vector3 {
                x: 2.0 * radius_m,
                y: 2.0 * radius_m,
                z: height_m,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color,
        }),
    }
}

/// The scene's first message: one entity per body, in the body's frame, its solids as cubes and
/// cylinders.
fn scene_update(scene: &Scene) -> foxglove::messages::SceneUpdate {
    use foxglove::messages::SceneEntity;
    let mut update = foxglove::messages::SceneUpdate::default();
    for b in &scene.bodies {
        let mut e = SceneEntity {
            timestamp: Some(fg_time(0)),
            frame_id: body_frame(&b.name),
            id: body_frame(&b.name),
            frame_locked: true,
            ..Default::default()
        };
        let color = role_color(b.role);
        for (solid, at) in &b.solids {
            push_solid(&mut e, solid, at, color);
        }
        update.entities.push(e);
    }
    update
}

/// The contact force `f` (N, sensor frame = the tool's axes) as an arrow from the TCP, or no
/// arrow below [`ARROW_MIN_N`].
fn fill_arrow(e: &mut foxglove::messages::SceneEntity, f: [f64; 3]) {
    use nalgebra::{UnitQuaternion, Vector3};
    e.arrows.clear();
    let v = Vector3::from(f);
    let n = v.norm();
    if !(n >= ARROW_MIN_N && n.is_finite()) {
        return;
    }
    let len = (n * ARROW_M_PER_N).min(ARROW_MAX_M);
    // Foxglove's arrow points along its pose's +X.
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), &v).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    e.arrows.push(foxglove::messages::ArrowPrimitive {
        pose: Some(fg_pose(&Pose::from_parts(
            nalgebra::Translation3::identity(),
            rot,
        ))),
        shaft_length: 0.75 * len,
        shaft_diameter: 0.006,
        head_length: 0.25 * len,
        head_diameter: 0.016,
        color: Some(foxglove::messages::Color {
            r: 0.9,
            g: 0.1,
            b: 0.6,
            a: 1.0,
        }),
    });
}

impl LogEncoder {
    /// An encoder batching `raw_batch` raw samples per message (at least 1).
    pub fn new(raw_batch: usize) -> LogEncoder {
        LogEncoder {
            buf: Vec::with_capacity(512),
            raw_batch: raw_batch.max(1),
            raw: proto::WrenchBatch::default(),
            setpoint: proto::Setpoint::default(),
            controller: proto::Controller::default(),
            pose: foxglove::messages::PoseInFrame {
                frame_id: "base".into(),
                ..Default::default()
            },
            tf: foxglove::messages::FrameTransform {
                parent_frame_id: BASE_FRAME.into(),
                child_frame_id: TCP_FRAME.into(),
                ..Default::default()
            },
            scene_tf: foxglove::messages::FrameTransforms::default(),
            contact: foxglove::messages::SceneUpdate {
                deletions: Vec::new(),
                entities: vec![foxglove::messages::SceneEntity {
                    frame_id: TCP_FRAME.into(),
                    id: "contact-force".into(),
                    frame_locked: true,
                    ..Default::default()
                }],
            },
            next_arrow_ns: 0,
        }
    }

    /// Logs the cell's scene at run time 0 on `/scene` (one entity per body, in its frame) and
    /// sets up `/scene/tf`, which [`Record::Body`] records then fill: world → base, world → each
    /// body, one message per round of bodies.
    pub fn scene<E>(
        &mut self,
        scene: &Scene,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        use prost::Message as _;
        let frame = |child: String, p: &Pose| {
            let fp = fg_pose(p);
            foxglove::messages::FrameTransform {
                timestamp: Some(fg_time(0)),
                parent_frame_id: WORLD_FRAME.into(),
                child_frame_id: child,
                translation: fp.position,
                rotation: fp.orientation,
            }
        };
        let mut transforms = vec![frame(BASE_FRAME.into(), &scene.robot_base)];
        for b in &scene.bodies {
            transforms.push(frame(body_frame(&b.name), &Pose::identity()));
        }
        self.scene_tf.transforms = transforms;
        self.buf.clear();
        scene_update(scene).encode_raw(&mut self.buf);
        emit(SCENE, 0, &self.buf)
    }

    /// The messages of `r`, in log order: none while a raw batch fills, else its channel's
    /// message, then for a measured TCP its `/tf` companion. `emit` gets the channel (an index
    /// into [`CHANNELS`]), the log time (ns) and the payload; the first error ends it.
    pub fn push<E>(
        &mut self,
        r: &Record,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        use prost::Message as _;
        self.buf.clear();
        let t_ns = r.t_ns();
        let ts = Some(proto::Timestamp::from_ns(t_ns));
        let ch = match r {
            Record::Body { body, pose, .. } => {
                if !self.body(*body, pose, t_ns) {
                    return Ok(());
                }
                SCENE_TF
            }
            Record::RawWrench { t_ns, seq, wrench } => {
                self.raw.push(*t_ns, *seq, wrench);
                if self.raw.len() < self.raw_batch {
                    return Ok(());
                }
                return self.flush(emit);
            }
            Record::FilteredWrench { wrench: w, .. } => {
                proto::Wrench {
                    timestamp: ts,
                    force: vector3(w[0], w[1], w[2]),
                    torque: vector3(w[3], w[4], w[5]),
                }
                .encode_raw(&mut self.buf);
                FILTERED
            }
            Record::Setpoint {
                setpoint,
                selection,
                ..
            } => {
                let m = &mut self.setpoint;
                m.timestamp = ts;
                proto::refill(&mut m.setpoint, setpoint);
                proto::refill(&mut m.selection, selection);
                m.encode_raw(&mut self.buf);
                SETPOINT
            }
            Record::Controller { mode, steps, .. } => {
                self.controller(ts, *mode, steps);
                CONTROLLER
            }
            Record::Tcp { which, pose, .. } => {
                self.pose.timestamp = Some(fg_time(t_ns));
                self.pose.pose = Some(fg_pose(pose));
                self.pose.encode_raw(&mut self.buf);
                match which {
                    TcpKind::Commanded => TCP_COMMANDED,
                    TcpKind::Measured => TCP_MEASURED,
                    TcpKind::Nominal => TCP_NOMINAL,
                }
            }
            Record::Scheduler {
                lateness_ns,
                overruns,
                skipped,
                dropped,
                ..
            } => {
                proto::Scheduler {
                    timestamp: ts,
                    lateness_ns: *lateness_ns,
                    overruns: *overruns,
                    skipped: *skipped,
                    dropped: *dropped,
                }
                .encode_raw(&mut self.buf);
                SCHEDULER
            }
            Record::Event { event, .. } => {
                let msg = EventMsg {
                    timestamp: Time::from_ns(t_ns),
                    event: *event,
                };
                // Numbers, strings and enums only: serialising into a Vec cannot fail.
                let _ = serde_json::to_writer(&mut self.buf, &msg);
                EVENTS
            }
        };
        emit(ch, t_ns, &self.buf)?;
        if let Record::FilteredWrench { wrench: w, .. } = r {
            if t_ns >= self.next_arrow_ns {
                self.arrow(t_ns, w);
                emit(CONTACT, t_ns, &self.buf)?;
            }
        }
        if let Record::Tcp {
            which: TcpKind::Measured,
            pose,
            ..
        } = r
        {
            self.tcp_tf(t_ns, pose);
            emit(TF, t_ns, &self.buf)?;
        }
        Ok(())
    }

    /// Puts the `/controller` message in the buffer.
    fn controller(&mut self, ts: Option<proto::Timestamp>, mode: Mode, steps: &[Step; 6]) {
        use prost::Message as _;
        let m = &mut self.controller;
        m.timestamp = ts;
        m.mode.clear();
        m.mode.push_str(mode_name(mode));
        proto::refill(&mut m.e, &steps.map(|s| s.e));
        proto::refill(&mut m.de, &steps.map(|s| s.de));
        proto::refill(&mut m.du, &steps.map(|s| s.du));
        proto::refill(&mut m.u, &steps.map(|s| s.u));
        m.encode_raw(&mut self.buf);
    }

    /// Puts the measured TCP's `/tf` message in the buffer.
    fn tcp_tf(&mut self, t_ns: u64, pose: &Pose) {
        use prost::Message as _;
        let p = fg_pose(pose);
        self.tf.timestamp = Some(fg_time(t_ns));
        self.tf.translation = p.position;
        self.tf.rotation = p.orientation;
        self.buf.clear();
        self.tf.encode_raw(&mut self.buf);
    }

    /// Takes body `body`'s pose; true (and the message in the buffer) when it completes a round.
    fn body(&mut self, body: u16, pose: &Pose, t_ns: u64) -> bool {
        use prost::Message as _;
        let i = body as usize + 1;
        let Some(tf) = self.scene_tf.transforms.get_mut(i) else {
            return false; // no scene, or not one of its bodies
        };
        let p = fg_pose(pose);
        tf.timestamp = Some(fg_time(t_ns));
        tf.translation = p.position;
        tf.rotation = p.orientation;
        if i + 1 < self.scene_tf.transforms.len() {
            return false; // not the round's last body
        }
        // The round is complete: the base (it does not move) stamped with it, so a view that
        // starts here has every frame.
        self.scene_tf.transforms[0].timestamp = Some(fg_time(t_ns));
        self.scene_tf.encode_raw(&mut self.buf);
        true
    }

    /// Puts the contact-force arrow for `w` at `t_ns` in the buffer.
    fn arrow(&mut self, t_ns: u64, w: &[f64; 6]) {
        use prost::Message as _;
        self.next_arrow_ns = (t_ns / SCENE_PERIOD_NS + 1) * SCENE_PERIOD_NS;
        let e = &mut self.contact.entities[0];
        e.timestamp = Some(fg_time(t_ns));
        fill_arrow(e, [w[0], w[1], w[2]]);
        self.buf.clear();
        self.contact.encode_raw(&mut self.buf);
    }

    /// Logs the raw samples of a batch not yet full (the end of a run); nothing if there are none.
    pub fn flush<E>(
        &mut self,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        use prost::Message as _;
        if self.raw.is_empty() {
            return Ok(());
        }
        let t0 = self.raw.t0_ns;
        self.buf.clear();
        self.raw.encode_raw(&mut self.buf);
        self.raw.clear();
        emit(RAW, t0, &self.buf)
    }
}

impl std::fmt::Debug for LogEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogEncoder")
            .field("raw_batch", &self.raw_batch)
            .field("raw_pending", &self.raw.len())
            .finish_non_exhaustive()
    }
}

/// A log message decoded (the channels a reader of runs needs).
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// `/wrench/raw`: (run time ns, seq, wrench) per sample.
    Raw(Vec<(u64, u64, [f64; 6])>),
    /// `/wrench/filtered`.
    Filtered([f64; 6]),
    /// `/setpoint`: setpoint and selection.
    Setpoint([f64; 6], [bool; 6]),
    /// `/controller`: u per axis.
    Correction([f64; 6]),
    /// `/events`.
    Event(Event),
    /// A channel these readers do not need.
    Other,
}

fn six<T: Copy + Default>(field: &str, v: &[T]) -> std::result::Result<[T; 6], String> {
    <[T; 6]>::try_from(v).map_err(|_| format!("{field}: {} values, expected 6", v.len()))
}

/// Decodes one message of `topic` in its channel's message `encoding`; an error says what was
/// wrong with it (its channel and index are the caller's to add).
pub fn decode_as(topic: &str, encoding: &str, data: &[u8]) -> std::result::Result<Decoded, String> {
    let want = CHANNELS
        .iter()
        .find(|c| c.topic == topic)
        .map_or(encoding, |c| c.message_encoding);
    if encoding != want {
        return Err(format!(
            "message encoding {encoding:?}, expected {want:?} (a log recorded before the protobuf channels?)"
        ));
    }
    decode(topic, data)
}

/// Decodes one message of `topic`, assuming this version's encoding of its channel (see
/// [`decode_as`] to check it); an error says what was wrong with it.
pub fn decode(topic: &str, data: &[u8]) -> std::result::Result<Decoded, String> {
    use prost::Message as _;
    let pb =
        |e: prost::DecodeError| format!("not a protobuf message of this channel's schema ({e})");
    let channel = CHANNELS.iter().position(|c| c.topic == topic);
    Ok(match channel {
        Some(RAW) => {
            let b = proto::WrenchBatch::decode(data).map_err(pb)?;
            Decoded::Raw(b.samples().ok_or("columns of different lengths")?)
        }
        Some(FILTERED) => Decoded::Filtered(proto::Wrench::decode(data).map_err(pb)?.wrench()),
        Some(SETPOINT) => {
            let s = proto::Setpoint::decode(data).map_err(pb)?;
            Decoded::Setpoint(
                six("setpoint", &s.setpoint)?,
                six("selection", &s.selection)?,
            )
        }
        Some(CONTROLLER) => {
            let c = proto::Controller::decode(data).map_err(pb)?;
            Decoded::Correction(six("u", &c.u)?)
        }
        Some(EVENTS) => {
            let e: EventMsg = serde_json::from_slice(data).map_err(|e| e.to_string())?;
            Decoded::Event(e.event)
        }
        _ => Decoded::Other,
    })
}

/// SHA-256 over the encoded message stream: for each message the topic, a 0 byte, the log time
/// (u64 LE), the payload length (u64 LE) and the payload. Independent of MCAP chunking.
#[derive(Clone, Default)]
pub struct StreamDigest {
    hasher: Sha256,
    messages: u64,
}

impl StreamDigest {
    /// Adds one message.
    pub fn update(&mut self, topic: &str, log_time_ns: u64, payload: &[u8]) {
        self.hasher.update(topic.as_bytes());
        self.hasher.update([0u8]);
        self.hasher.update(log_time_ns.to_le_bytes());
        self.hasher.update((payload.len() as u64).to_le_bytes());
        self.hasher.update(payload);
        self.messages += 1;
    }
    /// Messages hashed.
    pub fn messages(&self) -> u64 {
        self.messages
    }
    /// Hex digest.
    pub fn hex(&self) -> String {
        let d = self.hasher.clone().finalize();
        d.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// Where the loop sends its records. Implementations must not block the control task for long.
pub trait RecordSink {
    /// Takes one record.
    fn record(&mut self, r: &Record);
    /// Takes the cell's scene, once, before the run's first record (a sink that shows or logs
    /// the cell keeps it; [`Record::Body`] records index its bodies).
    fn scene(&mut self, scene: &Scene) {
        let _ = scene;
    }
    /// Records dropped because the sink could not keep up.
    fn dropped(&self) -> u64 {
        0
    }
}

/// Keeps records in memory (tests, in-process metrics) and digests them exactly like the MCAP
/// recorder does.
#[derive(Debug)]
pub struct MemoryLog {
    /// The records, in order (raw wrench samples only if `keep_raw`).
    pub records: Vec<Record>,
    keep_raw: bool,
    digest: StreamDigest,
    encoder: LogEncoder,
}

impl Default for MemoryLog {
    fn default() -> Self {
        MemoryLog::new(false)
    }
}

impl MemoryLog {
    /// A log; `keep_raw = false` digests raw samples but does not store them (8 kHz adds up).
    pub fn new(keep_raw: bool) -> Self {
        MemoryLog {
            records: Vec::new(),
            keep_raw,
            digest: StreamDigest::default(),
            encoder: LogEncoder::new(RAW_BATCH),
        }
    }
    /// Digest of everything recorded so far, as the recorder's file would have it if the run
    /// ended now (the raw batch being filled included).
    pub fn digest(&self) -> String {
        let mut d = self.digest.clone();
        let _ = self
            .encoder
            .clone()
            .flush(|ch, t_ns, data| digest_into(&mut d, ch, t_ns, data));
        d.hex()
    }
}

/// Adds a message numbered as [`LogEncoder`] numbers them to `d`.
pub fn digest_into(
    d: &mut StreamDigest,
    ch: usize,
    t_ns: u64,
    data: &[u8],
) -> std::result::Result<(), std::convert::Infallible> {
    d.update(topic(ch), t_ns, data);
    Ok(())
}

/// The topic of channel `ch` (an index into [`CHANNELS`]).
pub fn topic(ch: usize) -> &'static str {
    CHANNELS.get(ch).map_or("", |c| c.topic)
}

impl RecordSink for MemoryLog {
    fn scene(&mut self, scene: &Scene) {
        let d = &mut self.digest;
        let _ = self
            .encoder
            .scene(scene, |ch, t_ns, data| digest_into(d, ch, t_ns, data));
    }
    fn record(&mut self, r: &Record) {
        let d = &mut self.digest;
        let _ = self
            .encoder
            .push(r, |ch, t_ns, data| digest_into(d, ch, t_ns, data));
        if self.keep_raw || !matches!(r, Record::RawWrench { .. }) {
            self.records.push(*r);
        }
    }
}

/// Sends every record to two sinks.
pub struct Tee<'a>(pub &'a mut dyn RecordSink, pub &'a mut dyn RecordSink);

impl RecordSink for Tee<'_> {
    fn record(&mut self, r: &Record) {
        self.0.record(r);
        self.1.record(r);
    }
    fn scene(&mut self, scene: &Scene) {
        self.0.scene(scene);
        self.1.scene(scene);
    }
    fn dropped(&self) -> u64 {
        self.0.dropped() + self.1.dropped()
    }
}

/// An output chosen at run time (a live view handed in from above).
impl<S: RecordSink + ?Sized> RecordSink for Box<S> {
    fn record(&mut self, r: &Record) {
        (**self).record(r);
    }
    fn scene(&mut self, scene: &Scene) {
        (**self).scene(scene);
    }
    fn dropped(&self) -> u64 {
        (**self).dropped()
    }
}

/// An output that may not have been asked for: records go to it when it is there.
impl<S: RecordSink> RecordSink for Option<S> {
    fn record(&mut self, r: &Record) {
        if let Some(s) = self {
            s.record(r);
        }
    }
    fn scene(&mut self, scene: &Scene) {
        if let Some(s) = self {
            s.scene(scene);
        }
    }
    fn dropped(&self) -> u64 {
        self.as_ref().map_or(0, RecordSink::dropped)
    }
}

impl std::fmt::Debug for StreamDigest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamDigest")
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

impl std::fmt::Debug for Tee<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tee").finish_non_exhaustive()
    }
}

/// A sink that keeps nothing (a run without a recorder).
#[derive(Debug, Clone, Copy, Default)]
pub struct NullSink;

impl RecordSink for NullSink {
    fn record(&mut self, _: &Record) {}
}
