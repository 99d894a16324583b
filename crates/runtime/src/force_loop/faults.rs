//! The `safety` task's state: the safety monitor and which of its latched faults the log has.

use crate::record::Event;
use crate::safety::{Fault, SafetyMonitor};

/// The monitor and the faults logged so far.
pub(super) struct FaultWatch {
    monitor: SafetyMonitor,
    logged: usize,
}

impl FaultWatch {
    pub(super) fn new(monitor: SafetyMonitor) -> Self {
        FaultWatch { monitor, logged: 0 }
    }

    pub(super) fn monitor(&self) -> &SafetyMonitor {
        &self.monitor
    }

    pub(super) fn monitor_mut(&mut self) -> &mut SafetyMonitor {
        &mut self.monitor
    }

    /// A safety tick: the robot's acknowledgement (`acked`: the newest sequence number it has
    /// acknowledged), its deadline checked; each fault latched since the last tick as an event,
    /// in cause order, once.
    pub(super) fn on_tick(&mut self, tick: u64, acked: Option<u64>, mut event: impl FnMut(Event)) {
        if let Some(a) = acked {
            self.monitor.on_ack(a);
        }
        self.monitor.check_ack(tick);
        if self.monitor.faults().count() > self.logged {
            let faults: Vec<Fault> = self.monitor.faults().collect();
            for f in faults.iter().skip(self.logged) {
                event(Event::from(*f));
            }
            self.logged = faults.len();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::LoopConfig;

    fn watch() -> FaultWatch {
        let cfg = LoopConfig::default();
        FaultWatch::new(SafetyMonitor::new(
            cfg.safety_limits(f64::from(cfg.schedule.tick_us)),
            0,
        ))
    }

    #[test]
    fn each_fault_is_logged_once_when_first_seen() {
        let mut w = watch();
        let mut events = Vec::new();
        w.on_tick(0, None, |e| events.push(e));
        assert!(events.is_empty());
        let limit = w.monitor().limits().max_force_n;
        w.monitor_mut()
            .on_wrench(1, &[0.0, 0.0, 2.0 * limit, 0.0, 0.0, 0.0]);
        w.on_tick(1, None, |e| events.push(e));
        w.on_tick(2, None, |e| events.push(e));
        assert_eq!(events.len(), 1, "{events:?}");
        assert!(w.monitor().is_faulted());
    }

    /// A command the robot never acknowledges latches a fault once its deadline passes; one
    /// acknowledged in time does not.
    #[test]
    fn an_unacknowledged_command_is_a_fault_after_its_deadline() {
        let mut w = watch();
        let deadline = w.monitor().limits().ack_timeout_ticks;
        w.monitor_mut().on_command(0, 0);
        w.on_tick(deadline / 2, Some(0), |_| {});
        w.monitor_mut().on_command(deadline, 1);
        let mut events = Vec::new();
        for tick in deadline..=3 * deadline + 1 {
            w.on_tick(tick, None, |e| events.push(e));
        }
        assert_eq!(events.len(), 1, "{events:?}");
        assert!(w.monitor().is_faulted());
    }
}
