//! Both clients behind the one `Robot` interface, against one emulated controller that serves
//! both protocols: what one protocol writes the other reads, moves sent over one are seen over
//! the other, and the Ethernet Server client survives connections closed after a move without
//! sending the move again.

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::es::client::{EsClient, EsConfig};
use nx100::hses::client::{Client, ClientConfig};
use nx100::hses::command::{Value, Var};
use nx100::robot::{Protocol, Robot, RobotError};

const HOME: [f64; 6] = [400.0, 0.0, 300.0, 180.0, 0.0, 0.0];

fn emulator(es_close_pct: f64) -> Emulator {
    let ctl = Controller::new(EmulatorConfig::default(), Box::new(PointRobot::new(HOME)));
    let mut sc = ServerConfig::loopback(0, 0);
    sc.es = Some(SocketAddr::from(([127, 0, 0, 1], 0)));
    sc.time_scale = 20.0;
    sc.es_close_pct = es_close_pct;
    sc.faults.seed = 7;
    Emulator::spawn(ctl, sc).unwrap()
}

fn both(e: &Emulator) -> (Box<dyn Robot>, Box<dyn Robot>) {
    let h = Client::with_addrs(e.robot_addr, e.file_addr, ClientConfig::default()).unwrap();
    let es = EsClient::new(
        "127.0.0.1",
        e.es_addr.unwrap().port(),
        EsConfig {
            timeout: Duration::from_secs(2),
            keep_alive: -1,
        },
    )
    .unwrap();
    (Box::new(h), Box::new(es))
}

/// Positions equal to `tol` (mm, deg), angles modulo 360° (Rx = 180° and −180° are one pose).
fn close(a: &[f64; 6], b: &[f64; 6], tol: f64) -> bool {
    (0..6).all(|i| {
        let d = a[i] - b[i];
        let d = if i >= 3 {
            (d + 180.0).rem_euclid(360.0) - 180.0
        } else {
            d
        };
        d.abs() <= tol
    })
}

#[test]
fn what_one_protocol_does_the_other_sees() {
    let e = emulator(0.0);
    let (mut hses, mut es) = both(&e);
    assert_eq!(hses.protocol(), Protocol::Hses);
    assert_eq!(es.protocol(), Protocol::EthernetServer);

    // Not ready until the servo is on: the same reason from either side, nothing sent.
    for r in [&mut hses, &mut es] {
        match r.check_ready() {
            Err(RobotError::NotReady(why)) => assert!(why.contains("servo off"), "{why}"),
            other => panic!("{}: {other:?}", r.describe()),
        }
    }
    es.servo(true).unwrap();
    assert!(hses.status().unwrap().servo_on());
    hses.check_ready().unwrap();

    // Variables: written over one protocol, read back typed over the other.
    es.write_var(5, &Value::D(-123_456)).unwrap();
    assert_eq!(hses.read_var(Var::D, 5).unwrap(), Value::D(-123_456));
    hses.write_var(3, &Value::R(2.25)).unwrap();
    assert_eq!(es.read_var(Var::R, 3).unwrap(), Value::R(2.25));
    hses.write_var(7, &Value::I(-300)).unwrap();
    assert_eq!(es.read_var(Var::I, 7).unwrap(), Value::I(-300));
    es.write_var(9, &Value::B(200)).unwrap();
    assert_eq!(hses.read_var(Var::B, 9).unwrap(), Value::B(200));
    // A type the Ethernet Server has no SAVEV for is refused before anything is sent.
    assert!(matches!(
        es.read_var(Var::M, 1),
        Err(RobotError::Unsupported {
            protocol: Protocol::EthernetServer,
            ..
        })
    ));

    // Network input byte 2701, the cell's vacuum valve.
    es.write_io(2701, 0b101).unwrap();
    assert_eq!(hses.read_io(2701).unwrap(), 0b101);

    // A linear move over the Ethernet Server, measured over HSES; an offset over HSES,
    // measured over the Ethernet Server.
    let target = [450.0, 20.0, 250.0, 180.0, 0.0, 0.0];
    es.move_to(&target, 200.0, false).unwrap();
    assert!(es
        .wait_idle(Duration::from_secs(20), Duration::from_millis(5))
        .unwrap());
    let (at, _) = hses.tcp_mm_deg().unwrap();
    assert!(close(&at, &target, 1e-3), "{at:?} vs {target:?}");
    hses.move_incremental(&[0.0, 0.0, 10.0, 0.0, 0.0, 0.0], 200.0)
        .unwrap();
    assert!(hses
        .wait_idle(Duration::from_secs(20), Duration::from_millis(5))
        .unwrap());
    let (at, _) = es.tcp_mm_deg().unwrap();
    assert!(
        close(&at, &[450.0, 20.0, 260.0, 180.0, 0.0, 0.0], 1e-3),
        "{at:?}"
    );
    assert_eq!(hses.pulses().unwrap(), es.pulses().unwrap());

    // Pulse moves over either.
    let mut p = es.pulses().unwrap();
    p[0] += 1500;
    es.move_pulses(&p, 20.0).unwrap();
    assert!(es
        .wait_idle(Duration::from_secs(20), Duration::from_millis(5))
        .unwrap());
    assert_eq!(hses.pulses().unwrap(), p);

    // Arguments are checked before anything goes out.
    for r in [&mut hses, &mut es] {
        assert!(matches!(
            r.move_to(&target, f64::NAN, false),
            Err(RobotError::Argument { .. })
        ));
        assert!(matches!(
            r.move_to(&target, 120.0, true),
            Err(RobotError::Argument { .. })
        ));
    }

    // A job that does not exist: refused by the controller with the same code either way.
    let codes: Vec<Option<String>> = [&mut hses, &mut es]
        .into_iter()
        .map(|r| r.start_job("NOSUCHJ.JBI").unwrap_err().code())
        .collect();
    assert!(codes[0].is_some(), "{codes:?}");
    assert_eq!(
        codes[0], codes[1],
        "one state machine behind both protocols"
    );

    assert!(hses.alarms().unwrap().is_empty() && es.alarms().unwrap().is_empty());
    let b = es.bench(50).unwrap();
    assert_eq!((b.requests, b.reconnects), (50, 0));
    assert_eq!(hses.bench(50).unwrap().requests, 50);
    assert_eq!(e.controller().counters.moves, 3);
}

/// Reads tolerate lost connections (the client resends a read once, then the test polls again).
fn wait_idle_through_faults(r: &mut dyn Robot) {
    let t0 = Instant::now();
    loop {
        assert!(t0.elapsed() < Duration::from_secs(20), "still running");
        if let Ok(s) = r.status() {
            if !s.running() {
                return;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_move_whose_answer_is_lost_is_not_sent_again() {
    // One command in five loses its answer: the connection closes after the command has run.
    // Which ones depends on the status polls between moves (timing), so the counts vary from run
    // to run; the checks below hold for any of them (no lost answer at all in 60 moves: 0.8^60).
    let e = emulator(20.0);
    let (mut hses, mut es) = both(&e);
    hses.servo(true).unwrap();
    let attempts = 60;
    let (mut ok, mut lost) = (0u64, 0u64);
    for _ in 0..attempts {
        wait_idle_through_faults(es.as_mut());
        match es.move_incremental(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], 500.0) {
            Ok(()) => ok += 1,
            Err(RobotError::Es(err)) => {
                let text = err.to_string();
                assert!(text.contains("IMOV"), "the error names the command: {text}");
                lost += 1;
            }
            Err(other) => panic!("{other}"),
        }
    }
    wait_idle_through_faults(es.as_mut());
    let moves = e.controller().counters.moves;
    // Every accepted move ran once: the displacement is the controller's count, and the count
    // is at most one per attempt. Some ran although their answer was lost (the case a
    // resending client would double).
    let (at, _) = hses.tcp_mm_deg().unwrap();
    assert!(
        (at[0] - HOME[0] - moves as f64).abs() < 1e-3,
        "moved {} mm for {moves} moves",
        at[0] - HOME[0]
    );
    assert!(lost > 0, "the fault must fire in 60 moves at 20 %");
    assert!(moves <= attempts, "{moves} moves for {attempts} attempts");
    assert!(
        moves > ok,
        "{moves} moves, {ok} answered: no answer was lost after a move ran"
    );
    assert_eq!(ok + lost, attempts);
}

/// `connect` takes either address form and returns the client the scheme names; what only HSES
/// has is refused over the Ethernet Server, naming the operation.
#[test]
fn one_connect_for_hses_and_es_addresses() {
    use nx100::connect::{connect, ConnectOptions, Connection};
    use nx100::url::RobotUrl;
    let e = emulator(0.0);
    let options = ConnectOptions {
        file_port: e.file_addr.port(),
        ..ConnectOptions::default()
    };
    let hses = format!("hses://127.0.0.1:{}", e.robot_addr.port());
    let bare = format!("127.0.0.1:{}", e.robot_addr.port());
    let es = format!("es://127.0.0.1:{}", e.es_addr.unwrap().port());
    for (url, protocol) in [
        (&hses, Protocol::Hses),
        (&bare, Protocol::Hses),
        (&es, Protocol::EthernetServer),
    ] {
        let mut c = connect(&RobotUrl::parse(url).unwrap(), &options).unwrap();
        assert_eq!(c.protocol(), protocol, "{url}");
        assert_eq!(c.robot().protocol(), protocol, "{url}");
        let s = c.robot().status().unwrap();
        assert!(s.remote() && s.play(), "{url}: {s:?}");
        let over_es = matches!(c, Connection::Es(_));
        match c.hses("plural variable read") {
            Ok(_) => assert!(!over_es, "{url}"),
            Err(e) => {
                assert!(over_es, "{url}");
                assert!(e.to_string().contains("plural variable read"), "{e}");
            }
        }
    }
    // Nothing listening: the client's own error (the Ethernet Server client opens its session
    // with the first command), a link error.
    let refused = RobotUrl::parse("es://127.0.0.1:1").unwrap();
    let mut c = connect(&refused, &options).unwrap();
    let e = c.robot().status().unwrap_err();
    assert!(e.is_link(), "{e}");
}
