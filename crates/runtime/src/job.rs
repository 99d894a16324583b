//! Supervision of a job the robot controller executes itself (`cellctl run --job`): every sensor
//! sample is conditioned (gravity, tare, low-pass) and checked by the force loop's safety monitor
//! (force and torque limits, sensor deadline, NaN). A fault holds the robot at once; the job's end,
//! a controller alarm or a stop request ends the supervision.
//!
//! What the job says about contact ([`JobPlan`], read from the job by the caller) adds two checks:
//!
//! - **Unexpected contact** ([`crate::collision`]'s detector): away from the job's pick and place
//!   points, the filtered force beyond what the measured motion explains (the tool mass times the
//!   largest TCP acceleration of the last [`MOTION_WINDOW_S`], estimated from the polled TCP
//!   positions) by more than `collision.margin_n` for `collision.samples` samples is a `collision`
//!   fault: the robot is held where it is (the controller owns the job's motion, so the supervisor
//!   can neither comply nor back off; `collision.transfer` does not apply here).
//! - **No contact at a release**: where the job waits for an input before it releases the part
//!   (`WAIT IN#(n)=ON` before the `DOUT OT#(v) OFF`, as `cellctl plan` writes it with
//!   `motion.release_input`), the supervisor sets that input only once the TCP stands at the
//!   release point and the force shows the contact (|F| ≥ `contact.threshold_n` for
//!   `contact.samples` samples), and clears it when the TCP leaves. No contact within
//!   [`RELEASE_WAIT_S`] of arriving ends the supervision `no-contact`: the robot held, the input
//!   never set, so the part is kept. A release without such a wait cannot be checked: the part is
//!   gone before the force could tell.
//!
//! The robot and the sensor are traits, so this runs against any controller link and stream.

use nalgebra::Vector3;

use crate::cell::{Pose, WrenchSample};
use crate::clock::Clock;
use crate::collision::CollisionDetector;
use crate::config::{CollisionReaction, LoopConfig};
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
/// Periods after the tare before the contact checks start: the low-pass filter rings for a few
/// samples when the bias is first subtracted.
const SETTLE_TICKS: u64 = 50;
/// The TCP within this distance of a release point stands there (mm).
pub const ARRIVE_MM: f64 = 0.5;
/// Time at a release point for the contact to show before the supervision ends `no-contact` (s).
pub const RELEASE_WAIT_S: f64 = 0.5;
/// The measured acceleration explains force over this window (s): the position poll's spacing and
/// age, the filter's delay and the servo's lag.
pub const MOTION_WINDOW_S: f64 = 0.15;
/// The force is compared with the motion this much later (s): the acceleration of a poll is known
/// only at the next poll (10 ms), the reply itself is a few ms old, and a controller's abrupt
/// stop shows in the force at once, a poll or two before its estimate. The detection is this
/// much later too.
pub const FORCE_DELAY_S: f64 = 0.03;
/// Contact is expected within the approach band plus this much of a pick or place point (mm): the
/// planner presses the release point at most this far beyond the CAD contact.
pub const POINT_ZONE_EXTRA_MM: f64 = 5.0;

/// What the job says about contact: where it picks and releases parts. Positions are the TCP in
/// the robot base frame (m), as the controller reports it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JobPlan {
    /// Where the job releases a part, in job order.
    pub releases: Vec<Release>,
    /// Where the job grips a part (contact expected there too).
    pub picks_m: Vec<[f64; 3]>,
}

/// One release of the part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Release {
    /// The TCP where the job releases (m, robot base frame).
    pub point_m: [f64; 3],
    /// The general input the job waits for before it releases (`WAIT IN#(n)=ON`), if any.
    pub interlock: Option<u16>,
}

impl JobPlan {
    /// Releases the supervisor can check (they wait for an input).
    pub fn checked_releases(&self) -> usize {
        self.releases
            .iter()
            .filter(|r| r.interlock.is_some())
            .count()
    }

    /// Whether `p` (m) is near a pick or release point, where contact is planned.
    fn near_contact_point(&self, p: &Vector3<f64>, radius_m: f64) -> bool {
        self.picks_m
            .iter()
            .chain(self.releases.iter().map(|r| &r.point_m))
            .any(|q| (Vector3::from(*q) - p).norm() <= radius_m)
    }
}

/// What the supervisor needs of the controller running the job.
pub trait JobRobot {
    /// Starts the (uploaded, named) job.
    fn start_job(&mut self) -> Result<()>;
    /// Whether the job is still running, and the first active alarm, if any.
    fn job_state(&mut self) -> Result<JobState>;
    /// The measured TCP pose in the robot base frame.
    fn measured_tcp(&mut self) -> Result<Pose>;
    /// Sets or clears general input `input` (the release interlock the job waits for).
    fn set_input(&mut self, input: u16, on: bool) -> Result<()>;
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
    /// Releases whose contact was verified before the interlock was set.
    pub releases_verified: usize,
    /// The release (index into [`JobPlan::releases`]) where no contact came.
    pub no_contact_at: Option<usize>,
    /// Largest force beyond what the measured motion explained away from the pick and place
    /// points (N; `None` if the job never moved there).
    pub peak_residual_n: Option<f64>,
    /// Supervision periods run.
    pub ticks: u64,
}

/// The TCP's acceleration from polled positions: the second difference over unevenly spaced polls
/// (a stalled host spaces them apart; the actual spacing is used).
#[derive(Debug, Clone, Default)]
pub struct MotionEstimate {
    last: Vec<(f64, Vector3<f64>)>,
    accel_m_s2: f64,
}

impl MotionEstimate {
    /// A polled position `p_m` at `t_s`; returns the acceleration magnitude (m/s²) at the previous
    /// poll (0 until three polls have come).
    pub fn push(&mut self, t_s: f64, p_m: Vector3<f64>) -> f64 {
        if let [(t0, p0), (t1, p1)] = self.last[..] {
            let (h1, h2) = (t1 - t0, t_s - t1);
            if h1 > 0.0 && h2 > 0.0 {
                let (v1, v2) = ((p1 - p0) / h1, (p_m - p1) / h2);
                self.accel_m_s2 = ((v2 - v1) / (0.5 * (h1 + h2))).norm();
            }
            self.last.remove(0);
        }
        self.last.push((t_s, p_m));
        self.accel_m_s2
    }

    /// The newest estimate (m/s²).
    pub fn accel_m_s2(&self) -> f64 {
        self.accel_m_s2
    }
}

/// A fixed delay of force samples.
#[derive(Debug, Clone)]
struct DelayLine {
    ring: std::collections::VecDeque<[f64; 3]>,
    len: usize,
}

impl DelayLine {
    fn new(len: usize) -> Self {
        DelayLine {
            ring: std::collections::VecDeque::with_capacity(len + 1),
            len,
        }
    }

    /// Pushes `f`; returns the sample `len` pushes ago, once there is one.
    fn push(&mut self, f: [f64; 3]) -> Option<[f64; 3]> {
        self.ring.push_back(f);
        (self.ring.len() > self.len)
            .then(|| self.ring.pop_front())
            .flatten()
    }

    fn clear(&mut self) {
        self.ring.clear();
    }
}

/// What the release watch asks of the supervisor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReleaseAction {
    /// The contact at release `index` is there (|F| in N): set the job's interlock input.
    Contact {
        /// Index into [`JobPlan::releases`].
        index: usize,
        /// The input to set.
        input: u16,
        /// |F| when verified (N).
        force_n: f64,
    },
    /// The TCP left release `index`: clear its input for the next release.
    Left {
        /// The input to clear.
        input: u16,
    },
    /// No contact within [`RELEASE_WAIT_S`] of arriving at release `index`.
    NoContact {
        /// Index into [`JobPlan::releases`].
        index: usize,
    },
}

/// A stay at a release point.
#[derive(Debug, Clone, Copy)]
struct Visit {
    index: usize,
    input: u16,
    since_s: f64,
    verified: bool,
}

/// The check at each interlocked release: contact before the input is set.
#[derive(Debug, Clone)]
pub struct ReleaseWatch {
    threshold_n: f64,
    samples: u32,
    above: u32,
    visit: Option<Visit>,
}

impl ReleaseWatch {
    /// A watch that verifies contact by |F| ≥ `threshold_n` for `samples` consecutive samples.
    pub fn new(threshold_n: f64, samples: u32) -> Self {
        ReleaseWatch {
            threshold_n,
            samples: samples.max(1),
            above: 0,
            visit: None,
        }
    }

    /// A polled TCP position `p_m` (m) at `t_s`.
    pub fn on_tcp(
        &mut self,
        plan: &JobPlan,
        t_s: f64,
        p_m: &Vector3<f64>,
    ) -> Option<ReleaseAction> {
        let dist = |i: usize| (Vector3::from(plan.releases[i].point_m) - p_m).norm() * 1e3;
        match self.visit {
            Some(v) if dist(v.index) > 2.0 * ARRIVE_MM => {
                self.visit = None;
                self.above = 0;
                v.verified.then_some(ReleaseAction::Left { input: v.input })
            }
            Some(_) => None,
            None => {
                let (index, input) = plan.releases.iter().enumerate().find_map(|(i, r)| {
                    r.interlock.filter(|_| dist(i) <= ARRIVE_MM).map(|n| (i, n))
                })?;
                self.visit = Some(Visit {
                    index,
                    input,
                    since_s: t_s,
                    verified: false,
                });
                self.above = 0;
                None
            }
        }
    }

    /// A filtered contact force |F| (N) at `t_s`.
    pub fn on_force(&mut self, t_s: f64, force_n: f64) -> Option<ReleaseAction> {
        let v = self.visit.as_mut().filter(|v| !v.verified)?;
        if force_n >= self.threshold_n {
            self.above += 1;
        } else {
            self.above = 0;
        }
        if self.above >= self.samples {
            v.verified = true;
            return Some(ReleaseAction::Contact {
                index: v.index,
                input: v.input,
                force_n,
            });
        }
        (t_s - v.since_s > RELEASE_WAIT_S).then_some(ReleaseAction::NoContact { index: v.index })
    }
}

/// The supervisor's reason to stop early.
enum Stop {
    Fault,
    NoContact(usize),
}

/// Supervises one job: tares while the robot stands, starts the job, then checks every sample
/// until the job ends, a fault latches (robot held), a release finds no contact (robot held, the
/// part kept), an alarm is raised or `stop()` is true.
#[allow(clippy::too_many_lines)]
pub fn supervise(
    cfg: &LoopConfig,
    plan: &JobPlan,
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
    let window = (MOTION_WINDOW_S * 1e6 / PERIOD_US as f64).ceil() as usize;
    let mut detector = CollisionDetector::new(
        cfg.collision.margin_n,
        cfg.collision.samples,
        cfg.conditioning.tool_mass_kg,
        window,
    );
    let zone_m = (cfg.approach.uncertainty_mm + POINT_ZONE_EXTRA_MM) * 1e-3;
    let mut motion = MotionEstimate::default();
    let mut delayed = DelayLine::new((FORCE_DELAY_S * 1e6 / PERIOD_US as f64).round() as usize);
    let mut watch = ReleaseWatch::new(cfg.contact.threshold_n, cfg.contact.samples);
    let mut pose = robot.measured_tcp()?;
    let mut started = false;
    let mut watch_from = u64::MAX;
    let mut end = EndReason::PathComplete;
    let mut stopped = None;
    let mut alarm = None;
    let mut peak = 0.0f64;
    let mut verified = 0;
    let mut ticks = 0;
    let mut last_t_ns;
    loop {
        let info = clock.next_tick();
        let tick = info.tick + 1;
        let t_ns = clock.time_ns(info.tick);
        let t_s = t_ns as f64 * 1e-9;
        last_t_ns = t_ns;
        ticks += 1;
        if stop() {
            end = EndReason::CellError;
            break;
        }
        let sample = sensor.latest()?;
        safety.on_sample(tick, sample.as_ref().map(|s| &s.wrench));
        let mut action = None;
        if let Some(s) = sample {
            sink.record(&Record::RawWrench {
                t_ns,
                seq: s.seq,
                wrench: s.wrench,
            });
            let f = cond.push(&s.wrench, &pose.rotation);
            if started {
                safety.on_wrench(tick, &f);
            }
            if started && tick >= watch_from {
                let force = [f[0], f[1], f[2]];
                let force_n = Vector3::from(force).norm();
                peak = peak.max(force_n);
                if plan.near_contact_point(&pose.translation.vector, zone_m) {
                    detector.idle();
                    delayed.clear();
                } else if let Some(hit) = delayed
                    .push(force)
                    .and_then(|then| detector.step(motion.accel_m_s2(), &then))
                {
                    sink.record(&Record::Event {
                        t_ns,
                        event: Event::Collision {
                            force_n: hit.force_n,
                            explained_n: hit.explained_n,
                            reaction: CollisionReaction::Stop,
                        },
                    });
                    safety.on_collision(
                        tick,
                        hit.force_n - hit.explained_n,
                        cfg.collision.margin_n,
                    );
                }
                action = watch.on_force(t_s, force_n);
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
            watch_from = tick + SETTLE_TICKS;
        }
        if safety.is_faulted() {
            stopped = Some(Stop::Fault);
        } else if started && tick.is_multiple_of(STATUS_EVERY) {
            let st = robot.job_state()?;
            pose = robot.measured_tcp()?;
            motion.push(t_s, pose.translation.vector);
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
            action = action.or(watch.on_tcp(plan, t_s, &pose.translation.vector));
        }
        match action {
            Some(ReleaseAction::Contact { input, force_n, .. }) => {
                sink.record(&Record::Event {
                    t_ns,
                    event: Event::Contact { force_n },
                });
                robot.set_input(input, true)?;
                verified += 1;
            }
            Some(ReleaseAction::Left { input }) => robot.set_input(input, false)?,
            Some(ReleaseAction::NoContact { index }) => stopped = Some(Stop::NoContact(index)),
            None => {}
        }
        match stopped {
            Some(Stop::Fault) => {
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
            Some(Stop::NoContact(_)) => {
                end = EndReason::NoContact;
                break;
            }
            None => {}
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
        (EndReason::NoContact, _) => exit::NO_CONTACT,
        _ => exit::OK,
    };
    Ok(JobOutcome {
        end,
        exit_code,
        faults: safety.faults().collect(),
        alarm,
        peak_force_n: peak,
        releases_verified: verified,
        no_contact_at: match stopped {
            Some(Stop::NoContact(i)) => Some(i),
            _ => None,
        },
        peak_residual_n: detector.peak_residual_n(),
        ticks,
    })
}

#[cfg(test)]
mod tests {
    //! The supervisor against a scripted cell whose readings come from closed-form physics in the
    //! test: a vertical move with a cosine velocity profile (its acceleration in closed form), the
    //! tool's inertial load m·a, and a bellows of 2 N/mm pressing on a surface.
    use super::*;
    use crate::clock::{ClockStats, SimClock, TickInfo};
    use crate::record::NullSink;
    use crate::safety::FaultCause;
    use std::cell::RefCell;
    use std::rc::Rc;

    const K_BELLOWS: f64 = 2000.0;
    const MASS: f64 = 0.4;
    /// The release point: 2.5 mm below the CAD contact at 0.110 m.
    const RELEASE: [f64; 3] = [0.5, 0.0, 0.1075];
    const TOP: f64 = 0.2;

    /// A move from `z0` to `z1` over `[t0, t0 + dur]` with a cosine velocity profile.
    #[derive(Clone, Copy)]
    struct Move {
        t0: f64,
        dur: f64,
        z0: f64,
        z1: f64,
    }

    impl Move {
        fn at(&self, t: f64) -> Option<(f64, f64)> {
            let s = (t - self.t0) / self.dur;
            if !(0.0..=1.0).contains(&s) {
                return None;
            }
            let w = std::f64::consts::PI / self.dur;
            let d = self.z1 - self.z0;
            let z = self.z0 + d * (1.0 - (std::f64::consts::PI * s).cos()) / 2.0;
            let a = d * w * w / 2.0 * (std::f64::consts::PI * s).cos();
            Some((z, a))
        }
    }

    struct World {
        t_s: f64,
        moves: Vec<Move>,
        end_s: f64,
        surface_tcp_z: Option<f64>,
        inputs: Vec<(f64, f64, u16, bool)>,
        held_at: Option<f64>,
        started: bool,
    }

    impl World {
        fn state(&self) -> (f64, f64) {
            let t = self.t_s;
            if !self.started {
                return (TOP, 0.0);
            }
            let t = self.held_at.map_or(t, |h| h.min(t));
            for m in &self.moves {
                if let Some(za) = m.at(t) {
                    return za;
                }
            }
            let last = self.moves.iter().rev().find(|m| m.t0 <= t);
            (last.map_or(TOP, |m| m.z1), 0.0)
        }
    }

    type Shared = Rc<RefCell<World>>;
    struct Robot(Shared);
    struct Sensor(Shared, u64);
    struct Clk(SimClock, Shared);

    impl Clock for Clk {
        fn period_ns(&self) -> u64 {
            self.0.period_ns()
        }
        fn next_tick(&mut self) -> TickInfo {
            let t = self.0.next_tick();
            self.1.borrow_mut().t_s = self.0.time_ns(t.tick) as f64 * 1e-9;
            t
        }
        fn stats(&self) -> ClockStats {
            self.0.stats()
        }
    }

    impl JobRobot for Robot {
        fn start_job(&mut self) -> Result<()> {
            let mut w = self.0.borrow_mut();
            let t = w.t_s;
            w.started = true;
            for m in &mut w.moves {
                m.t0 += t;
            }
            w.end_s += t;
            Ok(())
        }
        fn job_state(&mut self) -> Result<JobState> {
            let w = self.0.borrow();
            Ok(JobState {
                running: w.t_s < w.end_s,
                alarm: None,
            })
        }
        fn measured_tcp(&mut self) -> Result<Pose> {
            let (z, _) = self.0.borrow().state();
            Ok(Pose::translation(RELEASE[0], RELEASE[1], z))
        }
        fn set_input(&mut self, input: u16, on: bool) -> Result<()> {
            let mut w = self.0.borrow_mut();
            let (t, (z, _)) = (w.t_s, w.state());
            w.inputs.push((t, z, input, on));
            Ok(())
        }
        fn hold(&mut self) -> Result<()> {
            let mut w = self.0.borrow_mut();
            if w.held_at.is_none() {
                w.held_at = Some(w.t_s);
            }
            Ok(())
        }
    }

    impl WrenchSource for Sensor {
        fn latest(&mut self) -> Result<Option<WrenchSample>> {
            let w = self.0.borrow();
            let (z, a) = w.state();
            // The sensor carries the tool: it reads −m·a of its motion, and the surface's push.
            let press = w.surface_tcp_z.map_or(0.0, |s| (s - z).max(0.0));
            let fz = -MASS * a + K_BELLOWS * press;
            self.1 += 1;
            Ok(Some(WrenchSample {
                seq: self.1,
                t_ns: (w.t_s * 1e9) as u64,
                wrench: [0.0, 0.0, fz, 0.0, 0.0, 0.0],
            }))
        }
    }

    /// Down 92.5 mm to the release point in 1.5 s, 1 s there, back up in 1.5 s.
    fn run(plan: &JobPlan, surface_tcp_z: Option<f64>) -> (JobOutcome, World) {
        let down = Move {
            t0: 0.2,
            dur: 1.5,
            z0: TOP,
            z1: RELEASE[2],
        };
        let up = Move {
            t0: 2.7,
            dur: 1.5,
            z0: RELEASE[2],
            z1: TOP,
        };
        let world = Rc::new(RefCell::new(World {
            t_s: 0.0,
            moves: vec![down, up],
            end_s: 4.5,
            surface_tcp_z,
            inputs: Vec::new(),
            held_at: None,
            started: false,
        }));
        let mut cfg = LoopConfig::default();
        cfg.conditioning.tool_mass_kg = MASS;
        let out = supervise(
            &cfg,
            plan,
            &mut Robot(world.clone()),
            &mut Sensor(world.clone(), 0),
            &mut Clk(SimClock::new(PERIOD_US * 1000), world.clone()),
            &mut NullSink,
            &|| false,
        )
        .unwrap();
        drop(world.borrow());
        let w = Rc::try_unwrap(world).ok().unwrap().into_inner();
        (out, w)
    }

    fn interlocked() -> JobPlan {
        JobPlan {
            releases: vec![Release {
                point_m: RELEASE,
                interlock: Some(9),
            }],
            picks_m: vec![],
        }
    }

    #[test]
    fn the_second_difference_of_polled_positions_is_the_acceleration() {
        let m = Move {
            t0: 0.0,
            dur: 1.0,
            z0: 0.0,
            z1: 0.1,
        };
        let mut e = MotionEstimate::default();
        // Uneven polls, as a stalled host spaces them.
        let times = [0.30, 0.31, 0.32, 0.36, 0.37];
        for &t in &times {
            e.push(t, Vector3::new(0.0, 0.0, m.at(t).unwrap().0));
        }
        // First-order accurate on uneven spacing: the acceleration at the three polls' mean time.
        let (_, a) = m.at((0.32 + 0.36 + 0.37) / 3.0).unwrap();
        assert!(
            (e.accel_m_s2() - a.abs()).abs() < 0.02 * a.abs(),
            "{} vs {a}",
            e.accel_m_s2()
        );
    }

    #[test]
    fn a_release_with_its_contact_sets_the_interlock_there_and_clears_it_on_leaving() {
        let (out, w) = run(&interlocked(), Some(0.110));
        assert_eq!(out.end, EndReason::PathComplete, "{out:?}");
        assert_eq!(out.exit_code, exit::OK);
        assert_eq!(out.releases_verified, 1);
        assert!(out.faults.is_empty(), "{out:?}");
        let [(t_on, z_on, 9, true), (t_off, z_off, 9, false)] = w.inputs[..] else {
            panic!("{:?}", w.inputs)
        };
        // Set at the release point soon after arriving (at 0.2 s + 1.5 s after the start), cleared
        // once the TCP had left it.
        assert!((z_on - RELEASE[2]).abs() < ARRIVE_MM * 1e-3, "{z_on}");
        assert!(z_off - RELEASE[2] > ARRIVE_MM * 1e-3, "{z_off}");
        assert!(t_off > t_on);
        // 5 N in the bellows (2 N/mm × 2.5 mm): well above the threshold.
        assert!((out.peak_force_n - 5.0).abs() < 0.3, "{}", out.peak_force_n);
    }

    #[test]
    fn a_release_without_contact_ends_no_contact_held_and_never_sets_the_interlock() {
        let (out, w) = run(&interlocked(), None);
        assert_eq!(out.end, EndReason::NoContact, "{out:?}");
        assert_eq!(out.exit_code, exit::NO_CONTACT);
        assert_eq!(out.no_contact_at, Some(0));
        assert!(w.inputs.iter().all(|i| !i.3), "{:?}", w.inputs);
        // Held within the wait (plus one status poll) of arriving: the job starts after the tare,
        // its descent 0.2 s later, and it takes 1.5 s.
        let held = w.held_at.expect("held");
        let arrived = f64::from(TARE_SAMPLES) * 1e-3 + 0.2 + 1.5;
        assert!(
            held > arrived && held < arrived + RELEASE_WAIT_S + 0.1,
            "{held} {arrived}"
        );
    }

    #[test]
    fn a_release_without_an_interlock_is_not_checked() {
        let plan = JobPlan {
            releases: vec![Release {
                point_m: RELEASE,
                interlock: None,
            }],
            picks_m: vec![],
        };
        let (out, w) = run(&plan, None);
        assert_eq!(out.end, EndReason::PathComplete, "{out:?}");
        assert!(w.inputs.is_empty());
        assert_eq!(plan.checked_releases(), 0);
    }

    #[test]
    fn free_motion_inertia_is_explained_and_a_surface_above_the_zone_is_a_collision() {
        // Free motion, no surface: m·a peaks at 0.4 kg × 0.2 m/s² = 0.08 N. The cosine profile's
        // acceleration jumps at each start and stop, where the estimate from 10 ms polls is a poll
        // or two late: at most that one step is unexplained, far below the 4 N margin.
        let (out, _) = run(&JobPlan::default(), None);
        assert!(out.faults.is_empty(), "{out:?}");
        let a_max = (TOP - RELEASE[2]) * (std::f64::consts::PI / 1.5).powi(2) / 2.0;
        let residual = out.peak_residual_n.unwrap();
        assert!(residual <= MASS * a_max + 0.01, "{residual}");
        // A surface 40 mm above the CAD contact, outside every contact point's zone: the bellows
        // pushes back at 2 N/mm and the margin (4 N) is passed 2 mm in.
        let (out, w) = run(&interlocked(), Some(0.150));
        assert_eq!(
            out.exit_code,
            exit::for_fault(FaultCause::Collision),
            "{out:?}"
        );
        assert_eq!(out.end, EndReason::Fault);
        assert!(w.inputs.is_empty());
        let held = w.held_at.unwrap();
        let (z, _) = {
            let mut w2 = w;
            w2.t_s = held;
            w2.state()
        };
        let compression_mm = (0.150 - z) * 1e3;
        // The margin is passed 2 mm in; the decision comes FORCE_DELAY_S and three samples later,
        // the TCP still moving at about the touch speed (the cosine profile's, in closed form).
        let s_touch =
            ((1.0 - 2.0 * (0.150 - TOP) / (RELEASE[2] - TOP)).acos()) / std::f64::consts::PI;
        let v_mm_s = (TOP - RELEASE[2]) * 1e3 * std::f64::consts::PI / 1.5 / 2.0
            * (std::f64::consts::PI * s_touch).sin();
        let expected = 2.0 + v_mm_s * (FORCE_DELAY_S + 0.003);
        assert!(
            (compression_mm - expected).abs() < 0.5,
            "{compression_mm} mm, expected {expected} mm"
        );
    }
}
