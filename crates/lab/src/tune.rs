//! Gain tuning by a documented sweep (the paper tuned by trial and error; we search a grid).
//!
//! For the chosen controller, K_P and K_I are swept over a log-spaced grid around the configured
//! values (factors 1/4 … 4), every point is run on the scenario, and the point with the lowest
//! cost wins:
//!
//! J = RMS error after contact (N) + 0.02 · overshoot (%) + 10 if it never settles + 1000 on a fault.
//!
//! K_X (fuzzy-PI output scaling) stays as configured.

use serde::Serialize;

use crate::experiment::{run_experiment, ExperimentResult, ExperimentSpec};
use crate::Result;
use cellctl_runtime::config::{ControllerKind, GainSet};

/// One grid point.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// K_P.
    pub kp: f64,
    /// K_I.
    pub ki: f64,
    /// Cost J.
    pub cost: f64,
    /// Overshoot (%).
    pub overshoot_pct: Option<f64>,
    /// Settling time (s).
    pub settling_time_s: Option<f64>,
    /// RMS error (N).
    pub rms_error_n: Option<f64>,
    /// Faults.
    pub faults: Vec<&'static str>,
}

/// The cost of one run.
pub fn cost(r: &ExperimentResult) -> f64 {
    let fault = if r.faults.is_empty() { 0.0 } else { 1000.0 };
    let unsettled = if r.settling_time_s.is_none() {
        10.0
    } else {
        0.0
    };
    r.rms_error_n.unwrap_or(100.0) + 0.02 * r.overshoot_pct.unwrap_or(0.0) + unsettled + fault
}

/// The force-axis gains `spec` uses for its controller.
pub fn force_gains(spec: &ExperimentSpec) -> GainSet {
    match spec.controller {
        ControllerKind::FuzzyPi => spec.config.controller.fuzzy_pi.force,
        ControllerKind::Pi => spec.config.controller.pi.force,
    }
}

/// `spec` with the force-axis K_P, K_I replaced.
pub fn with_force_gains(spec: &ExperimentSpec, kp: f64, ki: f64) -> ExperimentSpec {
    let mut s = spec.clone();
    let g = match s.controller {
        ControllerKind::FuzzyPi => &mut s.config.controller.fuzzy_pi.force,
        ControllerKind::Pi => &mut s.config.controller.pi.force,
    };
    g.kp = kp;
    g.ki = ki;
    s
}

/// Log-spaced factors 1/4 … 4 with `n` points (n ≥ 2).
pub fn factors(n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| 4f64.powf(-1.0 + 2.0 * i as f64 / (n - 1) as f64))
        .collect()
}

/// Runs the `n × n` grid on `threads` worker threads; results in grid order (K_P major).
pub fn sweep(spec: &ExperimentSpec, n: usize, threads: usize) -> Result<Vec<SweepPoint>> {
    let base = force_gains(spec);
    let f = factors(n);
    let grid: Vec<(f64, f64)> = f
        .iter()
        .flat_map(|&a| f.iter().map(move |&b| (base.kp * a, base.ki * b)))
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut slots: Vec<Option<Result<SweepPoint>>> = (0..grid.len()).map(|_| None).collect();
    let results = std::sync::Mutex::new(&mut slots);
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(kp, ki)) = grid.get(i) else { break };
                let r = run_experiment(&with_force_gains(spec, kp, ki), None).map(|r| SweepPoint {
                    kp,
                    ki,
                    cost: cost(&r),
                    overshoot_pct: r.overshoot_pct,
                    settling_time_s: r.settling_time_s,
                    rms_error_n: r.rms_error_n,
                    faults: r.faults.clone(),
                });
                if let Ok(mut g) = results.lock() {
                    g[i] = Some(r);
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|s| {
            s.unwrap_or_else(|| {
                Err(crate::Error::Value {
                    field: "sweep point",
                    value: "a worker that ended without a result".into(),
                    expected: "every worker to report",
                })
            })
        })
        .collect()
}

/// The lowest-cost point.
pub fn best(points: &[SweepPoint]) -> Option<&SweepPoint> {
    points.iter().min_by(|a, b| a.cost.total_cmp(&b.cost))
}
