//! Sensor conditioning: gravity compensation, tare, low-pass filter; decimation is done by the
//! scheduler (the controller reads the filtered value at its own rate).
//!
//! Pipeline per raw sample w (external load on the tool, sensor frame):
//! 1. gravity compensation: subtract the tool's own weight load for the current orientation,
//!    F_g = m·Rᵀ·g, M_g = c × F_g (c = tool centre of mass in the sensor frame);
//! 2. tare: subtract the bias, the mean of compensated samples collected on a tare command;
//! 3. sign: negate, giving the contact wrench the tool applies to its environment;
//! 4. low-pass: a 2nd-order Butterworth per axis (bilinear transform) at the configured cut-off.

use nalgebra::{UnitQuaternion, Vector3};

/// Standard gravity in the base frame (m/s²), Z up.
pub const GRAVITY_M_S2: f64 = 9.80665;

/// The tool (and held payload) the sensor carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolLoad {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the sensor frame (m).
    pub com_m: [f64; 3],
}

impl ToolLoad {
    /// The load this tool puts on the sensor (external-load convention) when the sensor frame has
    /// orientation `sensor_in_base`.
    pub fn gravity_wrench(&self, sensor_in_base: &UnitQuaternion<f64>) -> [f64; 6] {
        let g_base = Vector3::new(0.0, 0.0, -GRAVITY_M_S2 * self.mass_kg);
        let f = sensor_in_base.inverse_transform_vector(&g_base);
        let c = Vector3::from(self.com_m);
        let m = c.cross(&f);
        [f.x, f.y, f.z, m.x, m.y, m.z]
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
    /// Cut-off `fc_hz` at sample rate `fs_hz`; `fc_hz` is kept below 0.45·fs.
    pub fn lowpass(fc_hz: f64, fs_hz: f64) -> Biquad {
        let fc = fc_hz.clamp(1e-6, 0.45 * fs_hz);
        let k = (std::f64::consts::PI * fc / fs_hz).tan();
        let s2 = std::f64::consts::SQRT_2;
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

/// The conditioning chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditioner {
    tool: ToolLoad,
    bias: [f64; 6],
    tare: Option<TareAcc>,
    filters: [Biquad; 6],
    contact: [f64; 6],
    filtered: [f64; 6],
}

impl Conditioner {
    /// A chain with zero bias; `lowpass_hz` at `sample_hz`.
    pub fn new(tool: ToolLoad, lowpass_hz: f64, sample_hz: f64) -> Self {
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

    /// Changes the tool load (e.g. a cup was picked up: add its mass).
    pub fn set_tool(&mut self, tool: ToolLoad) {
        self.tool = tool;
    }

    /// The tool load in use.
    pub fn tool(&self) -> ToolLoad {
        self.tool
    }

    /// Conditions one raw sample taken with the sensor at orientation `sensor_in_base`; returns the
    /// filtered contact wrench. Non-finite samples must be rejected before this (the safety monitor
    /// does); they are not fed to the filters.
    pub fn push(&mut self, raw: &[f64; 6], sensor_in_base: &UnitQuaternion<f64>) -> [f64; 6] {
        if raw.iter().any(|v| !v.is_finite()) {
            return self.filtered;
        }
        let g = self.tool.gravity_wrench(sensor_in_base);
        let comp: [f64; 6] = std::array::from_fn(|i| raw[i] - g[i]);
        if let Some(t) = &mut self.tare {
            for (sum, c) in t.sum.iter_mut().zip(comp) {
                *sum += c;
            }
            t.n += 1;
            if t.n >= t.target {
                let n = t.n as f64;
                self.bias = t.sum.map(|s| s / n);
                self.tare = None;
            }
        }
        self.contact = std::array::from_fn(|i| -(comp[i] - self.bias[i]));
        for ((y, f), x) in self
            .filtered
            .iter_mut()
            .zip(&mut self.filters)
            .zip(self.contact)
        {
            *y = f.push(x);
        }
        self.filtered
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_of_a_downward_tool_is_plus_mg_on_fz() {
        let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        let t = ToolLoad {
            mass_kg: 0.5,
            com_m: [0.0, 0.0, 0.05],
        };
        let g = t.gravity_wrench(&down);
        assert!((g[2] - 0.5 * GRAVITY_M_S2).abs() < 1e-12);
        assert!(g[3].abs() < 1e-12 && g[4].abs() < 1e-12);
        // tilted 90° about x: the weight acts sideways and makes a moment about the com lever
        let side = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let g = t.gravity_wrench(&side);
        assert!((g[1].abs() - 0.5 * GRAVITY_M_S2).abs() < 1e-9);
        assert!((g[3].abs() - 0.05 * 0.5 * GRAVITY_M_S2).abs() < 1e-9);
    }

    #[test]
    fn compensated_tared_signal_is_zero_at_rest_in_any_orientation() {
        let t = ToolLoad {
            mass_kg: 1.2,
            com_m: [0.01, -0.02, 0.06],
        };
        let mut c = Conditioner::new(t, 50.0, 8000.0);
        let bias = [0.3, -0.2, 1.0, 0.01, 0.02, -0.03];
        c.tare(100);
        let q0 = UnitQuaternion::from_euler_angles(3.0, 0.1, 0.2);
        for _ in 0..100 {
            let g = t.gravity_wrench(&q0);
            let raw: [f64; 6] = std::array::from_fn(|i| g[i] + bias[i]);
            c.push(&raw, &q0);
        }
        assert!(!c.taring());
        // a different orientation: gravity compensation keeps the contact wrench at zero
        let q1 = UnitQuaternion::from_euler_angles(2.0, -0.5, 1.0);
        let mut out = [1.0; 6];
        for _ in 0..2000 {
            let g = t.gravity_wrench(&q1);
            let raw: [f64; 6] = std::array::from_fn(|i| g[i] + bias[i]);
            out = c.push(&raw, &q1);
        }
        for v in out {
            assert!(v.abs() < 1e-9, "{out:?}");
        }
    }

    #[test]
    fn butterworth_has_unit_dc_gain_and_attenuates_above_cutoff() {
        let fs = 8000.0;
        let mut f = Biquad::lowpass(100.0, fs);
        let mut y = 0.0;
        for _ in 0..4000 {
            y = f.push(2.5);
        }
        assert!((y - 2.5).abs() < 1e-9);
        // amplitude at 1 kHz (10× cut-off): ≈ 1/100 for a 2nd-order filter
        let mut f = Biquad::lowpass(100.0, fs);
        let mut peak: f64 = 0.0;
        for k in 0..16000 {
            let x = (2.0 * std::f64::consts::PI * 1000.0 * k as f64 / fs).sin();
            let y = f.push(x);
            if k > 8000 {
                peak = peak.max(y.abs());
            }
        }
        assert!(peak < 0.015 && peak > 0.005, "gain at 10 fc = {peak}");
        // at the cut-off: -3 dB
        let mut f = Biquad::lowpass(100.0, fs);
        let mut peak: f64 = 0.0;
        for k in 0..32000 {
            let x = (2.0 * std::f64::consts::PI * 100.0 * k as f64 / fs).sin();
            let y = f.push(x);
            if k > 16000 {
                peak = peak.max(y.abs());
            }
        }
        assert!(
            (peak - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01,
            "{peak}"
        );
    }
}
