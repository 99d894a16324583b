//! What the C ABI costs over the Rust step it wraps, measured in one run on the same inputs:
//! `rust/*` steps the Rust value directly, `c_abi/*` calls the exported `extern "C"` function
//! through a function pointer hidden from the optimiser (a C caller's call: no inlining across
//! the boundary). Each call includes the ABI's null and initialisation checks and its panic
//! guard. Both sides write the whole step for the caller, who reads one field of it (reading
//! the whole struct back at once would add a store-forwarding stall that a caller reading fields
//! does not pay). Run with `cargo bench -p fuzzy-pi-c --bench abi`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use fuzzy_pi::{
    AxisConfig, AxisController, Controller, Defuzz, FuzzyPi, Gains, Limits, Mamdani,
    WrenchController, TABLE_1,
};
use fuzzy_pi_c::{
    fpi_controller_step, fpi_fuzzy_pi_init, fpi_wrench_init, fpi_wrench_step, FpiAxisConfig,
    FpiController, FpiGains, FpiLimits, FpiStatus, FpiStep, FpiWrench, FpiWrenchStep,
    FPI_DEFUZZ_CENTROID, FPI_DEFUZZ_SINGLETON, FPI_OK, FPI_RULES_TABLE_1,
};

/// The error signal of `cellctl fuzzy bench` (N): two incommensurate sines, ±15 N.
fn signal() -> Vec<f64> {
    (0..1024)
        .map(|k| 12.0 * ((k as f64) * 0.377).sin() + 3.0 * ((k as f64) * 2.1).cos())
        .collect()
}

const GAINS: FpiGains = FpiGains {
    kp: 0.1,
    ki: 0.1,
    kx: 0.5,
};
const LIMITS: FpiLimits = FpiLimits {
    du_max: 0.5,
    u_min: -20.0,
    u_max: 20.0,
};

fn rust_axis(defuzz: Defuzz) -> AxisController {
    AxisController::FuzzyPi(FuzzyPi::new(
        Mamdani::new(TABLE_1, defuzz),
        Gains {
            kp: GAINS.kp,
            ki: GAINS.ki,
            kx: GAINS.kx,
        },
        Limits::new(LIMITS.du_max, LIMITS.u_min, LIMITS.u_max).unwrap(),
    ))
}

fn c_axis(defuzz: u32) -> FpiController {
    let mut c = FpiController::default();
    assert_eq!(
        fpi_fuzzy_pi_init(&mut c, FPI_RULES_TABLE_1, defuzz, &GAINS, &LIMITS),
        FPI_OK
    );
    c
}

/// The six-axis controller of the benchmark through the ABI: every axis selected, setpoint 0.
fn c_wrench() -> FpiWrench {
    let axes = [c_axis(FPI_DEFUZZ_SINGLETON); 6];
    let cfg = [FpiAxisConfig {
        selected: 1,
        setpoint: 0.0,
        deadband: 0.0,
    }; 6];
    let mut w = FpiWrench::default();
    assert_eq!(fpi_wrench_init(&mut w, axes.as_ptr(), cfg.as_ptr()), FPI_OK);
    w
}

type StepFn = extern "C" fn(*mut FpiController, f64, *mut FpiStep) -> FpiStatus;
type WrenchFn = extern "C" fn(*mut FpiWrench, *const f64, *mut FpiWrenchStep) -> FpiStatus;

fn single_axis(c: &mut Criterion) {
    let sig = signal();
    for (name, defuzz, code) in [
        ("singleton", Defuzz::Singleton, FPI_DEFUZZ_SINGLETON),
        ("centroid", Defuzz::Centroid, FPI_DEFUZZ_CENTROID),
    ] {
        // black_box: the controller is configured at run time, as a loop's is, so its rule table
        // and gains are not constants the optimiser could fold into the Rust step.
        let mut rust = black_box(rust_axis(defuzz));
        let mut k = 0usize;
        c.bench_function(&format!("rust/fuzzy_pi_step_{name}"), |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                black_box(rust.step(black_box(sig[k & 1023])).map_or(0.0, |s| s.u))
            })
        });
        let mut ctl = c_axis(code);
        let step: StepFn = black_box(fpi_controller_step);
        let mut out = FpiStep::default();
        let mut k = 0usize;
        c.bench_function(&format!("c_abi/fpi_controller_step_{name}"), |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                let s = step(&mut ctl, black_box(sig[k & 1023]), &mut out);
                black_box((s, out.u))
            })
        });
    }
}

fn six_axes(c: &mut Criterion) {
    let sig = signal();
    let cfg = [AxisConfig::hold(0.0, 0.0); 6];
    let mut rust = black_box(WrenchController::new(
        [rust_axis(Defuzz::Singleton); 6],
        cfg,
    ));
    let mut k = 0usize;
    let mut rout = fuzzy_pi::WrenchStep::default();
    c.bench_function("rust/wrench6_step_all_axes", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let x = sig[k & 1023];
            let m = [x, -x, 0.5 * x, 0.1 * x, -0.1 * x, 0.05 * x];
            let s = rust.step_into(black_box(&m), &mut rout);
            black_box((s.is_ok(), rout.correction[2]))
        })
    });
    let mut w = c_wrench();
    let step: WrenchFn = black_box(fpi_wrench_step);
    let mut out = FpiWrenchStep::default();
    let mut k = 0usize;
    c.bench_function("c_abi/fpi_wrench_step_all_axes", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let x = sig[k & 1023];
            let m = [x, -x, 0.5 * x, 0.1 * x, -0.1 * x, 0.05 * x];
            let s = step(&mut w, black_box(m.as_ptr()), &mut out);
            black_box((s, out.correction[2]))
        })
    });
}

/// Runs `rust` and `c` in alternating blocks of 256 calls and reports the C calls' time minus the
/// Rust calls' (clamped at 0, so a noisy block can only raise the figure): the overhead itself,
/// measured in one loop so that the machine's drift hits both sides alike.
fn overhead(iters: u64, mut rust: impl FnMut(usize), mut c: impl FnMut(usize)) -> Duration {
    let (mut tr, mut tc) = (Duration::ZERO, Duration::ZERO);
    let mut done = 0u64;
    let mut k = 0usize;
    while done < iters {
        let n = (iters - done).min(256);
        let t0 = Instant::now();
        for i in 0..n as usize {
            rust(k + i);
        }
        tr += t0.elapsed();
        let t1 = Instant::now();
        for i in 0..n as usize {
            c(k + i);
        }
        tc += t1.elapsed();
        done += n;
        k += n as usize;
    }
    // Never zero: criterion refuses a zero measurement.
    tc.saturating_sub(tr).max(Duration::from_nanos(1))
}

/// The Rust step as a call (not inlined into the caller's loop), as a controller that keeps its
/// state in memory between periods makes it.
#[inline(never)]
fn rust_call(c: &mut AxisController, e: f64) -> Result<fuzzy_pi::Step, fuzzy_pi::FuzzyError> {
    c.step(e)
}

#[inline(never)]
fn rust_wrench_call(
    w: &mut WrenchController,
    m: &[f64; 6],
    out: &mut fuzzy_pi::WrenchStep,
) -> Result<(), fuzzy_pi::FuzzyError> {
    w.step_into(m, out)
}

type RustStepFn = fn(&mut AxisController, f64) -> Result<fuzzy_pi::Step, fuzzy_pi::FuzzyError>;
type RustWrenchFn = fn(
    &mut WrenchController,
    &[f64; 6],
    &mut fuzzy_pi::WrenchStep,
) -> Result<(), fuzzy_pi::FuzzyError>;

fn overheads(c: &mut Criterion) {
    let sig = signal();
    for (name, defuzz, code) in [
        ("singleton", Defuzz::Singleton, FPI_DEFUZZ_SINGLETON),
        ("centroid", Defuzz::Centroid, FPI_DEFUZZ_CENTROID),
    ] {
        let mut rust = black_box(rust_axis(defuzz));
        let mut ctl = c_axis(code);
        let step: StepFn = black_box(fpi_controller_step);
        let rstep: RustStepFn = black_box(rust_call);
        let mut out = FpiStep::default();
        // Over the Rust step inlined into the loop (its state can stay in registers) ...
        c.bench_function(&format!("overhead/fpi_controller_step_{name}"), |b| {
            b.iter_custom(|iters| {
                overhead(
                    iters,
                    |k| {
                        black_box(rust.step(black_box(sig[k & 1023])).map_or(0.0, |s| s.u));
                    },
                    |k| {
                        let s = step(&mut ctl, black_box(sig[k & 1023]), &mut out);
                        black_box((s, out.u));
                    },
                )
            })
        });
        // ... and over the Rust step called like the C one.
        c.bench_function(
            &format!("overhead_over_call/fpi_controller_step_{name}"),
            |b| {
                b.iter_custom(|iters| {
                    overhead(
                        iters,
                        |k| {
                            black_box(
                                rstep(&mut rust, black_box(sig[k & 1023])).map_or(0.0, |s| s.u),
                            );
                        },
                        |k| {
                            let s = step(&mut ctl, black_box(sig[k & 1023]), &mut out);
                            black_box((s, out.u));
                        },
                    )
                })
            },
        );
    }
    let cfg = [AxisConfig::hold(0.0, 0.0); 6];
    let mut rust = black_box(WrenchController::new(
        [rust_axis(Defuzz::Singleton); 6],
        cfg,
    ));
    let mut rout = fuzzy_pi::WrenchStep::default();
    let mut w = c_wrench();
    let step: WrenchFn = black_box(fpi_wrench_step);
    let mut out = FpiWrenchStep::default();
    let m = |k: usize| {
        let x = sig[k & 1023];
        [x, -x, 0.5 * x, 0.1 * x, -0.1 * x, 0.05 * x]
    };
    c.bench_function("overhead/fpi_wrench_step_all_axes", |b| {
        b.iter_custom(|iters| {
            overhead(
                iters,
                |k| {
                    let s = rust.step_into(black_box(&m(k)), &mut rout);
                    black_box((s.is_ok(), rout.correction[2]));
                },
                |k| {
                    let s = step(&mut w, black_box(m(k).as_ptr()), &mut out);
                    black_box((s, out.correction[2]));
                },
            )
        })
    });
    let rstep: RustWrenchFn = black_box(rust_wrench_call);
    c.bench_function("overhead_over_call/fpi_wrench_step_all_axes", |b| {
        b.iter_custom(|iters| {
            overhead(
                iters,
                |k| {
                    let s = rstep(&mut rust, black_box(&m(k)), &mut rout);
                    black_box((s.is_ok(), rout.correction[2]));
                },
                |k| {
                    let s = step(&mut w, black_box(m(k).as_ptr()), &mut out);
                    black_box((s, out.correction[2]));
                },
            )
        })
    });
}

criterion_group!(benches, single_axis, six_axes, overheads);
criterion_main!(benches);
