//! The command line: one module per area.

pub mod demo;
pub mod emulate;
pub mod experiment;
pub mod fuzzy;
pub mod live_demo;
pub mod paper;
pub mod plan;
pub mod report;
pub mod robot;
pub mod run;
pub mod run_job;
pub mod sensor;
pub mod tune;
