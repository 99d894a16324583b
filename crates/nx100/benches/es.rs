//! NX100 Ethernet Server codec benchmarks (target: encode + decode < 300 ns each for RSTATS and
//! MOVL). "Encode + decode" is a client's command encoding plus the server's header and data
//! parsing, and the answer's encoding plus the client's answer parsing.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nx100::es::{parse_header, take_answer, take_line, Answer, Command, MoveTarget};

fn round_trip(c: &Command, answer: &Answer) -> usize {
    let wire = c.encode();
    let b = wire.as_bytes();
    let Ok(Some((header, used))) = take_line(b, true) else {
        return 0;
    };
    let Ok(h) = parse_header(header) else {
        return 0;
    };
    let data = if h.size == 0 {
        ""
    } else {
        match take_line(&b[used..], true) {
            Ok(Some((d, _))) => d,
            _ => return 0,
        }
    };
    let Ok(parsed) = Command::parse(&h.name, data) else {
        return 0;
    };
    let reply = answer.encode();
    let n = match take_answer(reply.as_bytes(), false) {
        Ok(Some((_, n))) => n,
        _ => 0,
    };
    usize::from(parsed == *c) + n
}

fn codec(c: &mut Criterion) {
    let rstats = Command::Rstats;
    let data = Answer::Data("194,64".into());
    c.bench_function("es_rstats_encode_decode", |b| {
        b.iter(|| black_box(round_trip(black_box(&rstats), black_box(&data))))
    });
    let movl = Command::Movl {
        orientation: false,
        speed: 100.0,
        target: MoveTarget {
            coord: 0,
            xyz_mm: [353.769, 202.779, 120.658],
            rxyz_deg: [-1.34, 35.78, 27.84],
            figure: 0,
            tool: 1,
            ext: [0; 6],
        },
    };
    c.bench_function("es_movl_encode_decode", |b| {
        b.iter(|| black_box(round_trip(black_box(&movl), black_box(&Answer::Done))))
    });
}

criterion_group!(benches, codec);
criterion_main!(benches);
