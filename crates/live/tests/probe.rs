//! The link probe against the emulated controller in both of its stated move semantics: it must
//! tell them apart and leave the robot where it found it.

use std::time::Duration;

use cellctl_live::probe::probe;
use cellctl_runtime::cell::MoveSemantics;
use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::client::{Client, ClientConfig};

const HOME: [f64; 6] = [400.0, 0.0, 300.0, 180.0, 0.0, 0.0];

fn emulator(refuse_move_while_moving: bool) -> Emulator {
    let cfg = EmulatorConfig {
        servo: true,
        refuse_move_while_moving,
        ..EmulatorConfig::default()
    };
    let ctl = Controller::new(cfg, Box::new(PointRobot::new(HOME)));
    Emulator::spawn(ctl, ServerConfig::loopback(0, 0)).expect("bind loopback")
}

fn client(e: &Emulator) -> Client {
    let cfg = ClientConfig {
        timeout: Duration::from_millis(250),
        ..ClientConfig::default()
    };
    Client::with_addrs(e.robot_addr, e.file_addr, cfg).unwrap()
}

#[test]
fn a_replacing_controller_is_measured_as_streaming() {
    let e = emulator(false);
    let mut c = client(&e);
    let p = probe(&mut c).expect("probe");
    assert_eq!(p.semantics, MoveSemantics::Replace, "{p:?}");
    assert_eq!(p.link.semantics, MoveSemantics::Replace);
    // Loopback: sub-millisecond round trips (tolerant of this machine's stalls).
    assert!(p.round_trip_s < 0.05, "{p:?}");
    assert!(p.feedback_s > 0.0 && p.feedback_s < 0.5, "{p:?}");
    let here = c.position(true).unwrap().mm_deg().0;
    for (a, b) in here.iter().zip(&HOME[..3]) {
        assert!((a - b).abs() < 0.02, "left at {here:?}");
    }
}

#[test]
fn a_controller_that_refuses_moves_while_running_is_measured_as_move_and_wait() {
    let e = emulator(true);
    let mut c = client(&e);
    let p = probe(&mut c).expect("probe");
    assert_eq!(p.semantics, MoveSemantics::Wait, "{p:?}");
    // A 0.5 mm move at 10 mm/s takes 50 ms; running clears after it.
    assert!(p.step_s >= 0.05 && p.step_s < 1.0, "{p:?}");
    assert!((p.link.latency_s - p.step_s).abs() < 1e-12);
    let here = c.position(true).unwrap().mm_deg().0;
    for (a, b) in here.iter().zip(&HOME[..3]) {
        assert!((a - b).abs() < 0.02, "left at {here:?}");
    }
}
