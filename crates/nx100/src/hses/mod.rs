//! The High-Speed Ethernet Server (HSES, UDP ports 10040/10041) of the DX100 / FS100 / DX200 /
//! YRC1000 family (`docs/hses.md`, cited as §n): its codec, its socket-free state machines and
//! its blocking client.
//!
//! - The codec, free of I/O: [`sizes`] and [`header`] (every datagram is a 32-byte header plus
//!   0–479 bytes of data, little-endian), [`command`] (typed robot-control requests to (command,
//!   instance, attribute, service, data) and back), [`reply`] (reply payloads and the status
//!   check), [`file`](mod@file) (file-control packets, block numbers, the list format), [`codes`] (the one
//!   table of added-status codes), [`error`] (codec errors and status meanings) and [`units`]
//!   (the wire units, converted to mm / degrees there only). Decoding never panics and never reads
//!   out of bounds: every malformed datagram is a [`error::CodecError`].
//! - The socket-free state machines, fed datagrams and `now` and asked what to send and when to
//!   wake: [`exchange`] (one request on the robot-control port) and [`transfer`] (one file-control
//!   operation: list, save, load or delete, with its blocks and ACKs).
//! - `client` (feature `client`): the blocking UDP client, an I/O shell around both machines.

#[cfg(feature = "client")]
pub mod client;
pub mod codes;
pub mod command;
pub mod error;
pub mod exchange;
pub mod file;
pub mod header;
pub mod reply;
pub mod sizes;
pub mod transfer;
pub mod units;
