//! Another controller linking the crate: its own 1 kHz loop around its own plant.
//!
//! The plant is a tool pressed against a spring (stiffness 20 kN/m) by a position-controlled axis that
//! follows its command through a first-order lag (time constant 8 ms). The controller regulates the
//! contact force to 10 N with fuzzy-PI, then the same loop is run with PI for comparison.
//!
//! Run with `cargo run -p fuzzy-pi --example spring_contact`.

use fuzzy_pi::{Controller, Defuzz, FuzzyPi, Gains, Limits, Mamdani, Pi, TABLE_1};

const DT_S: f64 = 1e-3;
const STIFFNESS_N_PER_M: f64 = 20_000.0;
const LAG_S: f64 = 0.008;
const SETPOINT_N: f64 = 10.0;

/// Runs 1.5 s of the loop and returns (peak force, final force) in N.
fn run(controller: &mut dyn Controller) -> (f64, f64) {
    let mut position_m: f64 = 0.0; // axis position; contact surface at 0, pressing is positive
    let mut peak: f64 = 0.0;
    let mut force = 0.0;
    for _ in 0..1500 {
        force = STIFFNESS_N_PER_M * position_m.max(0.0);
        peak = peak.max(force);
        let step = controller
            .step(SETPOINT_N - force)
            .expect("finite plant output");
        let command_m = step.u * 1e-3; // controller output in mm
        position_m += (command_m - position_m) * DT_S / LAG_S;
    }
    (peak, force)
}

fn main() -> Result<(), fuzzy_pi::FuzzyError> {
    let limits = Limits::symmetric(0.02, 5.0)?; // ≤ 0.02 mm per ms, ≤ 5 mm in total
    let mut fuzzy = FuzzyPi::new(
        Mamdani::new(TABLE_1, Defuzz::Singleton),
        Gains::new(0.05, 0.05, 0.02)?,
        limits,
    );
    let mut pi = Pi::new(Gains::new(0.02, 0.001, 0.0)?, limits);
    for (name, c) in [
        ("fuzzy-PI", &mut fuzzy as &mut dyn Controller),
        ("PI", &mut pi),
    ] {
        let (peak, last) = run(c);
        println!(
            "{name:9} setpoint {SETPOINT_N:.1} N  peak {peak:6.2} N  final {last:6.2} N  overshoot {:5.1} %",
            100.0 * (peak - SETPOINT_N).max(0.0) / SETPOINT_N
        );
    }
    Ok(())
}
