//! SIGINT/SIGTERM as a flag the loops poll, so a process stops the robot and finishes its log
//! before it exits.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::{Error, Result};

/// A flag set by SIGINT or SIGTERM.
#[derive(Debug, Clone)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A flag that only [`StopFlag::set`] sets (tests, embedding).
    pub fn new() -> StopFlag {
        StopFlag(Arc::new(AtomicBool::new(false)))
    }

    /// A flag set by SIGINT and SIGTERM from now on.
    pub fn on_signals() -> Result<StopFlag> {
        let flag = StopFlag::new();
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register(sig, flag.0.clone()).map_err(|e| Error::Invalid {
                what: format!("installing the handler of signal {sig}: {e}"),
                expected: "a process that may handle SIGINT/SIGTERM".into(),
            })?;
        }
        Ok(flag)
    }

    /// Whether a stop was asked for.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Asks for a stop.
    pub fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl Default for StopFlag {
    fn default() -> Self {
        StopFlag::new()
    }
}
