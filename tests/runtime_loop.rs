//! The force loop closed on the test plant: convergence for both controllers, each safety fault,
//! determinism.

use cellctl_lab::testplant::{InjectedFaults, SpringCell, SpringPlant};
use cellctl_runtime::clock::SimClock;
use cellctl_runtime::config::{ControllerKind, LoopConfig};
use cellctl_runtime::force_loop::{run, RunOutcome};
use cellctl_runtime::metrics::LogSeries;
use cellctl_runtime::path::Waypoints;
use cellctl_runtime::record::{EndReason, MemoryLog};
use cellctl_runtime::safety::FaultCause;

fn approach() -> Waypoints {
    // From 20 mm above the surface to 10 mm below it at 20 mm/s, then dwell.
    Waypoints::vertical_approach([0.4, 0.0, 0.02], 0.03, 0.02, 1.0)
}

fn run_with(cfg: &LoopConfig, plant: SpringPlant) -> (RunOutcome, MemoryLog, SpringCell) {
    let mut cell = SpringCell::new(plant);
    let mut log = MemoryLog::new(false);
    let mut clock = SimClock::new(cfg.schedule.tick_us as u64 * 1000);
    let out = run(cfg, &mut cell, &approach(), &mut clock, &mut log).expect("run");
    (out, log, cell)
}

fn cfg(kind: ControllerKind) -> LoopConfig {
    let mut c = LoopConfig::default();
    c.controller.kind = kind;
    c
}

#[test]
fn both_controllers_hold_the_contact_force_at_the_setpoint() {
    for kind in [ControllerKind::FuzzyPi, ControllerKind::Pi] {
        let (out, log, _) = run_with(&cfg(kind), SpringPlant::default());
        assert_eq!(out.end, EndReason::ContactHeld, "{kind:?}: {out:?}");
        assert_eq!(out.exit_code, 0);
        let s = LogSeries::from_records(&log.records);
        let m = s.axis_metrics();
        assert_eq!(m.len(), 1, "{kind:?}");
        let z = m[0];
        eprintln!("{kind:?}: {z:?}");
        assert!(z.steady_state_error.abs() < 0.3, "{kind:?}: {z:?}");
        assert!(z.settling_time_s.is_some(), "{kind:?}: {z:?}");
    }
}

/// Runs with one injected fault and checks the cause, the exit code, and the stop: the first command
/// after the fault holds the measured pose, the last one is backed off 5 mm along the tool's −Z
/// (base +Z with the tool pointing down).
fn trips(cfg: &LoopConfig, faults: InjectedFaults, cause: FaultCause, exit_code: i32) {
    let plant = SpringPlant {
        faults,
        ..SpringPlant::default()
    };
    let (out, _log, cell) = run_with(cfg, plant);
    let first = out
        .first_fault
        .unwrap_or_else(|| panic!("{cause:?} did not trip: {out:?}"));
    assert_eq!(first.cause, cause, "{out:?}");
    assert_eq!(out.exit_code, exit_code);
    assert_eq!(out.end, EndReason::Fault);
    assert!(out.faults.iter().any(|f| f.cause == cause), "latched");
    // The command task runs before the safety task within a tick: stop commands start on the next tick.
    let after: Vec<_> = cell.commands.iter().filter(|c| c.0 > first.tick).collect();
    assert!(after.len() >= 2, "stop commands sent");
    let hold = after[0].2;
    let last = after[after.len() - 1].2;
    let lift = last.translation.z - hold.translation.z;
    assert!(
        (lift - 0.005).abs() < 1e-6,
        "{cause:?}: backed off {lift} m"
    );
    assert!((last.translation.x - hold.translation.x).abs() < 1e-12);
    // Hold means: no command goes further into the contact than the hold pose.
    for c in &after {
        assert!(c.2.translation.z >= hold.translation.z - 1e-12);
    }
}

#[test]
fn force_limit_trips_exit_11() {
    let mut c = cfg(ControllerKind::FuzzyPi);
    c.safety.max_force_n = 3.0;
    trips(&c, InjectedFaults::default(), FaultCause::ForceLimit, 11);
}

#[test]
fn torque_limit_trips_exit_12() {
    let f = InjectedFaults {
        extra_load_from: Some((12_000, [0.0, 0.0, 0.0, 9.0, 0.0, 0.0])),
        ..Default::default()
    };
    trips(&cfg(ControllerKind::Pi), f, FaultCause::TorqueLimit, 12);
}

#[test]
fn silent_sensor_trips_exit_13() {
    let f = InjectedFaults {
        sensor_silent_from: Some(10_000),
        ..Default::default()
    };
    trips(
        &cfg(ControllerKind::FuzzyPi),
        f,
        FaultCause::SensorTimeout,
        13,
    );
}

#[test]
fn nan_sample_trips_exit_14() {
    let f = InjectedFaults {
        nan_at: Some(9_000),
        ..Default::default()
    };
    trips(
        &cfg(ControllerKind::FuzzyPi),
        f,
        FaultCause::SensorNonFinite,
        14,
    );
}

#[test]
fn correction_beyond_allowed_deviation_trips_exit_15() {
    // After contact the surface gives way by 50 mm: the controller chases the force downwards
    // until the correction leaves the allowed 5 mm corridor around the CAD path.
    let mut c = cfg(ControllerKind::FuzzyPi);
    c.safety.max_deviation_mm = 5.0;
    let f = InjectedFaults {
        surface_drop: Some((12_000, 0.05)),
        ..Default::default()
    };
    trips(&c, f, FaultCause::Deviation, 15);
}

#[test]
fn unacknowledged_commands_trip_exit_16() {
    let f = InjectedFaults {
        acks_stop_from: Some(4_000),
        ..Default::default()
    };
    trips(&cfg(ControllerKind::Pi), f, FaultCause::AckTimeout, 16);
}

#[test]
fn same_inputs_same_digest() {
    let a = run_with(&cfg(ControllerKind::FuzzyPi), SpringPlant::default())
        .1
        .digest();
    let b = run_with(&cfg(ControllerKind::FuzzyPi), SpringPlant::default())
        .1
        .digest();
    assert_eq!(a, b);
    let other_seed = SpringPlant {
        seed: 2,
        ..SpringPlant::default()
    };
    let c = run_with(&cfg(ControllerKind::FuzzyPi), other_seed)
        .1
        .digest();
    assert_ne!(a, c, "the seed must reach the log");
}
