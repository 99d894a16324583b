//! The paper's experiment and its variations on the rapier plant, through the whole runtime.

mod common;

use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
use cellctl_runtime::config::ControllerKind;
use cellctl_runtime::record::EndReason;

fn run(
    scenario: Scenario,
    controller: ControllerKind,
    f: impl FnOnce(&mut ExperimentSpec),
) -> cellctl_lab::experiment::ExperimentResult {
    let mut spec = ExperimentSpec::new(scenario, controller);
    f(&mut spec);
    run_experiment(&spec, None).expect("experiment runs")
}

#[test]
fn hammer_contact_is_held_at_the_setpoint_by_both_controllers() {
    for c in [ControllerKind::FuzzyPi, ControllerKind::Pi] {
        let r = run(Scenario::Hammer, c, |_| {});
        assert_eq!(r.end, EndReason::ContactHeld, "{c:?}: {:?}", r.faults);
        assert!(r.contact && !r.placed && r.faults.is_empty());
        assert!(
            r.steady_state_error_n.unwrap().abs() < 0.5,
            "{c:?}: {:?}",
            r.steady_state_error_n
        );
        assert!(r.settling_time_s.is_some());
    }
}

#[test]
fn free_and_offset_placements_complete_under_force_control() {
    for (scenario, offset_mm) in [
        (Scenario::Free, 0.0),
        (Scenario::Offset, -10.0),
        (Scenario::Offset, 10.0),
    ] {
        let r = run(scenario, ControllerKind::FuzzyPi, |s| {
            s.offset_mm = offset_mm
        });
        assert_eq!(
            r.end,
            EndReason::Released,
            "{scenario:?} {offset_mm}: {:?}",
            r.faults
        );
        assert!(
            r.placed,
            "{scenario:?} {offset_mm} mm: cup not resting on the tray"
        );
        assert!(r.faults.is_empty());
    }
}

#[test]
fn a_target_lower_than_the_guarded_move_reaches_is_not_placed() {
    // 30 mm lower: the search ends 20 mm below the CAD point, so there is no contact.
    let r = run(Scenario::Offset, ControllerKind::FuzzyPi, |s| {
        s.offset_mm = -30.0
    });
    // No contact within the band is its own outcome: the robot stays at the search's end with
    // the vacuum on (the part kept), exit 4.
    assert_eq!(r.end, EndReason::NoContact);
    assert_eq!(r.exit_code, cellctl_runtime::exit::NO_CONTACT);
    assert!(!r.contact && !r.placed);
    let last_vacuum = r.events.iter().rev().find_map(|e| match e.event {
        cellctl_runtime::record::Event::Vacuum { on } => Some(on),
        _ => None,
    });
    assert_eq!(last_vacuum, Some(true), "the part is kept");
}

#[test]
fn stiff_wall_holds_the_lateral_force() {
    let r = run(Scenario::StiffWall, ControllerKind::FuzzyPi, |_| {});
    assert_eq!(r.end, EndReason::ContactHeld, "{:?}", r.faults);
    assert_eq!(r.axes.len(), 1);
    assert_eq!(r.axes[0].axis, 0, "Fx is the controlled axis");
    assert!(
        r.steady_state_error_n.unwrap().abs() < 0.5,
        "{:?}",
        r.axes[0]
    );
}

#[test]
fn an_impact_on_a_rigid_object_trips_the_force_limit_and_backs_off() {
    // A rigid grasp and a cell configured for soft contacts (10³ N/m) approaches at the capped
    // 20 mm/s: the hammer at 10⁶ N/m is an impact the loop cannot absorb.
    let r = run(Scenario::Hammer, ControllerKind::FuzzyPi, |s| {
        s.stiffness_n_per_m = Some(1e6);
        s.variant.bellows = Some(false);
        s.config.approach.k_max_n_per_m = 1e3;
    });
    assert_eq!(r.end, EndReason::Fault);
    assert_eq!(r.faults, vec!["force-limit"]);
    assert_eq!(r.exit_code, 11);
}

#[test]
fn same_scenario_and_seed_give_the_same_digest() {
    let a = run(Scenario::Hammer, ControllerKind::Pi, |_| {});
    let b = run(Scenario::Hammer, ControllerKind::Pi, |_| {});
    assert_eq!(a.digest, b.digest);
    let c = run(Scenario::Hammer, ControllerKind::Pi, |s| s.seed = 7);
    assert_ne!(a.digest, c.digest);
}

#[test]
fn a_robot_base_calibration_error_is_absorbed_by_force_control() {
    // The real base sits 8 mm higher than calibrated: contact comes late, the guarded move finds it.
    let r = run(Scenario::Free, ControllerKind::FuzzyPi, |s| {
        s.base_error_mm = [0.0, 0.0, 8.0]
    });
    assert!(r.contact && r.faults.is_empty(), "{:?}", r.faults);
    assert_eq!(r.end, EndReason::Released);
}

/// Pinned digest of `cellctl experiment --scenario hammer --controller pi --seed 1` with the default
/// loop configuration. A change means the recorded behaviour changed: find out why before updating.
// Changed with the contact issue: bellows on, first-order-hold streaming, gains scheduled from k̂.
// Changed with the speed and log issues: protobuf channels and raw samples in batches (the decoded
// values of the old and new logs were compared: see the session note), contact prediction 0.5 mm
// instead of 2 cm. Changed with the run-log scene (`/scene`, `/scene/tf`, `/scene/contact` added;
// the other channels' messages unchanged, which `the_scene_adds_channels_and_changes_no_other`
// checks for the fuzzy-PI run). Changed with the plant issue: friction solved in rapier's bias pass
// too (`PlantConfig::friction_in_bias_pass`; peak 5.498 → 5.616 N, settling 0.186 → 0.187 s,
// steady-state error unchanged to 0.1 mN). The bellows' stroke as a joint limit and the grasped cup
// out of the gripper's contact solver changed no bit of this run. Changed with 8 solver iterations
// instead of 4 (`PlantConfig::solver_iterations`: with 4 a held contact read 5 % above the load
// MuJoCo computes for the same flange motion, with 8 1.3 %; peak 5.616 → 5.610 N).
const HAMMER_PI_SEED1: &str = "d39340bae804d75879c2d6dd3f0de27fe65aefc827c0cdcecd6086ce855d3894";

#[test]
fn hammer_digest_is_pinned() {
    let r = run(Scenario::Hammer, ControllerKind::Pi, |_| {});
    assert_eq!(r.digest, HAMMER_PI_SEED1);
}

/// The same for the fuzzy-PI controller, pinned before the fast fuzzy step (speed issue) so that
/// the step's rewrite is shown to change no recorded value. Moved with `HAMMER_PI_SEED1` (the
/// log encoding, contact prediction, the scene, friction in the bias pass: peak 5.053 → 5.049 N;
/// 8 solver iterations: 5.049 → 5.050 N).
const HAMMER_FUZZY_PI_SEED1: &str =
    "228199c395a80b5997726049ec139e51d8f86f849d1bf6a673d76fd4c7bcb083";

/// The same run's digest over every channel but the scene's: the value pinned before the scene
/// channels existed, moved since only with the plant's friction and its solver iterations (as the
/// two pins above).
const HAMMER_FUZZY_PI_SEED1_WITHOUT_SCENE: &str =
    "1191b45b5cf089ad9ebff6bdcdb7787c3dc3d097159de0c68f073e035c436c11";

#[test]
fn hammer_fuzzy_pi_digest_is_pinned() {
    let r = run(Scenario::Hammer, ControllerKind::FuzzyPi, |_| {});
    assert_eq!(r.digest, HAMMER_FUZZY_PI_SEED1);
}

#[test]
fn the_scene_adds_channels_and_changes_no_other() {
    use cellctl_runtime::record::StreamDigest;
    let path = common::tmp("issue4", "hammer-scene.mcap");
    let spec = ExperimentSpec::new(Scenario::Hammer, ControllerKind::FuzzyPi);
    let r = run_experiment(&spec, Some(&path)).unwrap();
    let log = cellctl_runtime::recorder::read_log(&path).unwrap();
    let (mut all, mut without) = (StreamDigest::default(), StreamDigest::default());
    for m in &log.messages {
        all.update(&m.topic, m.log_time_ns, &m.data);
        if !m.topic.starts_with("/scene") {
            without.update(&m.topic, m.log_time_ns, &m.data);
        }
    }
    // The file holds what the in-memory digest saw, in the same order.
    assert_eq!(all.hex(), r.digest);
    assert_eq!(without.hex(), HAMMER_FUZZY_PI_SEED1_WITHOUT_SCENE);
    assert!(all.messages() > without.messages() + 600);
    let _ = std::fs::remove_file(&path);
}

fn cell() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cell/cell.toml")
}

#[test]
fn the_cad_cell_drives_the_hammer_experiment() {
    // cadpath plans the example cell; its first transfer is the nominal path, its table, fixture and
    // tray the plant; the hammer lies on the first target.
    let r = run(Scenario::Hammer, ControllerKind::FuzzyPi, |s| {
        s.cell = Some(cell())
    });
    assert_eq!(r.end, EndReason::ContactHeld, "{:?}", r.faults);
    assert!(r.contact && !r.placed);
    assert!(r.steady_state_error_n.unwrap().abs() < 0.5);
}

#[test]
fn the_cad_cell_places_on_a_tray_10_mm_lower_than_drawn() {
    let r = run(Scenario::Offset, ControllerKind::FuzzyPi, |s| {
        s.cell = Some(cell())
    });
    assert_eq!(r.end, EndReason::Released, "{:?}", r.faults);
    assert!(r.placed);
    let e = run_experiment(
        &ExperimentSpec {
            cell: Some(cell()),
            ..ExperimentSpec::new(Scenario::StiffWall, ControllerKind::Pi)
        },
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("with --cell"), "{e}");
}
