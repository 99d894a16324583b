//! The records the loop emits: fixed-size and `Copy` (no allocation in the control task), the
//! modes, events and end reasons they carry, and the events' JSON body.

use super::*;

/// How often the loop records the scene's body poses and the log shows the contact-force arrow:
/// 50 Hz, a view's frame rate; the numbers are on the 1 kHz channels.
pub const SCENE_PERIOD_NS: u64 = 20_000_000;

/// The loop's operating mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Collecting tare samples at the start pose.
    Taring,
    /// Following the nominal path; the controller is idle.
    FreeMotion,
    /// In contact: nominal point frozen, the wrench controller corrects it.
    ForceControl,
    /// A fault latched: holding or backing off, then the run ends.
    Stopping,
}

/// Something that happened once.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Event {
    /// The tare finished with this bias (external-load convention).
    Tare {
        /// Bias per axis.
        bias: [f64; 6],
    },
    /// The mode changed.
    Mode {
        /// New mode.
        mode: Mode,
    },
    /// Contact detected (the filtered force magnitude, N).
    Contact {
        /// |F| when contact was declared.
        force_n: f64,
    },
    /// An unexpected contact on a transfer ([`crate::collision`]), and the reaction taken.
    Collision {
        /// |F| when declared (N).
        force_n: f64,
        /// The part of |F| the planned motion explains (N).
        explained_n: f64,
        /// What the loop does about it.
        reaction: crate::config::CollisionReaction,
    },
    /// The path entered its guarded part: the approach through the band where contact can happen.
    Guarded,
    /// First touch: the controlled axis's force passed 10 % of its setpoint (N).
    Touch {
        /// Force on the controlled axis.
        force_n: f64,
    },
    /// The gain schedule changed: the stiffness it uses and the integral gain per step.
    Schedule {
        /// k̂ (or the prior before it is measured), N/m.
        stiffness_n_per_m: f64,
        /// Whether k̂ is measured (false: the stiffest-contact prior).
        measured: bool,
        /// g, mm/N per controller step.
        step_gain_mm_per_n: f64,
    },
    /// The oscillation guard backed the gain off.
    GainBackoff {
        /// The gain factor now in force.
        factor: f64,
    },
    /// The vacuum output changed.
    Vacuum {
        /// New state.
        on: bool,
    },
    /// A safety fault latched.
    Fault {
        /// Cause.
        cause: FaultCause,
        /// Offending value.
        value: f64,
        /// Limit.
        limit: f64,
        /// Axis, where it applies.
        axis: Option<u8>,
    },
    /// The run ended.
    End {
        /// Why.
        reason: EndReason,
    },
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// The nominal path finished without contact, on a path that expects none.
    PathComplete,
    /// The path expected contact and finished without it: the robot held at the path's end, the
    /// part kept (a surface lower than the CAD band, or a cell that is not the planned one).
    NoContact,
    /// Contact was held for the configured time.
    ContactHeld,
    /// Contact was held and the part released.
    Released,
    /// An unexpected contact on a transfer was complied with: the force held at its setpoint for
    /// the hold time, the part kept, the robot held there.
    CollisionHeld,
    /// A safety fault stopped the run.
    Fault,
    /// The time limit was reached.
    TimeLimit,
    /// The cell reported an error.
    CellError,
}

crate::named_enum!(Mode, "mode", {
    Taring => "taring",
    FreeMotion => "free-motion",
    ForceControl => "force-control",
    Stopping => "stopping",
});

crate::named_enum!(EndReason, "end", {
    PathComplete => "path-complete",
    NoContact => "no-contact",
    ContactHeld => "contact-held",
    Released => "released",
    CollisionHeld => "collision-held",
    Fault => "fault",
    TimeLimit => "time-limit",
    CellError => "cell-error",
});

impl From<Fault> for Event {
    fn from(f: Fault) -> Event {
        Event::Fault {
            cause: f.cause,
            value: f.value,
            limit: f.limit,
            axis: f.axis,
        }
    }
}

/// One recorded item. `t_ns` is the run time of the tick that produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Record {
    /// A raw sensor sample (external load on the tool, sensor frame).
    RawWrench {
        /// Time.
        t_ns: u64,
        /// Sensor sequence number.
        seq: u64,
        /// Fx Fy Fz Mx My Mz.
        wrench: [f64; 6],
    },
    /// The conditioned, filtered contact wrench the controller sees.
    FilteredWrench {
        /// Time.
        t_ns: u64,
        /// Fx Fy Fz Mx My Mz.
        wrench: [f64; 6],
    },
    /// Controller setpoint and selection.
    Setpoint {
        /// Time.
        t_ns: u64,
        /// f_d per axis.
        setpoint: [f64; 6],
        /// Force-controlled axes.
        selection: [bool; 6],
    },
    /// Controller internals per axis.
    Controller {
        /// Time.
        t_ns: u64,
        /// Mode.
        mode: Mode,
        /// e, de, Δu, u per axis (u in mm / degrees).
        steps: [Step; 6],
    },
    /// A TCP pose: commanded, measured or nominal.
    Tcp {
        /// Time.
        t_ns: u64,
        /// Which one.
        which: TcpKind,
        /// Pose in the base frame.
        pose: Pose,
    },
    /// Scheduler timing.
    Scheduler {
        /// Time.
        t_ns: u64,
        /// Lateness of this tick (ns).
        lateness_ns: u64,
        /// Overruns so far.
        overruns: u64,
        /// Skipped ticks so far.
        skipped: u64,
        /// Records the recorder dropped so far.
        dropped: u64,
    },
    /// An event.
    Event {
        /// Time.
        t_ns: u64,
        /// What.
        event: Event,
    },
    /// Where body `body` of the cell's [`Scene`] is (world frame), every [`SCENE_PERIOD_NS`].
    Body {
        /// Time.
        t_ns: u64,
        /// Index into the scene's bodies.
        body: u16,
        /// Pose in the scene's world frame.
        pose: Pose,
    },
}

/// Which TCP pose a [`Record::Tcp`] carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TcpKind {
    /// Sent to the robot.
    Commanded,
    /// Read back from the robot.
    Measured,
    /// The CAD path point before correction.
    Nominal,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) struct Time {
    sec: u64,
    nsec: u32,
}

#[cfg(feature = "foxglove")]
impl Time {
    pub(super) fn from_ns(t: u64) -> Time {
        Time {
            sec: t / 1_000_000_000,
            nsec: (t % 1_000_000_000) as u32,
        }
    }
}

/// JSON body of `/events`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct EventMsg {
    pub(super) timestamp: Time,
    /// The event.
    #[serde(flatten)]
    pub event: Event,
}

impl Record {
    /// Run time (ns).
    pub fn t_ns(&self) -> u64 {
        match *self {
            Record::RawWrench { t_ns, .. }
            | Record::FilteredWrench { t_ns, .. }
            | Record::Setpoint { t_ns, .. }
            | Record::Controller { t_ns, .. }
            | Record::Tcp { t_ns, .. }
            | Record::Scheduler { t_ns, .. }
            | Record::Event { t_ns, .. }
            | Record::Body { t_ns, .. } => t_ns,
        }
    }
}
