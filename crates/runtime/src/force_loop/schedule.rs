//! The gain schedule's state ([`fuzzy_pi::adapt`]): the first touch on the controlled axis, the
//! stiffness k̂ estimated from (displacement, force) after it, the gains and the per-step
//! correction limit scheduled from k̂, and the oscillation guard. Part of the `control` task.

use fuzzy_pi::{
    adapt::{GainSchedule, OscillationGuard, StiffnessEstimator},
    Controller as _, Gains, Limits, Mamdani, WrenchController,
};
use nalgebra::Vector3;

use super::Strategy;
use crate::cell::{LinkInfo, Pose};
use crate::config::{ControllerKind, LoopConfig};
use crate::record::{Event, Mode};

/// The schedule for one controlled force axis.
pub(super) struct Adaptive {
    axis: usize,
    /// The axis's force setpoint (N) and the axes the controller drives.
    setpoint_n: f64,
    selection: [bool; 6],
    /// |F| on the axis above which a guarded move has touched (N).
    touch_level_n: f64,
    forgetting: f64,
    est: StiffnessEstimator,
    guard: OscillationGuard,
    sched: GainSchedule,
    base: Gains,
    /// The fuzzy surface's slope at the origin (fuzzy-PI), `None` for PI.
    fuzzy_slope: Option<f64>,
    /// Stiffness bounds (N/mm): the prior is the stiffest contact expected.
    k_prior: f64,
    k_min: f64,
    min_span_n: f64,
    period_s: f64,
    delay_s: f64,
    /// The configured per-step correction limit (mm), and what bounds it by k̂: the correction
    /// never moves into the contact faster than ΔF / (k̂·τ).
    du_max_mm: f64,
    step_s: f64,
    reaction_s: f64,
    max_excess_n: f64,
    touch: Option<Pose>,
    logged: Option<(f64, bool)>,
}

/// What a scheduling step has to report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Scheduled {
    /// The oscillation guard backed the gains off to this factor.
    pub backoff: Option<f64>,
    /// k̂ changed by more than a quarter, or became measured: the schedule's new point.
    pub schedule: Option<Event>,
}

impl Adaptive {
    /// The gain schedule for this link, if enabled and a force axis is controlled.
    pub(super) fn for_link(
        cfg: &LoopConfig,
        link: &LinkInfo,
        strategy: Strategy,
        ctrl_dt_s: f64,
    ) -> Option<Adaptive> {
        let a = &cfg.adapt;
        if !a.enabled {
            return None;
        }
        let c = &cfg.controller;
        let axis = (0..3).find(|&i| c.selection[i])?;
        let base = match c.kind {
            ControllerKind::FuzzyPi => c.fuzzy_pi.force,
            ControllerKind::Pi => c.pi.force,
        };
        let base = Gains::new(base.kp, base.ki, base.kx).ok()?;
        let (period_s, delay_s) = match strategy {
            // Transport, lag, the command hold and the low-pass, plus half a controller step.
            Strategy::Stream => (
                ctrl_dt_s,
                link.latency_s
                    + 0.5 * link.command_period_s.max(ctrl_dt_s)
                    + crate::approach::filter_delay_s(cfg)
                    + 0.5 * ctrl_dt_s,
            ),
            // Each step acts on the force measured after the previous move has settled.
            Strategy::MoveAndWait => (link.latency_s, 0.0),
        };
        let guard_window = ((a.guard_window_s / period_s).ceil() as u32).max(a.guard_flips * 2);
        let step_s = match strategy {
            Strategy::Stream => ctrl_dt_s,
            Strategy::MoveAndWait => link.latency_s,
        };
        let k_prior = crate::approach::k_eff_max_n_per_m(cfg) * 1e-3;
        let sp = c.setpoint[axis];
        Some(Adaptive {
            axis,
            setpoint_n: sp,
            selection: c.selection,
            touch_level_n: if sp != 0.0 {
                0.1 * sp.abs()
            } else {
                cfg.contact.threshold_n
            },
            forgetting: a.forgetting,
            est: StiffnessEstimator::new(a.forgetting, k_prior),
            guard: OscillationGuard::new(
                crate::metrics::settling_band(sp),
                guard_window,
                a.guard_flips,
                1.0 / 16.0,
            ),
            sched: GainSchedule {
                phase_margin_rad: a.phase_margin_deg.to_radians(),
                max_step_gain: a.max_step_gain,
            },
            base,
            fuzzy_slope: (c.kind == ControllerKind::FuzzyPi).then(|| {
                fuzzy_pi::adapt::origin_slope(&Mamdani::new(c.rules.rules(), c.defuzz.defuzz()))
            }),
            k_prior,
            k_min: (a.k_min_n_per_m * 1e-3).min(k_prior),
            min_span_n: a.min_force_span_n,
            period_s,
            delay_s,
            du_max_mm: c.du_max_mm * (step_s / ctrl_dt_s).max(1.0),
            step_s,
            reaction_s: crate::approach::reaction_s(cfg, link),
            max_excess_n: cfg.approach.max_excess_n,
            touch: None,
            logged: None,
        })
    }

    /// (k̂ in N/mm, whether it is measured).
    pub(super) fn stiffness(&self) -> (f64, bool) {
        match self.est.estimate(self.min_span_n, 10) {
            Some(k) => (k.clamp(self.k_min, self.k_prior), true),
            None => (self.k_prior, false),
        }
    }

    /// The per-step correction limit for stiffness `k` (mm).
    fn du_limit_mm(&self, k: f64) -> f64 {
        let v_mm_s = self.max_excess_n / (k * self.reaction_s);
        self.du_max_mm.min(v_mm_s * self.step_s)
    }

    /// The gains for stiffness `k`, and the step gain g they reach.
    fn gains(&self, k: f64) -> (Gains, f64) {
        let g = self.sched.step_gain(k, self.period_s, self.delay_s) * self.guard.factor();
        let gains = match self.fuzzy_slope {
            Some(s0) => GainSchedule::fuzzy_gains(g, self.base, s0),
            None => self.sched.pi_gains(g, k, self.base),
        };
        (gains, g)
    }

    /// The smallest move worth a move-and-wait step (m): one that changes the force by a tenth of
    /// the settling band at k̂.
    pub(super) fn min_move_m(&self) -> f64 {
        let (k, _) = self.stiffness();
        0.1 * crate::metrics::settling_band(self.setpoint_n) / k * 1e-3
    }

    /// First touch and the estimator, every control tick: from the moment the controlled axis's
    /// force passes the touch level in a guarded move (or in force control), each tick feeds
    /// (displacement along the axis since the touch, force) to k̂. A transient that falls back
    /// below half the level in free motion is not a touch. Returns the force of a first touch.
    pub(super) fn observe(
        &mut self,
        mode: Mode,
        path_guarded: bool,
        measured: &Pose,
        f: &[f64; 6],
    ) -> Option<f64> {
        let guarded = mode == Mode::ForceControl || (mode == Mode::FreeMotion && path_guarded);
        let axis = self.axis;
        let level = self.touch_level_n;
        match self.touch {
            None if guarded && mode != Mode::Stopping && f[axis].abs() > level => {
                self.touch = Some(*measured);
                return Some(f[axis]);
            }
            Some(_) if mode == Mode::FreeMotion && f[axis].abs() < 0.5 * level => {
                self.touch = None;
                self.est = StiffnessEstimator::new(self.forgetting, self.k_prior);
            }
            Some(touch) if mode != Mode::Stopping => {
                let dir = touch.rotation * Vector3::ith(axis, 1.0);
                let x_mm = (measured.translation.vector - touch.translation.vector).dot(&dir) * 1e3;
                self.est.update(x_mm, f[axis]);
            }
            _ => {}
        }
        None
    }

    /// Contact declared without a first touch on the controlled axis (it came from another
    /// axis): the displacement is counted from `at`.
    pub(super) fn touch_if_none(&mut self, at: Pose) {
        if self.touch.is_none() {
            self.touch = Some(at);
        }
    }

    /// Schedules the controller's gains and per-step limits from k̂ and the guard, for the step
    /// about to be made on `f`.
    pub(super) fn schedule(
        &mut self,
        f: &[f64; 6],
        controller: &mut WrenchController,
    ) -> Scheduled {
        let e = self.setpoint_n - f[self.axis];
        let backoff = self.guard.update(e);
        let (k, measured) = self.stiffness();
        let (gains, g) = self.gains(k);
        let changed = match self.logged {
            None => true,
            Some((k0, m0)) => m0 != measured || (k / k0 - 1.0).abs() > 0.25,
        };
        if changed {
            self.logged = Some((k, measured));
        }
        let du = self.du_limit_mm(k);
        for i in (0..3).filter(|&i| self.selection[i]) {
            if let Ok(axis) = controller.axis_mut(i) {
                axis.set_gains(gains);
                let l = axis.limits();
                if let Ok(l) = Limits::new(du, l.u_min(), l.u_max()) {
                    axis.set_limits(l);
                }
            }
        }
        Scheduled {
            backoff,
            schedule: changed.then_some(Event::Schedule {
                stiffness_n_per_m: k * 1e3,
                measured,
                step_gain_mm_per_n: g,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::MoveSemantics;
    use nalgebra::{Translation3, UnitQuaternion};

    fn link() -> LinkInfo {
        LinkInfo {
            semantics: MoveSemantics::Replace,
            latency_s: 0.002,
            command_period_s: 0.001,
        }
    }

    fn schedule_for(cfg: &LoopConfig) -> Adaptive {
        let ctrl_dt_s = cfg.dt_s() * cfg.schedule.controller_every as f64;
        Adaptive::for_link(cfg, &link(), Strategy::Stream, ctrl_dt_s).expect("a force axis")
    }

    /// The tool pointing down (its +Z is base −Z), at height `z_m`.
    fn at(z_m: f64) -> Pose {
        Pose::from_parts(
            Translation3::new(0.4, 0.0, z_m),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        )
    }

    fn fz(n: f64) -> [f64; 6] {
        [0.0, 0.0, n, 0.0, 0.0, 0.0]
    }

    #[test]
    fn nothing_without_the_schedule_or_without_a_force_axis() {
        let mut cfg = LoopConfig::default();
        cfg.adapt.enabled = false;
        assert!(Adaptive::for_link(&cfg, &link(), Strategy::Stream, 0.001).is_none());
        let mut cfg = LoopConfig::default();
        cfg.controller.selection = [false, false, false, true, true, true];
        assert!(Adaptive::for_link(&cfg, &link(), Strategy::Stream, 0.001).is_none());
    }

    /// A spring of known stiffness pressed along the tool's Z (the force the displacement below the
    /// touch gives, F = k·x, written here): k̂ becomes measured and lands on k.
    #[test]
    fn the_estimate_after_a_touch_is_the_spring_pressed() {
        let cfg = LoopConfig::default();
        let mut a = schedule_for(&cfg);
        let (prior, measured) = a.stiffness();
        assert!(!measured);
        let k_n_per_mm = 0.5; // 500 N/m, below the prior
        assert!(k_n_per_mm < prior, "prior {prior} N/mm");
        let level = a.touch_level_n;
        let surface_m = 0.02;
        // Free motion above the surface: no touch.
        assert_eq!(a.observe(Mode::FreeMotion, true, &at(0.03), &fz(0.0)), None);
        // The touch: the first tick above the level.
        let touch_f = 1.01 * level;
        let touch_z = surface_m - touch_f / k_n_per_mm * 1e-3;
        assert_eq!(
            a.observe(Mode::FreeMotion, true, &at(touch_z), &fz(touch_f)),
            Some(touch_f)
        );
        // Pressing on, 0.05 mm a tick, in force control.
        for i in 1..=100 {
            let z = touch_z - f64::from(i) * 0.05e-3;
            let f = (surface_m - z) * 1e3 * k_n_per_mm;
            assert_eq!(a.observe(Mode::ForceControl, true, &at(z), &fz(f)), None);
        }
        let (k, measured) = a.stiffness();
        assert!(measured);
        assert!((k / k_n_per_mm - 1.0).abs() < 1e-3, "k̂ {k} N/mm");
    }

    #[test]
    fn a_transient_that_falls_back_in_free_motion_is_not_a_touch() {
        let cfg = LoopConfig::default();
        let mut a = schedule_for(&cfg);
        let level = a.touch_level_n;
        assert!(a
            .observe(Mode::FreeMotion, true, &at(0.03), &fz(2.0 * level))
            .is_some());
        // Back below half the level: forgotten; the next rise is a first touch again.
        assert_eq!(
            a.observe(Mode::FreeMotion, true, &at(0.03), &fz(0.4 * level)),
            None
        );
        assert!(a
            .observe(Mode::FreeMotion, true, &at(0.03), &fz(2.0 * level))
            .is_some());
        // Outside a guarded move, or stopping, nothing is a touch.
        let mut b = schedule_for(&cfg);
        assert_eq!(
            b.observe(Mode::FreeMotion, false, &at(0.03), &fz(9.0)),
            None
        );
        assert_eq!(b.observe(Mode::Stopping, true, &at(0.03), &fz(9.0)), None);
    }

    /// The per-step correction limit bounds the correction's speed into the contact by
    /// ΔF / (k̂·τ) (closed form from the configuration's numbers), never above the configured one.
    #[test]
    fn the_step_limit_follows_the_stiffness() {
        let cfg = LoopConfig::default();
        let a = schedule_for(&cfg);
        for k in [0.5, 5.0, 50.0, 500.0] {
            let want = (cfg.approach.max_excess_n / (k * a.reaction_s) * a.step_s)
                .min(cfg.controller.du_max_mm);
            assert!((a.du_limit_mm(k) - want).abs() < 1e-12, "k {k}");
        }
        assert!(a.du_limit_mm(500.0) < a.du_limit_mm(0.5));
    }

    /// The first step reports its schedule point; steps at the same k̂ report nothing more; the
    /// controller's selected force axes get the limit the schedule computes.
    #[test]
    fn a_schedule_point_is_reported_when_it_moves() {
        let cfg = LoopConfig::default();
        let mut a = schedule_for(&cfg);
        let mut controller = super::super::build_controller(&cfg).expect("controller");
        let first = a.schedule(&fz(0.0), &mut controller);
        let Some(Event::Schedule {
            stiffness_n_per_m,
            measured,
            ..
        }) = first.schedule
        else {
            panic!("no schedule point: {first:?}");
        };
        assert!(!measured);
        assert!((stiffness_n_per_m - a.k_prior * 1e3).abs() < 1e-9);
        assert_eq!(a.schedule(&fz(0.0), &mut controller).schedule, None);
        let du = a.du_limit_mm(a.k_prior);
        let axis = controller.axis_mut(a.axis).expect("axis");
        assert!((axis.limits().du_max() - du).abs() < 1e-12);
    }
}
