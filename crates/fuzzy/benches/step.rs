//! One controller step: fuzzy-PI (singleton, centroid), PI, and the 6-axis wrench controller.
//! Run with `cargo bench -p fuzzy-pi`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fuzzy_pi::*;

/// A repeating error signal that sweeps every rule region, so the branch predictor cannot learn one path.
fn signal() -> Vec<f64> {
    (0..1024)
        .map(|k| 12.0 * ((k as f64) * 0.377).sin() + 3.0 * ((k as f64) * 2.1).cos())
        .collect()
}

fn bench_steps(c: &mut Criterion) {
    let gains = Gains::new(0.1, 0.1, 0.5).unwrap();
    let limits = Limits::symmetric(0.5, 20.0).unwrap();
    let sig = signal();

    for (name, defuzz) in [
        ("fuzzy_pi_step_singleton", Defuzz::Singleton),
        ("fuzzy_pi_step_centroid", Defuzz::Centroid),
    ] {
        let mut ctl = FuzzyPi::new(Mamdani::new(TABLE_1, defuzz), gains, limits);
        let mut k = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) & 1023;
                black_box(ctl.step(black_box(sig[k])))
            })
        });
    }

    // The step as the crate computed it before the speed issue (scatter the four strengths into
    // seven slots, gather them back), on the public `fired`: the A/B reference in the same run.
    let m = Mamdani::default();
    let mut prev: Option<f64> = None;
    let mut u = 0.0f64;
    let mut k = 0usize;
    c.bench_function("reference_step_scatter", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            let e = black_box(sig[k]);
            if !e.is_finite() {
                return black_box(None);
            }
            let de = prev.map_or(0.0, |p| e - p);
            let r = m.fired(gains.ki * e, gains.kp * de);
            let cs = m.out.centres();
            let mut s = [0.0f64; 7];
            for &(o, w) in &r {
                s[o] = if w > s[o] { w } else { s[o] };
            }
            let (mut num, mut den) = (0.0, 0.0);
            for &(o, _) in &r {
                let w = s[o];
                s[o] = 0.0;
                num += w * cs[o];
                den += w;
            }
            let y = if den > 0.0 { num / den } else { 0.0 };
            let du = (gains.kx * y).max(-limits.du_max()).min(limits.du_max());
            let u_new = (u + du).max(limits.u_min()).min(limits.u_max());
            let step = Step {
                e,
                de,
                du: u_new - u,
                u: u_new,
            };
            u = u_new;
            prev = Some(e);
            black_box(Some(step))
        })
    });

    let mut pi = Pi::new(gains, limits);
    let mut k = 0usize;
    c.bench_function("pi_step", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(pi.step(black_box(sig[k])))
        })
    });

    let axis = |_| AxisController::FuzzyPi(FuzzyPi::new(Mamdani::default(), gains, limits));
    let mut wrench = WrenchController::new(
        core::array::from_fn(axis),
        [AxisConfig::hold(5.0, 0.1); AXES],
    );
    let mut k = 0usize;
    c.bench_function("wrench6_step_singleton", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            let x = sig[k];
            black_box(wrench.step(black_box(&[x, -x, 0.5 * x, 0.1 * x, -0.2 * x, x])))
        })
    });
}

criterion_group!(benches, bench_steps);
criterion_main!(benches, parts);
fn bench_parts(c: &mut Criterion) {
    let sig = signal();
    let m = Mamdani::default();
    let mut k = 0usize;
    c.bench_function("part_infer_singleton", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(m.infer(
                black_box(sig[k] * 0.08),
                black_box(sig[(k + 7) & 1023] * 0.08),
            ))
        })
    });
    c.bench_function("part_fired", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(m.fired(
                black_box(sig[k] * 0.08),
                black_box(sig[(k + 7) & 1023] * 0.08),
            ))
        })
    });
    c.bench_function("part_fuzzify", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            black_box(UNIFORM.fuzzify(black_box(sig[k] * 0.08)))
        })
    });
}
criterion_group!(parts, bench_parts);
