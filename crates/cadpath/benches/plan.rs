//! Planning time against the size of the cell: `plan_cell_{10,100,300}` plan a generated cell
//! (`cadpath::generate::grid_cell`: N cylinders and N place targets on one table, the shipped
//! HP6) — IK of every move, the trajectory, the collision check of the swept path at 100 Hz and
//! the job. Targets (issue 18): 100 parts ≤ 100 ms, 300 parts ≤ 400 ms, growth ≤ N log N.
//! Peak memory is not measured here: `cellctl plan CELL --json` prints it (`peak_memory_mb`).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let k = cadpath::hp6().unwrap();
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for n in [10usize, 100, 300] {
        let spec = cadpath::generate::grid_cell(n);
        g.bench_function(format!("plan_cell_{n}"), |b| {
            b.iter(|| black_box(cadpath::plan::plan(black_box(&spec), &k).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
