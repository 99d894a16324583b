//! The fast step against a plain reference, bit for bit.
//!
//! The reference below is the controller as the paper states it, written out in the test
//! without the crate's inference code: fuzzify by the triangle formula over all seven labels,
//! fire all 49 rules with min, aggregate per output label with max, then equation (5) summed
//! over the labels in the order their rules fire (NL..PL within a cell: lower e/de first, the
//! order the crate has always summed in, so the sums round the same way). The step adds the
//! incremental form with its Δu and u limits. Every output is compared with `to_bits`.

use fuzzy_pi::*;
use proptest::prelude::*;

/// μ of the triangle at `i` for `x` already clamped into [-1, 1].
fn mu(c: &[f64; 7], i: usize, x: f64) -> f64 {
    // The crate's fuzzifier computes the rising side as (x − c_k)/(c_{k+1} − c_k) by multiplying
    // with a precomputed reciprocal and takes the falling side as 1 − rising: the same
    // arithmetic here, so that bits can be compared.
    let k = (1..6).filter(|&j| x >= c[j]).count();
    let up = ((x - c[k]) * (1.0 / (c[k + 1] - c[k]))).clamp(0.0, 1.0);
    if i == k {
        1.0 - up
    } else if i == k + 1 {
        up
    } else {
        0.0
    }
}

fn clamp_unit(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-1.0, 1.0)
    }
}

/// Equation (5) by the definition: all 49 rules, max per label, then the sum over the labels in
/// the order their cells come in.
fn reference_infer(m: &Mamdani, e: f64, de: f64) -> f64 {
    let (e, de) = (clamp_unit(e), clamp_unit(de));
    let ce = m.e.centres();
    let cd = m.de.centres();
    let mut strength = [0.0f64; 7];
    let mut order: Vec<usize> = Vec::new();
    // The four cells that can fire, in the order the crate sums them: (lower e, lower de),
    // (upper e, lower de), (lower e, upper de), (upper, upper). Every other rule has μ = 0.
    let ke = (1..6).filter(|&j| e >= ce[j]).count();
    let kd = (1..6).filter(|&j| de >= cd[j]).count();
    for d in 0..7 {
        for i in 0..7 {
            let w = mu(ce, i, e).min(mu(cd, d, de));
            let o = m.rules.rule(Label::ALL[i], Label::ALL[d]).index();
            if w > strength[o] {
                strength[o] = w;
            }
        }
    }
    for (i, d) in [(ke, kd), (ke + 1, kd), (ke, kd + 1), (ke + 1, kd + 1)] {
        let o = m.rules.rule(Label::ALL[i], Label::ALL[d]).index();
        if !order.contains(&o) {
            order.push(o);
        }
    }
    let c = m.out.centres();
    let (mut num, mut den) = (0.0, 0.0);
    for o in order {
        num += strength[o] * c[o];
        den += strength[o];
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// The incremental fuzzy-PI step of equation (4) with its limits, written plainly.
struct ReferenceStep {
    m: Mamdani,
    g: Gains,
    l: Limits,
    e_prev: Option<f64>,
    u: f64,
}

impl ReferenceStep {
    fn step(&mut self, e: f64) -> Option<Step> {
        if !e.is_finite() {
            return None;
        }
        let de = self.e_prev.map_or(0.0, |p| e - p);
        let du = self.g.kx * reference_infer(&self.m, self.g.ki * e, self.g.kp * de);
        let du = du.max(-self.l.du_max()).min(self.l.du_max());
        let u = (self.u + du).max(self.l.u_min()).min(self.l.u_max());
        let step = Step {
            e,
            de,
            du: u - self.u,
            u,
        };
        self.u = u;
        self.e_prev = Some(e);
        Some(step)
    }
}

fn engines() -> Vec<Mamdani> {
    let skewed = Partition::new([-1.0, -0.5, -0.2, 0.05, 0.3, 0.8, 1.0]).unwrap();
    let mut v = Vec::new();
    for rules in [TABLE_1, MACVICAR_WHELAN] {
        v.push(Mamdani::new(rules, Defuzz::Singleton));
        let mut m = Mamdani::new(rules, Defuzz::Singleton);
        m.e = skewed;
        m.de = skewed;
        m.out = skewed;
        v.push(m);
    }
    v
}

/// Inputs on every centre, on every half-way point, just either side of both, beyond the
/// universe, and the awkward values.
fn special_inputs() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1.0,
        -1.0,
        1.5,
        -7.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
    ];
    for k in -6..=6 {
        for x in [k as f64 / 6.0, k as f64 / 3.0] {
            v.extend([x, x.next_up(), x.next_down()]);
        }
    }
    v.extend(
        [-0.5f64, -0.2, 0.05, 0.3, 0.8]
            .iter()
            .flat_map(|&x| [x, x.next_up(), x.next_down()]),
    );
    v
}

#[test]
fn inference_equals_the_reference_on_every_special_input_pair() {
    let xs = special_inputs();
    for m in engines() {
        for &e in &xs {
            for &de in &xs {
                let (got, want) = (m.infer(e, de), reference_infer(&m, e, de));
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "e {e} de {de}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn inference_equals_the_reference_on_a_fine_grid() {
    let n = 601;
    let x = |i: usize| -1.2 + 2.4 * i as f64 / (n - 1) as f64;
    for m in engines() {
        for i in 0..n {
            for j in 0..n {
                let (got, want) = (m.infer(x(i), x(j)), reference_infer(&m, x(i), x(j)));
                assert_eq!(got.to_bits(), want.to_bits(), "e {} de {}", x(i), x(j));
            }
        }
    }
}

proptest! {
    #[test]
    fn the_step_equals_the_reference_step(errors in proptest::collection::vec(
                                              prop_oneof![-40.0f64..40.0, Just(f64::NAN)], 1..300),
                                          kp in -2.0f64..2.0, ki in -2.0f64..2.0, kx in -2.0f64..2.0,
                                          du_max in 0.0f64..1.0, u_max in 0.0f64..30.0,
                                          which in 0usize..4) {
        let m = engines()[which];
        let g = Gains::new(kp, ki, kx).unwrap();
        let l = Limits::symmetric(du_max, u_max).unwrap();
        let mut fast = FuzzyPi::new(m, g, l);
        let mut reference = ReferenceStep { m, g, l, e_prev: None, u: 0.0 };
        for e in errors {
            let got = fast.step(e).ok();
            let want = reference.step(e);
            match (got, want) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    for (x, y) in [(a.e, b.e), (a.de, b.de), (a.du, b.du), (a.u, b.u)] {
                        prop_assert_eq!(x.to_bits(), y.to_bits(), "{:?} vs {:?}", a, b);
                    }
                }
                (a, b) => prop_assert!(false, "{:?} vs {:?}", a, b),
            }
        }
    }
}
