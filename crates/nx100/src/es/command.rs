//! The commands of §6, typed: names, data lines and their parsing, with the field counts and
//! ranges a controller checks (errors carry interpreter messages 1011/1012/1013, §9 rule 4).

use super::{clip, EsError};

/// Variable types of SAVEV / LOADV (§7.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// Byte.
    B = 0,
    /// Integer.
    I = 1,
    /// Double integer.
    D = 2,
    /// Real.
    R = 3,
    /// Robot position.
    P = 4,
    /// Base position.
    Bp = 5,
    /// Station position.
    Ex = 6,
    /// String.
    S = 7,
}

impl VarType {
    fn from_code(c: u32) -> Option<VarType> {
        [
            VarType::B,
            VarType::I,
            VarType::D,
            VarType::R,
            VarType::P,
            VarType::Bp,
            VarType::Ex,
            VarType::S,
        ]
        .into_iter()
        .find(|v| *v as u32 == c)
    }
}

/// CYCLE modes (§6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CycleMode {
    /// 1: step.
    Step = 1,
    /// 2: one cycle.
    OneCycle = 2,
    /// 3: continuous.
    Continuous = 3,
}

/// A cartesian target of MOVJ, MOVL and IMOV (§6.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveTarget {
    /// Coordinate code (§7.4): 0 base, 1 robot, 2.. user frames.
    pub coord: u16,
    /// X Y Z (mm).
    pub xyz_mm: [f64; 3],
    /// Rx Ry Rz (degrees).
    pub rxyz_deg: [f64; 3],
    /// Type (figure) bits, §7.2.
    pub figure: u8,
    /// Tool number (0–63).
    pub tool: u8,
    /// Axes 7–12 (pulses; traveling axes in mm).
    pub ext: [i32; 6],
}

/// One command of §6.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Alarm list.
    Ralarm,
    /// Joint position (pulses).
    Rposj,
    /// Cartesian position in `coord`, with the external axes when `ext`.
    Rposc {
        /// Coordinate code.
        coord: u16,
        /// Include axes 7–12.
        ext: bool,
    },
    /// Status words.
    Rstats,
    /// Executing job, line, step.
    Rjseq,
    /// Control groups and task.
    Rgroup,
    /// Jobs under a parent (`*`: all).
    Rjdir(String),
    /// Read a variable.
    Savev {
        /// Its type.
        var: VarType,
        /// Its number.
        index: u16,
    },
    /// Read `count` I/O signals (a multiple of 8) from logical number `start`.
    Ioread {
        /// Logical number of the first signal (e.g. 10010).
        start: u32,
        /// Signals.
        count: u32,
    },
    /// Wait for the job to stop, at most this long (s; −1 = forever).
    Jwait(f64),
    /// HOLD on/off.
    Hold(bool),
    /// Reset alarms.
    Reset,
    /// Cancel an error.
    Cancel,
    /// Teach (`false`) or play (`true`) mode.
    Mode {
        /// Play mode.
        play: bool,
    },
    /// Cycle mode.
    Cycle(CycleMode),
    /// Interlock the pendant.
    Hlock(bool),
    /// Servo on/off.
    Svon(bool),
    /// A pendant message (≤ 30 bytes).
    Mdsp(String),
    /// Start the named job from its first line, or continue.
    Start(Option<String>),
    /// Delete a job (`*`: all).
    Delete(String),
    /// Set the master job.
    Setmj(String),
    /// Set the execution job and line.
    Jseq {
        /// Job name.
        job: String,
        /// Line (0–9999).
        line: u16,
    },
    /// Write a variable: type, number and the value fields as the protocol writes them.
    Loadv {
        /// Its type.
        var: VarType,
        /// Its number.
        index: u16,
        /// The value fields (one for scalars; the position form for P, BP, EX).
        value: Vec<String>,
    },
    /// Joint move to a cartesian target at `speed_pct` (0.01–100).
    Movj {
        /// Speed (% of maximum).
        speed_pct: f64,
        /// Target.
        target: MoveTarget,
    },
    /// Linear move at `speed` (mm/s, or °/s when `orientation`).
    Movl {
        /// VR (orientation speed) instead of V.
        orientation: bool,
        /// Speed.
        speed: f64,
        /// Target.
        target: MoveTarget,
    },
    /// Incremental linear move by the target's X..Rz.
    Imov {
        /// VR instead of V.
        orientation: bool,
        /// Speed.
        speed: f64,
        /// Increment.
        target: MoveTarget,
    },
    /// Joint move to pulses.
    Pmovj {
        /// Speed (%).
        speed_pct: f64,
        /// S L U R B T (pulses).
        pulses: [i32; 6],
        /// Tool.
        tool: u8,
        /// Axes 7–12.
        ext: [i32; 6],
    },
    /// Write network inputs: `count` signals from `start`, one byte per 8 signals.
    Iowrite {
        /// Logical number of the first signal.
        start: u32,
        /// Signals.
        count: u32,
        /// The byte values.
        bytes: Vec<u8>,
    },
}

const NAMES: [&str; 28] = [
    "RALARM", "RPOSJ", "RPOSC", "RSTATS", "RJSEQ", "RGROUP", "RJDIR", "SAVEV", "IOREAD", "JWAIT",
    "HOLD", "RESET", "CANCEL", "MODE", "CYCLE", "HLOCK", "SVON", "MDSP", "START", "DELETE",
    "SETMJ", "JSEQ", "LOADV", "MOVJ", "MOVL", "IMOV", "PMOVJ", "IOWRITE",
];

fn bit(b: bool) -> &'static str {
    if b {
        "1"
    } else {
        "0"
    }
}

fn target_fields(t: &MoveTarget, d: &mut DataLine) {
    d.int(i64::from(t.coord));
    for &v in &t.xyz_mm {
        d.fixed(v, 3);
    }
    for &v in &t.rxyz_deg {
        d.fixed(v, 4);
    }
    d.int(i64::from(t.figure));
    d.int(i64::from(t.tool));
    for &v in &t.ext {
        d.int(i64::from(v));
    }
}

/// A data line being written: fields with commas between them, and where each starts when the
/// fields are wanted one by one.
struct DataLine {
    s: String,
    /// Fields written.
    n: usize,
    starts: Option<Vec<usize>>,
}

impl DataLine {
    fn sep(&mut self) {
        if self.n > 0 {
            self.s.push(',');
        }
        self.n += 1;
        if let Some(st) = &mut self.starts {
            st.push(self.s.len());
        }
    }
    fn text(&mut self, t: &str) {
        self.sep();
        self.s.push_str(t);
    }
    fn display(&mut self, v: impl std::fmt::Display) {
        use std::fmt::Write;
        self.sep();
        let _ = write!(self.s, "{v}");
    }
    fn int(&mut self, v: i64) {
        self.sep();
        if v < 0 {
            self.s.push('-');
        }
        push_u64(&mut self.s, v.unsigned_abs());
    }
    fn fixed(&mut self, v: f64, decimals: usize) {
        self.sep();
        push_fixed(&mut self.s, v, decimals);
    }
}

/// Appends `v` with `decimals` (≤ 4) digits after the point, the same text as
/// `format!("{v:.decimals$}")`, without the formatting machinery on the common path: the value
/// scaled to an integer, unless it lies so close to a rounding tie that the scaling's own
/// rounding could decide it (then `format!` does).
pub(super) fn push_fixed(out: &mut String, v: f64, decimals: usize) {
    const SCALE: [f64; 5] = [1.0, 10.0, 100.0, 1000.0, 10000.0];
    let m = (v * SCALE[decimals.min(4)]).abs();
    // Below 10^12 the product's error (half an ulp) is under 1e-4 of a unit of the last digit.
    if decimals <= 4 && v.is_finite() && m < 1.0e12 && ((m - m.trunc()) - 0.5).abs() > 1e-3 {
        // Digits from the right, the point after `decimals` of them; only divisions by the
        // constant 10 (a multiply), since a division by a variable power of ten costs more
        // than the rest of the field.
        let mut n = m.round() as u64;
        let mut buf = [0u8; 24];
        let mut i = buf.len();
        let mut written = 0;
        while n > 0 || written <= decimals {
            if written == decimals && decimals > 0 {
                i -= 1;
                buf[i] = b'.';
            }
            i -= 1;
            buf[i] = b'0' + (n % 10) as u8;
            n /= 10;
            written += 1;
        }
        if v.is_sign_negative() {
            i -= 1;
            buf[i] = b'-';
        }
        out.extend(buf[i..].iter().map(|&b| char::from(b)));
    } else {
        use std::fmt::Write;
        let _ = write!(out, "{v:.decimals$}");
    }
}

fn push_u64(out: &mut String, n: u64) {
    let mut buf = [0u8; 20];
    out.push_str(decimal_digits(n, &mut buf));
}

/// `n` in decimal, written at the end of `buf`.
fn decimal_digits(mut n: u64, buf: &mut [u8]) -> &str {
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    // Only ASCII digits were written.
    std::str::from_utf8(&buf[i..]).unwrap_or("0")
}

impl Command {
    /// The command's name on the wire.
    pub fn name(&self) -> &'static str {
        let i = match self {
            Command::Ralarm => 0,
            Command::Rposj => 1,
            Command::Rposc { .. } => 2,
            Command::Rstats => 3,
            Command::Rjseq => 4,
            Command::Rgroup => 5,
            Command::Rjdir(_) => 6,
            Command::Savev { .. } => 7,
            Command::Ioread { .. } => 8,
            Command::Jwait(_) => 9,
            Command::Hold(_) => 10,
            Command::Reset => 11,
            Command::Cancel => 12,
            Command::Mode { .. } => 13,
            Command::Cycle(_) => 14,
            Command::Hlock(_) => 15,
            Command::Svon(_) => 16,
            Command::Mdsp(_) => 17,
            Command::Start(_) => 18,
            Command::Delete(_) => 19,
            Command::Setmj(_) => 20,
            Command::Jseq { .. } => 21,
            Command::Loadv { .. } => 22,
            Command::Movj { .. } => 23,
            Command::Movl { .. } => 24,
            Command::Imov { .. } => 25,
            Command::Pmovj { .. } => 26,
            Command::Iowrite { .. } => 27,
        };
        NAMES[i]
    }

    /// Whether a client may send it again after a timeout or a lost connection (§10 rule 4):
    /// reads only — never START, moves, LOADV, IOWRITE, DELETE or any control command.
    pub fn is_read(&self) -> bool {
        matches!(
            self,
            Command::Ralarm
                | Command::Rposj
                | Command::Rposc { .. }
                | Command::Rstats
                | Command::Rjseq
                | Command::Rgroup
                | Command::Rjdir(_)
                | Command::Savev { .. }
                | Command::Ioread { .. }
        )
    }

    /// The data fields (empty when the command has no data line).
    pub fn fields(&self) -> Vec<String> {
        let mut d = DataLine {
            s: String::new(),
            n: 0,
            starts: Some(Vec::new()),
        };
        self.write_data(&mut d);
        let starts = d.starts.unwrap_or_default();
        let ends = starts
            .iter()
            .skip(1)
            .map(|&e| e - 1)
            .chain(std::iter::once(d.s.len()));
        starts
            .iter()
            .zip(ends)
            .map(|(&a, b)| d.s[a..b].to_string())
            .collect()
    }

    /// The data fields written into `d`, in wire order.
    fn write_data(&self, d: &mut DataLine) {
        match self {
            Command::Ralarm
            | Command::Rposj
            | Command::Rstats
            | Command::Rjseq
            | Command::Rgroup
            | Command::Reset
            | Command::Cancel
            | Command::Start(None) => {}
            Command::Rposc { coord, ext } => {
                d.display(coord);
                d.text(bit(*ext));
            }
            Command::Rjdir(s)
            | Command::Mdsp(s)
            | Command::Start(Some(s))
            | Command::Delete(s)
            | Command::Setmj(s) => d.text(s),
            Command::Savev { var, index } => {
                d.display(*var as u32);
                d.display(index);
            }
            Command::Ioread { start, count } => {
                d.display(start);
                d.display(count);
            }
            Command::Jwait(s) => d.fixed(*s, 1),
            Command::Hold(b) | Command::Hlock(b) | Command::Svon(b) => d.text(bit(*b)),
            Command::Mode { play } => d.text(if *play { "2" } else { "1" }),
            Command::Cycle(c) => d.display(*c as u32),
            Command::Jseq { job, line } => {
                d.text(job);
                d.display(line);
            }
            Command::Loadv { var, index, value } => {
                d.display(*var as u32);
                d.display(index);
                for v in value {
                    d.text(v);
                }
            }
            Command::Movj { speed_pct, target } => {
                d.fixed(*speed_pct, 2);
                target_fields(target, d);
            }
            Command::Movl {
                orientation,
                speed,
                target,
            }
            | Command::Imov {
                orientation,
                speed,
                target,
            } => {
                d.text(bit(*orientation));
                d.fixed(*speed, 1);
                target_fields(target, d);
            }
            Command::Pmovj {
                speed_pct,
                pulses,
                tool,
                ext,
            } => {
                d.fixed(*speed_pct, 2);
                for &p in pulses {
                    d.int(i64::from(p));
                }
                d.int(i64::from(*tool));
                for &p in ext {
                    d.int(i64::from(p));
                }
            }
            Command::Iowrite {
                start,
                count,
                bytes,
            } => {
                d.display(start);
                d.display(count);
                for b in bytes {
                    d.display(b);
                }
            }
        }
    }

    /// The header and data line as a client sends them (§4): the header with CR LF, the data
    /// with one CR, counted in the size.
    pub fn encode(&self) -> String {
        // One buffer: the header's prefix, then the data; the size (known only once the data is
        // written) goes in between.
        let name = self.name();
        let mut d = DataLine {
            s: String::with_capacity(160),
            n: 0,
            starts: None,
        };
        d.s.push_str("HOSTCTRL_REQUEST ");
        d.s.push_str(name);
        d.s.push(' ');
        let head = d.s.len();
        self.write_data(&mut d);
        let mut out = d.s;
        if d.n == 0 {
            out.push_str("0\r\n");
        } else {
            // The size counts the data line's CR (§4).
            let mut digits = [0u8; 24];
            let size = decimal_digits((out.len() - head) as u64 + 1, &mut digits);
            out.insert_str(head, size);
            out.insert_str(head + size.len(), "\r\n");
            out.push('\r');
        }
        out
    }

    /// The command `name` with the data line `data` (without its terminator; empty when the
    /// header's size was 0), as a controller parses it.
    pub fn parse(name: &str, data: &str) -> Result<Command, EsError> {
        // Exact first: the header parser has already upper-cased the name.
        let found = NAMES.iter().find(|n| **n == name);
        let Some(&command) = found.or_else(|| NAMES.iter().find(|n| n.eq_ignore_ascii_case(name)))
        else {
            return Err(EsError::UnknownCommand { name: clip(name) });
        };
        let mut stack = [""; 32];
        let heap: Vec<&str>;
        let f = match split_fields(data, &mut stack) {
            Some(f) => f,
            None => {
                heap = data.split(',').map(str::trim_ascii).collect();
                &heap
            }
        };
        let p = Fields { command, f };
        Ok(match command {
            "RALARM" => p.none(Command::Ralarm)?,
            "RPOSJ" => p.none(Command::Rposj)?,
            "RSTATS" => p.none(Command::Rstats)?,
            "RJSEQ" => p.none(Command::Rjseq)?,
            "RGROUP" => p.none(Command::Rgroup)?,
            "RESET" => p.none(Command::Reset)?,
            "CANCEL" => p.none(Command::Cancel)?,
            "RPOSC" => {
                p.count(2, 2, "2 (coord, ext)")?;
                Command::Rposc {
                    coord: p.int(1, 0, 65)? as u16,
                    ext: p.flag(2)?,
                }
            }
            "RJDIR" => Command::Rjdir(p.name(1, 32)?),
            "SAVEV" => {
                p.count(2, 2, "2 (type, index)")?;
                Command::Savev {
                    var: p.var(1)?,
                    index: p.int(2, 0, 9999)? as u16,
                }
            }
            "IOREAD" => {
                p.count(2, 2, "2 (start, count)")?;
                Command::Ioread {
                    start: p.int(1, 1, 99_999)? as u32,
                    count: p.int(2, 1, 2048)? as u32,
                }
            }
            "JWAIT" => p.jwait()?,
            "HOLD" => Command::Hold(p.one_flag()?),
            "HLOCK" => Command::Hlock(p.one_flag()?),
            "SVON" => Command::Svon(p.one_flag()?),
            "MODE" => {
                p.count(1, 1, "1 (1 teach, 2 play)")?;
                Command::Mode {
                    play: p.int(1, 1, 2)? == 2,
                }
            }
            "CYCLE" => {
                p.count(1, 1, "1 (1 step, 2 one cycle, 3 continuous)")?;
                Command::Cycle(match p.int(1, 1, 3)? {
                    1 => CycleMode::Step,
                    2 => CycleMode::OneCycle,
                    _ => CycleMode::Continuous,
                })
            }
            "MDSP" => {
                // The message is the whole data line (it may hold commas).
                if data.len() > 30 {
                    return Err(EsError::TooLong {
                        command,
                        field: 1,
                        len: data.len(),
                        max: 30,
                    });
                }
                Command::Mdsp(data.to_string())
            }
            "START" => Command::Start(if f.is_empty() {
                None
            } else {
                Some(p.name(1, 32)?)
            }),
            "DELETE" => Command::Delete(p.name(1, 32)?),
            "SETMJ" => Command::Setmj(p.name(1, 32)?),
            "JSEQ" => {
                p.count(2, 2, "2 (job, line)")?;
                Command::Jseq {
                    job: p.text(1, 32)?,
                    line: p.int(2, 0, 9999)? as u16,
                }
            }
            "LOADV" => {
                p.count(3, 16, "3 or more (type, index, value…)")?;
                Command::Loadv {
                    var: p.var(1)?,
                    index: p.int(2, 0, 9999)? as u16,
                    value: f[2..].iter().map(|s| s.to_string()).collect(),
                }
            }
            "MOVJ" | "MOVL" | "IMOV" | "PMOVJ" => p.motion()?,
            "IOWRITE" => p.io_write()?,
            _ => return Err(EsError::UnknownCommand { name: clip(name) }),
        })
    }
}

/// The comma-separated fields of `data`, trimmed, in `stack` (no heap: a MOVL has 17); `None`
/// when there are more than fit (only a long IOWRITE, up to 258).
fn split_fields<'a>(data: &'a str, stack: &'a mut [&'a str; 32]) -> Option<&'a [&'a str]> {
    if data.trim_ascii().is_empty() {
        return Some(&[]);
    }
    let mut n = 0;
    for field in data.split(',') {
        *stack.get_mut(n)? = field.trim_ascii();
        n += 1;
    }
    Some(&stack[..n])
}

/// `s` as a number, the same `f64` as `str::parse` gives. The controller's plain decimals
/// (`-353.769`: at most 15 digits) take the exact fast path — the digits as an integer and one
/// division by a power of ten, both exact in `f64`, so the one rounding is the correct one
/// (Clinger 1990); anything else (exponents, long mantissas, `inf`) goes to `str::parse`.
pub(super) fn parse_real(s: &str) -> Option<f64> {
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    let b = s.as_bytes();
    let (negative, digits) = match b.first() {
        Some(b'-') => (true, &b[1..]),
        Some(b'+') => (false, &b[1..]),
        _ => (false, b),
    };
    let mut mantissa: u64 = 0;
    let mut count = 0usize;
    let mut point: Option<usize> = None;
    let mut plain = !digits.is_empty() && digits.len() <= 16;
    if plain {
        for (i, &c) in digits.iter().enumerate() {
            match c {
                b'0'..=b'9' => {
                    mantissa = mantissa * 10 + u64::from(c - b'0');
                    count += 1;
                }
                b'.' if point.is_none() => point = Some(i),
                _ => {
                    plain = false;
                    break;
                }
            }
        }
    }
    if plain && count > 0 && count <= 15 {
        let decimals = point.map_or(0, |i| digits.len() - i - 1);
        let v = mantissa as f64 / POW10[decimals];
        return Some(if negative { -v } else { v });
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The data fields of one command, with its checks.
struct Fields<'a> {
    command: &'static str,
    f: &'a [&'a str],
}

impl Fields<'_> {
    fn get(&self, k: usize) -> &str {
        self.f.get(k - 1).copied().unwrap_or("")
    }
    fn range(&self, k: usize, expected: &'static str) -> EsError {
        EsError::Range {
            command: self.command,
            field: k,
            value: clip(self.get(k)),
            expected,
        }
    }
    fn count(&self, min: usize, max: usize, expected: &'static str) -> Result<(), EsError> {
        if (min..=max).contains(&self.f.len()) {
            Ok(())
        } else {
            Err(EsError::FieldCount {
                command: self.command,
                got: self.f.len(),
                expected,
            })
        }
    }
    fn none(&self, c: Command) -> Result<Command, EsError> {
        self.count(0, 0, "no data")?;
        Ok(c)
    }
    fn int(&self, k: usize, lo: i64, hi: i64) -> Result<i64, EsError> {
        self.get(k)
            .parse::<i64>()
            .ok()
            .filter(|v| (lo..=hi).contains(v))
            .ok_or_else(|| self.range(k, "an integer in range"))
    }
    fn real(&self, k: usize) -> Result<f64, EsError> {
        parse_real(self.get(k))
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.range(k, "a number"))
    }
    fn flag(&self, k: usize) -> Result<bool, EsError> {
        match self.get(k) {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(self.range(k, "0 or 1")),
        }
    }
    fn one_flag(&self) -> Result<bool, EsError> {
        self.count(1, 1, "1 (1 on, 0 off)")?;
        self.flag(1)
    }
    fn var(&self, k: usize) -> Result<VarType, EsError> {
        self.int(k, 0, 7)
            .ok()
            .and_then(|c| VarType::from_code(c as u32))
            .ok_or_else(|| self.range(k, "a variable type 0-7"))
    }
    fn text(&self, k: usize, max: usize) -> Result<String, EsError> {
        let s = self.get(k);
        if s.len() > max {
            return Err(EsError::TooLong {
                command: self.command,
                field: k,
                len: s.len(),
                max,
            });
        }
        if s.is_empty() {
            return Err(self.range(k, "a name"));
        }
        Ok(s.to_string())
    }
    fn name(&self, k: usize, max: usize) -> Result<String, EsError> {
        self.count(k, k, "1 (a name)")?;
        self.text(k, max)
    }
    fn speed_pct(&self, k: usize) -> Result<f64, EsError> {
        let v = self.real(k)?;
        if (0.01..=100.0).contains(&v) {
            Ok(v)
        } else {
            Err(self.range(k, "0.01-100.00 %"))
        }
    }
    fn ext(&self, k: usize) -> Result<[i32; 6], EsError> {
        let mut e = [0i32; 6];
        for (i, v) in e.iter_mut().enumerate() {
            if k + i <= self.f.len() {
                *v = self.int(k + i, i64::from(i32::MIN), i64::from(i32::MAX))? as i32;
            }
        }
        Ok(e)
    }
    fn target(&self, k: usize) -> Result<MoveTarget, EsError> {
        let mut xyz = [0.0; 3];
        let mut rxyz = [0.0; 3];
        for i in 0..3 {
            xyz[i] = self.real(k + 1 + i)?;
            rxyz[i] = self.real(k + 4 + i)?;
        }
        Ok(MoveTarget {
            coord: self.int(k, 0, 65)? as u16,
            xyz_mm: xyz,
            rxyz_deg: rxyz,
            figure: self.int(k + 7, 0, 63)? as u8,
            tool: self.int(k + 8, 0, 63)? as u8,
            ext: self.ext(k + 9)?,
        })
    }
}

impl Fields<'_> {
    /// JWAIT: seconds, −1 (for ever) or 0…32767.
    fn jwait(&self) -> Result<Command, EsError> {
        self.count(1, 1, "1 (seconds)")?;
        let s = self.real(1)?;
        if !(s == -1.0 || (0.0..=32767.0).contains(&s)) {
            return Err(self.range(1, "-1 or 0..32767 seconds"));
        }
        Ok(Command::Jwait(s))
    }

    /// MOVJ, MOVL, IMOV and PMOVJ (§6.5).
    fn motion(&self) -> Result<Command, EsError> {
        let p = self;
        let command = self.command;
        Ok(match command {
            "MOVJ" => {
                p.count(
                    10,
                    16,
                    "16 (speed, coord, X Y Z Rx Ry Rz, type, tool, axes 7-12)",
                )?;
                Command::Movj {
                    speed_pct: p.speed_pct(1)?,
                    target: p.target(2)?,
                }
            }
            "MOVL" | "IMOV" => {
                p.count(
                    11,
                    17,
                    "17 (speed selection, speed, coord, X Y Z Rx Ry Rz, type, tool, axes 7-12)",
                )?;
                let orientation = p.flag(1)?;
                let speed = p.real(2)?;
                if !(speed > 0.0 && speed <= 10_000.0) {
                    return Err(p.range(2, "a speed > 0"));
                }
                let target = p.target(3)?;
                if command == "MOVL" {
                    Command::Movl {
                        orientation,
                        speed,
                        target,
                    }
                } else {
                    Command::Imov {
                        orientation,
                        speed,
                        target,
                    }
                }
            }
            "PMOVJ" => {
                p.count(8, 14, "14 (speed, S L U R B T, tool, axes 7-12)")?;
                let mut pulses = [0i32; 6];
                for (k, v) in pulses.iter_mut().enumerate() {
                    *v = p.int(2 + k, i64::from(i32::MIN), i64::from(i32::MAX))? as i32;
                }
                Command::Pmovj {
                    speed_pct: p.speed_pct(1)?,
                    pulses,
                    tool: p.int(8, 0, 63)? as u8,
                    ext: p.ext(9)?,
                }
            }
            _ => {
                return Err(EsError::UnknownCommand {
                    name: clip(command),
                })
            }
        })
    }

    /// IOWRITE (§6.6): start, count, one byte per 8 signals.
    fn io_write(&self) -> Result<Command, EsError> {
        let p = self;
        Ok(match self.command {
            "IOWRITE" => {
                p.count(3, 258, "start, count, then one byte per 8 signals")?;
                let start = p.int(1, 1, 99_999)? as u32;
                let count = p.int(2, 1, 2048)? as u32;
                let want = if count.is_multiple_of(8) {
                    count / 8
                } else {
                    count
                } as usize;
                p.count(
                    2 + want,
                    2 + want,
                    "one byte per 8 signals after start and count",
                )?;
                let bytes = (0..want)
                    .map(|k| p.int(3 + k, 0, 255).map(|b| b as u8))
                    .collect::<Result<Vec<_>, _>>()?;
                Command::Iowrite {
                    start,
                    count,
                    bytes,
                }
            }
            _ => {
                return Err(EsError::UnknownCommand {
                    name: clip(self.command),
                })
            }
        })
    }
}
