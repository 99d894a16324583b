//! The robot link to Yaskawa Motoman controllers over both of their remote protocols, side by
//! side, each with its codec, its socket-free state machines and its blocking client:
//! - [`hses`]: the **High-Speed Ethernet Server** (UDP ports 10040/10041) of the DX100 / FS100 /
//!   DX200 / YRC1000 family (`docs/hses.md`);
//! - [`es`]: the older TCP **Ethernet Server** (port 80) that the NX100 — the paper's controller,
//!   which has no HSES — offers and later controllers keep (`docs/nx100-ethernet-server.md`).
//!
//! Shared by both (features in `Cargo.toml`):
//! - [`url`]: a controller's address (`hses://`, `es://` or a bare host), socket-free;
//! - [`pose`]: base-frame poses in mm and degrees, as the live cell and the emulator use them;
//! - `client` (default feature): each protocol's blocking client (`hses::client`, `es::client`),
//!   `robot::Robot`, the one interface both implement, and `connect::connect`, which opens
//!   either from a URL;
//! - [`jbi`]: the INFORM job model — writer, validator and parser — for the planner that writes
//!   jobs and the emulator that loads and runs them;
//! - `emulator` (default feature): an emulated controller speaking both protocols, with a file
//!   store, INFORM job execution and a point robot; other robot models (an arm's kinematics, a
//!   plant) are handed in.
//!
//! Section references (`§n`) are to the protocol document of the module they appear in.

#[cfg(feature = "client")]
pub mod connect;
#[cfg(feature = "emulator")]
pub mod emulator;
pub mod es;
pub mod hses;
pub mod jbi;
#[cfg(feature = "client")]
pub mod latency;
pub mod pose;
#[cfg(feature = "client")]
pub mod robot;
pub mod url;
