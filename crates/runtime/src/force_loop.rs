//! The force loop: conditioning → contact detection → wrench controller → corrected TCP command,
//! with the safety monitor watching and the recorder listening. The same code drives the simulated
//! and the live cell; only the [`Cell`] and the [`Clock`] differ.
//!
//! Tasks, in the order they run within a base tick (all start at phase 0):
//! 1. `plant`     — every tick: [`Cell::tick`] (integrate the plant / poll the hardware);
//! 2. `sensor`    — every tick: read the newest sample, check it, condition it (gravity, tare, low-pass),
//!    check the wrench limits, record the raw sample;
//! 3. `control`   — every `controller_every` ticks (decimation): contact detection, then the wrench
//!    controller; advances the nominal path time in free motion;
//! 4. `command`   — every `command_every` ticks: nominal point ⊕ correction (or the stop pose) to the
//!    robot; deviation check; vacuum output;
//! 5. `safety`    — every tick: acknowledgement deadline; on a latched fault switch to the stop
//!    sequence; end the run when due;
//! 6. `telemetry` — every `controller_every` ticks: scheduler timing record.
//!
//! The correction is applied in the sensor (tool) frame: translation in mm along the tool axes and
//! rotation in degrees about them, `target = nominal · Δ(correction)`.

use fuzzy_pi::{
    AxisConfig, AxisController, Controller as _, FuzzyPi, GainSchedule, Gains, Limits, Mamdani,
    OscillationGuard, Pi, StiffnessEstimator, WrenchController, WrenchStep, AXES,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::cell::{Cell, LinkInfo, MoveSemantics, Pose};
use crate::clock::{Clock, ClockStats, TickInfo};
use crate::collision::{CollisionDetector, Detection};
use crate::conditioning::Conditioner;
use crate::config::{AfterContact, CollisionReaction, ContactAxes, ControllerKind, LoopConfig};
use crate::exit;
use crate::path::{NominalPath, PathPoint};
use crate::record::{EndReason, Event, Mode, Record, RecordSink, TcpKind};
use crate::safety::{Fault, SafetyMonitor};
use crate::scheduler::{Executive, Flow, TaskSpec};
use crate::Result;

/// The digital output that drives the vacuum valve.
pub const VACUUM_OUTPUT: u16 = 1;

/// How a run ended, with everything a report needs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunOutcome {
    /// Why it ended.
    pub end: EndReason,
    /// Base ticks run.
    pub ticks: u64,
    /// Run time (s): (last tick index + 1) × period; equals ticks × period unless a real clock
    /// skipped late ticks.
    pub time_s: f64,
    /// The fault that decided the exit code.
    pub first_fault: Option<Fault>,
    /// Every latched fault.
    pub faults: Vec<Fault>,
    /// Process exit code for this outcome ([`crate::exit`]).
    pub exit_code: i32,
    /// Run time at which contact was declared (s).
    pub contact_time_s: Option<f64>,
    /// Whether the vacuum was released while in controlled contact.
    pub released: bool,
    /// Clock statistics.
    pub clock: ClockStats,
    /// Records the sink dropped.
    pub dropped: u64,
    /// The cell's error message, if it failed.
    pub cell_error: Option<String>,
    /// The unexpected contact a transfer met, if one did.
    pub collision: Option<CollisionReport>,
    /// The largest force beyond what the motion explains on the transfers (N; `None` without a
    /// transfer step): how close free motion came to `collision.margin_n`.
    pub transfer_peak_residual_n: Option<f64>,
}

/// An unexpected contact on a transfer.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CollisionReport {
    /// Run time at which it was declared (s).
    pub time_s: f64,
    /// |F| then (N).
    pub force_n: f64,
    /// The part the planned motion explained (N).
    pub explained_n: f64,
    /// The reaction taken.
    pub reaction: CollisionReaction,
}

/// Builds the 6-axis controller the configuration asks for.
pub fn build_controller(cfg: &LoopConfig) -> Result<WrenchController> {
    build_controller_scaled(cfg, 1.0)
}

/// [`build_controller`] with the per-step limits scaled by `du_scale` (a controller stepping once
/// per move of a move-and-wait link keeps the configured correction rate, not the per-step size).
fn build_controller_scaled(cfg: &LoopConfig, du_scale: f64) -> Result<WrenchController> {
    let c = &cfg.controller;
    let gains = match c.kind {
        ControllerKind::FuzzyPi => c.fuzzy_pi,
        ControllerKind::Pi => c.pi,
    };
    let mut axes = [AxisController::Pi(Pi::new(
        Gains::new(0.0, 0.0, 0.0)?,
        Limits::symmetric(0.0, 0.0)?,
    )); AXES];
    let mut config = [AxisConfig::OFF; AXES];
    for i in 0..AXES {
        let g = if i < 3 { gains.force } else { gains.torque };
        let g = Gains::new(g.kp, g.ki, g.kx)?;
        let lim = if i < 3 {
            Limits::symmetric(c.du_max_mm * du_scale, c.u_max_mm)?
        } else {
            Limits::symmetric(c.du_max_deg * du_scale, c.u_max_deg)?
        };
        axes[i] = match c.kind {
            ControllerKind::FuzzyPi => AxisController::FuzzyPi(FuzzyPi::new(
                Mamdani::new(c.rules.rules(), c.defuzz.defuzz()),
                g,
                lim,
            )),
            ControllerKind::Pi => AxisController::Pi(Pi::new(g, lim)),
        };
        config[i] = AxisConfig {
            selected: c.selection[i],
            setpoint: c.setpoint[i],
            deadband: c.deadband[i],
        };
    }
    Ok(WrenchController::new(axes, config))
}

/// The correction as a rigid displacement in the tool frame (mm → m, degrees → rad).
pub fn correction_isometry(correction: &[f64; 6]) -> Pose {
    let t = Vector3::new(correction[0], correction[1], correction[2]) * 1e-3;
    let r =
        Vector3::new(correction[3], correction[4], correction[5]) * (std::f64::consts::PI / 180.0);
    Pose::from_parts(Translation3::from(t), UnitQuaternion::from_scaled_axis(r))
}

#[derive(Debug, Clone, Copy)]
struct StopPlan {
    start: Pose,
    dir: Vector3<f64>,
    distance_m: f64,
    speed_m_s: f64,
    start_tick: u64,
}

impl StopPlan {
    fn pose_at(&self, tick: u64, dt_s: f64) -> Pose {
        let s = ((tick.saturating_sub(self.start_tick)) as f64 * dt_s * self.speed_m_s)
            .min(self.distance_m);
        Pose::from_parts(
            Translation3::from(self.start.translation.vector + self.dir * s),
            self.start.rotation,
        )
    }
}

/// How the loop commands the robot, chosen from the link's semantics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Strategy {
    /// A setpoint every command period; the controller steps at its own rate.
    Stream,
    /// One move at a time, the next once "running" has cleared; the controller steps once per
    /// move, on the force measured after it.
    MoveAndWait,
}

/// The gain schedule's state ([`fuzzy_pi::adapt`]).
struct Adaptive {
    axis: usize,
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

impl Adaptive {
    /// (k̂ in N/mm, whether it is measured).
    fn stiffness(&self) -> (f64, bool) {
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
}

/// The loop's state: a plain struct the tasks below operate on.
struct ForceLoop {
    strategy: Strategy,
    link_latency_s: f64,
    adapt: Option<Adaptive>,
    guarded_logged: bool,
    last_target: Option<Pose>,
    dt_s: f64,
    period_ns: u64,
    ctrl_dt_s: f64,
    cfg: LoopConfig,
    conditioner: Conditioner,
    controller: WrenchController,
    safety: SafetyMonitor,
    mode: Mode,
    above: u32,
    contact_tick: Option<u64>,
    path_t_s: f64,
    last_step: WrenchStep,
    seq: u64,
    vacuum: Option<bool>,
    released: bool,
    stop: Option<StopPlan>,
    end: Option<(EndReason, u64)>,
    cell_error: Option<String>,
    raw_seen: u64,
    faults_logged: usize,
    overruns: u64,
    skipped: u64,
    /// Bodies in the cell's scene (0: the cell has none).
    scene_bodies: usize,
    collision: CollisionDetector,
    /// The unexpected contact met, if any.
    collided: Option<CollisionReport>,
    /// Force control after an unexpected contact works about the pose measured then, not the
    /// nominal point (which the transfer's speed has carried ahead).
    anchor: Option<Pose>,
    /// Where the stop sequence backs off to (unit, base frame): along the path back, after a
    /// collision; the tool's −Z otherwise.
    back_dir: Option<Vector3<f64>>,
}

/// The span over which the planned acceleration is differenced (s): long enough to smooth a path
/// of linear segments through sampled points.
const ACCEL_SPAN_S: f64 = 0.01;

/// The planned acceleration's magnitude at `t_s` (m/s²) and the planned velocity there (m/s).
fn planned_motion(path: &dyn NominalPath, t_s: f64) -> (f64, Vector3<f64>) {
    let h = ACCEL_SPAN_S;
    let p = |t: f64| path.sample(t).pose.translation.vector;
    let (a, b, c) = (p(t_s - h), p(t_s), p(t_s + h));
    (((c - 2.0 * b + a) / (h * h)).norm(), (b - a) / h)
}

struct Ctx<'a> {
    lp: ForceLoop,
    cell: &'a mut dyn Cell,
    path: &'a dyn NominalPath,
    sink: &'a mut dyn RecordSink,
}

impl Ctx<'_> {
    fn t_ns(&self, tick: u64) -> u64 {
        tick * self.lp.period_ns
    }
    fn event(&mut self, tick: u64, event: Event) {
        let t_ns = self.t_ns(tick);
        self.sink.record(&Record::Event { t_ns, event });
    }
    fn set_mode(&mut self, tick: u64, mode: Mode) {
        if self.lp.mode != mode {
            self.lp.mode = mode;
            self.event(tick, Event::Mode { mode });
        }
    }
    fn end_at(&mut self, reason: EndReason, tick: u64) {
        if self.lp.end.is_none() {
            self.lp.end = Some((reason, tick));
        }
    }
}

fn task_plant(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    if let Err(e) = c.cell.tick(t.tick, c.lp.dt_s) {
        c.lp.cell_error = Some(crate::error::chain(&e));
        c.lp.end = Some((EndReason::CellError, t.tick));
        c.event(
            t.tick,
            Event::End {
                reason: EndReason::CellError,
            },
        );
        return Flow::Stop;
    }
    Flow::Continue
}

fn task_sensor(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let sample = c.cell.latest_wrench();
    c.lp.safety
        .on_sample(t.tick, sample.as_ref().map(|s| &s.wrench));
    if let Some(s) = sample {
        if c.lp
            .raw_seen
            .is_multiple_of(c.lp.cfg.record.raw_every.max(1) as u64)
        {
            c.sink.record(&Record::RawWrench {
                t_ns: c.t_ns(t.tick),
                seq: s.seq,
                wrench: s.wrench,
            });
        }
        c.lp.raw_seen += 1;
        if s.wrench.iter().all(|v| v.is_finite()) {
            let q = c.cell.measured_tcp().rotation;
            let f = c.lp.conditioner.push(&s.wrench, &q);
            c.lp.safety.on_wrench(t.tick, &f);
        }
    }
    Flow::Continue
}

/// First touch and the stiffness estimator: from the moment the controlled axis's force passes
/// 10 % of its setpoint, every control tick feeds (displacement along the axis, force) to k̂.
fn observe_contact(c: &mut Ctx<'_>, tick: u64, f: &[f64; 6]) {
    let guarded = c.lp.mode == Mode::ForceControl
        || (c.lp.mode == Mode::FreeMotion && c.path.guarded(c.lp.path_t_s));
    if c.lp.adapt.is_none() {
        return;
    }
    let measured = c.cell.measured_tcp();
    let Some(a) = c.lp.adapt.as_mut() else {
        return;
    };
    let axis = a.axis;
    let sp = c.lp.cfg.controller.setpoint[axis];
    let level = if sp != 0.0 {
        0.1 * sp.abs()
    } else {
        c.lp.cfg.contact.threshold_n
    };
    match a.touch {
        None if guarded && c.lp.mode != Mode::Stopping && f[axis].abs() > level => {
            a.touch = Some(measured);
            let force_n = f[axis];
            c.event(tick, Event::Touch { force_n });
        }
        // A transient (the start of the guarded move, a bump) that falls back is not a touch.
        Some(_) if c.lp.mode == Mode::FreeMotion && f[axis].abs() < 0.5 * level => {
            a.touch = None;
            a.est = StiffnessEstimator::new(c.lp.cfg.adapt.forgetting, a.k_prior);
        }
        Some(touch) if c.lp.mode != Mode::Stopping => {
            let dir = touch.rotation * Vector3::ith(axis, 1.0);
            let x_mm = (measured.translation.vector - touch.translation.vector).dot(&dir) * 1e3;
            a.est.update(x_mm, f[axis]);
        }
        _ => {}
    }
}

/// Contact declared: the controller takes over from a clean state.
fn enter_force_control(c: &mut Ctx<'_>, tick: u64, force_n: f64) {
    c.lp.contact_tick = Some(tick);
    c.lp.controller.reset();
    if let Some(a) = c.lp.adapt.as_mut() {
        // Without a first touch on the controlled axis (contact came from another axis), the
        // displacement is counted from here.
        if a.touch.is_none() {
            a.touch = Some(c.cell.measured_tcp());
        }
    }
    if matches!(
        c.lp.end,
        Some((EndReason::PathComplete | EndReason::NoContact, _))
    ) {
        c.lp.end = None;
    }
    c.event(tick, Event::Contact { force_n });
    c.set_mode(tick, Mode::ForceControl);
}

/// An unexpected contact on a transfer: comply (force control about the measured pose, the part
/// kept) or stop (a latched `collision` fault; the stop sequence backs off along the path).
fn on_collision(c: &mut Ctx<'_>, tick: u64, hit: &Detection) {
    let reaction = crate::collision::reaction_for(
        c.lp.cfg.collision.transfer,
        &hit.direction,
        &c.lp.cfg.controller.selection,
    );
    c.lp.collided = Some(CollisionReport {
        time_s: tick as f64 * c.lp.dt_s,
        force_n: hit.force_n,
        explained_n: hit.explained_n,
        reaction,
    });
    c.event(
        tick,
        Event::Collision {
            force_n: hit.force_n,
            explained_n: hit.explained_n,
            reaction,
        },
    );
    let (_, v) = planned_motion(c.path, c.lp.path_t_s);
    c.lp.back_dir = (v.norm() > 1e-4).then(|| -v.normalize());
    match reaction {
        CollisionReaction::Comply => {
            c.lp.anchor = Some(c.cell.measured_tcp());
            enter_force_control(c, tick, hit.force_n);
        }
        CollisionReaction::Stop => {
            // The fault's value is what the margin bounds: the force beyond the motion's.
            let beyond_n = hit.force_n - hit.explained_n;
            c.lp.safety
                .on_collision(tick, beyond_n, c.lp.cfg.collision.margin_n);
        }
    }
}

/// One controller step on the filtered wrench, with the gains scheduled from k̂ and the guard.
fn control_step(c: &mut Ctx<'_>, tick: u64, f: &[f64; 6]) {
    if let Some(a) = c.lp.adapt.as_mut() {
        let axis = a.axis;
        let e = c.lp.cfg.controller.setpoint[axis] - f[axis];
        let backoff = a.guard.update(e);
        let (k, measured) = a.stiffness();
        let (gains, g) = a.gains(k);
        let changed = match a.logged {
            None => true,
            Some((k0, m0)) => m0 != measured || (k / k0 - 1.0).abs() > 0.25,
        };
        if changed {
            a.logged = Some((k, measured));
        }
        let du = a.du_limit_mm(k);
        let selection = c.lp.cfg.controller.selection;
        for i in (0..3).filter(|&i| selection[i]) {
            if let Ok(axis) = c.lp.controller.axis_mut(i) {
                axis.set_gains(gains);
                let l = axis.limits();
                if let Ok(l) = Limits::new(du, l.u_min(), l.u_max()) {
                    axis.set_limits(l);
                }
            }
        }
        if let Some(factor) = backoff {
            c.event(tick, Event::GainBackoff { factor });
        }
        if changed {
            c.event(
                tick,
                Event::Schedule {
                    stiffness_n_per_m: k * 1e3,
                    measured,
                    step_gain_mm_per_n: g,
                },
            );
        }
    }
    // The conditioner only ever holds finite values, so the controller cannot reject them.
    if let Ok(s) = c.lp.controller.step(f) {
        c.lp.last_step = s;
    }
}

fn task_control(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let tick = t.tick;
    let f = c.lp.conditioner.filtered();
    if c.lp.mode == Mode::FreeMotion && !c.lp.guarded_logged && c.path.guarded(c.lp.path_t_s) {
        c.lp.guarded_logged = true;
        c.event(tick, Event::Guarded);
    }
    observe_contact(c, tick, &f);
    match c.lp.mode {
        Mode::Taring => {
            if !c.lp.conditioner.taring() {
                let bias = c.lp.conditioner.bias();
                c.event(tick, Event::Tare { bias });
                c.set_mode(tick, Mode::FreeMotion);
            }
        }
        Mode::FreeMotion => {
            let sel = c.lp.cfg.controller.selection;
            let any = sel[..3].iter().any(|&s| s);
            let all = c.lp.cfg.contact.axes == ContactAxes::All || !any;
            // The force components contact detection looks at, on the approach and on the
            // transfers alike (`contact.axes = selected`: a host's stalls make a streamed transfer
            // jerky, and its inertial load shows on the other axes).
            let mut watched = [f[0], f[1], f[2]];
            for (w, &s) in watched.iter_mut().zip(&sel[..3]) {
                if !(all || s) {
                    *w = 0.0;
                }
            }
            let mag = watched.iter().map(|v| v * v).sum::<f64>().sqrt();
            let guarded = c.path.guarded(c.lp.path_t_s);
            if mag > c.lp.cfg.contact.threshold_n && guarded {
                c.lp.above += 1;
            } else {
                c.lp.above = 0;
            }
            let hit = if guarded {
                c.lp.collision.idle();
                None
            } else {
                let (accel, _) = planned_motion(c.path, c.lp.path_t_s);
                c.lp.collision.step(accel, &watched)
            };
            if let Some(hit) = hit {
                on_collision(c, tick, &hit);
            } else if c.lp.above >= c.lp.cfg.contact.samples.max(1) {
                enter_force_control(c, tick, mag);
            } else {
                c.lp.path_t_s += c.lp.ctrl_dt_s;
                if c.lp.path_t_s >= c.path.duration_s() {
                    c.lp.path_t_s = c.path.duration_s();
                    // The robot is still on its way for about three link latencies. A path that
                    // expected contact and ends without it is its own outcome: the robot stays
                    // where the path ended, the vacuum as the path left it.
                    let dwell = (3.0 * c.lp.link_latency_s / c.lp.dt_s).ceil() as u64;
                    let reason = if c.path.expects_contact() {
                        EndReason::NoContact
                    } else {
                        EndReason::PathComplete
                    };
                    c.end_at(reason, tick + dwell);
                }
            }
        }
        Mode::ForceControl => {
            // After the release the part is no longer held: the loop holds its last correction
            // instead of chasing the force the gripper no longer transmits.
            if c.lp.strategy == Strategy::Stream && !c.lp.released {
                control_step(c, tick, &f);
            }
            let since = tick - c.lp.contact_tick.unwrap_or(tick);
            if since as f64 * c.lp.dt_s >= c.lp.cfg.contact.hold_s {
                // A surface the plan did not expect is never where the part belongs.
                let after = c.lp.collided.map_or(Some(c.lp.cfg.contact.after), |_| None);
                match after {
                    None => c.end_at(EndReason::CollisionHeld, tick),
                    Some(AfterContact::HoldThenEnd) => c.end_at(EndReason::ContactHeld, tick),
                    Some(AfterContact::HoldThenRelease) => {
                        if !c.lp.released {
                            c.lp.released = true;
                            // Give the valve and the part 0.25 s before ending.
                            let dwell = (0.25 / c.lp.dt_s) as u64;
                            c.end_at(EndReason::Released, tick + dwell);
                        }
                    }
                }
            }
        }
        Mode::Stopping => {}
    }
    let t_ns = c.t_ns(tick);
    let cfg = &c.lp.cfg.controller;
    let (setpoint, selection) = (cfg.setpoint, cfg.selection);
    let mode = c.lp.mode;
    let steps = c.lp.last_step.axes;
    c.sink.record(&Record::FilteredWrench { t_ns, wrench: f });
    c.sink.record(&Record::Setpoint {
        t_ns,
        setpoint,
        selection,
    });
    c.sink.record(&Record::Controller { t_ns, mode, steps });
    Flow::Continue
}

fn task_command(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let tick = t.tick;
    let nominal: PathPoint = c.path.sample(c.lp.path_t_s);
    let wait = c.lp.strategy == Strategy::MoveAndWait;
    if wait && c.cell.robot_running() {
        // The move in progress runs to its end; nothing is sent meanwhile.
        if let Some(last) = c.lp.last_target {
            let t_ns = c.t_ns(tick);
            let measured = c.cell.measured_tcp();
            for (which, pose) in [
                (TcpKind::Commanded, last),
                (TcpKind::Nominal, nominal.pose),
                (TcpKind::Measured, measured),
            ] {
                c.sink.record(&Record::Tcp { t_ns, which, pose });
            }
        }
        return Flow::Continue;
    }
    let saved = (wait && c.lp.mode == Mode::ForceControl && !c.lp.released).then(|| {
        let saved = (c.lp.controller, c.lp.last_step);
        let f = c.lp.conditioner.filtered();
        control_step(c, tick, &f);
        saved
    });
    let target = match (c.lp.mode, &c.lp.stop) {
        (Mode::Stopping, Some(stop)) => stop.pose_at(tick, c.lp.dt_s),
        (Mode::ForceControl, _) => {
            c.lp.anchor.unwrap_or(nominal.pose) * correction_isometry(&c.lp.last_step.correction)
        }
        _ => nominal.pose,
    };
    if let (Some((controller, last_step)), Some(last), Some(a)) =
        (saved, c.lp.last_target, c.lp.adapt.as_ref())
    {
        // A move that would change the force by less than a tenth of the settling band is not worth a
        // move-and-wait step (its own acceleration would disturb the force more): the robot
        // holds and the controller does not integrate.
        let (k, _) = a.stiffness();
        let band = crate::metrics::settling_band(c.lp.cfg.controller.setpoint[a.axis]);
        let min_move_m = 0.1 * band / k * 1e-3;
        let moved = (target.translation.vector - last.translation.vector).norm();
        if moved < min_move_m && target.rotation.angle_to(&last.rotation) < 1e-4 {
            c.lp.controller = controller;
            c.lp.last_step = last_step;
            return Flow::Continue;
        }
    }
    if c.lp.mode != Mode::Stopping {
        let dev = (target.translation.vector - nominal.pose.translation.vector).norm();
        let rot = target.rotation.angle_to(&nominal.pose.rotation);
        c.lp.safety.on_deviation(tick, dev, rot);
    }
    let seq = c.lp.seq;
    c.lp.seq += 1;
    if let Err(e) = c.cell.command_tcp(seq, &target) {
        c.lp.cell_error = Some(crate::error::chain(&e));
        c.end_at(EndReason::CellError, tick);
    }
    c.lp.safety.on_command(tick, seq);
    c.lp.last_target = Some(target);
    // A stop keeps whatever the gripper holds: dropping a part is never the safe reaction.
    let want_vacuum = match c.lp.mode {
        Mode::Stopping => c.lp.vacuum.unwrap_or(false),
        _ => nominal.vacuum && !c.lp.released,
    };
    if c.lp.vacuum != Some(want_vacuum) {
        if let Err(e) = c.cell.set_output(VACUUM_OUTPUT, want_vacuum) {
            c.lp.cell_error = Some(crate::error::chain(&e));
            c.end_at(EndReason::CellError, tick);
        }
        c.lp.vacuum = Some(want_vacuum);
        c.event(tick, Event::Vacuum { on: want_vacuum });
    }
    let t_ns = c.t_ns(tick);
    let measured = c.cell.measured_tcp();
    for (which, pose) in [
        (TcpKind::Commanded, target),
        (TcpKind::Nominal, nominal.pose),
        (TcpKind::Measured, measured),
    ] {
        c.sink.record(&Record::Tcp { t_ns, which, pose });
    }
    Flow::Continue
}

fn task_safety(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let tick = t.tick;
    if let Some(a) = c.cell.acked_seq() {
        c.lp.safety.on_ack(a);
    }
    c.lp.safety.check_ack(tick);
    let faults: Vec<Fault> = if c.lp.safety.faults().count() > c.lp.faults_logged {
        c.lp.safety.faults().collect()
    } else {
        Vec::new()
    };
    if !faults.is_empty() {
        // Log each latched fault once, in cause order, when first seen.
        let logged = c.lp.faults_logged;
        c.lp.faults_logged = faults.len();
        for f in faults.iter().skip(logged) {
            c.event(tick, Event::from(*f));
        }
    }
    if c.lp.safety.is_faulted() && c.lp.mode != Mode::Stopping {
        let start = c.cell.measured_tcp();
        let s = &c.lp.cfg.safety;
        let distance_m = s.back_off_mm.max(0.0) * 1e-3;
        let speed_m_s = s.back_off_speed_mm_s * 1e-3;
        // Back off along the path it came after a collision; else along the tool's −Z, away from
        // whatever the tool is pressing on.
        let dir =
            c.lp.back_dir
                .unwrap_or_else(|| -(start.rotation * Vector3::z()));
        // The back-off starts at the next command tick, so the first stop command is exactly the
        // hold pose (the measured pose when the fault latched).
        let every = c.lp.cfg.schedule.command_every as u64;
        let start_tick = (tick / every + 1) * every;
        c.lp.stop = Some(StopPlan {
            start,
            dir,
            distance_m,
            speed_m_s,
            start_tick,
        });
        c.set_mode(tick, Mode::Stopping);
        let settle_s = 0.05;
        let ticks = ((distance_m / speed_m_s + settle_s) / c.lp.dt_s).ceil() as u64 + every;
        c.lp.end = Some((EndReason::Fault, start_tick + ticks));
    }
    if let Some((reason, at)) = c.lp.end {
        if tick >= at {
            c.event(tick, Event::End { reason });
            return Flow::Stop;
        }
    }
    Flow::Continue
}

fn task_telemetry(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let dropped = c.sink.dropped();
    c.sink.record(&Record::Scheduler {
        t_ns: c.t_ns(t.tick),
        lateness_ns: t.lateness_ns,
        overruns: c.lp.overruns,
        skipped: c.lp.skipped,
        dropped,
    });
    Flow::Continue
}

/// Hands the cell's scene, if it has one, to the sink; the bodies the loop then records (more
/// than a record can number, a u16 index, are not shown).
fn send_scene(cell: &dyn Cell, sink: &mut dyn RecordSink) -> usize {
    let Some(scene) = cell.scene() else { return 0 };
    sink.scene(&scene);
    scene.bodies.len().min(u16::MAX as usize)
}

/// Where the scene's bodies are, every [`crate::record::SCENE_PERIOD_NS`].
fn task_scene(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let t_ns = c.t_ns(t.tick);
    for i in 0..c.lp.scene_bodies {
        if let Some(pose) = c.cell.body_pose(i) {
            let body = u16::try_from(i).unwrap_or(u16::MAX);
            c.sink.record(&Record::Body { t_ns, body, pose });
        }
    }
    Flow::Continue
}

fn task_timing(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    if t.skipped > 0 || t.lateness_ns > c.lp.period_ns {
        c.lp.overruns += 1;
    }
    c.lp.skipped += t.skipped;
    Flow::Continue
}

/// The tasks in their order, at their rates.
fn executive<'a>(
    controller_every: u32,
    command_every: u32,
    scene_every: u32,
) -> Result<Executive<Ctx<'a>>> {
    let mut exec = Executive::new();
    let every = |name, n: u32| TaskSpec {
        name,
        period_ticks: n,
        phase: 0,
    };
    exec.add(every("timing", 1), task_timing)?;
    exec.add(every("plant", 1), task_plant)?;
    exec.add(every("sensor", 1), task_sensor)?;
    exec.add(every("control", controller_every), task_control)?;
    exec.add(every("command", command_every), task_command)?;
    exec.add(every("safety", 1), task_safety)?;
    exec.add(every("telemetry", controller_every), task_telemetry)?;
    exec.add(every("scene", scene_every), task_scene)?;
    Ok(exec)
}

/// How the loop drives this link.
struct LinkPlan {
    strategy: Strategy,
    /// Base ticks between commands (streaming: at least the link's period).
    command_every: u32,
    /// Scale of the per-step correction limit (a move-and-wait step keeps the correction rate).
    du_scale: f64,

    /// A reply cannot come sooner than the link delivers it.
    ack_timeout_ticks: u64,
}

impl LinkPlan {
    fn new(cfg: &LoopConfig, link: &LinkInfo) -> LinkPlan {
        let dt_s = cfg.dt_s();
        let ctrl_dt_s = dt_s * cfg.schedule.controller_every as f64;
        let ack_timeout_ticks = (2.0 * link.latency_s / dt_s).ceil() as u64;
        match link.semantics {
            MoveSemantics::Replace => LinkPlan {
                strategy: Strategy::Stream,
                command_every: cfg
                    .schedule
                    .command_every
                    .max((link.command_period_s / dt_s - 1e-9).ceil() as u32),
                du_scale: 1.0,
                ack_timeout_ticks,
            },
            MoveSemantics::Wait => LinkPlan {
                strategy: Strategy::MoveAndWait,
                command_every: cfg.schedule.command_every,
                du_scale: (link.latency_s / ctrl_dt_s).max(1.0),
                ack_timeout_ticks,
            },
        }
    }
}

/// The gain schedule for this link, if enabled and a force axis is controlled.
fn adaptive(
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
    Some(Adaptive {
        axis,
        est: StiffnessEstimator::new(a.forgetting, k_prior),
        guard: OscillationGuard::new(
            crate::metrics::settling_band(c.setpoint[axis]),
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

/// The loop's state at the start of a run.
fn initial_state(
    cfg: &LoopConfig,
    link: &LinkInfo,
    strategy: Strategy,
    du_scale: f64,
    limits: crate::safety::SafetyLimits,
) -> Result<ForceLoop> {
    let dt_s = cfg.dt_s();
    let period_ns = cfg.schedule.tick_us as u64 * 1000;
    let ctrl_dt_s = dt_s * cfg.schedule.controller_every as f64;
    let conditioner = cfg.conditioner(1.0 / dt_s);
    let adapt = adaptive(cfg, link, strategy, ctrl_dt_s);
    Ok(ForceLoop {
        strategy,
        link_latency_s: link.latency_s,
        adapt,
        guarded_logged: false,
        last_target: None,
        dt_s,
        period_ns,
        ctrl_dt_s,
        cfg: cfg.clone(),
        conditioner,
        controller: build_controller_scaled(cfg, du_scale)?,
        safety: SafetyMonitor::new(limits, 0),
        mode: Mode::Taring,
        above: 0,
        contact_tick: None,
        path_t_s: 0.0,
        last_step: WrenchStep::default(),
        seq: 0,
        vacuum: None,
        released: false,
        stop: None,
        end: None,
        cell_error: None,
        raw_seen: 0,
        faults_logged: 0,
        overruns: 0,
        skipped: 0,
        scene_bodies: 0,
        collision: CollisionDetector::new(
            cfg.collision.margin_n,
            cfg.collision.samples,
            cfg.conditioning.tool_mass_kg,
            ((link.latency_s + crate::approach::filter_delay_s(cfg) + 0.05) / ctrl_dt_s).ceil()
                as usize,
        ),
        collided: None,
        anchor: None,
        back_dir: None,
    })
}

/// Runs the loop until the path completes, the contact hold ends, a fault stops it, or the time
/// limit. The clock's period must equal `cfg.schedule.tick_us`.
pub fn run(
    cfg: &LoopConfig,
    cell: &mut dyn Cell,
    path: &dyn NominalPath,
    clock: &mut dyn Clock,
    sink: &mut dyn RecordSink,
) -> Result<RunOutcome> {
    cfg.validate()?;
    run_checked(cfg, cell, path, clock, sink)
}

/// [`run`] for a [`Task`](crate::task::Task): its path with its configuration, which was checked
/// when the task was made and is not checked again.
pub fn run_task(
    task: &crate::task::Task,
    cell: &mut dyn Cell,
    clock: &mut dyn Clock,
    sink: &mut dyn RecordSink,
) -> Result<RunOutcome> {
    run_checked(task.config(), cell, task.path(), clock, sink)
}

fn run_checked(
    cfg: &LoopConfig,
    cell: &mut dyn Cell,
    path: &dyn NominalPath,
    clock: &mut dyn Clock,
    sink: &mut dyn RecordSink,
) -> Result<RunOutcome> {
    let period_ns = cfg.schedule.tick_us as u64 * 1000;
    if clock.period_ns() != period_ns {
        return Err(crate::Error::ConfigValue {
            field: "schedule.tick_us",
            value: format!(
                "{} (clock period {} ns)",
                cfg.schedule.tick_us,
                clock.period_ns()
            ),
            expected: "the clock's period",
        });
    }
    let dt_s = cfg.dt_s();
    let link = cell.link();
    let LinkPlan {
        strategy,
        command_every,
        du_scale,
        ack_timeout_ticks,
    } = LinkPlan::new(cfg, &link);
    let mut limits = cfg.safety_limits(cfg.schedule.tick_us as f64);
    limits.ack_timeout_ticks = limits.ack_timeout_ticks.max(ack_timeout_ticks);
    let mut lp = initial_state(cfg, &link, strategy, du_scale, limits)?;
    let scene_every = (crate::record::SCENE_PERIOD_NS / period_ns).clamp(1, u32::MAX as u64) as u32;
    let mut exec = executive(cfg.schedule.controller_every, command_every, scene_every)?;
    lp.scene_bodies = send_scene(cell, sink);
    let mut ctx = Ctx {
        lp,
        cell,
        path,
        sink,
    };
    let max_ticks = (cfg.schedule.max_time_s / dt_s).ceil() as u64;
    let end = exec.run(clock, &mut ctx, max_ticks);
    let lp = &ctx.lp;
    let reason = match (end.stopped, lp.end) {
        (true, Some((r, _))) => r,
        _ => EndReason::TimeLimit,
    };
    if !end.stopped {
        ctx.event(end.last_tick, Event::End { reason });
    }
    let lp = &ctx.lp;
    let first_fault = lp.safety.first_fault();
    let exit_code = match (first_fault, &lp.cell_error, reason) {
        (Some(f), _, _) => exit::for_fault(f.cause),
        (None, Some(_), _) => exit::CELL_ERROR,
        (None, None, EndReason::NoContact) => exit::NO_CONTACT,
        (None, None, EndReason::CollisionHeld) => exit::COLLISION_HELD,
        _ => exit::OK,
    };
    Ok(RunOutcome {
        end: reason,
        ticks: end.ticks,
        // Run time from the tick index: on a real clock late ticks are skipped, not run.
        time_s: if end.ticks == 0 {
            0.0
        } else {
            (end.last_tick + 1) as f64 * dt_s
        },
        first_fault,
        faults: lp.safety.faults().collect(),
        exit_code,
        contact_time_s: lp.contact_tick.map(|t| t as f64 * dt_s),
        released: lp.released,
        clock: clock.stats(),
        dropped: ctx.sink.dropped(),
        cell_error: lp.cell_error.clone(),
        collision: lp.collided,
        transfer_peak_residual_n: lp.collision.peak_residual_n(),
    })
}
