//! cellctl: the runtime that wires the cell together — scheduler, force loop, safety monitor,
//! recorder, reports and plots.
//!
//! Data flows one way: nominal path ([`path`]) → each controller tick the force loop
//! ([`force_loop`]) adds the wrench controller's correction → [`cell::Cell`] (plant or robot) → F/T
//! sample → conditioning ([`conditioning`]) → controller. The safety monitor ([`safety`]) watches
//! every sample and command; the recorder ([`recorder`]) watches everything.

pub mod cell;
pub mod clock;
pub mod conditioning;
pub mod config;
pub mod error;
pub mod exit;
pub mod experiment;
pub mod force_loop;
pub mod livecell;
pub mod metrics;
pub mod netft;
pub mod path;
pub mod plantrobot;
pub mod plot;
pub mod record;
pub mod recorder;
pub mod report;
pub mod rt;
pub mod safety;
pub mod scenarios;
pub mod scheduler;
pub mod simcell;
pub mod stream;
pub mod surface;
pub mod testplant;
pub mod tune;

pub use error::{Error, Result};
