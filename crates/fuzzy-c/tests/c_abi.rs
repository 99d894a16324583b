//! The C ABI from the other side: `tests/c/abi_test.c`, compiled here by the system C compiler
//! against the static and the shared library, drives the controllers with the inputs of two
//! recorded force-loop runs (the paper's hammer run and the contact trial, `tests/data`) and
//! prints every output's bits. The same calls made on the Rust crates directly must give the
//! same bits, line for line.

mod common;

use std::fmt::Write as _;
use std::path::Path;

use common::{cc, compile, crate_dir, out_dir, Link};
use ft_conditioning::{Conditioner, Orientation, ToolLoad};
use fuzzy_pi::{
    AxisConfig, AxisController, Controller, Defuzz, FuzzyPi, GainSchedule, Gains, Limits, Mamdani,
    OscillationGuard, Pi, RuleBase, StiffnessEstimator, WrenchController, MACVICAR_WHELAN, TABLE_1,
};

const TRACES: [&str; 2] = [
    "tests/data/paper_hammer.trace",
    "tests/data/contact_trial.trace",
];

struct Trace {
    c: Vec<[f64; 6]>,
    r: Vec<[f64; 10]>,
}

fn unhex(s: &str) -> f64 {
    f64::from_bits(u64::from_str_radix(s, 16).expect("hex"))
}

fn load(path: &Path) -> Trace {
    let text = std::fs::read_to_string(path).expect("trace");
    let mut t = Trace {
        c: Vec::new(),
        r: Vec::new(),
    };
    for line in text.lines() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("c") => t.c.push(std::array::from_fn(|_| unhex(w.next().unwrap()))),
            Some("r") => t.r.push(std::array::from_fn(|_| unhex(w.next().unwrap()))),
            _ => {}
        }
    }
    t
}

fn hex(out: &mut String, v: f64) {
    let _ = write!(out, " {:016x}", v.to_bits());
}

const FUZZY_FORCE: Gains = Gains {
    kp: 0.05,
    ki: 0.1,
    kx: 0.02,
};
const FUZZY_TORQUE: Gains = Gains {
    kp: 0.5,
    ki: 1.0,
    kx: 0.02,
};
const PI_FORCE: Gains = Gains {
    kp: 0.01,
    ki: 0.002,
    kx: 0.0,
};
const PI_TORQUE: Gains = Gains {
    kp: 0.1,
    ki: 0.02,
    kx: 0.0,
};

fn limits(du: f64, u: f64) -> Limits {
    Limits::symmetric(du, u).unwrap()
}

/// What `wrench_run(variant)` in abi_test.c prints, computed on the Rust crates.
#[allow(clippy::too_many_lines)] // one C function mirrored step for step
fn wrench_run(out: &mut String, t: &Trace, variant: usize) {
    let pi = variant == 3;
    let rules: RuleBase = if variant == 2 {
        MACVICAR_WHELAN
    } else {
        TABLE_1
    };
    let defuzz = if variant == 1 {
        Defuzz::Centroid
    } else {
        Defuzz::Singleton
    };
    let base = if pi { PI_FORCE } else { FUZZY_FORCE };
    let flc = Mamdani::new(rules, defuzz);
    let axes: [AxisController; 6] = std::array::from_fn(|i| {
        let g = match (i < 3, pi) {
            (true, true) => PI_FORCE,
            (true, false) => FUZZY_FORCE,
            (false, true) => PI_TORQUE,
            (false, false) => FUZZY_TORQUE,
        };
        let l = if i < 3 {
            limits(0.05, 20.0)
        } else {
            limits(0.05, 5.0)
        };
        if pi {
            AxisController::Pi(Pi::new(g, l))
        } else {
            AxisController::FuzzyPi(FuzzyPi::new(flc, g, l))
        }
    });
    let cfg: [AxisConfig; 6] = std::array::from_fn(|i| AxisConfig {
        selected: if variant == 0 { i == 2 } else { true },
        setpoint: if i == 2 { 5.0 } else { 0.0 },
        deadband: if i < 3 { 0.1 } else { 0.01 },
    });
    let mut w = WrenchController::new(axes, cfg);
    let mut est = StiffnessEstimator::new(0.995, 1e4);
    let mut guard = OscillationGuard::new(0.1, 200, 4, 0.125);
    let mut single = FuzzyPi::new(flc, FUZZY_FORCE, limits(0.05, 20.0));
    let schedule = GainSchedule {
        phase_margin_rad: 0.872_664_625_997_164_8,
        max_step_gain: 0.5,
    };
    let s0 = fuzzy_pi::adapt::origin_slope(&flc);
    let _ = write!(out, "slope {variant}");
    hex(out, s0);
    out.push('\n');
    let n = t.c.len();
    for (k, m) in t.c.iter().enumerate() {
        if k == n / 2 {
            let tight = Limits::new(0.02, -20.0, 20.0).unwrap();
            let ng = Gains {
                ki: base.ki * 0.5,
                kx: base.kx * 2.0,
                ..base
            };
            let a = w.axis_mut(2).unwrap();
            a.set_gains(ng);
            a.set_limits(tight);
            single.set_gains(ng);
            single.set_limits(tight);
        }
        let s = w.step(m).unwrap();
        let _ = write!(out, "w {variant}");
        for a in &s.axes {
            for v in [a.e, a.de, a.du, a.u] {
                hex(out, v);
            }
        }
        for v in s.correction {
            hex(out, v);
        }
        out.push('\n');
        let one = single.step(5.0 - m[2]).unwrap();
        let _ = write!(out, "s {variant}");
        for v in [one.e, one.de, one.du, one.u] {
            hex(out, v);
        }
        out.push('\n');
        est.update(s.correction[2] * 1e-3, m[2]);
        let kv = est.stiffness();
        let (status, kest) = match est.estimate(1.0, 20) {
            Some(v) => (0, v),
            None => (1, 0.0),
        };
        let _ = write!(out, "k {variant} {status}");
        hex(out, kv);
        hex(out, kest);
        out.push('\n');
        let backed = guard.update(5.0 - m[2]).is_some();
        let factor = guard.factor();
        let g = schedule.step_gain(kv * 1e-3, 1e-3, 0.02);
        let fg = GainSchedule::fuzzy_gains(g * factor, base, s0);
        let pg = schedule.pi_gains(g * factor, kv * 1e-3, base);
        let _ = write!(out, "g {variant} {}", i32::from(backed));
        for v in [factor, g, fg.kp, fg.ki, fg.kx, pg.kp, pg.ki, pg.kx] {
            hex(out, v);
        }
        out.push('\n');
    }
}

/// What `conditioning_run()` prints.
fn conditioning_run(out: &mut String, t: &Trace) {
    if t.r.is_empty() {
        return;
    }
    let mut tool = ToolLoad::new(0.8, [0.0, 0.0, 0.05]).unwrap();
    let mut c = Conditioner::new(tool, 100.0, 8000.0).unwrap();
    c.tare(50);
    let n = t.r.len();
    for (k, r) in t.r.iter().enumerate() {
        if k == n / 2 {
            tool.mass_kg += 0.012;
            tool.com_m[2] = 0.08;
            c.set_tool(tool).unwrap();
        }
        let raw: [f64; 6] = std::array::from_fn(|i| r[i]);
        let q = Orientation::new(r[6], r[7], r[8], r[9]).unwrap();
        let f = c.push(&raw, &q).unwrap();
        let g = tool.gravity_wrench(&q);
        let _ = write!(out, "f {}", i32::from(c.taring()));
        for v in f.iter().chain(&g) {
            hex(out, *v);
        }
        out.push('\n');
    }
    out.push_str("bias");
    for v in c.bias() {
        hex(out, v);
    }
    out.push_str("\ncontact");
    for v in c.contact() {
        hex(out, v);
    }
    out.push('\n');
}

/// What `errors()` prints: the ABI's documented codes, and the state a refused call keeps.
fn errors(out: &mut String) {
    for (name, code) in [
        ("uninitialised", -2),
        ("null", -1),
        ("null_out", -1),
        ("rules", -6),
        ("defuzz", -6),
        ("gain", -4),
        ("limit", -5),
    ] {
        let _ = writeln!(out, "e {name} {code}");
    }
    let mut c = FuzzyPi::new(
        Mamdani::new(TABLE_1, Defuzz::Singleton),
        FUZZY_FORCE,
        limits(0.05, 20.0),
    );
    c.step(3.0).unwrap();
    let _ = write!(out, "e nan -3");
    hex(out, c.output());
    hex(out, c.step(2.0).unwrap().de);
    out.push('\n');
    for (name, code) in [
        ("set_gain", -4),
        ("wrench_axis_uninitialised", -2),
        ("axis", -7),
        ("deadband", -6),
        ("wrench_inf", -1),
        ("wrench_inf_out", -3),
        ("orientation", -8),
        ("sample", -3),
        ("rate", -6),
        ("mass", -6),
        ("lambda", -6),
    ] {
        let _ = writeln!(out, "e {name} {code}");
    }
    out.push_str("names FPI_OK FPI_ERR_NON_FINITE FPI_ERR_UNINITIALISED unknown\n");
    let _ = writeln!(out, "version {}", env!("CARGO_PKG_VERSION"));
}

fn expected() -> String {
    let mut out = String::new();
    for (a, path) in TRACES.iter().enumerate() {
        let t = load(&crate_dir().join(path));
        let _ = writeln!(out, "trace {} {} {}", a + 1, t.c.len(), t.r.len());
        for v in 0..4 {
            wrench_run(&mut out, &t, v);
        }
        conditioning_run(&mut out, &t);
    }
    errors(&mut out);
    out
}

fn run_c(link: Link) -> String {
    let dir = out_dir("c_abi");
    let exe = dir.join(match link {
        Link::Static => "abi_test_static",
        Link::Shared => "abi_test_shared",
    });
    // -ffp-contract=off: no fused multiply-add in the C side's own arithmetic (it does none that
    // reaches an output, but the comparison is bit for bit).
    compile(
        &cc(),
        &[
            "-std=c11",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-ffp-contract=off",
        ],
        &[&crate_dir().join("tests/c/abi_test.c")],
        link,
        &exe,
    );
    common::run(&exe, TRACES.iter().map(|p| crate_dir().join(p)))
}

fn compare(c: &str, rust: &str, what: &str) {
    let (cl, rl): (Vec<&str>, Vec<&str>) = (c.lines().collect(), rust.lines().collect());
    for (i, (a, b)) in cl.iter().zip(&rl).enumerate() {
        assert_eq!(
            a,
            b,
            "{what}: line {} differs (C first, Rust second)",
            i + 1
        );
    }
    assert_eq!(cl.len(), rl.len(), "{what}: line count");
}

#[test]
fn the_static_library_gives_the_rust_controllers_bits() {
    let want = expected();
    // Both traces drive every controller: 2 × (4 × (1 + 4 × 500) ...) lines.
    assert!(want.lines().count() > 16_000, "{}", want.lines().count());
    compare(&run_c(Link::Static), &want, "static library");
}

#[test]
fn the_shared_library_gives_the_rust_controllers_bits() {
    compare(&run_c(Link::Shared), &expected(), "shared library");
}
