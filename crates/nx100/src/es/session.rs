//! One Ethernet Server connection (§3, §4, §10) as a socket-free state machine, shaped like the
//! HSES [`crate::hses::exchange`]: the I/O shell writes what [`Session::poll_transmit`] gives,
//! feeds every read's bytes to [`Session::handle`] (and the end of the stream to
//! [`Session::handle_close`]), calls [`Session::handle_timeout`] once [`Session::poll_timeout`]
//! has passed, and takes the outcome from [`Session::poll_event`].
//!
//! A session first writes the start request and reads the banner ([`Event::Opened`]); then, one
//! at a time, each [`Session::command`] writes the header, reads `OK: <CMD>`, writes the data
//! line (if any) and reads the answer ([`Event::Answer`]). Every read has its own deadline, the
//! timeout from when it began; bytes read ahead stay for the next read, and answers may arrive
//! in any number of pieces. An `ERROR:` answer leaves the session open; any other failure ends
//! it. Which commands may be sent again on a new session is the shell's rule (§10 rule 4).

use std::time::{Duration, Instant};

use super::{interpreter_meaning, parse_banner, start_request, take_answer, take_line};
use super::{Answer, Banner, Command, EsError};

/// Why a session or a command failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SessionError {
    /// The server closed the connection before `what` was complete.
    Closed {
        /// What was being read.
        what: &'static str,
    },
    /// `what` did not come within the timeout.
    TimedOut {
        /// What was being read.
        what: &'static str,
    },
    /// The server's bytes did not make sense.
    Protocol {
        /// What was being read.
        what: &'static str,
        /// What was wrong.
        source: EsError,
    },
    /// The server refused the start request or a header (`NG: …`); it closes the connection.
    Ng {
        /// What was refused.
        what: &'static str,
        /// The server's message.
        message: String,
    },
    /// The controller refused the command (`ERROR: …(xxxx).`); the session stays open.
    Refused {
        /// The command.
        command: &'static str,
        /// The interpreter message (0 when the answer has none).
        code: u16,
        /// Its meaning.
        meaning: &'static str,
        /// The controller's text.
        text: String,
    },
    /// An answer of the wrong shape at this step.
    BadAnswer {
        /// The command.
        command: &'static str,
        /// The answer (as parsed).
        answer: String,
        /// What was expected.
        expected: &'static str,
    },
}

/// What a session reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// The banner came: the session takes commands.
    Opened(Banner),
    /// A command's answer: [`Answer::Done`] or [`Answer::Data`].
    Answer(Answer),
    /// The session or its command failed.
    Failed(SessionError),
}

/// What a read is waiting for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Read {
    /// The banner line.
    Banner,
    /// `OK: <CMD>` after the header of the command `name`.
    HeaderOk(&'static str),
    /// The answer after the data line of the command `name`.
    Answer(&'static str),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// `out` is to be written; then `then` is read.
    Write { then: Read },
    /// Reading until `deadline`.
    Reading { read: Read, deadline: Instant },
    /// Open, no command outstanding.
    Idle,
    /// Ended (failed, or refused with a close).
    Closed,
}

/// One connection to an Ethernet Server.
#[derive(Debug, Clone)]
pub struct Session {
    timeout: Duration,
    /// The Keep-Alive count asked for (`None`: one command per connection).
    keep_alive: Option<i32>,
    state: State,
    /// Bytes to write.
    out: Vec<u8>,
    /// The outstanding command's data line, written after its `OK`.
    data_line: Vec<u8>,
    /// Bytes read and not yet used.
    pending: Vec<u8>,
    /// The server has closed its side: no more bytes will come.
    at_end: bool,
    /// Commands the server still serves (`None`: unlimited).
    left: Option<u32>,
    event: Option<Event>,
}

impl Session {
    /// A session on a freshly connected stream asking for `keep_alive` commands (−1: unlimited;
    /// 0: none, one command per connection), each read waiting at most `timeout`.
    pub fn new(keep_alive: i32, timeout: Duration) -> Session {
        let keep_alive = (keep_alive != 0).then_some(keep_alive);
        Session {
            timeout,
            keep_alive,
            state: State::Write { then: Read::Banner },
            out: start_request(keep_alive).into_bytes(),
            data_line: Vec::new(),
            pending: Vec::new(),
            at_end: false,
            left: Some(1),
            event: None,
        }
    }

    /// Commands the session still serves (`None`: unlimited; `Some(0)`: open a new one).
    pub fn commands_left(&self) -> Option<u32> {
        self.left
    }

    /// Whether the session takes a command now: open, none outstanding, its count not spent.
    pub fn is_ready(&self) -> bool {
        self.state == State::Idle && self.left != Some(0)
    }

    /// Starts `command` (header first, the data line after its `OK`); `false`, and nothing
    /// sent, when the session is not [ready](Session::is_ready).
    pub fn command(&mut self, command: &Command) -> bool {
        if !self.is_ready() {
            return false;
        }
        let wire = command.encode();
        let (header, data) = match wire.find("\r\n") {
            Some(i) => wire.split_at(i + 2),
            None => (wire.as_str(), ""),
        };
        self.out = header.as_bytes().to_vec();
        self.data_line = data.as_bytes().to_vec();
        self.state = State::Write {
            then: Read::HeaderOk(command.name()),
        };
        true
    }

    /// The bytes to write now, if any; the read that follows starts its deadline at `now`.
    pub fn poll_transmit(&mut self, now: Instant) -> Option<Vec<u8>> {
        let State::Write { then } = self.state else {
            return None;
        };
        let out = std::mem::take(&mut self.out);
        self.begin_read(then, now);
        Some(out)
    }

    /// When [`Session::handle_timeout`] is due (none unless a read is outstanding).
    pub fn poll_timeout(&self) -> Option<Instant> {
        match self.state {
            State::Reading { deadline, .. } => Some(deadline),
            _ => None,
        }
    }

    /// Bytes read from the stream (any piece of a line, or several lines).
    pub fn handle(&mut self, bytes: &[u8], now: Instant) {
        self.pending.extend_from_slice(bytes);
        self.advance(now);
    }

    /// The server closed its side of the stream: a final CR ends a line, and a read that cannot
    /// complete fails.
    pub fn handle_close(&mut self, now: Instant) {
        self.at_end = true;
        self.advance(now);
    }

    /// Time has reached `now`: a read past its deadline fails.
    pub fn handle_timeout(&mut self, now: Instant) {
        if let State::Reading { read, deadline } = self.state {
            if now >= deadline {
                self.fail(SessionError::TimedOut { what: read.what() });
            }
        }
    }

    /// The next event, if any.
    pub fn poll_event(&mut self) -> Option<Event> {
        self.event.take()
    }

    fn begin_read(&mut self, read: Read, now: Instant) {
        self.state = State::Reading {
            read,
            deadline: now + self.timeout,
        };
        // Bytes read ahead may already hold what this read waits for.
        self.advance(now);
    }

    /// Takes what the outstanding read waits for from the bytes read so far, if it is there.
    fn advance(&mut self, now: Instant) {
        let State::Reading { read, .. } = self.state else {
            return;
        };
        let taken = match read {
            Read::Banner => take_line(&self.pending, self.at_end)
                .map(|t| t.map(|(line, used)| (Taken::Line(line.to_string()), used))),
            Read::HeaderOk(_) | Read::Answer(_) => take_answer(&self.pending, self.at_end)
                .map(|t| t.map(|(a, used)| (Taken::Answer(a), used))),
        };
        match taken {
            Ok(Some((item, used))) => {
                self.pending.drain(..used);
                match item {
                    Taken::Line(line) => self.banner(&line),
                    Taken::Answer(a) => self.answer(read, a, now),
                }
            }
            Ok(None) if self.at_end => self.fail(SessionError::Closed { what: read.what() }),
            Ok(None) => {}
            Err(source) => self.fail(SessionError::Protocol {
                what: read.what(),
                source,
            }),
        }
    }

    fn banner(&mut self, line: &str) {
        if line.starts_with("NG") {
            return self.fail(SessionError::Ng {
                what: "the start request",
                message: line.to_string(),
            });
        }
        match parse_banner(line) {
            Ok(b) => {
                self.left = match b.keep_alive.or(self.keep_alive) {
                    None => Some(1),
                    Some(-1) => None,
                    Some(n) => Some(n.max(1) as u32),
                };
                self.state = State::Idle;
                self.event = Some(Event::Opened(b));
            }
            Err(source) => self.fail(SessionError::Protocol {
                what: "the banner",
                source,
            }),
        }
    }

    fn answer(&mut self, read: Read, answer: Answer, now: Instant) {
        match (read, answer) {
            (Read::HeaderOk(name), Answer::Ok(_)) => {
                if self.data_line.is_empty() {
                    self.begin_read(Read::Answer(name), now);
                } else {
                    self.out = std::mem::take(&mut self.data_line);
                    self.state = State::Write {
                        then: Read::Answer(name),
                    };
                }
            }
            (Read::HeaderOk(name) | Read::Answer(name), Answer::Ng(message)) => {
                self.fail(SessionError::Ng {
                    what: name,
                    message,
                })
            }
            (Read::HeaderOk(name), other) => self.fail(SessionError::BadAnswer {
                command: name,
                answer: format!("{other:?}"),
                expected: "OK: <command>",
            }),
            (Read::Answer(_), a @ (Answer::Done | Answer::Data(_))) => {
                self.end_command();
                self.event = Some(Event::Answer(a));
            }
            (Read::Answer(name), Answer::Error { text, code }) => {
                // An ERROR answer does not close the session.
                self.end_command();
                self.event = Some(Event::Failed(SessionError::Refused {
                    command: name,
                    code: code.unwrap_or(0),
                    meaning: code.map_or("unknown", interpreter_meaning),
                    text,
                }));
            }
            (Read::Answer(name), Answer::Ok(o)) => self.fail(SessionError::BadAnswer {
                command: name,
                answer: o,
                expected: "data, 0000 or ERROR",
            }),
            (Read::Banner, _) => {}
        }
    }

    /// The outstanding command has its answer: one fewer left, ready for the next.
    fn end_command(&mut self) {
        if let Some(n) = &mut self.left {
            *n = n.saturating_sub(1);
        }
        self.state = State::Idle;
    }

    fn fail(&mut self, e: SessionError) {
        if matches!(
            self.state,
            State::Reading {
                read: Read::HeaderOk(_) | Read::Answer(_),
                ..
            }
        ) {
            if let Some(n) = &mut self.left {
                *n = n.saturating_sub(1);
            }
        }
        self.state = State::Closed;
        self.event = Some(Event::Failed(e));
    }
}

/// An item a read took.
enum Taken {
    Line(String),
    Answer(Answer),
}

impl Read {
    fn what(self) -> &'static str {
        match self {
            Read::Banner => "the banner",
            Read::HeaderOk(name) | Read::Answer(name) => name,
        }
    }
}

#[cfg(test)]
mod tests {
    //! Expected bytes are the reference exchange of docs/nx100-ethernet-server.md §3, §4 and §8,
    //! written out, not taken from the codec.
    use super::*;

    const TIMEOUT: Duration = Duration::from_millis(100);

    fn text(t: &mut Session, now: Instant) -> Option<String> {
        t.poll_transmit(now)
            .map(|b| String::from_utf8(b).expect("ASCII"))
    }

    /// A session that has read `banner`, its start request checked.
    fn opened(keep_alive: i32, start: &str, banner: &str, t0: Instant) -> Session {
        let mut s = Session::new(keep_alive, TIMEOUT);
        assert!(!s.is_ready(), "not before the banner");
        assert_eq!(text(&mut s, t0).as_deref(), Some(start));
        s.handle(banner.as_bytes(), t0);
        assert!(matches!(s.poll_event(), Some(Event::Opened(_))));
        assert!(s.is_ready());
        s
    }

    #[test]
    fn the_reference_keep_alive_exchange_byte_for_byte() {
        let t0 = Instant::now();
        let mut s = Session::new(-1, TIMEOUT);
        assert_eq!(
            text(&mut s, t0).as_deref(),
            Some("CONNECT Robot_access Keep-Alive:-1\r\n")
        );
        // The banner in two pieces, split inside its CR LF.
        s.handle(b"OK: NX Information Server(Ver1.00) Keep-Alive:-1.\r", t0);
        s.handle(b"\n", t0);
        let Some(Event::Opened(b)) = s.poll_event() else {
            panic!("expected the banner");
        };
        assert_eq!(
            (b.product.as_deref(), b.keep_alive, s.commands_left()),
            (Some("NX"), Some(-1), None)
        );

        assert!(s.command(&Command::Rstats));
        assert_eq!(
            text(&mut s, t0).as_deref(),
            Some("HOSTCTRL_REQUEST RSTATS 0\r\n")
        );
        // `OK` and the data answer split across reads at awkward places.
        for piece in ["OK: RS", "TATS\r", "\n194,", "64\r"] {
            assert_eq!(s.poll_event(), None);
            s.handle(piece.as_bytes(), t0);
        }
        assert_eq!(text(&mut s, t0), None, "no data line for size 0");
        assert_eq!(
            s.poll_event(),
            Some(Event::Answer(Answer::Data("194,64".into())))
        );

        assert!(s.command(&Command::Rposc {
            coord: 0,
            ext: false
        }));
        assert_eq!(
            text(&mut s, t0).as_deref(),
            Some("HOSTCTRL_REQUEST RPOSC 4\r\n")
        );
        assert_eq!(text(&mut s, t0), None, "the data line waits for OK");
        s.handle(b"OK: RPOSC\r\n", t0);
        assert_eq!(text(&mut s, t0).as_deref(), Some("0,0\r"));
        s.handle(b"353.769,202.779,120.658,-1.3400,35.7800,27.8400,0,0\r", t0);
        assert_eq!(
            s.poll_event(),
            Some(Event::Answer(Answer::Data(
                "353.769,202.779,120.658,-1.3400,35.7800,27.8400,0,0".into()
            )))
        );

        assert!(s.command(&Command::Svon(true)));
        assert_eq!(
            text(&mut s, t0).as_deref(),
            Some("HOSTCTRL_REQUEST SVON 2\r\n")
        );
        s.handle(b"OK: SVON\r\n", t0);
        assert_eq!(text(&mut s, t0).as_deref(), Some("1\r"));
        s.handle(b"0000\r\n", t0);
        assert_eq!(s.poll_event(), Some(Event::Answer(Answer::Done)));

        assert!(s.command(&Command::Start(Some("NOSUCHJ".into()))));
        assert_eq!(
            text(&mut s, t0).as_deref(),
            Some("HOSTCTRL_REQUEST START 8\r\n")
        );
        s.handle(b"OK: START\r\n", t0);
        assert_eq!(text(&mut s, t0).as_deref(), Some("NOSUCHJ\r"));
        s.handle(b"ERROR: START is not successful(4040).\r\n", t0);
        let Some(Event::Failed(SessionError::Refused { command, code, .. })) = s.poll_event()
        else {
            panic!("expected a refusal");
        };
        assert_eq!((command, code), ("START", 4040));
        assert!(s.is_ready(), "an ERROR answer leaves the session open");
    }

    #[test]
    fn bytes_read_ahead_serve_the_next_read() {
        let t0 = Instant::now();
        let mut s = opened(
            -1,
            "CONNECT Robot_access Keep-Alive:-1\r\n",
            "OK: NX Information Server(Ver1.00) Keep-Alive:-1.\r\n",
            t0,
        );
        assert!(s.command(&Command::Rstats));
        text(&mut s, t0).unwrap();
        s.handle(b"OK: RSTATS\r\n194,0\r", t0);
        assert_eq!(
            s.poll_event(),
            Some(Event::Answer(Answer::Data("194,0".into())))
        );
    }

    #[test]
    fn a_read_past_its_deadline_fails_and_ends_the_session() {
        let t0 = Instant::now();
        let mut s = opened(
            -1,
            "CONNECT Robot_access Keep-Alive:-1\r\n",
            "OK: NX Information Server(Ver1.00) Keep-Alive:-1.\r\n",
            t0,
        );
        assert!(s.command(&Command::Rstats));
        text(&mut s, t0).unwrap();
        let d = s.poll_timeout().unwrap();
        assert_eq!(d - t0, TIMEOUT);
        s.handle_timeout(d - Duration::from_millis(1));
        assert_eq!(s.poll_event(), None, "not before the deadline");
        // The OK restarts the clock for the answer.
        let t1 = t0 + Duration::from_millis(60);
        s.handle(b"OK: RSTATS\r\n", t1);
        assert_eq!(s.poll_timeout(), Some(t1 + TIMEOUT));
        s.handle_timeout(t1 + TIMEOUT);
        assert_eq!(
            s.poll_event(),
            Some(Event::Failed(SessionError::TimedOut { what: "RSTATS" }))
        );
        assert!(!s.is_ready());
        assert!(!s.command(&Command::Rstats), "nothing is sent on it");
    }

    #[test]
    fn ng_refuses_the_start_request_or_a_header() {
        let t0 = Instant::now();
        let mut s = Session::new(-1, TIMEOUT);
        text(&mut s, t0).unwrap();
        s.handle(b"NG: HTTP Error Response\r\n", t0);
        assert_eq!(
            s.poll_event(),
            Some(Event::Failed(SessionError::Ng {
                what: "the start request",
                message: "NG: HTTP Error Response".into()
            }))
        );

        let mut s = opened(
            -1,
            "CONNECT Robot_access Keep-Alive:-1\r\n",
            "OK: NX Information Server(Ver1.00) Keep-Alive:-1.\r\n",
            t0,
        );
        assert!(s.command(&Command::Rstats));
        text(&mut s, t0).unwrap();
        s.handle(b"NG: unknown command\r\n", t0);
        assert_eq!(
            s.poll_event(),
            Some(Event::Failed(SessionError::Ng {
                what: "RSTATS",
                message: "unknown command".into()
            }))
        );
        assert!(!s.is_ready());
    }

    #[test]
    fn a_close_before_the_answer_fails_the_command() {
        let t0 = Instant::now();
        let mut s = opened(
            -1,
            "CONNECT Robot_access Keep-Alive:-1\r\n",
            "OK: NX Information Server(Ver1.00) Keep-Alive:-1.\r\n",
            t0,
        );
        assert!(s.command(&Command::Svon(true)));
        text(&mut s, t0).unwrap();
        s.handle(b"OK: SVON\r\n", t0);
        assert_eq!(text(&mut s, t0).as_deref(), Some("1\r"));
        s.handle(b"00", t0);
        s.handle_close(t0);
        assert_eq!(
            s.poll_event(),
            Some(Event::Failed(SessionError::Closed { what: "SVON" }))
        );
    }

    #[test]
    fn without_keep_alive_a_session_serves_one_command() {
        let t0 = Instant::now();
        let mut s = opened(
            0,
            "CONNECT Robot_access\r\n",
            "OK: NX Information Server(Ver1.00).\r\n",
            t0,
        );
        assert_eq!(s.commands_left(), Some(1));
        assert!(s.command(&Command::Reset));
        assert_eq!(
            text(&mut s, t0).as_deref(),
            Some("HOSTCTRL_REQUEST RESET 0\r\n")
        );
        s.handle(b"OK: RESET\r\n0000\r\n", t0);
        assert_eq!(s.poll_event(), Some(Event::Answer(Answer::Done)));
        assert_eq!(s.commands_left(), Some(0));
        assert!(!s.is_ready(), "the count is spent: open a new session");
    }

    #[test]
    fn a_garbled_banner_is_a_protocol_error() {
        let t0 = Instant::now();
        let mut s = Session::new(-1, TIMEOUT);
        text(&mut s, t0).unwrap();
        s.handle(b"HTTP/1.1 400 Bad Request\r\n", t0);
        assert!(matches!(
            s.poll_event(),
            Some(Event::Failed(SessionError::Protocol {
                what: "the banner",
                source: EsError::BadBanner { .. }
            }))
        ));
    }
}
