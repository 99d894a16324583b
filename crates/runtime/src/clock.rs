//! Clocks for the cyclic executive: simulated (instant, exact) and monotonic real time.

use std::time::{Duration, Instant};

/// What the clock says about the tick about to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TickInfo {
    /// Base tick index; time is `tick × period`.
    pub tick: u64,
    /// How late the tick started relative to its deadline (ns); always 0 for the simulated clock.
    pub lateness_ns: u64,
    /// Ticks skipped before this one because the loop fell behind (never run in a burst).
    pub skipped: u64,
}

/// Timing statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ClockStats {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that started more than one period late.
    pub overruns: u64,
    /// Ticks skipped to catch up.
    pub skipped: u64,
    /// Lateness percentiles (µs): p50, p90, p99, max.
    pub lateness_us: [f64; 4],
}

/// A source of ticks.
pub trait Clock {
    /// Base tick period in ns.
    fn period_ns(&self) -> u64;
    /// Waits (real clock) or returns at once (simulated) with the next tick to run.
    fn next_tick(&mut self) -> TickInfo;
    /// Statistics so far.
    fn stats(&self) -> ClockStats;
    /// Run time of `tick` in ns.
    fn time_ns(&self, tick: u64) -> u64 {
        tick * self.period_ns()
    }
}

/// Simulated time: `tick × period`, never wall time. Advances instantly.
#[derive(Debug, Clone)]
pub struct SimClock {
    period_ns: u64,
    next: u64,
}

impl SimClock {
    /// A clock starting at tick 0.
    pub fn new(period_ns: u64) -> Self {
        SimClock {
            period_ns: period_ns.max(1),
            next: 0,
        }
    }
}

impl Clock for SimClock {
    fn period_ns(&self) -> u64 {
        self.period_ns
    }
    fn next_tick(&mut self) -> TickInfo {
        let t = TickInfo {
            tick: self.next,
            ..TickInfo::default()
        };
        self.next += 1;
        t
    }
    fn stats(&self) -> ClockStats {
        ClockStats {
            ticks: self.next,
            ..ClockStats::default()
        }
    }
}

/// Lateness histogram: 1 µs bins up to 10 ms, then one overflow bin. Fixed size: no allocation
/// after construction.
const BINS: usize = 10_001;

/// Monotonic real time: sleeps until each deadline; when late by more than a period it skips the
/// missed ticks (counted) instead of running them in a burst.
#[derive(Debug, Clone)]
pub struct RealClock {
    period: Duration,
    start: Instant,
    next: u64,
    ticks: u64,
    overruns: u64,
    skipped: u64,
    max_late_ns: u64,
    hist: Box<[u32; BINS]>,
}

impl RealClock {
    /// A clock whose tick 0 is now.
    pub fn new(period_ns: u64) -> Self {
        RealClock {
            period: Duration::from_nanos(period_ns.max(1)),
            start: Instant::now(),
            next: 0,
            ticks: 0,
            overruns: 0,
            skipped: 0,
            max_late_ns: 0,
            hist: Box::new([0; BINS]),
        }
    }

    fn percentile_us(&self, q: f64) -> f64 {
        let total: u64 = self.hist.iter().map(|&c| c as u64).sum();
        if total == 0 {
            return 0.0;
        }
        let target = ((total as f64) * q).ceil().max(1.0) as u64;
        let mut acc = 0u64;
        for (i, &c) in self.hist.iter().enumerate() {
            acc += c as u64;
            if acc >= target {
                return i as f64;
            }
        }
        (BINS - 1) as f64
    }
}

impl Clock for RealClock {
    fn period_ns(&self) -> u64 {
        self.period.as_nanos() as u64
    }
    fn next_tick(&mut self) -> TickInfo {
        let period_ns = self.period_ns();
        let deadline = self.start + Duration::from_nanos(self.next.saturating_mul(period_ns));
        let now = Instant::now();
        if now < deadline {
            std::thread::sleep(deadline - now);
        }
        let woke = Instant::now();
        let late = woke.saturating_duration_since(deadline).as_nanos() as u64;
        let mut skipped = 0;
        if late > period_ns {
            self.overruns += 1;
            skipped = late / period_ns;
            self.skipped += skipped;
        }
        let tick = self.next + skipped;
        self.next = tick + 1;
        self.ticks += 1;
        self.max_late_ns = self.max_late_ns.max(late);
        let bin = ((late / 1000) as usize).min(BINS - 1);
        self.hist[bin] = self.hist[bin].saturating_add(1);
        TickInfo {
            tick,
            lateness_ns: late,
            skipped,
        }
    }
    fn stats(&self) -> ClockStats {
        ClockStats {
            ticks: self.ticks,
            overruns: self.overruns,
            skipped: self.skipped,
            lateness_us: [
                self.percentile_us(0.5),
                self.percentile_us(0.9),
                self.percentile_us(0.99),
                self.max_late_ns as f64 / 1000.0,
            ],
        }
    }
}
