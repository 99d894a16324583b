//! The fuzzy-step workloads of `cellctl_lab::fuzzybench` under criterion (the same code and
//! names as `cellctl fuzzy bench`). Run with `cargo bench -p cellctl-lab --bench fuzzy`.

use std::hint::black_box;

use cellctl_lab::fuzzybench::{visit_all, Visit, Workload};
use criterion::{criterion_group, criterion_main, Criterion};

struct Criterion_<'a>(&'a mut Criterion);

impl Visit for Criterion_<'_> {
    fn visit<W: Workload>(&mut self, mut w: W) {
        let mut k = 0usize;
        self.0.bench_function(W::NAME, |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                black_box(w.step(k))
            })
        });
    }
}

fn fuzzy(c: &mut Criterion) {
    visit_all(&mut Criterion_(c));
}

criterion_group!(benches, fuzzy);
criterion_main!(benches);
