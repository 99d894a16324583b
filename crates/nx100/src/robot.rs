//! One interface to a Motoman controller over either of its remote protocols: HSES (UDP, DX100
//! and later; [`Client`]) or the Ethernet Server (TCP, the NX100's; [`EsClient`]). `cellctl
//! robot` and the live cell hold a `Box<dyn Robot>` and do not care which.
//!
//! Cartesian values are the controller's own units: X Y Z in mm, Rx Ry Rz in degrees, base
//! frame. What only one protocol has (HSES file transfer and plural reads, pulse moves) stays on
//! that client; asking the other for it is [`RobotError::Unsupported`].

use std::time::Duration;

use crate::es::client::{EsClient, EsClientError};
use crate::es::{self, Command, VarType};
use crate::hses::client::{job_stem, Client, ClientError};
use crate::hses::command::{Cycle, MoveCartesian, Value, Var};
use crate::hses::reply::Status;
pub use crate::hses::reply::{not_ready_reasons, JobPosition};

pub use crate::url::Protocol;

/// What went wrong talking to a controller, the client's error kept as the source.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The HSES client failed (timeout, refusal with its added-status code, bad reply).
    #[error(transparent)]
    Hses(#[from] ClientError),
    /// The Ethernet Server client failed (timeout, `ERROR:` with its interpreter message …).
    #[error(transparent)]
    Es(#[from] EsClientError),
    /// The protocol has no such operation.
    #[error("{operation}: not available over {protocol}")]
    Unsupported {
        /// The operation asked for.
        operation: &'static str,
        /// The protocol that lacks it.
        protocol: Protocol,
    },
    /// An argument the controller cannot take (checked before anything is sent).
    #[error("{operation}: {reason}")]
    Argument {
        /// The operation.
        operation: &'static str,
        /// What is wrong and what is expected.
        reason: String,
    },
    /// The controller answered with a value that does not parse as the type asked for.
    #[error("{operation}: the controller answered `{answer}`; expected {expected}")]
    BadValue {
        /// The operation.
        operation: &'static str,
        /// What it answered.
        answer: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The robot cannot move now (checked from the status words before a move).
    #[error("not ready to move: {0}")]
    NotReady(String),
}

impl RobotError {
    /// The controller's refusal code as the manuals print it, four characters: the HSES added
    /// status in hex (0x4040 → `4040`) or the Ethernet Server's interpreter message in decimal
    /// (`4040`) — the same digits for the same refusal.
    pub fn code(&self) -> Option<String> {
        match self {
            RobotError::Hses(e) => e.added_status().map(|c| format!("{c:04X}")),
            RobotError::Es(e) => e.code().map(|c| format!("{c:04}")),
            _ => None,
        }
    }

    /// Whether this is the robot link's failure (timeout, refusal, bad reply, not ready) rather
    /// than a bad argument or a missing operation.
    pub fn is_link(&self) -> bool {
        matches!(
            self,
            RobotError::Hses(_)
                | RobotError::Es(_)
                | RobotError::BadValue { .. }
                | RobotError::NotReady(_)
        )
    }
}

/// Result of a [`Robot`] operation.
pub type Result<T> = std::result::Result<T, RobotError>;

/// An active alarm. HSES reports the sub-code, time and name; the Ethernet Server only the code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActiveAlarm {
    /// Alarm code.
    pub code: u32,
    /// Sub-code data, when the protocol carries it.
    pub data: Option<u32>,
    /// The sub-code's data type, when the protocol carries it.
    pub data_type: Option<u32>,
    /// `YYYY/MM/DD HH:MM`, when the protocol carries it.
    pub time: Option<String>,
    /// The alarm's name, when the protocol carries it.
    pub name: Option<String>,
}

/// Round trips of the cheapest status read on one session, timed after a warm-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkBench {
    /// What was timed (`"read position"` over HSES, `"RSTATS"` over the Ethernet Server).
    pub command: &'static str,
    /// Requests timed.
    pub requests: usize,
    /// Median round trip (µs).
    pub p50_us: f64,
    /// 99th percentile (µs).
    pub p99_us: f64,
    /// Longest (µs).
    pub max_us: f64,
    /// Sustained requests per second.
    pub rate_per_s: f64,
    /// Requests sent again after a lost reply (HSES; always 0 over TCP).
    pub retries: u64,
    /// Sessions reopened (Ethernet Server; always 0 over UDP, which has none).
    pub reconnects: u64,
}

/// A Motoman controller, whichever protocol reaches it.
pub trait Robot: Send {
    /// The protocol.
    fn protocol(&self) -> Protocol;
    /// Protocol and address, for messages.
    fn describe(&self) -> String;
    /// The status words (HSES 0x72 / RSTATS: the same bits).
    fn status(&mut self) -> Result<Status>;
    /// Servo power.
    fn servo(&mut self, on: bool) -> Result<()>;
    /// Command hold.
    fn hold(&mut self, on: bool) -> Result<()>;
    /// Alarm reset and error cancel.
    fn reset(&mut self) -> Result<()>;
    /// Cycle mode.
    fn cycle(&mut self, mode: Cycle) -> Result<()>;
    /// The active alarms.
    fn alarms(&mut self) -> Result<Vec<ActiveAlarm>>;
    /// The TCP of robot 1 in the base frame (X Y Z mm, Rx Ry Rz deg) and the tool number.
    fn tcp_mm_deg(&mut self) -> Result<([f64; 6], u8)>;
    /// Axis pulses S L U R B T.
    fn pulses(&mut self) -> Result<[i32; 6]>;
    /// One scalar variable (B, I, D, R, S on both protocols; more over HSES).
    fn read_var(&mut self, var: Var, index: u16) -> Result<Value>;
    /// Writes one scalar variable.
    fn write_var(&mut self, index: u16, value: &Value) -> Result<()>;
    /// One I/O byte (the 8 signals of HSES byte number `byte`).
    fn read_io(&mut self, byte: u16) -> Result<u8>;
    /// Writes one I/O byte (network inputs only on a controller).
    fn write_io(&mut self, byte: u16, value: u8) -> Result<()>;
    /// A move to `pose` (base frame, mm and degrees): linear at `speed` mm/s, or joint
    /// interpolated at `speed` % of maximum when `joint`. Returns once the controller accepted it.
    fn move_to(&mut self, pose: &[f64; 6], speed: f64, joint: bool) -> Result<()>;
    /// A linear move by `delta` (mm and degrees, base frame) at `speed_mm_s`.
    fn move_incremental(&mut self, delta: &[f64; 6], speed_mm_s: f64) -> Result<()>;
    /// A joint move to axis pulses S L U R B T at `speed_pct` % of maximum.
    fn move_pulses(&mut self, pulses: &[i32; 6], speed_pct: f64) -> Result<()>;
    /// Deletes job `name` (`NAME` or `NAME.JBI`) on the controller.
    fn delete_job(&mut self, name: &str) -> Result<()>;
    /// Selects job `name` (`NAME` or `NAME.JBI`) and starts it from its first line.
    fn start_job(&mut self, name: &str) -> Result<()>;
    /// The executing or selected job and where it is.
    fn job(&mut self) -> Result<JobPosition>;
    /// Times `requests` round trips of the cheapest read.
    fn bench(&mut self, requests: usize) -> Result<LinkBench>;

    /// The status, or [`RobotError::NotReady`] naming what forbids a move.
    fn check_ready(&mut self) -> Result<Status> {
        let s = self.status()?;
        let why = not_ready_reasons(&s);
        if why.is_empty() {
            Ok(s)
        } else {
            Err(RobotError::NotReady(why.join(", ")))
        }
    }

    /// Polls "running" every `poll` until it clears; `Ok(false)` if `timeout` passed first.
    fn wait_idle(&mut self, timeout: Duration, poll: Duration) -> Result<bool> {
        crate::latency::wait_idle(timeout, poll, || Ok(self.status()?.running()))
    }
}

fn check_speed(operation: &'static str, speed: f64, joint: bool) -> Result<()> {
    let ok = speed.is_finite() && speed > 0.0 && (!joint || speed <= 100.0);
    if ok {
        Ok(())
    } else {
        Err(RobotError::Argument {
            operation,
            reason: format!(
                "speed {speed}: expected {}",
                if joint {
                    "0 < % <= 100"
                } else {
                    "a finite speed > 0 mm/s"
                }
            ),
        })
    }
}

fn check_pose(operation: &'static str, p: &[f64; 6]) -> Result<()> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(RobotError::Argument {
            operation,
            reason: format!("pose {p:?}: expected finite values"),
        })
    }
}

impl Robot for Client {
    fn protocol(&self) -> Protocol {
        Protocol::Hses
    }
    fn describe(&self) -> String {
        format!("HSES {}", self.robot_addr())
    }
    fn status(&mut self) -> Result<Status> {
        Ok(Client::status(self)?)
    }
    fn servo(&mut self, on: bool) -> Result<()> {
        Ok(Client::servo(self, on)?)
    }
    fn hold(&mut self, on: bool) -> Result<()> {
        Ok(Client::hold(self, on)?)
    }
    fn reset(&mut self) -> Result<()> {
        self.reset_alarm()?;
        Ok(self.cancel_error()?)
    }
    fn cycle(&mut self, mode: Cycle) -> Result<()> {
        Ok(Client::cycle(self, mode)?)
    }
    fn alarms(&mut self) -> Result<Vec<ActiveAlarm>> {
        Ok(Client::alarms(self)?
            .into_iter()
            .map(|a| ActiveAlarm {
                code: a.code,
                data: Some(a.data),
                data_type: Some(a.data_type),
                time: Some(a.time),
                name: Some(a.name),
            })
            .collect())
    }
    fn tcp_mm_deg(&mut self) -> Result<([f64; 6], u8)> {
        let p = self.position(true)?;
        let (xyz, rxyz) = p.mm_deg();
        Ok((
            [xyz[0], xyz[1], xyz[2], rxyz[0], rxyz[1], rxyz[2]],
            p.tool as u8,
        ))
    }
    fn pulses(&mut self) -> Result<[i32; 6]> {
        let p = self.position(false)?;
        Ok(std::array::from_fn(|i| p.axes[i]))
    }
    fn read_var(&mut self, var: Var, index: u16) -> Result<Value> {
        Ok(Client::read_var(self, var, index)?)
    }
    fn write_var(&mut self, index: u16, value: &Value) -> Result<()> {
        Ok(Client::write_var(self, index, value.clone())?)
    }
    fn read_io(&mut self, byte: u16) -> Result<u8> {
        Ok(Client::read_io(self, byte)?)
    }
    fn write_io(&mut self, byte: u16, value: u8) -> Result<()> {
        Ok(Client::write_io(self, byte, value)?)
    }
    fn move_to(&mut self, pose: &[f64; 6], speed: f64, joint: bool) -> Result<()> {
        check_speed("move", speed, joint)?;
        let m = MoveCartesian::base_mm_deg(pose, speed, joint, false).ok_or_else(|| {
            RobotError::Argument {
                operation: "move",
                reason: format!("pose {pose:?} at {speed}: out of the HSES range"),
            }
        })?;
        Ok(self.move_cartesian(m)?)
    }
    fn move_incremental(&mut self, delta: &[f64; 6], speed_mm_s: f64) -> Result<()> {
        check_speed("incremental move", speed_mm_s, false)?;
        let m = MoveCartesian::base_mm_deg(delta, speed_mm_s, false, true).ok_or_else(|| {
            RobotError::Argument {
                operation: "incremental move",
                reason: format!("offset {delta:?} at {speed_mm_s} mm/s: out of the HSES range"),
            }
        })?;
        Ok(self.move_cartesian(m)?)
    }
    fn move_pulses(&mut self, pulses: &[i32; 6], speed_pct: f64) -> Result<()> {
        check_speed("pulse move", speed_pct, true)?;
        let mut axes = [0i32; 8];
        axes[..6].copy_from_slice(pulses);
        Ok(self.move_pulse(crate::hses::command::MovePulse {
            kind: 1,
            robot_group: 1,
            speed: crate::hses::units::Speed::joint_pct(speed_pct),
            axes,
            tool: 0,
        })?)
    }
    fn delete_job(&mut self, name: &str) -> Result<()> {
        Ok(self.delete(&format!("{}.JBI", job_stem(name)))?)
    }
    fn start_job(&mut self, name: &str) -> Result<()> {
        self.select_job(name)?;
        Ok(Client::start_job(self)?)
    }
    fn job(&mut self) -> Result<JobPosition> {
        let j = self.executing_job()?;
        Ok(JobPosition {
            name: j.name,
            line: j.line,
            step: j.step,
            speed_override_pct: Some(j.speed_override as f64 / 100.0),
        })
    }
    fn bench(&mut self, requests: usize) -> Result<LinkBench> {
        let r = self.bench_position_reads(requests)?;
        Ok(LinkBench {
            command: "read position",
            requests: r.requests,
            p50_us: r.p50_us,
            p99_us: r.p99_us,
            max_us: r.max_us,
            rate_per_s: r.rate_per_s,
            retries: r.retries,
            reconnects: 0,
        })
    }
}

/// The Ethernet Server's variable type for an HSES variable kind, where it has one.
fn es_var(var: Var) -> Option<VarType> {
    Some(match var {
        Var::B => VarType::B,
        Var::I => VarType::I,
        Var::D => VarType::D,
        Var::R => VarType::R,
        Var::S => VarType::S,
        _ => return None,
    })
}

fn parse_es_value(var: Var, text: &str) -> Result<Value> {
    let t = text.trim();
    let bad = |expected| RobotError::BadValue {
        operation: "SAVEV",
        answer: text.to_string(),
        expected,
    };
    Ok(match var {
        Var::B => Value::B(t.parse().map_err(|_| bad("a byte 0..=255"))?),
        Var::I => Value::I(t.parse().map_err(|_| bad("a 16-bit integer"))?),
        Var::D => Value::D(t.parse().map_err(|_| bad("a 32-bit integer"))?),
        Var::R => Value::R(t.parse().map_err(|_| bad("a real number"))?),
        // A string as the controller wrote it, trailing blanks and all.
        _ => Value::S(text.as_bytes().to_vec()),
    })
}

fn es_text(value: &Value) -> Option<(Var, String)> {
    Some(match value {
        Value::B(v) => (Var::B, v.to_string()),
        Value::I(v) => (Var::I, v.to_string()),
        Value::D(v) => (Var::D, v.to_string()),
        Value::R(v) => (Var::R, v.to_string()),
        Value::S(s) => (Var::S, String::from_utf8_lossy(s).into_owned()),
        _ => return None,
    })
}

fn es_unsupported(operation: &'static str) -> RobotError {
    RobotError::Unsupported {
        operation,
        protocol: Protocol::EthernetServer,
    }
}

impl Robot for EsClient {
    fn protocol(&self) -> Protocol {
        Protocol::EthernetServer
    }
    fn describe(&self) -> String {
        format!("Ethernet Server {}", self.addr())
    }
    fn status(&mut self) -> Result<Status> {
        Ok(EsClient::status(self)?)
    }
    fn servo(&mut self, on: bool) -> Result<()> {
        Ok(EsClient::servo(self, on)?)
    }
    fn hold(&mut self, on: bool) -> Result<()> {
        Ok(EsClient::hold(self, on)?)
    }
    fn reset(&mut self) -> Result<()> {
        EsClient::reset(self)?;
        self.command(&Command::Cancel)?;
        Ok(())
    }
    fn cycle(&mut self, mode: Cycle) -> Result<()> {
        let m = match mode {
            Cycle::Step => es::CycleMode::Step,
            Cycle::OneCycle => es::CycleMode::OneCycle,
            Cycle::Continuous => es::CycleMode::Continuous,
        };
        Ok(EsClient::cycle(self, m)?)
    }
    fn alarms(&mut self) -> Result<Vec<ActiveAlarm>> {
        Ok(EsClient::alarms(self)?
            .into_iter()
            .map(|code| ActiveAlarm {
                code,
                data: None,
                data_type: None,
                time: None,
                name: None,
            })
            .collect())
    }
    fn tcp_mm_deg(&mut self) -> Result<([f64; 6], u8)> {
        Ok(self.position()?)
    }
    fn pulses(&mut self) -> Result<[i32; 6]> {
        Ok(EsClient::pulses(self)?)
    }
    fn read_var(&mut self, var: Var, index: u16) -> Result<Value> {
        let t = es_var(var).ok_or_else(|| es_unsupported("reading this variable type"))?;
        let text = EsClient::read_var(self, t, index)?;
        parse_es_value(var, &text)
    }
    fn write_var(&mut self, index: u16, value: &Value) -> Result<()> {
        let (var, text) =
            es_text(value).ok_or_else(|| es_unsupported("writing this value type"))?;
        let t = es_var(var).ok_or_else(|| es_unsupported("writing this value type"))?;
        Ok(EsClient::write_var(self, t, index, &text)?)
    }
    fn read_io(&mut self, byte: u16) -> Result<u8> {
        Ok(EsClient::read_io(self, byte)?)
    }
    fn write_io(&mut self, byte: u16, value: u8) -> Result<()> {
        Ok(EsClient::write_io(self, byte, value)?)
    }
    fn move_to(&mut self, pose: &[f64; 6], speed: f64, joint: bool) -> Result<()> {
        check_speed("move", speed, joint)?;
        check_pose("move", pose)?;
        Ok(EsClient::move_to(self, pose, speed, joint, 0)?)
    }
    fn move_incremental(&mut self, delta: &[f64; 6], speed_mm_s: f64) -> Result<()> {
        check_speed("incremental move", speed_mm_s, false)?;
        check_pose("incremental move", delta)?;
        Ok(EsClient::move_incremental(self, delta, speed_mm_s, 0)?)
    }
    fn move_pulses(&mut self, pulses: &[i32; 6], speed_pct: f64) -> Result<()> {
        check_speed("pulse move", speed_pct, true)?;
        Ok(EsClient::move_pulses(self, pulses, speed_pct, 0)?)
    }
    fn delete_job(&mut self, name: &str) -> Result<()> {
        Ok(EsClient::delete_job(self, &job_stem(name))?)
    }
    fn start_job(&mut self, name: &str) -> Result<()> {
        Ok(self.start(&job_stem(name))?)
    }
    fn job(&mut self) -> Result<JobPosition> {
        Ok(self.executing_job()?)
    }
    fn bench(&mut self, requests: usize) -> Result<LinkBench> {
        let r = self.bench_status(requests)?;
        Ok(LinkBench {
            command: "RSTATS",
            requests: r.requests,
            p50_us: r.p50_us,
            p99_us: r.p99_us,
            max_us: r.max_us,
            rate_per_s: r.rate_per_s,
            retries: 0,
            reconnects: r.reconnects,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn es_values_parse_by_type_and_refuse_garbage() {
        assert_eq!(parse_es_value(Var::D, " -42").unwrap(), Value::D(-42));
        assert_eq!(parse_es_value(Var::R, "1.5").unwrap(), Value::R(1.5));
        assert_eq!(parse_es_value(Var::B, "255").unwrap(), Value::B(255));
        assert!(matches!(
            parse_es_value(Var::B, "256"),
            Err(RobotError::BadValue { .. })
        ));
        assert!(matches!(
            parse_es_value(Var::I, "x"),
            Err(RobotError::BadValue { .. })
        ));
        assert_eq!(es_text(&Value::I(-7)).unwrap(), (Var::I, "-7".into()));
        assert!(es_text(&Value::M(3)).is_none());
    }
}
