//! Conditioning of a 6-axis force/torque sensor for a force loop: `#![no_std]`, no allocation, no
//! `unsafe`; the same chain the cellctl force loop and job supervision run.
//!
//! Pipeline per raw sample w (the external load on the tool, sensor frame, N and N·m):
//! 1. gravity compensation: subtract the tool's own weight for the current orientation,
//!    F_g = m·Rᵀ·g, M_g = c × F_g (c = the tool's centre of mass in the sensor frame, m);
//! 2. tare: subtract the bias, the mean of compensated samples collected on a tare command;
//! 3. sign: negate, giving the contact wrench the tool applies to its environment;
//! 4. low-pass: a 2nd-order Butterworth per axis (bilinear transform) at the configured cut-off.
//!
//! The orientation is the sensor frame in the base frame as a unit quaternion `[w, x, y, z]`, with
//! the base frame's Z up (gravity along −Z).
//!
//! ```
//! use ft_conditioning::{Conditioner, Orientation, ToolLoad};
//!
//! let tool = ToolLoad::new(0.8, [0.0, 0.0, 0.05])?; // 0.8 kg, centre of mass 50 mm along z
//! let mut c = Conditioner::new(tool, 50.0, 1000.0)?; // 50 Hz low-pass, 1 kHz samples
//! let down = Orientation::new(0.0, 1.0, 0.0, 0.0)?; // sensor z pointing down
//! c.tare(100);
//! for _ in 0..100 {
//!     c.push(&[0.1, 0.0, 0.8 * 9.80665 + 0.3, 0.0, 0.0, 0.0], &down)?;
//! }
//! let mut w = [0.0; 6];
//! for _ in 0..200 {
//!     // The surface pushes the tool up with 5 N: the sensor reads 5 N less along its z.
//!     w = c.push(&[0.1, 0.0, 0.8 * 9.80665 + 0.3 - 5.0, 0.0, 0.0, 0.0], &down)?;
//! }
//! assert!((w[2] - 5.0).abs() < 1e-6); // the tool presses with +5 N
//! # Ok::<(), ft_conditioning::ConditioningError>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use core::fmt;

/// Standard gravity (m/s²), acting along −Z of the base frame.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// Largest |‖q‖ − 1| accepted for an orientation.
pub const UNIT_TOLERANCE: f64 = 1e-6;

/// What a conditioning call rejected. The conditioner's state is unchanged after any error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ConditioningError {
    /// A raw sample's axis (0 = Fx … 5 = Mz) is NaN or infinite.
    NonFiniteSample {
        /// The axis.
        axis: u8,
        /// Its value.
        value: f64,
    },
    /// The orientation is not a finite unit quaternion (its norm is given).
    InvalidOrientation {
        /// ‖q‖ (NaN when a component is not finite).
        norm: f64,
    },
    /// A parameter is out of its range.
    InvalidParameter {
        /// `"mass_kg"`, `"com_m"`, `"lowpass_hz"` or `"sample_hz"`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
}

impl fmt::Display for ConditioningError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConditioningError::NonFiniteSample { axis, value } => write!(
                f,
                "raw wrench axis {axis} = {value}; expected a finite number (axes Fx Fy Fz Mx My Mz)"
            ),
            ConditioningError::InvalidOrientation { norm } => write!(
                f,
                "sensor orientation has norm {norm}; expected a finite unit quaternion [w, x, y, z]"
            ),
            ConditioningError::InvalidParameter { name, value } => {
                let expected = match *name {
                    "mass_kg" => "a finite mass >= 0",
                    "com_m" => "a finite centre of mass",
                    "lowpass_hz" => "a finite cut-off > 0",
                    _ => "a finite sample rate > 0",
                };
                write!(f, "{name} = {value}; expected {expected}")
            }
        }
    }
}

impl core::error::Error for ConditioningError {}

/// The sensor frame's orientation in the base frame: a unit quaternion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

impl Orientation {
    /// The identity (sensor axes parallel to the base's).
    pub const IDENTITY: Orientation = Orientation {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// A unit quaternion `w + xi + yj + zk`, used as given (not renormalised) when its norm is
    /// within [`UNIT_TOLERANCE`] of 1.
    pub fn new(w: f64, x: f64, y: f64, z: f64) -> Result<Orientation, ConditioningError> {
        let norm = libm::sqrt(w * w + x * x + y * y + z * z);
        if !norm.is_finite() || (norm - 1.0).abs() > UNIT_TOLERANCE {
            return Err(ConditioningError::InvalidOrientation { norm });
        }
        Ok(Orientation { w, x, y, z })
    }

    /// A quaternion the caller keeps normalised (a unit-quaternion type of its own), unchecked.
    pub const fn new_unchecked(w: f64, x: f64, y: f64, z: f64) -> Orientation {
        Orientation { w, x, y, z }
    }

    /// `[w, x, y, z]`.
    pub const fn wxyz(&self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }

    /// Rotates a base-frame vector into the sensor frame (Rᵀ·v), in the operation order of
    /// nalgebra's `UnitQuaternion::inverse_transform_vector`, so a loop using either gets the same
    /// bits.
    pub fn inverse_rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let q = [-self.x, -self.y, -self.z];
        let t = cross(q, v).map(|c| c * 2.0);
        let c = cross(q, t);
        [
            t[0] * self.w + c[0] + v[0],
            t[1] * self.w + c[1] + v[1],
            t[2] * self.w + c[2] + v[2],
        ]
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The tool (and held payload) the sensor carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolLoad {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the sensor frame (m).
    pub com_m: [f64; 3],
}

impl ToolLoad {
    /// A checked tool load: finite mass ≥ 0, finite centre of mass.
    pub fn new(mass_kg: f64, com_m: [f64; 3]) -> Result<ToolLoad, ConditioningError> {
        if !mass_kg.is_finite() || mass_kg < 0.0 {
            return Err(ConditioningError::InvalidParameter {
                name: "mass_kg",
                value: mass_kg,
            });
        }
        if let Some(v) = com_m.iter().find(|v| !v.is_finite()) {
            return Err(ConditioningError::InvalidParameter {
                name: "com_m",
                value: *v,
            });
        }
        Ok(ToolLoad { mass_kg, com_m })
    }

    /// The load this tool puts on the sensor (external-load convention) at orientation
    /// `sensor_in_base`: Fx Fy Fz (N), Mx My Mz (N·m).
    pub fn gravity_wrench(&self, sensor_in_base: &Orientation) -> [f64; 6] {
        let f = sensor_in_base.inverse_rotate([0.0, 0.0, -GRAVITY_M_S2 * self.mass_kg]);
        let m = cross(self.com_m, f);
        [f[0], f[1], f[2], m[0], m[1], m[2]]
    }
}

/// A 2nd-order Butterworth low-pass section (transposed direct form II).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    z1: f64,
    z2: f64,
    primed: bool,
}

impl Biquad {
    /// Cut-off `fc_hz` at sample rate `fs_hz`; `fc_hz` is kept within [10⁻⁶, 0.45·fs].
    pub fn lowpass(fc_hz: f64, fs_hz: f64) -> Biquad {
        let fc = fc_hz.clamp(1e-6, 0.45 * fs_hz);
        let k = libm::tan(core::f64::consts::PI * fc / fs_hz);
        let s2 = core::f64::consts::SQRT_2;
        let norm = 1.0 / (1.0 + s2 * k + k * k);
        let b0 = k * k * norm;
        Biquad {
            b0,
            b1: 2.0 * b0,
            b2: b0,
            a1: 2.0 * (k * k - 1.0) * norm,
            a2: (1.0 - s2 * k + k * k) * norm,
            z1: 0.0,
            z2: 0.0,
            primed: false,
        }
    }

    /// Filters one sample. The first sample initialises the state to its steady state (no start-up
    /// transient).
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        if !self.primed {
            self.z2 = (self.b2 - self.a2) * x;
            self.z1 = (self.b1 - self.a1) * x + self.z2;
            self.primed = true;
        }
        let y = self.b0 * x + self.z1;
        self.z1 = self.b1 * x - self.a1 * y + self.z2;
        self.z2 = self.b2 * x - self.a2 * y;
        y
    }
}

/// Tare in progress: sums compensated samples until `target` have been seen.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TareAcc {
    sum: [f64; 6],
    n: u32,
    target: u32,
}

/// The conditioning chain: gravity compensation → tare → sign → low-pass. Plain data: a copy is
/// an independent chain with the same state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioner {
    tool: ToolLoad,
    bias: [f64; 6],
    tare: Option<TareAcc>,
    filters: [Biquad; 6],
    contact: [f64; 6],
    filtered: [f64; 6],
}

impl Conditioner {
    /// A chain with zero bias; a `lowpass_hz` cut-off for samples at `sample_hz` (a cut-off above
    /// 0.45·`sample_hz` is lowered to it).
    pub fn new(
        tool: ToolLoad,
        lowpass_hz: f64,
        sample_hz: f64,
    ) -> Result<Conditioner, ConditioningError> {
        let tool = ToolLoad::new(tool.mass_kg, tool.com_m)?;
        if !sample_hz.is_finite() || sample_hz <= 0.0 {
            return Err(ConditioningError::InvalidParameter {
                name: "sample_hz",
                value: sample_hz,
            });
        }
        if !lowpass_hz.is_finite() || lowpass_hz <= 0.0 {
            return Err(ConditioningError::InvalidParameter {
                name: "lowpass_hz",
                value: lowpass_hz,
            });
        }
        Ok(Conditioner::new_unchecked(tool, lowpass_hz, sample_hz))
    }

    /// [`Conditioner::new`] without the checks, for parameters validated elsewhere (a cut-off
    /// ≤ 0 is raised to 10⁻⁶ Hz).
    pub fn new_unchecked(tool: ToolLoad, lowpass_hz: f64, sample_hz: f64) -> Conditioner {
        Conditioner {
            tool,
            bias: [0.0; 6],
            tare: None,
            filters: [Biquad::lowpass(lowpass_hz, sample_hz); 6],
            contact: [0.0; 6],
            filtered: [0.0; 6],
        }
    }

    /// Starts a tare over the next `samples` samples (at least 1). Until it completes the previous
    /// bias stays in use.
    pub fn tare(&mut self, samples: u32) {
        self.tare = Some(TareAcc {
            sum: [0.0; 6],
            n: 0,
            target: samples.max(1),
        });
    }

    /// True while a tare is collecting samples.
    pub fn taring(&self) -> bool {
        self.tare.is_some()
    }

    /// The current bias (external-load convention, after gravity compensation).
    pub fn bias(&self) -> [f64; 6] {
        self.bias
    }

    /// Changes the tool load (e.g. a part was picked up: add its mass).
    pub fn set_tool(&mut self, tool: ToolLoad) -> Result<(), ConditioningError> {
        self.tool = ToolLoad::new(tool.mass_kg, tool.com_m)?;
        Ok(())
    }

    /// The tool load in use.
    pub fn tool(&self) -> ToolLoad {
        self.tool
    }

    /// Conditions one raw sample taken with the sensor at orientation `sensor_in_base`; returns the
    /// filtered contact wrench. A non-finite sample is rejected and nothing changes (the filters
    /// never see it).
    pub fn push(
        &mut self,
        raw: &[f64; 6],
        sensor_in_base: &Orientation,
    ) -> Result<[f64; 6], ConditioningError> {
        if let Some((axis, value)) = raw.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ConditioningError::NonFiniteSample {
                axis: axis as u8,
                value: *value,
            });
        }
        let g = self.tool.gravity_wrench(sensor_in_base);
        let comp: [f64; 6] = core::array::from_fn(|i| raw[i] - g[i]);
        if let Some(t) = &mut self.tare {
            for (sum, c) in t.sum.iter_mut().zip(comp) {
                *sum += c;
            }
            t.n += 1;
            if t.n >= t.target {
                let n = f64::from(t.n);
                self.bias = t.sum.map(|s| s / n);
                self.tare = None;
            }
        }
        self.contact = core::array::from_fn(|i| -(comp[i] - self.bias[i]));
        for ((y, f), x) in self
            .filtered
            .iter_mut()
            .zip(&mut self.filters)
            .zip(self.contact)
        {
            *y = f.push(x);
        }
        Ok(self.filtered)
    }

    /// The last unfiltered contact wrench.
    pub fn contact(&self) -> [f64; 6] {
        self.contact
    }

    /// The last filtered contact wrench.
    pub fn filtered(&self) -> [f64; 6] {
        self.filtered
    }
}
