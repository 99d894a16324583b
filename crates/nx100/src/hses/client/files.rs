//! File control with the blocking client (docs/hses.md §6, §10 rule 8): list, save (download),
//! load (upload) and delete, each a [`Transfer`] driven over the client's socket.

use super::*;
use crate::hses::transfer::{self, FilePolicy, Transfer};

impl Client {
    fn file_policy(&self) -> FilePolicy {
        FilePolicy {
            timeout: self.cfg.file_timeout,
            retries: self.cfg.retries,
        }
    }

    /// The I/O shell around a transfer: send what it asks for, feed it what arrives on the socket
    /// and the passing of time, until it reports an outcome (the data of a list or save).
    fn run_transfer(&mut self, mut t: Transfer, what: &str) -> Result<Vec<u8>, ClientError> {
        let to = self.file;
        let outcome = loop {
            if let Some(packet) = t.poll_transmit(Instant::now()) {
                if let Err(e) = self.sock.send_to(packet, to) {
                    break Err(io_err(format!("{what}: sending to {to}"))(e));
                }
            }
            if let Some(e) = t.poll_event() {
                break Ok(e);
            }
            let Some(deadline) = t.poll_timeout() else {
                continue;
            };
            match self.receive_until(deadline) {
                Ok(Some((n, peer))) => t.handle(&self.rx[..n], peer == to, Instant::now()),
                Ok(None) => t.handle_timeout(Instant::now()),
                Err(e) => break Err(io_err(format!("{what}: receiving"))(e)),
            }
        };
        self.add_stats(&t.stats);
        match outcome? {
            transfer::Event::Done { data } => Ok(data),
            transfer::Event::TimedOut { attempts, timeout } => Err(ClientError::Timeout {
                what: what.to_string(),
                peer: to,
                attempts,
                timeout_ms: timeout.as_millis() as u64,
            }),
            transfer::Event::Refused(refused) => Err(ClientError::Refused {
                what: what.to_string(),
                refused,
            }),
            transfer::Event::BadBlock(b) => Err(ClientError::BadReply {
                what: what.to_string(),
                detail: b.to_string(),
            }),
        }
    }

    /// Receives a controller → PC transfer (list or save), ACKing every block.
    fn receive(&mut self, service: FileService, name: &str) -> Result<Vec<u8>, ClientError> {
        let what = format!("{service:?} {name}");
        let id = self.id();
        let t = Transfer::receive(self.file_policy(), service, id, name)?;
        self.run_transfer(t, &what)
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
        let t = Transfer::load(self.file_policy(), id, name, data, self.cfg.chunk)?;
        self.run_transfer(t, &what).map(|_| ())
    }

    /// Deletes a file (name sent without a NUL).
    pub fn delete(&mut self, name: &str) -> Result<(), ClientError> {
        let what = format!("delete {name}");
        let id = self.id();
        let t = Transfer::delete(self.file_policy(), id, name)?;
        self.run_transfer(t, &what).map(|_| ())
    }
}
