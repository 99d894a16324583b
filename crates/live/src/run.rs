//! The controller process of the live cell (`cellctl run`): connect to the robot, then either run
//! the force loop on the real clock along a nominal path ([`run_cell`]: connect, learn the link,
//! plan the task for it, [`run_path`]) or let the controller execute a job under F/T supervision
//! ([`run_job`]).
//!
//! Stop behaviour: on a latched fault the force loop first runs its stop sequence (hold the
//! measured pose, back off along tool −Z, vacuum kept), then HOLD ON is set; the servo is left on
//! so the operator can inspect and recover. On SIGINT/SIGTERM HOLD ON is set at once, the log is
//! finished and the exit code is [`exit::INTERRUPTED`].

use std::path::Path;
use std::time::{Duration, Instant};

use cellctl_runtime::cell::{Pose, WrenchSample};
use cellctl_runtime::clock::{ClockStats, RealClock};
use cellctl_runtime::config::LoopConfig;
use cellctl_runtime::exit;
use cellctl_runtime::force_loop::{self, RunOutcome};
use cellctl_runtime::job::{self, JobOutcome, JobPlan, JobRobot, JobState, Release, WrenchSource};
use cellctl_runtime::metrics::{AxisMetrics, LogSeries};
use cellctl_runtime::path::NominalPath;
use cellctl_runtime::record::{EndReason, MemoryLog, Tee};
use cellctl_runtime::recorder::{Backpressure, McapRecorder};
use nx100::connect::{ConnectOptions, Connection};
use nx100::hses::client::Client;
use nx100::url::RobotUrl;
use serde::Serialize;

use cellctl_runtime::task::TaskPlanner;

use crate::link::{LinkError, RobotLink};
use crate::livecell::{pose_of, LiveCell};
use crate::probe::LinkProbe;
use crate::rt::RtReport;
use crate::signals::StopFlag;
use crate::stream::{FtSubscriber, StreamStats};
use crate::{Error, Result};

/// How long to wait for the first sensor sample.
const FIRST_SAMPLE_WAIT: Duration = Duration::from_secs(3);
/// Longest move to the path start.
const MOVE_TO_START_WAIT: Duration = Duration::from_secs(60);
/// Speed of the move to the path start (mm/s).
const MOVE_TO_START_MM_S: f64 = 100.0;

/// Connects to the controller at `url` over the protocol it names (`hses://`, `es://` or a bare
/// host: [`nx100::connect::connect`]) and makes it ready to move ([`make_ready`]).
pub fn connect_ready(url: &RobotUrl, options: &ConnectOptions) -> Result<Connection> {
    let mut c = nx100::connect::connect(url, options).map_err(|e| match e {
        nx100::robot::RobotError::Hses(e) => Error::Robot(e),
        e => link_err(e),
    })?;
    make_ready(c.robot())?;
    Ok(c)
}

/// The live cell's connection settings: the HSES reply `timeout` and `file_port`, and the
/// Ethernet Server (whose commands are slower than HSES's) at least 1 s.
pub fn live_options(timeout: Duration, file_port: u16) -> ConnectOptions {
    ConnectOptions {
        hses: nx100::hses::client::ClientConfig {
            timeout,
            ..Default::default()
        },
        file_port,
        es: nx100::es::client::EsConfig {
            timeout: timeout.max(Duration::from_millis(1000)),
            keep_alive: -1,
        },
    }
}

/// A connection as the live cell's robot link.
pub fn into_link(c: Connection) -> Box<dyn RobotLink> {
    match c {
        Connection::Hses(c) => Box::new(c),
        Connection::Es(c) => Box::new(c),
    }
}

/// A link error as the live cell's error, its source kept.
fn link_err(e: LinkError) -> Error {
    Error::Runtime(cellctl_runtime::Error::Cell {
        message: "robot link".into(),
        source: Some(Box::new(e)),
    })
}

/// Play mode, command remote and no alarm are required; the servo is switched on and HOLD
/// released.
pub fn make_ready<R: RobotLink + ?Sized>(robot: &mut R) -> Result<()> {
    let s = robot.status().map_err(link_err)?;
    if !s.remote() || !s.play() {
        return Err(Error::Invalid {
            what: format!("robot {}: status data1 {:#04x}", robot.describe(), s.data1),
            expected: "play mode and command remote".into(),
        });
    }
    if s.alarm() || s.error() {
        return Err(Error::Invalid {
            what: format!("robot {}: an alarm or error is active", robot.describe()),
            expected: "no alarm (reset it first)".into(),
        });
    }
    if !s.servo_on() {
        eprintln!("servo off: turning it on");
        robot.servo(true).map_err(link_err)?;
    }
    robot.hold(false).map_err(link_err)?;
    Ok(())
}

/// Subscribes to `service` and waits for its first sample.
pub fn subscribe_live(service: &str) -> Result<FtSubscriber> {
    let mut sub = FtSubscriber::new(service)?;
    let waited = Instant::now();
    while sub.drain_latest()?.is_none() {
        if waited.elapsed() > FIRST_SAMPLE_WAIT {
            return Err(Error::Timeout {
                what: format!("no samples on `{service}` (is `cellctl sensor` running?)"),
                waited_s: FIRST_SAMPLE_WAIT.as_secs_f64(),
            });
        }
        sub.wait(Duration::from_millis(50))?;
    }
    Ok(sub)
}

/// The live cell for a slow calibration press (`cellctl calibrate tool --robot …`): the robot and
/// the F/T stream ticked every millisecond on the real clock, the vacuum wired as `io` says,
/// where the robot stands now (the
/// operator puts the held part a few millimetres above a rigid surface first). The robot is made
/// ready (alarms reset, servo on) and HOLD is released.
pub fn press_cell(
    mut robot: Box<dyn RobotLink>,
    sensor: &str,
    link: cellctl_runtime::cell::LinkInfo,
    io: cellctl_runtime::config::Io,
    move_speed_mm_s: f64,
    stop: StopFlag,
) -> Result<crate::livecell::Paced<LiveCell>> {
    make_ready(robot.as_mut())?;
    let sensor = subscribe_live(sensor)?;
    let mut cell = LiveCell::new(robot, sensor, move_speed_mm_s, stop)?
        .with_link(link)
        .with_io(io);
    if link.semantics == cellctl_runtime::cell::MoveSemantics::Wait {
        // Each small step at 10 mm/s: the press's pace is its steps' cadence, every sample at rest.
        cell = cell.with_fixed_move_speed(10.0);
    }
    Ok(crate::livecell::Paced::new(cell, 0.001))
}

/// A force-loop run on the live cell.
#[derive(Debug)]
pub struct PathRun<'a> {
    /// What to run: the path, the checked loop configuration, the cell as planned.
    pub task: &'a cellctl_runtime::task::Task,
    /// The F/T stream's service.
    pub sensor: &'a str,
    /// Highest speed of a corrective move (mm/s).
    pub move_speed_mm_s: f64,
    /// Record the run here (MCAP, drop-and-count under back-pressure).
    pub record: Option<&'a Path>,
    /// Serve the run live to the Foxglove app.
    pub live_view: Option<crate::view::LiveViewSpec>,
    /// SIGINT/SIGTERM.
    pub stop: StopFlag,
    /// Real-time hygiene applied before the run, if asked for.
    pub rt: Option<RtReport>,
    /// The robot link the loop commands by (measured with [`crate::probe::probe`], or assumed).
    pub link: cellctl_runtime::cell::LinkInfo,
}

/// What a live force-loop run did (the JSON of `cellctl run --json`).
#[derive(Debug, Clone, Serialize)]
pub struct PathSummary {
    /// Controller name.
    pub controller: &'static str,
    /// Why the run ended.
    pub end: EndReason,
    /// The process exit code.
    pub exit_code: i32,
    /// Whether contact was declared.
    pub contact: bool,
    /// When (s).
    pub contact_time_s: Option<f64>,
    /// Latched faults by name.
    pub faults: Vec<&'static str>,
    /// The unexpected contact a transfer met, and the reaction taken.
    pub collision: Option<cellctl_runtime::force_loop::CollisionReport>,
    /// The cell's error, if it failed.
    pub cell_error: Option<String>,
    /// Per force-controlled axis metrics.
    pub axes: Vec<AxisMetrics>,
    /// Ticks run; on the real clock late ticks are skipped, so wall time is the run's length.
    pub ticks_run: u64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// Moves sent.
    pub moves: u64,
    /// Tick lateness.
    pub jitter: ClockStats,
    /// Sensor stream counters.
    pub stream: StreamStats,
    /// Records the recorder dropped.
    pub records_dropped: u64,
    /// Real-time hygiene applied.
    pub rt: Option<RtReport>,
    /// The link the loop commanded by.
    pub link: cellctl_runtime::cell::LinkInfo,
    /// What the probe measured, if it ran ([`run_cell`] fills it in).
    pub probe: Option<crate::probe::LinkProbe>,
}

/// How the live run learns the robot link before the approach is planned for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkChoice {
    /// Measure it ([`crate::probe::probe`]).
    Probe,
    /// Assume the streaming link ([`crate::livecell::STREAMING_LINK`]).
    Stream,
    /// Assume a move-and-wait link nobody has measured
    /// ([`LinkInfo::UNKNOWN`](cellctl_runtime::cell::LinkInfo::UNKNOWN)).
    Wait,
}

/// A force-loop run on a real (or emulated) cell, from its robot's address to the summary.
pub struct CellRun<'a> {
    /// The controller (`hses://`, `es://` or a bare host).
    pub url: &'a RobotUrl,
    /// How to connect ([`live_options`]).
    pub options: ConnectOptions,
    /// How the link is learnt.
    pub link: LinkChoice,
    /// What plans the task once the link is known.
    pub planner: &'a dyn TaskPlanner,
    /// The F/T stream's service.
    pub sensor: &'a str,
    /// Highest speed of a corrective move (mm/s).
    pub move_speed_mm_s: f64,
    /// Record the run here (MCAP, drop-and-count under back-pressure).
    pub record: Option<&'a Path>,
    /// Serve the run live to the Foxglove app.
    pub live_view: Option<crate::view::LiveViewSpec>,
    /// SIGINT/SIGTERM.
    pub stop: StopFlag,
    /// Real-time hygiene applied before the run, if asked for.
    pub rt: Option<RtReport>,
    /// Told what the probe measured as soon as it has (before anything else moves).
    pub on_probe: &'a dyn Fn(&LinkProbe),
}

impl std::fmt::Debug for CellRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CellRun")
            .field("url", &self.url)
            .field("link", &self.link)
            .field("sensor", &self.sensor)
            .field("move_speed_mm_s", &self.move_speed_mm_s)
            .field("record", &self.record)
            .finish_non_exhaustive()
    }
}

/// Connects to the controller and makes it ready ([`connect_ready`]), learns the link as
/// `r.link` says, plans the task for it and runs it ([`run_path`]); the summary carries the
/// probe's measurement. `Ok(None)` when a stop request came before the loop ran.
pub fn run_cell(r: CellRun<'_>) -> Result<Option<PathSummary>> {
    let mut robot = into_link(connect_ready(r.url, &r.options)?);
    let (link, probe) = match r.link {
        LinkChoice::Stream => (crate::livecell::STREAMING_LINK, None),
        LinkChoice::Wait => (cellctl_runtime::cell::LinkInfo::UNKNOWN, None),
        LinkChoice::Probe => {
            let p = crate::probe::probe(robot.as_mut())?;
            (r.on_probe)(&p);
            (p.link, Some(p))
        }
    };
    let task = r.planner.plan_task(Some(link)).map_err(Error::Plan)?;
    let run = PathRun {
        task: &task,
        sensor: r.sensor,
        move_speed_mm_s: r.move_speed_mm_s,
        record: r.record,
        live_view: r.live_view,
        stop: r.stop,
        rt: r.rt,
        link,
    };
    let Some(mut s) = run_path(robot, run)? else {
        return Ok(None);
    };
    s.probe = probe;
    Ok(Some(s))
}

/// Moves `robot` to `start` unless it is there already (within 2 mm and 1°), waiting for the move to
/// end; a stop request or the deadline holds the robot. `Ok(false)` when interrupted.
fn move_to_start(robot: &mut dyn RobotLink, start: &Pose, stop: &StopFlag) -> Result<bool> {
    let here = robot.measured_tcp().map_err(link_err)?;
    if (here.translation.vector - start.translation.vector).norm() <= 0.002
        && here.rotation.angle_to(&start.rotation) <= 1f64.to_radians()
    {
        return Ok(true);
    }
    eprintln!("moving to the path start");
    robot
        .move_linear(start, MOVE_TO_START_MM_S)
        .map_err(link_err)?;
    let t0 = Instant::now();
    while robot.status().map_err(link_err)?.running() {
        if stop.is_set() {
            robot.hold(true).map_err(link_err)?;
            eprintln!("interrupted: robot held");
            return Ok(false);
        }
        if t0.elapsed() > MOVE_TO_START_WAIT {
            robot.hold(true).map_err(link_err)?;
            return Err(Error::Timeout {
                what: "the move to the path start did not finish (robot held)".into(),
                waited_s: MOVE_TO_START_WAIT.as_secs_f64(),
            });
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Ok(true)
}

/// Runs the force loop on the real clock: to the path start, wait for the stream, then the loop;
/// HOLD ON after a fault, a cell error or a stop request. `Ok(None)` when a stop request came
/// during the move to the start (robot held, no loop run).
pub fn run_path(mut robot: Box<dyn RobotLink>, r: PathRun<'_>) -> Result<Option<PathSummary>> {
    let cfg = r.task.config();
    // The view (and its wait for the app) before anything runs: once the real clock is made,
    // a wait would be lateness the loop catches up on, and the path would jump ahead.
    let mut live = r.live_view.map(|v| v.start()).transpose()?;
    let start = r.task.path().sample(0.0).pose;
    if !move_to_start(robot.as_mut(), &start, &r.stop)? {
        return Ok(None);
    }
    let link = r.link;
    let sensor = subscribe_live(r.sensor)?;
    let mut cell = LiveCell::new(robot, sensor, r.move_speed_mm_s, r.stop.clone())?
        .with_link(link)
        .with_io(cfg.io)
        .with_scene(Some(r.task.scene().clone()));
    let mut clock = RealClock::new(cfg.schedule.tick_us as u64 * 1000);
    let mut memory = MemoryLog::new(false);
    eprintln!(
        "control loop running: {} Hz, {} via {}",
        1_000_000 / cfg.schedule.tick_us.max(1),
        match link.semantics {
            cellctl_runtime::cell::MoveSemantics::Replace => "streaming moves",
            cellctl_runtime::cell::MoveSemantics::Wait => "one move at a time",
        },
        cell.robot().describe()
    );
    let mut mcap = r
        .record
        .map(|p| McapRecorder::create(p, Backpressure::Drop))
        .transpose()?;
    let wall = Instant::now();
    let outcome = {
        let mut outputs = Tee(&mut mcap, &mut live);
        let mut tee = Tee(&mut memory, &mut outputs);
        force_loop::run_task(r.task, &mut cell, &mut clock, &mut tee)
    };
    if let Some(m) = mcap {
        m.finish()?;
    }
    drop(live);
    let outcome: RunOutcome = outcome?;
    let interrupted = r.stop.is_set();
    if outcome.first_fault.is_some()
        || outcome.cell_error.is_some()
        || interrupted
        || outcome.end == EndReason::NoContact
    {
        // Stop the robot where the stop sequence (or, without contact, the path) left it; the
        // servo stays on, the part is kept.
        if let Err(e) = cell.robot().hold(true) {
            eprintln!("warning: HOLD ON failed: {e}");
        }
    }
    let series = LogSeries::from_records(&memory.records);
    Ok(Some(PathSummary {
        controller: cfg.controller.kind.name(),
        end: outcome.end,
        exit_code: if interrupted {
            exit::INTERRUPTED
        } else {
            outcome.exit_code
        },
        contact: outcome.contact_time_s.is_some(),
        contact_time_s: outcome.contact_time_s,
        faults: outcome.faults.iter().map(|f| f.cause.name()).collect(),
        collision: outcome.collision,
        cell_error: outcome.cell_error.clone(),
        axes: series.axis_metrics(),
        ticks_run: outcome.ticks,
        wall_time_s: wall.elapsed().as_secs_f64(),
        moves: cell.moves,
        jitter: outcome.clock,
        stream: cell.stream_stats(),
        records_dropped: outcome.dropped,
        rt: r.rt,
        link,
        probe: None,
    }))
}

/// What a supervised job did (the JSON of `cellctl run --job --json`).
#[derive(Debug, Clone, Serialize)]
pub struct JobSummary {
    /// The job's name on the controller.
    pub job: String,
    /// Why supervision ended.
    pub end: EndReason,
    /// The process exit code.
    pub exit_code: i32,
    /// Latched faults by name.
    pub faults: Vec<&'static str>,
    /// The controller alarm that ended the job.
    pub alarm: Option<String>,
    /// Largest |F| while the job ran (N).
    pub peak_force_n: f64,
    /// Releases in the job, and how many of them wait for the supervisor's interlock.
    pub releases: usize,
    /// Interlocked releases.
    pub releases_interlocked: usize,
    /// Releases whose contact the supervisor verified before it set the interlock.
    pub releases_verified: usize,
    /// The release (1-based, in job order) where no contact came.
    pub no_contact_at: Option<usize>,
    /// A collision away from the pick and place points stopped the job.
    pub collision: bool,
    /// Largest force beyond what the measured motion explained away from those points (N).
    pub peak_residual_n: Option<f64>,
    /// Wall time (s).
    pub seconds: f64,
    /// Sensor stream counters.
    pub stream: StreamStats,
}

/// The HSES controller as the job supervisor's robot.
struct HsesJob<'a> {
    robot: &'a mut Client,
    name: &'a str,
}

impl JobRobot for HsesJob<'_> {
    fn start_job(&mut self) -> cellctl_runtime::Result<()> {
        self.robot
            .select_job(self.name)
            .and_then(|_| self.robot.start_job())
            .map_err(|e| {
                cellctl_runtime::Error::cell_from(format!("starting job {}", self.name), e)
            })
    }
    fn job_state(&mut self) -> cellctl_runtime::Result<JobState> {
        let cell = |e| cellctl_runtime::Error::cell_from("reading the controller's status", e);
        let st = self.robot.status().map_err(cell)?;
        let alarm = if st.alarm() {
            let alarms = self.robot.alarms().map_err(cell)?;
            Some(alarms.first().map_or("(no alarm listed)".to_string(), |a| {
                format!("{} {}", a.code, a.name)
            }))
        } else {
            None
        };
        Ok(JobState {
            running: st.running(),
            alarm,
        })
    }
    fn measured_tcp(&mut self) -> cellctl_runtime::Result<Pose> {
        self.robot
            .position(true)
            .map(|p| pose_of(&p))
            .map_err(|e| cellctl_runtime::Error::cell_from("reading the TCP position", e))
    }
    fn set_input(&mut self, input: u16, on: bool) -> cellctl_runtime::Result<()> {
        // General input IN#(n) is bit (n − 1) % 8 of I/O byte 1 + (n − 1) / 8 (#0001x …).
        let (byte, bit) = (1 + (input - 1) / 8, (input - 1) % 8);
        let what = || format!("setting IN#({input}) (I/O byte {byte}) for the release interlock");
        let cell = |e| cellctl_runtime::Error::cell_from(what(), e);
        let old = self.robot.read_io(byte).map_err(cell)?;
        let new = if on {
            old | 1 << bit
        } else {
            old & !(1 << bit)
        };
        self.robot.write_io(byte, new).map_err(cell)
    }
    fn hold(&mut self) -> cellctl_runtime::Result<()> {
        self.robot
            .hold(true)
            .map_err(|e| cellctl_runtime::Error::cell_from("HOLD ON", e))
    }
}

/// Where `job` grips and releases parts: a release is a `DOUT OT#(n) OFF` of an output the job
/// turned on before (the vacuum), at the position of the last move before it; its interlock is a
/// `WAIT IN#(m)=ON` (without a time-out) just before it. A grip is a `DOUT OT#(n) ON`. The points
/// are the job's TCP positions (`C` positions, rectangular, robot base frame).
pub fn job_plan(job: &cadpath::jbi::Job, file: &Path) -> Result<JobPlan> {
    use cadpath::jbi::Inst;
    let mut plan = JobPlan::default();
    let mut last_move = None;
    let mut on = Vec::new();
    let mut wait = None;
    // A point the supervisor must compare the TCP with (`needed`) cannot be a pulse position; any
    // other is left out then.
    let point = |pos: Option<usize>, needed: bool| -> Result<Option<[f64; 3]>> {
        let Some(i) = pos else { return Ok(None) };
        let p = &job.positions[i];
        if p.pulse {
            return if needed {
                Err(Error::Invalid {
                    what: format!(
                        "{}: C{i:05}, the interlocked release's position",
                        file.display()
                    ),
                    expected: "a rectangular position (///RECTAN) the TCP can be compared with"
                        .into(),
                })
            } else {
                Ok(None)
            };
        }
        Ok(Some([
            p.values[0] * 1e-3,
            p.values[1] * 1e-3,
            p.values[2] * 1e-3,
        ]))
    };
    for inst in &job.instructions {
        match inst {
            Inst::MovJ { pos, .. } | Inst::MovL { pos, .. } if *pos < job.positions.len() => {
                last_move = Some(*pos);
                wait = None;
            }
            Inst::Dout { output, on: true } => {
                on.push(*output);
                if let Some(p) = point(last_move, false)? {
                    plan.picks_m.push(p);
                }
                wait = None;
            }
            Inst::Dout { output, on: false } if on.contains(output) => {
                if let Some(p) = point(last_move, wait.is_some())? {
                    plan.releases.push(Release {
                        point_m: p,
                        interlock: wait,
                    });
                }
                wait = None;
            }
            Inst::Comment(_) => {}
            Inst::Other(text) => wait = interlock_input(text),
            _ => wait = None,
        }
    }
    Ok(plan)
}

/// `WAIT IN#(n)=ON` (no time-out: a time-out would release without the supervisor): `n`.
fn interlock_input(text: &str) -> Option<u16> {
    let rest = text.trim().strip_prefix("WAIT")?.trim_start();
    let rest = rest.strip_prefix("IN#(")?;
    let (n, rest) = rest.split_once(')')?;
    let state = rest.trim_start().strip_prefix('=')?.trim();
    (state == "ON")
        .then(|| n.trim().parse().ok())
        .flatten()
        .filter(|n| *n >= 1)
}

/// The F/T stream as the job supervisor's sensor.
struct Stream<'a>(&'a mut FtSubscriber);

impl WrenchSource for Stream<'_> {
    fn latest(&mut self) -> cellctl_runtime::Result<Option<WrenchSample>> {
        let s = self
            .0
            .drain_latest()
            .map_err(|e| cellctl_runtime::Error::cell_from("reading the sensor stream", e))?;
        Ok(s.map(|s| WrenchSample {
            seq: s.seq,
            t_ns: s.t_ns,
            wrench: s.wrench(),
        }))
    }
}

/// A job the controller runs under F/T supervision, from its robot's address to the summary.
pub struct CellJob<'a> {
    /// The controller: HSES (the job's upload needs its file transfer).
    pub url: &'a RobotUrl,
    /// How to connect ([`live_options`]).
    pub options: ConnectOptions,
    /// The INFORM job file to upload and run.
    pub job: &'a Path,
    /// Plans the task whose configuration the supervision runs with (the controller owns the
    /// path, so no link is planned for).
    pub planner: &'a dyn TaskPlanner,
    /// The F/T stream's service.
    pub sensor: &'a str,
    /// Record the run here.
    pub record: Option<&'a Path>,
    /// SIGINT/SIGTERM.
    pub stop: &'a StopFlag,
}

impl std::fmt::Debug for CellJob<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CellJob")
            .field("url", &self.url)
            .field("job", &self.job)
            .field("sensor", &self.sensor)
            .field("record", &self.record)
            .finish_non_exhaustive()
    }
}

/// Connects to the controller and makes it ready ([`connect_ready`]; an Ethernet Server address
/// is refused, it has no file transfer), plans the task for its loop configuration, then uploads
/// and supervises the job ([`run_job`]).
pub fn run_cell_job(r: CellJob<'_>) -> Result<JobSummary> {
    let robot = connect_ready(r.url, &r.options)?
        .into_hses("a job upload")
        .map_err(link_err)?;
    let task = r.planner.plan_task(None).map_err(Error::Plan)?;
    run_job(robot, r.job, r.sensor, task.config(), r.record, r.stop)
}

/// Uploads `job` (replacing a job of that name), then runs it on the controller under F/T
/// supervision ([`cellctl_runtime::job::supervise`]).
pub fn run_job(
    mut robot: Client,
    job_file: &Path,
    sensor: &str,
    cfg: &LoopConfig,
    record: Option<&Path>,
    stop: &StopFlag,
) -> Result<JobSummary> {
    let text = std::fs::read(job_file).map_err(|source| Error::Io {
        path: job_file.to_path_buf(),
        source,
    })?;
    let parsed = std::str::from_utf8(&text)
        .map_err(|e| Error::Invalid {
            what: format!("--job {}", job_file.display()),
            expected: format!("an INFORM job as text ({e})"),
        })
        .and_then(|t| {
            let file = job_file.display().to_string();
            cadpath::jbi::Job::parse(t, &file).map_err(|e| Error::Invalid {
                what: format!("--job {e}"),
                expected: "a job `cellctl plan` or a controller writes".into(),
            })
        })?;
    let plan = job_plan(&parsed, job_file)?;
    let name = job_file
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_uppercase())
        .ok_or_else(|| Error::Invalid {
            what: format!("--job {}", job_file.display()),
            expected: "a file name".into(),
        })?;
    if robot
        .files("")?
        .iter()
        .any(|f| f.eq_ignore_ascii_case(&name))
    {
        robot.delete(&name)?;
    }
    robot.upload(&name, &text)?;
    let mut sub = subscribe_live(sensor)?;
    let mut mcap = record
        .map(|p| McapRecorder::create(p, Backpressure::Drop))
        .transpose()?;
    let start = Instant::now();
    let mut clock = RealClock::new(job::PERIOD_US * 1000);
    let outcome: JobOutcome = job::supervise(
        cfg,
        &plan,
        &mut HsesJob {
            robot: &mut robot,
            name: &name,
        },
        &mut Stream(&mut sub),
        &mut clock,
        &mut mcap,
        &|| stop.is_set(),
    )?;
    if let Some(m) = mcap {
        m.finish()?;
    }
    Ok(JobSummary {
        job: name,
        end: outcome.end,
        exit_code: outcome.exit_code,
        faults: outcome.faults.iter().map(|f| f.cause.name()).collect(),
        alarm: outcome.alarm,
        peak_force_n: outcome.peak_force_n,
        releases: plan.releases.len(),
        releases_interlocked: plan.checked_releases(),
        releases_verified: outcome.releases_verified,
        no_contact_at: outcome.no_contact_at.map(|i| i + 1),
        collision: outcome
            .faults
            .iter()
            .any(|f| f.cause == cellctl_runtime::safety::FaultCause::Collision),
        peak_residual_n: outcome.peak_residual_n,
        seconds: start.elapsed().as_secs_f64(),
        stream: sub.stats,
    })
}

#[cfg(test)]
mod job_plan_tests {
    use super::*;

    fn job(text_inst: &str, pulse: bool) -> cadpath::jbi::Job {
        let (kind, p) = if pulse {
            ("///PULSE", "C00000=0,0,0,0,0,0\r\nC00001=10,0,0,0,0,0\r\n")
        } else {
            (
                "///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0",
                "C00000=500.000,0.000,100.000,180.0000,0.0000,0.0000\r\n\
                 C00001=500.000,0.000,80.000,180.0000,0.0000,0.0000\r\n",
            )
        };
        let text = format!(
            "/JOB\r\n//NAME T\r\n//POS\r\n///NPOS 2,0,0,0,0,0\r\n///TOOL 0\r\n///POSTYPE {}\r\n{kind}\r\n{p}\
             //INST\r\n///DATE 2026/12/23 09:00\r\n///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\n\
             {text_inst}END\r\n",
            if pulse { "PULSE" } else { "BASE" }
        );
        cadpath::jbi::Job::parse(&text, "T.JBI").unwrap()
    }

    #[test]
    fn the_planned_supervised_job_has_four_interlocked_releases_at_its_pressed_places() {
        let cell =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/supervised.toml");
        let plan = cadpath::plan::plan_file(&cell).unwrap();
        let jp = job_plan(&plan.job, &cell).unwrap();
        assert_eq!(jp.releases.len(), 4);
        assert_eq!(jp.checked_releases(), 4);
        assert_eq!(jp.picks_m.len(), 4);
        for (r, part) in jp.releases.iter().zip(&plan.parts) {
            assert_eq!(r.interlock, Some(9));
            // The plan's place (CAD contact, robot frame, mm) pressed 2.5 mm down.
            for i in 0..2 {
                assert!(
                    (r.point_m[i] * 1e3 - part.place[i]).abs() < 1e-3,
                    "{r:?} {part:?}"
                );
            }
            assert!(
                (r.point_m[2] * 1e3 - (part.place[2] - 2.5)).abs() < 1e-3,
                "{r:?}"
            );
        }
        for (p, part) in jp.picks_m.iter().zip(&plan.parts) {
            assert!((p[2] * 1e3 - part.pick[2]).abs() < 1e-3);
        }
    }

    #[test]
    fn only_an_untimed_wait_just_before_the_release_is_an_interlock() {
        let on = "DOUT OT#(1) ON\r\nMOVL C00000 V=50.0\r\nMOVL C00001 V=20.0\r\n";
        for (inst, want) in [
            ("WAIT IN#(9)=ON\r\nDOUT OT#(1) OFF\r\n", Some(9)),
            ("WAIT IN#(9)=ON T=2.00\r\nDOUT OT#(1) OFF\r\n", None),
            (
                "WAIT IN#(9)=ON\r\nTIMER T=0.30\r\nDOUT OT#(1) OFF\r\n",
                None,
            ),
            ("WAIT IN#(9)=OFF\r\nDOUT OT#(1) OFF\r\n", None),
            (
                "'A NOTE\r\nWAIT IN#(12)=ON\r\n'ANOTHER\r\nDOUT OT#(1) OFF\r\n",
                Some(12),
            ),
        ] {
            let jp = job_plan(&job(&format!("{on}{inst}"), false), Path::new("T.JBI")).unwrap();
            assert_eq!(jp.releases.len(), 1, "{inst}");
            assert_eq!(jp.releases[0].interlock, want, "{inst}");
            assert_eq!(jp.releases[0].point_m, [0.5, 0.0, 0.08]);
        }
        // An output never switched on is no release.
        let jp = job_plan(
            &job("MOVL C00001 V=20.0\r\nDOUT OT#(2) OFF\r\n", false),
            Path::new("T.JBI"),
        )
        .unwrap();
        assert!(jp.releases.is_empty());
    }

    #[test]
    fn an_interlocked_release_at_a_pulse_position_is_refused_naming_it() {
        let text =
            "DOUT OT#(1) ON\r\nMOVJ C00001 VJ=10.00\r\nWAIT IN#(9)=ON\r\nDOUT OT#(1) OFF\r\n";
        let e = job_plan(&job(text, true), Path::new("T.JBI"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("T.JBI") && e.contains("C00001") && e.contains("rectangular"),
            "{e}"
        );
    }
}
