//! `cellctl run --robot HOST --sensor SERVICE …`: the controller process of the live cell
//! ([`cellctl_live::run`] does the work; stop behaviour is documented there and in docs/cli.md "Exit
//! codes").

use std::path::PathBuf;
use std::time::Duration;

use anyhow::bail;
use cellctl_lab::scenarios::Scenario;
use cellctl_lab::scenarios::TaskPlan;
use cellctl_live::run::{live_options, run_cell, run_cell_job, CellJob, CellRun, LinkChoice};
use cellctl_live::signals::StopFlag;
use cellctl_runtime::config::{ControllerKind, LoopConfig, Shipped};
use cellctl_runtime::exit;
use cellctl_runtime::task::RunSettings;
use clap::Args;
use nx100::hses::client::FILE_PORT;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Robot controller: HOST[:PORT] or hses://HOST[:PORT] (HSES; the file port is --file-port),
    /// or es://HOST[:PORT] (the NX100's Ethernet Server, TCP; no --job over it).
    #[arg(long)]
    robot: String,
    /// HSES file-control port.
    #[arg(long, default_value_t = FILE_PORT)]
    file_port: u16,
    /// The F/T stream's iceoryx2 service (e.g. `cellctl/ft/default`).
    #[arg(long)]
    sensor: String,
    /// The task: a built-in scenario's nominal path (the emulator's `--plant` must match).
    #[arg(long, value_parser = crate::cli::named::<Scenario>(), default_value_t = Scenario::Hammer)]
    scenario: Scenario,
    /// Plan the nominal path from this cell file instead of the built-in scene.
    #[arg(long, conflicts_with = "job")]
    plan: Option<PathBuf>,
    /// Instead of streaming a path: upload this job, run it on the controller, and supervise it
    /// through the F/T stream (force/torque limits, sensor deadline → HOLD and the fault's code).
    #[arg(long)]
    job: Option<PathBuf>,
    /// Controller on the force-controlled axes.
    #[arg(long, value_parser = crate::cli::named::<ControllerKind>(), default_value_t = ControllerKind::FuzzyPi)]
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
    /// How the loop learns the robot link: `probe` (measure the round trip, the feedback delay
    /// and whether a move replaces one in progress, with two small moves up and back at the path
    /// start), `stream` (assume the project's emulator: 1 kHz replacement) or `wait`
    /// (move-and-wait, what an unmeasured controller gets).
    #[arg(long, default_value = "probe", value_parser = ["probe", "stream", "wait"])]
    link: String,
    /// Sensor deadline (ms). The default allows for a shared host's scheduling stalls (tick lateness of
    /// up to ~100 ms, and the stream crosses two processes); a real-time host can use the
    /// configuration's 2 ms.
    #[arg(long, default_value_t = 250.0)]
    sensor_timeout_ms: f64,
    /// Force components contact detection looks at (default: the force-controlled axes, so the
    /// inertial forces of jerky free-space motion on a shared host cannot fake a contact).
    #[arg(long, value_parser = crate::cli::named::<cellctl_runtime::config::ContactAxes>(), default_value_t = cellctl_runtime::config::ContactAxes::Selected)]
    contact_axes: cellctl_runtime::config::ContactAxes,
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
    #[command(flatten)]
    live: crate::cli::LiveViewArgs,
}

pub fn run(a: RunArgs) -> anyhow::Result<i32> {
    if !(a.move_speed_mm_s > 0.0 && a.move_speed_mm_s <= 2000.0) {
        bail!(
            "--move-speed-mm-s {}: expected 0 < v <= 2000",
            a.move_speed_mm_s
        );
    }
    let stop = StopFlag::on_signals()?;
    // The configuration with the run's own settings, checked once before anything connects: a
    // bad value never moves the robot.
    let base = LoopConfig::load_with(a.config.as_deref(), Shipped::Tuned, &settings(&a))?;

    let rt = a.rt.then(|| {
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let r = cellctl_live::rt::apply(50, Some(cpus - 1));
        for w in &r.warnings {
            eprintln!("warning: real-time setup: {w}");
        }
        r
    });
    let url = super::robot::parse_url(&a.robot)?;
    if url.protocol == nx100::url::Protocol::EthernetServer && a.job.is_some() {
        bail!("--job needs HSES file transfer; the Ethernet Server has none (load the job from the pendant and use `cellctl robot --robot es://… start`)");
    }
    let timeout = Duration::from_millis(a.timeout_ms.max(1));
    let options = live_options(timeout, a.file_port);
    match &a.job {
        Some(job) => job_and_print(&url, options, job, &a, &base, &stop),
        None => path_and_print(&url, options, &a, &base, stop, rt),
    }
}

/// `--job`: the job uploaded, run by the controller and supervised; the summary printed.
fn job_and_print(
    url: &nx100::url::RobotUrl,
    options: nx100::connect::ConnectOptions,
    job: &std::path::Path,
    a: &RunArgs,
    base: &LoopConfig,
    stop: &StopFlag,
) -> anyhow::Result<i32> {
    // The scenario's configuration for the tool it carries; the controller owns the path.
    let planner = TaskPlan {
        scenario: a.scenario,
        cell: a.plan.as_deref(),
        base,
    };
    let s = run_cell_job(CellJob {
        url,
        options,
        job,
        planner: &planner,
        sensor: &a.sensor,
        record: a.record.as_deref(),
        stop,
    })?;
    if a.json {
        println!("{}", serde_json::to_value(&s)?);
    } else {
        println!(
            "job {}: {} (exit {}); peak |F| {:.2} N; faults {:?}{}{}",
            s.job,
            s.end,
            s.exit_code,
            s.peak_force_n,
            s.faults,
            s.no_contact_at.map_or(String::new(), |i| format!(
                "; no contact at release {i} of {} (held, interlock not set: the part is kept)",
                s.releases
            )),
            s.alarm
                .as_ref()
                .map_or(String::new(), |a| format!("; alarm {a}"))
        );
        println!(
            "releases: {} in the job, {} interlocked, {} verified",
            s.releases, s.releases_interlocked, s.releases_verified
        );
    }
    if s.releases > s.releases_interlocked {
        eprintln!(
            "note: {} of the job's {} releases do not wait for an input (`WAIT IN#(n)=ON` before the \
             release, as `cellctl plan` writes with motion.release_input): a missing contact there \
             cannot be caught before the part is released",
            s.releases - s.releases_interlocked,
            s.releases
        );
    }
    Ok(s.exit_code)
}

/// The run's own settings over the loaded configuration.
fn settings(a: &RunArgs) -> RunSettings {
    RunSettings {
        controller: Some(a.controller),
        sensor_timeout_ms: Some(a.sensor_timeout_ms),
        contact_axes: Some(a.contact_axes),
    }
}

/// The force loop on the cell: connected, the link learnt, the task planned for it and run
/// ([`cellctl_live::run::run_cell`]); the summary printed.
fn path_and_print(
    url: &nx100::url::RobotUrl,
    options: nx100::connect::ConnectOptions,
    a: &RunArgs,
    base: &LoopConfig,
    stop: StopFlag,
    rt: Option<cellctl_live::rt::RtReport>,
) -> anyhow::Result<i32> {
    let planner = TaskPlan {
        scenario: a.scenario,
        cell: a.plan.as_deref(),
        base,
    };
    let link = match a.link.as_str() {
        "stream" => LinkChoice::Stream,
        "wait" => LinkChoice::Wait,
        _ => LinkChoice::Probe,
    };
    let run = CellRun {
        url,
        options,
        link,
        planner: &planner,
        sensor: &a.sensor,
        move_speed_mm_s: a.move_speed_mm_s,
        record: a.record.as_deref(),
        live_view: a.live.spec()?,
        stop,
        rt,
        on_probe: &print_probe,
    };
    let Some(s) = run_cell(run)? else {
        return Ok(exit::INTERRUPTED);
    };
    if a.json {
        println!("{}", serde_json::to_value(&s)?);
    } else {
        print_summary(&s);
    }
    Ok(s.exit_code)
}

/// What the link probe measured, as soon as it has (the approach is planned for it).
fn print_probe(p: &cellctl_live::probe::LinkProbe) {
    eprintln!(
        "link probe: round trip {:.2} ms, feedback {:.1} ms, moves {}; a command every {:.1} ms",
        p.round_trip_s * 1e3,
        p.feedback_s * 1e3,
        match p.link.semantics {
            cellctl_runtime::cell::MoveSemantics::Replace => "replace the one running",
            cellctl_runtime::cell::MoveSemantics::Wait => "wait for the one running",
        },
        p.link.command_period_s * 1e3
    );
}

fn print_summary(s: &cellctl_live::run::PathSummary) {
    println!(
        "{} run ended: {} (exit {}); contact {}; faults {}",
        s.controller,
        s.end,
        s.exit_code,
        s.contact_time_s
            .map_or("none".into(), |t| format!("at {t:.3} s")),
        if s.faults.is_empty() {
            "none".to_string()
        } else {
            s.faults.join(", ")
        }
    );
    if let Some(c) = &s.collision {
        println!(
            "  unexpected contact on the transfer at {:.3} s: {:.2} N ({:.2} N explained by the motion); {}",
            c.time_s, c.force_n, c.explained_n, c.reaction
        );
    }
    for m in &s.axes {
        println!(
            "  axis: peak {:.2}, overshoot {:.1} %, settling {:?} s, steady-state error {:.3}",
            m.peak, m.overshoot_pct, m.settling_time_s, m.steady_state_error
        );
    }
    let j = s.jitter.lateness_us;
    println!(
        "  loop jitter (tick lateness): p50 {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, max {:.0} µs; {} overruns, {} ticks skipped",
        j[0], j[1], j[2], j[3], s.jitter.overruns, s.jitter.skipped
    );
    let st = s.stream;
    println!(
        "  sensor stream: {} received, {} lost, {} duplicates, {} out of order; {} moves sent",
        st.received, st.lost, st.duplicates, st.out_of_order, s.moves
    );
    if let Some(e) = &s.cell_error {
        println!("  cell error: {e}");
    }
}
