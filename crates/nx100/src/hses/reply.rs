//! Reply payloads (§4.2, §4.3) and the status check every client does.

use crate::hses::codes::added_status_meaning;
use crate::hses::command::{Position, Value, Var};
use crate::hses::error::CodecError;
use crate::hses::header::ReplyHeader;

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
        status_text: crate::hses::error::status_meaning(h.status),
        added,
        added_text: if h.added[0].is_some() {
            added_status_meaning(added)
        } else {
            "none"
        },
    })
}

/// Decodes a single-variable read reply (exactly the natural size).
pub fn variable(var: Var, d: &[u8]) -> Result<Value, CodecError> {
    Value::decode_exact(var, d).ok_or(CodecError::PayloadSize {
        command: var.command(),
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

fn words(d: &[u8]) -> impl Iterator<Item = u32> + '_ {
    d.chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

fn size_err(command: u16, d: &[u8], expected: &'static str) -> CodecError {
    CodecError::PayloadSize {
        command,
        actual: d.len(),
        expected,
    }
}

/// The executing job of a task (0x73, 44 bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExecutingJob {
    /// Job name (empty if none).
    pub name: String,
    /// Line number.
    pub line: u32,
    /// Step number.
    pub step: u32,
    /// Speed override, 0.01 %.
    pub speed_override: u32,
}

impl ExecutingJob {
    /// Decodes 44 bytes.
    pub fn decode(d: &[u8]) -> Result<ExecutingJob, CodecError> {
        if d.len() != 44 {
            return Err(size_err(0x73, d, "44 bytes"));
        }
        let w: Vec<u32> = words(&d[32..]).collect();
        Ok(ExecutingJob {
            name: text(&d[..32]),
            line: w[0],
            step: w[1],
            speed_override: w[2],
        })
    }
    /// Encodes it (emulator side); the name is cut to 32 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = field(self.name.as_bytes(), 32);
        for w in [self.line, self.step, self.speed_override] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out
    }
}

/// A NUL-padded fixed-width field (cut to `n`).
pub(crate) fn field(s: &[u8], n: usize) -> Vec<u8> {
    let mut f = vec![0u8; n];
    let k = s.len().min(n);
    f[..k].copy_from_slice(&s[..k]);
    f
}

/// Axis names of a control group (0x74, 8 × 4-byte ASCII); absent axes are `None`.
pub fn axis_names(d: &[u8]) -> Result<[Option<String>; 8], CodecError> {
    if d.len() != 32 {
        return Err(size_err(0x74, d, "32 bytes"));
    }
    Ok(std::array::from_fn(|i| {
        let t = text(&d[4 * i..4 * i + 4]);
        (!t.is_empty()).then_some(t)
    }))
}

/// Eight signed axis words (0x76 position error, 0x77 torque, 0x411 encoder temperature).
pub fn axis_words(command: u16, d: &[u8]) -> Result<[i32; 8], CodecError> {
    if d.len() != 32 {
        return Err(size_err(command, d, "32 bytes"));
    }
    let w: Vec<u32> = words(d).collect();
    Ok(std::array::from_fn(|i| w[i] as i32))
}

/// Management time (0x88, 28 bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ManagementTime {
    /// Start, `YYYY/MM/DD HH:MM`.
    pub start: String,
    /// Elapsed, `HHHHHH:MM'SS`.
    pub elapsed: String,
}

impl ManagementTime {
    /// Decodes 28 bytes.
    pub fn decode(d: &[u8]) -> Result<ManagementTime, CodecError> {
        if d.len() != 28 {
            return Err(size_err(0x88, d, "28 bytes"));
        }
        Ok(ManagementTime {
            start: text(&d[..16]),
            elapsed: text(&d[16..]),
        })
    }
    /// Encodes it.
    pub fn encode(&self) -> Vec<u8> {
        [
            field(self.start.as_bytes(), 16),
            field(self.elapsed.as_bytes(), 12),
        ]
        .concat()
    }
}

/// System information (0x89, 48 bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SystemInfo {
    /// Software version, e.g. `YAS4.70.00A-00`.
    pub version: String,
    /// Model or application, e.g. `GP8-A00`.
    pub model: String,
    /// Parameter version.
    pub parameter_version: String,
}

impl SystemInfo {
    /// Decodes 48 bytes.
    pub fn decode(d: &[u8]) -> Result<SystemInfo, CodecError> {
        if d.len() != 48 {
            return Err(size_err(0x89, d, "48 bytes"));
        }
        Ok(SystemInfo {
            version: text(&d[..24]),
            model: text(&d[24..40]),
            parameter_version: text(&d[40..]),
        })
    }
    /// Encodes it.
    pub fn encode(&self) -> Vec<u8> {
        [
            field(self.version.as_bytes(), 24),
            field(self.model.as_bytes(), 16),
            field(self.parameter_version.as_bytes(), 8),
        ]
        .concat()
    }
}

impl Alarm {
    /// Encodes the 60-byte record (emulator side).
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(60);
        for w in [self.code, self.data, self.data_type] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out.extend(field(self.time.as_bytes(), 16));
        out.extend(field(self.name.as_bytes(), 32));
        out
    }
}

/// An alarm with sub-code strings (0x30A / 0x30B, 268 bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AlarmDetailed {
    /// The 60-byte part.
    pub alarm: Alarm,
    /// Sub-code additional information, e.g. `[SV#1]`.
    pub sub_info: String,
    /// Sub-code data string.
    pub sub_string: String,
    /// Reverse-display flags, one `0`/`1` per character.
    pub reverse: String,
}

impl AlarmDetailed {
    /// Decodes 268 bytes.
    pub fn decode(d: &[u8]) -> Result<AlarmDetailed, CodecError> {
        if d.len() != 268 {
            return Err(size_err(0x30A, d, "268 bytes"));
        }
        Ok(AlarmDetailed {
            alarm: Alarm::decode(&d[..60]).ok_or_else(|| size_err(0x30A, d, "268 bytes"))?,
            sub_info: text(&d[60..76]),
            sub_string: text(&d[76..172]),
            reverse: text(&d[172..]),
        })
    }
    /// Encodes it.
    pub fn encode(&self) -> Vec<u8> {
        [
            self.alarm.encode(),
            field(self.sub_info.as_bytes(), 16),
            field(self.sub_string.as_bytes(), 96),
            field(self.reverse.as_bytes(), 96),
        ]
        .concat()
    }
}

/// Decodes a plural read reply: u32 count, then `count` values of `var`. The count must be the
/// one asked for and every value must have the natural size.
pub fn plural(var: Var, count: u32, d: &[u8]) -> Result<Vec<Value>, CodecError> {
    let bad = || size_err(var.plural(), d, "4-byte count + count × element size");
    if d.len() < 4 {
        return Err(bad());
    }
    let n = u32::from_le_bytes([d[0], d[1], d[2], d[3]]);
    if n != count || d.len() != 4 + n as usize * var.size() {
        return Err(bad());
    }
    d[4..]
        .chunks_exact(var.size())
        .map(|c| Value::decode_exact(var, c))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(bad)
}

/// Encodes a plural read reply (emulator side).
pub fn encode_plural(values: &[Value]) -> Result<Vec<u8>, CodecError> {
    let mut out = (values.len() as u32).to_le_bytes().to_vec();
    for v in values {
        v.encode(&mut out)?;
    }
    Ok(out)
}

/// The executing (or selected) job.
#[derive(Debug, Clone, PartialEq)]
pub struct JobPosition {
    /// Job name (empty if none).
    pub name: String,
    /// Line number.
    pub line: u32,
    /// Step number.
    pub step: u32,
    /// Speed override (%), when the protocol carries it.
    pub speed_override_pct: Option<f64>,
}

/// The reasons the status words forbid a move (§10 of either spec: play, remote, servo on, no
/// hold, no alarm); empty when a move may be sent.
pub fn not_ready_reasons(s: &Status) -> Vec<&'static str> {
    let mut why = Vec::new();
    if !s.play() {
        why.push("not in play mode");
    }
    if !s.remote() {
        why.push("command remote off");
    }
    if !s.servo_on() {
        why.push("servo off");
    }
    if s.hold_pendant() || s.hold_external() || s.hold_command() {
        why.push("hold");
    }
    if s.alarm() || s.error() {
        why.push("alarm or error");
    }
    why
}
