//! The tool calibration against the plant's known tool: the press through the simulated cell
//! recovers the bellows' stiffness and stroke it was built with.

use cellctl_lab::calibrate::calibrate_simulated;
use cellsim::Bellows;

#[test]
fn the_press_recovers_the_bellows_it_was_built_with() {
    for b in [
        Bellows::default(),
        Bellows {
            stiffness_n_per_m: 4000.0,
            damping_n_s_per_m: 8.0,
            stroke_m: 0.005,
        },
    ] {
        let c = calibrate_simulated(Some(b)).unwrap();
        eprintln!("{b:?}: {c:?}");
        // The press sees the bellows in series with the sensor (10⁷ N/m) and the surface (10⁷):
        // under 0.1 % of 2–4·10³ N/m. Within 7 %: measured 5.4 % and 5.3 % high (2107 and 4212
        // N/m, 2026-12-18), the plant's sensor reading 5 % above its spring loads as in the press
        // oracles of crates/sim/tests/physics.rs (docs/plant.md).
        let k = c.stiffness_n_per_m;
        assert!(
            (k - b.stiffness_n_per_m).abs() < 0.07 * b.stiffness_n_per_m,
            "{c:?}"
        );
        // From first contact the part first rises back out of its sag under its own weight, then
        // travels the stroke.
        let sag_mm = 0.03 * 9.80665 / b.stiffness_n_per_m * 1e3;
        let stroke = c.stroke_mm.expect("it bottoms out");
        assert!((stroke - (b.stroke_m * 1e3 + sag_mm)).abs() < 0.1, "{c:?}");
        assert!(c.rms_residual_n < 0.1, "{c:?}");
        assert!(c.bottomed_stiffness_n_per_m.unwrap() > 100.0 * k, "{c:?}");
    }
}
