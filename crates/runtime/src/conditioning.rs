//! Sensor conditioning: gravity compensation, tare, low-pass filter; decimation is done by the
//! scheduler (the controller reads the filtered value at its own rate).
//!
//! Pipeline per raw sample w (external load on the tool, sensor frame):
//! 1. gravity compensation: subtract the tool's own weight load for the current orientation,
//!    F_g = m·Rᵀ·g, M_g = c × F_g (c = tool centre of mass in the sensor frame);
//! 2. tare: subtract the bias, the mean of compensated samples collected on a tare command;
//! 3. sign: negate, giving the contact wrench the tool applies to its environment;
//! 4. low-pass: a 2nd-order Butterworth per axis (bilinear transform) at the configured cut-off.
//!
//! The chain itself is the `no_std` crate [`ft_conditioning`]; this module feeds it nalgebra
//! orientations.

use nalgebra::UnitQuaternion;

pub use ft_conditioning::{Biquad, Orientation, ToolLoad, GRAVITY_M_S2};

/// The orientation of a nalgebra unit quaternion, for the no_std chain (already normalised).
pub fn orientation(q: &UnitQuaternion<f64>) -> Orientation {
    Orientation::new_unchecked(q.w, q.i, q.j, q.k)
}

/// The conditioning chain of [`ft_conditioning`] (the same one embedded and C callers use), fed
/// nalgebra orientations.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditioner(ft_conditioning::Conditioner);

impl Conditioner {
    /// A chain with zero bias; `lowpass_hz` at `sample_hz`. The configuration is validated
    /// where it is loaded; a cut-off outside (0, 0.45·fs] is clamped into it.
    pub fn new(tool: ToolLoad, lowpass_hz: f64, sample_hz: f64) -> Self {
        Conditioner(ft_conditioning::Conditioner::new_unchecked(
            tool, lowpass_hz, sample_hz,
        ))
    }

    /// Starts a tare over the next `samples` samples (at least 1). Until it completes the previous
    /// bias stays in use.
    pub fn tare(&mut self, samples: u32) {
        self.0.tare(samples);
    }

    /// True while a tare is collecting samples.
    pub fn taring(&self) -> bool {
        self.0.taring()
    }

    /// The current bias (external-load convention, after gravity compensation).
    pub fn bias(&self) -> [f64; 6] {
        self.0.bias()
    }

    /// Changes the tool load (e.g. a cup was picked up: add its mass); a non-finite or negative
    /// load is refused and the previous one kept.
    pub fn set_tool(&mut self, tool: ToolLoad) -> Result<(), ft_conditioning::ConditioningError> {
        self.0.set_tool(tool)
    }

    /// The tool load in use.
    pub fn tool(&self) -> ToolLoad {
        self.0.tool()
    }

    /// Conditions one raw sample taken with the sensor at orientation `sensor_in_base`; returns the
    /// filtered contact wrench. Non-finite samples must be rejected before this (the safety monitor
    /// does); they are not fed to the filters, and the last filtered wrench is returned.
    pub fn push(&mut self, raw: &[f64; 6], sensor_in_base: &UnitQuaternion<f64>) -> [f64; 6] {
        self.0
            .push(raw, &orientation(sensor_in_base))
            .unwrap_or_else(|_| self.0.filtered())
    }

    /// The last unfiltered contact wrench.
    pub fn contact(&self) -> [f64; 6] {
        self.0.contact()
    }

    /// The last filtered contact wrench.
    pub fn filtered(&self) -> [f64; 6] {
        self.0.filtered()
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
        let g = t.gravity_wrench(&orientation(&down));
        assert!((g[2] - 0.5 * GRAVITY_M_S2).abs() < 1e-12);
        assert!(g[3].abs() < 1e-12 && g[4].abs() < 1e-12);
        // tilted 90° about x: the weight acts sideways and makes a moment about the com lever
        let side = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let g = t.gravity_wrench(&orientation(&side));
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
            let g = t.gravity_wrench(&orientation(&q0));
            let raw: [f64; 6] = std::array::from_fn(|i| g[i] + bias[i]);
            c.push(&raw, &q0);
        }
        assert!(!c.taring());
        // a different orientation: gravity compensation keeps the contact wrench at zero
        let q1 = UnitQuaternion::from_euler_angles(2.0, -0.5, 1.0);
        let mut out = [1.0; 6];
        for _ in 0..2000 {
            let g = t.gravity_wrench(&orientation(&q1));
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
