//! Reply payloads (§4.2, §4.3) and the status check every client does.

use crate::command::{Position, Value, Var};
use crate::header::ReplyHeader;
use crate::{added_status_meaning, CodecError};

/// Controller status (0x72), decoded bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Status {
    /// Data 1.
    pub data1: u32,
    /// Data 2.
    pub data2: u32,
}

impl Status {
    /// Decodes the 8-byte reply.
    pub fn decode(d: &[u8]) -> Option<Status> {
        if d.len() != 8 {
            return None;
        }
        Some(Status {
            data1: u32::from_le_bytes([d[0], d[1], d[2], d[3]]),
            data2: u32::from_le_bytes([d[4], d[5], d[6], d[7]]),
        })
    }
    /// Encodes it (emulator side).
    pub fn encode(&self) -> Vec<u8> {
        [self.data1.to_le_bytes(), self.data2.to_le_bytes()].concat()
    }
    fn bit(w: u32, b: u32) -> bool {
        w & (1 << b) != 0
    }
    /// Step mode.
    pub fn step(&self) -> bool {
        Self::bit(self.data1, 0)
    }
    /// One-cycle mode.
    pub fn one_cycle(&self) -> bool {
        Self::bit(self.data1, 1)
    }
    /// Continuous mode.
    pub fn continuous(&self) -> bool {
        Self::bit(self.data1, 2)
    }
    /// A job is running.
    pub fn running(&self) -> bool {
        Self::bit(self.data1, 3)
    }
    /// Teach mode.
    pub fn teach(&self) -> bool {
        Self::bit(self.data1, 5)
    }
    /// Play mode.
    pub fn play(&self) -> bool {
        Self::bit(self.data1, 6)
    }
    /// Command remote.
    pub fn remote(&self) -> bool {
        Self::bit(self.data1, 7)
    }
    /// Hold by pendant.
    pub fn hold_pendant(&self) -> bool {
        Self::bit(self.data2, 1)
    }
    /// Hold by external signal.
    pub fn hold_external(&self) -> bool {
        Self::bit(self.data2, 2)
    }
    /// Hold by command.
    pub fn hold_command(&self) -> bool {
        Self::bit(self.data2, 3)
    }
    /// Alarm.
    pub fn alarm(&self) -> bool {
        Self::bit(self.data2, 4)
    }
    /// Error.
    pub fn error(&self) -> bool {
        Self::bit(self.data2, 5)
    }
    /// Servo on.
    pub fn servo_on(&self) -> bool {
        Self::bit(self.data2, 6)
    }
}

/// An alarm record (0x70 / 0x71, 60 bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Alarm {
    /// Alarm code (0 = no alarm).
    pub code: u32,
    /// Sub-code data.
    pub data: u32,
    /// Data type.
    pub data_type: u32,
    /// Time, `YYYY/MM/DD HH:MM`.
    pub time: String,
    /// Name (pendant character set; bytes ≥ 0x80 replaced).
    pub name: String,
}

fn text(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).into_owned()
}

impl Alarm {
    /// Decodes 60 bytes.
    pub fn decode(d: &[u8]) -> Option<Alarm> {
        if d.len() != 60 {
            return None;
        }
        let w = |i: usize| u32::from_le_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]]);
        Some(Alarm {
            code: w(0),
            data: w(1),
            data_type: w(2),
            time: text(&d[12..28]),
            name: text(&d[28..60]),
        })
    }
}

/// A reply whose status is not 0.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("controller refused: status {status:#04x} ({status_text}), added status {added:#06x} ({added_text})")]
pub struct Refused {
    /// Status byte.
    pub status: u8,
    /// Its meaning.
    pub status_text: &'static str,
    /// First added-status word (0 if none).
    pub added: u16,
    /// Its meaning.
    pub added_text: &'static str,
}

/// Checks a reply: `Err(Refused)` for any non-zero status, whether or not an added word is present.
pub fn check(h: &ReplyHeader) -> Result<(), Refused> {
    if h.status == 0 {
        return Ok(());
    }
    let added = h.added[0].unwrap_or(0);
    Err(Refused {
        status: h.status,
        status_text: crate::error::status_meaning(h.status),
        added,
        added_text: if h.added[0].is_some() {
            added_status_meaning(added)
        } else {
            "none"
        },
    })
}

/// Decodes a single-variable read reply.
pub fn variable(var: Var, d: &[u8]) -> Result<Value, CodecError> {
    Value::decode(var, d).ok_or(CodecError::PayloadSize {
        command: 0,
        actual: d.len(),
        expected: "the variable's natural size",
    })
}

/// Decodes a position read reply (0x75 / 0x7F).
pub fn position(d: &[u8]) -> Result<Position, CodecError> {
    Position::decode(d).ok_or(CodecError::PayloadSize {
        command: 0x75,
        actual: d.len(),
        expected: "52 bytes",
    })
}
