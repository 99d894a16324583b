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

/// A closed-form press (no force above the surface, 2000 N/m through an 8 mm stroke, 2·10⁴ N/m
/// after) sampled every 0.05 mm, with one spurious 1 N reading 2 mm above the surface (a live
/// link's stalled tick): the fit still finds the contact, the stiffness and the stroke.
#[test]
fn one_spurious_reading_above_the_surface_is_not_the_contact() {
    let (k1, k2, stroke_m, z0) = (2000.0, 2e4, 0.008, 0.1);
    let force = |z: f64| {
        let d = z0 - z;
        if d <= 0.0 {
            0.0
        } else if d <= stroke_m {
            k1 * d
        } else {
            k1 * stroke_m + k2 * (d - stroke_m)
        }
    };
    let mut samples: Vec<(f64, f64)> = (0..400)
        .map(|i| z0 + 0.005 - i as f64 * 5e-5)
        .map(|z| (z, force(z)))
        .take_while(|(_, f)| *f < 40.0)
        .collect();
    let spike = samples.iter().position(|(z, _)| *z <= z0 + 0.002).unwrap();
    samples[spike].1 = 1.0;
    let c = cellctl_lab::calibrate::fit(&samples, 0.2).unwrap();
    assert!((c.stiffness_n_per_m - k1).abs() < 0.01 * k1, "{c:?}");
    assert!((c.stroke_mm.unwrap() - stroke_m * 1e3).abs() < 0.1, "{c:?}");
    // A reading above the threshold now and then, never three in a row: no contact.
    let flicker: Vec<(f64, f64)> = (0..100)
        .map(|i| (0.2 - i as f64 * 1e-4, if i % 3 == 0 { 0.5 } else { 0.0 }))
        .collect();
    let e = cellctl_lab::calibrate::fit(&flicker, 0.2).unwrap_err();
    assert!(e.to_string().contains("no contact"), "{e}");
}
