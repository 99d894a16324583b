//! A blocking client of the NX100's Ethernet Server (docs/nx100-ethernet-server.md §10): one
//! Keep-Alive session at a time, reopened transparently when the server closes it; a timeout on
//! every line; one command at a time; only reads are sent again after a lost connection, and a
//! command that changes state never is once its header has gone out; `ERROR:` answers come back
//! with the interpreter message and its meaning. The protocol is the socket-free
//! [`Session`]; this client is the I/O shell that connects, writes, reads and keeps the time.

use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

use crate::es::session::{Event, Session, SessionError};
use crate::es::{self, Answer, Command, EsError, MoveTarget};
use crate::hses::reply::Status;

/// The default Ethernet Server port of `cellctl emulate` (a controller uses 80, which needs
/// privileges on a PC).
pub const EMULATOR_PORT: u16 = crate::url::ES_EMULATOR_PORT;

/// Client settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EsConfig {
    /// Connect and per-line read timeout.
    pub timeout: Duration,
    /// The Keep-Alive count asked for (−1: unlimited; 0: none, one command per connection).
    pub keep_alive: i32,
}

impl Default for EsConfig {
    fn default() -> Self {
        EsConfig {
            timeout: Duration::from_secs(2),
            keep_alive: -1,
        }
    }
}

/// What the client counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EsStats {
    /// Commands answered.
    pub commands: u64,
    /// Sessions opened.
    pub sessions: u64,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EsClientError {
    /// The connection failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The OS error.
        #[source]
        source: io::Error,
    },
    /// No answer in time.
    #[error("{what}: no answer from {peer} within {timeout_ms} ms")]
    Timeout {
        /// What was waited for.
        what: String,
        /// The server.
        peer: SocketAddr,
        /// The timeout.
        timeout_ms: u64,
    },
    /// The controller refused the command (`ERROR: …(xxxx).`).
    #[error("{command} refused with {code:04} ({meaning}): {text}")]
    Refused {
        /// The command.
        command: &'static str,
        /// The interpreter message.
        code: u16,
        /// Its meaning.
        meaning: &'static str,
        /// The controller's text.
        text: String,
    },
    /// The server refused the request or the header (`NG: …`) and closed.
    #[error("{what}: the server answered NG: {message}")]
    Ng {
        /// What was sent.
        what: String,
        /// The server's message.
        message: String,
    },
    /// The server's bytes did not make sense.
    #[error("{what}: {source}")]
    Protocol {
        /// What was read.
        what: String,
        /// What was wrong.
        #[source]
        source: EsError,
    },
    /// An answer of the wrong shape for the command.
    #[error("{command}: answer `{answer}`: expected {expected}")]
    BadAnswer {
        /// The command.
        command: &'static str,
        /// The answer (truncated).
        answer: String,
        /// What was expected.
        expected: &'static str,
    },
}

impl EsClientError {
    /// The interpreter message of a refusal.
    pub fn code(&self) -> Option<u16> {
        match self {
            EsClientError::Refused { code, .. } => Some(*code),
            _ => None,
        }
    }
}

/// A connection: the stream and the session on it.
#[derive(Debug)]
struct Connection {
    stream: TcpStream,
    session: Session,
}

/// A blocking Ethernet Server client.
#[derive(Debug)]
pub struct EsClient {
    addr: SocketAddr,
    cfg: EsConfig,
    connection: Option<Connection>,
    /// Counters.
    pub stats: EsStats,
}

type Result<T> = std::result::Result<T, EsClientError>;

fn io_err(what: impl Into<String>) -> impl FnOnce(io::Error) -> EsClientError {
    move |source| EsClientError::Io {
        what: what.into(),
        source,
    }
}

impl EsClient {
    /// A client of `host:port`; the session opens with the first command.
    pub fn new(host: &str, port: u16, cfg: EsConfig) -> Result<EsClient> {
        let addr = (host, port)
            .to_socket_addrs()
            .map_err(io_err(format!("resolving {host}")))?
            .next()
            .ok_or_else(|| EsClientError::Io {
                what: format!("resolving {host}"),
                source: io::Error::new(io::ErrorKind::NotFound, "no address"),
            })?;
        Ok(EsClient {
            addr,
            cfg,
            connection: None,
            stats: EsStats::default(),
        })
    }

    /// The server's address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    fn open(&mut self) -> Result<Connection> {
        let what = format!("connecting to {}", self.addr);
        let stream = TcpStream::connect_timeout(&self.addr, self.cfg.timeout)
            .map_err(io_err(what.clone()))?;
        let _ = stream.set_nodelay(true);
        let mut c = Connection {
            stream,
            session: Session::new(self.cfg.keep_alive, self.cfg.timeout),
        };
        match self.drive(&mut c, [&what, &what], "the banner")? {
            Event::Opened(_) => {
                self.stats.sessions += 1;
                Ok(c)
            }
            Event::Failed(e) => Err(self.session_error(e)),
            Event::Answer(a) => Err(EsClientError::BadAnswer {
                command: "CONNECT",
                answer: format!("{a:?}"),
                expected: "the banner",
            }),
        }
    }

    /// The I/O shell around the session: write what it asks for (`writes`: what the first and
    /// the later writes are, for errors), feed it what the stream reads (`reading`, for errors)
    /// and the passing of time, until it reports an event.
    fn drive(&self, c: &mut Connection, writes: [&str; 2], reading: &str) -> Result<Event> {
        let mut buf = [0u8; 1024];
        let mut written = 0;
        loop {
            if let Some(bytes) = c.session.poll_transmit(Instant::now()) {
                c.stream
                    .write_all(&bytes)
                    .map_err(io_err(writes[written.min(1)]))?;
                written += 1;
            }
            if let Some(e) = c.session.poll_event() {
                return Ok(e);
            }
            let Some(deadline) = c.session.poll_timeout() else {
                // Neither a read nor a write outstanding, and no event: cannot happen while a
                // session is opening or a command is outstanding.
                return Ok(Event::Failed(SessionError::Closed {
                    what: "the session",
                }));
            };
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                c.session.handle_timeout(Instant::now());
                continue;
            }
            c.stream
                .set_read_timeout(Some(left.max(Duration::from_millis(1))))
                .map_err(io_err(reading))?;
            match c.stream.read(&mut buf) {
                Ok(0) => c.session.handle_close(Instant::now()),
                Ok(n) => c.session.handle(&buf[..n], Instant::now()),
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => return Err(io_err(reading)(e)),
            }
        }
    }

    /// The client error for a session's failure.
    fn session_error(&self, e: SessionError) -> EsClientError {
        match e {
            SessionError::Closed { what } => {
                io_err(format!("{what}: the server closed the connection"))(io::Error::from(
                    io::ErrorKind::UnexpectedEof,
                ))
            }
            SessionError::TimedOut { what } => EsClientError::Timeout {
                what: what.to_string(),
                peer: self.addr,
                timeout_ms: self.cfg.timeout.as_millis() as u64,
            },
            SessionError::Protocol { what, source } => EsClientError::Protocol {
                what: what.to_string(),
                source,
            },
            SessionError::Ng { what, message } => EsClientError::Ng {
                what: what.to_string(),
                message,
            },
            SessionError::Refused {
                command,
                code,
                meaning,
                text,
            } => EsClientError::Refused {
                command,
                code,
                meaning,
                text,
            },
            SessionError::BadAnswer {
                command,
                answer,
                expected,
            } => EsClientError::BadAnswer {
                command,
                answer,
                expected,
            },
        }
    }

    /// Sends `c` and returns its answer (`Done` or `Data`); refusals are errors. A read is sent
    /// again once on a fresh session if the connection fails; nothing else is (§10 rule 4).
    pub fn command(&mut self, c: &Command) -> Result<Answer> {
        match self.try_command(c) {
            Err(EsClientError::Io { .. } | EsClientError::Timeout { .. }) if c.is_read() => {
                self.connection = None;
                self.try_command(c)
            }
            r => r,
        }
    }

    fn try_command(&mut self, c: &Command) -> Result<Answer> {
        let mut conn = match self.connection.take() {
            Some(conn) if conn.session.is_ready() => conn,
            _ => self.open()?,
        };
        let name = c.name();
        let started = conn.session.command(c);
        debug_assert!(started, "a fresh or kept session is ready");
        let writes = [
            format!("{name}: sending"),
            format!("{name}: sending its data"),
        ];
        let r = match self.drive(&mut conn, [&writes[0], &writes[1]], name)? {
            Event::Answer(a) => Ok(a),
            Event::Failed(e) => Err(self.session_error(e)),
            Event::Opened(_) => Err(EsClientError::BadAnswer {
                command: name,
                answer: "a banner".into(),
                expected: "OK: <command>",
            }),
        };
        if r.is_ok() || matches!(r, Err(EsClientError::Refused { .. })) {
            // The session is still good (an ERROR answer does not close it).
            self.connection = Some(conn);
        }
        if r.is_ok() {
            self.stats.commands += 1;
        }
        r
    }

    fn numbers(&mut self, c: &Command, n: usize) -> Result<Vec<f64>> {
        let a = self.command(c)?;
        let v = a.numbers().filter(|v| v.len() >= n);
        v.ok_or_else(|| EsClientError::BadAnswer {
            command: c.name(),
            answer: format!("{a:?}"),
            expected: "a list of numbers",
        })
    }

    fn done(&mut self, c: &Command) -> Result<()> {
        match self.command(c)? {
            Answer::Done => Ok(()),
            a => Err(EsClientError::BadAnswer {
                command: c.name(),
                answer: format!("{a:?}"),
                expected: "0000",
            }),
        }
    }

    /// RSTATS: the status words (the same bits as HSES 0x72).
    pub fn status(&mut self) -> Result<Status> {
        let v = self.numbers(&Command::Rstats, 2)?;
        Ok(Status {
            data1: v[0] as u32,
            data2: v[1] as u32,
        })
    }

    /// RPOSC 0,0: the TCP in the base frame, X Y Z (mm) Rx Ry Rz (deg), and the tool.
    pub fn position(&mut self) -> Result<([f64; 6], u8)> {
        let v = self.numbers(
            &Command::Rposc {
                coord: 0,
                ext: false,
            },
            8,
        )?;
        Ok((std::array::from_fn(|i| v[i]), v[7] as u8))
    }

    /// RPOSJ: axis pulses S L U R B T.
    pub fn pulses(&mut self) -> Result<[i32; 6]> {
        let v = self.numbers(&Command::Rposj, 6)?;
        Ok(std::array::from_fn(|i| v[i] as i32))
    }

    /// SVON.
    pub fn servo(&mut self, on: bool) -> Result<()> {
        self.done(&Command::Svon(on))
    }

    /// HOLD.
    pub fn hold(&mut self, on: bool) -> Result<()> {
        self.done(&Command::Hold(on))
    }

    /// RESET (alarms).
    pub fn reset(&mut self) -> Result<()> {
        self.done(&Command::Reset)
    }

    /// RALARM: the active alarm codes (zeros dropped).
    pub fn alarms(&mut self) -> Result<Vec<u32>> {
        let v = self.numbers(&Command::Ralarm, 10)?;
        Ok((0..4)
            .map(|i| v[2 + 2 * i] as u32)
            .filter(|&c| c != 0)
            .collect())
    }

    /// CYCLE: step, one cycle or continuous.
    pub fn cycle(&mut self, mode: es::CycleMode) -> Result<()> {
        self.done(&Command::Cycle(mode))
    }

    /// RJSEQ: the executing (or selected) job, its line and step.
    pub fn executing_job(&mut self) -> Result<crate::hses::reply::JobPosition> {
        let a = self.command(&Command::Rjseq)?;
        let bad = || EsClientError::BadAnswer {
            command: "RJSEQ",
            answer: format!("{a:?}"),
            expected: "job name, line, step",
        };
        let Answer::Data(d) = &a else {
            return Err(bad());
        };
        let mut f = d.split(',').map(str::trim);
        let (Some(name), Some(line), Some(step)) = (f.next(), f.next(), f.next()) else {
            return Err(bad());
        };
        match (line.parse(), step.parse()) {
            (Ok(line), Ok(step)) => Ok(crate::hses::reply::JobPosition {
                name: name.to_string(),
                line,
                step,
                speed_override_pct: None,
            }),
            _ => Err(bad()),
        }
    }

    /// START `job` from its first line.
    pub fn start(&mut self, job: &str) -> Result<()> {
        self.done(&Command::Start(Some(job.to_string())))
    }

    /// MOVL (or MOVJ when `joint`) to `pose` (base frame, mm and degrees) of `tool` at `speed`
    /// (mm/s; % for a joint move).
    pub fn move_to(&mut self, pose: &[f64; 6], speed: f64, joint: bool, tool: u8) -> Result<()> {
        let target = MoveTarget {
            coord: 0,
            xyz_mm: [pose[0], pose[1], pose[2]],
            rxyz_deg: [pose[3], pose[4], pose[5]],
            figure: 0,
            tool,
            ext: [0; 6],
        };
        self.done(&if joint {
            Command::Movj {
                speed_pct: speed,
                target,
            }
        } else {
            Command::Movl {
                orientation: false,
                speed,
                target,
            }
        })
    }

    /// IMOV by `delta` (mm and degrees) at `speed_mm_s`.
    pub fn move_incremental(&mut self, delta: &[f64; 6], speed_mm_s: f64, tool: u8) -> Result<()> {
        self.done(&Command::Imov {
            orientation: false,
            speed: speed_mm_s,
            target: MoveTarget {
                coord: 0,
                xyz_mm: [delta[0], delta[1], delta[2]],
                rxyz_deg: [delta[3], delta[4], delta[5]],
                figure: 0,
                tool,
                ext: [0; 6],
            },
        })
    }

    /// PMOVJ to axis pulses S L U R B T at `speed_pct` % of maximum.
    pub fn move_pulses(&mut self, pulses: &[i32; 6], speed_pct: f64, tool: u8) -> Result<()> {
        self.done(&Command::Pmovj {
            speed_pct,
            pulses: *pulses,
            tool,
            ext: [0; 6],
        })
    }

    /// DELETE a job (`NAME`, without `.JBI`).
    pub fn delete_job(&mut self, job: &str) -> Result<()> {
        self.done(&Command::Delete(job.to_string()))
    }

    /// SAVEV of a D variable.
    pub fn read_d(&mut self, index: u16) -> Result<i32> {
        let v = self.numbers(
            &Command::Savev {
                var: es::VarType::D,
                index,
            },
            1,
        )?;
        Ok(v[0] as i32)
    }

    /// LOADV of a D variable.
    pub fn write_d(&mut self, index: u16, value: i32) -> Result<()> {
        self.done(&Command::Loadv {
            var: es::VarType::D,
            index,
            value: vec![value.to_string()],
        })
    }

    /// SAVEV of any scalar variable, as the controller writes it (a number or text).
    pub fn read_var(&mut self, var: es::VarType, index: u16) -> Result<String> {
        let c = Command::Savev { var, index };
        match self.command(&c)? {
            Answer::Data(d) => Ok(d),
            a => Err(EsClientError::BadAnswer {
                command: "SAVEV",
                answer: format!("{a:?}"),
                expected: "the value",
            }),
        }
    }

    /// LOADV of a scalar variable given as its text.
    pub fn write_var(&mut self, var: es::VarType, index: u16, value: &str) -> Result<()> {
        self.done(&Command::Loadv {
            var,
            index,
            value: vec![value.to_string()],
        })
    }

    /// IOREAD of one I/O byte (the 8 signals of HSES byte number `byte`).
    pub fn read_io(&mut self, byte: u16) -> Result<u8> {
        let v = self.numbers(
            &Command::Ioread {
                start: u32::from(byte) * 10,
                count: 8,
            },
            1,
        )?;
        Ok(v[0] as u8)
    }

    /// IOWRITE of one I/O byte (network inputs only on a controller).
    pub fn write_io(&mut self, byte: u16, value: u8) -> Result<()> {
        self.done(&Command::Iowrite {
            start: u32::from(byte) * 10,
            count: 8,
            bytes: vec![value],
        })
    }

    /// Polls RSTATS "running" every `poll` until it clears; `Ok(false)` if `timeout` passed first.
    pub fn wait_idle(&mut self, timeout: Duration, poll: Duration) -> Result<bool> {
        crate::latency::wait_idle(timeout, poll, || Ok(self.status()?.running()))
    }

    /// Times `requests` RSTATS round trips on the session (after up to 100 to warm it):
    /// latency percentiles and the sustained rate.
    pub fn bench_status(&mut self, requests: usize) -> Result<EsRoundTrips> {
        crate::latency::warm_up(requests, &mut || self.status().map(|_| ()))?;
        // Counted after the warm-up, which opens the session.
        let sessions = self.stats.sessions;
        let l = crate::latency::measure(requests, || self.status().map(|_| ()))?;
        Ok(EsRoundTrips {
            requests: l.requests,
            p50_us: l.p50_us,
            p99_us: l.p99_us,
            max_us: l.max_us,
            rate_per_s: l.rate_per_s,
            reconnects: self.stats.sessions - sessions,
        })
    }
}

/// What [`EsClient::bench_status`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EsRoundTrips {
    /// Commands timed.
    pub requests: usize,
    /// Median round trip (µs).
    pub p50_us: f64,
    /// 99th percentile (µs).
    pub p99_us: f64,
    /// Longest (µs).
    pub max_us: f64,
    /// Sustained commands per second.
    pub rate_per_s: f64,
    /// Sessions opened during the timed commands.
    pub reconnects: u64,
}
