//! Adapting the loop to the contact it finds: an online stiffness estimate, the gain schedule that
//! keeps the loop's phase margin for that stiffness and the link's delay, and a guard that backs the
//! gain off when the force oscillates anyway. Fixed-size state, no allocation, like the rest.
//!
//! # The schedule rule
//! An incremental controller adds Δu = g·e per step of period T (g in mm/N), so around the
//! setpoint the loop is an integrator of gain g·k/T (k the contact stiffness in N/mm) behind the
//! link's delay τ. Its crossover is ω_c = g·k/T and its phase margin 90° − ω_c·τ. For a margin φ_m
//! the crossover must stay below (90° − φ_m)/τ, and, so that one step never over-corrects, g·k
//! below `max_step_gain` (a discrete integrator without delay is deadbeat at g·k = 1 and unstable
//! at 2):
//!
//! ```text
//! g = min((π/2 − φ_m)·T/τ, max_step_gain) / k̂
//! ```
//!
//! The fuzzy-PI reaches that g through its output factor: near the origin FLC(ē, 0) ≈ s₀·ē with
//! ē = K_I·e, so K_X = g / (K_I·s₀); the input factors K_I and K_P, which map forces onto the
//! universe, stay as configured. The PI gets K_I = g and K_P scaled by the same factor, with
//! K_P·k̂ also kept below `max_step_gain`.

use crate::controller::Gains;
use crate::inference::Flc;

/// Recursive least squares of f = k·x + b with exponential forgetting: k̂ from the contact force
/// against the tool's displacement since first touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessEstimator {
    theta: [f64; 2],
    p: [[f64; 2]; 2],
    lambda: f64,
    f_min: f64,
    f_max: f64,
    samples: u32,
}

impl StiffnessEstimator {
    /// An estimator with forgetting factor `lambda` (0 < λ ≤ 1; memory ≈ 1/(1−λ) samples) and a
    /// prior stiffness `k0` (force unit per displacement unit).
    pub fn new(lambda: f64, k0: f64) -> StiffnessEstimator {
        let lambda = if lambda > 0.0 && lambda <= 1.0 {
            lambda
        } else {
            1.0
        };
        StiffnessEstimator {
            theta: [if k0.is_finite() { k0 } else { 0.0 }, 0.0],
            p: [[1e12, 0.0], [0.0, 1e4]],
            lambda,
            f_min: f64::INFINITY,
            f_max: f64::NEG_INFINITY,
            samples: 0,
        }
    }

    /// One sample: displacement `x` into the contact and force `f`. Non-finite samples are ignored.
    pub fn update(&mut self, x: f64, f: f64) {
        if !(x.is_finite() && f.is_finite()) {
            return;
        }
        let phi = [x, 1.0];
        let p = &self.p;
        let pphi = [
            p[0][0] * phi[0] + p[0][1] * phi[1],
            p[1][0] * phi[0] + p[1][1] * phi[1],
        ];
        let denom = self.lambda + phi[0] * pphi[0] + phi[1] * pphi[1];
        if !(denom.is_finite() && denom > 0.0) {
            return;
        }
        let gain = [pphi[0] / denom, pphi[1] / denom];
        let err = f - (self.theta[0] * phi[0] + self.theta[1] * phi[1]);
        let theta = [self.theta[0] + gain[0] * err, self.theta[1] + gain[1] * err];
        let mut np = [[0.0; 2]; 2];
        for (i, row) in np.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (p[i][j] - gain[i] * pphi[j]) / self.lambda;
            }
        }
        if theta
            .iter()
            .chain(np.iter().flatten())
            .all(|v| v.is_finite())
        {
            self.theta = theta;
            // Keep P symmetric against rounding.
            let off = 0.5 * (np[0][1] + np[1][0]);
            np[0][1] = off;
            np[1][0] = off;
            self.p = np;
        }
        self.f_min = self.f_min.min(f);
        self.f_max = self.f_max.max(f);
        self.samples = self.samples.saturating_add(1);
    }

    /// The current slope k̂, whatever the excitation.
    pub fn stiffness(&self) -> f64 {
        self.theta[0]
    }

    /// k̂ once the force has varied by at least `min_force_span` over at least `min_samples`
    /// samples (so the slope is measured, not the prior), else `None`.
    pub fn estimate(&self, min_force_span: f64, min_samples: u32) -> Option<f64> {
        (self.samples >= min_samples && self.f_max - self.f_min >= min_force_span)
            .then_some(self.theta[0])
    }

    /// Samples taken.
    pub fn samples(&self) -> u32 {
        self.samples
    }
}

/// The gain schedule of the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSchedule {
    /// Phase margin kept (rad).
    pub phase_margin_rad: f64,
    /// Largest g·k per step.
    pub max_step_gain: f64,
}

impl GainSchedule {
    /// Integral gain per step g (displacement per force unit) for stiffness `k` (force per
    /// displacement), controller period `period_s` and loop delay `delay_s`. Zero for a
    /// non-positive or non-finite stiffness.
    pub fn step_gain(&self, k: f64, period_s: f64, delay_s: f64) -> f64 {
        if !(k.is_finite() && k > 0.0) {
            return 0.0;
        }
        let margin = (core::f64::consts::FRAC_PI_2 - self.phase_margin_rad).max(0.0);
        let by_delay = if delay_s > 0.0 {
            margin * period_s / delay_s
        } else {
            f64::INFINITY
        };
        let gk = by_delay.min(self.max_step_gain);
        if gk.is_finite() {
            gk / k
        } else {
            0.0
        }
    }

    /// Fuzzy-PI gains reaching step gain `g`: K_X = g / (K_I·s₀), K_P and K_I from `base`; `s0` is
    /// the surface's [`origin_slope`] (a constant of the rule base: compute it once).
    pub fn fuzzy_gains(g: f64, base: Gains, s0: f64) -> Gains {
        let kx = if base.ki > 0.0 && s0 > 0.0 {
            g / (base.ki * s0)
        } else {
            base.kx
        };
        Gains { kx, ..base }
    }

    /// PI gains reaching step gain `g` at stiffness `k`: K_I = g, K_P scaled by the same factor
    /// but with K_P·k within `max_step_gain` too (the incremental P term alone moves K_P·k times
    /// a change of error per step; at 1 or more it over-corrects every step).
    pub fn pi_gains(&self, g: f64, k: f64, base: Gains) -> Gains {
        let scale = if base.ki > 0.0 { g / base.ki } else { 0.0 };
        let kp_max = if k > 0.0 { self.max_step_gain / k } else { 0.0 };
        Gains {
            kp: (base.kp * scale).min(kp_max),
            ki: g,
            kx: base.kx,
        }
    }
}

/// s₀ = dFLC/dē at the origin with dē = 0, measured over the first label (ē = 1/3), where a
/// singleton or centroid surface built on the uniform partition is linear.
pub fn origin_slope(flc: &impl Flc) -> f64 {
    let d = 1.0 / 3.0;
    0.5 * (flc.infer(d, 0.0) - flc.infer(-d, 0.0)) / d
}

/// Detects a sustained oscillation of the force error: sign changes of e beyond ±`hysteresis`,
/// `max_flips` of them within `window` steps. Each detection halves the gain factor (down to
/// `min_factor`) and starts a new window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscillationGuard {
    hysteresis: f64,
    window: u32,
    max_flips: u32,
    min_factor: f64,
    factor: f64,
    sign: i8,
    flips: [u32; 8],
    count: u32,
    step: u32,
}

impl OscillationGuard {
    /// A guard; `max_flips` is clamped to 2..=8.
    pub fn new(hysteresis: f64, window: u32, max_flips: u32, min_factor: f64) -> OscillationGuard {
        OscillationGuard {
            hysteresis: hysteresis.abs(),
            window: window.max(2),
            max_flips: max_flips.clamp(2, 8),
            min_factor: min_factor.clamp(0.0, 1.0),
            factor: 1.0,
            sign: 0,
            flips: [0; 8],
            count: 0,
            step: 0,
        }
    }

    /// One step with error `e`; returns the new factor when the guard backed off.
    pub fn update(&mut self, e: f64) -> Option<f64> {
        self.step = self.step.wrapping_add(1);
        let s = if e > self.hysteresis {
            1
        } else if e < -self.hysteresis {
            -1
        } else {
            0
        };
        if s == 0 {
            return None;
        }
        let flipped = self.sign != 0 && s != self.sign;
        self.sign = s;
        if !flipped {
            return None;
        }
        // A ring of the latest flip steps.
        let n = self.max_flips as usize;
        self.flips[(self.count as usize) % n] = self.step;
        self.count = self.count.saturating_add(1);
        if self.count < self.max_flips {
            return None;
        }
        let oldest = self.flips[(self.count as usize) % n];
        if self.step.wrapping_sub(oldest) > self.window || self.factor <= self.min_factor {
            return None;
        }
        self.factor = (self.factor * 0.5).max(self.min_factor);
        self.count = 0;
        Some(self.factor)
    }

    /// The gain factor (1 until the guard has backed off).
    pub fn factor(&self) -> f64 {
        self.factor
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Defuzz, Mamdani, TABLE_1};

    #[test]
    fn origin_slope_of_the_shipped_surfaces_is_positive() {
        for d in [Defuzz::Singleton, Defuzz::Centroid] {
            let s = origin_slope(&Mamdani::new(TABLE_1, d));
            assert!(s > 0.1 && s <= 2.0, "{d:?}: {s}");
        }
    }

    #[test]
    fn schedule_keeps_the_margin_and_the_step_bound() {
        let s = GainSchedule {
            phase_margin_rad: 50f64.to_radians(),
            max_step_gain: 0.5,
        };
        let (t, tau, k) = (1e-3, 0.02, 2.0);
        let g = s.step_gain(k, t, tau);
        let wc = g * k / t;
        let pm = core::f64::consts::FRAC_PI_2 - wc * tau;
        assert!((pm - 50f64.to_radians()).abs() < 1e-12);
        // no delay: bounded by the step gain
        assert!((s.step_gain(k, 0.05, 0.0) * k - 0.5).abs() < 1e-12);
        assert_eq!(s.step_gain(0.0, t, tau), 0.0);
        assert_eq!(s.step_gain(f64::NAN, t, tau), 0.0);
    }
}
