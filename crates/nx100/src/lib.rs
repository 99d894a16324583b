//! Yaskawa Motoman **High-Speed Ethernet Server** (HSES, UDP ports 10040/10041), as documented for
//! the DX100 / FS100 / DX200 / YRC1000 family. The NX100 (the paper's controller) does not have HSES;
//! its older TCP "Ethernet Server" protocol is a separate, later piece of work. Nothing here claims
//! NX100 support.
//!
//! This crate is the codec only: no I/O. Every datagram is a 32-byte header plus 0–479 bytes of data,
//! little-endian. [`header`] encodes and decodes the header; [`command`] maps typed requests to
//! (command, instance, attribute, service, data) and back; [`reply`] decodes reply payloads. Decoding
//! never panics and never reads out of bounds: every malformed datagram is a [`CodecError`].
//!
//! Units cross the wire as integers and are converted to mm / degrees in [`units`] only.

pub mod client;
pub mod command;
pub mod emulator;
mod error;
pub mod file;
pub mod header;
pub mod reply;
pub mod units;

pub use command::Request;
pub use error::{added_status_meaning, status_meaning, CodecError};
pub use header::{Division, ReplyHeader, RequestHeader, HEADER_LEN, MAX_DATA};
