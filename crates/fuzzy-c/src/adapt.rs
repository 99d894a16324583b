//! Adapting to the contact: the online stiffness estimate, the gain schedule and the oscillation
//! guard.

use fuzzy_pi::{GainSchedule, Gains, Mamdani, OscillationGuard, StiffnessEstimator};

use crate::controller::{defuzz, gains, rules, FpiGains};
use crate::{get, get_ref, guard, opaque, put, read, write, FpiStatus, FPI_NOT_READY, FPI_OK};
use crate::{FPI_ERR_INVALID_ARGUMENT, FPI_ERR_NON_FINITE};

/// 8-byte words of storage in an `FpiStiffnessEstimator`.
pub const FPI_STIFFNESS_WORDS: usize = 16;
/// 8-byte words of storage in an `FpiOscillationGuard`.
pub const FPI_GUARD_WORDS: usize = 16;

/// Recursive least squares of f = k·x + b, caller-allocated; fill it with
/// `fpi_stiffness_init`. Units are the caller's (N and m give N/m).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct FpiStiffnessEstimator {
    tag: u64,
    storage: [u64; FPI_STIFFNESS_WORDS],
}

opaque!(
    FpiStiffnessEstimator,
    StiffnessEstimator,
    FPI_STIFFNESS_WORDS,
    0x4650_4953_5446_0001
);

/// Halves the gain factor when the error changes sign too often, caller-allocated; fill it with
/// `fpi_guard_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct FpiOscillationGuard {
    tag: u64,
    storage: [u64; FPI_GUARD_WORDS],
}

opaque!(
    FpiOscillationGuard,
    OscillationGuard,
    FPI_GUARD_WORDS,
    0x4650_4947_5244_0001
);

/// The gain schedule: the loop's crossover is kept `phase_margin_rad` below the delay's phase
/// limit, and the loop gain per step (g·k) at most `max_step_gain`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpiGainSchedule {
    /// Phase margin to keep (rad).
    pub phase_margin_rad: f64,
    /// Largest loop gain per step.
    pub max_step_gain: f64,
}

/// Makes `s` an estimator with forgetting factor `lambda` in (0, 1] and prior stiffness `k0`.
#[no_mangle]
pub extern "C" fn fpi_stiffness_init(
    s: *mut FpiStiffnessEstimator,
    lambda: f64,
    k0: f64,
) -> FpiStatus {
    guard(|| {
        if !(lambda > 0.0 && lambda <= 1.0 && k0.is_finite()) {
            return Err(FPI_ERR_INVALID_ARGUMENT);
        }
        put(s, StiffnessEstimator::new(lambda, k0))
    })
}

/// Adds one sample: position `x` and force `f`. A NaN or infinite one returns
/// `FPI_ERR_NON_FINITE` and changes nothing.
#[no_mangle]
pub extern "C" fn fpi_stiffness_update(s: *mut FpiStiffnessEstimator, x: f64, f: f64) -> FpiStatus {
    guard(|| {
        let est = get(s)?;
        if !(x.is_finite() && f.is_finite()) {
            return Err(FPI_ERR_NON_FINITE);
        }
        est.update(x, f);
        Ok(FPI_OK)
    })
}

/// The current estimate k (the prior until samples move it).
#[no_mangle]
pub extern "C" fn fpi_stiffness_value(s: *const FpiStiffnessEstimator, k: *mut f64) -> FpiStatus {
    guard(|| {
        write(k, get_ref(s)?.stiffness())?;
        Ok(FPI_OK)
    })
}

/// The estimate once it is trustworthy: at least `min_samples` samples whose forces span at least
/// `min_force_span`; `FPI_NOT_READY` (and `*k` untouched) before.
#[no_mangle]
pub extern "C" fn fpi_stiffness_estimate(
    s: *const FpiStiffnessEstimator,
    min_force_span: f64,
    min_samples: u32,
    k: *mut f64,
) -> FpiStatus {
    guard(|| match get_ref(s)?.estimate(min_force_span, min_samples) {
        Some(v) => {
            write(k, v)?;
            Ok(FPI_OK)
        }
        None => {
            if k.is_null() {
                return Err(crate::FPI_ERR_NULL);
            }
            Ok(FPI_NOT_READY)
        }
    })
}

/// Samples taken so far.
#[no_mangle]
pub extern "C" fn fpi_stiffness_samples(s: *const FpiStiffnessEstimator, n: *mut u32) -> FpiStatus {
    guard(|| {
        write(n, get_ref(s)?.samples())?;
        Ok(FPI_OK)
    })
}

/// The integral gain per step g (output unit per force unit) for contact stiffness `k`, control
/// period `period_s` and loop delay `delay_s`; 0 for a k that is not finite and positive.
#[no_mangle]
pub extern "C" fn fpi_schedule_step_gain(
    schedule: *const FpiGainSchedule,
    k: f64,
    period_s: f64,
    delay_s: f64,
    g: *mut f64,
) -> FpiStatus {
    guard(|| {
        let s = schedule_of(schedule)?;
        write(g, s.step_gain(k, period_s, delay_s))?;
        Ok(FPI_OK)
    })
}

fn schedule_of(s: *const FpiGainSchedule) -> Result<GainSchedule, FpiStatus> {
    let s = read(s)?;
    Ok(GainSchedule {
        phase_margin_rad: s.phase_margin_rad,
        max_step_gain: s.max_step_gain,
    })
}

fn to_c(g: Gains) -> FpiGains {
    FpiGains {
        kp: g.kp,
        ki: g.ki,
        kx: g.kx,
    }
}

/// The fuzzy-PI's gains for step gain `g`: K_X = g/(K_I·s0) with `s0` the surface's slope at the
/// origin (`fpi_origin_slope`); K_P and K_I from `base`.
#[no_mangle]
pub extern "C" fn fpi_schedule_fuzzy_gains(
    g: f64,
    base: *const FpiGains,
    s0: f64,
    out: *mut FpiGains,
) -> FpiStatus {
    guard(|| {
        let b = gains(base)?;
        write(out, to_c(GainSchedule::fuzzy_gains(g, b, s0)))?;
        Ok(FPI_OK)
    })
}

/// The PI's gains for step gain `g` at stiffness `k`: K_I = g, K_P scaled with it and bounded by
/// `max_step_gain / k`.
#[no_mangle]
pub extern "C" fn fpi_schedule_pi_gains(
    schedule: *const FpiGainSchedule,
    g: f64,
    k: f64,
    base: *const FpiGains,
    out: *mut FpiGains,
) -> FpiStatus {
    guard(|| {
        let s = schedule_of(schedule)?;
        let b = gains(base)?;
        write(out, to_c(s.pi_gains(g, k, b)))?;
        Ok(FPI_OK)
    })
}

/// The slope of a control surface at the origin (dFLC/dē at ē = dē = 0).
#[no_mangle]
pub extern "C" fn fpi_origin_slope(rules_code: u32, defuzz_code: u32, out: *mut f64) -> FpiStatus {
    guard(|| {
        let flc = Mamdani::new(rules(rules_code)?, defuzz(defuzz_code)?);
        write(out, fuzzy_pi::adapt::origin_slope(&flc))?;
        Ok(FPI_OK)
    })
}

/// Makes `g` a guard: errors within ±`hysteresis` have no sign; `max_flips` (2…8) sign changes
/// within `window` steps halve the factor, down to `min_factor` (0…1).
#[no_mangle]
pub extern "C" fn fpi_guard_init(
    g: *mut FpiOscillationGuard,
    hysteresis: f64,
    window: u32,
    max_flips: u32,
    min_factor: f64,
) -> FpiStatus {
    guard(|| {
        if !hysteresis.is_finite()
            || !(0.0..=1.0).contains(&min_factor)
            || !(2..=8).contains(&max_flips)
        {
            return Err(FPI_ERR_INVALID_ARGUMENT);
        }
        put(
            g,
            OscillationGuard::new(hysteresis, window, max_flips, min_factor),
        )
    })
}

/// One step with error `e`: `*backed_off` is 1 when the factor was just halved, else 0;
/// `*factor` is the factor now in force.
#[no_mangle]
pub extern "C" fn fpi_guard_update(
    g: *mut FpiOscillationGuard,
    e: f64,
    backed_off: *mut i32,
    factor: *mut f64,
) -> FpiStatus {
    guard(|| {
        if backed_off.is_null() || factor.is_null() {
            return Err(crate::FPI_ERR_NULL);
        }
        if !e.is_finite() {
            return Err(FPI_ERR_NON_FINITE);
        }
        let guard = get(g)?;
        let b = guard.update(e);
        write(backed_off, i32::from(b.is_some()))?;
        write(factor, guard.factor())?;
        Ok(FPI_OK)
    })
}
