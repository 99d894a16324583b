//! Incremental single-axis controllers: fuzzy-PI (equation 4 with fuzzy variables) and plain PI.

use crate::error::{FuzzyError, Signal};
use crate::inference::{Flc, Mamdani};

/// Output limits shared by every controller: |Δu| ≤ `du_max` per step and `u_min` ≤ u ≤ `u_max`.
///
/// Clamping acts on the stored output itself, so there is no wind-up: once u sits on a limit, one step
/// of opposite sign leaves it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    du_max: f64,
    u_min: f64,
    u_max: f64,
}

impl Limits {
    /// Validated limits: all finite, `du_max ≥ 0`, `u_min ≤ 0 ≤ u_max` (zero correction must be allowed).
    pub const fn new(du_max: f64, u_min: f64, u_max: f64) -> Result<Limits, FuzzyError> {
        if !du_max.is_finite() || du_max < 0.0 {
            return Err(FuzzyError::InvalidLimit {
                name: "du_max",
                value: du_max,
            });
        }
        if !u_min.is_finite() || u_min > 0.0 {
            return Err(FuzzyError::InvalidLimit {
                name: "u_min",
                value: u_min,
            });
        }
        if !u_max.is_finite() || u_max < 0.0 {
            return Err(FuzzyError::InvalidLimit {
                name: "u_max",
                value: u_max,
            });
        }
        Ok(Limits {
            du_max,
            u_min,
            u_max,
        })
    }

    /// Symmetric limits: |Δu| ≤ `du_max`, |u| ≤ `u_max`.
    pub const fn symmetric(du_max: f64, u_max: f64) -> Result<Limits, FuzzyError> {
        Limits::new(du_max, -u_max, u_max)
    }

    /// Largest step magnitude.
    pub const fn du_max(&self) -> f64 {
        self.du_max
    }
    /// Lower output bound.
    pub const fn u_min(&self) -> f64 {
        self.u_min
    }
    /// Upper output bound.
    pub const fn u_max(&self) -> f64 {
        self.u_max
    }

    /// u_k = clamp(u_{k−1} + clamp(Δu, ±du_max), u_min, u_max). NaN Δu counts as 0.
    #[inline]
    fn apply(&self, u_prev: f64, du: f64) -> f64 {
        // NaN is handled first, so the bounds are plain compare-selects (`maxsd`/`minsd`), not
        // f64::max/min with their NaN blends. u_prev is finite (it only ever holds this result)
        // and the bounds are finite, so u_prev + du is not NaN either.
        let du = if du.is_nan() { 0.0 } else { du };
        let du = upper(lower(du, -self.du_max), self.du_max);
        upper(lower(u_prev + du, self.u_min), self.u_max)
    }
}

/// max(x, lo) for a non-NaN `x`, as a compare-select. +∞/−∞ saturate at the bounds.
#[inline(always)]
fn lower(x: f64, lo: f64) -> f64 {
    if x < lo {
        lo
    } else {
        x
    }
}

/// min(x, hi) for a non-NaN `x`, as a compare-select.
#[inline(always)]
fn upper(x: f64, hi: f64) -> f64 {
    if x > hi {
        hi
    } else {
        x
    }
}

/// Gains of equation (4). For fuzzy-PI they are the scaling factors of section IV-D:
/// ē = clamp(K_I·e), dē = clamp(K_P·de), Δu = K_X·FLC(ē, dē). For PI, Δu = K_P·de + K_I·e and K_X
/// is unused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Proportional gain K_P (applied to de).
    pub kp: f64,
    /// Integral gain K_I (applied to e).
    pub ki: f64,
    /// Output scaling K_X (fuzzy-PI only).
    pub kx: f64,
}

impl Gains {
    /// Validated gains: all finite.
    pub const fn new(kp: f64, ki: f64, kx: f64) -> Result<Gains, FuzzyError> {
        if !kp.is_finite() {
            return Err(FuzzyError::InvalidGain {
                name: "kp",
                value: kp,
            });
        }
        if !ki.is_finite() {
            return Err(FuzzyError::InvalidGain {
                name: "ki",
                value: ki,
            });
        }
        if !kx.is_finite() {
            return Err(FuzzyError::InvalidGain {
                name: "kx",
                value: kx,
            });
        }
        Ok(Gains { kp, ki, kx })
    }
}

/// What one controller step computed: the paper's e_k, de_k, Δu_k (as applied, after limits) and u_k.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Step {
    /// e_k = f_d − f_a (equation 1).
    pub e: f64,
    /// de_k = e_k − e_{k−1} (equation 2); 0 on the first step after a reset.
    pub de: f64,
    /// Δu_k actually applied (after the step and output limits).
    pub du: f64,
    /// u_k = u_{k−1} + Δu_k.
    pub u: f64,
}

/// A single-axis incremental controller: force error in, accumulated correction out.
pub trait Controller {
    /// One control period with error `e` = setpoint − measurement. A non-finite `e` returns
    /// [`FuzzyError::NonFinite`] and leaves the state untouched. For finite `e` the output is finite
    /// and within the limits.
    fn step(&mut self, e: f64) -> Result<Step, FuzzyError>;
    /// Forgets the history and the accumulated output (u = 0, next de = 0).
    fn reset(&mut self);
    /// The current output u.
    fn output(&self) -> f64;
    /// Changes the gains without touching u (bumpless: the next step starts from the current u).
    fn set_gains(&mut self, gains: Gains);
}

/// Incremental state shared by both controllers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct History {
    e_prev: f64,
    u: f64,
    primed: bool,
}

impl History {
    #[inline]
    fn error_change(&self, e: f64) -> f64 {
        if self.primed {
            e - self.e_prev
        } else {
            0.0
        }
    }

    #[inline]
    fn commit(&mut self, e: f64, de: f64, u_new: f64) -> Step {
        let du = u_new - self.u;
        self.u = u_new;
        self.e_prev = e;
        self.primed = true;
        Step {
            e,
            de,
            du,
            u: u_new,
        }
    }
}

#[inline]
fn check_finite(e: f64) -> Result<(), FuzzyError> {
    if e.is_finite() {
        Ok(())
    } else {
        Err(FuzzyError::NonFinite {
            signal: Signal::Error,
            value: e,
        })
    }
}

/// The paper's fuzzy-PI controller: Δu_k = K_X·FLC(clamp(K_I·e_k), clamp(K_P·de_k)),
/// u_k = u_{k−1} + Δu_k (equation 4 with e and de as fuzzy variables).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyPi<F: Flc = Mamdani> {
    flc: F,
    gains: Gains,
    limits: Limits,
    history: History,
}

impl<F: Flc> FuzzyPi<F> {
    /// A controller at rest (u = 0).
    pub const fn new(flc: F, gains: Gains, limits: Limits) -> Self {
        FuzzyPi {
            flc,
            gains,
            limits,
            history: History {
                e_prev: 0.0,
                u: 0.0,
                primed: false,
            },
        }
    }

    /// The inference engine.
    pub fn flc(&self) -> &F {
        &self.flc
    }
    /// The gains.
    pub fn gains(&self) -> Gains {
        self.gains
    }
    /// The limits.
    pub fn limits(&self) -> Limits {
        self.limits
    }
    /// Changes the limits without touching u (the next step is limited by the new ones).
    pub fn set_limits(&mut self, limits: Limits) {
        self.limits = limits;
    }
}

impl<F: Flc> Controller for FuzzyPi<F> {
    // Always inlined: the 6-axis step called it out of line, its state spilled around the call.
    #[inline(always)]
    fn step(&mut self, e: f64) -> Result<Step, FuzzyError> {
        check_finite(e)?;
        let de = self.history.error_change(e);
        // ē = clamp(K_I·e), dē = clamp(K_P·de): the clamp (and NaN → 0 for 0·∞) is part of the
        // Flc contract, done once inside fuzzification.
        let du = self.gains.kx * self.flc.infer(self.gains.ki * e, self.gains.kp * de);
        let u_new = self.limits.apply(self.history.u, du);
        Ok(self.history.commit(e, de, u_new))
    }
    fn reset(&mut self) {
        self.history = History::default();
    }
    fn output(&self) -> f64 {
        self.history.u
    }
    fn set_gains(&mut self, gains: Gains) {
        self.gains = gains;
    }
}

/// The PI baseline in the same incremental form: u_k = u_{k−1} + K_P·de_k + K_I·e_k, same limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pi {
    gains: Gains,
    limits: Limits,
    history: History,
}

impl Pi {
    /// A controller at rest (u = 0). `gains.kx` is ignored.
    pub const fn new(gains: Gains, limits: Limits) -> Self {
        Pi {
            gains,
            limits,
            history: History {
                e_prev: 0.0,
                u: 0.0,
                primed: false,
            },
        }
    }
    /// The gains.
    pub fn gains(&self) -> Gains {
        self.gains
    }
    /// The limits.
    pub fn limits(&self) -> Limits {
        self.limits
    }
    /// Changes the limits without touching u (the next step is limited by the new ones).
    pub fn set_limits(&mut self, limits: Limits) {
        self.limits = limits;
    }
}

impl Controller for Pi {
    #[inline]
    fn step(&mut self, e: f64) -> Result<Step, FuzzyError> {
        check_finite(e)?;
        let de = self.history.error_change(e);
        // Finite inputs can still overflow the products; Limits::apply saturates ±∞ and zeroes NaN.
        let du = self.gains.kp * de + self.gains.ki * e;
        let u_new = self.limits.apply(self.history.u, du);
        Ok(self.history.commit(e, de, u_new))
    }
    fn reset(&mut self) {
        self.history = History::default();
    }
    fn output(&self) -> f64 {
        self.history.u
    }
    fn set_gains(&mut self, gains: Gains) {
        self.gains = gains;
    }
}

/// Either controller behind one type, so a 6-axis controller or a runtime can choose at run time.
// The fuzzy variant carries its rule base and partitions inline (~400 bytes): boxing is not an option
// without `alloc`, and a wasted few hundred bytes per axis is cheaper than indirection in the loop.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisController {
    /// The fuzzy-PI controller.
    FuzzyPi(FuzzyPi<Mamdani>),
    /// The PI baseline.
    Pi(Pi),
}

impl AxisController {
    /// The limits.
    pub fn limits(&self) -> Limits {
        match self {
            AxisController::FuzzyPi(c) => c.limits(),
            AxisController::Pi(c) => c.limits(),
        }
    }
    /// Changes the limits without touching u.
    pub fn set_limits(&mut self, limits: Limits) {
        match self {
            AxisController::FuzzyPi(c) => c.set_limits(limits),
            AxisController::Pi(c) => c.set_limits(limits),
        }
    }
}

impl Controller for AxisController {
    #[inline(always)]
    fn step(&mut self, e: f64) -> Result<Step, FuzzyError> {
        match self {
            AxisController::FuzzyPi(c) => c.step(e),
            AxisController::Pi(c) => c.step(e),
        }
    }
    fn reset(&mut self) {
        match self {
            AxisController::FuzzyPi(c) => c.reset(),
            AxisController::Pi(c) => c.reset(),
        }
    }
    fn output(&self) -> f64 {
        match self {
            AxisController::FuzzyPi(c) => c.output(),
            AxisController::Pi(c) => c.output(),
        }
    }
    fn set_gains(&mut self, gains: Gains) {
        match self {
            AxisController::FuzzyPi(c) => c.set_gains(gains),
            AxisController::Pi(c) => c.set_gains(gains),
        }
    }
}
