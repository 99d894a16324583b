//! Unit tests of every equation, and golden comparisons against independent implementations.

use fuzzy_pi::inference::{centroid, singleton};
use fuzzy_pi::*;

const THIRD: f64 = 1.0 / 3.0;

fn grid(n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| -1.0 + 2.0 * i as f64 / (n - 1) as f64)
}

#[test]
fn memberships_are_triangles_that_sum_to_one_and_cross_at_half() {
    for x in grid(601) {
        let sum: f64 = Label::ALL.iter().map(|&l| UNIFORM.membership(l, x)).sum();
        assert!((sum - 1.0).abs() < 1e-12, "sum at {x} = {sum}");
        for &l in &Label::ALL {
            let c = UNIFORM.centres()[l.index()];
            let expect = (1.0 - (x - c).abs() / THIRD).max(0.0);
            let mu = UNIFORM.membership(l, x);
            assert!(
                (mu - expect).abs() < 1e-12,
                "{l:?} at {x}: {mu} vs {expect}"
            );
        }
        let f = UNIFORM.fuzzify(x);
        assert!((UNIFORM.membership(Label::ALL[f.lower], x) - f.mu_lower).abs() < 1e-12);
        assert!((UNIFORM.membership(Label::ALL[f.lower + 1], x) - f.mu_upper).abs() < 1e-12);
    }
    // neighbours cross at 0.5, half-way between centres
    let mid = -1.0 + THIRD / 2.0;
    assert!((UNIFORM.membership(Label::NL, mid) - 0.5).abs() < 1e-12);
    assert!((UNIFORM.membership(Label::NM, mid) - 0.5).abs() < 1e-12);
}

#[test]
fn inputs_outside_the_universe_are_clamped_to_shoulders() {
    assert_eq!(UNIFORM.membership(Label::PL, 7.0), 1.0);
    assert_eq!(UNIFORM.membership(Label::NL, -1e300), 1.0);
    assert_eq!(UNIFORM.membership(Label::PM, 7.0), 0.0);
    let f = UNIFORM.fuzzify(f64::INFINITY);
    assert_eq!((f.lower, f.mu_upper), (5, 1.0));
    let m = Mamdani::default();
    assert_eq!(m.infer(5.0, 5.0), m.infer(1.0, 1.0));
    assert_eq!(m.infer(f64::NAN, 0.0), 0.0);
}

#[test]
fn invalid_partitions_are_rejected_with_the_index() {
    let e = Partition::new([-1.0, -0.5, -0.5, 0.0, 0.3, 0.6, 1.0]).unwrap_err();
    assert_eq!(
        e,
        FuzzyError::InvalidPartition {
            index: 2,
            value: -0.5
        }
    );
    assert!(Partition::new([-0.9, -0.5, -0.2, 0.0, 0.3, 0.6, 1.0]).is_err());
    assert!(Partition::new([-1.0, -0.5, -0.2, f64::NAN, 0.3, 0.6, 1.0]).is_err());
    // a non-uniform layout as a const value
    const NARROW: Partition = match Partition::new([-1.0, -0.4, -0.1, 0.0, 0.1, 0.4, 1.0]) {
        Ok(p) => p,
        Err(_) => panic!(),
    };
    assert_eq!(NARROW.membership(Label::PS, 0.1), 1.0);
}

#[test]
fn table_1_is_stored_exactly_as_printed() {
    use Label::*;
    let printed = [
        ("PL", [NL, NM, NS, ZR, PM, PL, PL]),
        ("PM", [NL, NL, NM, ZR, PM, PL, PL]),
        ("PS", [NL, NL, NS, ZR, PS, PL, PL]),
        ("ZR", [NL, NM, NS, ZR, PS, PM, PL]),
        ("NS", [NL, NL, NS, ZR, PS, PL, PL]),
        ("NM", [NL, NL, NM, ZR, PM, PL, PL]),
        ("NL", [NL, NL, NM, ZR, PS, PM, PL]),
    ];
    for (row, (name, cells)) in printed.iter().enumerate() {
        let de = Label::ALL[6 - row];
        assert_eq!(format!("{de:?}"), *name);
        for (col, &out) in cells.iter().enumerate() {
            assert_eq!(TABLE_1.rule(Label::ALL[col], de), out, "de={name} e={col}");
        }
    }
    // the observation documented in the crate: e = ZR always gives zr
    for &de in &Label::ALL {
        assert_eq!(TABLE_1.rule(ZR, de), ZR);
    }
    assert!(TABLE_1.is_odd_symmetric());
}

#[test]
fn macvicar_whelan_is_the_saturated_diagonal() {
    for e in 0..7i32 {
        for de in 0..7i32 {
            let expect = (e + de - 3).clamp(0, 6) as usize;
            assert_eq!(
                MACVICAR_WHELAN
                    .rule(Label::ALL[e as usize], Label::ALL[de as usize])
                    .index(),
                expect
            );
        }
    }
    assert!(MACVICAR_WHELAN.is_odd_symmetric());
}

/// The paper's equation (5) evaluated literally: all 49 rules, min, max per label, weighted mean.
fn singleton_literal(rules: &RuleBase, e: f64, de: f64) -> f64 {
    let mut s = [0.0f64; 7];
    for &le in &Label::ALL {
        for &ld in &Label::ALL {
            let w = UNIFORM.membership(le, e).min(UNIFORM.membership(ld, de));
            let o = rules.rule(le, ld).index();
            s[o] = s[o].max(w);
        }
    }
    let num: f64 = (0..7).map(|i| s[i] * UNIFORM.centres()[i]).sum();
    let den: f64 = s.iter().sum();
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Centre of area by fine midpoint integration of max_i min(s_i, T_i(y)) on [-1, 1].
fn centroid_numeric(rules: &RuleBase, e: f64, de: f64) -> f64 {
    let mut s = [0.0f64; 7];
    for &le in &Label::ALL {
        for &ld in &Label::ALL {
            let w = UNIFORM.membership(le, e).min(UNIFORM.membership(ld, de));
            let o = rules.rule(le, ld).index();
            s[o] = s[o].max(w);
        }
    }
    let n = 50_000;
    let (mut area, mut moment) = (0.0, 0.0);
    for k in 0..n {
        let y = -1.0 + (k as f64 + 0.5) * 2.0 / n as f64;
        let mut mu: f64 = 0.0;
        for (i, &si) in s.iter().enumerate() {
            let c = -1.0 + i as f64 * THIRD;
            let tri = (1.0 - (y - c).abs() / THIRD).max(0.0);
            mu = mu.max(tri.min(si));
        }
        area += mu;
        moment += mu * y;
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
}

#[test]
fn singleton_surface_matches_literal_evaluation_of_all_49_rules() {
    for rules in [TABLE_1, MACVICAR_WHELAN] {
        let m = Mamdani::new(rules, Defuzz::Singleton);
        for e in grid(21) {
            for de in grid(21) {
                let a = m.infer(e, de);
                let b = singleton_literal(&rules, e, de);
                assert!((a - b).abs() < 1e-12, "e={e} de={de}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn centroid_surface_matches_numeric_integration() {
    for rules in [TABLE_1, MACVICAR_WHELAN] {
        let m = Mamdani::new(rules, Defuzz::Centroid);
        for e in grid(21) {
            for de in grid(21) {
                let a = m.infer(e, de);
                let b = centroid_numeric(&rules, e, de);
                assert!((a - b).abs() < 1e-4, "e={e} de={de}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn centroid_of_known_shapes() {
    let c = UNIFORM;
    // a single full interior triangle: centroid at its centre
    let mut s = [0.0; 7];
    s[4] = 1.0;
    assert!((centroid(&s, &c) - THIRD).abs() < 1e-12);
    // PL alone contributes only its inner half: centroid of a right triangle at 1 - h/3
    let mut s = [0.0; 7];
    s[6] = 1.0;
    assert!((centroid(&s, &c) - (1.0 - THIRD / 3.0)).abs() < 1e-12);
    // nothing fires: zero (user tables can leave gaps)
    assert_eq!(centroid(&[0.0; 7], &c), 0.0);
    assert_eq!(singleton(&[0.0; 7], &c), 0.0);
    // singleton of two equal strengths is the midpoint of their centres
    let mut s = [0.0; 7];
    s[3] = 0.3;
    s[5] = 0.3;
    assert!((singleton(&s, &c) - THIRD).abs() < 1e-12);
}

fn fpi(rules: RuleBase, defuzz: Defuzz, kp: f64, ki: f64, kx: f64, du: f64, u: f64) -> FuzzyPi {
    FuzzyPi::new(
        Mamdani::new(rules, defuzz),
        Gains::new(kp, ki, kx).unwrap(),
        Limits::symmetric(du, u).unwrap(),
    )
}

#[test]
fn fuzzy_pi_implements_equation_4_with_scaling_factors() {
    let (kp, ki, kx) = (0.2, 0.1, 0.5);
    let mut c = fpi(MACVICAR_WHELAN, Defuzz::Singleton, kp, ki, kx, 10.0, 100.0);
    let m = Mamdani::new(MACVICAR_WHELAN, Defuzz::Singleton);
    let errors = [2.0, 3.5, 1.0, -0.5, -4.0, 0.0, 12.0];
    let (mut e_prev, mut u) = (None::<f64>, 0.0);
    for &e in &errors {
        let de = e_prev.map_or(0.0, |p| e - p);
        let du = kx * m.infer((ki * e).clamp(-1.0, 1.0), (kp * de).clamp(-1.0, 1.0));
        u += du;
        let s = c.step(e).unwrap();
        assert_eq!((s.e, s.de), (e, de));
        assert!((s.du - du).abs() < 1e-12 && (s.u - u).abs() < 1e-12);
        e_prev = Some(e);
    }
}

#[test]
fn pi_implements_incremental_equation_4() {
    let mut c = Pi::new(
        Gains::new(0.3, 0.05, 0.0).unwrap(),
        Limits::symmetric(100.0, 100.0).unwrap(),
    );
    let errors = [1.0, 2.0, -1.0, 0.5];
    let (mut prev, mut u) = (None::<f64>, 0.0);
    for &e in &errors {
        let de = prev.map_or(0.0, |p| e - p);
        u += 0.3 * de + 0.05 * e;
        let s = c.step(e).unwrap();
        assert!((s.u - u).abs() < 1e-12);
        prev = Some(e);
    }
}

#[test]
fn limits_clip_step_and_total_without_windup() {
    let mut c = Pi::new(
        Gains::new(0.0, 1.0, 0.0).unwrap(),
        Limits::new(0.5, -1.0, 2.0).unwrap(),
    );
    for _ in 0..100 {
        let s = c.step(10.0).unwrap();
        assert!(s.du <= 0.5 + 1e-15 && s.u <= 2.0);
    }
    assert_eq!(c.output(), 2.0);
    // no wind-up: one negative step leaves the limit at once
    let s = c.step(-0.1).unwrap();
    assert!(s.u < 2.0 && (s.u - (2.0 - 0.1)).abs() < 1e-12);
    // lower limit
    for _ in 0..100 {
        c.step(-10.0).unwrap();
    }
    assert_eq!(c.output(), -1.0);
    assert!(Limits::new(-1.0, -1.0, 1.0).is_err());
    assert!(Limits::new(1.0, 1.0, 2.0).is_err());
    assert!(Limits::new(1.0, -1.0, f64::INFINITY).is_err());
    assert!(Gains::new(f64::NAN, 0.0, 0.0).is_err());
}

#[test]
fn non_finite_errors_are_rejected_and_leave_state_untouched() {
    let mut c = fpi(TABLE_1, Defuzz::Centroid, 0.1, 0.1, 1.0, 1.0, 10.0);
    c.step(3.0).unwrap();
    let before = c;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            c.step(bad),
            Err(FuzzyError::NonFinite {
                signal: Signal::Error,
                ..
            })
        ));
        assert_eq!(c, before);
    }
    // huge finite errors saturate instead of producing NaN
    let mut p = Pi::new(
        Gains::new(1.0, 1.0, 0.0).unwrap(),
        Limits::symmetric(1.0, 5.0).unwrap(),
    );
    p.step(f64::MAX).unwrap();
    let s = p.step(-f64::MAX).unwrap();
    assert!(s.u.is_finite() && s.u.abs() <= 5.0);
}

#[test]
fn gain_change_is_bumpless() {
    let mut c = fpi(TABLE_1, Defuzz::Singleton, 0.1, 0.1, 0.5, 0.5, 20.0);
    for _ in 0..20 {
        c.step(4.0).unwrap();
    }
    let u_before = c.output();
    c.set_gains(Gains::new(0.5, 0.5, 2.0).unwrap());
    assert_eq!(c.output(), u_before);
    let s = c.step(4.0).unwrap();
    assert!((s.u - u_before).abs() <= 0.5 + 1e-12);
}

#[test]
fn wrench_controller_acts_on_selected_axes_only_with_deadband() {
    let axis = |_| {
        AxisController::Pi(Pi::new(
            Gains::new(0.0, 0.1, 0.0).unwrap(),
            Limits::symmetric(10.0, 10.0).unwrap(),
        ))
    };
    let mut cfg = [AxisConfig::OFF; AXES];
    cfg[2] = AxisConfig::hold(-5.0, 0.5);
    let mut w = WrenchController::new(core::array::from_fn(axis), cfg);
    let s = w.step(&[3.0, 3.0, -1.0, 1.0, 1.0, 1.0]).unwrap();
    // e_z = -5 - (-1) = -4, minus the 0.5 deadband = -3.5; Δu = 0.1·(-3.5)
    assert!((s.correction[2] + 0.35).abs() < 1e-12);
    for i in [0, 1, 3, 4, 5] {
        assert_eq!(s.correction[i], 0.0);
    }
    // inside the deadband: no change
    let s2 = w.step(&[0.0, 0.0, -5.3, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(s2.correction[2], s.correction[2]);
    // one NaN axis: error names the axis, nothing changes
    let before = w;
    let err = w.step(&[0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(matches!(
        err,
        FuzzyError::NonFinite {
            signal: Signal::WrenchAxis(4),
            ..
        }
    ));
    assert_eq!(w, before);
    assert!(w.set_axis(6, AxisConfig::OFF).is_err());
    w.set_axis(2, AxisConfig::OFF).unwrap();
    assert_eq!(w.axes()[2].output(), 0.0);
}
