//! Typed robot-control requests (division 1, §4.1) and their mapping to
//! (command, instance, attribute, service, data).

use crate::hses::error::CodecError;
use crate::hses::header::{Division, RequestHeader};
use crate::hses::units::{Micrometres, Speed, TenThousandthDeg};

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

mod decode;
mod moves;
mod records;
mod vars;

use decode::Wire;
pub use moves::{MoveCartesian, MovePulse};
pub use records::{Position, Record};
use vars::{check_plural, padded, until_nul};
pub use vars::{AxisRecord, Value, Var};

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
