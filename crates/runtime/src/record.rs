//! What the loop records: fixed-size, `Copy` records (no allocation in the control task), their JSON
//! encoding on named MCAP channels, and a digest over the encoded stream for determinism checks.
//!
//! (Longer than 600 lines: every record the loop emits with its JSON message and schema, one
//! channel each, so the log format is in one place.)

use fuzzy_pi::Step;
use serde::{Deserialize, Serialize};
use sha2::{Digest as _, Sha256};

use crate::cell::Pose;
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
    /// The nominal path finished without contact.
    PathComplete,
    /// Contact was held for the configured time.
    ContactHeld,
    /// Contact was held and the part released.
    Released,
    /// A safety fault stopped the run.
    Fault,
    /// The time limit was reached.
    TimeLimit,
    /// The cell reported an error.
    CellError,
}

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
}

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

/// MCAP channels: topic, schema name, JSON schema.
pub const CHANNELS: [(&str, &str, &str); 9] = [
    ("/wrench/raw", "cellctl.Wrench", WRENCH_SCHEMA),
    ("/wrench/filtered", "cellctl.Wrench", WRENCH_SCHEMA),
    ("/setpoint", "cellctl.Setpoint", SETPOINT_SCHEMA),
    ("/controller", "cellctl.Controller", CONTROLLER_SCHEMA),
    (
        "/tcp/commanded",
        "foxglove.PoseInFrame",
        POSE_IN_FRAME_SCHEMA,
    ),
    (
        "/tcp/measured",
        "foxglove.PoseInFrame",
        POSE_IN_FRAME_SCHEMA,
    ),
    ("/tcp/nominal", "foxglove.PoseInFrame", POSE_IN_FRAME_SCHEMA),
    ("/scheduler", "cellctl.Scheduler", SCHEDULER_SCHEMA),
    ("/events", "cellctl.Event", EVENT_SCHEMA),
];

/// Extra channel: the measured TCP as a transform, for Foxglove's 3-D panel.
pub const TF_CHANNEL: (&str, &str, &str) =
    ("/tf", "foxglove.FrameTransform", FRAME_TRANSFORM_SCHEMA);

const WRENCH_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Wrench","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""seq":{"type":"integer"},"#,
    r#""force":{"type":"object","description":"N","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"#,
    r#""torque":{"type":"object","description":"N·m","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}}}"#
);
const SETPOINT_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Setpoint","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""setpoint":{"type":"array","items":{"type":"number"}},"selection":{"type":"array","items":{"type":"boolean"}}}}"#
);
const CONTROLLER_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Controller","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""mode":{"type":"string"},"e":{"type":"array","items":{"type":"number"}},"de":{"type":"array","items":{"type":"number"}},"#,
    r#""du":{"type":"array","items":{"type":"number"}},"u":{"type":"array","items":{"type":"number"}}}}"#
);
const SCHEDULER_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Scheduler","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""lateness_ns":{"type":"integer"},"overruns":{"type":"integer"},"skipped":{"type":"integer"},"dropped":{"type":"integer"}}}"#
);
const EVENT_SCHEMA: &str = concat!(
    r#"{"title":"cellctl.Event","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"#,
    r#""kind":{"type":"string"}}}"#
);
const POSE_IN_FRAME_SCHEMA: &str = concat!(
    r#"{"title":"foxglove.PoseInFrame","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}},"#,
    r#""frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":"#,
    r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"#,
    r#""orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}}"#
);
const FRAME_TRANSFORM_SCHEMA: &str = concat!(
    r#"{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}},"#,
    r#""parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":"#,
    r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"#,
    r#""rotation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}"#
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

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Vec3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

/// JSON body of `/wrench/*`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct WrenchMsg {
    timestamp: Time,
    #[serde(default)]
    seq: u64,
    force: Vec3,
    torque: Vec3,
}

impl WrenchMsg {
    fn new(t_ns: u64, seq: u64, w: &[f64; 6]) -> Self {
        WrenchMsg {
            timestamp: Time::from_ns(t_ns),
            seq,
            force: Vec3 {
                x: w[0],
                y: w[1],
                z: w[2],
            },
            torque: Vec3 {
                x: w[3],
                y: w[4],
                z: w[5],
            },
        }
    }
    /// Fx Fy Fz Mx My Mz.
    pub fn wrench(&self) -> [f64; 6] {
        [
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
        ]
    }
}

/// JSON body of `/setpoint`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct SetpointMsg {
    timestamp: Time,
    /// f_d per axis.
    pub setpoint: [f64; 6],
    /// Selected axes.
    pub selection: [bool; 6],
}

/// JSON body of `/controller`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ControllerMsg {
    timestamp: Time,
    /// Mode.
    pub mode: Mode,
    /// e per axis.
    pub e: [f64; 6],
    /// de per axis.
    pub de: [f64; 6],
    /// Δu per axis.
    pub du: [f64; 6],
    /// u per axis (mm / degrees).
    pub u: [f64; 6],
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct PoseMsg {
    position: Vec3,
    orientation: Quat,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct PoseInFrame {
    timestamp: Time,
    frame_id: &'static str,
    pose: PoseMsg,
}

#[derive(Debug, Clone, Serialize)]
struct FrameTransform {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: &'static str,
    translation: Vec3,
    rotation: Quat,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct SchedulerMsg {
    timestamp: Time,
    lateness_ns: u64,
    overruns: u64,
    skipped: u64,
    dropped: u64,
}

/// JSON body of `/events`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct EventMsg {
    timestamp: Time,
    /// The event.
    #[serde(flatten)]
    pub event: Event,
}

fn pose_msg(p: &Pose) -> PoseMsg {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    PoseMsg {
        position: Vec3 {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        orientation: Quat {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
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
            | Record::Event { t_ns, .. } => t_ns,
        }
    }

    /// Encodes the record as JSON into `buf` (cleared first); returns its index in [`CHANNELS`].
    pub fn encode(&self, buf: &mut Vec<u8>) -> usize {
        buf.clear();
        let ts = Time::from_ns(self.t_ns());
        match self {
            Record::RawWrench { t_ns, seq, wrench } => {
                put(buf, &WrenchMsg::new(*t_ns, *seq, wrench));
                0
            }
            Record::FilteredWrench { t_ns, wrench } => {
                put(buf, &WrenchMsg::new(*t_ns, 0, wrench));
                1
            }
            Record::Setpoint {
                setpoint,
                selection,
                ..
            } => {
                put(
                    buf,
                    &SetpointMsg {
                        timestamp: ts,
                        setpoint: *setpoint,
                        selection: *selection,
                    },
                );
                2
            }
            Record::Controller { mode, steps, .. } => {
                put(
                    buf,
                    &ControllerMsg {
                        timestamp: ts,
                        mode: *mode,
                        e: steps.map(|s| s.e),
                        de: steps.map(|s| s.de),
                        du: steps.map(|s| s.du),
                        u: steps.map(|s| s.u),
                    },
                );
                3
            }
            Record::Tcp { which, pose, .. } => {
                put(
                    buf,
                    &PoseInFrame {
                        timestamp: ts,
                        frame_id: "base",
                        pose: pose_msg(pose),
                    },
                );
                match which {
                    TcpKind::Commanded => 4,
                    TcpKind::Measured => 5,
                    TcpKind::Nominal => 6,
                }
            }
            Record::Scheduler {
                lateness_ns,
                overruns,
                skipped,
                dropped,
                ..
            } => {
                put(
                    buf,
                    &SchedulerMsg {
                        timestamp: ts,
                        lateness_ns: *lateness_ns,
                        overruns: *overruns,
                        skipped: *skipped,
                        dropped: *dropped,
                    },
                );
                7
            }
            Record::Event { event, .. } => {
                put(
                    buf,
                    &EventMsg {
                        timestamp: ts,
                        event: *event,
                    },
                );
                8
            }
        }
    }

    /// The messages of this record, in log order: its own channel's, then for a measured TCP its
    /// `/tf` companion. `emit` gets the channel (an index into [`CHANNELS`], or `CHANNELS.len()`
    /// for [`TF_CHANNEL`]), the log time (ns) and the payload encoded into `buf`; the first error
    /// ends it. The recorder, the digest and the live view all go through here.
    pub fn messages<E>(
        &self,
        buf: &mut Vec<u8>,
        mut emit: impl FnMut(usize, u64, &[u8]) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        let ch = self.encode(buf);
        emit(ch, self.t_ns(), buf)?;
        if let Record::Tcp {
            t_ns,
            which: TcpKind::Measured,
            pose,
        } = self
        {
            Record::encode_tf(*t_ns, pose, buf);
            emit(CHANNELS.len(), *t_ns, buf)?;
        }
        Ok(())
    }

    /// The measured TCP as a `foxglove.FrameTransform` (base → tcp), for the `/tf` channel.
    pub fn encode_tf(t_ns: u64, pose: &Pose, buf: &mut Vec<u8>) {
        buf.clear();
        let p = pose_msg(pose);
        put(
            buf,
            &FrameTransform {
                timestamp: Time::from_ns(t_ns),
                parent_frame_id: "base",
                child_frame_id: "tcp",
                translation: p.position,
                rotation: p.orientation,
            },
        );
    }
}

/// Serialises a derive(Serialize) body of numbers and strings into `buf`; this cannot fail for
/// such types, so the result is ignored.
fn put<T: Serialize>(buf: &mut Vec<u8>, v: &T) {
    let _ = serde_json::to_writer(buf, v);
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
    /// Records dropped because the sink could not keep up.
    fn dropped(&self) -> u64 {
        0
    }
}

/// Keeps records in memory (tests, in-process metrics) and digests them exactly like the MCAP
/// recorder does.
#[derive(Default, Debug)]
pub struct MemoryLog {
    /// The records, in order (raw wrench samples only if `keep_raw`).
    pub records: Vec<Record>,
    keep_raw: bool,
    digest: StreamDigest,
    buf: Vec<u8>,
}

impl MemoryLog {
    /// A log; `keep_raw = false` digests raw samples but does not store them (8 kHz adds up).
    pub fn new(keep_raw: bool) -> Self {
        MemoryLog {
            keep_raw,
            ..Default::default()
        }
    }
    /// Digest of everything recorded so far.
    pub fn digest(&self) -> String {
        self.digest.hex()
    }
}

/// Feeds a record into a digest (and a scratch buffer), including the `/tf` companion of measured
/// TCP records; shared by [`MemoryLog`] and the MCAP writer so both hash the same stream.
pub fn digest_record(d: &mut StreamDigest, buf: &mut Vec<u8>, r: &Record) {
    let _ = r.messages(
        buf,
        |ch, t_ns, data| -> Result<(), std::convert::Infallible> {
            d.update(topic(ch), t_ns, data);
            Ok(())
        },
    );
}

/// The topic of message channel `ch` as [`Record::messages`] numbers them: [`CHANNELS`], then
/// [`TF_CHANNEL`].
pub fn topic(ch: usize) -> &'static str {
    CHANNELS.get(ch).map_or(TF_CHANNEL.0, |c| c.0)
}

impl RecordSink for MemoryLog {
    fn record(&mut self, r: &Record) {
        digest_record(&mut self.digest, &mut self.buf, r);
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
    fn dropped(&self) -> u64 {
        self.0.dropped() + self.1.dropped()
    }
}

/// An output that may not have been asked for: records go to it when it is there.
impl<S: RecordSink> RecordSink for Option<S> {
    fn record(&mut self, r: &Record) {
        if let Some(s) = self {
            s.record(r);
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
