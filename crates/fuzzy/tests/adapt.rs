//! The stiffness estimator, the gain schedule and the oscillation guard against synthetic plants
//! whose answers are known in closed form.

use fuzzy_pi::{Controller, GainSchedule, Gains, Limits, OscillationGuard, Pi, StiffnessEstimator};

/// A small deterministic Gaussian source (xorshift + Box–Muller), independent of the crates under test.
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

#[test]
fn stiffness_within_ten_percent_after_50_ms_from_1e3_to_1e6() {
    for k_n_per_m in [1e3, 1e4, 1e5, 1e6] {
        let k = k_n_per_m * 1e-3; // N/mm
                                  // The prior is the stiffest contact expected, two decades off for the soft ones.
        let mut est = StiffnessEstimator::new(0.995, 1000.0);
        let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
        // 1 kHz samples; the force ramps from touch to 5 N in 50 ms, with 0.02 N sensor noise
        // and a 0.3 N offset (the touch is never exactly at x = 0).
        for i in 0..=50 {
            let x = 5.0 / k * (i as f64 / 50.0);
            let f = k * x + 0.3 + 0.02 * noise.gaussian();
            est.update(x, f);
        }
        let k_hat = est.estimate(1.0, 10).expect("force span 5 N");
        assert!(
            (k_hat / k - 1.0).abs() < 0.10,
            "k = {k_n_per_m} N/m: k̂ = {} N/m",
            k_hat * 1e3
        );
    }
}

#[test]
fn no_estimate_without_excitation() {
    let mut est = StiffnessEstimator::new(0.99, 5.0);
    for _ in 0..100 {
        est.update(0.0, 0.2);
    }
    assert_eq!(est.estimate(0.5, 10), None);
    est.update(f64::NAN, 1.0);
    assert_eq!(est.samples(), 100);
}

/// An integrating force loop without delay: f_k = k·u_{k−1}, a PI at step gain g.
fn run_loop(ctrl: &mut Pi, guard: Option<&mut OscillationGuard>, k: f64, steps: usize) -> Vec<f64> {
    let mut errors = Vec::with_capacity(steps);
    let base = Gains::new(0.0, 2.3 / k, 0.0).unwrap();
    let mut guard = guard;
    let mut f = 0.0;
    for _ in 0..steps {
        let e = 5.0 - f;
        errors.push(e);
        if let Some(g) = guard.as_deref_mut() {
            if let Some(factor) = g.update(e) {
                ctrl.set_gains(Gains::new(0.0, base.ki * factor, 0.0).unwrap());
            }
        }
        let s = ctrl.step(e).unwrap();
        f = k * s.u;
    }
    errors
}

#[test]
fn guard_damps_a_forced_oscillation_and_reports_it() {
    let k = 2.0; // N/mm
    let limits = Limits::symmetric(100.0, 1000.0).unwrap();
    // g·k = 2.3 > 2: the loop alone diverges, alternating in sign every step.
    let mut alone = Pi::new(Gains::new(0.0, 2.3 / k, 0.0).unwrap(), limits);
    let e = run_loop(&mut alone, None, k, 40);
    assert!(
        e[39].abs() > 10.0 * e[1].abs(),
        "the unguarded loop grows: {e:?}"
    );

    let mut guarded = Pi::new(Gains::new(0.0, 2.3 / k, 0.0).unwrap(), limits);
    let mut guard = OscillationGuard::new(0.25, 20, 4, 1.0 / 16.0);
    let e = run_loop(&mut guarded, Some(&mut guard), k, 200);
    assert!(guard.factor() < 1.0, "the guard backed off");
    assert!(
        e[150..].iter().all(|v| v.abs() < 0.05),
        "settled after the back-off: {:?}",
        &e[150..160]
    );
}

#[test]
fn guard_leaves_a_damped_response_alone() {
    let k = 2.0;
    let limits = Limits::symmetric(100.0, 1000.0).unwrap();
    // g·k = 0.5: no overshoot at all.
    let mut c = Pi::new(Gains::new(0.0, 0.5 / k, 0.0).unwrap(), limits);
    let mut guard = OscillationGuard::new(0.25, 20, 4, 1.0 / 16.0);
    let mut f = 0.0;
    for _ in 0..200 {
        let e = 5.0 - f;
        assert_eq!(guard.update(e), None);
        f = k * c.step(e).unwrap().u;
    }
    assert_eq!(guard.factor(), 1.0);
}

#[test]
fn scheduled_gain_settles_a_delayed_loop_at_every_stiffness() {
    // Streaming link: 1 ms steps, a 20 ms pure delay between command and force.
    let sched = GainSchedule {
        phase_margin_rad: 60f64.to_radians(),
        max_step_gain: 0.5,
    };
    let limits = Limits::symmetric(100.0, 1000.0).unwrap();
    for k in [1.0, 10.0, 100.0, 1000.0] {
        let g = sched.step_gain(k, 1e-3, 0.020);
        let mut c = Pi::new(Gains::new(0.0, g, 0.0).unwrap(), limits);
        let mut queue = std::collections::VecDeque::from(vec![0.0; 20]);
        let mut peak: f64 = 0.0;
        let mut last = 0.0;
        for _ in 0..2000 {
            let f = k * queue.pop_front().unwrap();
            peak = peak.max(f);
            last = f;
            queue.push_back(c.step(5.0 - f).unwrap().u);
        }
        assert!((last - 5.0).abs() < 0.01, "k {k}: {last}");
        // 60° of margin: a small overshoot, far from ringing.
        assert!(peak < 5.0 * 1.15, "k {k}: peak {peak}");
    }
}
