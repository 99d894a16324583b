//! An emulated HSES controller (§9 of the reference): the state machine a real client talks to.
//!
//! [`Controller`] is pure: it takes datagrams and simulated time and returns reply datagrams, so
//! it is tested without sockets and is deterministic. [`server`] puts it on two UDP ports with
//! optional fault injection. The robot behind it is a [`RobotModel`]: a point, an arm (cadpath's `arm`),
//! or (in the root crate) the rapier plant.
//!
//! (Longer than 600 lines: the controller's configuration, state, clock and the robot-port
//! dispatch with its header checks; commands, records and the file port are in submodules.)

mod commands;
pub mod es;
mod files;
use files::Transfer;
use records::clock_text;
pub mod job;
mod records;
pub mod robot;
pub mod server;
pub mod tools;

use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;

use crate::hses::command::{Cycle, MoveCartesian, MovePulse, Record, Request, Value, Var};
use crate::hses::error::CodecError;
use crate::hses::file::{self, FileService, LAST_BLOCK};
use crate::hses::header::{Division, ReplyHeader, RequestHeader, HEADER_LEN, MAX_DATA};
use crate::hses::reply::{
    field, Alarm, AlarmDetailed, ExecutingJob, ManagementTime, Status, SystemInfo,
};
use crate::hses::units::Speed;

pub use job::{load_check, JobRun};
pub use robot::{MotionError, MoveKind, MoveSpec, MoveTarget, PointRobot, RobotModel};

/// Controller family: decides the S-variable width and whether 0x8C / 0x30C exist (§9 rule 14).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// DX100 / FS100: 16-byte S only; 0x8C and 0x30C are undefined.
    Dx100,
    /// DX200 / YRC1000: 32-byte S through 0x8C / 0x30C as well.
    Dx200,
}

/// How the emulated controller starts and which optional behaviours it has.
#[derive(Debug, Clone)]
pub struct EmulatorConfig {
    /// Family.
    pub family: Family,
    /// Teach mode at start (default: play, as a controller left in remote playback).
    pub teach: bool,
    /// Command remote at start.
    pub remote: bool,
    /// Servo on at start.
    pub servo: bool,
    /// Command hold at start.
    pub hold: bool,
    /// An alarm code active at start.
    pub alarm: Option<u32>,
    /// Safety circuit open: servo on is refused with 3450.
    pub estop: bool,
    /// Bare status bytes (0x08 / 0x09 / 0x28) instead of 0x1F + A000 / A002 / A001 (§3.1).
    pub strict_status: bool,
    /// Only the natural write size for B / I / registers / I/O (§9 rule 7); else 1-4 bytes.
    pub strict_sizes: bool,
    /// Answer a move sent while moving with 2010 instead of replacing the target (§4.9).
    pub refuse_move_while_moving: bool,
    /// Answer a load of an existing job with E28C instead of overwriting it (§6.4).
    pub strict_overwrite: bool,
    /// Variable / I/O writes need command remote (§5: configurable, off by default).
    pub writes_need_remote: bool,
    /// Let HSES write general inputs (bytes 1-512), so that job WAITs can be satisfied in tests.
    pub writable_inputs: bool,
    /// B, I, D, R, S variables per kind.
    pub variables: u16,
    /// P, BP, EX variables per kind.
    pub positions: u16,
    /// Commands answered with `busy_code` (test switch for client retry paths, §9 rule 11).
    pub busy_commands: Vec<u16>,
    /// The busy code (E444, D8F1 or FFF6).
    pub busy_code: u16,
    /// How many busy answers to give per listed command before executing it (0 = always busy).
    pub busy_times: u32,
    /// Seconds a file transfer may wait for the peer before it is discarded (E28B).
    pub transfer_timeout_s: f64,
    /// Files that cannot be deleted (E2AF).
    pub protected_files: Vec<String>,
    /// Wall-clock start, seconds since the Unix epoch (for 0x88 and alarm times).
    pub start_unix_s: u64,
    /// Tool files: tool number → the TCP in the flange frame, X Y Z (mm) Rx Ry Rz (deg). A
    /// cartesian target of tool n (a move's tool word, a job position's `///TOOL`) is reached by
    /// moving the flange to target · tool⁻¹, and position reads report the TCP of the tool last
    /// moved with. Tools not listed are the bare flange.
    pub tools: BTreeMap<u8, [f64; 6]>,
    /// Number a one-block list or file `0x8000_0000` instead of `0x8000_0001`, as some
    /// controller emulators do (§6.2): clients must take bit 31 as the end whatever the count.
    pub one_block_as_zero: bool,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        EmulatorConfig {
            family: Family::Dx200,
            teach: false,
            remote: true,
            servo: false,
            hold: false,
            alarm: None,
            estop: false,
            strict_status: false,
            strict_sizes: false,
            refuse_move_while_moving: false,
            strict_overwrite: false,
            writes_need_remote: false,
            writable_inputs: false,
            variables: 100,
            positions: 128,
            busy_commands: Vec::new(),
            busy_code: code::BUSY,
            busy_times: 0,
            transfer_timeout_s: 5.0,
            protected_files: Vec::new(),
            start_unix_s: 0,
            one_block_as_zero: false,
            tools: BTreeMap::new(),
        }
    }
}

/// Counters a test or the CLI can print.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Robot-port requests answered with success.
    pub ok: u64,
    /// Requests answered with an error.
    pub refused: u64,
    /// Datagrams dropped without an answer.
    pub dropped: u64,
    /// Files loaded.
    pub loads: u64,
    /// Jobs finished (END reached).
    pub jobs_finished: u64,
    /// Moves accepted and started (either protocol).
    pub moves: u64,
}

/// An HSES error answer: the added code (or a bare strict status).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Refusal {
    status: u8,
    added: Option<u16>,
}

fn refuse(code: u16) -> Refusal {
    Refusal {
        status: 0x1F,
        added: Some(code),
    }
}

/// Added-status codes the preconditions use (§3.2, §5): the crate's one table.
pub use crate::hses::codes as code;

/// Alarm raised when a job reaches an instruction the emulator does not execute (emulator-specific
/// number; the name says what happened).
pub const ALARM_UNSUPPORTED: u32 = 9100;
/// Alarm raised when a motion fails in the robot model (unreachable pose on the path).
pub const ALARM_MOTION: u32 = 9101;

/// The emulated controller.
pub struct Controller {
    cfg: EmulatorConfig,
    /// The tool of the last cartesian move (what position reads report the TCP of).
    active_tool: u8,
    robot: Box<dyn RobotModel>,
    teach: bool,
    remote: bool,
    cycle: Cycle,
    servo: bool,
    hold_pendant: bool,
    hold_external: bool,
    hold_command: bool,
    hlock: bool,
    /// Current alarms, latest first (at most 4 are reported).
    alarms: Vec<Alarm>,
    history: Vec<Alarm>,
    error: bool,
    vars: HashMap<(Var, u16), Value>,
    io: HashMap<u16, u8>,
    /// Jobs by upper-case file name (`NAME.JBI`).
    files: BTreeMap<String, Vec<u8>>,
    selected: Option<String>,
    run: Option<JobRun>,
    /// A motion commanded over HSES (0x8A / 0x8B) is in progress.
    hses_motion: bool,
    message: Vec<u8>,
    now_s: f64,
    servo_on_s: f64,
    playback_s: f64,
    moving_s: f64,
    busy_left: HashMap<u16, u32>,
    transfers: HashMap<(SocketAddr, u8), Transfer>,
    /// Loads that finished, with the number of their last block: a repeated last block (our
    /// final ACK was lost) is ACKed again.
    finished_loads: Vec<((SocketAddr, u8), u32)>,
    /// Counters.
    pub counters: Counters,
}

fn general_output_byte(n: u16) -> (u16, u8) {
    (1001 + (n - 1) / 8, ((n - 1) % 8) as u8)
}
fn general_input_byte(n: u16) -> (u16, u8) {
    (1 + (n - 1) / 8, ((n - 1) % 8) as u8)
}

/// I/O areas (§4.7): (first, last, writable by HSES).
const IO_AREAS: &[(u16, u16, bool)] = &[
    (1, 512, false),
    (1001, 1512, false),
    (2001, 2512, false),
    (2701, 2956, true),
    (3001, 3512, false),
    (3701, 3956, false),
    (4001, 4256, false),
    (5001, 5512, false),
    (6001, 6064, false),
    (7001, 7999, false),
    (8001, 8512, false),
    (8701, 8720, false),
];

impl Controller {
    /// A controller in the state `cfg` describes, driving `robot`.
    pub fn new(cfg: EmulatorConfig, robot: Box<dyn RobotModel>) -> Controller {
        let mut c = Controller {
            active_tool: 0,
            teach: cfg.teach,
            remote: cfg.remote,
            cycle: Cycle::OneCycle,
            servo: cfg.servo && !cfg.estop,
            hold_pendant: false,
            hold_external: false,
            hold_command: cfg.hold,
            hlock: false,
            alarms: Vec::new(),
            history: Vec::new(),
            error: false,
            vars: HashMap::new(),
            io: HashMap::new(),
            files: BTreeMap::new(),
            selected: None,
            run: None,
            hses_motion: false,
            message: Vec::new(),
            now_s: 0.0,
            servo_on_s: 0.0,
            playback_s: 0.0,
            moving_s: 0.0,
            busy_left: HashMap::new(),
            transfers: HashMap::new(),
            finished_loads: Vec::new(),
            counters: Counters::default(),
            robot,
            cfg,
        };
        if let Some(a) = c.cfg.alarm {
            c.raise_alarm(a, 0, "ALARM AT START");
        }
        c
    }

    /// The robot model.
    pub fn robot(&self) -> &dyn RobotModel {
        self.robot.as_ref()
    }

    /// Simulated seconds since start.
    pub fn now_s(&self) -> f64 {
        self.now_s
    }

    /// Stores a job file directly (as if loaded), after the same checks as an HSES load.
    /// Installs every `.JBI` file of `dir` (as if loaded over HSES, with the same load check).
    /// Returns the names installed; the error names the file and the refusal.
    pub fn install_jobs_dir(&mut self, dir: &std::path::Path) -> Result<Vec<String>, String> {
        let entries =
            std::fs::read_dir(dir).map_err(|e| format!("reading --jobs {}: {e}", dir.display()))?;
        let mut names = Vec::new();
        for e in entries {
            let path = e
                .map_err(|e| format!("reading --jobs {}: {e}", dir.display()))?
                .path();
            let is_job = path
                .extension()
                .is_some_and(|x| x.eq_ignore_ascii_case("jbi"));
            if !is_job {
                continue;
            }
            let text =
                std::fs::read(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            self.install_job(&name, &text).map_err(|(code, why)| {
                format!("{}: refused with {code:#06x}: {why}", path.display())
            })?;
            names.push(name);
        }
        Ok(names)
    }

    /// Installs one job file as if it had been loaded over HSES (the load check included).
    pub fn install_job(&mut self, name: &str, text: &[u8]) -> Result<(), (u16, String)> {
        let key = name.to_ascii_uppercase();
        load_check(&key, text, self.cfg.family)?;
        self.files.insert(key, text.to_vec());
        Ok(())
    }

    /// Sets an I/O byte as the cell's wiring would (e.g. a valve that is on at start), and tells
    /// the robot model.
    pub fn set_io(&mut self, byte: u16, value: u8) {
        self.io.insert(byte, value);
        self.robot.io_changed(byte, value);
    }

    /// The stored file names.
    pub fn file_names(&self) -> Vec<String> {
        self.files.keys().cloned().collect()
    }

    /// The status words (0x72).
    pub fn status(&self) -> Status {
        let mut d1 = match self.cycle {
            Cycle::Step => 1,
            Cycle::OneCycle => 2,
            Cycle::Continuous => 4,
        };
        if self.running() {
            d1 |= 1 << 3;
        }
        d1 |= if self.teach { 1 << 5 } else { 1 << 6 };
        if self.remote {
            d1 |= 1 << 7;
        }
        let mut d2 = 0;
        for (on, bit) in [
            (self.hold_pendant, 1),
            (self.hold_external, 2),
            (self.hold_command, 3),
            (!self.alarms.is_empty(), 4),
            (self.error, 5),
            (self.servo, 6),
        ] {
            if on {
                d2 |= 1 << bit;
            }
        }
        Status {
            data1: d1,
            data2: d2,
        }
    }

    fn running(&self) -> bool {
        self.hses_motion || self.run.as_ref().is_some_and(|r| !r.paused)
    }

    fn held(&self) -> Option<u16> {
        if self.hold_pendant {
            Some(code::HOLD_PENDANT)
        } else if self.hold_external {
            Some(code::HOLD_EXTERNAL)
        } else if self.hold_command {
            Some(code::HOLD_COMMAND)
        } else {
            None
        }
    }

    /// Raises an alarm: motion stops, the servo goes off (as on a real controller).
    pub fn raise_alarm(&mut self, code: u32, data: u32, name: &str) {
        let a = Alarm {
            code,
            data,
            data_type: if data != 0 { 1 } else { 0 },
            time: clock_text(self.cfg.start_unix_s + self.now_s as u64),
            name: name.chars().take(32).collect(),
        };
        self.alarms.insert(0, a.clone());
        self.history.insert(0, a);
        self.history.truncate(100);
        self.halt();
        self.servo = false;
    }

    /// Stops motion and pauses the job (hold, servo off, alarm).
    fn halt(&mut self) {
        self.robot.stop();
        self.hses_motion = false;
        if let Some(r) = &mut self.run {
            r.pause();
        }
    }

    /// Advances simulated time: robot motion, then the job.
    pub fn advance(&mut self, dt_s: f64) {
        if dt_s.is_nan() || dt_s <= 0.0 {
            return;
        }
        self.now_s += dt_s;
        if self.servo {
            self.servo_on_s += dt_s;
        }
        if self.running() {
            self.playback_s += dt_s;
        }
        if self.robot.moving() {
            self.moving_s += dt_s;
        }
        self.robot.step(dt_s);
        if let Some(f) = self.robot.take_fault() {
            self.raise_alarm(ALARM_MOTION, 0, &f);
        }
        if self.hses_motion && !self.robot.moving() {
            self.hses_motion = false;
        }
        if self.run.as_ref().is_some_and(|r| !r.paused) {
            let mut run = self.run.take().expect("checked");
            let outcome = run.tick(
                dt_s,
                self.robot.as_mut(),
                &mut self.io,
                self.cycle,
                (&self.cfg.tools, &mut self.active_tool),
            );
            match outcome {
                job::Outcome::Continue => self.run = Some(run),
                job::Outcome::Finished => {
                    self.counters.jobs_finished += 1;
                }
                job::Outcome::Alarm { code, line, text } => {
                    self.run = Some(run);
                    self.raise_alarm(code, line, &text);
                }
            }
        }
    }

    // ----- robot port -----------------------------------------------------------------------

    /// Handles one datagram received on the robot-control port; `None` = drop silently.
    pub fn handle_robot(&mut self, b: &[u8]) -> Option<Vec<u8>> {
        let (h, data) = match self.validate(b, Division::Robot) {
            Ok(Some(x)) => x,
            Ok(None) => {
                self.counters.dropped += 1;
                return None;
            }
            Err(reply) => {
                self.counters.refused += 1;
                return Some(reply);
            }
        };
        let result = self.robot_request(&h, data);
        Some(self.answer(&h, result))
    }

    fn answer(&mut self, h: &RequestHeader, result: Result<Vec<u8>, Refusal>) -> Vec<u8> {
        let (header, data) = match result {
            Ok(d) => {
                self.counters.ok += 1;
                (ReplyHeader::ok(h), d)
            }
            Err(r) => {
                self.counters.refused += 1;
                (
                    ReplyHeader {
                        status: r.status,
                        added: [r.added, None],
                        ..ReplyHeader::ok(h)
                    },
                    Vec::new(),
                )
            }
        };
        header
            .encode(&data)
            .expect("replies are built within the 479-byte limit")
    }

    /// The §9 header checks, in the table's order. Ok(None) = drop; Err = the error reply.
    fn validate<'a>(
        &self,
        b: &'a [u8],
        port: Division,
    ) -> Result<Option<(RequestHeader, &'a [u8])>, Vec<u8>> {
        if b.len() < 12 {
            return Ok(None);
        }
        let echo = |code: u16| -> Vec<u8> {
            let h = RequestHeader {
                division: port,
                request_id: b[11],
                block: 0,
                command: 0,
                instance: 0,
                attribute: 0,
                service: b.get(29).copied().unwrap_or(0),
            };
            ReplyHeader::error(&h, code)
                .encode(&[])
                .expect("empty reply")
        };
        if b.len() < HEADER_LEN {
            return Err(echo(code::COMMAND_SIZE));
        }
        if b.len() > HEADER_LEN + MAX_DATA {
            return Err(echo(code::FRAME_SIZE_OVER));
        }
        let (h, ack, data) = match RequestHeader::decode_any(b, None) {
            Ok(x) => x,
            Err(e) => return Err(echo(e.added_status().unwrap_or(code::COMMAND_SIZE))),
        };
        if h.division != port {
            return Err(echo(code::DIVISION));
        }
        if ack == 1 {
            // Only file transfers carry ACK = 1 from the PC; the file port handles them.
            return Ok(None);
        }
        if h.block != 0 {
            return Err(echo(code::BLOCK));
        }
        Ok(Some((h, data)))
    }

    fn strictable(&self, e: &CodecError) -> Refusal {
        if self.cfg.strict_status && e.strict_status() != 0x1F {
            Refusal {
                status: e.strict_status(),
                added: None,
            }
        } else {
            refuse(e.added_status().unwrap_or(code::DATA_SIZE))
        }
    }

    fn robot_request(&mut self, h: &RequestHeader, data: &[u8]) -> Result<Vec<u8>, Refusal> {
        if self.cfg.family == Family::Dx100 && (h.command == 0x8C || h.command == 0x30C) {
            // A DX100 answers 0x8C with "command not defined" (§4.6), which clients probe.
            return Err(Refusal {
                status: 0x08,
                added: None,
            });
        }
        if self.cfg.busy_commands.contains(&h.command) {
            let left = self
                .busy_left
                .entry(h.command)
                .or_insert(self.cfg.busy_times);
            if self.cfg.busy_times == 0 || *left > 0 {
                *left = left.saturating_sub(1);
                return Err(refuse(self.cfg.busy_code));
            }
            self.busy_left.remove(&h.command);
        }
        let req = Request::from_wire(h.command, h.instance, h.attribute, h.service, data)
            .map_err(|e| self.strictable(&e))?;
        if self.cfg.strict_sizes {
            if let Request::WriteVar { value, .. } = &req {
                if data.len() != value.var().size() {
                    return Err(refuse(code::DATA_SIZE));
                }
            }
        }
        self.execute(req)
    }

    fn instance_error(&self) -> Refusal {
        if self.cfg.strict_status {
            Refusal {
                status: 0x28,
                added: None,
            }
        } else {
            refuse(code::INSTANCE)
        }
    }

    fn check_var_index(&self, var: Var, index: u16, write: bool) -> Result<(), Refusal> {
        let ok = match var {
            Var::P | Var::Bp | Var::Ex => index < self.cfg.positions,
            Var::M => index < if write { 560 } else { 1000 },
            Var::Io => {
                let area = IO_AREAS.iter().find(|a| (a.0..=a.1).contains(&index));
                match area {
                    None => false,
                    Some(a) if write => {
                        let input = self.cfg.writable_inputs && a.0 == 1;
                        if !a.2 && !input {
                            return Err(refuse(code::PROHIBITED));
                        }
                        true
                    }
                    Some(_) => true,
                }
            }
            _ => index < self.cfg.variables,
        };
        if ok {
            Ok(())
        } else {
            Err(self.instance_error())
        }
    }

    fn default_value(var: Var) -> Value {
        match var {
            Var::B => Value::B(0),
            Var::I => Value::I(0),
            Var::D => Value::D(0),
            Var::R => Value::R(0.0),
            Var::S => Value::S(Vec::new()),
            Var::S32 => Value::S32(Vec::new()),
            Var::P => Value::P(crate::hses::command::Position::default()),
            Var::Bp => Value::Bp(Default::default()),
            Var::Ex => Value::Ex(Default::default()),
            Var::Io => Value::Io(0),
            Var::M => Value::M(0),
        }
    }

    fn get_var(&self, var: Var, index: u16) -> Value {
        if var == Var::Io {
            return Value::Io(self.io.get(&index).copied().unwrap_or(0));
        }
        self.vars
            .get(&(var, index))
            .cloned()
            .unwrap_or_else(|| Self::default_value(var))
    }

    fn set_var(&mut self, index: u16, value: Value) {
        match value {
            Value::Io(v) => {
                self.io.insert(index, v);
                self.robot.io_changed(index, v);
            }
            v => {
                self.vars.insert((v.var(), index), v);
            }
        }
    }

    fn write_check(&self) -> Result<(), Refusal> {
        if self.cfg.writes_need_remote && !self.remote {
            return Err(refuse(code::NOT_REMOTE));
        }
        Ok(())
    }

    /// The pendant message last displayed (0x85).
    pub fn message(&self) -> &[u8] {
        &self.message
    }
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Controller")
            .field("robot", &self.robot.describe())
            .field("servo", &self.servo)
            .field("remote", &self.remote)
            .finish_non_exhaustive()
    }
}
