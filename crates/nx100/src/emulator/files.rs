//! The file-control port of the emulated controller (docs/hses.md §6): list, save, load and
//! delete with the block/ACK exchange, one transfer per peer, silent peers timed out.

use super::*;

pub(super) enum Transfer {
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

impl Controller {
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

    pub(super) fn start_out(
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
    pub(super) fn out_blocks(data: &[u8], one_as_zero: bool) -> Vec<(u32, &[u8])> {
        let mut blocks = file::blocks(data, MAX_DATA);
        if one_as_zero && blocks.len() == 1 {
            blocks[0].0 = LAST_BLOCK;
        }
        blocks
    }

    pub(super) fn out_block(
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

    pub(super) fn file_continue(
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
    pub(super) fn expire_transfers(&mut self) {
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
}
