//! The safety monitor: separate from the controller, watching every sample and command.
//!
//! Faults latch: once set they stay set for the rest of the run and the loop only ever commands a
//! stop. There is no method to clear a fault; a new run builds a new monitor. The first fault decides
//! the process exit code ([`crate::exit::for_fault`]).

/// Why the loop stopped. The discriminant is part of the exit code (10 + n); do not renumber.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
#[repr(u8)]
pub enum FaultCause {
    /// A force component above the hard limit (exit 11).
    ForceLimit = 1,
    /// A torque component above the hard limit (exit 12).
    TorqueLimit = 2,
    /// No new sensor sample for longer than the deadline (exit 13).
    SensorTimeout = 3,
    /// A sensor sample with NaN or ±∞ (exit 14).
    SensorNonFinite = 4,
    /// The force correction moved the TCP further from the CAD path than allowed (exit 15).
    Deviation = 5,
    /// A robot command was not acknowledged in time (exit 16).
    AckTimeout = 6,
    /// An unexpected contact on a transfer, with `collision.transfer = "stop"` (exit 17).
    Collision = 7,
}

impl FaultCause {
    /// All causes, in exit-code order.
    pub const ALL: [FaultCause; 7] = [
        FaultCause::ForceLimit,
        FaultCause::TorqueLimit,
        FaultCause::SensorTimeout,
        FaultCause::SensorNonFinite,
        FaultCause::Deviation,
        FaultCause::AckTimeout,
        FaultCause::Collision,
    ];

    /// Kebab-case name, as in logs and JSON.
    pub fn name(self) -> &'static str {
        crate::named::Named::name(self)
    }
}

crate::named_enum!(FaultCause, "fault", {
    ForceLimit => "force-limit",
    TorqueLimit => "torque-limit",
    SensorTimeout => "sensor-timeout",
    SensorNonFinite => "sensor-non-finite",
    Deviation => "deviation",
    AckTimeout => "ack-timeout",
    Collision => "collision",
});

/// One latched fault with the evidence that tripped it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Fault {
    /// The cause.
    pub cause: FaultCause,
    /// Base tick at which it tripped.
    pub tick: u64,
    /// The offending value (N, N·m, s, m, rad; NaN for a non-finite sample).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
    /// Wrench axis (0 = Fx … 5 = Mz) where that applies.
    pub axis: Option<u8>,
}

/// Hard limits the monitor enforces. Times are in base ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyLimits {
    /// Largest |F| component allowed (N).
    pub max_force_n: f64,
    /// Largest |M| component allowed (N·m).
    pub max_torque_nm: f64,
    /// Longest gap between new sensor samples (ticks).
    pub sensor_timeout_ticks: u64,
    /// Largest translation of the commanded TCP away from the nominal path point (m).
    pub max_deviation_m: f64,
    /// Largest rotation of the commanded TCP away from the nominal path orientation (rad).
    pub max_rotation_rad: f64,
    /// Longest time a robot command may stay unacknowledged (ticks).
    pub ack_timeout_ticks: u64,
}

/// The monitor. Feed it every sample, correction, command and acknowledgement.
#[derive(Debug, Clone)]
pub struct SafetyMonitor {
    limits: SafetyLimits,
    first: Option<Fault>,
    latched: [Option<Fault>; 7],
    last_sample_tick: u64,
    oldest_unacked: Option<(u64, u64)>,
    last_acked_seq: Option<u64>,
}

impl SafetyMonitor {
    /// A monitor with no faults; the sensor deadline starts counting at `start_tick`.
    pub fn new(limits: SafetyLimits, start_tick: u64) -> Self {
        SafetyMonitor {
            limits,
            first: None,
            latched: [None; 7],
            last_sample_tick: start_tick,
            oldest_unacked: None,
            last_acked_seq: None,
        }
    }

    /// The limits in force.
    pub fn limits(&self) -> &SafetyLimits {
        &self.limits
    }

    fn trip(&mut self, fault: Fault) {
        let slot = &mut self.latched[fault.cause as usize - 1];
        if slot.is_none() {
            *slot = Some(fault);
        }
        if self.first.is_none() {
            self.first = Some(fault);
        }
    }

    /// A raw sensor sample arrived (`Some`) or none is new this tick (`None`).
    pub fn on_sample(&mut self, tick: u64, raw: Option<&[f64; 6]>) {
        match raw {
            Some(w) => {
                self.last_sample_tick = tick;
                if let Some(axis) = w.iter().position(|v| !v.is_finite()) {
                    self.trip(Fault {
                        cause: FaultCause::SensorNonFinite,
                        tick,
                        value: w[axis],
                        limit: f64::MAX,
                        axis: Some(axis as u8),
                    });
                }
            }
            None => {
                let gap = tick.saturating_sub(self.last_sample_tick);
                if gap > self.limits.sensor_timeout_ticks {
                    self.trip(Fault {
                        cause: FaultCause::SensorTimeout,
                        tick,
                        value: gap as f64,
                        limit: self.limits.sensor_timeout_ticks as f64,
                        axis: None,
                    });
                }
            }
        }
    }

    /// The conditioned contact wrench (N, N·m) this tick.
    pub fn on_wrench(&mut self, tick: u64, wrench: &[f64; 6]) {
        for (axis, &v) in wrench.iter().enumerate() {
            let (cause, limit) = if axis < 3 {
                (FaultCause::ForceLimit, self.limits.max_force_n)
            } else {
                (FaultCause::TorqueLimit, self.limits.max_torque_nm)
            };
            if v.abs() > limit {
                self.trip(Fault {
                    cause,
                    tick,
                    value: v,
                    limit,
                    axis: Some(axis as u8),
                });
            }
        }
    }

    /// The commanded TCP differs from the nominal path point by `translation_m` and `rotation_rad`.
    pub fn on_deviation(&mut self, tick: u64, translation_m: f64, rotation_rad: f64) {
        let bad_t = !translation_m.is_finite() || translation_m > self.limits.max_deviation_m;
        let bad_r = !rotation_rad.is_finite() || rotation_rad > self.limits.max_rotation_rad;
        if bad_t || bad_r {
            let (value, limit) = if bad_t {
                (translation_m, self.limits.max_deviation_m)
            } else {
                (rotation_rad, self.limits.max_rotation_rad)
            };
            self.trip(Fault {
                cause: FaultCause::Deviation,
                tick,
                value,
                limit,
                axis: None,
            });
        }
    }

    /// A robot command with sequence number `seq` was sent at `tick`.
    pub fn on_command(&mut self, tick: u64, seq: u64) {
        if self.oldest_unacked.is_none() && self.last_acked_seq.is_none_or(|a| a < seq) {
            self.oldest_unacked = Some((seq, tick));
        }
    }

    /// The robot acknowledged every command up to `seq`.
    pub fn on_ack(&mut self, seq: u64) {
        self.last_acked_seq = Some(self.last_acked_seq.map_or(seq, |a| a.max(seq)));
        if let Some((s, _)) = self.oldest_unacked {
            if s <= seq {
                self.oldest_unacked = None;
            }
        }
    }

    /// The collision detector declared an unexpected contact, `beyond_n` more force than the motion
    /// explains (`limit_n`: the margin), on a transfer whose reaction is to stop.
    pub fn on_collision(&mut self, tick: u64, beyond_n: f64, limit_n: f64) {
        self.trip(Fault {
            cause: FaultCause::Collision,
            tick,
            value: beyond_n,
            limit: limit_n,
            axis: None,
        });
    }

    /// Checks the acknowledgement deadline at `tick` (call once per tick).
    pub fn check_ack(&mut self, tick: u64) {
        if let Some((_, sent)) = self.oldest_unacked {
            let waited = tick.saturating_sub(sent);
            if waited > self.limits.ack_timeout_ticks {
                self.trip(Fault {
                    cause: FaultCause::AckTimeout,
                    tick,
                    value: waited as f64,
                    limit: self.limits.ack_timeout_ticks as f64,
                    axis: None,
                });
            }
        }
    }

    /// True once any fault has latched.
    pub fn is_faulted(&self) -> bool {
        self.first.is_some()
    }

    /// The first fault, which decides the exit code.
    pub fn first_fault(&self) -> Option<Fault> {
        self.first
    }

    /// Every latched fault, one per cause, in cause order.
    pub fn faults(&self) -> impl Iterator<Item = Fault> + '_ {
        self.latched.iter().flatten().copied()
    }
}
