//! The command line: one module per area.

pub mod fuzzy;
