//! Proves the control step allocates nothing: a counting global allocator in this test binary,
//! counting per thread (the test harness's own threads may allocate at any time, which made a
//! process-wide count fail on a loaded machine).

#[path = "../../../tests/common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocs, assert_counting};

use fuzzy_pi::*;

#[test]
fn steps_allocate_nothing() {
    assert_counting();
    let gains = Gains::new(0.1, 0.1, 0.5).unwrap();
    let limits = Limits::symmetric(0.5, 10.0).unwrap();
    let mut single = FuzzyPi::new(Mamdani::new(TABLE_1, Defuzz::Centroid), gains, limits);
    let mut pi = Pi::new(gains, limits);
    let axis = |i: usize| {
        if i.is_multiple_of(2) {
            AxisController::FuzzyPi(FuzzyPi::new(Mamdani::default(), gains, limits))
        } else {
            AxisController::Pi(Pi::new(gains, limits))
        }
    };
    let mut wrench = WrenchController::new(
        core::array::from_fn(axis),
        [AxisConfig::hold(5.0, 0.1); AXES],
    );
    let before = allocs();
    let mut acc = 0.0;
    for k in 0..10_000 {
        let x = (k as f64 * 0.013).sin() * 8.0;
        acc += single.step(x).unwrap().u;
        acc += pi.step(x).unwrap().u;
        acc += wrench
            .step(&[x, -x, x, 0.5 * x, 0.0, 1.0])
            .unwrap()
            .correction[2];
        let _ = single.step(f64::NAN); // the error path too
    }
    let after = allocs();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "the control step allocated");
}
