//! One axis: the fuzzy-PI (Table I or MacVicar-Whelan rules, singleton or centroid) and the PI.

use fuzzy_pi::{
    AxisController, Controller, Defuzz, FuzzyPi, Gains, Limits, Mamdani, Pi, RuleBase, Step,
    MACVICAR_WHELAN, TABLE_1,
};

use crate::{get, get_ref, guard, opaque, put, read, status_of, write, FpiStatus, FPI_OK};
use crate::{FPI_ERR_INVALID_ARGUMENT, FPI_ERR_NON_FINITE};

/// The paper's Table I, as printed.
pub const FPI_RULES_TABLE_1: u32 = 0;
/// MacVicar-Whelan's diagonal table.
pub const FPI_RULES_MACVICAR_WHELAN: u32 = 1;
/// Singleton defuzzification (the paper's equation 5).
pub const FPI_DEFUZZ_SINGLETON: u32 = 0;
/// Exact centre of area of the clipped output triangles.
pub const FPI_DEFUZZ_CENTROID: u32 = 1;

/// 8-byte words of storage in an `FpiController`.
pub const FPI_CONTROLLER_WORDS: usize = 96;

/// Gains: K_P (applied to de), K_I (applied to e), K_X (output scale of the fuzzy-PI; unused by
/// the PI). The fuzzy-PI normalises ē = clamp(K_I·e), dē = clamp(K_P·de) and steps
/// Δu = K_X·FLC(ē, dē); the PI steps Δu = K_P·de + K_I·e.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpiGains {
    /// K_P.
    pub kp: f64,
    /// K_I.
    pub ki: f64,
    /// K_X.
    pub kx: f64,
}

/// Output limits: |Δu| ≤ `du_max` per step, `u_min` ≤ u ≤ `u_max` (u_min ≤ 0 ≤ u_max).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpiLimits {
    /// Largest step magnitude.
    pub du_max: f64,
    /// Lower output bound.
    pub u_min: f64,
    /// Upper output bound.
    pub u_max: f64,
}

/// One step: e_k = f_d − f_a, de_k = e_k − e_{k−1} (0 on the first step), Δu_k as applied, u_k.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FpiStep {
    /// e_k.
    pub e: f64,
    /// de_k.
    pub de: f64,
    /// Δu_k after the limits.
    pub du: f64,
    /// u_k.
    pub u: f64,
}

impl From<Step> for FpiStep {
    #[inline(always)]
    fn from(s: Step) -> FpiStep {
        FpiStep {
            e: s.e,
            de: s.de,
            du: s.du,
            u: s.u,
        }
    }
}

/// A single-axis controller (fuzzy-PI or PI), caller-allocated; fill it with
/// `fpi_fuzzy_pi_init` or `fpi_pi_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct FpiController {
    tag: u64,
    storage: [u64; FPI_CONTROLLER_WORDS],
}

opaque!(
    FpiController,
    AxisController,
    FPI_CONTROLLER_WORDS,
    0x4650_4943_544c_0001
);

pub(crate) fn gains(g: *const FpiGains) -> Result<Gains, FpiStatus> {
    let g = read(g)?;
    Gains::new(g.kp, g.ki, g.kx).map_err(status_of)
}

pub(crate) fn limits(l: *const FpiLimits) -> Result<Limits, FpiStatus> {
    let l = read(l)?;
    Limits::new(l.du_max, l.u_min, l.u_max).map_err(status_of)
}

pub(crate) fn rules(code: u32) -> Result<RuleBase, FpiStatus> {
    match code {
        FPI_RULES_TABLE_1 => Ok(TABLE_1),
        FPI_RULES_MACVICAR_WHELAN => Ok(MACVICAR_WHELAN),
        _ => Err(FPI_ERR_INVALID_ARGUMENT),
    }
}

pub(crate) fn defuzz(code: u32) -> Result<Defuzz, FpiStatus> {
    match code {
        FPI_DEFUZZ_SINGLETON => Ok(Defuzz::Singleton),
        FPI_DEFUZZ_CENTROID => Ok(Defuzz::Centroid),
        _ => Err(FPI_ERR_INVALID_ARGUMENT),
    }
}

/// Makes `c` a fuzzy-PI at rest (u = 0) with the rule base `rules` (`FPI_RULES_*`), the
/// defuzzifier `defuzz` (`FPI_DEFUZZ_*`), uniform partitions, `gains` and `limits`.
#[no_mangle]
pub extern "C" fn fpi_fuzzy_pi_init(
    c: *mut FpiController,
    rules_code: u32,
    defuzz_code: u32,
    gains_in: *const FpiGains,
    limits_in: *const FpiLimits,
) -> FpiStatus {
    guard(|| {
        let flc = Mamdani::new(rules(rules_code)?, defuzz(defuzz_code)?);
        let ctl = FuzzyPi::new(flc, gains(gains_in)?, limits(limits_in)?);
        put(c, AxisController::FuzzyPi(ctl))
    })
}

/// Makes `c` a PI at rest (u = 0): Δu = K_P·de + K_I·e (`gains.kx` unused).
#[no_mangle]
pub extern "C" fn fpi_pi_init(
    c: *mut FpiController,
    gains_in: *const FpiGains,
    limits_in: *const FpiLimits,
) -> FpiStatus {
    guard(|| {
        put(
            c,
            AxisController::Pi(Pi::new(gains(gains_in)?, limits(limits_in)?)),
        )
    })
}

/// One control period with error `e` = setpoint − measurement; the step is written to `out`.
/// A NaN or infinite `e` returns `FPI_ERR_NON_FINITE` and changes nothing.
#[no_mangle]
pub extern "C" fn fpi_controller_step(
    c: *mut FpiController,
    e: f64,
    out: *mut FpiStep,
) -> FpiStatus {
    guard(|| {
        if out.is_null() {
            return Err(crate::FPI_ERR_NULL);
        }
        let s = get(c)?.step(e).map_err(|_| FPI_ERR_NON_FINITE)?;
        write(out, s.into())?;
        Ok(FPI_OK)
    })
}

/// Forgets the history and the output (u = 0; the next step's de is 0).
#[no_mangle]
pub extern "C" fn fpi_controller_reset(c: *mut FpiController) -> FpiStatus {
    guard(|| {
        get(c)?.reset();
        Ok(FPI_OK)
    })
}

/// The current output u.
#[no_mangle]
pub extern "C" fn fpi_controller_output(c: *const FpiController, u: *mut f64) -> FpiStatus {
    guard(|| {
        write(u, get_ref(c)?.output())?;
        Ok(FPI_OK)
    })
}

/// Changes the gains, keeping u (bumpless).
#[no_mangle]
pub extern "C" fn fpi_controller_set_gains(
    c: *mut FpiController,
    gains_in: *const FpiGains,
) -> FpiStatus {
    guard(|| {
        let g = gains(gains_in)?;
        get(c)?.set_gains(g);
        Ok(FPI_OK)
    })
}

/// Changes the limits, keeping u (the next step is limited by the new ones).
#[no_mangle]
pub extern "C" fn fpi_controller_set_limits(
    c: *mut FpiController,
    limits_in: *const FpiLimits,
) -> FpiStatus {
    guard(|| {
        let l = limits(limits_in)?;
        get(c)?.set_limits(l);
        Ok(FPI_OK)
    })
}

/// The inference alone: the normalised increment FLC(ē, dē) in [−1, 1] for normalised inputs
/// (clamped to [−1, 1]; NaN counts as 0).
#[no_mangle]
pub extern "C" fn fpi_infer(
    rules_code: u32,
    defuzz_code: u32,
    e_norm: f64,
    de_norm: f64,
    out: *mut f64,
) -> FpiStatus {
    use fuzzy_pi::Flc;
    guard(|| {
        let flc = Mamdani::new(rules(rules_code)?, defuzz(defuzz_code)?);
        write(out, flc.infer(e_norm, de_norm))?;
        Ok(FPI_OK)
    })
}
