//! Variables, registers and I/O (§4.6–§4.8): kinds, natural sizes, values and plural limits.

use super::*;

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
        let max = (crate::hses::sizes::MAX_DATA - 4) / self.size();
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
    pub(crate) fn from_command(c: u16) -> Option<Var> {
        Var::ALL.into_iter().find(|v| v.command() == c)
    }
    pub(crate) fn from_plural(c: u16) -> Option<Var> {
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
    pub(crate) fn encode(&self, out: &mut Vec<u8>) {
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

pub(super) fn padded(
    what: &'static str,
    s: &[u8],
    n: usize,
    out: &mut Vec<u8>,
) -> Result<(), CodecError> {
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
pub(super) fn low_bytes(b: &[u8]) -> Option<u32> {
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

/// Plural limits (§4.1): counts fit the 479-byte data part; B and I/O counts are even.
pub(super) fn check_plural(var: Var, count: usize) -> Result<(), CodecError> {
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
