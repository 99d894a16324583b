//! `cellctl run --job JOB.JBI`: the robot controller executes an INFORM job while this process
//! supervises it through the F/T stream. The job is uploaded (replacing a job of that name), selected
//! and started; every sensor sample is conditioned (gravity, tare, low-pass) and checked by the same
//! safety monitor as the force loop (force and torque limits, sensor deadline, NaN). A fault sets
//! HOLD ON at once and exits with the fault's code; the job ending exits 0; a controller alarm exits 3.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use cellctl::clock::{Clock, RealClock};
use cellctl::conditioning::{Conditioner, ToolLoad};
use cellctl::config::LoopConfig;
use cellctl::livecell::pose_of;
use cellctl::record::{EndReason, Event, Record, RecordSink, TcpKind};
use cellctl::recorder::{Backpressure, McapRecorder};
use cellctl::safety::{SafetyLimits, SafetyMonitor};
use cellctl::stream::FtSubscriber;
use nx100::client::Client;
use serde_json::json;

/// Supervision period: the sensor is drained and checked every millisecond (ns).
const PERIOD_NS: u64 = 1_000_000;

pub struct JobRun<'a> {
    pub robot: Client,
    pub job: &'a std::path::Path,
    pub sensor: &'a str,
    pub cfg: LoopConfig,
    pub record: Option<&'a std::path::Path>,
    pub interrupted: Arc<AtomicBool>,
    pub json: bool,
}

pub fn run(j: JobRun<'_>) -> anyhow::Result<i32> {
    let JobRun {
        mut robot,
        job,
        sensor,
        cfg,
        record,
        interrupted,
        json,
    } = j;
    let text = std::fs::read(job).with_context(|| format!("reading {}", job.display()))?;
    let name = job
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_uppercase())
        .context("--job needs a file name")?;
    if robot
        .files("")?
        .iter()
        .any(|f| f.eq_ignore_ascii_case(&name))
    {
        robot.delete(&name)?;
    }
    robot.upload(&name, &text)?;
    let mut sub = FtSubscriber::new(sensor)?;
    let waited = Instant::now();
    while sub.drain_latest()?.is_none() {
        if waited.elapsed() > Duration::from_secs(3) {
            bail!("no samples on `{sensor}` in 3 s (is `cellctl sensor` running?)");
        }
        sub.wait(Duration::from_millis(50))?;
    }
    let s = &cfg.safety;
    let mut safety = SafetyMonitor::new(
        SafetyLimits {
            max_force_n: s.max_force_n,
            max_torque_nm: s.max_torque_nm,
            // One tick per millisecond.
            sensor_timeout_ticks: (s.sensor_timeout_ms.ceil() as u64).max(1),
            max_deviation_m: f64::INFINITY,
            max_rotation_rad: f64::INFINITY,
            ack_timeout_ticks: u64::MAX / 4,
        },
        0,
    );
    let mut cond = Conditioner::new(
        ToolLoad {
            mass_kg: cfg.conditioning.tool_mass_kg,
            com_m: cfg.conditioning.tool_com_m,
        },
        cfg.conditioning.lowpass_hz,
        1000.0,
    );
    cond.tare(cfg.conditioning.tare_samples.min(200));
    let mut mcap = record
        .map(|p| McapRecorder::create(p, Backpressure::Drop))
        .transpose()?;
    let mut sink = |r: &Record| {
        if let Some(m) = &mut mcap {
            m.record(r);
        }
    };
    // Tare while standing, then start the job.
    let mut pose = pose_of(&robot.position(true)?);
    let start = Instant::now();
    let mut clock = RealClock::new(PERIOD_NS);
    let mut started = false;
    let mut end = EndReason::PathComplete;
    let mut alarm = None;
    let mut peak = 0.0f64;
    loop {
        // The real clock sleeps to each deadline and skips rather than bursts when late.
        let tick = clock.next_tick().tick + 1;
        let t_ns = start.elapsed().as_nanos() as u64;
        if interrupted.load(Ordering::Relaxed) {
            end = EndReason::CellError;
            break;
        }
        let sample = sub.drain_latest()?;
        safety.on_sample(tick, sample.as_ref().map(|s| s.wrench()).as_ref());
        if let Some(s) = sample {
            sink(&Record::RawWrench {
                t_ns,
                seq: s.seq,
                wrench: s.wrench(),
            });
            let f = cond.push(&s.wrench(), &pose.rotation);
            if started {
                safety.on_wrench(tick, &f);
                peak = peak.max((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt());
            }
            sink(&Record::FilteredWrench { t_ns, wrench: f });
        }
        if !started && !cond.taring() {
            sink(&Record::Event {
                t_ns,
                event: Event::Tare { bias: cond.bias() },
            });
            robot.select_job(&name)?;
            robot.start_job()?;
            started = true;
        }
        if safety.is_faulted() {
            let _ = robot.hold(true);
            end = EndReason::Fault;
            for f in safety.faults() {
                sink(&Record::Event {
                    t_ns,
                    event: Event::from(f),
                });
            }
            break;
        }
        if started && tick.is_multiple_of(10) {
            let st = robot.status()?;
            pose = pose_of(&robot.position(true)?);
            sink(&Record::Tcp {
                t_ns,
                which: TcpKind::Measured,
                pose,
            });
            if st.alarm() {
                alarm = robot
                    .alarms()?
                    .first()
                    .map(|a| format!("{} {}", a.code, a.name));
                end = EndReason::CellError;
                break;
            }
            if !st.running() {
                break;
            }
        }
    }
    let t_ns = start.elapsed().as_nanos() as u64;
    if end != EndReason::PathComplete {
        let _ = robot.hold(true);
    }
    sink(&Record::Event {
        t_ns,
        event: Event::End { reason: end },
    });
    if let Some(m) = mcap {
        m.finish()?;
    }
    let code = match (end, safety.first_fault()) {
        (_, Some(f)) => cellctl::exit::for_fault(f.cause),
        (EndReason::CellError, _) if interrupted.load(Ordering::Relaxed) => super::run::INTERRUPTED,
        (EndReason::CellError, _) => cellctl::exit::CELL_ERROR,
        _ => cellctl::exit::OK,
    };
    let faults: Vec<&str> = safety.faults().map(|f| f.cause.name()).collect();
    let summary = json!({"job": name, "end": end, "exit_code": code, "faults": faults,
        "alarm": alarm, "peak_force_n": peak, "seconds": start.elapsed().as_secs_f64(),
        "stream": sub.stats});
    if json {
        println!("{summary}");
    } else {
        println!(
            "job {name}: {end:?} (exit {code}); peak |F| {peak:.2} N; faults {faults:?}{}",
            alarm.map_or(String::new(), |a| format!("; alarm {a}"))
        );
    }
    Ok(code)
}
