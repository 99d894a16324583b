//! The 32-byte HSES header (§2): common part, then the request or reply sub-header.

use crate::hses::error::CodecError;

pub use crate::hses::sizes::{HEADER_LEN, MAX_DATA};
const IDENT: [u8; 4] = *b"YERC";
const RESERVE2: [u8; 8] = *b"99999999";
/// Block number of a single (non-file) reply.
pub const SINGLE_REPLY_BLOCK: u32 = 0x8000_0000;

/// Processing division (offset 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Division {
    /// Robot control, port 10040.
    Robot = 1,
    /// File control, port 10041.
    File = 2,
}

/// A request header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RequestHeader {
    /// Division.
    pub division: Division,
    /// Request ID (echoed by the server).
    pub request_id: u8,
    /// Block number (0 for a request; file transfers use it, §6.2).
    pub block: u32,
    /// Command (0 in the file division).
    pub command: u16,
    /// Instance.
    pub instance: u16,
    /// Attribute.
    pub attribute: u8,
    /// Service.
    pub service: u8,
}

/// A reply header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReplyHeader {
    /// Division.
    pub division: Division,
    /// Request ID of the request answered.
    pub request_id: u8,
    /// Block number (0x8000_0000 for a single reply).
    pub block: u32,
    /// The request's service + 0x80.
    pub service: u8,
    /// Status (0 = success).
    pub status: u8,
    /// Added-status words (0, 1 or 2 of them).
    pub added: [Option<u16>; 2],
}

fn u16_at(b: &[u8], o: usize) -> u16 {
    u16::from_le_bytes([b[o], b[o + 1]])
}
fn u32_at(b: &[u8], o: usize) -> u32 {
    u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]])
}

/// Checks the common part (with the ACK byte a request (0) or reply (1) must carry) and returns
/// (division, request id, block, data).
fn common(b: &[u8], want_ack: Option<u8>) -> Result<(Division, u8, u8, u32, &[u8]), CodecError> {
    if b.len() < HEADER_LEN {
        return Err(CodecError::Short { len: b.len() });
    }
    let ident = [b[0], b[1], b[2], b[3]];
    if ident != IDENT {
        return Err(CodecError::Identifier { found: ident });
    }
    let hs = u16_at(b, 4);
    if hs as usize != HEADER_LEN {
        return Err(CodecError::HeaderSize { found: hs });
    }
    let ds = u16_at(b, 6);
    let actual = b.len() - HEADER_LEN;
    if ds as usize != actual || actual > MAX_DATA {
        return Err(CodecError::DataSize {
            declared: ds,
            actual,
        });
    }
    if b[8] != 3 {
        return Err(CodecError::Field {
            field: "reserve 1",
            offset: 8,
            value: b[8] as u32,
            expected: "always 3",
        });
    }
    let division = match b[9] {
        1 => Division::Robot,
        2 => Division::File,
        v => {
            return Err(CodecError::Field {
                field: "processing division",
                offset: 9,
                value: v as u32,
                expected: "1 (robot control) or 2 (file control)",
            })
        }
    };
    let ack = b[10];
    if ack > 1 || want_ack.is_some_and(|w| w != ack) {
        return Err(CodecError::Field {
            field: "ACK",
            offset: 10,
            value: ack as u32,
            expected: match want_ack {
                Some(0) => "0 in a request",
                Some(_) => "1 in a reply",
                None => "0 (request) or 1",
            },
        });
    }
    // reserve 2 (offset 16) is "99999999" by the spec; tolerated when different (lenient in what
    // we accept), never written differently.
    Ok((division, ack, b[11], u32_at(b, 12), &b[HEADER_LEN..]))
}

fn check_len(what: &'static str, data: &[u8]) -> Result<(), CodecError> {
    if data.len() > MAX_DATA {
        return Err(CodecError::Encode {
            what,
            reason: format!("{} data bytes; at most {MAX_DATA}", data.len()),
        });
    }
    Ok(())
}

fn put_common(
    out: &mut Vec<u8>,
    division: Division,
    ack: u8,
    request_id: u8,
    block: u32,
    data_len: usize,
) {
    out.extend_from_slice(&IDENT);
    out.extend_from_slice(&(HEADER_LEN as u16).to_le_bytes());
    out.extend_from_slice(&(data_len as u16).to_le_bytes());
    out.extend_from_slice(&[3, division as u8, ack, request_id]);
    out.extend_from_slice(&block.to_le_bytes());
    out.extend_from_slice(&RESERVE2);
}

impl RequestHeader {
    /// Writes the 32-byte header into `out` (cleared first) with data size 0; the caller appends
    /// the data and calls [`RequestHeader::set_data_len`]. No allocation once `out` has capacity.
    pub fn write_into(&self, out: &mut Vec<u8>) {
        out.clear();
        put_common(out, self.division, 0, self.request_id, self.block, 0);
        out.extend_from_slice(&self.command.to_le_bytes());
        out.extend_from_slice(&self.instance.to_le_bytes());
        out.extend_from_slice(&[self.attribute, self.service, 0, 0]);
    }

    /// Sets the data-size field of a datagram written by [`RequestHeader::write_into`] from its
    /// length; an error if the data part is longer than 479 bytes.
    pub fn set_data_len(out: &mut [u8]) -> Result<(), CodecError> {
        let n = out.len().saturating_sub(HEADER_LEN);
        if n > MAX_DATA {
            return Err(CodecError::Encode {
                what: "request",
                reason: format!("{n} data bytes; at most {MAX_DATA}"),
            });
        }
        out[6..8].copy_from_slice(&(n as u16).to_le_bytes());
        Ok(())
    }

    /// Encodes the header followed by `data` (at most 479 bytes).
    pub fn encode(&self, data: &[u8]) -> Result<Vec<u8>, CodecError> {
        check_len("request", data)?;
        let mut out = Vec::with_capacity(HEADER_LEN + data.len());
        put_common(
            &mut out,
            self.division,
            0,
            self.request_id,
            self.block,
            data.len(),
        );
        out.extend_from_slice(&self.command.to_le_bytes());
        out.extend_from_slice(&self.instance.to_le_bytes());
        out.extend_from_slice(&[self.attribute, self.service, 0, 0]);
        out.extend_from_slice(data);
        Ok(out)
    }

    /// Encodes a packet in the request layout with ACK = 1: the PC's data blocks and ACKs inside a
    /// file transfer (§6.2).
    pub fn encode_ack(&self, data: &[u8]) -> Result<Vec<u8>, CodecError> {
        let mut out = self.encode(data)?;
        out[10] = 1;
        Ok(out)
    }

    /// Decodes a request datagram (ACK = 0) into its header and data part.
    pub fn decode(b: &[u8]) -> Result<(RequestHeader, &[u8]), CodecError> {
        let (h, _, data) = Self::decode_any(b, Some(0))?;
        Ok((h, data))
    }

    /// Decodes a datagram in the request layout with ACK 0 or 1 (what a server receives on the
    /// file port): (header, ACK, data).
    pub fn decode_any(
        b: &[u8],
        want_ack: Option<u8>,
    ) -> Result<(RequestHeader, u8, &[u8]), CodecError> {
        let (division, ack, request_id, block, data) = common(b, want_ack)?;
        Ok((
            RequestHeader {
                division,
                request_id,
                block,
                command: u16_at(b, 24),
                instance: u16_at(b, 26),
                attribute: b[28],
                service: b[29],
            },
            ack,
            data,
        ))
    }
}

impl ReplyHeader {
    /// A success reply to `req`.
    pub fn ok(req: &RequestHeader) -> ReplyHeader {
        ReplyHeader {
            division: req.division,
            request_id: req.request_id,
            block: SINGLE_REPLY_BLOCK,
            service: req.service.wrapping_add(0x80),
            status: 0,
            added: [None, None],
        }
    }

    /// An error reply to `req` with status 0x1F and one added-status word.
    pub fn error(req: &RequestHeader, added: u16) -> ReplyHeader {
        ReplyHeader {
            status: 0x1F,
            added: [Some(added), None],
            ..ReplyHeader::ok(req)
        }
    }

    /// Encodes the reply header followed by `data`.
    pub fn encode(&self, data: &[u8]) -> Result<Vec<u8>, CodecError> {
        check_len("reply", data)?;
        let mut out = Vec::with_capacity(HEADER_LEN + data.len());
        put_common(
            &mut out,
            self.division,
            1,
            self.request_id,
            self.block,
            data.len(),
        );
        let n = self.added.iter().filter(|a| a.is_some()).count() as u8;
        out.extend_from_slice(&[self.service, self.status, n, 0]);
        out.extend_from_slice(&self.added[0].unwrap_or(0).to_le_bytes());
        out.extend_from_slice(&self.added[1].unwrap_or(0).to_le_bytes());
        out.extend_from_slice(data);
        Ok(out)
    }

    /// Decodes a reply datagram into its header and data part.
    pub fn decode(b: &[u8]) -> Result<(ReplyHeader, &[u8]), CodecError> {
        let (division, _, request_id, block, data) = common(b, Some(1))?;
        let n = b[26];
        if n > 2 {
            return Err(CodecError::Field {
                field: "added-status size",
                offset: 26,
                value: n as u32,
                expected: "0, 1 or 2",
            });
        }
        let w0 = u16_at(b, 28);
        let w1 = u16_at(b, 30);
        Ok((
            ReplyHeader {
                division,
                request_id,
                block,
                service: b[24],
                status: b[25],
                added: [(n >= 1).then_some(w0), (n >= 2).then_some(w1)],
            },
            data,
        ))
    }
}
