//! The Ethernet Server protocol on the emulated controller (docs/nx100-ethernet-server.md §9):
//! one state machine behind both protocols — each ES command becomes the HSES request that does
//! the same thing and goes through the same preconditions, so RSTATS and 0x72 agree and a refusal
//! carries the same code (`ERROR: SVON is not successful(2100).` ↔ 0x2100).
//!
//! [`EsSession`] is one TCP connection without the socket or the clock: feed it the bytes
//! received and the time ([`EsSession::handle`]); send each segment [`EsSession::poll_transmit`]
//! gives as its own write, waking at [`EsSession::poll_timeout`]; when [`EsSession::closed`] is
//! true, close the connection. As an NX100 does, the `OK: <CMD>` line to a header goes out at once
//! and the command's answer (its data, `0000` or `ERROR: …`) as a separate segment after the
//! command's processing time ([`processing_time`], or the one configured), so a client that
//! reads one `recv` per protocol step gets exactly one step per `recv`.

use super::*;
use crate::es::{self, Answer, Command, EsError};
use crate::hses::command::MoveCartesian;

/// Where a connection is.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Phase {
    /// Waiting for `CONNECT Robot_access…`.
    Start,
    /// Waiting for a `HOSTCTRL_REQUEST` line.
    Header,
    /// Waiting for the data line of command `name`.
    Data { name: String },
    /// Finished: the server closes.
    Closed,
}

/// What a queued segment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// The banner, an `OK:` to a header or an `NG:`: the protocol's status lines.
    Status,
    /// A command's answer: it has run when this is due.
    Answer,
}

/// The emulator's processing time of each command before its answer, when none is configured:
/// an assumption (no timing of an NX100's Ethernet Server is in this project's sources), chosen
/// so the answer never rides with the `OK:` line: reads 10 ms, settings and I/O 20 ms, motion
/// and job start 30 ms.
pub fn processing_time(command: &str) -> std::time::Duration {
    let ms = match command {
        "RSTATS" | "RPOSC" | "RPOSJ" | "RALARM" | "SAVEV" | "IOREAD" | "RJSEQ" => 10,
        "MOVJ" | "MOVL" | "IMOV" | "PMOVJ" | "PMOVL" | "START" => 30,
        _ => 20,
    };
    std::time::Duration::from_millis(ms)
}

/// One Ethernet Server connection, socket-free and clock-free.
#[derive(Debug)]
pub struct EsSession {
    phase: Phase,
    input: Vec<u8>,
    /// Segments to send, each at its time, in order.
    output: std::collections::VecDeque<(std::time::Instant, Segment, Vec<u8>)>,
    /// Every command's processing time (`None`: [`processing_time`]).
    processing: Option<std::time::Duration>,
    /// The time of the last input handled.
    now: Option<std::time::Instant>,
    /// Commands left before the server closes (`None`: unlimited).
    left: Option<u32>,
    product: &'static str,
    /// Commands run (answered with data, `0000` or `ERROR`) on this connection.
    ran: u64,
}

/// The interpreter message for an HSES added-status code: the same four digits (0x2070 → 2070).
fn interpreter(code: u16) -> u16 {
    format!("{code:04X}").parse().unwrap_or(1012)
}

impl EsSession {
    /// A new connection of a controller whose banner says `product` (`NX`, `DX`, `YR`).
    pub fn new(product: &'static str) -> EsSession {
        EsSession {
            phase: Phase::Start,
            input: Vec::new(),
            output: std::collections::VecDeque::new(),
            processing: None,
            now: None,
            left: Some(1),
            product,
            ran: 0,
        }
    }

    /// Commands run on this connection so far (their final answer produced).
    pub fn commands_run(&self) -> u64 {
        self.ran
    }

    /// Every command's processing time before its answer (0 allowed: the answer follows its
    /// `OK:` line at once, still as its own segment).
    pub fn with_processing_time(mut self, t: std::time::Duration) -> EsSession {
        self.processing = Some(t);
        self
    }

    /// Whether the server has closed this connection: it will take no more input and everything
    /// it had to say has been sent.
    pub fn closed(&self) -> bool {
        self.phase == Phase::Closed && self.output.is_empty()
    }

    /// Whether it takes no more input (it may still have segments to send).
    pub fn finished(&self) -> bool {
        self.phase == Phase::Closed
    }

    /// The next segment due by `now`, to be sent as one write: what it is and its bytes.
    pub fn poll_transmit(&mut self, now: std::time::Instant) -> Option<(Segment, Vec<u8>)> {
        if self.output.front().is_some_and(|(due, _, _)| *due <= now) {
            return self.output.pop_front().map(|(_, k, b)| (k, b));
        }
        None
    }

    /// When the next segment is due.
    pub fn poll_timeout(&self) -> Option<std::time::Instant> {
        self.output.front().map(|(due, _, _)| *due)
    }

    /// Every queued segment at once, due or not, concatenated (socket-free tests that do not
    /// look at the timing).
    pub fn take_output(&mut self) -> Vec<u8> {
        self.output.drain(..).flat_map(|(_, _, b)| b).collect()
    }

    /// Queues `bytes` `after` the last input's time, and never before a segment already queued.
    fn queue(&mut self, kind: Segment, bytes: Vec<u8>, after: std::time::Duration) {
        let now = self.now.unwrap_or_else(std::time::Instant::now);
        let due = self
            .output
            .back()
            .map_or(now, |(last, _, _)| (*last).max(now))
            + after;
        self.output.push_back((due, kind, bytes));
    }

    fn say(&mut self, a: &Answer) {
        self.queue(
            Segment::Status,
            a.encode().into_bytes(),
            std::time::Duration::ZERO,
        );
    }

    fn refuse_and_close(&mut self, message: &str) {
        self.say(&Answer::Ng(message.to_string()));
        self.phase = Phase::Closed;
    }

    /// Bytes received at `now` (`at_end`: the peer closed its side). Complete lines are processed
    /// against `ctl`; the answers are queued for [`EsSession::poll_transmit`].
    pub fn handle(
        &mut self,
        bytes: &[u8],
        at_end: bool,
        now: std::time::Instant,
        ctl: &mut Controller,
    ) {
        self.now = Some(now);
        self.input.extend_from_slice(bytes);
        while self.phase != Phase::Closed {
            // A data line ends at its CR (a following LF is swallowed as a blank line, §4).
            let data = matches!(self.phase, Phase::Data { .. });
            let line = match es::take_line(&self.input, at_end || data) {
                Ok(Some((line, used))) => {
                    let l = line.to_string();
                    self.input.drain(..used);
                    l
                }
                Ok(None) => break,
                Err(e) => {
                    self.refuse_and_close(&e.to_string());
                    break;
                }
            };
            self.line(&line, ctl);
        }
    }

    fn line(&mut self, line: &str, ctl: &mut Controller) {
        match std::mem::replace(&mut self.phase, Phase::Closed) {
            Phase::Start => match es::parse_start(line) {
                Ok(s) => {
                    self.left = match s.keep_alive {
                        None => Some(1),
                        Some(-1) => None,
                        Some(n) => Some(n.max(1) as u32),
                    };
                    let b = es::banner(self.product, "Ver1.00", s.keep_alive);
                    self.queue(Segment::Status, b.into_bytes(), std::time::Duration::ZERO);
                    self.phase = Phase::Header;
                }
                Err(_) => self.refuse_and_close("HTTP Error Response"),
            },
            Phase::Header => {
                // Blank lines between commands (a stray LF after a data CR) are not commands.
                if line.trim().is_empty() {
                    self.phase = Phase::Header;
                    return;
                }
                match es::parse_header(line) {
                    Ok(h) if known(&h.name) => {
                        self.say(&Answer::Ok(h.name.clone()));
                        if h.size == 0 {
                            self.run(&h.name, "", ctl);
                        } else {
                            self.phase = Phase::Data { name: h.name };
                        }
                    }
                    Ok(h) => self.refuse_and_close(&format!("unknown command {}", h.name)),
                    Err(e) => self.refuse_and_close(&e.to_string()),
                }
            }
            Phase::Data { name } => self.run(&name, line, ctl),
            Phase::Closed => {}
        }
    }

    fn run(&mut self, name: &str, data: &str, ctl: &mut Controller) {
        self.ran += 1;
        let answer = match Command::parse(name, data) {
            Ok(c) => ctl.es_command(&c),
            Err(e) => Answer::not_successful(name, e.interpreter_code().unwrap_or(1010)),
        };
        let after = self.processing.unwrap_or_else(|| processing_time(name));
        self.queue(Segment::Answer, answer.encode().into_bytes(), after);
        self.phase = Phase::Header;
        if let Some(n) = &mut self.left {
            *n = n.saturating_sub(1);
            if *n == 0 {
                self.phase = Phase::Closed;
            }
        }
    }
}

fn known(name: &str) -> bool {
    !matches!(
        Command::parse(name, ""),
        Err(EsError::UnknownCommand { .. })
    )
}

impl Controller {
    /// Executes one Ethernet Server command on the controller state, as the HSES request that
    /// does the same thing, and gives the answer a controller sends.
    pub fn es_command(&mut self, c: &Command) -> Answer {
        match self.es_execute(c) {
            Ok(a) => a,
            Err(r) => Answer::not_successful(c.name(), r.added.map_or(1012, interpreter)),
        }
    }

    fn es_execute(&mut self, c: &Command) -> Result<Answer, Refusal> {
        let done = |r: Result<Vec<u8>, Refusal>| r.map(|_| Answer::Done);
        Ok(match c {
            Command::Loadv { var, index, value } => {
                return done(self.es_write_var(*var, *index, value));
            }
            Command::Iowrite { start, bytes, .. } => {
                let first = (*start / 10) as u16;
                let values: Vec<Value> = bytes.iter().map(|b| Value::Io(*b)).collect();
                // A write of one byte is the single form (its even-count rule is for plurals).
                return done(match values.as_slice() {
                    [one] => self.execute(Request::WriteVar {
                        index: first,
                        value: one.clone(),
                    }),
                    _ => self.execute(Request::WriteVars { first, values }),
                });
            }
            Command::Hold(on) => return done(self.execute(Request::Hold(*on))),
            Command::Reset => return done(self.execute(Request::ResetAlarm)),
            Command::Cancel => return done(self.execute(Request::CancelError)),
            Command::Svon(on) => return done(self.execute(Request::Servo(*on))),
            Command::Hlock(on) => return done(self.execute(Request::HLock(*on))),
            Command::Cycle(m) => {
                let c = match m {
                    es::CycleMode::Step => Cycle::Step,
                    es::CycleMode::OneCycle => Cycle::OneCycle,
                    es::CycleMode::Continuous => Cycle::Continuous,
                };
                return done(self.execute(Request::SelectCycle(c)));
            }
            Command::Mdsp(m) => {
                return done(self.execute(Request::DisplayMessage(m.as_bytes().to_vec())));
            }
            Command::Mode { play } => {
                if !self.remote {
                    return Err(refuse(code::NOT_REMOTE));
                }
                if self.running() {
                    return Err(refuse(code::RUNNING));
                }
                self.teach = !play;
                Answer::Done
            }
            Command::Start(job) => {
                if let Some(j) = job {
                    self.execute(Request::SelectJob {
                        instance: 1,
                        name: j.as_bytes().to_vec(),
                        line: 0,
                    })?;
                }
                return done(self.execute(Request::StartJob));
            }
            Command::Setmj(j) | Command::Jseq { job: j, .. } => {
                return done(self.execute(Request::SelectJob {
                    instance: 1,
                    name: j.as_bytes().to_vec(),
                    line: 0,
                }));
            }
            Command::Delete(j) => {
                if self.running() {
                    return Err(refuse(code::RUNNING));
                }
                let key = format!("{}.JBI", j.to_ascii_uppercase());
                if j == "*" {
                    self.files.retain(|k, _| !k.ends_with(".JBI"));
                } else if self.files.remove(&key).is_none() {
                    return Err(refuse(code::NO_SUCH_JOB));
                }
                Answer::Done
            }
            Command::Movj { .. }
            | Command::Movl { .. }
            | Command::Imov { .. }
            | Command::Pmovj { .. } => return self.es_motion(c),
            Command::Ralarm
            | Command::Rposj
            | Command::Rposc { .. }
            | Command::Rstats
            | Command::Rjseq
            | Command::Rgroup
            | Command::Rjdir(_)
            | Command::Savev { .. }
            | Command::Ioread { .. }
            | Command::Jwait(_) => return self.es_read(c),
        })
    }

    /// The motion commands (§6.5): the HSES moves with the same checks.
    fn es_motion(&mut self, c: &Command) -> Result<Answer, Refusal> {
        let done = |r: Result<Vec<u8>, Refusal>| r.map(|_| Answer::Done);
        match c {
            Command::Movj { speed_pct, target } => {
                done(self.es_move(1, Speed::joint_pct(*speed_pct), target))
            }
            Command::Movl {
                orientation,
                speed,
                target,
            }
            | Command::Imov {
                orientation,
                speed,
                target,
            } => {
                let s = if *orientation {
                    Speed::rotation_deg_s(*speed)
                } else {
                    Speed::linear_mm_s(*speed)
                };
                let kind = if matches!(c, Command::Imov { .. }) {
                    3
                } else {
                    2
                };
                done(self.es_move(kind, s, target))
            }
            Command::Pmovj {
                speed_pct,
                pulses,
                tool,
                ..
            } => {
                let mut axes = [0i32; 8];
                axes[..6].copy_from_slice(pulses);
                done(
                    self.execute(Request::MovePulse(crate::hses::command::MovePulse {
                        kind: 1,
                        robot_group: 1,
                        speed: Speed::joint_pct(*speed_pct),
                        axes,
                        tool: u32::from(*tool),
                    })),
                )
            }
            _ => Err(refuse(code::UNDEFINED)),
        }
    }

    /// The reading commands (§6.1).
    fn es_read(&mut self, c: &Command) -> Result<Answer, Refusal> {
        let numbers = |v: &[String]| Answer::Data(v.join(","));
        Ok(match c {
            Command::Rstats => {
                let s = self.status();
                Answer::Data(format!("{},{}", s.data1, s.data2))
            }
            Command::Rposj => {
                let p = self.robot.pulses();
                let mut v: Vec<String> = p[..6].iter().map(|x| x.to_string()).collect();
                v.extend(std::iter::repeat_n("0".to_string(), 6));
                numbers(&v)
            }
            Command::Rposc { coord, ext } => {
                if *coord != 0 && *coord != 1 {
                    // Only the base (= robot, no base axis) frame is modelled.
                    return Err(refuse(code::FRAME));
                }
                let t = self.active_tool;
                let p = tools::tcp_of(&self.cfg.tools, t, &self.robot.cartesian());
                let mut v: Vec<String> = p[..3].iter().map(|x| format!("{x:.3}")).collect();
                v.extend(p[3..].iter().map(|x| format!("{x:.4}")));
                v.push("0".into());
                v.push(t.to_string());
                if *ext {
                    v.extend(std::iter::repeat_n("0".to_string(), 6));
                }
                numbers(&v)
            }
            Command::Ralarm => {
                let mut v = vec!["0".to_string(), "0".to_string()];
                for i in 0..4 {
                    let a = self.alarms.get(i);
                    v.push(a.map_or(0, |a| a.code).to_string());
                    v.push(a.map_or(0, |a| a.data).to_string());
                }
                numbers(&v)
            }
            Command::Rjseq => {
                let name = self.selected.clone().unwrap_or_default();
                Answer::Data(format!("{name},0,0"))
            }
            Command::Rgroup => Answer::Data("1,0,0".into()),
            Command::Rjdir(_) => {
                let names: Vec<String> = self
                    .files
                    .keys()
                    .filter_map(|k| k.strip_suffix(".JBI").map(str::to_string))
                    .collect();
                Answer::Data(names.join(","))
            }
            Command::Savev { var, index } => self.es_read_var(*var, *index)?,
            Command::Ioread { start, count } => {
                let first = (*start / 10) as u16;
                let bytes = if count % 8 == 0 { count / 8 } else { *count };
                let mut v = Vec::new();
                for k in 0..bytes as u16 {
                    let x = match self.get_var(Var::Io, first + k) {
                        Value::Io(x) => x,
                        _ => 0,
                    };
                    v.push(x.to_string());
                }
                numbers(&v)
            }
            Command::Jwait(_) => {
                // The emulator answers at once with the job's state (a real controller waits).
                Answer::Data(if self.running() { "-1" } else { "0" }.into())
            }
            // Not a reading command: es_execute handles the rest.
            _ => return Err(refuse(code::UNDEFINED)),
        })
    }

    fn es_move(&mut self, kind: u16, speed: Speed, t: &es::MoveTarget) -> Result<Vec<u8>, Refusal> {
        // ES coordinates 0 (base) and 1 (robot) are the same frame without a base axis.
        let frame = match t.coord {
            0 | 1 => 16,
            _ => 18,
        };
        let um =
            |v: f64| crate::hses::units::Micrometres::from_mm(v).ok_or_else(|| refuse(code::RANGE));
        let deg = |v: f64| {
            crate::hses::units::TenThousandthDeg::from_deg(v).ok_or_else(|| refuse(code::RANGE))
        };
        self.execute(Request::MoveCartesian(MoveCartesian {
            kind,
            robot_group: 1,
            speed,
            frame,
            xyz: [um(t.xyz_mm[0])?, um(t.xyz_mm[1])?, um(t.xyz_mm[2])?],
            rxyz: [
                deg(t.rxyz_deg[0])?,
                deg(t.rxyz_deg[1])?,
                deg(t.rxyz_deg[2])?,
            ],
            figure: u32::from(t.figure),
            extended_figure: 0,
            tool: u32::from(t.tool),
            user_frame: 0,
        }))
    }

    fn es_read_var(&mut self, var: es::VarType, index: u16) -> Result<Answer, Refusal> {
        let v = es_var(var)?;
        self.check_var_index(v, index, false)?;
        Ok(Answer::Data(match self.get_var(v, index) {
            Value::B(x) => x.to_string(),
            Value::I(x) => x.to_string(),
            Value::D(x) => x.to_string(),
            Value::R(x) => format!("{x}"),
            Value::S(s) | Value::S32(s) => String::from_utf8_lossy(&s).into_owned(),
            Value::P(p) if p.data_type == 0 => {
                let mut f = vec!["0".to_string()];
                f.extend(p.axes[..6].iter().map(|a| a.to_string()));
                f.push(p.tool.to_string());
                f.join(",")
            }
            Value::P(p) => {
                let mut f = vec!["1".to_string(), "0".to_string()];
                f.extend(
                    p.axes[..3]
                        .iter()
                        .map(|a| format!("{:.3}", f64::from(*a) / 1000.0)),
                );
                f.extend(
                    p.axes[3..6]
                        .iter()
                        .map(|a| format!("{:.4}", f64::from(*a) / 10_000.0)),
                );
                f.push(p.figure.to_string());
                f.push(p.tool.to_string());
                f.join(",")
            }
            _ => return Err(refuse(code::PROHIBITED)),
        }))
    }

    fn es_write_var(
        &mut self,
        var: es::VarType,
        index: u16,
        value: &[String],
    ) -> Result<Vec<u8>, Refusal> {
        let v = es_var(var)?;
        let one = || value.first().map(String::as_str).unwrap_or("");
        let range = || refuse(code::RANGE);
        let val = match v {
            Var::B => Value::B(one().parse().map_err(|_| range())?),
            Var::I => Value::I(one().parse().map_err(|_| range())?),
            Var::D => Value::D(one().parse().map_err(|_| range())?),
            Var::R => Value::R(
                one()
                    .parse::<f32>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(range)?,
            ),
            Var::S if one().len() <= 16 => Value::S(one().as_bytes().to_vec()),
            _ => return Err(refuse(code::PROHIBITED)),
        };
        self.execute(Request::WriteVar { index, value: val })
    }
}

fn es_var(v: es::VarType) -> Result<Var, Refusal> {
    Ok(match v {
        es::VarType::B => Var::B,
        es::VarType::I => Var::I,
        es::VarType::D => Var::D,
        es::VarType::R => Var::R,
        es::VarType::S => Var::S,
        es::VarType::P => Var::P,
        es::VarType::Bp => Var::Bp,
        es::VarType::Ex => Var::Ex,
    })
}
