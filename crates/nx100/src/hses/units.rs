//! Wire units and their conversions, in one place (§7).

/// Micrometres (positions, i32).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Micrometres(pub i32);
/// 0.0001 degree (orientations, i32).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct TenThousandthDeg(pub i32);

impl Micrometres {
    /// From millimetres (rounded); `None` if out of the i32 range or not finite.
    pub fn from_mm(mm: f64) -> Option<Micrometres> {
        let v = (mm * 1000.0).round();
        (v.is_finite() && v >= i32::MIN as f64 && v <= i32::MAX as f64)
            .then_some(Micrometres(v as i32))
    }
    /// To millimetres.
    pub fn mm(self) -> f64 {
        self.0 as f64 / 1000.0
    }
}

impl TenThousandthDeg {
    /// From degrees (rounded); `None` if out of range or not finite.
    pub fn from_deg(deg: f64) -> Option<TenThousandthDeg> {
        let v = (deg * 10_000.0).round();
        (v.is_finite() && v >= i32::MIN as f64 && v <= i32::MAX as f64)
            .then_some(TenThousandthDeg(v as i32))
    }
    /// To degrees.
    pub fn deg(self) -> f64 {
        self.0 as f64 / 10_000.0
    }
}

/// A move speed (§4.9 words 2-3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Speed {
    /// Joint speed in 0.01 % of maximum (class 0).
    JointHundredthPct(u32),
    /// Linear speed in 0.1 mm/s (class 1).
    LinearTenthMmS(u32),
    /// Orientation speed in 0.1 °/s (class 2).
    RotationTenthDegS(u32),
}

impl Speed {
    /// (class, value) on the wire.
    pub fn wire(self) -> (u32, u32) {
        match self {
            Speed::JointHundredthPct(v) => (0, v),
            Speed::LinearTenthMmS(v) => (1, v),
            Speed::RotationTenthDegS(v) => (2, v),
        }
    }
    /// From (class, value); `None` for an unknown class.
    pub fn from_wire(class: u32, v: u32) -> Option<Speed> {
        match class {
            0 => Some(Speed::JointHundredthPct(v)),
            1 => Some(Speed::LinearTenthMmS(v)),
            2 => Some(Speed::RotationTenthDegS(v)),
            _ => None,
        }
    }
    /// Linear speed from mm/s.
    pub fn linear_mm_s(v: f64) -> Speed {
        Speed::LinearTenthMmS((v * 10.0).round().clamp(0.0, u32::MAX as f64) as u32)
    }
    /// Rotation speed from deg/s.
    pub fn rotation_deg_s(v: f64) -> Speed {
        Speed::RotationTenthDegS((v * 10.0).round().clamp(0.0, u32::MAX as f64) as u32)
    }
    /// Joint speed from percent.
    pub fn joint_pct(p: f64) -> Speed {
        Speed::JointHundredthPct((p * 100.0).round().clamp(0.0, u32::MAX as f64) as u32)
    }
}
