//! The `sensor` task: the newest F/T sample recorded (every `record.raw_every`-th one) and, when
//! every component is finite, conditioned (gravity, tare, low-pass).

use nalgebra::UnitQuaternion;

use crate::cell::WrenchSample;
use crate::conditioning::Conditioner;
use crate::record::{Record, RecordSink};

/// The conditioner and the raw-record decimation.
pub(super) struct Sensor {
    conditioner: Conditioner,
    raw_every: u64,
    raw_seen: u64,
}

impl Sensor {
    pub(super) fn new(conditioner: Conditioner, raw_every: u32) -> Self {
        Sensor {
            conditioner,
            raw_every: u64::from(raw_every.max(1)),
            raw_seen: 0,
        }
    }

    /// One sample at `t_ns`: its raw record when due, then the conditioned wrench; `None` for a
    /// sample with a non-finite component, which never reaches the filter. `tool_rotation` (the
    /// sensor's orientation in the base frame, for gravity) is asked for finite samples only.
    pub(super) fn on_sample(
        &mut self,
        t_ns: u64,
        s: &WrenchSample,
        tool_rotation: impl FnOnce() -> UnitQuaternion<f64>,
        sink: &mut dyn RecordSink,
    ) -> Option<[f64; 6]> {
        if self.raw_seen.is_multiple_of(self.raw_every) {
            sink.record(&Record::RawWrench {
                t_ns,
                seq: s.seq,
                wrench: s.wrench,
            });
        }
        self.raw_seen += 1;
        if !s.wrench.iter().all(|v| v.is_finite()) {
            return None;
        }
        Some(self.conditioner.push(&s.wrench, &tool_rotation()))
    }

    /// The filtered wrench the controller and contact detection act on.
    pub(super) fn filtered(&self) -> [f64; 6] {
        self.conditioner.filtered()
    }

    /// The bias, once the tare is complete (`None` while taring).
    pub(super) fn tared(&self) -> Option<[f64; 6]> {
        (!self.conditioner.taring()).then(|| self.conditioner.bias())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::LoopConfig;
    use crate::record::MemoryLog;

    fn sensor(raw_every: u32, tare_samples: u32) -> Sensor {
        let mut cfg = LoopConfig::default();
        cfg.conditioning.tare_samples = tare_samples;
        cfg.conditioning.tool_mass_kg = 0.0;
        Sensor::new(cfg.conditioner(1.0 / cfg.dt_s()), raw_every)
    }

    fn sample(seq: u64, wrench: [f64; 6]) -> WrenchSample {
        WrenchSample {
            seq,
            t_ns: seq * 125_000,
            wrench,
        }
    }

    fn raw_seqs(log: &MemoryLog) -> Vec<u64> {
        log.records
            .iter()
            .filter_map(|r| match r {
                Record::RawWrench { seq, .. } => Some(*seq),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn every_nth_sample_is_recorded_raw() {
        let mut s = sensor(3, 0);
        let mut log = MemoryLog::new(true);
        for seq in 0..7 {
            s.on_sample(
                seq,
                &sample(seq, [1.0; 6]),
                UnitQuaternion::identity,
                &mut log,
            );
        }
        assert_eq!(raw_seqs(&log), [0, 3, 6]);
    }

    /// A NaN is recorded as it came (the log keeps what the sensor said) but never filtered: the
    /// filtered wrench stays what it was, and the orientation is not even asked for.
    #[test]
    fn a_non_finite_sample_is_recorded_and_not_conditioned() {
        let mut s = sensor(1, 0);
        let mut log = MemoryLog::new(true);
        let w = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0];
        for seq in 0..50 {
            assert!(s
                .on_sample(seq, &sample(seq, w), UnitQuaternion::identity, &mut log)
                .is_some());
        }
        let before = s.filtered();
        let nan = [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0];
        let asked = std::cell::Cell::new(false);
        let out = s.on_sample(
            50,
            &sample(50, nan),
            || {
                asked.set(true);
                UnitQuaternion::identity()
            },
            &mut log,
        );
        assert_eq!(out, None);
        assert!(!asked.get());
        assert_eq!(s.filtered(), before);
        assert_eq!(raw_seqs(&log).len(), 51);
    }

    /// The tare completes after its sample count and takes their mean as the bias (no tool mass:
    /// the bias is the sensor's offset itself).
    #[test]
    fn the_tare_ends_after_its_samples_with_their_mean() {
        let mut s = sensor(1, 10);
        let mut log = MemoryLog::new(false);
        let offset = [0.5, -1.0, 3.0, 0.01, 0.02, -0.03];
        for seq in 0..9 {
            s.on_sample(
                seq,
                &sample(seq, offset),
                UnitQuaternion::identity,
                &mut log,
            );
            assert_eq!(s.tared(), None, "after {} samples", seq + 1);
        }
        s.on_sample(9, &sample(9, offset), UnitQuaternion::identity, &mut log);
        let bias = s.tared().expect("tared after 10 samples");
        for (b, o) in bias.iter().zip(offset) {
            assert!((b - o).abs() < 1e-12, "{bias:?}");
        }
    }
}
