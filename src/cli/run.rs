//! `cellctl run --robot HOST --sensor SERVICE …`: the controller process of the live cell. It
//! connects to the robot over HSES, subscribes to the F/T stream, runs the force loop on the real
//! clock, sends the corrected moves, records everything and stops safely on any fault.
//!
//! Stop behaviour (documented in README "Exit codes"): on a latched fault the loop first runs its
//! stop sequence (hold the measured pose, back off along tool −Z, vacuum kept), then this process
//! sets HOLD ON; the servo is left on so the operator can inspect and recover. On SIGINT/SIGTERM it
//! sets HOLD ON at once, finishes the log and exits 130.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use cellctl::clock::RealClock;
use cellctl::config::{ControllerKind, LoopConfig};
use cellctl::force_loop::run as run_loop;
use cellctl::livecell::{move_to, pose_of, LiveCell};
use cellctl::record::{MemoryLog, RecordSink, Tee};
use cellctl::recorder::{Backpressure, McapRecorder};
use cellctl::scenarios::Scenario;
use cellctl::stream::FtSubscriber;
use clap::Args;
use nx100::client::{Client, ClientConfig, FILE_PORT, ROBOT_PORT};
use serde_json::json;

/// Exit code after SIGINT/SIGTERM (128 + 2, the shell's convention).
pub const INTERRUPTED: i32 = 130;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Robot controller: HOST or HOST:PORT (HSES robot port; the file port is --file-port).
    #[arg(long)]
    robot: String,
    /// HSES file-control port.
    #[arg(long, default_value_t = FILE_PORT)]
    file_port: u16,
    /// The F/T stream's iceoryx2 service (e.g. `cellctl/ft/default`).
    #[arg(long)]
    sensor: String,
    /// The task: a built-in scenario's nominal path (the emulator's `--plant` must match).
    #[arg(long, value_enum, default_value_t = Scenario::Hammer)]
    scenario: Scenario,
    /// Plan the nominal path from this cell file instead of the built-in scene.
    #[arg(long, conflicts_with = "job")]
    plan: Option<PathBuf>,
    /// Instead of streaming a path: upload this job, run it on the controller, and supervise it
    /// through the F/T stream (force/torque limits, sensor deadline → HOLD and the fault's code).
    #[arg(long)]
    job: Option<PathBuf>,
    /// Controller on the force-controlled axes.
    #[arg(long, value_enum, default_value_t = ControllerKind::FuzzyPi)]
    controller: ControllerKind,
    /// Loop configuration; default: the shipped `examples/tuned.toml`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Record the run (MCAP; drop-and-count under back-pressure, as real time requires).
    #[arg(long)]
    record: Option<PathBuf>,
    /// Highest speed of a corrective move (mm/s); each move's speed is its distance over the time
    /// since the previous one, up to this.
    #[arg(long, default_value_t = 1500.0)]
    move_speed_mm_s: f64,
    /// Sensor deadline (ms). The default allows for this VM's scheduling stalls (tick lateness of
    /// up to ~100 ms, and the stream crosses two processes); a real-time host can use the
    /// configuration's 2 ms.
    #[arg(long, default_value_t = 250.0)]
    sensor_timeout_ms: f64,
    /// Force components contact detection looks at (default: the force-controlled axes, so the
    /// inertial forces of jerky free-space motion on a shared host cannot fake a contact).
    #[arg(long, value_enum, default_value_t = cellctl::config::ContactAxes::Selected)]
    contact_axes: cellctl::config::ContactAxes,
    /// HSES reply timeout (ms). The reference suggests 0.5–1 s; a move is never repeated after a
    /// timeout (it may have been executed), so a lost reply ends the run with the robot held.
    #[arg(long, default_value_t = 500)]
    timeout_ms: u64,
    /// Real-time hygiene: mlockall, SCHED_FIFO 50, pin to the last CPU (warnings if refused).
    #[arg(long)]
    rt: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

fn robot_addr(s: &str) -> (String, u16) {
    match s.rsplit_once(':') {
        Some((h, p)) if p.parse::<u16>().is_ok() && !h.is_empty() => {
            (h.to_string(), p.parse().expect("checked"))
        }
        _ => (s.to_string(), ROBOT_PORT),
    }
}

pub fn run(a: RunArgs) -> anyhow::Result<i32> {
    if !(a.move_speed_mm_s > 0.0 && a.move_speed_mm_s <= 2000.0) {
        bail!(
            "--move-speed-mm-s {}: expected 0 < v <= 2000",
            a.move_speed_mm_s
        );
    }
    if a.sensor_timeout_ms.is_nan() || a.sensor_timeout_ms <= 0.0 {
        bail!("--sensor-timeout-ms {}: expected > 0", a.sensor_timeout_ms);
    }
    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, interrupted.clone())
            .context("installing the signal handler")?;
    }
    let base = match &a.config {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            LoopConfig::from_toml(&text, &p.display().to_string())?
        }
        None => LoopConfig::from_toml(crate::cli::paper::TUNED, "examples/tuned.toml")?,
    };
    let k = a.scenario.default_stiffness_n_per_m();
    let built = match &a.plan {
        Some(cell) => {
            cellctl::scenarios::build_from_cell(a.scenario, cell, k, 0.0, [0.0; 3], 1, &base)?
        }
        None => cellctl::scenarios::build(a.scenario, k, 0.0, [0.0; 3], 1, &base)?,
    };
    let mut cfg = built.config;
    cfg.controller.kind = a.controller;
    cfg.safety.sensor_timeout_ms = a.sensor_timeout_ms;
    cfg.contact.axes = a.contact_axes;
    cfg.validate()?;

    let rt = a.rt.then(|| {
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let r = cellctl::rt::apply(50, Some(cpus - 1));
        for w in &r.warnings {
            eprintln!("warning: real-time setup: {w}");
        }
        r
    });

    let (host, port) = robot_addr(&a.robot);
    let ccfg = ClientConfig {
        timeout: Duration::from_millis(a.timeout_ms.max(1)),
        ..ClientConfig::default()
    };
    let mut robot = Client::connect_ports(&host, port, a.file_port, ccfg)?;
    let s = robot.status()?;
    if !s.remote() || !s.play() {
        bail!(
            "robot {}: needs play mode and command remote (status data1 {:#04x})",
            robot.robot_addr(),
            s.data1
        );
    }
    if s.alarm() || s.error() {
        bail!(
            "robot {}: an alarm or error is active; reset it first",
            robot.robot_addr()
        );
    }
    if !s.servo_on() {
        eprintln!("servo off: turning it on");
        robot.servo(true)?;
    }
    robot.hold(false)?;
    if let Some(job) = &a.job {
        return super::run_job::run(super::run_job::JobRun {
            robot,
            job,
            sensor: &a.sensor,
            cfg,
            record: a.record.as_deref(),
            interrupted,
            json: a.json,
        });
    }
    // Start where the path starts: a blocking move there first if the robot is elsewhere.
    let start = cellctl::path::NominalPath::sample(&built.path, 0.0).pose;
    let here = pose_of(&robot.position(true)?);
    if (here.translation.vector - start.translation.vector).norm() > 0.002
        || here.rotation.angle_to(&start.rotation) > 1f64.to_radians()
    {
        eprintln!("moving to the path start");
        robot.move_cartesian(move_to(&start, 100.0)?)?;
        let t0 = Instant::now();
        while robot.status()?.running() {
            // SIGINT/SIGTERM while moving there: stop the robot first.
            if interrupted.load(Ordering::Relaxed) {
                robot.hold(true)?;
                eprintln!("interrupted: robot held");
                return Ok(INTERRUPTED);
            }
            if t0.elapsed() > Duration::from_secs(60) {
                robot.hold(true)?;
                bail!("the move to the path start did not finish in 60 s (robot held)");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    let mut sensor = FtSubscriber::new(&a.sensor)?;
    let waited = Instant::now();
    loop {
        if sensor.drain_latest()?.is_some() {
            break;
        }
        if waited.elapsed() > Duration::from_secs(3) {
            bail!(
                "no samples on `{}` in 3 s (is `cellctl sensor` running?)",
                a.sensor
            );
        }
        sensor.wait(Duration::from_millis(50))?;
    }
    let mut cell = LiveCell::new(robot, sensor, a.move_speed_mm_s, interrupted.clone())?;
    let mut clock = RealClock::new(cfg.schedule.tick_us as u64 * 1000);
    let mut memory = MemoryLog::new(false);
    let wall = Instant::now();
    let outcome = match &a.record {
        Some(p) => {
            let mut mcap = McapRecorder::create(p, Backpressure::Drop)?;
            let out = {
                let mut tee = Tee(&mut memory, &mut mcap as &mut dyn RecordSink);
                run_loop(&cfg, &mut cell, &built.path, &mut clock, &mut tee)
            };
            mcap.finish()?;
            out?
        }
        None => run_loop(&cfg, &mut cell, &built.path, &mut clock, &mut memory)?,
    };
    let was_interrupted = interrupted.load(Ordering::Relaxed);
    if outcome.first_fault.is_some() || outcome.cell_error.is_some() || was_interrupted {
        // Stop the robot where the stop sequence left it; the servo stays on (documented).
        if let Err(e) = cell.robot().hold(true) {
            eprintln!("warning: HOLD ON failed: {e}");
        }
    }
    let series = cellctl::metrics::LogSeries::from_records(&memory.records);
    let axes = series.axis_metrics();
    let stream = cell.stream_stats();
    let code = if was_interrupted {
        INTERRUPTED
    } else {
        outcome.exit_code
    };
    let summary = json!({
        "controller": a.controller.name(),
        "end": outcome.end,
        "exit_code": code,
        "contact": outcome.contact_time_s.is_some(),
        "contact_time_s": outcome.contact_time_s,
        "faults": outcome.faults.iter().map(|f| f.cause.name()).collect::<Vec<_>>(),
        "cell_error": outcome.cell_error,
        "axes": axes,
        // Ticks run; on the real clock late ticks are skipped, so wall time is the run's length.
        "ticks_run": outcome.ticks,
        "wall_time_s": wall.elapsed().as_secs_f64(),
        "moves": cell.moves,
        "jitter": outcome.clock,
        "stream": stream,
        "records_dropped": outcome.dropped,
        "rt": rt,
    });
    if a.json {
        println!("{summary}");
    } else {
        println!(
            "{} run ended: {:?} (exit {code}); contact {}; faults {:?}",
            a.controller.name(),
            outcome.end,
            outcome
                .contact_time_s
                .map_or("none".into(), |t| format!("at {t:.3} s")),
            summary["faults"]
        );
        for m in &axes {
            println!(
                "  axis: peak {:.2}, overshoot {:.1} %, settling {:?} s, steady-state error {:.3}",
                m.peak, m.overshoot_pct, m.settling_time_s, m.steady_state_error
            );
        }
        let j = outcome.clock.lateness_us;
        println!(
            "  loop jitter (tick lateness): p50 {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, max {:.0} µs; {} overruns, {} ticks skipped",
            j[0], j[1], j[2], j[3], outcome.clock.overruns, outcome.clock.skipped
        );
        println!(
            "  sensor stream: {} received, {} lost, {} duplicates, {} out of order; {} moves sent",
            stream.received, stream.lost, stream.duplicates, stream.out_of_order, cell.moves
        );
        if let Some(e) = &outcome.cell_error {
            println!("  cell error: {e}");
        }
    }
    Ok(code)
}
