//! The iceoryx2 sensor stream: publish one sample and receive it (same process, shared memory).
//! `cargo bench --bench stream`; `cellctl stream-bench` measures the 8 kHz stream across threads.

use std::hint::black_box;

use cellctl_live::stream::{FtPublisher, FtSubscriber};
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let service = format!("cellctl/bench/criterion-{}", std::process::id());
    let mut sub = FtSubscriber::new(&service).unwrap();
    let mut publ = FtPublisher::new(&service).unwrap();
    let w = [0.1, -0.2, 5.0, 0.01, 0.02, 0.0];
    c.bench_function("stream_publish_receive_one_sample", |b| {
        b.iter(|| {
            publ.publish(black_box(1), black_box(&w), 0).unwrap();
            black_box(sub.drain_latest().unwrap().expect("sample"))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
