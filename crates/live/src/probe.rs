//! What link does this controller give us? Measured before a run, because nobody has shown how
//! a real controller treats a move sent while one is in progress.
//!
//! 1. Round trip: the median of 20 status reads.
//! 2. Command-to-feedback: a 0.5 mm move up at 10 mm/s; the time until the reported TCP has
//!    moved 0.05 mm.
//!    The time until "running" has cleared is the length of one small move-and-wait step.
//! 3. Replace or wait: a 2 mm move up at 5 mm/s, at once followed by a move back. Refused (an
//!    error answer, e.g. "running"), or more than 0.5 mm up 200 ms later: move-and-wait. Turned
//!    back: the new move replaced the one in progress (a stall of up to 100 ms of either side is
//!    tolerated).
//!
//! The robot ends where it started (it is moved back and waited for). Every step has a deadline.

use std::time::{Duration, Instant};

use nalgebra::{Translation3, Vector3};

use crate::link::RobotLink;
use cellctl_runtime::cell::{LinkInfo, MoveSemantics, Pose};

/// What the probe measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LinkProbe {
    /// Median status round trip (s).
    pub round_trip_s: f64,
    /// A move command until the reported TCP moved 0.05 mm (s).
    pub feedback_s: f64,
    /// A 0.5 mm move command until "running" cleared and the TCP stood at its target (s).
    pub step_s: f64,
    /// Whether a move sent while one runs replaced it.
    pub semantics: MoveSemantics,
    /// The link as the force loop will use it.
    pub link: LinkInfo,
}

/// Why the probe failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProbeError {
    /// The robot link failed.
    #[error("probing the robot link: {what}")]
    Link {
        /// The step.
        what: &'static str,
        /// The link's error.
        #[source]
        source: crate::link::LinkError,
    },
    /// A step did not finish in time.
    #[error("probing the robot link: {what} did not finish within {waited_s} s")]
    Timeout {
        /// The step.
        what: &'static str,
        /// How long it waited.
        waited_s: f64,
    },
}

const DEADLINE: Duration = Duration::from_secs(3);

fn up(p: &Pose, mm: f64) -> Pose {
    Pose::from_parts(
        Translation3::from(p.translation.vector + Vector3::new(0.0, 0.0, mm * 1e-3)),
        p.rotation,
    )
}

fn link(what: &'static str) -> impl FnOnce(crate::link::LinkError) -> ProbeError {
    move |source| ProbeError::Link { what, source }
}

/// Waits until the robot reports not running and stands within 0.02 mm of `at`.
fn settle(robot: &mut dyn RobotLink, at: &Pose, what: &'static str) -> Result<(), ProbeError> {
    let t0 = Instant::now();
    loop {
        let running = robot.status().map_err(link(what))?.running();
        let p = robot.measured_tcp().map_err(link(what))?;
        let off = (p.translation.vector - at.translation.vector).norm();
        if !running && off < 2e-5 {
            return Ok(());
        }
        if t0.elapsed() > DEADLINE {
            return Err(ProbeError::Timeout {
                what,
                waited_s: DEADLINE.as_secs_f64(),
            });
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Probes `robot` at its current pose (see the module documentation).
pub fn probe(robot: &mut dyn RobotLink) -> Result<LinkProbe, ProbeError> {
    let mut rtts = Vec::with_capacity(20);
    for _ in 0..20 {
        let t = Instant::now();
        robot.status().map_err(link("status read"))?;
        rtts.push(t.elapsed().as_secs_f64());
    }
    rtts.sort_by(f64::total_cmp);
    let round_trip_s = rtts[rtts.len() / 2];

    let home = robot.measured_tcp().map_err(link("position read"))?;
    let t0 = Instant::now();
    robot
        .move_linear(&up(&home, 0.5), 10.0)
        .map_err(link("the feedback move"))?;
    let feedback_s = loop {
        let p = robot.measured_tcp().map_err(link("position read"))?;
        if p.translation.z - home.translation.z >= 5e-5 {
            break t0.elapsed().as_secs_f64();
        }
        if t0.elapsed() > DEADLINE {
            return Err(ProbeError::Timeout {
                what: "the feedback move",
                waited_s: DEADLINE.as_secs_f64(),
            });
        }
    };
    settle(robot, &up(&home, 0.5), "the feedback move")?;
    let step_s = t0.elapsed().as_secs_f64();
    robot
        .move_linear(&home, 10.0)
        .map_err(link("the move back"))?;
    settle(robot, &home, "the move back")?;

    robot
        .move_linear(&up(&home, 2.0), 5.0)
        .map_err(link("the replacement test"))?;
    let second = robot.move_linear(&home, 5.0);
    let semantics = match second {
        Err(_) => MoveSemantics::Wait,
        Ok(()) => {
            std::thread::sleep(Duration::from_millis(200));
            let p = robot.measured_tcp().map_err(link("position read"))?;
            // Not replaced: 1 mm up by now. Replaced: turned back at once.
            if p.translation.z - home.translation.z > 0.5e-3 {
                MoveSemantics::Wait
            } else {
                MoveSemantics::Replace
            }
        }
    };
    // Back home whatever happened.
    let t = Instant::now();
    while robot.status().map_err(link("status read"))?.running() {
        if t.elapsed() > DEADLINE {
            return Err(ProbeError::Timeout {
                what: "the replacement test",
                waited_s: DEADLINE.as_secs_f64(),
            });
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    robot
        .move_linear(&home, 10.0)
        .map_err(link("the move back"))?;
    settle(robot, &home, "the move back")?;

    // Each live command is a move and a position read-back: two round trips at least.
    let link = LinkInfo {
        command_period_s: (2.0 * round_trip_s).max(0.001),
        latency_s: match semantics {
            MoveSemantics::Replace => feedback_s,
            MoveSemantics::Wait => step_s,
        },
        semantics,
    };
    Ok(LinkProbe {
        round_trip_s,
        feedback_s,
        step_s,
        semantics,
        link,
    })
}
