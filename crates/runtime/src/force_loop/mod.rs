//! The force loop: conditioning → contact detection → wrench controller → corrected TCP command,
//! with the safety monitor watching and the recorder listening. The same code drives the simulated
//! and the live cell; only the [`Cell`] and the [`Clock`] differ.
//!
//! Tasks, in the order they run within a base tick (all start at phase 0), each over its own
//! state (the submodules, each tested alone); the functions here only hand one task's outputs to
//! the next:
//! 1. `timing`    — every tick: late and skipped ticks (`telemetry::Timing`);
//! 2. `plant`     — every tick: [`Cell::tick`] (integrate the plant / poll the hardware);
//! 3. `sensor`    — every tick: read the newest sample, check it, condition it (gravity, tare,
//!    low-pass), check the wrench limits, record the raw sample (`sensor::Sensor`);
//! 4. `control`   — every `controller_every` ticks (decimation): the mode machine with contact and
//!    collision detection (`mode::Supervisor`), then the wrench controller with its gain schedule
//!    (`control::Control`, `schedule::Adaptive`); advances the nominal path time in free motion;
//! 5. `command`   — every `command_every` ticks: nominal point ⊕ correction (or the stop pose) to
//!    the robot; deviation check; vacuum output (`command::Commander`);
//! 6. `safety`    — every tick: acknowledgement deadline; faults logged (`faults::FaultWatch`); on a
//!    latched fault switch to the stop sequence (`command::StopPlan`); end the run when due;
//! 7. `telemetry` — every `controller_every` ticks: scheduler timing record;
//! 8. `scene`     — every [`crate::record::SCENE_PERIOD_NS`]: the scene's body poses
//!    (`telemetry::SceneBodies`).
//!
//! The correction is applied in the sensor (tool) frame: translation in mm along the tool axes and
//! rotation in degrees about them, `target = nominal · Δ(correction)`.

mod command;
mod control;
mod faults;
mod mode;
mod schedule;
mod sensor;
mod telemetry;

use fuzzy_pi::{
    AxisConfig, AxisController, FuzzyPi, Gains, Limits, Mamdani, Pi, WrenchController, AXES,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::cell::{Cell, LinkInfo, MoveSemantics, Pose};
use crate::clock::{Clock, ClockStats, TickInfo};
use crate::collision::Detection;
use crate::config::{CollisionReaction, ControllerKind, LoopConfig};
use crate::exit;
use crate::path::{NominalPath, PathPoint};
use crate::record::{EndReason, Event, Mode, Record, RecordSink, TcpKind};
use crate::safety::{Fault, SafetyMonitor};
use crate::scheduler::{Executive, Flow, TaskSpec};
use crate::Result;

use command::{Commander, StopPlan};
use control::Control;
use faults::FaultWatch;
use mode::{Free, Supervisor};
use schedule::Adaptive;
use sensor::Sensor;
use telemetry::{SceneBodies, Timing};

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

/// How the loop commands the robot, chosen from the link's semantics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Strategy {
    /// A setpoint every command period; the controller steps at its own rate.
    Stream,
    /// One move at a time, the next once "running" has cleared; the controller steps once per
    /// move, on the force measured after it.
    MoveAndWait,
}

/// The tasks' states and what they run against; each task function below hands one task's
/// outputs to the next.
struct Ctx<'a> {
    cfg: &'a LoopConfig,
    strategy: Strategy,
    dt_s: f64,
    period_ns: u64,
    timing: Timing,
    sensor: Sensor,
    supervisor: Supervisor,
    control: Control,
    command: Commander,
    faults: FaultWatch,
    scene: SceneBodies,
    cell_error: Option<String>,
    cell: &'a mut dyn Cell,
    path: &'a dyn NominalPath,
    sink: &'a mut dyn RecordSink,
}

/// An event at `tick` into `sink`.
fn event_into(sink: &mut dyn RecordSink, period_ns: u64) -> impl FnMut(u64, Event) + '_ {
    move |tick, event| {
        sink.record(&Record::Event {
            t_ns: tick * period_ns,
            event,
        });
    }
}

impl Ctx<'_> {
    fn t_ns(&self, tick: u64) -> u64 {
        tick * self.period_ns
    }
    fn event(&mut self, tick: u64, event: Event) {
        event_into(self.sink, self.period_ns)(tick, event);
    }
    fn cell_failed(&mut self, tick: u64, e: &crate::Error) {
        self.cell_error = Some(crate::error::chain(e));
        self.supervisor.end_at(EndReason::CellError, tick);
    }
}

fn task_timing(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    c.timing.on_tick(t);
    Flow::Continue
}

fn task_plant(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    if let Err(e) = c.cell.tick(t.tick, c.dt_s) {
        c.cell_error = Some(crate::error::chain(&e));
        c.supervisor.end_now(EndReason::CellError, t.tick);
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
    let safety = c.faults.monitor_mut();
    safety.on_sample(t.tick, sample.as_ref().map(|s| &s.wrench));
    if let Some(s) = sample {
        let t_ns = t.tick * c.period_ns;
        let cell = &*c.cell;
        if let Some(f) = c
            .sensor
            .on_sample(t_ns, &s, || cell.measured_tcp().rotation, c.sink)
        {
            c.faults.monitor_mut().on_wrench(t.tick, &f);
        }
    }
    Flow::Continue
}

/// Contact declared: the controller takes over from a clean state.
fn enter_force_control(c: &mut Ctx<'_>, tick: u64, force_n: f64) {
    let cell = &*c.cell;
    c.control.reset(|| cell.measured_tcp());
    let mut event = event_into(c.sink, c.period_ns);
    c.supervisor
        .enter_force_control(tick, force_n, |e| event(tick, e));
}

/// An unexpected contact on a transfer: comply (force control about the measured pose, the part
/// kept) or stop (a latched `collision` fault; the stop sequence backs off along the path).
fn on_collision(c: &mut Ctx<'_>, tick: u64, hit: &Detection) {
    let measured = c.cell.measured_tcp();
    let (reaction, event) = c.supervisor.on_collision(tick, hit, c.path, measured);
    c.event(tick, event);
    match reaction {
        CollisionReaction::Comply => enter_force_control(c, tick, hit.force_n),
        CollisionReaction::Stop => {
            // The fault's value is what the margin bounds: the force beyond the motion's.
            let beyond_n = hit.force_n - hit.explained_n;
            c.faults
                .monitor_mut()
                .on_collision(tick, beyond_n, c.cfg.collision.margin_n);
        }
    }
}

/// One controller step on the filtered wrench.
fn control_step(c: &mut Ctx<'_>, tick: u64, f: &[f64; 6]) {
    let mut event = event_into(c.sink, c.period_ns);
    c.control.step(f, |e| event(tick, e));
}

fn task_control(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let tick = t.tick;
    let f = c.sensor.filtered();
    let path_guarded = c.path.guarded(c.supervisor.path_t_s());
    if let Some(e) = c.supervisor.note_guarded(path_guarded) {
        c.event(tick, e);
    }
    let cell = &*c.cell;
    let touch = c.control.observe(
        c.supervisor.mode(),
        path_guarded,
        || cell.measured_tcp(),
        &f,
    );
    if let Some(force_n) = touch {
        c.event(tick, Event::Touch { force_n });
    }
    match c.supervisor.mode() {
        Mode::Taring => {
            if let Some(bias) = c.sensor.tared() {
                let mut event = event_into(c.sink, c.period_ns);
                c.supervisor.tared(bias, |e| event(tick, e));
            }
        }
        Mode::FreeMotion => match c.supervisor.free_motion(tick, &f, c.path) {
            Free::Collision(hit) => on_collision(c, tick, &hit),
            Free::Contact(force_n) => enter_force_control(c, tick, force_n),
            Free::Moving => {}
        },
        Mode::ForceControl => {
            // After the release the part is no longer held: the loop holds its last correction
            // instead of chasing the force the gripper no longer transmits.
            if c.strategy == Strategy::Stream && !c.supervisor.released() {
                control_step(c, tick, &f);
            }
            c.supervisor.hold(tick);
        }
        Mode::Stopping => {}
    }
    let t_ns = c.t_ns(tick);
    let cfg = &c.cfg.controller;
    let (setpoint, selection) = (cfg.setpoint, cfg.selection);
    let mode = c.supervisor.mode();
    let steps = c.control.last_step().axes;
    c.sink.record(&Record::FilteredWrench { t_ns, wrench: f });
    c.sink.record(&Record::Setpoint {
        t_ns,
        setpoint,
        selection,
    });
    c.sink.record(&Record::Controller { t_ns, mode, steps });
    Flow::Continue
}

/// The commanded, nominal and measured TCP at `tick`.
fn record_tcp(c: &mut Ctx<'_>, tick: u64, commanded: Pose, nominal: Pose) {
    let t_ns = c.t_ns(tick);
    let measured = c.cell.measured_tcp();
    for (which, pose) in [
        (TcpKind::Commanded, commanded),
        (TcpKind::Nominal, nominal),
        (TcpKind::Measured, measured),
    ] {
        c.sink.record(&Record::Tcp { t_ns, which, pose });
    }
}

fn task_command(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let tick = t.tick;
    let nominal: PathPoint = c.path.sample(c.supervisor.path_t_s());
    let wait = c.strategy == Strategy::MoveAndWait;
    let mode = c.supervisor.mode();
    if wait && c.cell.robot_running() {
        // The move in progress runs to its end; nothing is sent meanwhile.
        if let Some(last) = c.command.last_target() {
            record_tcp(c, tick, last, nominal.pose);
        }
        return Flow::Continue;
    }
    // A move-and-wait link: the controller steps once per move, on the force after the last.
    let checkpoint = (wait && mode == Mode::ForceControl && !c.supervisor.released()).then(|| {
        let checkpoint = c.control.checkpoint();
        let f = c.sensor.filtered();
        control_step(c, tick, &f);
        checkpoint
    });
    let target = c.command.target(
        tick,
        c.dt_s,
        mode,
        &nominal.pose,
        c.supervisor.anchor(),
        c.control.correction(),
    );
    if let (Some(checkpoint), Some(last), Some(a)) =
        (checkpoint, c.command.last_target(), c.control.schedule())
    {
        // A move that would change the force by less than a tenth of the settling band is not
        // worth a move-and-wait step (its own acceleration would disturb the force more): the
        // robot holds and the controller does not integrate.
        let moved = (target.translation.vector - last.translation.vector).norm();
        if moved < a.min_move_m() && target.rotation.angle_to(&last.rotation) < 1e-4 {
            c.control.restore(checkpoint);
            return Flow::Continue;
        }
    }
    if mode != Mode::Stopping {
        let dev = (target.translation.vector - nominal.pose.translation.vector).norm();
        let rot = target.rotation.angle_to(&nominal.pose.rotation);
        c.faults.monitor_mut().on_deviation(tick, dev, rot);
    }
    let seq = c.command.send(target);
    if let Err(e) = c.cell.command_tcp(seq, &target) {
        c.cell_failed(tick, &e);
    }
    c.faults.monitor_mut().on_command(tick, seq);
    if let Some(on) = c
        .command
        .vacuum(mode, nominal.vacuum, c.supervisor.released())
    {
        if let Err(e) = c.cell.set_output(VACUUM_OUTPUT, on) {
            c.cell_failed(tick, &e);
        }
        c.event(tick, Event::Vacuum { on });
    }
    record_tcp(c, tick, target, nominal.pose);
    Flow::Continue
}

fn task_safety(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let tick = t.tick;
    let acked = c.cell.acked_seq();
    let mut event = event_into(c.sink, c.period_ns);
    c.faults.on_tick(tick, acked, |e| event(tick, e));
    drop(event);
    if c.faults.monitor().is_faulted() && c.supervisor.mode() != Mode::Stopping {
        let start = c.cell.measured_tcp();
        // Back off along the path it came after a collision; else along the tool's −Z, away from
        // whatever the tool is pressing on.
        let dir = c
            .supervisor
            .back_dir()
            .unwrap_or_else(|| -(start.rotation * Vector3::z()));
        let (plan, end_tick) = StopPlan::new(c.cfg, start, dir, tick);
        c.command.stop(plan);
        if let Some(e) = c.supervisor.stop(end_tick) {
            c.event(tick, e);
        }
    }
    if let Some((reason, at)) = c.supervisor.end() {
        if tick >= at {
            c.event(tick, Event::End { reason });
            return Flow::Stop;
        }
    }
    Flow::Continue
}

fn task_telemetry(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let r = c.timing.record(t, c.sink.dropped());
    c.sink.record(&r);
    Flow::Continue
}

/// Where the scene's bodies are, every [`crate::record::SCENE_PERIOD_NS`].
fn task_scene(c: &mut Ctx<'_>, t: &TickInfo) -> Flow {
    let t_ns = c.t_ns(t.tick);
    let cell = &*c.cell;
    let sink = &mut *c.sink;
    c.scene
        .records(t_ns, |i| cell.body_pose(i), |r| sink.record(r));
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
    let ctrl_dt_s = dt_s * f64::from(cfg.schedule.controller_every);
    let control = Control::new(
        build_controller_scaled(cfg, du_scale)?,
        Adaptive::for_link(cfg, &link, strategy, ctrl_dt_s),
    );
    let collision_window = ((link.latency_s + crate::approach::filter_delay_s(cfg) + 0.05)
        / ctrl_dt_s)
        .ceil() as usize;
    let scene_every = (crate::record::SCENE_PERIOD_NS / period_ns).clamp(1, u32::MAX as u64) as u32;
    let mut exec = executive(cfg.schedule.controller_every, command_every, scene_every)?;
    let scene = cell.scene();
    if let Some(scene) = &scene {
        sink.scene(scene);
    }
    let mut ctx = Ctx {
        cfg,
        strategy,
        dt_s,
        period_ns,
        timing: Timing::new(period_ns),
        sensor: Sensor::new(cfg.conditioner(1.0 / dt_s), cfg.record.raw_every),
        supervisor: Supervisor::new(cfg, link.latency_s, collision_window),
        control,
        command: Commander::default(),
        faults: FaultWatch::new(SafetyMonitor::new(limits, 0)),
        scene: SceneBodies::new(scene.as_ref()),
        cell_error: None,
        cell,
        path,
        sink,
    };
    let max_ticks = (cfg.schedule.max_time_s / dt_s).ceil() as u64;
    let end = exec.run(clock, &mut ctx, max_ticks);
    let reason = match (end.stopped, ctx.supervisor.end()) {
        (true, Some((r, _))) => r,
        _ => EndReason::TimeLimit,
    };
    if !end.stopped {
        ctx.event(end.last_tick, Event::End { reason });
    }
    let safety = ctx.faults.monitor();
    let first_fault = safety.first_fault();
    let exit_code = match (first_fault, &ctx.cell_error, reason) {
        (Some(f), _, _) => exit::for_fault(f.cause),
        (None, Some(_), _) => exit::CELL_ERROR,
        (None, None, EndReason::NoContact) => exit::NO_CONTACT,
        (None, None, EndReason::CollisionHeld) => exit::COLLISION_HELD,
        _ => exit::OK,
    };
    let sup = &ctx.supervisor;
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
        faults: safety.faults().collect(),
        exit_code,
        contact_time_s: sup.contact_tick().map(|t| t as f64 * dt_s),
        released: sup.released(),
        clock: clock.stats(),
        dropped: ctx.sink.dropped(),
        cell_error: ctx.cell_error.clone(),
        collision: sup.collided(),
        transfer_peak_residual_n: sup.peak_residual_n(),
    })
}
