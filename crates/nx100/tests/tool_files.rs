//! Tool files on the emulated controller: a cartesian target is the TCP of the move's (or the job
//! position's) tool, so the flange stops one tool offset short of it, and position reads report
//! the TCP of that tool. Checked with the point robot, whose pulses are its flange pose in
//! µm / 0.0001° (independent of the tool arithmetic).

use std::collections::BTreeMap;
use std::time::Duration;

use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::client::{Client, ClientConfig};
use nx100::hses::command::MoveCartesian;

fn emulator(tools: BTreeMap<u8, [f64; 6]>) -> (Emulator, Client) {
    let ctl = Controller::new(
        EmulatorConfig {
            servo: true,
            tools,
            ..EmulatorConfig::default()
        },
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.time_scale = 20.0;
    let e = Emulator::spawn(ctl, sc).unwrap();
    let c = Client::with_addrs(e.robot_addr, e.file_addr, ClientConfig::default()).unwrap();
    (e, c)
}

fn flange_mm(c: &mut Client) -> [f64; 3] {
    let p = c.position(false).unwrap().axes;
    [
        p[0] as f64 / 1000.0,
        p[1] as f64 / 1000.0,
        p[2] as f64 / 1000.0,
    ]
}

#[test]
fn a_move_with_a_tool_puts_its_tcp_on_the_target() {
    // Tool 1: a suction cup 100 mm out of the flange.
    let (_e, mut c) = emulator(BTreeMap::from([(1, [0.0, 0.0, 100.0, 0.0, 0.0, 0.0])]));
    let target = [450.0, 50.0, 200.0, 180.0, 0.0, 0.0];
    let mut m = MoveCartesian::base_mm_deg(&target, 200.0, false, false).unwrap();
    m.tool = 1;
    c.move_cartesian(m).unwrap();
    assert!(c
        .wait_idle(Duration::from_secs(10), Duration::from_millis(5))
        .unwrap());
    let p = c.position(true).unwrap();
    let (xyz, _) = p.mm_deg();
    assert_eq!(p.tool, 1);
    for i in 0..3 {
        assert!((xyz[i] - target[i]).abs() < 1e-3, "TCP {xyz:?}");
    }
    // Tool Z points down (Rx 180°): the flange is 100 mm above the TCP.
    let f = flange_mm(&mut c);
    assert!(
        (f[2] - 300.0).abs() < 1e-3 && (f[0] - 450.0).abs() < 1e-3,
        "flange {f:?}"
    );
    // Tool 0 (no file) is the bare flange.
    let mut m0 = MoveCartesian::base_mm_deg(&target, 200.0, false, false).unwrap();
    m0.tool = 0;
    c.move_cartesian(m0).unwrap();
    assert!(c
        .wait_idle(Duration::from_secs(10), Duration::from_millis(5))
        .unwrap());
    assert!((flange_mm(&mut c)[2] - 200.0).abs() < 1e-3);
}

#[test]
fn a_job_position_of_tool_1_is_reached_with_tool_1() {
    let (_e, mut c) = emulator(BTreeMap::from([(1, [0.0, 0.0, 100.0, 0.0, 0.0, 0.0])]));
    let job = "/JOB\r\n//NAME T1\r\n//POS\r\n///NPOS 1,0,0,0,0,0\r\n///TOOL 1\r\n///POSTYPE BASE\r\n\
///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0\r\nC00000=420.000,10.000,250.000,180.0000,0.0000,0.0000\r\n\
//INST\r\n///DATE 2026/01/01 00:00\r\n///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\n\
MOVL C00000 V=200.0\r\nEND\r\n";
    c.upload("T1.JBI", job.as_bytes()).unwrap();
    c.select_job("T1").unwrap();
    c.start_job().unwrap();
    assert!(c
        .wait_idle(Duration::from_secs(10), Duration::from_millis(5))
        .unwrap());
    let (xyz, _) = c.position(true).unwrap().mm_deg();
    assert!((xyz[2] - 250.0).abs() < 1e-3, "TCP {xyz:?}");
    assert!((flange_mm(&mut c)[2] - 350.0).abs() < 1e-3);
}
