//! A blocking HSES client over UDP (§10 of the reference): per-request timeouts, retries for
//! idempotent reads only, request IDs per request, replies matched by ID and sender, sizes
//! validated, errors with the status and added-status meanings.
//!
//! The client is the I/O shell (one UDP socket, the clock) around the socket-free machines:
//! [`crate::hses::exchange::Exchange`] for each robot-control request and
//! [`crate::hses::transfer::Transfer`] for each file operation (in `files`).
//!
//! (Longer than 600 lines: the shell around the exchange, and one typed method per robot-control
//! operation on top of it.)

use std::io;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

use crate::hses::command::{
    Cycle, MoveCartesian, MovePulse, Position, Record, Request, Value, Var,
};
use crate::hses::error::CodecError;
use crate::hses::exchange::{Event, Exchange, Policy};
use crate::hses::file::{self, FileService};
use crate::hses::header::{HEADER_LEN, MAX_DATA};
use crate::hses::reply::{
    self, check, Alarm, AlarmDetailed, ExecutingJob, ManagementTime, Refused, Status, SystemInfo,
};

mod files;

/// The default robot-control port.
pub const ROBOT_PORT: u16 = crate::url::HSES_PORT;
/// The default file-control port.
pub const FILE_PORT: u16 = 10041;

pub use crate::hses::codes::BUSY_CODES;

/// Client errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClientError {
    /// A socket operation failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The OS error.
        #[source]
        source: io::Error,
    },
    /// No valid reply in time.
    #[error("{what}: no reply from {peer} after {attempts} attempt(s) of {timeout_ms} ms")]
    Timeout {
        /// The request.
        what: String,
        /// The controller address.
        peer: SocketAddr,
        /// Attempts made.
        attempts: u32,
        /// Timeout per attempt.
        timeout_ms: u64,
    },
    /// The controller answered with a non-zero status.
    #[error("{what}: {refused}")]
    Refused {
        /// The request.
        what: String,
        /// Status and added status with their meanings (in the message, so not a `source`).
        refused: Refused,
    },
    /// The request could not be encoded.
    #[error(transparent)]
    Codec(#[from] CodecError),
    /// A reply had the wrong size or content.
    #[error("{what}: bad reply: {detail}")]
    BadReply {
        /// The request.
        what: String,
        /// What was wrong.
        detail: String,
    },
    /// The controller is not in a state to accept motion (§10 rule 9).
    #[error("controller not ready to move: {0}")]
    NotReady(String),
}

impl ClientError {
    /// The added-status code, if the controller refused the request.
    pub fn added_status(&self) -> Option<u16> {
        match self {
            ClientError::Refused { refused, .. } => Some(refused.added),
            _ => None,
        }
    }
}

/// Timeouts and retries.
#[derive(Debug, Clone, Copy)]
pub struct ClientConfig {
    /// Reply timeout on the robot port.
    pub timeout: Duration,
    /// Timeout per block on the file port.
    pub file_timeout: Duration,
    /// Extra attempts for idempotent reads (each with a new request ID).
    pub retries: u32,
    /// Attempts after a busy answer (any command: busy means "not executed").
    pub busy_retries: u32,
    /// Back-off after a busy answer (multiplied by the attempt number).
    pub busy_backoff: Duration,
    /// File chunk size (≤ 479).
    pub chunk: usize,
    /// Wait for replies by polling a non-blocking socket instead of sleeping in `recv`: the
    /// reply is seen as soon as it arrives instead of after the kernel wakes the thread (tens of
    /// µs on a busy host), at the price of a core spinning while a request is outstanding.
    pub busy_poll: bool,
}

impl Default for ClientConfig {
    fn default() -> Self {
        ClientConfig {
            timeout: Duration::from_millis(500),
            file_timeout: Duration::from_secs(3),
            retries: 2,
            busy_retries: 5,
            busy_backoff: Duration::from_millis(10),
            chunk: MAX_DATA,
            busy_poll: false,
        }
    }
}

pub use crate::hses::exchange::ClientStats;

/// What [`Client::bench_position_reads`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoundTrips {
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
    /// Retries during the timed requests.
    pub retries: u64,
}

/// A blocking HSES client.
pub struct Client {
    sock: UdpSocket,
    robot: SocketAddr,
    file: SocketAddr,
    cfg: ClientConfig,
    next_id: u8,
    /// Reused request buffer and reply datagram: the request path allocates nothing once warm.
    tx: Vec<u8>,
    rx: Box<[u8; 2048]>,
    /// Counters.
    pub stats: ClientStats,
}

fn io_err(what: impl Into<String>) -> impl FnOnce(io::Error) -> ClientError {
    move |source| ClientError::Io {
        what: what.into(),
        source,
    }
}

impl Client {
    /// Connects (UDP: binds an ephemeral port) to `host` with the default ports.
    pub fn connect(host: &str) -> Result<Client, ClientError> {
        Self::connect_ports(host, ROBOT_PORT, FILE_PORT, ClientConfig::default())
    }

    /// Connects to `host` (name or address) on the given robot and file ports.
    pub fn connect_ports(
        host: &str,
        robot_port: u16,
        file_port: u16,
        cfg: ClientConfig,
    ) -> Result<Client, ClientError> {
        let resolve = |port: u16| -> Result<SocketAddr, ClientError> {
            (host, port)
                .to_socket_addrs()
                .map_err(io_err(format!("resolving {host}")))?
                .next()
                .ok_or_else(|| ClientError::Io {
                    what: format!("resolving {host}"),
                    source: io::Error::new(io::ErrorKind::NotFound, "no address"),
                })
        };
        Self::with_addrs(resolve(robot_port)?, resolve(file_port)?, cfg)
    }

    /// A client for explicit socket addresses.
    pub fn with_addrs(
        robot: SocketAddr,
        file: SocketAddr,
        cfg: ClientConfig,
    ) -> Result<Client, ClientError> {
        let local: SocketAddr = if robot.is_ipv4() {
            "0.0.0.0:0".parse().expect("literal")
        } else {
            "[::]:0".parse().expect("literal")
        };
        let sock = UdpSocket::bind(local).map_err(io_err("binding the client socket"))?;
        if cfg.busy_poll {
            sock.set_nonblocking(true)
                .map_err(io_err("making the client socket non-blocking"))?;
        }
        Ok(Client {
            sock,
            robot,
            file,
            cfg,
            next_id: 1,
            tx: Vec::with_capacity(HEADER_LEN + MAX_DATA),
            rx: Box::new([0u8; 2048]),
            stats: ClientStats::default(),
        })
    }

    /// The robot-control address.
    pub fn robot_addr(&self) -> SocketAddr {
        self.robot
    }

    fn id(&mut self) -> u8 {
        let id = self.next_id;
        self.next_id = self.next_id.wrapping_add(1);
        id
    }

    /// Adds a state machine's counters to the client's.
    fn add_stats(&mut self, s: &ClientStats) {
        self.stats.sent += s.sent;
        self.stats.retries += s.retries;
        self.stats.busy += s.busy;
        self.stats.stale += s.stale;
        self.stats.foreign += s.foreign;
        self.stats.malformed += s.malformed;
    }

    /// Sends `req` and returns the reply's data part (status checked). Idempotent reads are retried
    /// after a timeout with a new ID; busy answers are waited out for any command.
    pub fn request(&mut self, req: &Request) -> Result<Vec<u8>, ClientError> {
        Ok(self.request_data(req)?.to_vec())
    }

    /// As [`Client::request`], returning the data part in the client's reply buffer: no allocation
    /// on success for reads, scalar writes and moves (the error paths allocate their messages).
    pub fn request_data(&mut self, req: &Request) -> Result<&[u8], ClientError> {
        let policy = Policy {
            timeout: self.cfg.timeout,
            retries: self.cfg.retries,
            busy_retries: self.cfg.busy_retries,
            busy_backoff: self.cfg.busy_backoff,
        };
        let mut ex = Exchange::new(policy, req.is_idempotent_read(), self.next_id);
        let robot = self.robot;
        // The I/O shell around the socket-free exchange: send what it asks for, feed it what
        // arrives and the passing of time, until it reports an outcome.
        let outcome = loop {
            let now = Instant::now();
            if let Some(id) = ex.poll_transmit(now) {
                let mut tx = std::mem::take(&mut self.tx);
                let sent = req
                    .encode_into(id, &mut tx)
                    .map_err(ClientError::from)
                    .and_then(|()| {
                        self.sock.send_to(&tx, robot).map(|_| ()).map_err(|e| {
                            io_err(format!("{}: sending to {robot}", describe(req)))(e)
                        })
                    });
                self.tx = tx;
                if let Err(e) = sent {
                    break Err(e);
                }
            }
            if let Some(e) = ex.poll_event() {
                break Ok(e);
            }
            let Some(deadline) = ex.poll_timeout() else {
                continue;
            };
            match self.receive_until(deadline) {
                Ok(Some((n, peer))) => ex.handle(&self.rx[..n], peer == robot, Instant::now()),
                Ok(None) => ex.handle_timeout(Instant::now()),
                Err(e) => break Err(io_err(format!("{}: receiving", describe(req)))(e)),
            }
        };
        self.next_id = ex.next_id();
        self.add_stats(&ex.stats);
        match outcome? {
            Event::Reply { header, data_len } => {
                check(&header).map_err(|refused| ClientError::Refused {
                    what: describe(req),
                    refused,
                })?;
                Ok(&self.rx[HEADER_LEN..HEADER_LEN + data_len])
            }
            // A busy reply has a non-zero status, so `check` refuses it with its code.
            Event::Busy { header } => match check(&header) {
                Err(refused) => Err(ClientError::Refused {
                    what: describe(req),
                    refused,
                }),
                Ok(()) => Err(ClientError::BadReply {
                    what: describe(req),
                    detail: "a busy reply with status 0".into(),
                }),
            },
            Event::TimedOut { attempts } => Err(ClientError::Timeout {
                what: describe(req),
                peer: robot,
                attempts,
                timeout_ms: self.cfg.timeout.as_millis() as u64,
            }),
        }
    }

    /// Receives one datagram into the reply buffer, waiting until `deadline` at most; `None`
    /// when the deadline passed first.
    fn receive_until(&mut self, deadline: Instant) -> io::Result<Option<(usize, SocketAddr)>> {
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            if !self.cfg.busy_poll {
                self.sock
                    .set_read_timeout(Some(left.max(Duration::from_micros(100))))?;
            }
            match self.sock.recv_from(&mut self.rx[..]) {
                Ok(x) => return Ok(Some(x)),
                // Busy-polling: nothing yet, look again (the deadline is checked above).
                Err(e) if self.cfg.busy_poll && e.kind() == io::ErrorKind::WouldBlock => {
                    std::hint::spin_loop();
                    continue;
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                    ) =>
                {
                    return Ok(None)
                }
                // ICMP "port unreachable" from an earlier send: keep waiting until the deadline.
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// The data part of the reply to `req`, which must be `size` bytes.
    fn sized_data(&mut self, req: &Request, size: usize) -> Result<&[u8], ClientError> {
        let n = self.request_data(req)?.len();
        if n != size {
            return Err(ClientError::BadReply {
                what: describe(req),
                detail: format!("{n} data bytes; expected {size}"),
            });
        }
        Ok(&self.rx[HEADER_LEN..HEADER_LEN + n])
    }

    fn sized(&mut self, req: &Request, size: usize) -> Result<Vec<u8>, ClientError> {
        Ok(self.sized_data(req, size)?.to_vec())
    }

    fn empty(&mut self, req: &Request) -> Result<(), ClientError> {
        self.sized_data(req, 0).map(|_| ())
    }

    /// Reads a record (element 0 = whole), size-checked.
    pub fn read(
        &mut self,
        record: Record,
        instance: u16,
        element: u8,
    ) -> Result<Vec<u8>, ClientError> {
        let size = record
            .reply_size(element)
            .ok_or_else(|| ClientError::BadReply {
                what: format!("{record:?}"),
                detail: format!("no element {element}"),
            })?;
        self.sized(
            &Request::Read {
                record,
                instance,
                element,
            },
            size,
        )
    }

    /// The status words.
    pub fn status(&mut self) -> Result<Status, ClientError> {
        let d = self.sized_data(&Request::STATUS, 8)?;
        Ok(Status::decode(d).expect("size checked"))
    }

    /// Robot 1's position: base-frame cartesian (instance 101) or pulses (instance 1).
    pub fn position(&mut self, cartesian: bool) -> Result<Position, ClientError> {
        let req = Request::Read {
            record: Record::Position,
            instance: if cartesian { 101 } else { 1 },
            element: 0,
        };
        let d = self.sized_data(&req, Position::SIZE)?;
        Ok(reply::position(d)?)
    }

    /// Reads one variable, register or I/O byte.
    pub fn read_var(&mut self, var: Var, index: u16) -> Result<Value, ClientError> {
        let req = Request::ReadVar {
            var,
            index,
            element: 0,
        };
        let d = self.sized(&req, var.size())?;
        Ok(reply::variable(var, &d)?)
    }

    /// Writes one variable, register or I/O byte (natural size, §10 rule 7).
    pub fn write_var(&mut self, index: u16, value: Value) -> Result<(), ClientError> {
        self.empty(&Request::WriteVar { index, value })
    }

    /// Reads `count` consecutive values.
    pub fn read_vars(
        &mut self,
        var: Var,
        first: u16,
        count: u32,
    ) -> Result<Vec<Value>, ClientError> {
        let req = Request::ReadVars { var, first, count };
        let d = self.request(&req)?;
        Ok(reply::plural(var, count, &d)?)
    }

    /// Writes consecutive values (the reply may be empty or carry the count, §4.8).
    pub fn write_vars(&mut self, first: u16, values: Vec<Value>) -> Result<(), ClientError> {
        let n = values.len() as u32;
        let req = Request::WriteVars { first, values };
        let d = self.request(&req)?;
        if !(d.is_empty() || d == n.to_le_bytes()) {
            return Err(ClientError::BadReply {
                what: describe(&req),
                detail: format!("{} data bytes; expected none or the 4-byte count", d.len()),
            });
        }
        Ok(())
    }

    /// The current alarms (slots 1-4 that hold one).
    pub fn alarms(&mut self) -> Result<Vec<Alarm>, ClientError> {
        let mut out = Vec::new();
        for i in 1..=4 {
            let d = self.read(Record::Alarm, i, 0)?;
            let a = Alarm::decode(&d).expect("size checked");
            if a.code != 0 {
                out.push(a);
            }
        }
        Ok(out)
    }

    /// One alarm-history slot (1-100 major, 1001-… minor, …), `None` if empty.
    pub fn alarm_history(&mut self, instance: u16) -> Result<Option<Alarm>, ClientError> {
        let d = self.read(Record::AlarmHistory, instance, 0)?;
        let a = Alarm::decode(&d).expect("size checked");
        Ok((a.code != 0).then_some(a))
    }

    /// A current alarm with its sub-code strings.
    pub fn alarm_detailed(&mut self, instance: u16) -> Result<AlarmDetailed, ClientError> {
        let d = self.read(Record::AlarmDetailed, instance, 0)?;
        Ok(AlarmDetailed::decode(&d)?)
    }

    /// Alarm reset.
    pub fn reset_alarm(&mut self) -> Result<(), ClientError> {
        self.empty(&Request::ResetAlarm)
    }
    /// Error cancel.
    pub fn cancel_error(&mut self) -> Result<(), ClientError> {
        self.empty(&Request::CancelError)
    }
    /// HOLD on/off.
    pub fn hold(&mut self, on: bool) -> Result<(), ClientError> {
        self.empty(&Request::Hold(on))
    }
    /// Servo power on/off.
    pub fn servo(&mut self, on: bool) -> Result<(), ClientError> {
        self.empty(&Request::Servo(on))
    }
    /// HLOCK on/off.
    pub fn hlock(&mut self, on: bool) -> Result<(), ClientError> {
        self.empty(&Request::HLock(on))
    }
    /// Cycle mode.
    pub fn cycle(&mut self, c: Cycle) -> Result<(), ClientError> {
        self.empty(&Request::SelectCycle(c))
    }
    /// Pendant message.
    pub fn message(&mut self, text: &str) -> Result<(), ClientError> {
        self.empty(&Request::DisplayMessage(text.as_bytes().to_vec()))
    }
    /// Selects a job (name with or without `.JBI`) at line 0 as the executing job.
    pub fn select_job(&mut self, name: &str) -> Result<(), ClientError> {
        let stem = job_stem(name);
        self.empty(&Request::SelectJob {
            instance: 1,
            name: stem.as_bytes().to_vec(),
            line: 0,
        })
    }
    /// Starts the selected job.
    pub fn start_job(&mut self) -> Result<(), ClientError> {
        self.empty(&Request::StartJob)
    }
    /// The executing job of the master task.
    pub fn executing_job(&mut self) -> Result<ExecutingJob, ClientError> {
        let d = self.read(Record::ExecutingJob, 1, 0)?;
        Ok(ExecutingJob::decode(&d)?)
    }
    /// System information (instance 11 = robot 1).
    pub fn system_info(&mut self, instance: u16) -> Result<SystemInfo, ClientError> {
        let d = self.read(Record::SystemInfo, instance, 0)?;
        Ok(SystemInfo::decode(&d)?)
    }
    /// Management time (instance 1 = control power on).
    pub fn management_time(&mut self, instance: u16) -> Result<ManagementTime, ClientError> {
        let d = self.read(Record::ManagementTime, instance, 0)?;
        Ok(ManagementTime::decode(&d)?)
    }
    /// Axis names of a group (1 = R1 pulse, 101 = R1 cartesian).
    pub fn axis_names(&mut self, instance: u16) -> Result<[Option<String>; 8], ClientError> {
        let d = self.read(Record::AxisConfig, instance, 0)?;
        Ok(reply::axis_names(&d)?)
    }
    /// Reads one I/O byte.
    pub fn read_io(&mut self, byte: u16) -> Result<u8, ClientError> {
        match self.read_var(Var::Io, byte)? {
            Value::Io(v) => Ok(v),
            _ => unreachable!("read_var returns the asked kind"),
        }
    }
    /// Writes one I/O byte (network inputs 2701-2956 on a real controller).
    pub fn write_io(&mut self, byte: u16, value: u8) -> Result<(), ClientError> {
        self.write_var(byte, Value::Io(value))
    }

    /// Checks 0x72 before a move (§10 rule 9): play, command remote, servo on, no hold or alarm.
    pub fn check_ready(&mut self) -> Result<Status, ClientError> {
        let s = self.status()?;
        let why = crate::hses::reply::not_ready_reasons(&s);
        if why.is_empty() {
            Ok(s)
        } else {
            Err(ClientError::NotReady(why.join(", ")))
        }
    }

    /// Sends a cartesian move (it returns when the controller has accepted it).
    pub fn move_cartesian(&mut self, m: MoveCartesian) -> Result<(), ClientError> {
        self.empty(&Request::MoveCartesian(m))
    }
    /// Sends a pulse move.
    pub fn move_pulse(&mut self, m: MovePulse) -> Result<(), ClientError> {
        self.empty(&Request::MovePulse(m))
    }

    /// Polls "running" every `poll` until it clears; `Ok(false)` if `timeout` passed first.
    pub fn wait_idle(&mut self, timeout: Duration, poll: Duration) -> Result<bool, ClientError> {
        crate::latency::wait_idle(timeout, poll, || Ok(self.status()?.running()))
    }

    /// Times `requests` read-position round trips after a warm-up of up to 100 (neighbour
    /// entries, caches): latency percentiles and the sustained rate.
    pub fn bench_position_reads(&mut self, requests: usize) -> Result<RoundTrips, ClientError> {
        if requests == 0 {
            return Err(ClientError::Codec(CodecError::Encode {
                what: "bench",
                reason: "0 requests; expected at least 1".into(),
            }));
        }
        let mut one = || self.read(Record::Position, 101, 0).map(|_| ());
        crate::latency::warm_up(requests, &mut one)?;
        let retries_before = self.stats.retries;
        let l =
            crate::latency::measure(requests, || self.read(Record::Position, 101, 0).map(|_| ()))?;
        Ok(RoundTrips {
            requests: l.requests,
            p50_us: l.p50_us,
            p99_us: l.p99_us,
            max_us: l.max_us,
            rate_per_s: l.rate_per_s,
            retries: self.stats.retries - retries_before,
        })
    }
}

/// `NAME` from `NAME.JBI` / `name.jbi` / a path.
pub fn job_stem(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    let upper = base.to_ascii_uppercase();
    upper
        .strip_suffix(".JBI")
        .map(str::to_string)
        .unwrap_or(upper)
}

fn describe(req: &Request) -> String {
    match req.wire() {
        Ok((c, i, a, s, _)) => format!(
            "{} (command {c:#06x}, instance {i}, attribute {a}, service {s:#04x})",
            short(req)
        ),
        Err(_) => short(req).to_string(),
    }
}

fn short(req: &Request) -> &'static str {
    match req {
        Request::Read { .. } => "read",
        Request::ReadVar { .. } => "variable read",
        Request::WriteVar { .. } => "variable write",
        Request::ReadVars { .. } => "plural read",
        Request::WriteVars { .. } => "plural write",
        Request::ResetAlarm => "alarm reset",
        Request::CancelError => "error cancel",
        Request::Hold(_) => "hold",
        Request::Servo(_) => "servo",
        Request::HLock(_) => "hlock",
        Request::SelectCycle(_) => "cycle select",
        Request::DisplayMessage(_) => "pendant message",
        Request::StartJob => "start job",
        Request::SelectJob { .. } => "job select",
        Request::MoveCartesian(_) => "cartesian move",
        Request::MovePulse(_) => "pulse move",
    }
}

const _: () = assert!(HEADER_LEN + MAX_DATA == 511);

impl std::fmt::Debug for Client {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Client")
            .field("robot", &self.robot)
            .field("file", &self.file)
            .field("cfg", &self.cfg)
            .finish_non_exhaustive()
    }
}
