//! An emulated HSES controller (§9 of the reference): the state machine a real client talks to.
//!
//! [`Controller`] is pure: it takes datagrams and simulated time and returns reply datagrams, so
//! it is tested without sockets and is deterministic. [`server`] puts it on two UDP ports with
//! optional fault injection. The robot behind it is a [`RobotModel`]: a point, the cadpath arm,
//! or (in the root crate) the rapier plant.

pub mod job;
pub mod robot;
pub mod server;

use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;

use crate::command::{Cycle, MoveCartesian, MovePulse, Record, Request, Value, Var};
use crate::file::{self, FileService, LAST_BLOCK};
use crate::header::{Division, ReplyHeader, RequestHeader, HEADER_LEN, MAX_DATA};
use crate::reply::{field, Alarm, AlarmDetailed, ExecutingJob, ManagementTime, Status, SystemInfo};
use crate::units::Speed;
use crate::CodecError;

pub use job::{load_check, JobRun};
pub use robot::{ArmRobot, MotionError, MoveKind, MoveSpec, MoveTarget, PointRobot, RobotModel};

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
pub use crate::codes as code;

/// Alarm raised when a job reaches an instruction the emulator does not execute (emulator-specific
/// number; the name says what happened).
pub const ALARM_UNSUPPORTED: u32 = 9100;
/// Alarm raised when a motion fails in the robot model (unreachable pose on the path).
pub const ALARM_MOTION: u32 = 9101;

enum Transfer {
    /// Controller → PC (list, save): blocks, index of the block awaiting its ACK.
    Out {
        service: FileService,
        data: Vec<u8>,
        next: usize,
        last_seen_s: f64,
    },
    /// PC → controller (load): name, bytes so far, last block stored.
    In {
        name: String,
        data: Vec<u8>,
        last_block: u32,
        last_seen_s: f64,
    },
}

/// The emulated controller.
pub struct Controller {
    cfg: EmulatorConfig,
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

fn clock_text(unix_s: u64) -> String {
    // Civil date from days since 1970-01-01 (proleptic Gregorian).
    let days = (unix_s / 86_400) as i64;
    let sod = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}/{m:02}/{d:02} {:02}:{:02}",
        sod / 3600,
        sod % 3600 / 60
    )
}

fn elapsed_text(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{:06}:{:02}'{:02}", s / 3600, s % 3600 / 60, s % 60)
}

impl Controller {
    /// A controller in the state `cfg` describes, driving `robot`.
    pub fn new(cfg: EmulatorConfig, robot: Box<dyn RobotModel>) -> Controller {
        let mut c = Controller {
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
            let outcome = run.tick(dt_s, self.robot.as_mut(), &mut self.io, self.cycle);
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
            Var::P => Value::P(crate::command::Position::default()),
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

    fn execute(&mut self, req: Request) -> Result<Vec<u8>, Refusal> {
        match req {
            Request::Read {
                record,
                instance,
                element,
            } => {
                let whole = self.record(record, instance)?;
                let range = record
                    .element_range(element)
                    .ok_or_else(|| refuse(code::ATTRIBUTE))?;
                Ok(whole[range].to_vec())
            }
            Request::ReadVar {
                var,
                index,
                element,
            } => {
                self.check_var_index(var, index, false)?;
                let mut d = Vec::new();
                self.get_var(var, index)
                    .encode(&mut d)
                    .map_err(|_| refuse(code::DATA_SIZE))?;
                if element > 0 {
                    let i = element as usize - 1;
                    d = d[4 * i..4 * i + 4].to_vec();
                }
                Ok(d)
            }
            Request::WriteVar { index, value } => {
                self.check_var_index(value.var(), index, true)?;
                self.write_check()?;
                self.set_var(index, value);
                Ok(Vec::new())
            }
            Request::ReadVars { var, first, count } => self.read_vars(var, first, count),
            Request::WriteVars { first, values } => self.write_vars(first, values),
            Request::ResetAlarm => {
                self.alarms.clear();
                Ok(Vec::new())
            }
            Request::CancelError => {
                self.error = false;
                Ok(Vec::new())
            }
            Request::Hold(on) => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                self.hold_command = on;
                if on {
                    self.halt();
                }
                Ok(Vec::new())
            }
            Request::Servo(on) => self.servo_request(on),
            Request::HLock(on) => {
                self.hlock = on;
                Ok(Vec::new())
            }
            Request::SelectCycle(c) => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                self.cycle = c;
                Ok(Vec::new())
            }
            Request::DisplayMessage(m) => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                self.message = m;
                Ok(Vec::new())
            }
            Request::StartJob => self.start_job(),
            Request::SelectJob {
                instance,
                name,
                line,
            } => self.select_job(instance, &name, line),
            Request::MoveCartesian(m) => self.move_cartesian(&m),
            Request::MovePulse(m) => self.move_pulse(&m),
        }
    }

    fn read_vars(&self, var: Var, first: u16, count: u32) -> Result<Vec<u8>, Refusal> {
        let last = first as u32 + count - 1;
        if last > u16::MAX as u32 {
            return Err(self.instance_error());
        }
        let values: Vec<Value> = (first..=last as u16)
            .map(|i| {
                self.check_var_index(var, i, false)?;
                Ok(self.get_var(var, i))
            })
            .collect::<Result<_, Refusal>>()?;
        crate::reply::encode_plural(&values).map_err(|_| refuse(code::DATA_SIZE))
    }

    fn write_vars(&mut self, first: u16, values: Vec<Value>) -> Result<Vec<u8>, Refusal> {
        let n = values.len() as u32;
        if first as u32 + n - 1 > u16::MAX as u32 {
            return Err(self.instance_error());
        }
        for i in 0..n as u16 {
            self.check_var_index(values[0].var(), first + i, true)?;
        }
        self.write_check()?;
        for (i, v) in values.into_iter().enumerate() {
            self.set_var(first + i as u16, v);
        }
        // §4.8: the write reply is empty by default.
        Ok(Vec::new())
    }

    fn servo_request(&mut self, on: bool) -> Result<Vec<u8>, Refusal> {
        if on {
            if !self.remote {
                return Err(refuse(code::NOT_REMOTE));
            }
            if self.cfg.estop {
                return Err(refuse(code::SERVO_CANNOT_ON));
            }
            if !self.alarms.is_empty() {
                return Err(refuse(code::ALARM));
            }
            self.servo = true;
        } else {
            self.servo = false;
            self.halt();
        }
        Ok(Vec::new())
    }

    fn start_job(&mut self) -> Result<Vec<u8>, Refusal> {
        self.motion_preconditions()?;
        if self.running() {
            return Err(refuse(code::RUNNING));
        }
        let name = self
            .selected
            .clone()
            .ok_or_else(|| refuse(code::NO_JOB_SELECTED))?;
        match &mut self.run {
            Some(r) if r.name == name && r.paused => r.resume(),
            _ => {
                let text = self
                    .files
                    .get(&format!("{name}.JBI"))
                    .ok_or_else(|| refuse(code::NO_SUCH_JOB))?;
                let run = JobRun::new(&name, text).map_err(|_| refuse(code::NO_SUCH_JOB))?;
                self.run = Some(run);
            }
        }
        Ok(Vec::new())
    }

    fn select_job(&mut self, instance: u16, name: &[u8], line: u32) -> Result<Vec<u8>, Refusal> {
        if instance != 1 && !(10..=25).contains(&instance) {
            return Err(self.instance_error());
        }
        if self.running() {
            return Err(refuse(code::RUNNING));
        }
        if !self.remote {
            return Err(refuse(code::NOT_REMOTE));
        }
        let ok_char = |c: &u8| c.is_ascii_alphanumeric() || *c == b'-' || *c == b'_';
        if name.is_empty() || !name.iter().all(ok_char) {
            return Err(refuse(code::BAD_JOB_NAME));
        }
        let upper = String::from_utf8_lossy(name).to_ascii_uppercase();
        if !self.files.contains_key(&format!("{upper}.JBI")) {
            return Err(refuse(code::NO_SUCH_JOB));
        }
        let _ = line; // jobs start from their first instruction; the line is accepted
        self.run = None;
        self.selected = Some(upper);
        Ok(Vec::new())
    }

    fn move_cartesian(&mut self, m: &MoveCartesian) -> Result<Vec<u8>, Refusal> {
        self.motion_preconditions()?;
        self.move_checks(m.robot_group, m.speed)?;
        if !(16..=19).contains(&m.frame) {
            return Err(refuse(code::FRAME));
        }
        if m.frame != 16 {
            // Only the base frame is modelled: robot/user/tool frames are not taught.
            return Err(refuse(if m.frame == 18 {
                code::USER_FRAME
            } else {
                code::FRAME
            }));
        }
        if m.tool > 63 {
            return Err(refuse(code::TOOL));
        }
        let mut target: [f64; 6] = [
            m.xyz[0].mm(),
            m.xyz[1].mm(),
            m.xyz[2].mm(),
            m.rxyz[0].deg(),
            m.rxyz[1].deg(),
            m.rxyz[2].deg(),
        ];
        let kind = match m.kind {
            1 => MoveKind::Joint,
            2 => MoveKind::Linear,
            3 => {
                let here = self.robot.cartesian();
                for i in 0..6 {
                    target[i] += here[i];
                }
                MoveKind::Linear
            }
            _ => return Err(self.instance_error()),
        };
        self.start_motion(MoveSpec {
            kind,
            target: MoveTarget::Cartesian(target),
            speed: m.speed,
        })
    }

    fn move_pulse(&mut self, m: &MovePulse) -> Result<Vec<u8>, Refusal> {
        self.motion_preconditions()?;
        self.move_checks(m.robot_group, m.speed)?;
        if m.tool > 63 {
            return Err(refuse(code::TOOL));
        }
        let kind = match m.kind {
            1 => MoveKind::Joint,
            2 => MoveKind::Linear,
            _ => return Err(self.instance_error()),
        };
        self.start_motion(MoveSpec {
            kind,
            target: MoveTarget::Pulse(m.axes),
            speed: m.speed,
        })
    }

    /// §5 for 0x86 and the moves, in the table's order.
    fn motion_preconditions(&self) -> Result<(), Refusal> {
        if !self.remote {
            return Err(refuse(code::NOT_REMOTE));
        }
        if self.teach {
            return Err(refuse(code::MODE));
        }
        if !self.alarms.is_empty() || self.error {
            return Err(refuse(code::ALARM));
        }
        if let Some(h) = self.held() {
            return Err(refuse(h));
        }
        if !self.servo {
            return Err(refuse(code::SERVO_OFF));
        }
        Ok(())
    }

    fn move_checks(&self, group: u32, speed: Speed) -> Result<(), Refusal> {
        if group != 1 {
            return Err(refuse(code::GROUP));
        }
        let (_, v) = speed.wire();
        if v == 0 {
            return Err(refuse(code::SPEED_NOT_SET));
        }
        if let Speed::JointHundredthPct(p) = speed {
            if p > 10_000 {
                return Err(refuse(code::SPEED));
            }
        }
        if self.cfg.refuse_move_while_moving && self.running() {
            return Err(refuse(code::RUNNING));
        }
        Ok(())
    }

    fn start_motion(&mut self, m: MoveSpec) -> Result<Vec<u8>, Refusal> {
        // A move over HSES replaces a running job's motion: the job is dropped, as the pendant
        // would after a manual intervention.
        self.run = None;
        self.robot.start(&m).map_err(|e| match e {
            MotionError::Speed(_) => refuse(code::SPEED),
            _ => refuse(code::RANGE),
        })?;
        self.hses_motion = self.robot.moving();
        Ok(Vec::new())
    }

    #[allow(
        clippy::too_many_lines,
        reason = "one short arm per status record of the reference, read as one table"
    )]
    fn record(&self, record: Record, instance: u16) -> Result<Vec<u8>, Refusal> {
        let eight = |w: [i32; 8]| -> Vec<u8> { w.iter().flat_map(|v| v.to_le_bytes()).collect() };
        let group_ok = |i: u16| i == 1 || i == 101;
        Ok(match record {
            Record::Alarm | Record::AlarmDetailed => {
                if !(1..=4).contains(&instance) {
                    return Err(self.instance_error());
                }
                self.alarm_record(record, self.alarms.get(instance as usize - 1))
            }
            Record::AlarmHistory | Record::AlarmHistoryDetailed => {
                let slot = match instance {
                    1..=100 => Some(instance as usize - 1),
                    1001..=1100 | 2001..=2100 | 3001..=3100 | 4001..=4100 => None,
                    _ => return Err(self.instance_error()),
                };
                // Emulator alarms are all "major" (1-100); the other histories are empty.
                self.alarm_record(record, slot.and_then(|s| self.history.get(s)))
            }
            Record::Status => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                self.status().encode()
            }
            Record::ExecutingJob => {
                if !(1..=16).contains(&instance) {
                    return Err(self.instance_error());
                }
                let job = match (&self.run, instance) {
                    (Some(r), 1) => ExecutingJob {
                        name: r.name.clone(),
                        line: r.line(),
                        step: r.step(),
                        speed_override: 10_000,
                    },
                    (None, 1) => ExecutingJob {
                        name: self.selected.clone().unwrap_or_default(),
                        line: 0,
                        step: 0,
                        speed_override: 10_000,
                    },
                    _ => ExecutingJob {
                        name: String::new(),
                        line: 0,
                        step: 0,
                        speed_override: 10_000,
                    },
                };
                job.encode()
            }
            Record::AxisConfig => {
                if !group_ok(instance) {
                    return Err(self.instance_error());
                }
                self.robot
                    .axis_names(instance == 101)
                    .iter()
                    .flat_map(|n| field(n.as_bytes(), 4))
                    .collect()
            }
            Record::Position => {
                if !group_ok(instance) {
                    return Err(self.instance_error());
                }
                let mut d = Vec::with_capacity(52);
                let p = if instance == 1 {
                    crate::command::Position {
                        axes: self.robot.pulses(),
                        ..Default::default()
                    }
                } else {
                    let c = self.robot.cartesian();
                    crate::command::Position::base_mm_deg([c[0], c[1], c[2]], [c[3], c[4], c[5]], 0)
                        .unwrap_or_default()
                };
                Value::P(p)
                    .encode(&mut d)
                    .map_err(|_| refuse(code::DATA_SIZE))?;
                d
            }
            Record::PositionError | Record::Torque => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                // The kinematic model tracks its command exactly and has no dynamics: zeros.
                eight([0; 8])
            }
            Record::EncoderTemperature => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                // A constant nominal temperature; the emulator has no thermal model.
                eight([30, 30, 30, 30, 30, 30, 0, 0])
            }
            Record::RegenerativePower => {
                if instance != 1 {
                    return Err(self.instance_error());
                }
                vec![0; 104]
            }
            Record::ConverterTemperature => {
                if !(1..=8).contains(&instance) {
                    return Err(self.instance_error());
                }
                let mut d = 30i32.to_le_bytes().to_vec();
                d.resize(24, 0);
                d
            }
            Record::ManagementTime => {
                let elapsed = match instance {
                    1 => self.now_s,
                    10 | 11 => self.servo_on_s,
                    110 | 111 => self.playback_s,
                    210 | 211 => self.moving_s,
                    _ => return Err(self.instance_error()),
                };
                ManagementTime {
                    start: clock_text(self.cfg.start_unix_s),
                    elapsed: elapsed_text(elapsed),
                }
                .encode()
            }
            Record::SystemInfo => {
                let (version, model) = match instance {
                    11 => ("CELLCTL-EMU 0.1", "EMULATED-R1"),
                    101 => ("CELLCTL-EMU 0.1", "HANDLING"),
                    _ => return Err(self.instance_error()),
                };
                SystemInfo {
                    version: version.into(),
                    model: model.into(),
                    parameter_version: "1.0".into(),
                }
                .encode()
            }
        })
    }

    fn alarm_record(&self, record: Record, a: Option<&Alarm>) -> Vec<u8> {
        let a = a.cloned().unwrap_or(Alarm {
            code: 0,
            data: 0,
            data_type: 0,
            time: String::new(),
            name: String::new(),
        });
        if matches!(record, Record::AlarmDetailed | Record::AlarmHistoryDetailed) {
            AlarmDetailed {
                alarm: a,
                sub_info: String::new(),
                sub_string: String::new(),
                reverse: String::new(),
            }
            .encode()
        } else {
            a.encode()
        }
    }

    // ----- file port ------------------------------------------------------------------------

    /// Handles one datagram received on the file-control port from `peer` at simulated time
    /// `now_s`; returns the packets to send back (none, or one).
    #[allow(
        clippy::too_many_lines,
        reason = "the file-transfer exchange in the reference's order of checks, kept in one place"
    )]
    pub fn handle_file(&mut self, peer: SocketAddr, b: &[u8]) -> Option<Vec<u8>> {
        self.expire_transfers();
        if b.len() < 12 {
            self.counters.dropped += 1;
            return None;
        }
        let Ok((h, ack, data)) = RequestHeader::decode_any(b, None) else {
            // The robot port's header checks build the error reply.
            return self.validate(b, Division::File).err();
        };
        if h.division != Division::File {
            return self.validate(b, Division::File).err();
        }
        let key = (peer, h.request_id);
        let packet = |svc: u8, block: u32, added: Option<u16>, d: &[u8]| {
            file::controller_packet(svc, h.request_id, block, added, d).ok()
        };
        if ack == 1 {
            return self.file_continue(key, &h, data);
        }
        if h.block != 0 {
            return packet(h.service, LAST_BLOCK, Some(code::BLOCK), &[]);
        }
        let Some(service) = FileService::from_byte(h.service) else {
            return packet(h.service, LAST_BLOCK, Some(code::UNDEFINED), &[]);
        };
        if self.transfers.keys().any(|(p, _)| *p != peer) {
            return packet(h.service, LAST_BLOCK, Some(code::BUSY), &[]);
        }
        // A new request from the same peer replaces its unfinished transfer.
        self.transfers.retain(|(p, _), _| *p != peer);
        if !self.remote {
            return packet(h.service, LAST_BLOCK, Some(code::FILE_REMOTE_OFF), &[]);
        }
        if data.last() == Some(&0) {
            return packet(h.service, LAST_BLOCK, Some(code::DATA_SIZE_ZERO), &[]);
        }
        let name = String::from_utf8_lossy(data).trim().to_ascii_uppercase();
        match service {
            FileService::Delete => {
                if self
                    .cfg
                    .protected_files
                    .iter()
                    .any(|f| f.eq_ignore_ascii_case(&name))
                {
                    return packet(h.service, LAST_BLOCK, Some(code::CANNOT_DELETE), &[]);
                }
                if self
                    .run
                    .as_ref()
                    .is_some_and(|r| format!("{}.JBI", r.name) == name)
                    && self.running()
                {
                    return packet(h.service, LAST_BLOCK, Some(code::RUNNING), &[]);
                }
                if self.files.remove(&name).is_none() {
                    return packet(h.service, LAST_BLOCK, Some(code::FILE_NOT_FOUND), &[]);
                }
                if self.selected.as_deref().map(|s| format!("{s}.JBI")) == Some(name) {
                    self.selected = None;
                    self.run = None;
                }
                packet(h.service, file::DELETE_REPLY_BLOCK, None, &[])
            }
            FileService::List => {
                let ext = name.trim_start_matches('*').to_string();
                let ext = if ext.is_empty() { ".JBI".into() } else { ext };
                let mut listing = Vec::new();
                for n in self.files.keys().filter(|n| n.ends_with(&ext)) {
                    listing.extend_from_slice(n.as_bytes());
                    listing.extend_from_slice(b"\r\n");
                }
                self.start_out(key, service, listing)
            }
            FileService::Save => match self.files.get(&name) {
                None => packet(h.service, LAST_BLOCK, Some(code::FILE_NOT_FOUND), &[]),
                Some(d) if d.is_empty() => {
                    packet(h.service, LAST_BLOCK, Some(code::FILE_NOT_FOUND), &[])
                }
                Some(d) => {
                    let d = d.clone();
                    self.start_out(key, service, d)
                }
            },
            FileService::Load => {
                if name.is_empty() {
                    return packet(h.service, LAST_BLOCK, Some(code::DATA_SIZE_ZERO), &[]);
                }
                if self.running() {
                    return packet(h.service, LAST_BLOCK, Some(code::RUNNING), &[]);
                }
                if self.teach {
                    return packet(h.service, LAST_BLOCK, Some(code::MODE), &[]);
                }
                if self.cfg.strict_overwrite && self.files.contains_key(&name) {
                    return packet(h.service, LAST_BLOCK, Some(code::NO_OVERWRITE), &[]);
                }
                self.transfers.insert(
                    key,
                    Transfer::In {
                        name,
                        data: Vec::new(),
                        last_block: 0,
                        last_seen_s: self.now_s,
                    },
                );
                // §6.2: the load reply carries block 0 with bit 31 clear.
                packet(h.service, 0, None, &[])
            }
        }
    }

    fn start_out(
        &mut self,
        key: (SocketAddr, u8),
        service: FileService,
        data: Vec<u8>,
    ) -> Option<Vec<u8>> {
        let first = Self::out_block(key.1, service, &data, 0, self.cfg.one_block_as_zero);
        self.transfers.insert(
            key,
            Transfer::Out {
                service,
                data,
                next: 0,
                last_seen_s: self.now_s,
            },
        );
        first
    }

    /// The blocks of an outgoing transfer, numbered as configured.
    fn out_blocks(data: &[u8], one_as_zero: bool) -> Vec<(u32, &[u8])> {
        let mut blocks = file::blocks(data, MAX_DATA);
        if one_as_zero && blocks.len() == 1 {
            blocks[0].0 = LAST_BLOCK;
        }
        blocks
    }

    fn out_block(
        id: u8,
        service: FileService,
        data: &[u8],
        index: usize,
        one_as_zero: bool,
    ) -> Option<Vec<u8>> {
        let blocks = Self::out_blocks(data, one_as_zero);
        let (n, d) = blocks.get(index)?;
        file::controller_packet(service as u8, id, *n, None, d).ok()
    }

    fn file_continue(
        &mut self,
        key: (SocketAddr, u8),
        h: &RequestHeader,
        data: &[u8],
    ) -> Option<Vec<u8>> {
        let now = self.now_s;
        let family = self.cfg.family;
        if let Some((_, block)) = self.finished_loads.iter().find(|(k, _)| *k == key) {
            if *block == h.block && h.service == FileService::Load as u8 {
                return file::controller_packet(h.service, key.1, h.block, None, &[]).ok();
            }
        }
        let Some(t) = self.transfers.get_mut(&key) else {
            // A late ACK, or a block of a transfer we discarded: drop (§9 table).
            self.counters.dropped += 1;
            return None;
        };
        match t {
            Transfer::Out {
                service,
                data: d,
                next,
                last_seen_s,
            } => {
                let zero = self.cfg.one_block_as_zero;
                let blocks = Self::out_blocks(d, zero);
                let svc = *service;
                let acked = h.block;
                *last_seen_s = now;
                if blocks.get(*next).map(|b| b.0) == Some(acked) {
                    if acked & LAST_BLOCK != 0 {
                        // The final ACK: nothing answers it.
                        self.transfers.remove(&key);
                        return None;
                    }
                    *next += 1;
                    let i = *next;
                    let d = d.clone();
                    return Self::out_block(key.1, svc, &d, i, zero);
                }
                if *next > 0 && blocks.get(*next - 1).map(|b| b.0) == Some(acked) {
                    // The peer repeated its previous ACK (our block was lost): send it again.
                    let i = *next;
                    let d = d.clone();
                    return Self::out_block(key.1, svc, &d, i, zero);
                }
                // The peer repeated the request's echo ACK of 0: resend the first block.
                if acked == 0 && *next == 0 {
                    let d = d.clone();
                    return Self::out_block(key.1, svc, &d, 0, zero);
                }
                self.counters.dropped += 1;
                None
            }
            Transfer::In {
                name,
                data: buf,
                last_block,
                last_seen_s,
            } => {
                *last_seen_s = now;
                let number = h.block & !LAST_BLOCK;
                let last = h.block & LAST_BLOCK != 0;
                let ack = |added: Option<u16>| {
                    file::controller_packet(FileService::Load as u8, key.1, h.block, added, &[])
                        .ok()
                };
                if number == *last_block & !LAST_BLOCK && number != 0 {
                    // The same block again (our ACK was lost): ACK it again, store it once.
                    return ack(None);
                }
                if number != (*last_block & !LAST_BLOCK) + 1 {
                    self.transfers.remove(&key);
                    return ack(Some(code::BLOCK));
                }
                if buf.len() + data.len() > 1 << 20 {
                    self.transfers.remove(&key);
                    return ack(Some(code::MEMORY_FULL_JOB_REGISTRATION));
                }
                buf.extend_from_slice(data);
                *last_block = h.block;
                if !last {
                    return ack(None);
                }
                let name = name.clone();
                let text = std::mem::take(buf);
                if text.is_empty() {
                    return ack(Some(code::DATA_SIZE_ZERO));
                }
                self.transfers.remove(&key);
                match load_check(&name, &text, family) {
                    Ok(()) => {
                        self.finished_loads.push((key, h.block));
                        if self.finished_loads.len() > 8 {
                            self.finished_loads.remove(0);
                        }
                        self.files.insert(name, text);
                        self.counters.loads += 1;
                        ack(None)
                    }
                    Err((code, _why)) => ack(Some(code)),
                }
            }
        }
    }

    /// Discards transfers whose peer went quiet (§9 rule 15).
    fn expire_transfers(&mut self) {
        let now = self.now_s;
        let limit = self.cfg.transfer_timeout_s;
        self.transfers.retain(|_, t| {
            let seen = match t {
                Transfer::Out { last_seen_s, .. } | Transfer::In { last_seen_s, .. } => {
                    *last_seen_s
                }
            };
            now - seen <= limit
        });
    }

    /// The job a test loaded, by file name.
    pub fn file(&self, name: &str) -> Option<&[u8]> {
        self.files
            .get(&name.to_ascii_uppercase())
            .map(|v| v.as_slice())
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
