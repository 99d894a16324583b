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

/// A variable kind and its natural wire size (§4.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Var {
    /// B: u8.
    B,
    /// I: i16.
    I,
    /// D: i32.
    D,
    /// R: f32.
    R,
    /// S: 16-byte string.
    S,
}

impl Var {
    fn command(self) -> u16 {
        match self {
            Var::B => 0x7A,
            Var::I => 0x7B,
            Var::D => 0x7C,
            Var::R => 0x7D,
            Var::S => 0x7E,
        }
    }
    fn plural(self) -> u16 {
        match self {
            Var::B => 0x302,
            Var::I => 0x303,
            Var::D => 0x304,
            Var::R => 0x305,
            Var::S => 0x306,
        }
    }
    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            Var::B => 1,
            Var::I => 2,
            Var::D | Var::R => 4,
            Var::S => 16,
        }
    }
    fn from_command(c: u16) -> Option<Var> {
        [Var::B, Var::I, Var::D, Var::R, Var::S]
            .into_iter()
            .find(|v| v.command() == c)
    }
    fn from_plural(c: u16) -> Option<Var> {
        [Var::B, Var::I, Var::D, Var::R, Var::S]
            .into_iter()
            .find(|v| v.plural() == c)
    }
}

/// A variable value.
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
        }
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), CodecError> {
        match self {
            Value::B(v) => out.push(*v),
            Value::I(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::D(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::R(v) => out.extend_from_slice(&v.to_le_bytes()),
            Value::S(s) => {
                if s.len() > 16 {
                    return Err(CodecError::Encode {
                        what: "S variable",
                        reason: format!("{} bytes; at most 16", s.len()),
                    });
                }
                let mut f = [0u8; 16];
                f[..s.len()].copy_from_slice(s);
                out.extend_from_slice(&f);
            }
        }
        Ok(())
    }
    /// Decodes one value of `var` from exactly `var.size()` bytes (B/I/M writes of 4 bytes are
    /// accepted too, §4.6: the low bytes count).
    pub fn decode(var: Var, b: &[u8]) -> Option<Value> {
        Some(match var {
            Var::B => Value::B(*b.first().filter(|_| b.len() == 1 || b.len() == 4)?),
            Var::I => {
                if b.len() != 2 && b.len() != 4 {
                    return None;
                }
                Value::I(i16::from_le_bytes([b[0], b[1]]))
            }
            Var::D => Value::D(i32::from_le_bytes(b.try_into().ok()?)),
            Var::R => Value::R(f32::from_le_bytes(b.try_into().ok()?)),
            Var::S => {
                if b.len() != 16 {
                    return None;
                }
                let end = b.iter().position(|&c| c == 0).unwrap_or(16);
                Value::S(b[..end].to_vec())
            }
        })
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
    /// 0x70 (current, instance 1-4) or 0x71 (history) alarm, whole record.
    ReadAlarm {
        /// History (0x71) rather than current (0x70).
        history: bool,
        /// Instance.
        instance: u16,
    },
    /// 0x72 status words.
    ReadStatus,
    /// 0x73 executing job of a task (1 = master).
    ReadExecutingJob {
        /// Task instance.
        task: u16,
    },
    /// 0x75 robot position (1-8 pulse, 101-108 cartesian base frame).
    ReadPosition {
        /// Instance.
        instance: u16,
    },
    /// 0x78 read one I/O byte.
    ReadIo {
        /// I/O byte number.
        byte: u16,
    },
    /// 0x78 write one I/O byte (network inputs only on a real controller).
    WriteIo {
        /// I/O byte number.
        byte: u16,
        /// Value.
        value: u8,
    },
    /// 0x79 read a register.
    ReadRegister {
        /// Register number.
        number: u16,
    },
    /// 0x79 write a register.
    WriteRegister {
        /// Register number.
        number: u16,
        /// Value.
        value: u16,
    },
    /// 0x7A-0x7E read a variable.
    ReadVar {
        /// Kind.
        var: Var,
        /// Index.
        index: u16,
    },
    /// 0x7A-0x7E write a variable.
    WriteVar {
        /// Index.
        index: u16,
        /// Value (its kind selects the command).
        value: Value,
    },
    /// 0x7F read a P variable.
    ReadPVar {
        /// Index.
        index: u16,
    },
    /// 0x7F write a P variable.
    WritePVar {
        /// Index.
        index: u16,
        /// Position.
        position: Position,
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
    /// 0x302-0x306 plural variable read.
    ReadVars {
        /// Kind.
        var: Var,
        /// First index.
        first: u16,
        /// Count.
        count: u32,
    },
    /// 0x302-0x306 plural variable write.
    WriteVars {
        /// First index.
        first: u16,
        /// Values (all of one kind).
        values: Vec<Value>,
    },
    /// A command of the spec this codec does not type yet (kept verbatim).
    Other {
        /// Command.
        command: u16,
        /// Instance.
        instance: u16,
        /// Attribute.
        attribute: u8,
        /// Service.
        service: u8,
        /// Data part.
        data: Vec<u8>,
    },
}

/// Commands in the spec that decode to [`Request::Other`] (not typed yet).
const UNTYPED: &[u16] = &[
    0x74, 0x76, 0x77, 0x80, 0x81, 0x88, 0x89, 0x8C, 0x300, 0x301, 0x307, 0x308, 0x309, 0x30A,
    0x30B, 0x30C, 0x411, 0x412, 0x413,
];

fn on_off(on: bool) -> u32 {
    if on {
        1
    } else {
        2
    }
}

fn fixed(what: &'static str, s: &[u8], n: usize) -> Result<Vec<u8>, CodecError> {
    if s.len() > n || s.contains(&0) {
        return Err(CodecError::Encode {
            what,
            reason: format!("{} bytes (NUL not allowed); at most {n}", s.len()),
        });
    }
    let mut f = vec![0u8; n];
    f[..s.len()].copy_from_slice(s);
    Ok(f)
}

fn u32s(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

impl Request {
    /// (command, instance, attribute, service, data).
    pub fn wire(&self) -> Result<(u16, u16, u8, u8, Vec<u8>), CodecError> {
        Ok(match self {
            Request::ReadAlarm { history, instance } => (
                if *history { 0x71 } else { 0x70 },
                *instance,
                0,
                GET_ALL,
                vec![],
            ),
            Request::ReadStatus => (0x72, 1, 0, GET_ALL, vec![]),
            Request::ReadExecutingJob { task } => (0x73, *task, 0, GET_ALL, vec![]),
            Request::ReadPosition { instance } => (0x75, *instance, 0, GET_ALL, vec![]),
            Request::ReadIo { byte } => (0x78, *byte, 1, GET_SINGLE, vec![]),
            Request::WriteIo { byte, value } => (0x78, *byte, 1, SET_SINGLE, vec![*value]),
            Request::ReadRegister { number } => (0x79, *number, 1, GET_SINGLE, vec![]),
            Request::WriteRegister { number, value } => {
                (0x79, *number, 1, SET_SINGLE, value.to_le_bytes().to_vec())
            }
            Request::ReadVar { var, index } => (var.command(), *index, 1, GET_SINGLE, vec![]),
            Request::WriteVar { index, value } => {
                let mut d = Vec::new();
                value.encode(&mut d)?;
                (value.var().command(), *index, 1, SET_SINGLE, d)
            }
            Request::ReadPVar { index } => (0x7F, *index, 0, GET_ALL, vec![]),
            Request::WritePVar { index, position } => {
                let mut d = Vec::with_capacity(Position::SIZE);
                position.encode(&mut d);
                (0x7F, *index, 0, SET_ALL, d)
            }
            Request::ResetAlarm => (0x82, 1, 1, SET_SINGLE, u32s(&[1])),
            Request::CancelError => (0x82, 2, 1, SET_SINGLE, u32s(&[1])),
            Request::Hold(on) => (0x83, 1, 1, SET_SINGLE, u32s(&[on_off(*on)])),
            Request::Servo(on) => (0x83, 2, 1, SET_SINGLE, u32s(&[on_off(*on)])),
            Request::HLock(on) => (0x83, 3, 1, SET_SINGLE, u32s(&[on_off(*on)])),
            Request::SelectCycle(c) => (0x84, 2, 1, SET_SINGLE, u32s(&[*c as u32])),
            Request::DisplayMessage(m) => {
                (0x85, 1, 1, SET_SINGLE, fixed("pendant message", m, 32)?)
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
                let mut d = fixed("job name", name, 32)?;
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
            Request::Other {
                command,
                instance,
                attribute,
                service,
                data,
            } => (*command, *instance, *attribute, *service, data.clone()),
        })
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

    /// The typed request for (command, instance, attribute, service, data).
    pub fn from_wire(
        command: u16,
        instance: u16,
        attribute: u8,
        service: u8,
        d: &[u8],
    ) -> Result<Request, CodecError> {
        let size = |expected: &'static str, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(CodecError::PayloadSize {
                    command,
                    actual: d.len(),
                    expected,
                })
            }
        };
        let unknown = || CodecError::UnknownCommand {
            command,
            instance,
            attribute,
            service,
        };
        let word = |i: usize| -> u32 {
            u32::from_le_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]])
        };
        // Move requests: speed class and value in words 2 and 3 (call only after the size check).
        let speed = || {
            Speed::from_wire(word(2), word(3)).ok_or(CodecError::Field {
                field: "speed class",
                offset: 40,
                value: word(2),
                expected: "0 joint %, 1 V, 2 VR",
            })
        };
        let read = service == GET_ALL || service == GET_SINGLE;
        let write = service == SET_ALL || service == SET_SINGLE;
        Ok(match command {
            0x70 | 0x71 if read => {
                size("no data", d.is_empty())?;
                Request::ReadAlarm {
                    history: command == 0x71,
                    instance,
                }
            }
            0x72 if read => Request::ReadStatus,
            0x73 if read => Request::ReadExecutingJob { task: instance },
            0x75 if read => Request::ReadPosition { instance },
            0x78 if read => Request::ReadIo { byte: instance },
            0x78 if write => {
                size("1 byte (or 4)", d.len() == 1 || d.len() == 4)?;
                Request::WriteIo {
                    byte: instance,
                    value: d[0],
                }
            }
            0x79 if read => Request::ReadRegister { number: instance },
            0x79 if write => {
                size("2 bytes (or 4)", d.len() == 2 || d.len() == 4)?;
                Request::WriteRegister {
                    number: instance,
                    value: u16::from_le_bytes([d[0], d[1]]),
                }
            }
            0x7A..=0x7E => {
                let var = Var::from_command(command).ok_or_else(unknown)?;
                if read {
                    Request::ReadVar {
                        var,
                        index: instance,
                    }
                } else if write {
                    let value = Value::decode(var, d).ok_or(CodecError::PayloadSize {
                        command,
                        actual: d.len(),
                        expected: "the variable's natural size",
                    })?;
                    Request::WriteVar {
                        index: instance,
                        value,
                    }
                } else {
                    return Err(unknown());
                }
            }
            0x7F if read => Request::ReadPVar { index: instance },
            0x7F if write => Request::WritePVar {
                index: instance,
                position: Position::decode(d).ok_or(CodecError::PayloadSize {
                    command,
                    actual: d.len(),
                    expected: "52 bytes",
                })?,
            },
            0x82..=0x86 if service == SET_SINGLE || service == SET_ALL => {
                if command == 0x85 {
                    size("up to 32 bytes", d.len() <= 32)?;
                    let end = d.iter().position(|&c| c == 0).unwrap_or(d.len());
                    return Ok(Request::DisplayMessage(d[..end].to_vec()));
                }
                size("4 bytes", d.len() == 4)?;
                let v = word(0);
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
                match (command, instance) {
                    (0x82, 1) => Request::ResetAlarm,
                    (0x82, 2) => Request::CancelError,
                    (0x83, 1) => Request::Hold(flag()?),
                    (0x83, 2) => Request::Servo(flag()?),
                    (0x83, 3) => Request::HLock(flag()?),
                    (0x84, _) => Request::SelectCycle(match v {
                        1 => Cycle::Step,
                        2 => Cycle::OneCycle,
                        3 => Cycle::Continuous,
                        _ => return Err(bad("1 step, 2 one cycle, 3 continuous")),
                    }),
                    (0x86, _) => Request::StartJob,
                    _ => return Err(unknown()),
                }
            }
            0x87 if service == SET_ALL => {
                size("36 bytes (name[32], line)", d.len() == 36)?;
                let end = d[..32].iter().position(|&c| c == 0).unwrap_or(32);
                Request::SelectJob {
                    instance,
                    name: d[..end].to_vec(),
                    line: word(8),
                }
            }
            0x8A if service == SET_ALL => {
                // The FS100 manual documents only the first 17 words: accept 68..=104 bytes.
                size(
                    "68 to 104 bytes, a multiple of 4",
                    (68..=104).contains(&d.len()) && d.len().is_multiple_of(4),
                )?;
                let speed = speed()?;
                Request::MoveCartesian(MoveCartesian {
                    kind: instance,
                    robot_group: word(0),
                    speed,
                    frame: word(4),
                    xyz: [5, 6, 7].map(|i| Micrometres(word(i) as i32)),
                    rxyz: [8, 9, 10].map(|i| TenThousandthDeg(word(i) as i32)),
                    figure: word(13),
                    extended_figure: word(14),
                    tool: word(15),
                    user_frame: word(16),
                })
            }
            0x8B if service == SET_ALL => {
                size("88 bytes", d.len() == 88)?;
                let speed = speed()?;
                Request::MovePulse(MovePulse {
                    kind: instance,
                    robot_group: word(0),
                    speed,
                    axes: std::array::from_fn(|k| word(4 + k) as i32),
                    tool: word(12),
                })
            }
            0x302..=0x306 => {
                let var = Var::from_plural(command).ok_or_else(unknown)?;
                size("at least the 4-byte count", d.len() >= 4)?;
                let count = word(0) as usize;
                check_plural(var, count).map_err(|_| CodecError::Field {
                    field: "plural count",
                    offset: 32,
                    value: count as u32,
                    expected: "within the 479-byte limit (and even for B)",
                })?;
                match service {
                    READ_PLURAL => {
                        size("4 bytes (the count)", d.len() == 4)?;
                        Request::ReadVars {
                            var,
                            first: instance,
                            count: count as u32,
                        }
                    }
                    WRITE_PLURAL => {
                        size(
                            "4 + count × element size",
                            d.len() == 4 + count * var.size(),
                        )?;
                        let values = d[4..]
                            .chunks_exact(var.size())
                            .map(|c| Value::decode(var, c))
                            .collect::<Option<Vec<_>>>()
                            .ok_or(CodecError::PayloadSize {
                                command,
                                actual: d.len(),
                                expected: "whole elements",
                            })?;
                        Request::WriteVars {
                            first: instance,
                            values,
                        }
                    }
                    _ => return Err(unknown()),
                }
            }
            c if UNTYPED.contains(&c) => Request::Other {
                command,
                instance,
                attribute,
                service,
                data: d.to_vec(),
            },
            _ => return Err(unknown()),
        })
    }
}

/// Plural limits (§4.1): counts fit the 479-byte data part; B counts are even.
fn check_plural(var: Var, count: usize) -> Result<(), CodecError> {
    let max = (crate::MAX_DATA - 4) / var.size();
    let max = if var == Var::B { max - max % 2 } else { max };
    if count == 0 || count > max || (var == Var::B && !count.is_multiple_of(2)) {
        return Err(CodecError::Encode {
            what: "plural request",
            reason: format!(
                "{count} {var:?} values; expected 1..={max}{}",
                if var == Var::B { ", even" } else { "" }
            ),
        });
    }
    Ok(())
}
