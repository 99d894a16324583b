//! The live cell's I/O, around the runtime: the F/T stream between processes ([`stream`]), the
//! sources a sensor driver publishes from ([`source`]: the emulator's plant, an ATI Net F/T
//! ([`netft`]), a recorded run, a synthetic signal), the robot over HSES and the stream as the
//! runtime's cell ([`livecell`]), the controller process's runs ([`run`]: the force loop on the
//! real clock, or a job the controller executes under F/T supervision), real-time hygiene ([`rt`])
//! and the stop signals ([`signals`]).
//!
//! Every `unsafe` block of the project is in this crate (the real-time system calls in [`rt`], the
//! shared-memory sample type in [`stream`]).

pub mod error;
pub mod link;
pub mod livecell;
pub mod netft;
pub mod probe;
pub mod rt;
pub mod run;
pub mod signals;
pub mod source;
pub mod stream;
pub mod view;

pub use error::{Error, Result};
