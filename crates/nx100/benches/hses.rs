//! HSES codec and loopback round-trip benchmarks (targets: encode + decode < 200 ns; loopback
//! round trip p50 < 100 µs; `cellctl robot bench` reports p50/p99 and the sustained rate).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::client::{Client, ClientConfig};
use nx100::hses::command::{MoveCartesian, Record, Request};
use nx100::hses::header::ReplyHeader;
use nx100::hses::units::{Micrometres, Speed, TenThousandthDeg};

fn codec(c: &mut Criterion) {
    c.bench_function("status_read_encode_decode", |b| {
        b.iter(|| {
            let bytes = black_box(&Request::STATUS).encode(black_box(0x2A)).unwrap();
            black_box(Request::decode(&bytes).unwrap())
        })
    });
    let m = Request::MoveCartesian(MoveCartesian {
        kind: 2,
        robot_group: 1,
        speed: Speed::LinearTenthMmS(500),
        frame: 16,
        xyz: [450_000, 150_000, 300_000].map(Micrometres),
        rxyz: [1_800_000, 0, 0].map(TenThousandthDeg),
        figure: 0,
        extended_figure: 0,
        tool: 0,
        user_frame: 0,
    });
    c.bench_function("cartesian_move_encode_decode", |b| {
        b.iter(|| {
            let bytes = black_box(&m).encode(black_box(0x2C)).unwrap();
            black_box(Request::decode(&bytes).unwrap())
        })
    });
    let reply = ReplyHeader {
        division: nx100::hses::header::Division::Robot,
        request_id: 1,
        block: 0x8000_0000,
        service: 0x81,
        status: 0,
        added: [None, None],
    }
    .encode(&[0; 52])
    .unwrap();
    c.bench_function("position_reply_decode", |b| {
        b.iter(|| {
            let (h, d) = ReplyHeader::decode(black_box(&reply)).unwrap();
            black_box((h, nx100::hses::reply::position(d).unwrap()))
        })
    });
}

fn loopback(c: &mut Criterion) {
    let ctl = Controller::new(
        EmulatorConfig::default(),
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let e = Emulator::spawn(ctl, ServerConfig::loopback(0, 0)).unwrap();
    let mut client =
        Client::with_addrs(e.robot_addr, e.file_addr, ClientConfig::default()).unwrap();
    c.bench_function("loopback_read_position_round_trip", |b| {
        b.iter(|| black_box(client.read(Record::Position, 101, 0).unwrap()))
    });
}

criterion_group!(benches, codec, loopback);
criterion_main!(benches);
