//! The live cell as a [`Cell`]: the F/T stream from iceoryx2, the robot over HSES or the
//! Ethernet Server ([`RobotLink`]).
//!
//! Each command is one HSES linear move (0x8A, base frame, absolute) to the corrected TCP. Its
//! speed is the distance from the previous command over the time since it (capped at
//! `max_move_speed_mm_s`), so the controller's interpolator moves continuously instead of sprinting
//! to each target and waiting — a 1 kHz stop-go that would shake the tool and show on the F/T
//! sensor as inertial force. The controller's reply is the acknowledgement. After each move the
//! measured TCP is read back (0x75, instance 101). The vacuum valve is a network input byte and
//! bit (the only I/O area a remote client may write; the controller's ladder maps it to the
//! valve): the loop configuration's `io` (by default byte 2701 bit 0).
//! A move or read that fails or times out is a cell error, which ends the run.

use nx100::pose::pose_from_mm_deg;

use crate::link::{LinkError, RobotLink};
use crate::signals::StopFlag;
use crate::stream::{FtSubscriber, StreamStats};
use cellctl_runtime::cell::{
    Cell, LinkInfo, MoveSemantics, PlannedScene, Pose, Scene, WrenchSample,
};
use cellctl_runtime::config::Io;
use cellctl_runtime::force_loop::VACUUM_OUTPUT;
use cellctl_runtime::{Error, Result};

/// The robot and sensor of a real (or emulated) cell.
pub struct LiveCell {
    robot: Box<dyn RobotLink>,
    sensor: FtSubscriber,
    newest: Option<WrenchSample>,
    measured: Pose,
    acked: Option<u64>,
    move_speed_mm_s: f64,
    /// Every move at this speed instead of its distance over the time since the previous one.
    fixed_speed_mm_s: Option<f64>,
    last_command: Option<(Pose, std::time::Instant)>,
    stop: StopFlag,
    link: LinkInfo,
    /// "Running" as last polled (move-and-wait links only), and when.
    running: bool,
    polled: Option<std::time::Instant>,
    /// Moves sent.
    pub moves: u64,
    /// The cell as planned, shown in the run's log and live view.
    scene: Option<PlannedScene>,
    /// Where the vacuum valve is wired.
    io: Io,
}

/// What the live cell tells the loop about its link: streaming, every move replacing the one in
/// progress, as the project's emulator and plant relay do. Not measured on a real controller (see
/// docs/results.md, "Link profiles").
pub const STREAMING_LINK: LinkInfo = LinkInfo {
    command_period_s: 0.001,
    latency_s: 0.014,
    semantics: MoveSemantics::Replace,
};

/// A robot-link error as a cell error, its source kept.
fn robot_err(what: &'static str) -> impl FnOnce(LinkError) -> Error {
    move |e| Error::Cell {
        message: what.into(),
        source: Some(Box::new(e)),
    }
}

/// TCP pose from a base-frame HSES position record.
pub fn pose_of(p: &nx100::hses::command::Position) -> Pose {
    let (xyz, r) = p.mm_deg();
    pose_from_mm_deg(&[xyz[0], xyz[1], xyz[2], r[0], r[1], r[2]])
}

impl LiveCell {
    /// A cell from a connected robot and sensor. `stop` (set by SIGINT) ends the run.
    pub fn new(
        mut robot: Box<dyn RobotLink>,
        sensor: FtSubscriber,
        move_speed_mm_s: f64,
        stop: StopFlag,
    ) -> Result<LiveCell> {
        let measured = robot
            .measured_tcp()
            .map_err(robot_err("reading the TCP position"))?;
        Ok(LiveCell {
            robot,
            sensor,
            newest: None,
            measured,
            acked: None,
            move_speed_mm_s,
            fixed_speed_mm_s: None,
            last_command: None,
            stop,
            link: STREAMING_LINK,
            running: false,
            polled: None,
            moves: 0,
            scene: None,
            io: Io::default(),
        })
    }

    /// The link the loop will command by (measured with [`crate::probe::probe`], or assumed).
    pub fn with_link(mut self, link: LinkInfo) -> LiveCell {
        self.link = link;
        self
    }

    /// Every move at `mm_s` (up to the highest move speed): for a slow press in small steps on a
    /// move-and-wait link, where the time since the previous move includes the wait.
    pub fn with_fixed_move_speed(mut self, mm_s: f64) -> LiveCell {
        self.fixed_speed_mm_s = Some(mm_s.clamp(0.1, self.move_speed_mm_s));
        self
    }

    /// The vacuum valve wired as `io` says (the loop configuration's `io`).
    pub fn with_io(mut self, io: Io) -> LiveCell {
        self.io = io;
        self
    }

    /// The cell as planned, for the log's 3D scene (a real cell does not see its bodies).
    pub fn with_scene(mut self, scene: Option<PlannedScene>) -> LiveCell {
        self.scene = scene;
        self
    }

    /// The robot link (for the stop sequence after the run).
    pub fn robot(&mut self) -> &mut dyn RobotLink {
        self.robot.as_mut()
    }

    /// The sensor stream's counters.
    pub fn stream_stats(&self) -> StreamStats {
        self.sensor.stats
    }
}

impl Cell for LiveCell {
    fn link(&self) -> LinkInfo {
        self.link
    }

    fn robot_running(&self) -> bool {
        self.running
    }

    fn scene(&self) -> Option<Scene> {
        self.scene.as_ref().map(|s| s.scene.clone())
    }

    fn body_pose(&self, i: usize) -> Option<Pose> {
        self.scene.as_ref()?.body_pose(i, &self.measured)
    }

    fn tick(&mut self, _tick: u64, _dt_s: f64) -> Result<()> {
        if self.stop.is_set() {
            return Err(Error::cell("interrupted (SIGINT/SIGTERM)"));
        }
        // A move-and-wait link: poll "running" while a move runs, at most once a millisecond.
        if self.link.semantics == MoveSemantics::Wait
            && self.running
            && self
                .polled
                .is_none_or(|t| t.elapsed() >= std::time::Duration::from_millis(1))
        {
            let s = self
                .robot
                .status()
                .map_err(robot_err("reading the status"))?;
            self.running = s.running();
            self.polled = Some(std::time::Instant::now());
            if !self.running {
                self.measured = self
                    .robot
                    .measured_tcp()
                    .map_err(robot_err("reading the TCP position"))?;
            }
        }
        if let Some(s) = self
            .sensor
            .drain_latest()
            .map_err(|e| Error::cell_from("reading the sensor stream", e))?
        {
            self.newest = Some(WrenchSample {
                seq: s.seq,
                t_ns: s.t_ns,
                wrench: s.wrench(),
            });
        }
        Ok(())
    }

    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.newest.take()
    }

    fn measured_tcp(&self) -> Pose {
        self.measured
    }

    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> Result<()> {
        let now = std::time::Instant::now();
        let speed = match self.last_command {
            _ if self.fixed_speed_mm_s.is_some() => self.fixed_speed_mm_s.unwrap_or(0.1),
            Some((last, at)) => {
                let dist_mm = (pose.translation.vector - last.translation.vector).norm() * 1e3;
                let dt = now.duration_since(at).as_secs_f64().max(1e-4);
                (dist_mm / dt).clamp(0.1, self.move_speed_mm_s)
            }
            None => self.move_speed_mm_s,
        };
        self.last_command = Some((*pose, now));
        self.robot
            .move_linear(pose, speed)
            .map_err(robot_err("sending a move"))?;
        self.moves += 1;
        self.acked = Some(seq);
        if self.link.semantics == MoveSemantics::Wait {
            // The controller reports "running" from now until the move has settled.
            self.running = true;
            self.polled = Some(now);
        }
        self.measured = self
            .robot
            .measured_tcp()
            .map_err(robot_err("reading the TCP position"))?;
        Ok(())
    }

    fn acked_seq(&self) -> Option<u64> {
        self.acked
    }

    fn set_output(&mut self, output: u16, on: bool) -> Result<()> {
        if output != VACUUM_OUTPUT {
            return Err(Error::cell(format!(
                "digital output {output} is not wired (vacuum is {VACUUM_OUTPUT})"
            )));
        }
        let io = self.io;
        self.robot
            .set_vacuum(&io, on)
            .map_err(robot_err("switching the vacuum"))
    }
}

impl std::fmt::Debug for LiveCell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveCell")
            .field("sensor", &self.sensor)
            .field("moves", &self.moves)
            .finish_non_exhaustive()
    }
}

/// A cell ticked on the real clock: each [`Cell::tick`] first waits for the next tick of a
/// [`RealClock`] of the given period, so a loop written for simulated time (a calibration press)
/// runs at the live cell's pace. Late ticks are not made up.
pub struct Paced<C: Cell> {
    cell: C,
    clock: cellctl_runtime::clock::RealClock,
}

impl<C: Cell> std::fmt::Debug for Paced<C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Paced")
            .field(
                "period_ns",
                &cellctl_runtime::clock::Clock::period_ns(&self.clock),
            )
            .finish_non_exhaustive()
    }
}

impl<C: Cell> Paced<C> {
    /// `cell` ticked every `period_s`.
    pub fn new(cell: C, period_s: f64) -> Paced<C> {
        Paced {
            cell,
            clock: cellctl_runtime::clock::RealClock::new((period_s * 1e9).round().max(1.0) as u64),
        }
    }

    /// The cell.
    pub fn inner(&mut self) -> &mut C {
        &mut self.cell
    }
}

impl<C: Cell> Cell for Paced<C> {
    fn tick(&mut self, tick: u64, dt_s: f64) -> Result<()> {
        use cellctl_runtime::clock::Clock;
        self.clock.next_tick();
        self.cell.tick(tick, dt_s)
    }
    fn latest_wrench(&mut self) -> Option<WrenchSample> {
        self.cell.latest_wrench()
    }
    fn measured_tcp(&self) -> Pose {
        self.cell.measured_tcp()
    }
    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> Result<()> {
        self.cell.command_tcp(seq, pose)
    }
    fn acked_seq(&self) -> Option<u64> {
        self.cell.acked_seq()
    }
    fn set_output(&mut self, output: u16, on: bool) -> Result<()> {
        self.cell.set_output(output, on)
    }
    fn link(&self) -> LinkInfo {
        self.cell.link()
    }
    fn robot_running(&self) -> bool {
        self.cell.robot_running()
    }
}
