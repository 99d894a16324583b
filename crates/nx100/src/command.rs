//! Typed robot-control requests (division 1, §4.1) and their mapping to
//! (command, instance, attribute, service, data).

use crate::header::{Division, RequestHeader};
use crate::units::{Micrometres, Speed, TenThousandthDeg};
use crate::CodecError;

/// Service codes (§2.4).
pub mod service {
    /// Read a whole record.
    pub const GET_ALL: u8 = 0x01;
    /// Write a whole record / execute a move or job select.
    pub const SET_ALL: u8 = 0x02;
    /// Read one element.
    pub const GET_SINGLE: u8 = 0x0E;
    /// Write one element / execute a control command.
    pub const SET_SINGLE: u8 = 0x10;
    /// Plural read.
    pub const READ_PLURAL: u8 = 0x33;
    /// Plural write.
    pub const WRITE_PLURAL: u8 = 0x34;
}
use service::*;

/// A variable, register or I/O kind and its natural wire size (§4.6): everything a single
/// read/write (0x78-0x81, 0x8C) and a plural read/write (0x300-0x30C) address by number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Var {
    /// B: u8 (0x7A / 0x302).
    B,
    /// I: i16 (0x7B / 0x303).
    I,
    /// D: i32 (0x7C / 0x304).
    D,
    /// R: f32 (0x7D / 0x305).
    R,
    /// S: 16-byte string (0x7E / 0x306).
    S,
    /// S: 32-byte string, DX200 and later (0x8C / 0x30C).
    S32,
    /// P: robot position, 52 bytes (0x7F / 0x307).
    P,
    /// BP: base position, 36 bytes (0x80 / 0x308).
    Bp,
    /// EX: station position, 36 bytes (0x81 / 0x309).
    Ex,
    /// One I/O byte (0x78 / 0x300); the number is the I/O byte number (§4.7).
    Io,
    /// Register M: u16 (0x79 / 0x301).
    M,
}

impl Var {
    /// Every kind, in command order.
    pub const ALL: [Var; 11] = [
        Var::B,
        Var::I,
        Var::D,
        Var::R,
        Var::S,
        Var::S32,
        Var::P,
        Var::Bp,
        Var::Ex,
        Var::Io,
        Var::M,
    ];

    /// The single-element command.
    pub fn command(self) -> u16 {
        match self {
            Var::B => 0x7A,
            Var::I => 0x7B,
            Var::D => 0x7C,
            Var::R => 0x7D,
            Var::S => 0x7E,
            Var::S32 => 0x8C,
            Var::P => 0x7F,
            Var::Bp => 0x80,
            Var::Ex => 0x81,
            Var::Io => 0x78,
            Var::M => 0x79,
        }
    }
    /// The plural command.
    pub fn plural(self) -> u16 {
        match self {
            Var::B => 0x302,
            Var::I => 0x303,
            Var::D => 0x304,
            Var::R => 0x305,
            Var::S => 0x306,
            Var::S32 => 0x30C,
            Var::P => 0x307,
            Var::Bp => 0x308,
            Var::Ex => 0x309,
            Var::Io => 0x300,
            Var::M => 0x301,
        }
    }
    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            Var::B | Var::Io => 1,
            Var::I | Var::M => 2,
            Var::D | Var::R => 4,
            Var::S => 16,
            Var::S32 => 32,
            Var::P => Position::SIZE,
            Var::Bp | Var::Ex => AxisRecord::SIZE,
        }
    }
    /// A record (P, BP, EX) is read and written whole with services 0x01/0x02 and attribute 0;
    /// scalars with 0x0E/0x10 and attribute 1.
    pub fn is_record(self) -> bool {
        matches!(self, Var::P | Var::Bp | Var::Ex)
    }
    /// Plural counts must be even (§4.8).
    pub fn even_counts(self) -> bool {
        matches!(self, Var::B | Var::Io)
    }
    /// The largest plural count that fits the 479-byte data part.
    pub fn max_plural(self) -> usize {
        let max = (crate::MAX_DATA - 4) / self.size();
        if self.even_counts() {
            max - max % 2
        } else {
            max
        }
    }
    /// Pendant letter(s), for messages (`D`, `BP`, `IO`, `M`).
    pub fn letter(self) -> &'static str {
        match self {
            Var::B => "B",
            Var::I => "I",
            Var::D => "D",
            Var::R => "R",
            Var::S => "S",
            Var::S32 => "S32",
            Var::P => "P",
            Var::Bp => "BP",
            Var::Ex => "EX",
            Var::Io => "IO",
            Var::M => "M",
        }
    }
    fn from_command(c: u16) -> Option<Var> {
        Var::ALL.into_iter().find(|v| v.command() == c)
    }
    fn from_plural(c: u16) -> Option<Var> {
        Var::ALL.into_iter().find(|v| v.plural() == c)
    }
}

/// A BP or EX record (§4.5): data type, then 8 axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AxisRecord {
    /// 0 pulse, 16 base-frame value (BP only).
    pub data_type: u32,
    /// Axis values (pulses, or µm for BP cartesian).
    pub axes: [i32; 8],
}

impl AxisRecord {
    /// Size on the wire.
    pub const SIZE: usize = 36;
    fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.data_type.to_le_bytes());
        for a in self.axes {
            out.extend_from_slice(&a.to_le_bytes());
        }
    }
    /// Decodes exactly 36 bytes.
    pub fn decode(b: &[u8]) -> Option<AxisRecord> {
        if b.len() != Self::SIZE {
            return None;
        }
        let w = |i: usize| u32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
        Some(AxisRecord {
            data_type: w(0),
            axes: std::array::from_fn(|k| w(1 + k) as i32),
        })
    }
}

/// A variable, register or I/O value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// B.
    B(u8),
    /// I.
    I(i16),
    /// D.
    D(i32),
    /// R.
    R(f32),
    /// S (up to 16 bytes, NUL-padded on the wire).
    S(Vec<u8>),
    /// 32-byte S (up to 32 bytes, NUL-padded).
    S32(Vec<u8>),
    /// P.
    P(Position),
    /// BP.
    Bp(AxisRecord),
    /// EX.
    Ex(AxisRecord),
    /// One I/O byte, bit 0 = lowest signal.
    Io(u8),
    /// Register.
    M(u16),
}

fn padded(what: &'static str, s: &[u8], n: usize, out: &mut Vec<u8>) -> Result<(), CodecError> {
    if s.len() > n || s.contains(&0) {
        return Err(CodecError::Encode {
            what,
            reason: format!("{} bytes (NUL not allowed); at most {n}", s.len()),
        });
    }
    out.extend_from_slice(s);
    out.resize(out.len() + n - s.len(), 0);
    Ok(())
}

/// Up to the first NUL.
pub(crate) fn until_nul(b: &[u8]) -> &[u8] {
    &b[..b.iter().position(|&c| c == 0).unwrap_or(b.len())]
}

/// Little-endian value of 1..=4 bytes, missing high bytes zero (§9 rule 7).
fn low_bytes(b: &[u8]) -> Option<u32> {
    if b.is_empty() || b.len() > 4 {
        return None;
    }
    let mut w = [0u8; 4];
    w[..b.len()].copy_from_slice(b);
    Some(u32::from_le_bytes(w))
}

impl Value {
    /// The variable kind.
    pub fn var(&self) -> Var {
        match self {
            Value::B(_) => Var::B,
            Value::I(_) => Var::I,
            Value::D(_) => Var::D,
            Value::R(_) => Var::R,
            Value::S(_) => Var::S,
            Value::S32(_) => Var::S32,
            Value::P(_) => Var::P,
            Value::Bp(_) => Var::Bp,
            Value::Ex(_) => Var::Ex,
            Value::Io(_) => Var::Io,
            Value::M(_) => Var::M,
        }
    }
    /// Appends the natural wire form.
    pub fn encode(&self, out: &mut Vec<u8>) -> Result<(), CodecError> {
        match self {
            Value::B(v) | Value::Io(v) => out.push(*v),
            Value::I(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::M(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::D(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::R(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::S(s) => padded("S variable", s, 16, out)?,
            Value::S32(s) => padded("32-byte S variable", s, 32, out)?,
            Value::P(p) => p.encode(out),
            Value::Bp(r) | Value::Ex(r) => r.encode(out),
        }
        Ok(())
    }
    /// Decodes one value of `var` from its natural size. B, I/O, I and register values are
    /// accepted with 1 to 4 bytes (§9 rule 7: the low bytes count, missing ones are zero).
    pub fn decode(var: Var, b: &[u8]) -> Option<Value> {
        Some(match var {
            Var::B => Value::B(low_bytes(b)? as u8),
            Var::Io => Value::Io(low_bytes(b)? as u8),
            Var::I => Value::I(low_bytes(b)? as u16 as i16),
            Var::M => Value::M(low_bytes(b)? as u16),
            Var::D => Value::D(i32::from_le_bytes(b.try_into().ok()?)),
            Var::R => Value::R(f32::from_le_bytes(b.try_into().ok()?)),
            Var::S | Var::S32 => {
                if b.len() != var.size() {
                    return None;
                }
                let s = until_nul(b).to_vec();
                if var == Var::S {
                    Value::S(s)
                } else {
                    Value::S32(s)
                }
            }
            Var::P => Value::P(Position::decode(b)?),
            Var::Bp => Value::Bp(AxisRecord::decode(b)?),
            Var::Ex => Value::Ex(AxisRecord::decode(b)?),
        })
    }
    /// Decodes exactly the natural size (what a reply must carry, §10 rule 5).
    pub fn decode_exact(var: Var, b: &[u8]) -> Option<Value> {
        if b.len() != var.size() {
            return None;
        }
        Value::decode(var, b)
    }
}

/// A read-only record: status, alarms, job, axes, times, system information (§4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Record {
    /// 0x70 current alarm (instance 1-4), 60 B.
    Alarm,
    /// 0x71 alarm history, 60 B.
    AlarmHistory,
    /// 0x72 status, 8 B.
    Status,
    /// 0x73 executing job (instance = task), 44 B.
    ExecutingJob,
    /// 0x74 axis configuration, 32 B.
    AxisConfig,
    /// 0x75 robot position (1-8 pulse, 101-108 cartesian), 52 B.
    Position,
    /// 0x76 position error, 8 × i32 pulses.
    PositionError,
    /// 0x77 torque, 8 × i32 (ratio to rated).
    Torque,
    /// 0x88 management time, 28 B.
    ManagementTime,
    /// 0x89 system information, 48 B.
    SystemInfo,
    /// 0x30A alarm with sub-code strings, 268 B.
    AlarmDetailed,
    /// 0x30B alarm history with sub-code strings, 268 B.
    AlarmHistoryDetailed,
    /// 0x411 encoder temperature, 8 × i32 °C.
    EncoderTemperature,
    /// 0x412 regenerative power, 104 B (layout unknown).
    RegenerativePower,
    /// 0x413 converter temperature, 24 B.
    ConverterTemperature,
}

impl Record {
    /// Every record, in command order.
    pub const ALL: [Record; 15] = [
        Record::Alarm,
        Record::AlarmHistory,
        Record::Status,
        Record::ExecutingJob,
        Record::AxisConfig,
        Record::Position,
        Record::PositionError,
        Record::Torque,
        Record::ManagementTime,
        Record::SystemInfo,
        Record::AlarmDetailed,
        Record::AlarmHistoryDetailed,
        Record::EncoderTemperature,
        Record::RegenerativePower,
        Record::ConverterTemperature,
    ];

    /// The command number.
    pub fn command(self) -> u16 {
        match self {
            Record::Alarm => 0x70,
            Record::AlarmHistory => 0x71,
            Record::Status => 0x72,
            Record::ExecutingJob => 0x73,
            Record::AxisConfig => 0x74,
            Record::Position => 0x75,
            Record::PositionError => 0x76,
            Record::Torque => 0x77,
            Record::ManagementTime => 0x88,
            Record::SystemInfo => 0x89,
            Record::AlarmDetailed => 0x30A,
            Record::AlarmHistoryDetailed => 0x30B,
            Record::EncoderTemperature => 0x411,
            Record::RegenerativePower => 0x412,
            Record::ConverterTemperature => 0x413,
        }
    }
    fn from_command(c: u16) -> Option<Record> {
        Record::ALL.into_iter().find(|r| r.command() == c)
    }
    /// Field widths of elements 1..=n; the whole record is their concatenation.
    pub fn elements(self) -> &'static [usize] {
        match self {
            Record::Alarm | Record::AlarmHistory => &[4, 4, 4, 16, 32],
            Record::Status => &[4, 4],
            Record::ExecutingJob => &[32, 4, 4, 4],
            Record::Position => &[4; 13],
            Record::AxisConfig
            | Record::PositionError
            | Record::Torque
            | Record::EncoderTemperature => &[4; 8],
            Record::ManagementTime => &[16, 12],
            Record::SystemInfo => &[24, 16, 8],
            Record::AlarmDetailed | Record::AlarmHistoryDetailed => &[4, 4, 4, 16, 32, 16, 96, 96],
            // Read whole only (attribute 1 or 0).
            Record::RegenerativePower => &[104],
            Record::ConverterTemperature => &[24],
        }
    }
    /// The reply size for `element` (0 = whole record); `None` for an element that does not exist.
    pub fn reply_size(self, element: u8) -> Option<usize> {
        let e = self.elements();
        match element {
            0 => Some(e.iter().sum()),
            n if e.len() == 1 && n == 1 => Some(e[0]),
            n => e.get(n as usize - 1).copied(),
        }
    }
    /// Byte range of `element` inside the whole record.
    pub fn element_range(self, element: u8) -> Option<core::ops::Range<usize>> {
        let e = self.elements();
        if element == 0 || (e.len() == 1 && element == 1) {
            return Some(0..e.iter().sum());
        }
        let i = element as usize - 1;
        let len = *e.get(i)?;
        let start: usize = e[..i].iter().sum();
        Some(start..start + len)
    }
}

/// A robot position record (§4.4): 13 × i32.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Position {
    /// 0 pulse, 16 base, 17 robot, 18 tool, 19 user.
    pub data_type: u32,
    /// Figure word (stored and echoed unchanged).
    pub figure: u32,
    /// Tool number.
    pub tool: u32,
    /// User frame.
    pub user_frame: u32,
    /// Extended figure.
    pub extended_figure: u32,
    /// Axes: pulses, or X Y Z (µm) Rx Ry Rz (0.0001°) and two more words.
    pub axes: [i32; 8],
}

impl Position {
    /// Size on the wire.
    pub const SIZE: usize = 52;

    /// A base-frame cartesian position from mm and degrees; `None` if a value does not fit.
    pub fn base_mm_deg(xyz_mm: [f64; 3], rxyz_deg: [f64; 3], tool: u32) -> Option<Position> {
        let mut axes = [0i32; 8];
        for i in 0..3 {
            axes[i] = Micrometres::from_mm(xyz_mm[i])?.0;
            axes[3 + i] = TenThousandthDeg::from_deg(rxyz_deg[i])?.0;
        }
        Some(Position {
            data_type: 16,
            tool,
            axes,
            ..Position::default()
        })
    }

    /// X Y Z in mm and Rx Ry Rz in degrees (cartesian types only).
    pub fn mm_deg(&self) -> ([f64; 3], [f64; 3]) {
        (
            [0, 1, 2].map(|i| Micrometres(self.axes[i]).mm()),
            [3, 4, 5].map(|i| TenThousandthDeg(self.axes[i]).deg()),
        )
    }

    pub(crate) fn encode(&self, out: &mut Vec<u8>) {
        for w in [
            self.data_type,
            self.figure,
            self.tool,
            self.user_frame,
            self.extended_figure,
        ] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        for a in self.axes {
            out.extend_from_slice(&a.to_le_bytes());
        }
    }

    /// Decodes exactly 52 bytes.
    pub fn decode(b: &[u8]) -> Option<Position> {
        if b.len() != Self::SIZE {
            return None;
        }
        let w = |i: usize| u32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
        Some(Position {
            data_type: w(0),
            figure: w(1),
            tool: w(2),
            user_frame: w(3),
            extended_figure: w(4),
            axes: std::array::from_fn(|k| w(5 + k) as i32),
        })
    }
}

/// Cartesian move (0x8A, §4.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MoveCartesian {
    /// 1 joint absolute, 2 linear absolute, 3 linear incremental.
    pub kind: u16,
    /// Robot control group (1-8).
    pub robot_group: u32,
    /// Speed.
    pub speed: Speed,
    /// 16 base, 17 robot, 18 user, 19 tool (note: differs from the position-record codes).
    pub frame: u32,
    /// X Y Z.
    pub xyz: [Micrometres; 3],
    /// Rx Ry Rz.
    pub rxyz: [TenThousandthDeg; 3],
    /// Figure.
    pub figure: u32,
    /// Extended figure.
    pub extended_figure: u32,
    /// Tool number.
    pub tool: u32,
    /// User frame (frame 18).
    pub user_frame: u32,
}

impl MoveCartesian {
    /// A base-frame move of robot 1 to (or, `incremental`, by) X Y Z in mm and Rx Ry Rz in degrees,
    /// tool 0, figure 0: joint interpolation at `speed` % (`joint`), else linear at `speed` mm/s.
    /// `None` for a non-finite or out-of-range value, a non-positive speed, or joint + incremental
    /// (HSES has no incremental joint move).
    pub fn base_mm_deg(
        pose: &[f64; 6],
        speed: f64,
        joint: bool,
        incremental: bool,
    ) -> Option<MoveCartesian> {
        if !(speed.is_finite() && speed > 0.0) || (joint && incremental) {
            return None;
        }
        let um = |v: f64| Micrometres::from_mm(v);
        let deg = |v: f64| TenThousandthDeg::from_deg(v);
        Some(MoveCartesian {
            kind: match (joint, incremental) {
                (true, _) => 1,
                (false, false) => 2,
                (false, true) => 3,
            },
            robot_group: 1,
            speed: if joint {
                Speed::joint_pct(speed.min(100.0))
            } else {
                Speed::linear_mm_s(speed)
            },
            frame: 16,
            xyz: [um(pose[0])?, um(pose[1])?, um(pose[2])?],
            rxyz: [deg(pose[3])?, deg(pose[4])?, deg(pose[5])?],
            figure: 0,
            extended_figure: 0,
            tool: 0,
            user_frame: 0,
        })
    }
}

/// Pulse move (0x8B, §4.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MovePulse {
    /// 1 joint absolute, 2 linear absolute.
    pub kind: u16,
    /// Robot control group.
    pub robot_group: u32,
    /// Speed.
    pub speed: Speed,
    /// Robot axes 1-8 (pulses).
    pub axes: [i32; 8],
    /// Tool number.
    pub tool: u32,
}

/// Cycle mode (0x84).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cycle {
    /// Step.
    Step = 1,
    /// One cycle.
    OneCycle = 2,
    /// Continuous.
    Continuous = 3,
}

/// A typed robot-control request.
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// Read a record (0x70-0x77, 0x88, 0x89, 0x30A, 0x30B, 0x411-0x413); element 0 = whole.
    Read {
        /// Which record.
        record: Record,
        /// Instance (alarm slot, task, control group, …).
        instance: u16,
        /// Element (0 = all).
        element: u8,
    },
    /// Read one variable, register or I/O byte (0x78-0x81, 0x8C). `element` selects one word of a
    /// P/BP/EX record (0 = whole); it is always 0 for scalars.
    ReadVar {
        /// Kind.
        var: Var,
        /// Number.
        index: u16,
        /// Element of a record (0 = whole).
        element: u8,
    },
    /// Write one variable, register or I/O byte.
    WriteVar {
        /// Number.
        index: u16,
        /// Value (its kind selects the command).
        value: Value,
    },
    /// 0x82 instance 1: alarm reset.
    ResetAlarm,
    /// 0x82 instance 2: error cancel.
    CancelError,
    /// 0x83 instance 1: HOLD on/off.
    Hold(bool),
    /// 0x83 instance 2: servo power on/off.
    Servo(bool),
    /// 0x83 instance 3: HLOCK on/off.
    HLock(bool),
    /// 0x84 cycle selection.
    SelectCycle(Cycle),
    /// 0x85 pendant message (≤ 30 characters, sent in a 32-byte field).
    DisplayMessage(Vec<u8>),
    /// 0x86 start the selected job.
    StartJob,
    /// 0x87 select a job (name without `.JBI`, line 0-9999).
    SelectJob {
        /// Instance (1 = executing job; 10-25 master job of a task).
        instance: u16,
        /// Name.
        name: Vec<u8>,
        /// Line.
        line: u32,
    },
    /// 0x8A cartesian move.
    MoveCartesian(MoveCartesian),
    /// 0x8B pulse move.
    MovePulse(MovePulse),
    /// 0x300-0x30C plural read.
    ReadVars {
        /// Kind.
        var: Var,
        /// First number.
        first: u16,
        /// Count (elements, not bytes).
        count: u32,
    },
    /// 0x300-0x30C plural write.
    WriteVars {
        /// First number.
        first: u16,
        /// Values (all of one kind).
        values: Vec<Value>,
    },
}

fn on_off(on: bool) -> u32 {
    if on {
        1
    } else {
        2
    }
}

fn u32s(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

impl Request {
    /// Reads the status words (0x72).
    pub const STATUS: Request = Request::Read {
        record: Record::Status,
        instance: 1,
        element: 0,
    };

    /// Whether repeating the request cannot change the controller (§10 rule 2: only these are
    /// retried after a timeout).
    pub fn is_idempotent_read(&self) -> bool {
        matches!(
            self,
            Request::Read { .. } | Request::ReadVar { .. } | Request::ReadVars { .. }
        )
    }

    /// (command, instance, attribute, service, data).
    #[allow(
        clippy::too_many_lines,
        reason = "the encoder table: one short arm per request kind, read as one table"
    )]
    pub fn wire(&self) -> Result<(u16, u16, u8, u8, Vec<u8>), CodecError> {
        Ok(match self {
            Request::Read {
                record,
                instance,
                element,
            } => {
                if record.reply_size(*element).is_none() {
                    return Err(CodecError::Encode {
                        what: "record read",
                        reason: format!("{record:?} has no element {element}"),
                    });
                }
                let svc = if *element == 0 { GET_ALL } else { GET_SINGLE };
                (record.command(), *instance, *element, svc, vec![])
            }
            Request::ReadVar {
                var,
                index,
                element,
            } => {
                if var.is_record() {
                    if *element as usize > var.size() / 4 {
                        return Err(CodecError::Encode {
                            what: "record variable read",
                            reason: format!("{} has no element {element}", var.letter()),
                        });
                    }
                    let svc = if *element == 0 { GET_ALL } else { GET_SINGLE };
                    (var.command(), *index, *element, svc, vec![])
                } else {
                    (var.command(), *index, 1, GET_SINGLE, vec![])
                }
            }
            Request::WriteVar { index, value } => {
                let mut d = Vec::with_capacity(value.var().size());
                value.encode(&mut d)?;
                let var = value.var();
                if var.is_record() {
                    (var.command(), *index, 0, SET_ALL, d)
                } else {
                    (var.command(), *index, 1, SET_SINGLE, d)
                }
            }
            Request::ResetAlarm => (0x82, 1, 1, SET_SINGLE, u32s(&[1])),
            Request::CancelError => (0x82, 2, 1, SET_SINGLE, u32s(&[1])),
            Request::Hold(on) => (0x83, 1, 1, SET_SINGLE, u32s(&[on_off(*on)])),
            Request::Servo(on) => (0x83, 2, 1, SET_SINGLE, u32s(&[on_off(*on)])),
            Request::HLock(on) => (0x83, 3, 1, SET_SINGLE, u32s(&[on_off(*on)])),
            Request::SelectCycle(c) => (0x84, 2, 1, SET_SINGLE, u32s(&[*c as u32])),
            Request::DisplayMessage(m) => {
                let mut d = Vec::with_capacity(32);
                padded("pendant message", m, 32, &mut d)?;
                (0x85, 1, 1, SET_SINGLE, d)
            }
            Request::StartJob => (0x86, 1, 1, SET_SINGLE, u32s(&[1])),
            Request::SelectJob {
                instance,
                name,
                line,
            } => {
                if *line > 9999 {
                    return Err(CodecError::Encode {
                        what: "job select",
                        reason: format!("line {line}; expected 0-9999"),
                    });
                }
                let mut d = Vec::with_capacity(36);
                padded("job name", name, 32, &mut d)?;
                d.extend_from_slice(&line.to_le_bytes());
                (0x87, *instance, 0, SET_ALL, d)
            }
            Request::MoveCartesian(m) => {
                let (class, speed) = m.speed.wire();
                let mut w = vec![m.robot_group, 0, class, speed, m.frame];
                w.extend(m.xyz.iter().map(|v| v.0 as u32));
                w.extend(m.rxyz.iter().map(|v| v.0 as u32));
                w.extend([0, 0, m.figure, m.extended_figure, m.tool, m.user_frame]);
                w.extend([0u32; 9]);
                (0x8A, m.kind, 1, SET_ALL, u32s(&w))
            }
            Request::MovePulse(m) => {
                let (class, speed) = m.speed.wire();
                let mut w = vec![m.robot_group, 0, class, speed];
                w.extend(m.axes.iter().map(|v| *v as u32));
                w.push(m.tool);
                w.extend([0u32; 9]);
                (0x8B, m.kind, 1, SET_ALL, u32s(&w))
            }
            Request::ReadVars { var, first, count } => {
                check_plural(*var, *count as usize)?;
                (var.plural(), *first, 0, READ_PLURAL, u32s(&[*count]))
            }
            Request::WriteVars { first, values } => {
                let var = values
                    .first()
                    .map(Value::var)
                    .ok_or_else(|| CodecError::Encode {
                        what: "plural write",
                        reason: "no values".into(),
                    })?;
                check_plural(var, values.len())?;
                let mut d = u32s(&[values.len() as u32]);
                for v in values {
                    if v.var() != var {
                        return Err(CodecError::Encode {
                            what: "plural write",
                            reason: "values of mixed kinds".into(),
                        });
                    }
                    v.encode(&mut d)?;
                }
                (var.plural(), *first, 0, WRITE_PLURAL, d)
            }
        })
    }

    /// Encodes the request with `request_id` into `out` (cleared first). Reads, scalar writes and
    /// moves are written straight into `out`, so a reused buffer makes the hot path of a control
    /// loop allocation-free; the other requests go through [`Request::wire`].
    pub fn encode_into(&self, request_id: u8, out: &mut Vec<u8>) -> Result<(), CodecError> {
        let head = |command, instance, attribute, service, out: &mut Vec<u8>| {
            RequestHeader {
                division: Division::Robot,
                request_id,
                block: 0,
                command,
                instance,
                attribute,
                service,
            }
            .write_into(out)
        };
        let words = |w: &[u32], out: &mut Vec<u8>| {
            for v in w {
                out.extend_from_slice(&v.to_le_bytes());
            }
        };
        match self {
            Request::Read {
                record,
                instance,
                element,
            } if record.reply_size(*element).is_some() => {
                let svc = if *element == 0 { GET_ALL } else { GET_SINGLE };
                head(record.command(), *instance, *element, svc, out);
            }
            Request::ReadVar {
                var,
                index,
                element: 0,
            } => {
                let (attr, svc) = if var.is_record() {
                    (0, GET_ALL)
                } else {
                    (1, GET_SINGLE)
                };
                head(var.command(), *index, attr, svc, out);
            }
            Request::WriteVar { index, value } if !value.var().is_record() => {
                head(value.var().command(), *index, 1, SET_SINGLE, out);
                value.encode(out)?;
            }
            Request::MoveCartesian(m) => {
                head(0x8A, m.kind, 1, SET_ALL, out);
                let (class, speed) = m.speed.wire();
                words(&[m.robot_group, 0, class, speed, m.frame], out);
                for v in m.xyz {
                    out.extend_from_slice(&v.0.to_le_bytes());
                }
                for v in m.rxyz {
                    out.extend_from_slice(&v.0.to_le_bytes());
                }
                words(
                    &[0, 0, m.figure, m.extended_figure, m.tool, m.user_frame],
                    out,
                );
                words(&[0; 9], out);
            }
            Request::MovePulse(m) => {
                head(0x8B, m.kind, 1, SET_ALL, out);
                let (class, speed) = m.speed.wire();
                words(&[m.robot_group, 0, class, speed], out);
                for v in m.axes {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                words(&[m.tool], out);
                words(&[0; 9], out);
            }
            other => {
                let (command, instance, attribute, service, data) = other.wire()?;
                head(command, instance, attribute, service, out);
                out.extend_from_slice(&data);
            }
        }
        RequestHeader::set_data_len(out)
    }

    /// Encodes the request with `request_id`.
    pub fn encode(&self, request_id: u8) -> Result<Vec<u8>, CodecError> {
        let (command, instance, attribute, service, data) = self.wire()?;
        RequestHeader {
            division: Division::Robot,
            request_id,
            block: 0,
            command,
            instance,
            attribute,
            service,
        }
        .encode(&data)
    }

    /// Decodes a robot-control request datagram: (request id, request).
    pub fn decode(b: &[u8]) -> Result<(u8, Request), CodecError> {
        let (h, d) = RequestHeader::decode(b)?;
        if h.division != Division::Robot {
            return Err(CodecError::Field {
                field: "processing division",
                offset: 9,
                value: h.division as u32,
                expected: "1 for a robot-control request",
            });
        }
        Ok((
            h.request_id,
            Request::from_wire(h.command, h.instance, h.attribute, h.service, d)?,
        ))
    }

    /// The typed request for (command, instance, attribute, service, data). The errors say which
    /// check failed, in the order of §9 (command, service, attribute, data presence, data size);
    /// instance ranges are the controller's business, not the codec's.
    pub fn from_wire(
        command: u16,
        instance: u16,
        attribute: u8,
        service: u8,
        d: &[u8],
    ) -> Result<Request, CodecError> {
        let w = Wire {
            command,
            instance,
            attribute,
            service,
            d,
        };
        if let Some(record) = Record::from_command(command) {
            return w.record_read(record);
        }
        if let Some(var) = Var::from_command(command) {
            return w.var_single(var);
        }
        if let Some(var) = Var::from_plural(command) {
            return w.var_plural(var);
        }
        match command {
            0x82..=0x86 => w.system_control(),
            0x87 => w.select_job(),
            0x8A => w.move_cartesian(),
            0x8B => w.move_pulse(),
            _ => Err(w.unknown()),
        }
    }
}

/// One request as it came off the wire, decoded family by family ([`Request::from_wire`]).
struct Wire<'a> {
    command: u16,
    instance: u16,
    attribute: u8,
    service: u8,
    d: &'a [u8],
}

impl Wire<'_> {
    /// `ok`, or the data-size error (missing data when there is none).
    fn size(&self, expected: &'static str, ok: bool) -> Result<(), CodecError> {
        if ok {
            Ok(())
        } else if self.d.is_empty() {
            Err(CodecError::MissingData {
                command: self.command,
            })
        } else {
            Err(CodecError::PayloadSize {
                command: self.command,
                actual: self.d.len(),
                expected,
            })
        }
    }
    fn unknown(&self) -> CodecError {
        CodecError::UnknownCommand {
            command: self.command,
            instance: self.instance,
            attribute: self.attribute,
            service: self.service,
        }
    }
    fn bad_service(&self) -> CodecError {
        CodecError::Service {
            command: self.command,
            service: self.service,
        }
    }
    fn bad_attribute(&self) -> CodecError {
        CodecError::Attribute {
            command: self.command,
            attribute: self.attribute,
        }
    }
    /// Data word `i` (call only after the size check).
    fn word(&self, i: usize) -> u32 {
        let d = self.d;
        u32::from_le_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]])
    }
    /// Move requests: speed class and value in words 2 and 3 (call only after the size check).
    fn speed(&self) -> Result<Speed, CodecError> {
        Speed::from_wire(self.word(2), self.word(3)).ok_or(CodecError::Field {
            field: "speed class",
            offset: 40,
            value: self.word(2),
            expected: "0 joint %, 1 V, 2 VR",
        })
    }
    fn read(&self) -> bool {
        self.service == GET_ALL || self.service == GET_SINGLE
    }
    fn write(&self) -> bool {
        self.service == SET_ALL || self.service == SET_SINGLE
    }

    fn record_read(&self, record: Record) -> Result<Request, CodecError> {
        if !self.read() {
            return Err(self.bad_service());
        }
        // Whole-record reads use service 0x01 (attribute 0 or, leniently, any element the
        // record has); single reads 0x0E with attribute n.
        let element = if self.service == GET_ALL {
            0
        } else {
            self.attribute
        };
        if record.reply_size(self.attribute).is_none() {
            return Err(self.bad_attribute());
        }
        if !self.d.is_empty() {
            return Err(CodecError::PayloadSize {
                command: self.command,
                actual: self.d.len(),
                expected: "no data",
            });
        }
        Ok(Request::Read {
            record,
            instance: self.instance,
            element,
        })
    }

    fn var_single(&self, var: Var) -> Result<Request, CodecError> {
        if var.is_record() {
            let max = (var.size() / 4) as u8;
            if self.attribute > max {
                return Err(self.bad_attribute());
            }
            if self.read() {
                return Ok(Request::ReadVar {
                    var,
                    index: self.instance,
                    element: if self.service == GET_ALL {
                        0
                    } else {
                        self.attribute
                    },
                });
            }
        } else {
            // §9 rule 8a: attribute 0 is accepted for scalars as well as 1.
            if self.attribute > 1 {
                return Err(self.bad_attribute());
            }
            if self.read() {
                return Ok(Request::ReadVar {
                    var,
                    index: self.instance,
                    element: 0,
                });
            }
        }
        if !self.write() {
            return Err(self.bad_service());
        }
        self.size("the variable's natural size", !self.d.is_empty())?;
        let value = Value::decode(var, self.d).ok_or(CodecError::PayloadSize {
            command: self.command,
            actual: self.d.len(),
            expected: "the variable's natural size",
        })?;
        Ok(Request::WriteVar {
            index: self.instance,
            value,
        })
    }

    fn var_plural(&self, var: Var) -> Result<Request, CodecError> {
        if self.service != READ_PLURAL && self.service != WRITE_PLURAL {
            return Err(self.bad_service());
        }
        if self.attribute != 0 {
            return Err(self.bad_attribute());
        }
        let d = self.d;
        self.size("at least the 4-byte count", d.len() >= 4)?;
        let count = self.word(0) as usize;
        if check_plural(var, count).is_err() {
            return Err(CodecError::PayloadSize {
                command: self.command,
                actual: d.len(),
                expected: "a count within the 479-byte limit (and even for B and I/O)",
            });
        }
        if self.service == READ_PLURAL {
            self.size("4 bytes (the count)", d.len() == 4)?;
            return Ok(Request::ReadVars {
                var,
                first: self.instance,
                count: count as u32,
            });
        }
        self.size(
            "4 + count × element size",
            d.len() == 4 + count * var.size(),
        )?;
        let values = d[4..]
            .chunks_exact(var.size())
            .map(|c| Value::decode(var, c))
            .collect::<Option<Vec<_>>>()
            .ok_or(CodecError::PayloadSize {
                command: self.command,
                actual: d.len(),
                expected: "whole elements",
            })?;
        Ok(Request::WriteVars {
            first: self.instance,
            values,
        })
    }

    /// 0x82 reset/cancel, 0x83 HOLD/servo/HLOCK, 0x84 cycle, 0x85 message, 0x86 start.
    fn system_control(&self) -> Result<Request, CodecError> {
        let (command, instance) = (self.command, self.instance);
        if !self.write() {
            return Err(self.bad_service());
        }
        if self.attribute > 1 {
            return Err(self.bad_attribute());
        }
        if command == 0x85 {
            self.size("up to 32 bytes", !self.d.is_empty() && self.d.len() <= 32)?;
            return Ok(Request::DisplayMessage(until_nul(self.d).to_vec()));
        }
        self.size("4 bytes", self.d.len() == 4)?;
        let v = self.word(0);
        let bad = |expected: &'static str| CodecError::Field {
            field: "command data",
            offset: 32,
            value: v,
            expected,
        };
        let flag = || match v {
            1 => Ok(true),
            2 => Ok(false),
            _ => Err(bad("1 (on) or 2 (off)")),
        };
        Ok(match (command, instance) {
            (0x82, 1) => Request::ResetAlarm,
            (0x82, 2) => Request::CancelError,
            (0x83, 1) => Request::Hold(flag()?),
            (0x83, 2) => Request::Servo(flag()?),
            (0x83, 3) => Request::HLock(flag()?),
            (0x84, 2) => Request::SelectCycle(match v {
                1 => Cycle::Step,
                2 => Cycle::OneCycle,
                3 => Cycle::Continuous,
                _ => return Err(bad("1 step, 2 one cycle, 3 continuous")),
            }),
            (0x86, 1) => Request::StartJob,
            _ => return Err(CodecError::Instance { command, instance }),
        })
    }

    fn select_job(&self) -> Result<Request, CodecError> {
        if self.service != SET_ALL {
            return Err(self.bad_service());
        }
        // Real controllers answer a non-zero attribute with A002 (§3.2).
        if self.attribute != 0 {
            return Err(self.bad_attribute());
        }
        self.size("36 bytes (name[32], line)", self.d.len() == 36)?;
        Ok(Request::SelectJob {
            instance: self.instance,
            name: until_nul(&self.d[..32]).to_vec(),
            line: self.word(8),
        })
    }

    fn move_cartesian(&self) -> Result<Request, CodecError> {
        if self.service != SET_ALL {
            return Err(self.bad_service());
        }
        if self.attribute > 1 {
            return Err(self.bad_attribute());
        }
        // The FS100 manual documents only the first 17 words: accept 68..=104 bytes,
        // the missing words taken as 0 (§9 rule 8).
        let n = self.d.len();
        self.size(
            "68 to 104 bytes, a multiple of 4",
            (68..=104).contains(&n) && n.is_multiple_of(4),
        )?;
        let speed = self.speed()?;
        let word = |i| self.word(i);
        Ok(Request::MoveCartesian(MoveCartesian {
            kind: self.instance,
            robot_group: word(0),
            speed,
            frame: word(4),
            xyz: [5, 6, 7].map(|i| Micrometres(word(i) as i32)),
            rxyz: [8, 9, 10].map(|i| TenThousandthDeg(word(i) as i32)),
            figure: word(13),
            extended_figure: word(14),
            tool: word(15),
            user_frame: word(16),
        }))
    }

    fn move_pulse(&self) -> Result<Request, CodecError> {
        if self.service != SET_ALL {
            return Err(self.bad_service());
        }
        if self.attribute > 1 {
            return Err(self.bad_attribute());
        }
        self.size("88 bytes", self.d.len() == 88)?;
        let speed = self.speed()?;
        Ok(Request::MovePulse(MovePulse {
            kind: self.instance,
            robot_group: self.word(0),
            speed,
            axes: std::array::from_fn(|k| self.word(4 + k) as i32),
            tool: self.word(12),
        }))
    }
}

/// Plural limits (§4.1): counts fit the 479-byte data part; B and I/O counts are even.
fn check_plural(var: Var, count: usize) -> Result<(), CodecError> {
    let max = var.max_plural();
    if count == 0 || count > max || (var.even_counts() && !count.is_multiple_of(2)) {
        return Err(CodecError::Encode {
            what: "plural request",
            reason: format!(
                "{count} {} values; expected 1..={max}{}",
                var.letter(),
                if var.even_counts() { ", even" } else { "" }
            ),
        });
    }
    Ok(())
}

/// Parses a pendant-style name such as `D5`, `B0`, `R3`, `S1`, `P2`, `BP1`, `EX0`, `M10`, `IO2701`
/// into the kind and number; the error says what was expected. (32-byte S variables have no
/// pendant name of their own: use [`Var::S32`] directly.)
pub fn parse_var_name(s: &str) -> Result<(Var, u16), String> {
    let s = s.trim();
    let split = s
        .find(|c: char| c.is_ascii_digit())
        .ok_or_else(|| format!("variable `{s}`: expected a letter and a number, e.g. D5"))?;
    let (letter, number) = s.split_at(split);
    let upper = letter.trim().to_ascii_uppercase();
    let var = match upper.as_str() {
        "B" => Var::B,
        "I" => Var::I,
        "D" => Var::D,
        "R" => Var::R,
        "S" => Var::S,
        "P" => Var::P,
        "BP" => Var::Bp,
        "EX" => Var::Ex,
        "M" => Var::M,
        "IO" => Var::Io,
        other => {
            return Err(format!(
                "variable `{s}`: unknown kind `{other}`; expected B I D R S P BP EX M IO"
            ))
        }
    };
    let n: u16 = number
        .trim()
        .parse()
        .map_err(|_| format!("variable `{s}`: `{number}` is not a number 0-65535"))?;
    Ok((var, n))
}
