//! The request/reply exchange of the robot-control port as a socket-free state machine, in the
//! style of quinn-proto: the I/O shell asks [`Exchange::poll_transmit`] what to send, feeds every
//! datagram it receives to [`Exchange::handle`], calls [`Exchange::handle_timeout`] when
//! [`Exchange::poll_timeout`] has passed, and takes the outcome from [`Exchange::poll_event`].
//! It holds the client rules of docs/hses.md §10: retries only for idempotent reads, each with a
//! new request ID; busy answers (E444, D8F1, D8FA, FFF6) waited out with a growing back-off for
//! any command; replies matched by request ID, division and sender; malformed datagrams dropped.
//! No clock, no socket and no heap: time is passed in, and the request bytes stay with the shell
//! (the exchange says which request ID to encode them with).

use std::time::{Duration, Instant};

use crate::hses::codes::BUSY_CODES;
use crate::hses::header::{Division, ReplyHeader};

/// How an exchange retries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Policy {
    /// How long to wait for each reply.
    pub timeout: Duration,
    /// Retries after a timeout (idempotent reads only).
    pub retries: u32,
    /// Busy answers waited out before giving up.
    pub busy_retries: u32,
    /// Back-off after the n-th busy answer: n × this.
    pub busy_backoff: Duration,
}

/// What the exchange has seen, added to the client's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClientStats {
    /// Requests sent (including retries).
    pub sent: u64,
    /// Retries after a timeout.
    pub retries: u64,
    /// Busy answers waited out.
    pub busy: u64,
    /// Replies dropped because their ID was not the outstanding one (stale or duplicate).
    pub stale: u64,
    /// Datagrams from an unexpected address.
    pub foreign: u64,
    /// Datagrams that did not decode.
    pub malformed: u64,
}

/// How an exchange ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// The reply (any status but busy; the caller checks it), its data part `data_len` bytes after
    /// the header of the datagram given to [`Exchange::handle`].
    Reply {
        /// The reply's header.
        header: ReplyHeader,
        /// Length of its data part.
        data_len: usize,
    },
    /// No reply within the timeout, after `attempts` sends.
    TimedOut {
        /// Requests sent.
        attempts: u32,
    },
    /// The controller stayed busy through every allowed busy retry; the last busy reply.
    Busy {
        /// Its header.
        header: ReplyHeader,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// The request is to be sent with this ID.
    Transmit(u8),
    /// Sent with this ID; waiting for its reply until `deadline`.
    Waiting { id: u8, deadline: Instant },
    /// Busy: send again (with a new ID) at `until`.
    Backoff { until: Instant },
    /// Finished.
    Done,
}

/// One request on the robot-control port, from first send to reply or failure.
#[derive(Debug, Clone)]
pub struct Exchange {
    policy: Policy,
    idempotent: bool,
    next_id: u8,
    attempts: u32,
    busy: u32,
    state: State,
    event: Option<Event>,
    /// Counters of this exchange.
    pub stats: ClientStats,
}

impl Exchange {
    /// An exchange whose first request ID is `first_id`; `idempotent` requests are retried after
    /// a timeout.
    pub fn new(policy: Policy, idempotent: bool, first_id: u8) -> Exchange {
        Exchange {
            policy,
            idempotent,
            next_id: first_id.wrapping_add(1),
            attempts: 0,
            busy: 0,
            state: State::Transmit(first_id),
            event: None,
            stats: ClientStats::default(),
        }
    }

    /// The next request ID the client should use after this exchange.
    pub fn next_id(&self) -> u8 {
        self.next_id
    }

    fn fresh_id(&mut self) -> u8 {
        let id = self.next_id;
        self.next_id = self.next_id.wrapping_add(1);
        id
    }

    /// The request ID to send the request with now, if a send is due; the exchange then waits
    /// for its reply until `now` + the timeout.
    pub fn poll_transmit(&mut self, now: Instant) -> Option<u8> {
        let State::Transmit(id) = self.state else {
            return None;
        };
        self.attempts += 1;
        self.stats.sent += 1;
        self.state = State::Waiting {
            id,
            deadline: now + self.policy.timeout,
        };
        Some(id)
    }

    /// When [`Exchange::handle_timeout`] is due next (none once the exchange has ended, or while
    /// a send is pending).
    pub fn poll_timeout(&self) -> Option<Instant> {
        match self.state {
            State::Waiting { deadline, .. } => Some(deadline),
            State::Backoff { until } => Some(until),
            State::Transmit(_) | State::Done => None,
        }
    }

    /// Time has reached `now`: a lost reply is retried (idempotent reads) or ends the exchange; a
    /// busy back-off that has run out sends again.
    pub fn handle_timeout(&mut self, now: Instant) {
        match self.state {
            State::Waiting { deadline, .. } if now >= deadline => {
                if self.idempotent && self.attempts <= self.policy.retries {
                    self.stats.retries += 1;
                    let id = self.fresh_id();
                    self.state = State::Transmit(id);
                } else {
                    self.finish(Event::TimedOut {
                        attempts: self.attempts,
                    });
                }
            }
            State::Backoff { until } if now >= until => {
                let id = self.fresh_id();
                self.state = State::Transmit(id);
            }
            _ => {}
        }
    }

    /// A datagram arrived; `from_peer` says whether it came from the address the request went
    /// to. Anything that is not the reply to the outstanding request is counted and dropped.
    pub fn handle(&mut self, datagram: &[u8], from_peer: bool, now: Instant) {
        let State::Waiting { id, .. } = self.state else {
            self.stats.stale += 1;
            return;
        };
        if !from_peer {
            self.stats.foreign += 1;
            return;
        }
        let Ok((header, data)) = ReplyHeader::decode(datagram) else {
            self.stats.malformed += 1;
            return;
        };
        if header.division != Division::Robot || header.request_id != id {
            self.stats.stale += 1;
            return;
        }
        let busy = header.status != 0 && header.added[0].is_some_and(|a| BUSY_CODES.contains(&a));
        if busy {
            if self.busy < self.policy.busy_retries {
                self.busy += 1;
                self.stats.busy += 1;
                // Not executed: the same attempt goes again after the back-off.
                self.attempts -= 1;
                self.state = State::Backoff {
                    until: now + self.policy.busy_backoff * self.busy,
                };
            } else {
                self.finish(Event::Busy { header });
            }
            return;
        }
        self.finish(Event::Reply {
            header,
            data_len: data.len(),
        });
    }

    fn finish(&mut self, e: Event) {
        self.state = State::Done;
        self.event = Some(e);
    }

    /// The outcome, once the exchange has ended.
    pub fn poll_event(&mut self) -> Option<Event> {
        self.event.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hses::header::{ReplyHeader, HEADER_LEN};

    fn policy() -> Policy {
        Policy {
            timeout: Duration::from_millis(100),
            retries: 2,
            busy_retries: 2,
            busy_backoff: Duration::from_millis(10),
        }
    }

    fn reply(id: u8, status: u8, added: Option<u16>, data: &[u8]) -> Vec<u8> {
        let h = ReplyHeader {
            division: Division::Robot,
            request_id: id,
            block: 0x8000_0000,
            service: 0x81,
            status,
            added: [added, None],
        };
        let out = h.encode(data).unwrap();
        assert_eq!(out.len(), HEADER_LEN + data.len());
        out
    }

    #[test]
    fn a_reply_with_the_outstanding_id_ends_it_and_others_are_dropped() {
        let t0 = Instant::now();
        let mut ex = Exchange::new(policy(), true, 7);
        assert_eq!(ex.poll_transmit(t0), Some(7));
        assert_eq!(ex.poll_transmit(t0), None);
        ex.handle(&reply(6, 0, None, &[1]), true, t0); // stale
        ex.handle(&reply(7, 0, None, &[1]), false, t0); // foreign
        ex.handle(b"junk", true, t0); // malformed
        assert_eq!(ex.poll_event(), None);
        ex.handle(&reply(7, 0, None, &[1, 2, 3]), true, t0);
        assert!(matches!(
            ex.poll_event(),
            Some(Event::Reply { data_len: 3, .. })
        ));
        assert_eq!(
            (ex.stats.stale, ex.stats.foreign, ex.stats.malformed),
            (1, 1, 1)
        );
        assert_eq!(ex.next_id(), 8);
    }

    #[test]
    fn reads_are_retried_with_new_ids_and_writes_never() {
        let t0 = Instant::now();
        let mut read = Exchange::new(policy(), true, 1);
        let mut ids = vec![read.poll_transmit(t0).unwrap()];
        let mut t = t0;
        while read.poll_event().is_none() {
            t = read.poll_timeout().unwrap();
            read.handle_timeout(t);
            if let Some(id) = read.poll_transmit(t) {
                ids.push(id);
            }
        }
        assert_eq!(ids, [1, 2, 3], "1 + 2 retries, each with a new ID");
        assert_eq!(t - t0, Duration::from_millis(300));
        let mut write = Exchange::new(policy(), false, 9);
        assert_eq!(write.poll_transmit(t0), Some(9));
        write.handle_timeout(t0 + Duration::from_millis(100));
        assert_eq!(write.poll_transmit(t0), None);
        assert_eq!(write.poll_event(), Some(Event::TimedOut { attempts: 1 }));
    }

    #[test]
    fn busy_answers_are_waited_out_then_reported() {
        let t0 = Instant::now();
        let mut ex = Exchange::new(policy(), false, 1);
        let mut t = t0;
        let mut id = ex.poll_transmit(t).unwrap();
        for n in 1..=2u32 {
            ex.handle(&reply(id, 0x1F, Some(0xE444), &[]), true, t);
            let until = ex.poll_timeout().unwrap();
            assert_eq!(until - t, Duration::from_millis(10) * n, "growing back-off");
            ex.handle_timeout(until - Duration::from_millis(1));
            assert_eq!(
                ex.poll_transmit(until),
                None,
                "not before the back-off ends"
            );
            t = until;
            ex.handle_timeout(t);
            id = ex.poll_transmit(t).unwrap();
        }
        ex.handle(&reply(id, 0x1F, Some(0xD8F1), &[]), true, t);
        assert!(matches!(ex.poll_event(), Some(Event::Busy { .. })));
        assert_eq!(ex.stats.busy, 2);
        assert_eq!(ex.stats.sent, 3);
    }
}
