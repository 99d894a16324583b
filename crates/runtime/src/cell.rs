//! The seam between the runtime and the world: a simulated plant or the live cell.
//!
//! Frames and signs (documented once, used everywhere):
//! - Poses are TCP poses in the robot base frame (right-handed, Z up), SI units.
//! - The F/T sensor frame has the tool's axes (Z out of the flange) and its origin on the flange.
//! - A raw [`WrenchSample`] follows the usual F/T-sensor convention: it is the external load acting on
//!   the tool, in the sensor frame. A tool hanging straight down reads +m·g on Fz; pushing the tool
//!   tip against a surface below reads negative Fz.
//! - The controller works on the *contact wrench* (see [`crate::conditioning`]): the wrench the tool
//!   applies to its environment after tare and gravity compensation. Pressing down with 5 N is
//!   Fz = +5 N, so e = f_d − f_a > 0 asks for more pressure and a positive correction moves the TCP
//!   along +axis of the sensor frame, which increases the contact force.

/// A TCP pose in the robot base frame (the workspace's one pose type).
pub use cellctl_geom::Pose;

/// One raw F/T sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchSample {
    /// Sensor sequence number (increments per sample; gaps mean lost samples).
    pub seq: u64,
    /// Sample time, ns on the run's clock.
    pub t_ns: u64,
    /// Fx Fy Fz (N), Mx My Mz (N·m): the external load on the tool, in the sensor frame.
    pub wrench: [f64; 6],
}

/// What a controller does with a new move while one is in progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MoveSemantics {
    /// Streaming: the newest setpoint replaces the one in progress.
    Replace,
    /// Move-and-wait: one move at a time; the next only once "running" has cleared.
    Wait,
}

crate::named_enum!(MoveSemantics, "move semantics", { Replace => "replace", Wait => "wait" });

/// What the runtime knows of the robot link, and so how it commands the robot.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LinkInfo {
    /// Shortest interval between setpoints the controller takes (s).
    pub command_period_s: f64,
    /// Command → motion latency (s): transport delay plus servo lag for a streaming link; the
    /// time of one small move, start to "running" cleared, for a move-and-wait link.
    pub latency_s: f64,
    /// Replace or wait.
    pub semantics: MoveSemantics,
}

impl LinkInfo {
    /// What the runtime assumes of a controller nobody has measured: move-and-wait at the pace of
    /// an HSES-class request/response link.
    pub const UNKNOWN: LinkInfo = LinkInfo {
        command_period_s: 0.05,
        latency_s: 0.06,
        semantics: MoveSemantics::Wait,
    };
}

/// A solid of the cell's scene (the workspace's one solid primitive).
pub use cellctl_geom::Solid;

/// What a body of the scene is (a view colours it by this).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyRole {
    /// Part of the cell that does not move (a table, a fixture).
    Fixed,
    /// The tool on the flange.
    Tool,
    /// A part the tool handles.
    Part,
    /// An obstacle (one that can yield).
    Obstacle,
}

/// One body of a cell's scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneBody {
    /// Its name (unique in the scene; a view names the body's frame after it).
    pub name: String,
    /// What it is.
    pub role: BodyRole,
    /// Its solids, each with its pose in the body's frame.
    pub solids: Vec<(Solid, Pose)>,
}

/// What a cell looks like, for the run log's 3D view: its bodies (their poses come from
/// [`Cell::body_pose`] while it runs) and where the robot base is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The robot base in the scene's world frame (where it really is, calibration error included).
    pub robot_base: Pose,
    /// The bodies, in the order [`Cell::body_pose`] numbers them.
    pub bodies: Vec<SceneBody>,
}

/// A cell's scene as planned, for a cell that cannot see its bodies (a real one): each body at
/// its planned pose, the tool following the measured TCP.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlannedScene {
    /// The scene.
    pub scene: Scene,
    /// Each body's planned pose (world frame), in the scene's order.
    pub poses: Vec<Pose>,
    /// The tool body, if the scene has one: its index and its pose in the TCP frame.
    pub tool: Option<(usize, Pose)>,
}

impl PlannedScene {
    /// Where body `i` is shown with the robot at `measured_tcp` (base frame).
    pub fn body_pose(&self, i: usize, measured_tcp: &Pose) -> Option<Pose> {
        match self.tool {
            Some((t, in_tcp)) if t == i => Some(self.scene.robot_base * measured_tcp * in_tcp),
            _ => self.poses.get(i).copied(),
        }
    }
}

/// What the runtime drives each base tick.
pub trait Cell {
    /// Advances the cell to base tick `tick` (a simulated plant integrates `dt_s`; hardware polls).
    fn tick(&mut self, tick: u64, dt_s: f64) -> crate::Result<()>;
    /// The newest sensor sample since the last call, if any.
    fn latest_wrench(&mut self) -> Option<WrenchSample>;
    /// The measured TCP pose.
    fn measured_tcp(&self) -> Pose;
    /// Commands the TCP to `pose`; `seq` identifies the command for acknowledgement.
    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> crate::Result<()>;
    /// Highest command sequence number the robot has acknowledged.
    fn acked_seq(&self) -> Option<u64>;
    /// Sets a digital output (e.g. the vacuum valve).
    fn set_output(&mut self, output: u16, on: bool) -> crate::Result<()>;
    /// The robot link's period, latency and move semantics.
    fn link(&self) -> LinkInfo;
    /// Whether the robot reports "running" (a move in progress); a streaming link never waits.
    fn robot_running(&self) -> bool;
    /// What the cell looks like, if it knows (a simulated plant does; a real cell does not).
    fn scene(&self) -> Option<Scene> {
        None
    }
    /// Where body `i` of [`Cell::scene`] is now, in the scene's world frame.
    fn body_pose(&self, i: usize) -> Option<Pose> {
        let _ = i;
        None
    }
}
