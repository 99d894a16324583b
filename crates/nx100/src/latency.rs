//! Round-trip timing for the clients' bench commands: warm up, time each request, report the
//! percentiles and the sustained rate; and the clients' shared wait for "running" to clear.

use std::time::{Duration, Instant};

/// Calls `running` every `poll` until it returns false (`Ok(true)`) or `timeout` has passed
/// (`Ok(false)`); its first error ends the wait.
pub(crate) fn wait_idle<E>(
    timeout: Duration,
    poll: Duration,
    mut running: impl FnMut() -> Result<bool, E>,
) -> Result<bool, E> {
    let deadline = Instant::now() + timeout;
    loop {
        if !running()? {
            return Ok(true);
        }
        if Instant::now() >= deadline {
            return Ok(false);
        }
        std::thread::sleep(poll);
    }
}

/// What [`measure`] timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latency {
    /// Requests timed.
    pub requests: usize,
    /// Median round trip (µs).
    pub p50_us: f64,
    /// 99th percentile (µs).
    pub p99_us: f64,
    /// Longest (µs).
    pub max_us: f64,
    /// Sustained requests per second.
    pub rate_per_s: f64,
}

/// Runs `one` up to 100 times (no more than `requests`) untimed: neighbour entries, caches, a
/// session to open.
pub fn warm_up<E>(requests: usize, one: &mut dyn FnMut() -> Result<(), E>) -> Result<(), E> {
    for _ in 0..requests.clamp(1, 100) {
        one()?;
    }
    Ok(())
}

/// Runs `one` `requests` (at least 1) times, timing each.
pub fn measure<E>(requests: usize, mut one: impl FnMut() -> Result<(), E>) -> Result<Latency, E> {
    let requests = requests.max(1);
    let mut us = Vec::with_capacity(requests);
    let start = Instant::now();
    for _ in 0..requests {
        let t = Instant::now();
        one()?;
        us.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let total = start.elapsed().as_secs_f64();
    us.sort_by(f64::total_cmp);
    let pct = |p: f64| us[((us.len() as f64 * p) as usize).min(us.len() - 1)];
    Ok(Latency {
        requests,
        p50_us: pct(0.50),
        p99_us: pct(0.99),
        max_us: us[us.len() - 1],
        rate_per_s: requests as f64 / total,
    })
}
