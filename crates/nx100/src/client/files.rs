//! File control with the blocking client (docs/hses.md §6, §10 rule 8): list, save (download),
//! load (upload) and delete, with the block/ACK exchange and a deadline on every transfer.

use super::*;

impl Client {
    /// Receives a controller → PC transfer (list or save), ACKing every block.
    fn receive(&mut self, service: FileService, name: &str) -> Result<Vec<u8>, ClientError> {
        let what = format!("{service:?} {name}");
        let id = self.id();
        let request = file::request(service, id, name.as_bytes())?;
        let to = self.file;
        self.send(&request, to, &what)?;
        let mut data = Vec::new();
        let mut expect = 1u32;
        // What to send again when a block does not come: the request, then the last ACK.
        let mut last_sent = request;
        let mut resends = 0;
        // No transfer outlives its deadline, whatever the peer sends: each new block earns one
        // more block's allowance (the timeout × attempts), duplicates earn nothing.
        let allowance = self.cfg.file_timeout * (self.cfg.retries + 1);
        let mut deadline = Instant::now() + allowance;
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Err(ClientError::Timeout {
                    what,
                    peer: to,
                    attempts: resends + 1,
                    timeout_ms: allowance.as_millis() as u64,
                });
            }
            let timeout = self.cfg.file_timeout.min(deadline - now);
            let Some((h, d)) = self.await_reply(to, Division::File, id, timeout, &what)? else {
                if resends >= self.cfg.retries {
                    return Err(ClientError::Timeout {
                        what,
                        peer: to,
                        attempts: resends + 1,
                        timeout_ms: timeout.as_millis() as u64,
                    });
                }
                resends += 1;
                self.stats.retries += 1;
                let pkt = last_sent.clone();
                self.send(&pkt, to, &what)?;
                continue;
            };
            check(&h).map_err(|refused| ClientError::Refused {
                what: what.clone(),
                refused,
            })?;
            let number = h.block & !LAST_BLOCK;
            let last = h.block & LAST_BLOCK != 0;
            // Bit 31 ends the transfer whatever the count: a one-block transfer may come as
            // 0x8000_0000 as well as 0x8000_0001 (§6.2).
            let zero_last = last && number == 0 && expect == 1;
            if number < expect && !zero_last {
                if last {
                    return Err(ClientError::BadReply {
                        what,
                        detail: format!(
                            "block {:#010x} ends the transfer, but block {} came before it",
                            h.block,
                            expect - 1
                        ),
                    });
                }
                // A block we already have (duplicate): ACK it again, keep it once.
                self.stats.stale += 1;
                let ack = file::pc_packet(service, id, h.block, &[])?;
                self.send(&ack, to, &what)?;
                continue;
            }
            if number != expect && !zero_last {
                return Err(ClientError::BadReply {
                    what,
                    detail: format!("block {:#010x}; expected block {expect}", h.block),
                });
            }
            data.extend_from_slice(&d);
            let ack = file::pc_packet(service, id, h.block, &[])?;
            self.send(&ack, to, &what)?;
            if last {
                return Ok(data);
            }
            last_sent = ack;
            resends = 0;
            expect += 1;
            deadline = Instant::now() + allowance;
        }
    }

    /// File names matching `pattern` (`*.JBI` when empty), list blocks concatenated before
    /// splitting on CR LF.
    pub fn files(&mut self, pattern: &str) -> Result<Vec<String>, ClientError> {
        let p = if pattern.is_empty() { "*.JBI" } else { pattern };
        Ok(file::parse_list(&self.receive(FileService::List, p)?))
    }

    /// Downloads a file from the controller (file save, 0x16).
    pub fn download(&mut self, name: &str) -> Result<Vec<u8>, ClientError> {
        self.receive(FileService::Save, name)
    }

    /// Uploads a file to the controller (file load, 0x15). Success is reported only when the
    /// controller has ACKed the last block, i.e. after it parsed the job.
    pub fn upload(&mut self, name: &str, data: &[u8]) -> Result<(), ClientError> {
        let what = format!("upload {name}");
        if data.is_empty() {
            return Err(ClientError::Codec(CodecError::Encode {
                what: "file load",
                reason: format!("{name} is empty; the controller refuses empty files"),
            }));
        }
        let id = self.id();
        let to = self.file;
        let timeout = self.cfg.file_timeout;
        let request = file::request(FileService::Load, id, name.as_bytes())?;
        self.send(&request, to, &what)?;
        // The load request is not repeated: the first may have been executed (§10 rule 2).
        let (h, _) = self
            .await_reply(to, Division::File, id, timeout, &what)?
            .ok_or(ClientError::Timeout {
                what: what.clone(),
                peer: to,
                attempts: 1,
                timeout_ms: timeout.as_millis() as u64,
            })?;
        check(&h).map_err(|refused| ClientError::Refused {
            what: what.clone(),
            refused,
        })?;
        for (block, chunk) in file::blocks(data, self.cfg.chunk) {
            let pkt = file::pc_packet(FileService::Load, id, block, chunk)?;
            let mut resends = 0;
            loop {
                self.send(&pkt, to, &what)?;
                let deadline = Instant::now() + timeout;
                let mut acked = false;
                while let Some((h, _)) = self.await_reply(
                    to,
                    Division::File,
                    id,
                    deadline.saturating_duration_since(Instant::now()),
                    &what,
                )? {
                    check(&h).map_err(|refused| ClientError::Refused {
                        what: what.clone(),
                        refused,
                    })?;
                    if h.block == block {
                        acked = true;
                        break;
                    }
                    // A repeated ACK of an earlier block: keep waiting for ours.
                    self.stats.stale += 1;
                }
                if acked {
                    break;
                }
                // The controller stores a repeated block once (§9 rule 15), so resending is safe.
                if resends >= self.cfg.retries {
                    return Err(ClientError::Timeout {
                        what,
                        peer: to,
                        attempts: resends + 1,
                        timeout_ms: timeout.as_millis() as u64,
                    });
                }
                resends += 1;
                self.stats.retries += 1;
            }
        }
        Ok(())
    }

    /// Deletes a file (name sent without a NUL).
    pub fn delete(&mut self, name: &str) -> Result<(), ClientError> {
        let what = format!("delete {name}");
        let id = self.id();
        let to = self.file;
        let pkt = file::request(FileService::Delete, id, name.as_bytes())?;
        self.send(&pkt, to, &what)?;
        let timeout = self.cfg.file_timeout;
        let (h, _) = self
            .await_reply(to, Division::File, id, timeout, &what)?
            .ok_or(ClientError::Timeout {
                what: what.clone(),
                peer: to,
                attempts: 1,
                timeout_ms: timeout.as_millis() as u64,
            })?;
        check(&h).map_err(|refused| ClientError::Refused { what, refused })
    }
}
