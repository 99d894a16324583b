//! Property tests: bounded outputs, odd symmetry, continuity.

use fuzzy_pi::*;
use proptest::prelude::*;

fn any_rules() -> impl Strategy<Value = RuleBase> {
    prop_oneof![Just(TABLE_1), Just(MACVICAR_WHELAN)]
}
fn any_defuzz() -> impl Strategy<Value = Defuzz> {
    prop_oneof![Just(Defuzz::Singleton), Just(Defuzz::Centroid)]
}

proptest! {
    #[test]
    fn inference_is_finite_and_in_the_universe(rules in any_rules(), d in any_defuzz(),
                                               e in -3.0f64..3.0, de in -3.0f64..3.0) {
        let y = Mamdani::new(rules, d).infer(e, de);
        prop_assert!(y.is_finite() && (-1.0..=1.0).contains(&y));
    }

    #[test]
    fn inference_is_odd_symmetric(rules in any_rules(), d in any_defuzz(),
                                  e in -1.0f64..1.0, de in -1.0f64..1.0) {
        let m = Mamdani::new(rules, d);
        prop_assert!((m.infer(-e, -de) + m.infer(e, de)).abs() < 1e-12);
    }

    #[test]
    fn inference_is_continuous(rules in any_rules(), d in any_defuzz(),
                               e in -1.0f64..1.0, de in -1.0f64..1.0,
                               dx in -1e-4f64..1e-4, dy in -1e-4f64..1e-4) {
        let m = Mamdani::new(rules, d);
        // Lipschitz bound: a label's membership moves at most 3 per unit input, and the
        // output spans at most 2, so a generous bound of 20 per unit input.
        let jump = (m.infer(e + dx, de + dy) - m.infer(e, de)).abs();
        prop_assert!(jump <= 20.0 * (dx.abs() + dy.abs()) + 1e-12, "jump {}", jump);
    }

    #[test]
    fn controllers_stay_within_limits(errors in proptest::collection::vec(-1e6f64..1e6, 1..200),
                                      du_max in 0.0f64..2.0, u_max in 0.0f64..50.0,
                                      kp in -5.0f64..5.0, ki in -5.0f64..5.0, kx in -5.0f64..5.0,
                                      fuzzy in any::<bool>(), d in any_defuzz()) {
        let gains = Gains::new(kp, ki, kx).unwrap();
        let limits = Limits::symmetric(du_max, u_max).unwrap();
        let mut c = if fuzzy {
            AxisController::FuzzyPi(FuzzyPi::new(Mamdani::new(TABLE_1, d), gains, limits))
        } else {
            AxisController::Pi(Pi::new(gains, limits))
        };
        let mut prev = 0.0;
        for e in errors {
            let s = c.step(e).unwrap();
            prop_assert!(s.u.is_finite() && s.u.abs() <= u_max);
            prop_assert!(s.du.abs() <= du_max + 1e-9);
            prop_assert!((s.u - prev - s.du).abs() < 1e-9);
            prev = s.u;
        }
    }

    #[test]
    fn fuzzy_pi_is_odd_in_the_error_signal(errors in proptest::collection::vec(-20.0f64..20.0, 1..50),
                                           rules in any_rules(), d in any_defuzz()) {
        let mk = || FuzzyPi::new(Mamdani::new(rules, d), Gains::new(0.1, 0.2, 0.3).unwrap(),
                                 Limits::symmetric(0.2, 5.0).unwrap());
        let (mut a, mut b) = (mk(), mk());
        for e in errors {
            let (sa, sb) = (a.step(e).unwrap(), b.step(-e).unwrap());
            prop_assert!((sa.u + sb.u).abs() < 1e-9);
        }
    }
}
