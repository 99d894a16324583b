//! The client's hot path — a cartesian move, a position read and a status read per control
//! cycle, as `cellctl run` does — allocates nothing on the calling thread once warm. Counted with a
//! global allocator that counts per thread, so the emulator's own threads do not disturb the count.

#[path = "../../../tests/common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocs, assert_counting};

use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::client::{Client, ClientConfig};
use nx100::hses::command::MoveCartesian;
use nx100::hses::units::{Micrometres, Speed, TenThousandthDeg};

#[test]
fn moves_and_position_reads_do_not_allocate() {
    // The counter counts (a check that cannot fail proves nothing).
    assert_counting();
    let ctl = Controller::new(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let e = Emulator::spawn(ctl, ServerConfig::loopback(0, 0)).unwrap();
    let mut c = Client::with_addrs(e.robot_addr, e.file_addr, ClientConfig::default()).unwrap();
    let step = |c: &mut Client, k: i32| {
        let m = MoveCartesian {
            kind: 2,
            robot_group: 1,
            speed: Speed::LinearTenthMmS(1000),
            frame: 16,
            xyz: [
                Micrometres(400_000 + k * 10),
                Micrometres(0),
                Micrometres(300_000),
            ],
            rxyz: [
                TenThousandthDeg(1_800_000),
                TenThousandthDeg(0),
                TenThousandthDeg(0),
            ],
            figure: 0,
            extended_figure: 0,
            tool: 0,
            user_frame: 0,
        };
        c.move_cartesian(m).unwrap();
        let p = c.position(true).unwrap();
        assert!(p.axes[0] >= 400_000);
        assert!(c.status().unwrap().remote());
    };
    for k in 0..50 {
        step(&mut c, k); // warm up: buffers grow once
    }
    let before = allocs();
    for k in 50..1050 {
        step(&mut c, k);
    }
    assert_eq!(allocs() - before, 0, "allocations in 1000 control cycles");
}
