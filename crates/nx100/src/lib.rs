//! The robot link to Yaskawa Motoman controllers over both of their remote protocols: the
//! **High-Speed Ethernet Server** (HSES, UDP ports 10040/10041) of the DX100 / FS100 / DX200 /
//! YRC1000 family, and the older TCP **Ethernet Server** ([`es`], port 80) that the NX100 — the
//! paper's controller, which has no HSES — offers and later controllers keep.
//!
//! Layers, each behind the one before (features in `Cargo.toml`):
//! - the codec, always built and free of I/O: [`header`], [`command`], [`reply`], [`file`],
//!   [`units`], [`pose`]. Every datagram is a 32-byte header plus 0–479 bytes of data,
//!   little-endian. [`header`] encodes and decodes the header; [`command`] maps typed requests to
//!   (command, instance, attribute, service, data) and back; [`reply`] decodes reply payloads.
//!   Decoding never panics and never reads out of bounds: every malformed datagram is a
//!   [`CodecError`].
//! - [`es`]: the NX100's own "Ethernet Server" TCP text protocol — a socket-free codec (start
//!   request, banner, framing, typed commands, answers; `docs/nx100-ethernet-server.md`).
//! - [`exchange`]: the robot-port request/reply exchange as a socket-free state machine.
//! - `client` (default feature): the blocking UDP client over the codec, the Ethernet Server's
//!   blocking TCP client, and [`robot::Robot`], the one interface both implement.
//! - [`jbi`]: the INFORM job model — writer, validator and parser — for the planner that writes
//!   jobs and the emulator that loads and runs them.
//! - `emulator` (default feature): an emulated controller with a file store, INFORM job execution
//!   and a point robot; other robot models (an arm's kinematics, a plant) are handed in.
//!
//! Section references (`§n`) in this crate are to `docs/hses.md`, the facts it relies on (in
//! [`es`], to `docs/nx100-ethernet-server.md`).
//!
//! Units cross the wire as integers and are converted to mm / degrees in [`units`] only.

#[cfg(feature = "client")]
pub mod client;
pub mod codes;
pub mod command;
#[cfg(feature = "client")]
pub mod connect;
#[cfg(feature = "emulator")]
pub mod emulator;
mod error;
pub mod es;
#[cfg(feature = "client")]
pub mod es_client;
pub mod exchange;
pub mod file;
pub mod header;
pub mod jbi;
#[cfg(feature = "client")]
pub mod latency;
pub mod pose;
pub mod reply;
#[cfg(feature = "client")]
pub mod robot;
pub mod sizes;
pub mod units;
pub mod url;

pub use codes::added_status_meaning;
pub use command::Request;
pub use error::{status_meaning, CodecError};
pub use header::{Division, ReplyHeader, RequestHeader, HEADER_LEN, MAX_DATA};
