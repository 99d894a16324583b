//! The emulated controller on arbitrary datagram sequences, on both ports: it must never panic
//! and every reply must be a well-formed HSES datagram.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::header::ReplyHeader;

fuzz_target!(|b: &[u8]| {
    let mut c = Controller::new(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let peer = "127.0.0.1:4000".parse().unwrap();
    // Split the input into datagrams at 0xFF 0xFF markers so sequences (transfers) are explored.
    for dgram in b.split(|&x| x == 0xFF).filter(|d| !d.is_empty()) {
        for reply in [c.handle_robot(dgram), c.handle_file(peer, dgram)]
            .into_iter()
            .flatten()
        {
            let (_, d) = ReplyHeader::decode(&reply).expect("emulator replies decode");
            assert_eq!(reply.len(), 32 + d.len());
        }
        c.advance(0.004);
    }
});
