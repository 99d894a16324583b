//! The 6-axis wrench controller: one single-axis controller per wrench component.

use crate::controller::{AxisController, Controller, Step};
use crate::error::{FuzzyError, Signal};

/// Number of wrench axes: Fx Fy Fz (N) then Mx My Mz (N·m).
pub const AXES: usize = 6;

/// Per-axis configuration of a [`WrenchController`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisConfig {
    /// Whether this axis is force-controlled (the selection vector). Unselected axes output 0.
    pub selected: bool,
    /// Desired force (N) or torque (N·m), f_d.
    pub setpoint: f64,
    /// Errors with |e| ≤ deadband count as 0; larger errors are reduced by the deadband, so the error
    /// stays continuous: e' = sign(e)·(|e| − deadband).
    pub deadband: f64,
}

impl AxisConfig {
    /// A disabled axis.
    pub const OFF: AxisConfig = AxisConfig {
        selected: false,
        setpoint: 0.0,
        deadband: 0.0,
    };

    /// A selected axis holding `setpoint`.
    pub const fn hold(setpoint: f64, deadband: f64) -> AxisConfig {
        AxisConfig {
            selected: true,
            setpoint,
            deadband,
        }
    }
}

/// The result of one 6-axis step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WrenchStep {
    /// Per-axis controller internals (all zero for unselected axes).
    pub axes: [Step; AXES],
    /// Displacement correction: translation in mm along x y z (from Fx Fy Fz), rotation in degrees
    /// about x y z (from Mx My Mz). Positive moves the TCP along/about +axis.
    pub correction: [f64; AXES],
}

/// Six controllers, a selection vector, per-axis setpoints and deadbands.
///
/// Units are those the gains give: with gains in mm per N (forces) and degrees per N·m (torques)
/// the output is mm and degrees, as a robot controller expects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchController<C: Controller = AxisController> {
    axes: [C; AXES],
    config: [AxisConfig; AXES],
}

impl<C: Controller> WrenchController<C> {
    /// Builds the controller from six axis controllers and their configuration.
    pub const fn new(axes: [C; AXES], config: [AxisConfig; AXES]) -> Self {
        WrenchController { axes, config }
    }

    /// Per-axis configuration.
    pub fn config(&self) -> &[AxisConfig; AXES] {
        &self.config
    }

    /// Changes one axis' configuration. Deselecting an axis resets its controller (its correction
    /// drops to 0 on the next step).
    pub fn set_axis(&mut self, axis: usize, config: AxisConfig) -> Result<(), FuzzyError> {
        let slot = self
            .config
            .get_mut(axis)
            .ok_or(FuzzyError::AxisOutOfRange { axis })?;
        if slot.selected && !config.selected {
            if let Some(c) = self.axes.get_mut(axis) {
                c.reset();
            }
        }
        *slot = config;
        Ok(())
    }

    /// The axis controllers.
    pub fn axes(&self) -> &[C; AXES] {
        &self.axes
    }

    /// Mutable access to one axis controller (e.g. to change gains bumplessly).
    pub fn axis_mut(&mut self, axis: usize) -> Result<&mut C, FuzzyError> {
        self.axes
            .get_mut(axis)
            .ok_or(FuzzyError::AxisOutOfRange { axis })
    }

    /// Resets all six controllers.
    pub fn reset(&mut self) {
        for c in &mut self.axes {
            c.reset();
        }
    }

    /// One control period on the measured wrench f_a (sensor frame, after conditioning).
    ///
    /// All six values are checked before any state changes: a NaN/∞ on any axis returns
    /// [`FuzzyError::NonFinite`] with that axis and leaves every controller untouched.
    #[inline]
    pub fn step(&mut self, measured: &[f64; AXES]) -> Result<WrenchStep, FuzzyError> {
        let mut out = WrenchStep::default();
        self.step_into(measured, &mut out)?;
        Ok(out)
    }

    /// [`step`](Self::step) writing into `out` (every field is written: unselected axes get
    /// zeros), for a loop that keeps one `WrenchStep` and would otherwise copy ~300 bytes out
    /// of every call. On an error `out` is left unchanged, as is the controller.
    #[inline]
    pub fn step_into(
        &mut self,
        measured: &[f64; AXES],
        out: &mut WrenchStep,
    ) -> Result<(), FuzzyError> {
        for (i, &v) in measured.iter().enumerate() {
            if !v.is_finite() {
                return Err(FuzzyError::NonFinite {
                    signal: Signal::WrenchAxis(i as u8),
                    value: v,
                });
            }
        }
        // Zipped iterators: no index, so no bounds checks in the loop.
        let slots = out.axes.iter_mut().zip(out.correction.iter_mut());
        let inputs = self.config.iter().zip(measured);
        for ((axis, (&cfg, &f_a)), (step, correction)) in
            self.axes.iter_mut().zip(inputs).zip(slots)
        {
            if !cfg.selected {
                *step = Step::default();
                *correction = 0.0;
                continue;
            }
            let raw = cfg.setpoint - f_a;
            let e = if raw.abs() <= cfg.deadband {
                0.0
            } else {
                raw - cfg.deadband.copysign(raw)
            };
            // Finite setpoint minus finite measurement may overflow to ±∞; saturate it.
            let e = e.clamp(f64::MIN, f64::MAX);
            let s = axis.step(e)?;
            *step = s;
            *correction = s.u;
        }
        Ok(())
    }
}
