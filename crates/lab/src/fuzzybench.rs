//! The fuzzy-step workloads, defined once for `cargo bench -p cellctl-lab --bench fuzzy` and for
//! `cellctl fuzzy bench`, so both time the same code under the same names.
//!
//! Every workload steps a controller on the same repeating error signal (1024 samples that
//! sweep every rule cell, so neither the branch predictor nor the cache sees one path). What a
//! number includes:
//! - `fuzzy_pi_step_*`: one full single-axis controller step (`FuzzyPi::step`: finiteness check,
//!   de, scaling, inference, Δu and u limits, the returned `Step`);
//! - `infer_singleton`: the inference alone (`Flc::infer` on two normalised inputs);
//! - `reference_step_scatter`: the step as the crate computed it before the speed issue
//!   (max-aggregate into seven label slots, gather back), built on the public `Mamdani::fired`,
//!   so a run shows old against new on the same machine at the same moment;
//! - `pi_step`: the PI baseline's step;
//! - `wrench6_*`: `WrenchController::step` with all six axes selected, or one (Fz).

use std::hint::black_box;
use std::time::Instant;

use fuzzy_pi::{
    AxisConfig, AxisController, Controller, Defuzz, Flc, FuzzyPi, Gains, Limits, Mamdani, Pi, Step,
    WrenchController, AXES, TABLE_1,
};
use serde::Serialize;

/// Length of the error signal (a power of two: the index is a mask).
const SIGNAL_LEN: usize = 1024;

/// The error signal (N): two incommensurate sines, ±15 N, through every rule cell at the gains
/// below.
pub fn signal() -> Vec<f64> {
    (0..SIGNAL_LEN)
        .map(|k| 12.0 * ((k as f64) * 0.377).sin() + 3.0 * ((k as f64) * 2.1).cos())
        .collect()
}

/// K_P = K_I = 0.1 /N, K_X = 0.5 (checked when this compiles).
const GAINS: Gains = match Gains::new(0.1, 0.1, 0.5) {
    Ok(g) => g,
    Err(_) => panic!("the benchmark's gains are valid"),
};

/// |Δu| ≤ 0.5, |u| ≤ 20 (checked when this compiles).
const LIMITS: Limits = match Limits::symmetric(0.5, 20.0) {
    Ok(l) => l,
    Err(_) => panic!("the benchmark's limits are valid"),
};

/// One benchmarked operation: `step(k)` runs it once on signal sample `k`.
pub trait Workload {
    /// The name criterion and `cellctl fuzzy bench` print.
    const NAME: &'static str;
    /// One operation on sample `k & 1023`; the result goes to `black_box` by the caller.
    fn step(&mut self, k: usize) -> f64;
}

/// Something that is handed every workload in turn, each as its own type (so each is timed
/// monomorphised, with no indirect call in the loop).
pub trait Visit {
    /// Times or otherwise uses one workload.
    fn visit<W: Workload>(&mut self, w: W);
}

/// Hands every workload to `v`, in the order reports list them.
pub fn visit_all(v: &mut impl Visit) {
    let sig = signal();
    v.visit(FuzzyStep::<false>::new(&sig));
    v.visit(FuzzyStep::<true>::new(&sig));
    v.visit(Infer::new(&sig));
    v.visit(ReferenceScatter::new(&sig));
    v.visit(PiStep {
        ctl: Pi::new(GAINS, LIMITS),
        sig: sig.clone(),
    });
    v.visit(Wrench::<6>::new(&sig));
    v.visit(Wrench::<1>::new(&sig));
}

/// `FuzzyPi::step` with singleton (`CENTROID = false`) or centroid defuzzification.
#[derive(Debug)]
pub struct FuzzyStep<const CENTROID: bool = false> {
    ctl: FuzzyPi<Mamdani>,
    sig: Vec<f64>,
}

impl<const CENTROID: bool> FuzzyStep<CENTROID> {
    fn new(sig: &[f64]) -> Self {
        let defuzz = if CENTROID {
            Defuzz::Centroid
        } else {
            Defuzz::Singleton
        };
        FuzzyStep {
            ctl: FuzzyPi::new(Mamdani::new(TABLE_1, defuzz), GAINS, LIMITS),
            sig: sig.to_vec(),
        }
    }
}

impl<const CENTROID: bool> Workload for FuzzyStep<CENTROID> {
    const NAME: &'static str = if CENTROID {
        "fuzzy_pi_step_centroid"
    } else {
        "fuzzy_pi_step_singleton"
    };
    #[inline]
    fn step(&mut self, k: usize) -> f64 {
        step_u(self.ctl.step(black_box(self.sig[k & (SIGNAL_LEN - 1)])))
    }
}

#[inline]
fn step_u(s: Result<Step, fuzzy_pi::FuzzyError>) -> f64 {
    match black_box(s) {
        Ok(s) => s.u,
        Err(_) => f64::NAN,
    }
}

/// The inference alone, on the normalised inputs the step would give it.
#[derive(Debug)]
pub struct Infer {
    m: Mamdani,
    sig: Vec<f64>,
}

impl Infer {
    fn new(sig: &[f64]) -> Self {
        Infer {
            m: Mamdani::default(),
            sig: sig.to_vec(),
        }
    }
}

impl Workload for Infer {
    const NAME: &'static str = "infer_singleton";
    #[inline]
    fn step(&mut self, k: usize) -> f64 {
        let e = self.sig[k & (SIGNAL_LEN - 1)];
        let e_prev = self.sig[k.wrapping_sub(1) & (SIGNAL_LEN - 1)];
        self.m
            .infer(black_box(0.1 * e), black_box(0.1 * (e - e_prev)))
    }
}

/// The pre-speed-issue step, on the public `fired`.
#[derive(Debug)]
pub struct ReferenceScatter {
    m: Mamdani,
    g: Gains,
    l: Limits,
    e_prev: Option<f64>,
    u: f64,
    sig: Vec<f64>,
}

impl ReferenceScatter {
    fn new(sig: &[f64]) -> Self {
        ReferenceScatter {
            m: Mamdani::default(),
            g: GAINS,
            l: LIMITS,
            e_prev: None,
            u: 0.0,
            sig: sig.to_vec(),
        }
    }
}

impl Workload for ReferenceScatter {
    const NAME: &'static str = "reference_step_scatter";
    #[inline]
    fn step(&mut self, k: usize) -> f64 {
        let e = black_box(self.sig[k & (SIGNAL_LEN - 1)]);
        if !e.is_finite() {
            return f64::NAN;
        }
        let de = self.e_prev.map_or(0.0, |p| e - p);
        let fired = self.m.fired(self.g.ki * e, self.g.kp * de);
        let c = self.m.out.centres();
        let mut s = [0.0f64; 7];
        for &(o, w) in &fired {
            s[o] = if w > s[o] { w } else { s[o] };
        }
        let (mut num, mut den) = (0.0, 0.0);
        for &(o, _) in &fired {
            let w = s[o];
            s[o] = 0.0;
            num += w * c[o];
            den += w;
        }
        let y = if den > 0.0 { num / den } else { 0.0 };
        let du = (self.g.kx * y).max(-self.l.du_max()).min(self.l.du_max());
        let u = (self.u + du).max(self.l.u_min()).min(self.l.u_max());
        let step = Step {
            e,
            de,
            du: u - self.u,
            u,
        };
        self.u = u;
        self.e_prev = Some(e);
        black_box(step).u
    }
}

/// The PI baseline's step.
#[derive(Debug)]
pub struct PiStep {
    ctl: Pi,
    sig: Vec<f64>,
}

impl Workload for PiStep {
    const NAME: &'static str = "pi_step";
    #[inline]
    fn step(&mut self, k: usize) -> f64 {
        step_u(self.ctl.step(black_box(self.sig[k & (SIGNAL_LEN - 1)])))
    }
}

/// The 6-axis controller with all axes selected (`N = 6`) or Fz only (any other `N`).
#[derive(Debug)]
pub struct Wrench<const N: usize> {
    ctl: WrenchController,
    sig: Vec<f64>,
}

impl<const N: usize> Wrench<N> {
    fn new(sig: &[f64]) -> Self {
        let axis = |_| AxisController::FuzzyPi(FuzzyPi::new(Mamdani::default(), GAINS, LIMITS));
        let config = core::array::from_fn(|i| {
            if N == AXES || i == 2 {
                AxisConfig::hold(5.0, 0.1)
            } else {
                AxisConfig::OFF
            }
        });
        Wrench {
            ctl: WrenchController::new(core::array::from_fn(axis), config),
            sig: sig.to_vec(),
        }
    }
}

impl<const N: usize> Workload for Wrench<N> {
    const NAME: &'static str = if N == AXES {
        "wrench6_step_all_axes"
    } else {
        "wrench6_step_one_axis"
    };
    #[inline]
    fn step(&mut self, k: usize) -> f64 {
        wrench_step(&mut self.ctl, self.sig[k & (SIGNAL_LEN - 1)])
    }
}

#[inline]
fn wrench_step(ctl: &mut WrenchController, x: f64) -> f64 {
    let f = black_box([x, -x, 0.5 * x, 0.1 * x, -0.2 * x, x]);
    match black_box(ctl.step(&f)) {
        Ok(s) => s.correction[2],
        Err(_) => f64::NAN,
    }
}

/// One workload's timing.
#[derive(Debug, Clone, Serialize)]
pub struct Timing {
    /// The workload's name.
    pub name: &'static str,
    /// Median over the repeats, ns per operation.
    pub median_ns: f64,
    /// Fastest repeat, ns per operation.
    pub min_ns: f64,
}

/// Times every workload: `repeats` runs of `iters` operations each, one workload after the
/// other, in one process (so the ratios between them are from one moment of the machine).
pub fn run(iters: u64, repeats: usize) -> Vec<Timing> {
    struct Timer {
        iters: u64,
        repeats: usize,
        out: Vec<Timing>,
    }
    impl Visit for Timer {
        fn visit<W: Workload>(&mut self, mut w: W) {
            let mut per_op = Vec::with_capacity(self.repeats);
            for _ in 0..self.repeats.max(1) {
                let start = Instant::now();
                for k in 0..self.iters as usize {
                    black_box(w.step(k));
                }
                per_op.push(start.elapsed().as_nanos() as f64 / self.iters.max(1) as f64);
            }
            per_op.sort_by(f64::total_cmp);
            self.out.push(Timing {
                name: W::NAME,
                median_ns: per_op[per_op.len() / 2],
                min_ns: per_op[0],
            });
        }
    }
    let mut t = Timer {
        iters,
        repeats,
        out: Vec::new(),
    };
    visit_all(&mut t);
    t.out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every workload runs and produces numbers (the timing itself is for benchmarks, not tests).
    #[test]
    fn every_workload_runs() {
        let t = run(200, 1);
        let names: Vec<_> = t.iter().map(|t| t.name).collect();
        assert_eq!(
            names,
            [
                "fuzzy_pi_step_singleton",
                "fuzzy_pi_step_centroid",
                "infer_singleton",
                "reference_step_scatter",
                "pi_step",
                "wrench6_step_all_axes",
                "wrench6_step_one_axis"
            ]
        );
        assert!(t
            .iter()
            .all(|t| t.median_ns.is_finite() && t.median_ns > 0.0));
    }

    /// The reference workload computes what the crate's step computes (bit for bit).
    #[test]
    fn the_reference_step_is_the_crates_step() {
        let sig = signal();
        let mut fast = FuzzyStep::<false>::new(&sig);
        let mut reference = ReferenceScatter::new(&sig);
        for k in 0..3000 {
            assert_eq!(
                fast.step(k).to_bits(),
                reference.step(k).to_bits(),
                "sample {k}"
            );
        }
    }
}
