//! The Ethernet Server client against the emulated controller's Ethernet Server, over loopback:
//! reads, control commands, moves and their refusals with the documented interpreter messages,
//! Keep-Alive counting and transparent reconnection, and the HSES side seeing the same state.

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::es::client::{EsClient, EsConfig};
use nx100::hses::client::{Client, ClientConfig};

fn emulator(cfg: EmulatorConfig) -> Emulator {
    let ctl = Controller::new(
        cfg,
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.es = Some(SocketAddr::from(([127, 0, 0, 1], 0)));
    sc.time_scale = 20.0;
    Emulator::spawn(ctl, sc).unwrap()
}

fn es(e: &Emulator, keep_alive: i32) -> EsClient {
    let a = e.es_addr.unwrap();
    EsClient::new(
        "127.0.0.1",
        a.port(),
        EsConfig {
            timeout: Duration::from_secs(2),
            keep_alive,
        },
    )
    .unwrap()
}

fn wait_idle(c: &mut EsClient) {
    let t0 = Instant::now();
    while c.status().unwrap().running() {
        assert!(t0.elapsed() < Duration::from_secs(10), "still running");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn reads_and_control_agree_with_the_hses_side() {
    let e = emulator(EmulatorConfig::default());
    let mut c = es(&e, -1);
    let s = c.status().unwrap();
    assert!(s.play() && s.remote() && !s.servo_on(), "{s:?}");
    c.servo(true).unwrap();
    let mut h = Client::with_addrs(e.robot_addr, e.file_addr, ClientConfig::default()).unwrap();
    assert!(
        h.status().unwrap().servo_on(),
        "HSES sees the servo ES switched on"
    );
    let (pose, tool) = c.position().unwrap();
    assert_eq!((pose, tool), ([400.0, 0.0, 300.0, 180.0, 0.0, 0.0], 0));
    c.write_d(5, -1234).unwrap();
    assert_eq!(c.read_d(5).unwrap(), -1234);
    c.hold(true).unwrap();
    assert!(h.status().unwrap().hold_command());
    c.hold(false).unwrap();
    assert!(c.alarms().unwrap().is_empty());
    assert_eq!(c.stats.sessions, 1, "one Keep-Alive session for all of it");
}

#[test]
fn moves_run_and_refusals_carry_the_interpreter_message() {
    let e = emulator(EmulatorConfig::default());
    let mut c = es(&e, -1);
    // Servo off: a move is refused with 2070, the same code HSES gives (0x2070).
    let target = [450.0, 20.0, 250.0, 180.0, 0.0, 0.0];
    let err = c.move_to(&target, 100.0, false, 0).unwrap_err();
    assert_eq!(err.code(), Some(2070), "{err}");
    c.servo(true).unwrap();
    c.move_to(&target, 200.0, false, 0).unwrap();
    wait_idle(&mut c);
    let (pose, _) = c.position().unwrap();
    for i in 0..3 {
        assert!((pose[i] - target[i]).abs() < 1e-3, "{pose:?}");
    }
    c.move_incremental(&[0.0, 0.0, -20.0, 0.0, 0.0, 0.0], 100.0, 0)
        .unwrap();
    wait_idle(&mut c);
    assert!((c.position().unwrap().0[2] - 230.0).abs() < 1e-3);
    // A job that does not exist: 4040.
    assert_eq!(c.start("NOSUCHJ").unwrap_err().code(), Some(4040));
}

#[test]
fn remote_off_refuses_control_with_2100() {
    let e = emulator(EmulatorConfig {
        remote: false,
        ..EmulatorConfig::default()
    });
    let mut c = es(&e, -1);
    assert!(!c.status().unwrap().remote());
    assert_eq!(c.servo(true).unwrap_err().code(), Some(2100));
}

#[test]
fn an_exhausted_keep_alive_is_reopened_and_no_keep_alive_means_one_command() {
    let e = emulator(EmulatorConfig::default());
    let mut c = es(&e, 2);
    for _ in 0..5 {
        c.status().unwrap();
    }
    assert_eq!(c.stats.sessions, 3, "2 + 2 + 1 commands");
    let mut one = es(&e, 0);
    for _ in 0..3 {
        one.status().unwrap();
    }
    assert_eq!(one.stats.sessions, 3);
}

#[test]
fn bad_data_and_unknown_commands_get_their_answers() {
    use std::io::{Read, Write};
    let e = emulator(EmulatorConfig::default());
    let mut s = std::net::TcpStream::connect(e.es_addr.unwrap()).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let read = |s: &mut std::net::TcpStream, want: &str| {
        let mut got = Vec::new();
        let t0 = Instant::now();
        while !String::from_utf8_lossy(&got).contains(want) {
            let mut b = [0u8; 256];
            let n = s.read(&mut b).unwrap_or(0);
            got.extend_from_slice(&b[..n]);
            assert!(
                t0.elapsed() < Duration::from_secs(2),
                "{:?}",
                String::from_utf8_lossy(&got)
            );
            if n == 0 {
                break;
            }
        }
        String::from_utf8_lossy(&got).into_owned()
    };
    s.write_all(b"CONNECT Robot_access Keep-Alive:-1\r\n")
        .unwrap();
    assert!(read(&mut s, "\r\n").starts_with("OK: NX Information Server"));
    // SVON with two fields: 1011.
    s.write_all(b"HOSTCTRL_REQUEST SVON 4\r\n1,1\r").unwrap();
    let a = read(&mut s, "(1011).\r\n");
    assert!(a.contains("ERROR: SVON is not successful(1011)."), "{a:?}");
    // An unknown command: NG and the connection closes.
    s.write_all(b"HOSTCTRL_REQUEST WRITE 0\r\n").unwrap();
    let a = read(&mut s, "NG:");
    assert!(a.starts_with("NG:"), "{a:?}");
    let mut b = [0u8; 16];
    assert_eq!(s.read(&mut b).unwrap_or(0), 0, "closed after NG");
}

#[test]
fn a_slow_server_gives_a_clear_timeout_and_the_move_is_not_retried() {
    let ctl = Controller::new(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.es = Some(SocketAddr::from(([127, 0, 0, 1], 0)));
    // Every answer 400 ms after its command; the client waits 150 ms per line.
    sc.es_delay = Some(Duration::from_millis(400));
    let e = Emulator::spawn(ctl, sc).unwrap();
    let mut c = EsClient::new(
        "127.0.0.1",
        e.es_addr.unwrap().port(),
        EsConfig {
            timeout: Duration::from_millis(150),
            keep_alive: -1,
        },
    )
    .unwrap();
    let t0 = Instant::now();
    let err = c.move_incremental(&[50.0, 0.0, -50.0, 0.0, 0.0, 0.0], 50.0, 0);
    assert!(
        matches!(err, Err(nx100::es::client::EsClientError::Timeout { .. })),
        "{err:?}"
    );
    // The banner and the `OK:` come at once, the answer late: the client gives up within one line
    // timeout of the answer it waits for.
    assert!(
        t0.elapsed() < Duration::from_millis(1000),
        "{:?}",
        t0.elapsed()
    );
    // A read would be sent again on a fresh session; a move is not. The controller ran the move
    // (its answer was only late): once it has ended, the robot moved once, not twice.
    let deadline = Instant::now() + Duration::from_secs(10);
    std::thread::sleep(Duration::from_millis(500));
    while e.controller().status().running() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let ctl = e.controller();
    assert!(!ctl.status().running());
    let p = nx100::emulator::RobotModel::cartesian(ctl.robot());
    assert!(
        (p[0] - 450.0).abs() < 1e-6 && p[1].abs() < 1e-6 && (p[2] - 250.0).abs() < 1e-6,
        "moved once to x 450, z 250: {p:?}"
    );
}

#[test]
fn answers_written_a_byte_at_a_time_are_framed_the_same() {
    let ctl = Controller::new(
        EmulatorConfig::default(),
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.es = Some(SocketAddr::from(([127, 0, 0, 1], 0)));
    sc.es_chunk = 1;
    let e = Emulator::spawn(ctl, sc).unwrap();
    let mut c = es(&e, -1);
    assert!(c.status().unwrap().remote());
    let (pose, _) = c.position().unwrap();
    assert_eq!(pose, [400.0, 0.0, 300.0, 180.0, 0.0, 0.0]);
    assert_eq!(c.servo(true).map(|_| ()).ok(), Some(()));
    assert_eq!(c.start("NOSUCHJ").unwrap_err().code(), Some(4040));
}
