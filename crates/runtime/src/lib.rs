//! The cellctl runtime: what drives a cell, simulated or real, without knowing which.
//!
//! Data flows one way: nominal path ([`path`]) → each controller tick the force loop
//! ([`force_loop`]) adds the wrench controller's correction → [`cell::Cell`] (plant or robot) → F/T
//! sample → conditioning ([`conditioning`]) → controller. The safety monitor ([`safety`]) watches
//! every sample and command; the recorder ([`recorder`]) watches everything. [`job`] supervises a
//! job that the robot controller runs itself.
//!
//! This crate has no command line, no sockets, no shared memory and no physics: the cell, the
//! clock, the sensor and the robot are traits implemented above it.

#![forbid(unsafe_code)]

pub mod approach;
pub mod cell;
pub mod clock;
pub mod collision;
pub mod conditioning;
pub mod config;
pub mod error;
pub mod exit;
pub mod force_loop;
pub mod job;
pub mod metrics;
pub mod named;
pub mod path;
pub mod record;
#[cfg(feature = "mcap")]
pub mod recorder;
pub mod safety;
pub mod scheduler;
pub mod task;

pub use error::{Error, Result};
