//! Six axes with a selection vector, setpoints and deadbands.

use fuzzy_pi::{AxisConfig, AxisController, Controller, WrenchController, WrenchStep, AXES};

use crate::controller::{gains, limits, FpiController, FpiGains, FpiLimits, FpiStep};
use crate::{get, get_ref, guard, opaque, put, read, status_of, FpiStatus, FPI_OK};
use crate::{FPI_ERR_AXIS_OUT_OF_RANGE, FPI_ERR_INVALID_ARGUMENT, FPI_ERR_NULL};

/// Number of wrench axes: Fx Fy Fz (N) then Mx My Mz (N·m).
pub const FPI_AXES: usize = 6;

/// 8-byte words of storage in an `FpiWrench`.
pub const FPI_WRENCH_WORDS: usize = 640;

/// One axis's configuration.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpiAxisConfig {
    /// Non-zero: this axis is force-controlled (the selection vector); unselected axes output 0.
    pub selected: u8,
    /// f_d: desired force (N) or torque (N·m).
    pub setpoint: f64,
    /// |e| ≤ deadband counts as 0; larger errors are reduced by it (≥ 0).
    pub deadband: f64,
}

/// The result of one 6-axis step.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FpiWrenchStep {
    /// Per axis (zeros for unselected axes).
    pub axes: [FpiStep; FPI_AXES],
    /// The correction per axis, in the gains' output unit: mm along x y z, degrees about x y z
    /// with gains in mm/N and deg/(N·m).
    pub correction: [f64; FPI_AXES],
}

/// The 6-axis wrench controller, caller-allocated; fill it with `fpi_wrench_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct FpiWrench {
    tag: u64,
    storage: [u64; FPI_WRENCH_WORDS],
}

opaque!(
    FpiWrench,
    WrenchController<AxisController>,
    FPI_WRENCH_WORDS,
    0x4650_4957_524e_0001
);

fn axis_config(c: *const FpiAxisConfig) -> Result<AxisConfig, FpiStatus> {
    let c = read(c)?;
    if !c.setpoint.is_finite() || !c.deadband.is_finite() || c.deadband < 0.0 {
        return Err(FPI_ERR_INVALID_ARGUMENT);
    }
    Ok(AxisConfig {
        selected: c.selected != 0,
        setpoint: c.setpoint,
        deadband: c.deadband,
    })
}

/// Makes `w` a wrench controller from six initialised axis controllers `axes[6]` (copied: each
/// keeps its history) and their configurations `config[6]`.
#[no_mangle]
pub extern "C" fn fpi_wrench_init(
    w: *mut FpiWrench,
    axes: *const FpiController,
    config: *const FpiAxisConfig,
) -> FpiStatus {
    guard(|| {
        if axes.is_null() || config.is_null() {
            return Err(FPI_ERR_NULL);
        }
        // Pointer arithmetic within the caller's arrays of six (the ABI contract).
        let mut ctl = [*get_ref(axes)?; AXES];
        let mut cfg = [axis_config(config)?; AXES];
        for i in 1..AXES {
            ctl[i] = *get_ref(axes.wrapping_add(i))?;
            cfg[i] = axis_config(config.wrapping_add(i))?;
        }
        put(w, WrenchController::new(ctl, cfg))
    })
}

// `FpiWrenchStep` and `FpiStep` are laid out as `WrenchStep` and `Step` are in this build
// (checked here at compile time, field by field), so the controller writes its step straight
// into the caller's struct instead of through a copy.
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    use fuzzy_pi::Step;
    assert!(size_of::<FpiStep>() == size_of::<Step>());
    assert!(offset_of!(FpiStep, e) == offset_of!(Step, e));
    assert!(offset_of!(FpiStep, de) == offset_of!(Step, de));
    assert!(offset_of!(FpiStep, du) == offset_of!(Step, du));
    assert!(offset_of!(FpiStep, u) == offset_of!(Step, u));
    assert!(size_of::<FpiWrenchStep>() == size_of::<WrenchStep>());
    assert!(offset_of!(FpiWrenchStep, axes) == offset_of!(WrenchStep, axes));
    assert!(offset_of!(FpiWrenchStep, correction) == offset_of!(WrenchStep, correction));
    assert!(align_of::<FpiWrenchStep>() == align_of::<WrenchStep>());
};

/// One control period on the measured (conditioned) wrench `measured[6]`; the step is written to
/// `out`. All six values are checked first: a NaN or infinite one returns `FPI_ERR_NON_FINITE` and
/// changes nothing (neither the controller nor `out`).
#[no_mangle]
pub extern "C" fn fpi_wrench_step(
    w: *mut FpiWrench,
    measured: *const f64,
    out: *mut FpiWrenchStep,
) -> FpiStatus {
    guard(|| {
        if out.is_null() || measured.is_null() {
            return Err(FPI_ERR_NULL);
        }
        let ctl = get(w)?;
        // SAFETY: `measured` points to six doubles and `out` to an FpiWrenchStep the caller owns
        // (the ABI contract; both non-null); FpiWrenchStep has WrenchStep's layout (asserted
        // above) and every bit pattern is a valid value of both.
        let (m, o) = unsafe {
            (
                &*measured.cast::<[f64; FPI_AXES]>(),
                &mut *out.cast::<WrenchStep>(),
            )
        };
        ctl.step_into(m, o).map_err(status_of)?;
        Ok(FPI_OK)
    })
}

fn axis_index(axis: u32) -> Result<usize, FpiStatus> {
    let a = axis as usize;
    if a < AXES {
        Ok(a)
    } else {
        Err(FPI_ERR_AXIS_OUT_OF_RANGE)
    }
}

/// Reconfigures one axis (0 = Fx … 5 = Mz); its controller's history is kept.
#[no_mangle]
pub extern "C" fn fpi_wrench_set_axis(
    w: *mut FpiWrench,
    axis: u32,
    config: *const FpiAxisConfig,
) -> FpiStatus {
    guard(|| {
        let a = axis_index(axis)?;
        let c = axis_config(config)?;
        get(w)?.set_axis(a, c).map_err(status_of)?;
        Ok(FPI_OK)
    })
}

/// Changes one axis's gains, keeping its u (bumpless).
#[no_mangle]
pub extern "C" fn fpi_wrench_set_gains(
    w: *mut FpiWrench,
    axis: u32,
    gains_in: *const FpiGains,
) -> FpiStatus {
    guard(|| {
        let a = axis_index(axis)?;
        let g = gains(gains_in)?;
        get(w)?.axis_mut(a).map_err(status_of)?.set_gains(g);
        Ok(FPI_OK)
    })
}

/// Changes one axis's limits, keeping its u.
#[no_mangle]
pub extern "C" fn fpi_wrench_set_limits(
    w: *mut FpiWrench,
    axis: u32,
    limits_in: *const FpiLimits,
) -> FpiStatus {
    guard(|| {
        let a = axis_index(axis)?;
        let l = limits(limits_in)?;
        get(w)?.axis_mut(a).map_err(status_of)?.set_limits(l);
        Ok(FPI_OK)
    })
}

/// Resets every axis (u = 0, the next de = 0).
#[no_mangle]
pub extern "C" fn fpi_wrench_reset(w: *mut FpiWrench) -> FpiStatus {
    guard(|| {
        get(w)?.reset();
        Ok(FPI_OK)
    })
}
