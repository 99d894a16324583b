//! The wrench controller's state in the `control` task: the 6-axis controller, its last step
//! (the correction the `command` task applies) and the gain schedule that sets its gains.

use fuzzy_pi::{WrenchController, WrenchStep};

use super::schedule::Adaptive;
use crate::cell::Pose;
use crate::record::{Event, Mode};

/// The controller and what it last produced.
pub(super) struct Control {
    controller: WrenchController,
    last_step: WrenchStep,
    adapt: Option<Adaptive>,
}

/// The controller's state before a step, to undo a move-and-wait step not worth making.
#[derive(Clone, Copy)]
pub(super) struct Checkpoint {
    controller: WrenchController,
    last_step: WrenchStep,
}

impl Control {
    pub(super) fn new(controller: WrenchController, adapt: Option<Adaptive>) -> Self {
        Control {
            controller,
            last_step: WrenchStep::default(),
            adapt,
        }
    }

    /// The correction in the tool frame (mm along x y z, degrees about them).
    pub(super) fn correction(&self) -> &[f64; 6] {
        &self.last_step.correction
    }

    /// The last step's per-axis internals.
    pub(super) fn last_step(&self) -> &WrenchStep {
        &self.last_step
    }

    /// The gain schedule, if it runs.
    pub(super) fn schedule(&self) -> Option<&Adaptive> {
        self.adapt.as_ref()
    }

    /// The first touch and the stiffness estimator ([`Adaptive::observe`]); the force of a first
    /// touch.
    pub(super) fn observe(
        &mut self,
        mode: Mode,
        path_guarded: bool,
        measured: impl FnOnce() -> Pose,
        f: &[f64; 6],
    ) -> Option<f64> {
        let a = self.adapt.as_mut()?;
        a.observe(mode, path_guarded, &measured(), f)
    }

    /// Contact declared: the controller starts from a clean state; without a first touch the
    /// schedule counts the displacement from `measured`.
    pub(super) fn reset(&mut self, measured: impl FnOnce() -> Pose) {
        self.controller.reset();
        if let Some(a) = self.adapt.as_mut() {
            a.touch_if_none(measured());
        }
    }

    /// One controller step on the filtered wrench `f`, with the gains scheduled from k̂ and the
    /// guard; the schedule's events, in order (a gain back-off, then a new schedule point).
    pub(super) fn step(&mut self, f: &[f64; 6], mut event: impl FnMut(Event)) {
        if let Some(a) = self.adapt.as_mut() {
            let s = a.schedule(f, &mut self.controller);
            if let Some(factor) = s.backoff {
                event(Event::GainBackoff { factor });
            }
            if let Some(e) = s.schedule {
                event(e);
            }
        }
        // The conditioner only ever holds finite values, so the controller cannot reject them.
        if let Ok(s) = self.controller.step(f) {
            self.last_step = s;
        }
    }

    /// The state to go back to if the step about to be made is undone.
    pub(super) fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            controller: self.controller,
            last_step: self.last_step,
        }
    }

    /// Undoes the steps made since `c`.
    pub(super) fn restore(&mut self, c: Checkpoint) {
        self.controller = c.controller;
        self.last_step = c.last_step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ControllerKind, LoopConfig};

    fn fz(n: f64) -> [f64; 6] {
        [0.0, 0.0, n, 0.0, 0.0, 0.0]
    }

    fn control_for(cfg: &LoopConfig) -> Control {
        Control::new(
            super::super::build_controller(cfg).expect("controller"),
            None,
        )
    }

    /// The PI law on the force axis, written here from its definition (incremental: Δu =
    /// Kp·Δe + Ki·e with Δe = 0 on the first step, u = Σ Δu): a force below the setpoint moves the
    /// correction by exactly that, twice; a force on the setpoint then moves it by Kp·Δe only.
    #[test]
    fn a_pi_step_is_the_incremental_law_on_the_error() {
        let mut cfg = LoopConfig::default();
        cfg.controller.kind = ControllerKind::Pi;
        cfg.controller.du_max_mm = 1e3;
        cfg.controller.u_max_mm = 1e3;
        cfg.controller.deadband = [0.0; 6];
        let g = cfg.controller.pi.force;
        let sp = cfg.controller.setpoint[2];
        let mut c = control_for(&cfg);
        let mut events = Vec::new();
        c.step(&fz(0.0), |e| events.push(e));
        let u1 = g.ki * sp;
        assert!(
            (c.correction()[2] - u1).abs() < 1e-12,
            "{:?}",
            c.correction()
        );
        c.step(&fz(0.0), |e| events.push(e));
        let u2 = u1 + g.ki * sp;
        assert!(
            (c.correction()[2] - u2).abs() < 1e-12,
            "{:?}",
            c.correction()
        );
        c.step(&fz(sp), |e| events.push(e));
        let u3 = u2 + g.kp * (0.0 - sp);
        assert!(
            (c.correction()[2] - u3).abs() < 1e-12,
            "{:?}",
            c.correction()
        );
        // Unselected axes do not move; no schedule, no events.
        assert_eq!(c.correction()[0], 0.0);
        assert!(events.is_empty());
    }

    #[test]
    fn a_checkpoint_undoes_a_step_and_a_reset_clears_the_correction() {
        let cfg = LoopConfig::default();
        let mut c = control_for(&cfg);
        c.step(&fz(0.0), |_| {});
        let before = *c.correction();
        let cp = c.checkpoint();
        c.step(&fz(0.0), |_| {});
        assert_ne!(*c.correction(), before);
        c.restore(cp);
        assert_eq!(*c.correction(), before);
        c.reset(Pose::identity);
        let mut cfg0 = cfg.clone();
        cfg0.controller.deadband = [0.0; 6];
        let mut c = control_for(&cfg0);
        c.step(&fz(0.0), |_| {});
        assert_ne!(c.correction()[2], 0.0);
        c.reset(Pose::identity);
        c.step(&fz(cfg0.controller.setpoint[2]), |_| {});
        assert_eq!(c.correction()[2], 0.0);
    }
}
