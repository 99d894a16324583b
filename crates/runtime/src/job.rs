//! Supervision of a job the robot controller executes itself (`cellctl run --job`): every sensor
//! sample is conditioned (gravity, tare, low-pass) and checked by the force loop's safety monitor
//! (force and torque limits, sensor deadline, NaN). A fault holds the robot at once; the job's end,
//! a controller alarm or a stop request ends the supervision.
//!
//! The robot and the sensor are traits, so this runs against any controller link and stream.

use crate::cell::{Pose, WrenchSample};
use crate::clock::Clock;
use crate::config::LoopConfig;
use crate::exit;
use crate::record::{EndReason, Event, Record, RecordSink, TcpKind};
use crate::safety::{Fault, SafetyMonitor};
use crate::Result;

/// Supervision period (µs): the sensor is drained and checked every millisecond.
pub const PERIOD_US: u64 = 1000;
/// The robot's status and position are read every this many periods.
const STATUS_EVERY: u64 = 10;
/// Samples averaged for the tare before the job starts (at most).
const TARE_SAMPLES: u32 = 200;

/// What the supervisor needs of the controller running the job.
pub trait JobRobot {
    /// Starts the (uploaded, named) job.
    fn start_job(&mut self) -> Result<()>;
    /// Whether the job is still running, and the first active alarm, if any.
    fn job_state(&mut self) -> Result<JobState>;
    /// The measured TCP pose in the robot base frame.
    fn measured_tcp(&mut self) -> Result<Pose>;
    /// Holds the robot (best effort: the supervisor is already stopping).
    fn hold(&mut self) -> Result<()>;
}

/// The controller's state as the supervisor polls it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobState {
    /// The job is executing.
    pub running: bool,
    /// An alarm is active: its code and name.
    pub alarm: Option<String>,
}

/// The newest F/T sample of a stream.
pub trait WrenchSource {
    /// The newest sample since the last call (older ones are dropped), if any.
    fn latest(&mut self) -> Result<Option<WrenchSample>>;
}

/// How a supervised job ended.
#[derive(Debug, Clone, PartialEq)]
pub struct JobOutcome {
    /// Why it ended.
    pub end: EndReason,
    /// The process exit code ([`exit`]).
    pub exit_code: i32,
    /// Latched safety faults, in order.
    pub faults: Vec<Fault>,
    /// The controller alarm that ended the job.
    pub alarm: Option<String>,
    /// Largest |F| of the conditioned contact wrench while the job ran (N).
    pub peak_force_n: f64,
    /// Supervision periods run.
    pub ticks: u64,
}

/// Supervises one job: tares while the robot stands, starts the job, then checks every sample
/// until the job ends, a fault latches (robot held), an alarm is raised or `stop()` is true.
pub fn supervise(
    cfg: &LoopConfig,
    robot: &mut dyn JobRobot,
    sensor: &mut dyn WrenchSource,
    clock: &mut dyn Clock,
    sink: &mut dyn RecordSink,
    stop: &dyn Fn() -> bool,
) -> Result<JobOutcome> {
    let mut limits = cfg.safety_limits(PERIOD_US as f64);
    // The controller follows its own path: no deviation or acknowledgement to watch.
    limits.max_deviation_m = f64::INFINITY;
    limits.max_rotation_rad = f64::INFINITY;
    limits.ack_timeout_ticks = u64::MAX / 4;
    let mut safety = SafetyMonitor::new(limits, 0);
    let mut cond = cfg.conditioner(1e6 / PERIOD_US as f64);
    cond.tare(cfg.conditioning.tare_samples.min(TARE_SAMPLES));
    let mut pose = robot.measured_tcp()?;
    let mut started = false;
    let mut end = EndReason::PathComplete;
    let mut alarm = None;
    let mut peak = 0.0f64;
    let mut ticks = 0;
    let mut last_t_ns;
    loop {
        let info = clock.next_tick();
        let tick = info.tick + 1;
        let t_ns = clock.time_ns(info.tick);
        last_t_ns = t_ns;
        ticks += 1;
        if stop() {
            end = EndReason::CellError;
            break;
        }
        let sample = sensor.latest()?;
        safety.on_sample(tick, sample.as_ref().map(|s| &s.wrench));
        if let Some(s) = sample {
            sink.record(&Record::RawWrench {
                t_ns,
                seq: s.seq,
                wrench: s.wrench,
            });
            let f = cond.push(&s.wrench, &pose.rotation);
            if started {
                safety.on_wrench(tick, &f);
                peak = peak.max((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt());
            }
            sink.record(&Record::FilteredWrench { t_ns, wrench: f });
        }
        if !started && !cond.taring() {
            sink.record(&Record::Event {
                t_ns,
                event: Event::Tare { bias: cond.bias() },
            });
            robot.start_job()?;
            started = true;
        }
        if safety.is_faulted() {
            let _ = robot.hold();
            end = EndReason::Fault;
            for f in safety.faults() {
                sink.record(&Record::Event {
                    t_ns,
                    event: Event::from(f),
                });
            }
            break;
        }
        if started && tick.is_multiple_of(STATUS_EVERY) {
            let st = robot.job_state()?;
            pose = robot.measured_tcp()?;
            sink.record(&Record::Tcp {
                t_ns,
                which: TcpKind::Measured,
                pose,
            });
            if st.alarm.is_some() {
                alarm = st.alarm;
                end = EndReason::CellError;
                break;
            }
            if !st.running {
                break;
            }
        }
    }
    if end != EndReason::PathComplete {
        let _ = robot.hold();
    }
    sink.record(&Record::Event {
        t_ns: last_t_ns,
        event: Event::End { reason: end },
    });
    let exit_code = match (end, safety.first_fault()) {
        (_, Some(f)) => exit::for_fault(f.cause),
        (EndReason::CellError, _) if stop() => exit::INTERRUPTED,
        (EndReason::CellError, _) => exit::CELL_ERROR,
        _ => exit::OK,
    };
    Ok(JobOutcome {
        end,
        exit_code,
        faults: safety.faults().collect(),
        alarm,
        peak_force_n: peak,
        ticks,
    })
}
