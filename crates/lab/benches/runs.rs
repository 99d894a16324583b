//! One whole closed-loop `hammer` run (rapier plant, 8 kHz sensor, fuzzy-PI) and one runtime run on
//! the spring test plant. `cargo bench --bench runs`.

use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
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
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
