//! One file-control operation (division 2, port 10041, §6, §10 rule 8) as a socket-free state
//! machine, shaped like [`crate::hses::exchange`]: the I/O shell sends what
//! [`Transfer::poll_transmit`] gives, feeds every datagram it receives to [`Transfer::handle`],
//! calls [`Transfer::handle_timeout`] once [`Transfer::poll_timeout`] has passed, and takes the
//! outcome from [`Transfer::poll_event`].
//!
//! The rules it holds: a list or save ACKs every block (the last included) with the block's own
//! number, keeps a repeated block once and ACKs it again, sends the request (then the last ACK)
//! again when a block does not come, and never outlives its deadline — each new block earns one
//! more block's allowance (the timeout × attempts), repeats earn nothing. A load never repeats its
//! request (it may have been executed, §10 rule 2), resends an unACKed block (stored once, §9),
//! and succeeds only when the controller has ACKed the last block. A delete is one request and
//! its reply. Every packet carries the request's ID; datagrams from elsewhere, of the robot
//! division, with another ID or that do not decode are counted and dropped.

use std::fmt;
use std::time::{Duration, Instant};

use crate::hses::error::CodecError;
use crate::hses::exchange::ClientStats;
use crate::hses::file::{self, FileService, LAST_BLOCK};
use crate::hses::header::{Division, ReplyHeader};
use crate::hses::reply::{check, Refused};

/// How a transfer waits and retries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FilePolicy {
    /// How long to wait for each block or ACK.
    pub timeout: Duration,
    /// Resends of the last packet when nothing comes (not for a load or delete request).
    pub retries: u32,
}

/// A block that breaks the numbering of a controller → PC transfer (§6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockError {
    /// A block with bit 31 (the last) numbered below blocks already received.
    LastTooEarly {
        /// Its block number, bit 31 included.
        block: u32,
        /// The last block number received before it.
        received: u32,
    },
    /// A block that skips ahead of the next expected one.
    Unexpected {
        /// Its block number, bit 31 included.
        block: u32,
        /// The block number expected.
        expected: u32,
    },
}

impl fmt::Display for BlockError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BlockError::LastTooEarly { block, received } => write!(
                f,
                "block {block:#010x} ends the transfer, but block {received} came before it"
            ),
            BlockError::Unexpected { block, expected } => {
                write!(f, "block {block:#010x}; expected block {expected}")
            }
        }
    }
}

/// How a transfer ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// Success; a list or save gives the data of its blocks in order, a load or delete nothing.
    Done {
        /// The file's bytes (or the list).
        data: Vec<u8>,
    },
    /// Nothing came in time, after `attempts` sends of the awaited packet.
    TimedOut {
        /// Sends of the packet that went unanswered.
        attempts: u32,
        /// The wait that ran out.
        timeout: Duration,
    },
    /// The controller answered with a non-zero status (a missing file, a job fault on the last
    /// block of a load, …).
    Refused(Refused),
    /// A controller block out of order.
    BadBlock(BlockError),
}

/// What the operation is, and how far it has come.
#[derive(Debug, Clone)]
enum Op {
    /// A list or save: the controller sends blocks, the PC ACKs each.
    Receive {
        /// The next block number expected.
        expect: u32,
        /// The blocks' data so far.
        data: Vec<u8>,
        /// What goes again when a block does not come: the request, then the last ACK.
        last_sent: Vec<u8>,
        /// The transfer ends with [`Event::TimedOut`] once this passes.
        deadline: Option<Instant>,
        /// The next send starts a new block's allowance.
        renew_deadline: bool,
    },
    /// A load: the request's reply, then one ACK per data block.
    Load {
        /// The data packets with their block numbers.
        blocks: Vec<(u32, Vec<u8>)>,
        /// The block awaiting its ACK (`None`: the request awaits its reply).
        next: Option<usize>,
    },
    /// A delete: one request, one reply.
    Delete,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// The packet in `out` is to be sent.
    Transmit,
    /// Sent; waiting until `deadline`, a wait of `length`.
    Waiting { deadline: Instant, length: Duration },
    /// Finished.
    Done,
}

/// One file-control operation, from its request to its last ACK or its failure.
#[derive(Debug, Clone)]
pub struct Transfer {
    policy: FilePolicy,
    service: FileService,
    request_id: u8,
    op: Op,
    state: State,
    /// The packet to send (kept for a load block's resend).
    out: Vec<u8>,
    /// Sends of the awaited packet after its first.
    resends: u32,
    /// The event to report once `out` has been sent (a save's final ACK).
    after_send: Option<Event>,
    event: Option<Event>,
    /// Counters of this transfer.
    pub stats: ClientStats,
}

impl Transfer {
    fn new(policy: FilePolicy, service: FileService, request_id: u8, op: Op, out: Vec<u8>) -> Self {
        Transfer {
            policy,
            service,
            request_id,
            op,
            state: State::Transmit,
            out,
            resends: 0,
            after_send: None,
            event: None,
            stats: ClientStats::default(),
        }
    }

    /// A controller → PC transfer: `FileService::List` of the names matching `name`, or
    /// `FileService::Save` of the file `name`. Load and delete have their own constructors.
    pub fn receive(
        policy: FilePolicy,
        service: FileService,
        request_id: u8,
        name: &str,
    ) -> Result<Transfer, CodecError> {
        let request = file::request(service, request_id, name.as_bytes())?;
        let op = Op::Receive {
            expect: 1,
            data: Vec::new(),
            last_sent: request.clone(),
            deadline: None,
            renew_deadline: true,
        };
        Ok(Transfer::new(policy, service, request_id, op, request))
    }

    /// A load (PC → controller) of `data` as the file `name`, in blocks of `chunk` bytes (at most
    /// 479). Empty data goes as one empty last block (the client refuses empty files first).
    pub fn load(
        policy: FilePolicy,
        request_id: u8,
        name: &str,
        data: &[u8],
        chunk: usize,
    ) -> Result<Transfer, CodecError> {
        let service = FileService::Load;
        let request = file::request(service, request_id, name.as_bytes())?;
        let blocks = file::blocks(data, chunk)
            .into_iter()
            .map(|(block, part)| Ok((block, file::pc_packet(service, request_id, block, part)?)))
            .collect::<Result<Vec<_>, CodecError>>()?;
        let op = Op::Load { blocks, next: None };
        Ok(Transfer::new(policy, service, request_id, op, request))
    }

    /// A delete of the file `name`.
    pub fn delete(policy: FilePolicy, request_id: u8, name: &str) -> Result<Transfer, CodecError> {
        let service = FileService::Delete;
        let request = file::request(service, request_id, name.as_bytes())?;
        Ok(Transfer::new(
            policy,
            service,
            request_id,
            Op::Delete,
            request,
        ))
    }

    /// The datagram to send now, if one is due; the wait for its answer starts at `now`.
    pub fn poll_transmit(&mut self, now: Instant) -> Option<&[u8]> {
        if self.state != State::Transmit {
            return None;
        }
        self.stats.sent += 1;
        if let Some(e) = self.after_send.take() {
            self.finish(e);
            return Some(&self.out);
        }
        let mut length = self.policy.timeout;
        let allowance = self.allowance();
        if let Op::Receive {
            deadline,
            renew_deadline,
            ..
        } = &mut self.op
        {
            if std::mem::take(renew_deadline) {
                *deadline = Some(now + allowance);
            }
            let end = deadline.unwrap_or(now);
            if now >= end {
                let attempts = self.resends + 1;
                self.finish(Event::TimedOut {
                    attempts,
                    timeout: allowance,
                });
                return Some(&self.out);
            }
            length = length.min(end - now);
        }
        self.state = State::Waiting {
            deadline: now + length,
            length,
        };
        Some(&self.out)
    }

    /// A block's allowance in a controller → PC transfer: the timeout × attempts.
    fn allowance(&self) -> Duration {
        self.policy.timeout * (self.policy.retries + 1)
    }

    /// When [`Transfer::handle_timeout`] is due (none while a send is pending or once ended).
    pub fn poll_timeout(&self) -> Option<Instant> {
        match self.state {
            State::Waiting { deadline, .. } => Some(deadline),
            State::Transmit | State::Done => None,
        }
    }

    /// Time has reached `now`: an unanswered packet is sent again while resends are left (the
    /// last ACK or request of a list or save, a load's data block), else the transfer times out.
    pub fn handle_timeout(&mut self, now: Instant) {
        let State::Waiting { deadline, length } = self.state else {
            return;
        };
        if now < deadline {
            return;
        }
        let may_resend = matches!(self.op, Op::Receive { .. } | Op::Load { next: Some(_), .. });
        if may_resend && self.resends < self.policy.retries {
            self.resends += 1;
            self.stats.retries += 1;
            if let Op::Receive { last_sent, .. } = &self.op {
                self.out.clone_from(last_sent);
            }
            self.state = State::Transmit;
        } else {
            let attempts = self.resends + 1;
            self.finish(Event::TimedOut {
                attempts,
                timeout: length,
            });
        }
    }

    /// A datagram arrived; `from_peer` says whether it came from the file-control address.
    pub fn handle(&mut self, datagram: &[u8], from_peer: bool, _now: Instant) {
        if !matches!(self.state, State::Waiting { .. }) {
            self.stats.stale += 1;
            return;
        }
        if !from_peer {
            self.stats.foreign += 1;
            return;
        }
        let Ok((header, data)) = ReplyHeader::decode(datagram) else {
            self.stats.malformed += 1;
            return;
        };
        if header.division != Division::File || header.request_id != self.request_id {
            self.stats.stale += 1;
            return;
        }
        if let Err(refused) = check(&header) {
            self.finish(Event::Refused(refused));
            return;
        }
        match &self.op {
            Op::Receive { .. } => self.handle_block(header.block, data),
            Op::Load { blocks, next } => {
                let acked = match *next {
                    None => Some(0),
                    Some(i) if blocks[i].0 == header.block => Some(i + 1),
                    Some(_) => None,
                };
                match acked {
                    Some(i) => self.send_block(i),
                    // A repeated ACK of an earlier block: keep waiting for ours.
                    None => self.stats.stale += 1,
                }
            }
            Op::Delete => self.finish(Event::Done { data: Vec::new() }),
        }
    }

    /// Sends the load's block `i`, or ends the load when every block is ACKed.
    fn send_block(&mut self, i: usize) {
        let Op::Load { blocks, next } = &mut self.op else {
            return;
        };
        match blocks.get(i) {
            Some((_, packet)) => {
                self.out.clone_from(packet);
                *next = Some(i);
                self.resends = 0;
                self.state = State::Transmit;
            }
            None => self.finish(Event::Done { data: Vec::new() }),
        }
    }

    /// A controller data block of a list or save, status already checked.
    fn handle_block(&mut self, block: u32, part: &[u8]) {
        let Op::Receive { expect, .. } = self.op else {
            return;
        };
        let number = block & !LAST_BLOCK;
        let last = block & LAST_BLOCK != 0;
        // Bit 31 ends the transfer whatever the count: a one-block transfer may come as
        // 0x8000_0000 as well as 0x8000_0001 (§6.2).
        let zero_last = last && number == 0 && expect == 1;
        if number < expect && !zero_last {
            if last {
                let received = expect - 1;
                self.finish(Event::BadBlock(BlockError::LastTooEarly {
                    block,
                    received,
                }));
                return;
            }
            // A block already received: ACK it again, keep it once.
            self.stats.stale += 1;
            self.out = self.ack(block);
            self.state = State::Transmit;
            return;
        }
        if number != expect && !zero_last {
            let expected = expect;
            self.finish(Event::BadBlock(BlockError::Unexpected { block, expected }));
            return;
        }
        let ack = self.ack(block);
        let Op::Receive {
            expect,
            data,
            last_sent,
            renew_deadline,
            ..
        } = &mut self.op
        else {
            return;
        };
        data.extend_from_slice(part);
        if last {
            self.after_send = Some(Event::Done {
                data: std::mem::take(data),
            });
        } else {
            *expect += 1;
            *renew_deadline = true;
            last_sent.clone_from(&ack);
        }
        self.out = ack;
        self.resends = 0;
        self.state = State::Transmit;
    }

    /// The PC's ACK of controller block `block`.
    fn ack(&self, block: u32) -> Vec<u8> {
        file::pc_packet(self.service, self.request_id, block, &[])
            .expect("an ACK has no data, so it always encodes")
    }

    fn finish(&mut self, e: Event) {
        self.state = State::Done;
        self.event = Some(e);
    }

    /// The outcome, once the transfer has ended.
    pub fn poll_event(&mut self) -> Option<Event> {
        self.event.take()
    }
}

#[cfg(test)]
mod tests {
    //! Expected bytes are written out from docs/hses.md §2 and §6, not taken from the codec.
    use super::*;

    const SAVE: u8 = 0x16;
    const LOAD: u8 = 0x15;
    const DELETE: u8 = 0x09;

    fn policy() -> FilePolicy {
        FilePolicy {
            timeout: Duration::from_millis(100),
            retries: 2,
        }
    }

    /// The common header of §2.1: identifier, header size, data size, reserve, division 2, ACK,
    /// request ID, block, reserve.
    fn common(ack: u8, id: u8, block: u32, data_len: usize) -> Vec<u8> {
        let mut b = b"YERC".to_vec();
        b.extend_from_slice(&[0x20, 0x00]);
        b.extend_from_slice(&(data_len as u16).to_le_bytes());
        b.extend_from_slice(&[3, 2, ack, id]);
        b.extend_from_slice(&block.to_le_bytes());
        b.extend_from_slice(b"99999999");
        b
    }

    /// A PC packet (§2.2 sub-header: command 0, instance 0, attribute 0, the service).
    fn pc(ack: u8, id: u8, block: u32, service: u8, data: &[u8]) -> Vec<u8> {
        let mut b = common(ack, id, block, data.len());
        b.extend_from_slice(&[0, 0, 0, 0, 0, service, 0, 0]);
        b.extend_from_slice(data);
        b
    }

    /// A controller packet (§2.3 sub-header: service | 0x80, status, added-status size, added).
    fn ctl(id: u8, block: u32, service: u8, added: Option<u16>, data: &[u8]) -> Vec<u8> {
        let mut b = common(1, id, block, data.len());
        let (status, size, word) = match added {
            Some(a) => (0x1F, 1, a),
            None => (0, 0, 0),
        };
        b.extend_from_slice(&[service | 0x80, status, size, 0]);
        b.extend_from_slice(&word.to_le_bytes());
        b.extend_from_slice(&[0, 0]);
        b.extend_from_slice(data);
        b
    }

    fn sent(t: &mut Transfer, now: Instant) -> Option<Vec<u8>> {
        t.poll_transmit(now).map(<[u8]>::to_vec)
    }

    #[test]
    fn a_save_acks_every_block_with_its_number_and_ends_after_the_last_ack() {
        let t0 = Instant::now();
        let mut t = Transfer::receive(policy(), FileService::Save, 5, "A.JBI").unwrap();
        assert_eq!(sent(&mut t, t0), Some(pc(0, 5, 0, SAVE, b"A.JBI")));
        assert_eq!(sent(&mut t, t0), None, "one send, then a wait");
        t.handle(&ctl(5, 1, SAVE, None, b"ab"), true, t0);
        assert_eq!(sent(&mut t, t0), Some(pc(1, 5, 1, SAVE, b"")));
        t.handle(&ctl(5, 0x8000_0002, SAVE, None, b"cd"), true, t0);
        assert_eq!(t.poll_event(), None, "not before the last ACK is out");
        assert_eq!(sent(&mut t, t0), Some(pc(1, 5, 0x8000_0002, SAVE, b"")));
        assert_eq!(
            t.poll_event(),
            Some(Event::Done {
                data: b"abcd".to_vec()
            })
        );
        assert_eq!(t.poll_timeout(), None);
        assert_eq!(t.stats.sent, 3);
    }

    #[test]
    fn a_one_block_transfer_may_be_numbered_0x8000_0000() {
        let t0 = Instant::now();
        let mut t = Transfer::receive(policy(), FileService::List, 1, "*.JBI").unwrap();
        sent(&mut t, t0).unwrap();
        t.handle(&ctl(1, 0x8000_0000, 0x32, None, b"A.JBI\r\n"), true, t0);
        assert_eq!(sent(&mut t, t0), Some(pc(1, 1, 0x8000_0000, 0x32, b"")));
        assert!(matches!(t.poll_event(), Some(Event::Done { .. })));
    }

    #[test]
    fn a_lost_block_resends_the_last_ack_at_the_deadline_then_times_out() {
        let t0 = Instant::now();
        let mut t = Transfer::receive(policy(), FileService::Save, 9, "A.JBI").unwrap();
        sent(&mut t, t0).unwrap();
        t.handle(&ctl(9, 1, SAVE, None, b"x"), true, t0);
        let ack1 = pc(1, 9, 1, SAVE, b"");
        assert_eq!(sent(&mut t, t0), Some(ack1.clone()));
        let d = t.poll_timeout().unwrap();
        assert_eq!(d - t0, Duration::from_millis(100));
        t.handle_timeout(d - Duration::from_millis(1));
        assert_eq!(sent(&mut t, d), None, "not before the deadline");
        let mut now = d;
        for _ in 0..2 {
            t.handle_timeout(now);
            assert_eq!(sent(&mut t, now), Some(ack1.clone()), "the last ACK again");
            now = t.poll_timeout().unwrap();
        }
        t.handle_timeout(now);
        assert_eq!(sent(&mut t, now), None);
        assert_eq!(
            t.poll_event(),
            Some(Event::TimedOut {
                attempts: 3,
                timeout: Duration::from_millis(100)
            })
        );
        assert_eq!(t.stats.retries, 2);
    }

    #[test]
    fn a_lost_first_block_resends_the_request() {
        let t0 = Instant::now();
        let mut t = Transfer::receive(policy(), FileService::Save, 2, "B.JBI").unwrap();
        let request = sent(&mut t, t0).unwrap();
        let d = t.poll_timeout().unwrap();
        t.handle_timeout(d);
        assert_eq!(sent(&mut t, d), Some(request));
    }

    #[test]
    fn a_duplicate_block_is_acked_again_and_kept_once() {
        let t0 = Instant::now();
        let mut t = Transfer::receive(policy(), FileService::Save, 3, "A.JBI").unwrap();
        sent(&mut t, t0).unwrap();
        t.handle(&ctl(3, 1, SAVE, None, b"ab"), true, t0);
        sent(&mut t, t0).unwrap();
        t.handle(&ctl(3, 1, SAVE, None, b"ab"), true, t0);
        assert_eq!(sent(&mut t, t0), Some(pc(1, 3, 1, SAVE, b"")));
        t.handle(&ctl(3, 0x8000_0002, SAVE, None, b"c"), true, t0);
        sent(&mut t, t0).unwrap();
        assert_eq!(
            t.poll_event(),
            Some(Event::Done {
                data: b"abc".to_vec()
            })
        );
        assert_eq!(t.stats.stale, 1);
    }

    #[test]
    fn blocks_out_of_order_end_the_transfer() {
        let t0 = Instant::now();
        let mut skip = Transfer::receive(policy(), FileService::Save, 1, "A.JBI").unwrap();
        sent(&mut skip, t0).unwrap();
        skip.handle(&ctl(1, 2, SAVE, None, b"b"), true, t0);
        let Some(Event::BadBlock(e)) = skip.poll_event() else {
            panic!("expected a bad block");
        };
        assert_eq!(e.to_string(), "block 0x00000002; expected block 1");

        let mut early = Transfer::receive(policy(), FileService::Save, 1, "A.JBI").unwrap();
        sent(&mut early, t0).unwrap();
        for block in [1, 2] {
            early.handle(&ctl(1, block, SAVE, None, b"b"), true, t0);
            sent(&mut early, t0).unwrap();
        }
        early.handle(&ctl(1, 0x8000_0001, SAVE, None, b""), true, t0);
        let Some(Event::BadBlock(e)) = early.poll_event() else {
            panic!("expected a bad block");
        };
        assert_eq!(
            e.to_string(),
            "block 0x80000001 ends the transfer, but block 2 came before it"
        );
    }

    #[test]
    fn repeats_earn_no_time_past_the_blocks_allowance() {
        let t0 = Instant::now();
        let mut t = Transfer::receive(policy(), FileService::Save, 4, "A.JBI").unwrap();
        sent(&mut t, t0).unwrap();
        t.handle(&ctl(4, 1, SAVE, None, b"a"), true, t0);
        sent(&mut t, t0).unwrap();
        // Block 1 again every 90 ms: each repeat is ACKed, none moves the transfer on.
        let mut now = t0;
        let allowance = Duration::from_millis(300);
        while t.poll_event().is_none() {
            now += Duration::from_millis(90);
            assert!(now - t0 <= allowance + Duration::from_millis(90));
            t.handle(&ctl(4, 1, SAVE, None, b"a"), true, now);
            let _ = sent(&mut t, now);
        }
        assert!(now - t0 >= allowance);
        assert_eq!(t.stats.retries, 0);
    }

    #[test]
    fn foreign_malformed_and_other_id_datagrams_are_dropped() {
        let t0 = Instant::now();
        let mut t = Transfer::delete(policy(), 7, "A.JBI").unwrap();
        assert_eq!(sent(&mut t, t0), Some(pc(0, 7, 0, DELETE, b"A.JBI")));
        let reply = ctl(7, 0x8000_0000, DELETE, None, b"");
        t.handle(&reply, false, t0);
        t.handle(b"YERC", true, t0);
        t.handle(&ctl(8, 0x8000_0000, DELETE, None, b""), true, t0);
        assert_eq!(t.poll_event(), None);
        t.handle(&reply, true, t0);
        assert_eq!(t.poll_event(), Some(Event::Done { data: Vec::new() }));
        assert_eq!(
            (t.stats.foreign, t.stats.malformed, t.stats.stale),
            (1, 1, 1)
        );
    }

    #[test]
    fn a_load_sends_each_block_after_the_ack_of_the_one_before() {
        let t0 = Instant::now();
        let mut t = Transfer::load(policy(), 6, "J.JBI", b"abcde", 2).unwrap();
        assert_eq!(sent(&mut t, t0), Some(pc(0, 6, 0, LOAD, b"J.JBI")));
        t.handle(&ctl(6, 0, LOAD, None, b""), true, t0);
        assert_eq!(sent(&mut t, t0), Some(pc(1, 6, 1, LOAD, b"ab")));
        t.handle(&ctl(6, 1, LOAD, None, b""), true, t0);
        assert_eq!(sent(&mut t, t0), Some(pc(1, 6, 2, LOAD, b"cd")));
        // The ACK of block 2 is lost: block 2 goes again at the deadline.
        let d = t.poll_timeout().unwrap();
        t.handle_timeout(d);
        assert_eq!(sent(&mut t, d), Some(pc(1, 6, 2, LOAD, b"cd")));
        t.handle(&ctl(6, 1, LOAD, None, b""), true, d);
        assert_eq!(
            sent(&mut t, d),
            None,
            "a repeated ACK of block 1 is not ours"
        );
        t.handle(&ctl(6, 2, LOAD, None, b""), true, d);
        assert_eq!(sent(&mut t, d), Some(pc(1, 6, 0x8000_0003, LOAD, b"e")));
        assert_eq!(t.poll_event(), None, "not before the last block's ACK");
        t.handle(&ctl(6, 0x8000_0003, LOAD, None, b""), true, d);
        assert_eq!(t.poll_event(), Some(Event::Done { data: Vec::new() }));
        assert_eq!((t.stats.retries, t.stats.stale), (1, 1));
    }

    #[test]
    fn a_load_request_is_never_repeated_and_a_job_fault_is_refused() {
        let t0 = Instant::now();
        let mut lost = Transfer::load(policy(), 1, "J.JBI", b"x", 479).unwrap();
        sent(&mut lost, t0).unwrap();
        let d = lost.poll_timeout().unwrap();
        lost.handle_timeout(d);
        assert_eq!(sent(&mut lost, d), None);
        assert_eq!(
            lost.poll_event(),
            Some(Event::TimedOut {
                attempts: 1,
                timeout: Duration::from_millis(100)
            })
        );

        let mut fault = Transfer::load(policy(), 2, "J.JBI", b"x", 479).unwrap();
        sent(&mut fault, t0).unwrap();
        fault.handle(&ctl(2, 0, LOAD, None, b""), true, t0);
        assert_eq!(
            sent(&mut fault, t0),
            Some(pc(1, 2, 0x8000_0001, LOAD, b"x"))
        );
        fault.handle(&ctl(2, 0x8000_0001, LOAD, Some(0x4190), b""), true, t0);
        let Some(Event::Refused(r)) = fault.poll_event() else {
            panic!("expected a refusal");
        };
        assert_eq!((r.status, r.added), (0x1F, 0x4190));
    }
}
