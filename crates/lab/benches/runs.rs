//! One whole closed-loop `hammer` run (rapier plant, 8 kHz sensor, fuzzy-PI), one runtime run on
//! the spring test plant, and the contact trial (the benchmark's cell, 8 mm CAD error, 7.05 s
//! simulated) on the full and on the fast plant. `cargo bench --bench runs`.

use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
use cellctl_lab::fastplant::PlantKind;
use cellctl_runtime::config::ControllerKind;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("runs");
    g.sample_size(10);
    for scenario in [Scenario::Hammer, Scenario::SpringContact] {
        let spec = ExperimentSpec::new(scenario, ControllerKind::FuzzyPi);
        g.bench_function(scenario.name(), |b| {
            b.iter(|| run_experiment(&spec, None).unwrap())
        });
    }
    for plant in [PlantKind::Full, PlantKind::Fast] {
        let mut spec = ExperimentSpec::new(Scenario::Contact, ControllerKind::FuzzyPi);
        spec.variant.cad_error_mm = 8.0;
        spec.variant.plant = plant;
        g.bench_function(format!("contact-{}", plant.name()), |b| {
            b.iter(|| run_experiment(&spec, None).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
