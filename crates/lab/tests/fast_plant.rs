//! The fast plant validated against the full (rapier) plant on every cell of the contact benchmark,
//! both controllers: the same verdicts (fault, settled, lost contact) and peaks within 10 %, first
//! touch within 10 ms. The full plant itself is checked against an independent lumped model in
//! `plant_reference.rs`. Cells where the full plant disagrees with that reference are compared here
//! too, with their measured gap named.

use cellctl_lab::bench::{all_cells, contact_bench, ContactCell};
use cellctl_lab::fastplant::PlantKind;
use cellctl_runtime::config::{ControllerKind, LoopConfig};

/// Cells (`controller link k cad-error`) where the full plant disagrees with the lumped reference
/// (`plant_reference.rs`, `KNOWN_DISAGREEMENTS`): the fast plant, a model of the same chain, sides
/// with the reference there, so its peak may differ from the full plant's by this much.
const FULL_PLANT_OFF: &[(&str, f64)] = &[
    ("fuzzy-pi stream-1khz 1000 0", 0.30),
    ("fuzzy-pi stream-1khz 1000 8", 0.30),
    ("pi stream-1khz 1000 0", 0.30),
    ("pi stream-1khz 1000 8", 0.30),
];

fn name(c: &ContactCell) -> String {
    format!(
        "{} {} {} {}",
        c.controller,
        c.link.name(),
        c.stiffness_n_per_m,
        c.cad_error_mm
    )
}

#[test]
fn the_fast_plant_gives_the_full_plants_verdicts_on_every_benchmark_cell() {
    let controllers = [ControllerKind::FuzzyPi, ControllerKind::Pi];
    let cells = all_cells();
    let full = contact_bench(&cells, &controllers, PlantKind::Full, 2).unwrap();
    let fast = contact_bench(&cells, &controllers, PlantKind::Fast, 2).unwrap();
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for (a, b) in full.cells.iter().zip(&fast.cells) {
        assert_eq!(name(a), name(b));
        assert_eq!((a.plant, b.plant), (PlantKind::Full, PlantKind::Fast));
        let n = name(a);
        let err = (a.peak_force_n - b.peak_force_n).abs() / a.peak_force_n;
        let allowed = FULL_PLANT_OFF
            .iter()
            .find(|(c, _)| *c == n)
            .map_or(0.10, |(_, tol)| *tol);
        if allowed == 0.10 {
            worst = worst.max(err);
        }
        eprintln!(
            "{n}: full peak {:.2} N settled {} faults {:?} | fast peak {:.2} N settled {} faults {:?}",
            a.peak_force_n, a.settled, a.faults, b.peak_force_n, b.settled, b.faults
        );
        let mut why = Vec::new();
        if err > allowed {
            why.push(format!(
                "peak off by {:.0} % (> {:.0} %)",
                err * 100.0,
                allowed * 100.0
            ));
        }
        if a.faults.is_empty() != b.faults.is_empty() {
            why.push("fault verdicts differ".into());
        }
        if a.settled != b.settled {
            why.push("settled verdicts differ".into());
        }
        if a.lost_contact != b.lost_contact {
            why.push("lost-contact verdicts differ".into());
        }
        // First touch is where the filtered force passes a tenth of the setpoint: on a soft block
        // through a slow link the force rises at under 2 N/s there, so 10 ms is 0.02 N. Allowed:
        // 10 ms, or the time the force takes to rise 0.05 N at k_chain·v.
        let link = cellctl_lab::simcell::link_of(&a.link.servo());
        let v = cellctl_runtime::approach::guarded_speed_m_s(&LoopConfig::default(), &link);
        let bellows = cellsim::Bellows::default().stiffness_n_per_m;
        let k_chain = 1.0 / (1.0 / bellows + 1.0 / a.stiffness_n_per_m);
        let touch_tol = 0.010f64.max(0.05 / (k_chain * v));
        match (a.first_touch_s, b.first_touch_s) {
            (Some(x), Some(y)) if (x - y).abs() > touch_tol => {
                why.push(format!(
                    "first touch {x:.4} s and {y:.4} s, more than {:.0} ms apart",
                    touch_tol * 1e3
                ));
            }
            (Some(_), None) | (None, Some(_)) => why.push("only one touched".into()),
            _ => {}
        }
        if !why.is_empty() {
            failures.push(format!("{n}: {}", why.join(", ")));
        }
    }
    eprintln!(
        "worst peak difference outside the listed cells: {:.1} %",
        worst * 100.0
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_fast_plant_models_the_contact_scenario_only() {
    use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
    let mut spec = ExperimentSpec::new(Scenario::Hammer, ControllerKind::FuzzyPi);
    spec.variant.plant = PlantKind::Fast;
    let e = run_experiment(&spec, None).unwrap_err().to_string();
    assert!(e.contains("plant") && e.contains("hammer"), "{e}");
}

#[test]
fn the_fast_plant_is_deterministic() {
    use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
    let mut spec = ExperimentSpec::new(Scenario::Contact, ControllerKind::FuzzyPi);
    spec.variant.plant = PlantKind::Fast;
    spec.variant.cad_error_mm = 8.0;
    let a = run_experiment(&spec, None).unwrap();
    let b = run_experiment(&spec, None).unwrap();
    assert_eq!(a.digest, b.digest);
    spec.seed = 2;
    assert_ne!(run_experiment(&spec, None).unwrap().digest, a.digest);
}
