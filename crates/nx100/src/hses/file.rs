//! File control (division 2, port 10041, §6): requests, the block/ACK packets of a transfer, block
//! numbering and the list format. No I/O; the client and the emulator drive the exchange.

use crate::hses::error::CodecError;
use crate::hses::header::{Division, ReplyHeader, RequestHeader, SINGLE_REPLY_BLOCK};
use crate::hses::sizes::MAX_DATA;

/// Bit 31 of the block number marks the last block of a transfer.
pub const LAST_BLOCK: u32 = 0x8000_0000;

/// A file-control operation (the service byte, §6.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FileService {
    /// 0x09 delete.
    Delete = 0x09,
    /// 0x15 load (PC → controller).
    Load = 0x15,
    /// 0x16 save (controller → PC).
    Save = 0x16,
    /// 0x32 list.
    List = 0x32,
}

impl FileService {
    /// From the service byte.
    pub fn from_byte(b: u8) -> Option<FileService> {
        [
            FileService::Delete,
            FileService::Load,
            FileService::Save,
            FileService::List,
        ]
        .into_iter()
        .find(|s| *s as u8 == b)
    }
}

fn header(service: FileService, request_id: u8, block: u32) -> RequestHeader {
    RequestHeader {
        division: Division::File,
        request_id,
        block,
        command: 0,
        instance: 0,
        attribute: 0,
        service: service as u8,
    }
}

/// The request that opens an operation: a file name (or list pattern), sent without a NUL.
pub fn request(service: FileService, request_id: u8, name: &[u8]) -> Result<Vec<u8>, CodecError> {
    if name.contains(&0) {
        return Err(CodecError::Encode {
            what: "file name",
            reason: "contains a NUL byte (the controller answers E49D)".into(),
        });
    }
    if name.is_empty() && service != FileService::List {
        return Err(CodecError::Encode {
            what: "file name",
            reason: "empty".into(),
        });
    }
    header(service, request_id, 0).encode(name)
}

/// A PC packet inside a transfer (ACK = 1, request layout): a load data block, or the ACK of a
/// controller data block (no data).
pub fn pc_packet(
    service: FileService,
    request_id: u8,
    block: u32,
    data: &[u8],
) -> Result<Vec<u8>, CodecError> {
    header(service, request_id, block).encode_ack(data)
}

/// A controller packet (reply layout): a data block, an ACK, or an error (status 0x1F + code).
pub fn controller_packet(
    service: u8,
    request_id: u8,
    block: u32,
    added: Option<u16>,
    data: &[u8],
) -> Result<Vec<u8>, CodecError> {
    ReplyHeader {
        division: Division::File,
        request_id,
        block,
        service: service | 0x80,
        status: if added.is_some() { 0x1F } else { 0 },
        added: [added, None],
    }
    .encode(data)
}

/// The delete reply's block number (as any single reply).
pub const DELETE_REPLY_BLOCK: u32 = SINGLE_REPLY_BLOCK;

/// Splits `data` into blocks of at most `chunk` bytes (1..=479), numbered 1, 2, … with bit 31 on
/// the last (a one-block file is `0x8000_0001`). Empty data gives one empty last block.
pub fn blocks(data: &[u8], chunk: usize) -> Vec<(u32, &[u8])> {
    let chunk = chunk.clamp(1, MAX_DATA);
    let mut out: Vec<(u32, &[u8])> = data
        .chunks(chunk)
        .enumerate()
        .map(|(i, c)| (i as u32 + 1, c))
        .collect();
    if out.is_empty() {
        out.push((1, &data[..0]));
    }
    if let Some(last) = out.last_mut() {
        last.0 |= LAST_BLOCK;
    }
    out
}

/// Splits a list reply (names each followed by CR LF, concatenated over all blocks) into names.
pub fn parse_list(data: &[u8]) -> Vec<String> {
    String::from_utf8_lossy(data)
        .split("\r\n")
        .flat_map(|l| l.split('\n'))
        .map(|l| l.trim_end_matches('\r').trim().to_string())
        .filter(|l| !l.is_empty())
        .collect()
}
