//! F/T sensor conditioning: gravity and payload compensation, tare, sign, low-pass.

use ft_conditioning::{Conditioner, ConditioningError, Orientation, ToolLoad};

use crate::{get, get_ref, guard, opaque, put, read, read_array, write, write_array};
use crate::{FpiStatus, FPI_OK};
use crate::{FPI_ERR_INVALID_ARGUMENT, FPI_ERR_INVALID_ORIENTATION, FPI_ERR_NON_FINITE};

/// 8-byte words of storage in an `FpiConditioner`.
pub const FPI_CONDITIONER_WORDS: usize = 128;

/// The tool (and held payload) the sensor carries.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpiToolLoad {
    /// Mass (kg), ≥ 0.
    pub mass_kg: f64,
    /// Centre of mass in the sensor frame (m).
    pub com_m: [f64; 3],
}

/// The conditioning chain, caller-allocated; fill it with `fpi_conditioner_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct FpiConditioner {
    tag: u64,
    storage: [u64; FPI_CONDITIONER_WORDS],
}

opaque!(
    FpiConditioner,
    Conditioner,
    FPI_CONDITIONER_WORDS,
    0x4650_4943_4f4e_0001
);

fn status(e: ConditioningError) -> FpiStatus {
    match e {
        ConditioningError::NonFiniteSample { .. } => FPI_ERR_NON_FINITE,
        ConditioningError::InvalidOrientation { .. } => FPI_ERR_INVALID_ORIENTATION,
        _ => FPI_ERR_INVALID_ARGUMENT,
    }
}

fn tool(t: *const FpiToolLoad) -> Result<ToolLoad, FpiStatus> {
    let t = read(t)?;
    ToolLoad::new(t.mass_kg, t.com_m).map_err(status)
}

fn orientation(q: *const f64) -> Result<Orientation, FpiStatus> {
    let [w, x, y, z] = read_array::<4>(q)?;
    Orientation::new(w, x, y, z).map_err(status)
}

/// Makes `c` a chain for `tool`, with zero bias and a `lowpass_hz` Butterworth cut-off for
/// samples at `sample_hz` (a cut-off above 0.45·`sample_hz` is lowered to it). No tare runs until
/// `fpi_conditioner_tare`.
#[no_mangle]
pub extern "C" fn fpi_conditioner_init(
    c: *mut FpiConditioner,
    tool_in: *const FpiToolLoad,
    lowpass_hz: f64,
    sample_hz: f64,
) -> FpiStatus {
    guard(|| {
        put(
            c,
            Conditioner::new(tool(tool_in)?, lowpass_hz, sample_hz).map_err(status)?,
        )
    })
}

/// Starts a tare over the next `samples` samples (at least 1); the bias in use stays until it
/// completes. Hold the tool still and out of contact meanwhile.
#[no_mangle]
pub extern "C" fn fpi_conditioner_tare(c: *mut FpiConditioner, samples: u32) -> FpiStatus {
    guard(|| {
        get(c)?.tare(samples);
        Ok(FPI_OK)
    })
}

/// `*taring` = 1 while a tare is collecting samples, else 0.
#[no_mangle]
pub extern "C" fn fpi_conditioner_taring(c: *const FpiConditioner, taring: *mut i32) -> FpiStatus {
    guard(|| {
        write(taring, i32::from(get_ref(c)?.taring()))?;
        Ok(FPI_OK)
    })
}

/// Conditions one raw sample `raw[6]` (the sensor's reading: Fx Fy Fz in N, Mx My Mz in N·m,
/// sensor frame) taken at orientation `q_wxyz[4]` (the sensor frame in the base frame); the
/// filtered contact wrench (what the tool applies to its environment) is written to
/// `filtered[6]`. A NaN or infinite sample returns `FPI_ERR_NON_FINITE`, a quaternion whose norm
/// is not 1 (within 1e-6) `FPI_ERR_INVALID_ORIENTATION`; either changes nothing.
#[no_mangle]
pub extern "C" fn fpi_conditioner_push(
    c: *mut FpiConditioner,
    raw: *const f64,
    q_wxyz: *const f64,
    filtered: *mut f64,
) -> FpiStatus {
    guard(|| {
        if filtered.is_null() {
            return Err(crate::FPI_ERR_NULL);
        }
        let r = read_array::<6>(raw)?;
        let q = orientation(q_wxyz)?;
        let f = get(c)?.push(&r, &q).map_err(status)?;
        write_array(filtered, f)?;
        Ok(FPI_OK)
    })
}

/// Changes the tool load (a part was picked up: add its mass and move the centre of mass).
#[no_mangle]
pub extern "C" fn fpi_conditioner_set_tool(
    c: *mut FpiConditioner,
    tool_in: *const FpiToolLoad,
) -> FpiStatus {
    guard(|| {
        let t = tool(tool_in)?;
        get(c)?.set_tool(t).map_err(status)?;
        Ok(FPI_OK)
    })
}

/// The bias in use (external-load convention, after gravity compensation).
#[no_mangle]
pub extern "C" fn fpi_conditioner_bias(c: *const FpiConditioner, bias: *mut f64) -> FpiStatus {
    guard(|| {
        write_array(bias, get_ref(c)?.bias())?;
        Ok(FPI_OK)
    })
}

/// The last contact wrench before the low-pass.
#[no_mangle]
pub extern "C" fn fpi_conditioner_contact(
    c: *const FpiConditioner,
    contact: *mut f64,
) -> FpiStatus {
    guard(|| {
        write_array(contact, get_ref(c)?.contact())?;
        Ok(FPI_OK)
    })
}

/// The load `tool` puts on the sensor at orientation `q_wxyz[4]` (external-load convention).
#[no_mangle]
pub extern "C" fn fpi_gravity_wrench(
    tool_in: *const FpiToolLoad,
    q_wxyz: *const f64,
    wrench: *mut f64,
) -> FpiStatus {
    guard(|| {
        let t = tool(tool_in)?;
        let q = orientation(q_wxyz)?;
        write_array(wrench, t.gravity_wrench(&q))?;
        Ok(FPI_OK)
    })
}
