//! IK per pose, FK, planning the example cell, JBI write/parse. `cargo bench -p cadpath`.

use std::hint::black_box;

use cadpath::jbi::{Job, Target};
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let k = cadpath::hp6().unwrap();
    let qs: Vec<[f64; 6]> = (0..64)
        .map(|i| {
            let t = i as f64 * 0.37;
            [
                0.8 * t.sin(),
                0.3 + 0.4 * (1.3 * t).sin(),
                0.3 * (0.7 * t).cos(),
                1.5 * (0.9 * t).sin(),
                0.6 + 0.5 * (1.1 * t).cos(),
                2.0 * t.sin(),
            ]
        })
        .collect();
    let poses: Vec<_> = qs.iter().map(|q| k.fk(q)).collect();
    let mut i = 0;
    c.bench_function("ik_closest_hp6", |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(k.ik(black_box(&poses[i]), &qs[i]).ok())
        })
    });
    c.bench_function("fk_urdf_hp6", |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(k.fk(black_box(&qs[i])))
        })
    });
    let cell_path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.toml");
    let mut spec: cadpath::plan::CellSpec =
        toml::from_str(&std::fs::read_to_string(&cell_path).unwrap()).unwrap();
    // Read the assembly once: the bench measures planning (IK, trajectory, collision check at
    // 100 Hz, job), not file reading.
    let nodes = cadpath::assembly::load(
        &cell_path.with_file_name("cell.gltf"),
        spec.up_axis.unwrap_or_default(),
        1.0,
    )
    .unwrap();
    spec.part = cadpath::plan::parts_from_assembly(&nodes);
    c.bench_function("plan_example_cell", |b| {
        b.iter(|| black_box(cadpath::plan::plan(&spec, &k).unwrap()))
    });
    let plan = cadpath::plan::plan(&spec, &k).unwrap();
    c.bench_function("jbi_write", |b| {
        b.iter(|| black_box(plan.job.write(Target::Dx100).unwrap()))
    });
    let text = plan.job.write(Target::Dx100).unwrap();
    c.bench_function("jbi_parse", |b| {
        b.iter(|| black_box(Job::parse(&text, "PICKPLC.JBI").unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
