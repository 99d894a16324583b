//! The `timing`, `telemetry` and `scene` tasks: how the ticks kept their deadlines, and where the
//! scene's bodies are.

use crate::cell::{Pose, Scene};
use crate::clock::TickInfo;
use crate::record::Record;

/// Late and skipped ticks so far.
#[derive(Debug)]
pub(super) struct Timing {
    period_ns: u64,
    overruns: u64,
    skipped: u64,
}

impl Timing {
    pub(super) fn new(period_ns: u64) -> Self {
        Timing {
            period_ns,
            overruns: 0,
            skipped: 0,
        }
    }

    /// A tick began: one that started more than a period late, or after skipped ticks, is an
    /// overrun.
    pub(super) fn on_tick(&mut self, t: &TickInfo) {
        if t.skipped > 0 || t.lateness_ns > self.period_ns {
            self.overruns += 1;
        }
        self.skipped += t.skipped;
    }

    /// The scheduler's record at tick `t` (`dropped`: records the sink has dropped).
    pub(super) fn record(&self, t: &TickInfo, dropped: u64) -> Record {
        Record::Scheduler {
            t_ns: t.tick * self.period_ns,
            lateness_ns: t.lateness_ns,
            overruns: self.overruns,
            skipped: self.skipped,
            dropped,
        }
    }
}

/// The bodies of the cell's scene the loop records.
#[derive(Debug, Default)]
pub(super) struct SceneBodies {
    count: usize,
}

impl SceneBodies {
    /// The bodies of `scene` the loop records: more than a record can number (a u16 index) are
    /// not shown.
    pub(super) fn new(scene: Option<&Scene>) -> Self {
        SceneBodies {
            count: scene.map_or(0, |s| s.bodies.len().min(u16::MAX as usize)),
        }
    }

    /// Each body's pose at `t_ns`, as `body_pose` gives it (a body without one is left out).
    pub(super) fn records(
        &self,
        t_ns: u64,
        body_pose: impl Fn(usize) -> Option<Pose>,
        mut record: impl FnMut(&Record),
    ) {
        for i in 0..self.count {
            if let Some(pose) = body_pose(i) {
                let body = u16::try_from(i).unwrap_or(u16::MAX);
                record(&Record::Body { t_ns, body, pose });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tick(tick: u64, lateness_ns: u64, skipped: u64) -> TickInfo {
        TickInfo {
            tick,
            lateness_ns,
            skipped,
        }
    }

    #[test]
    fn late_and_skipped_ticks_are_overruns() {
        let mut t = Timing::new(125_000);
        t.on_tick(&tick(0, 0, 0));
        t.on_tick(&tick(1, 125_000, 0)); // exactly one period late: on time
        t.on_tick(&tick(2, 125_001, 0));
        t.on_tick(&tick(5, 0, 2));
        let Record::Scheduler {
            t_ns,
            overruns,
            skipped,
            dropped,
            ..
        } = t.record(&tick(5, 0, 2), 7)
        else {
            panic!("not a scheduler record");
        };
        assert_eq!((t_ns, overruns, skipped, dropped), (625_000, 2, 2, 7));
    }

    #[test]
    fn bodies_without_a_pose_are_left_out() {
        let bodies = SceneBodies { count: 3 };
        let mut seen = Vec::new();
        bodies.records(
            10,
            |i| (i != 1).then(|| Pose::translation(i as f64, 0.0, 0.0)),
            |r| {
                if let Record::Body { body, pose, .. } = r {
                    seen.push((*body, pose.translation.x));
                }
            },
        );
        assert_eq!(seen, [(0, 0.0), (2, 2.0)]);
        assert_eq!(SceneBodies::new(None).count, 0);
    }
}
