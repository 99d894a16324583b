//! Experiments on the simulated cell: the paper's scenarios as rapier scenes with their CAD paths
//! ([`scenarios`]), a simple spring plant for testing the loop ([`testplant`]), the rapier plant as
//! the runtime's cell ([`simcell`]) and as an emulated controller's robot ([`plantrobot`]), whole
//! runs with their metrics ([`experiment`]), the gain sweep ([`tune`]), control surfaces
//! ([`surface`]), reports and plots of recorded runs ([`report`], [`plot`]).

#![forbid(unsafe_code)]

pub mod bench;
pub mod calibrate;
pub mod collision;
pub mod demo;
pub mod error;
pub mod experiment;
pub mod fastplant;
pub mod fuzzybench;
pub mod link;
pub mod paper;
pub mod plantrobot;
pub mod plot;
pub mod report;
pub mod scenarios;
pub mod simcell;
pub mod surface;
pub mod testplant;
pub mod trial;
pub mod tune;
pub mod view;

pub use error::{Error, Result};
