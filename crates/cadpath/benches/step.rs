//! Reading a STEP assembly (the `step` feature): `read_step_100` reads `benches/data/cell100.step`
//! (100 instances of ten products, a box or a cylinder each, in four rotated sub-assemblies;
//! written by OpenCASCADE's writer through OCP: `tests/step/write_cells.py --many 100`) — parsing,
//! OCCT's translation into its document, the walk, each instance's exact bounds and its
//! tessellation copied to the world frame, and the assembly nodes. Target (issue 32): ≤ 1 s.

use std::hint::black_box;
use std::path::PathBuf;

use cadpath::assembly::UpAxis;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/data/cell100.step");
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    g.bench_function("read_step_100", |b| {
        b.iter(|| {
            let nodes = cadpath::step::load(black_box(&file), UpAxis::Z).unwrap();
            assert_eq!(nodes.iter().filter(|n| n.aabb.is_some()).count(), 100);
            black_box(nodes)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
