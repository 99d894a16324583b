//! The sensor driver's sources: the Net F/T RDT driver against a small RDT emulator written here
//! (start/stop, big-endian records, counts-per-unit scaling, gaps by RDT sequence), and
//! `cellctl sensor` publishing from it and from a replayed recording onto iceoryx2.

use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use cellctl_live::netft::{decode_request, NetFt, Record};
use cellctl_live::stream::{FtSubscriber, StreamStats};

const CPF: f64 = 1_000_000.0;
const CPT: f64 = 500_000.0;

/// A Net F/T that streams one record per ms after a start request, skipping every `skip`-th RDT
/// sequence number (a lost datagram), until a stop request.
fn rdt_emulator(skip: u32, stop: Arc<AtomicBool>) -> (u16, std::thread::JoinHandle<u32>) {
    let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = sock.local_addr().unwrap().port();
    sock.set_read_timeout(Some(Duration::from_millis(1)))
        .unwrap();
    let h = std::thread::spawn(move || {
        let mut peer = None;
        let mut rdt = 0u32;
        let mut buf = [0u8; 64];
        let mut sent = 0;
        while !stop.load(Ordering::Relaxed) {
            if let Ok((n, from)) = sock.recv_from(&mut buf) {
                match decode_request(&buf[..n]) {
                    Some((0x0002, _)) => peer = Some(from),
                    Some((0x0000, _)) => peer = None,
                    _ => {}
                }
            }
            if let Some(p) = peer {
                rdt += 1;
                if skip > 0 && rdt.is_multiple_of(skip) {
                    continue;
                }
                // Fz = 2.5 N + 1 mN per record; Tx = 0.1 N·m.
                let r = Record {
                    rdt_sequence: rdt,
                    ft_sequence: rdt * 4,
                    status: 0,
                    counts: [0, 0, 2_500_000 + rdt as i32 * 1000, 50_000, 0, 0],
                };
                let _ = sock.send_to(&r.encode(), p);
                sent += 1;
            }
        }
        sent
    });
    (port, h)
}

#[test]
fn the_rdt_driver_scales_counts_and_the_sequence_shows_the_gaps() {
    let stop = Arc::new(AtomicBool::new(false));
    let (port, h) = rdt_emulator(10, stop.clone());
    let addr = NetFt::parse_url(&format!("netft://127.0.0.1:{port}")).unwrap();
    let mut ft = NetFt::new(addr, CPF, CPT).unwrap();
    ft.start().unwrap();
    let mut stats = StreamStats::default();
    let mut last = None;
    let mut n = 0;
    let mut first = None;
    while n < 200 {
        let (r, w) = ft
            .recv(Duration::from_secs(1))
            .unwrap()
            .expect("records arrive");
        first.get_or_insert(r.rdt_sequence);
        stats.account(&mut last, r.rdt_sequence as u64);
        assert!((w[2] - (2.5 + r.rdt_sequence as f64 * 0.001)).abs() < 1e-9);
        assert!((w[3] - 0.1).abs() < 1e-12);
        n += 1;
    }
    ft.stop().unwrap();
    // every 10th record was never sent: exactly those are counted as lost
    let (a, b) = (first.unwrap() as u64, last.unwrap());
    let skipped = (a..=b).filter(|s| s.is_multiple_of(10)).count() as u64;
    assert_eq!(stats.lost, skipped, "{stats:?}");
    assert_eq!(b - a + 1, stats.received + stats.lost);
    assert_eq!(stats.duplicates, 0);
    stop.store(true, Ordering::Relaxed);
    h.join().unwrap();
    assert!(
        NetFt::new(addr, 0.0, CPT).is_err(),
        "counts per unit must be > 0"
    );
    assert_eq!(
        NetFt::parse_url("netft://127.0.0.1").unwrap().port(),
        cellctl_live::netft::RDT_PORT
    );
}

#[test]
fn cellctl_sensor_publishes_the_net_ft_stream_on_iceoryx2() {
    let stop = Arc::new(AtomicBool::new(false));
    let (port, h) = rdt_emulator(0, stop.clone());
    let service = format!("cellctl/ft/netft-test-{}", std::process::id());
    let mut sub = FtSubscriber::new(&service).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args(["sensor", "--source", &format!("netft://127.0.0.1:{port}")])
        .args(["--service", &service, "--counts-per-force", "1000000"])
        .args(["--counts-per-torque", "500000", "--duration-s", "20"])
        .stderr(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut got = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(10);
    while got.len() < 100 && Instant::now() < deadline {
        sub.wait(Duration::from_millis(20)).unwrap();
        sub.drain_into(&mut got).unwrap();
    }
    let _ = child.kill();
    let _ = child.wait();
    stop.store(true, Ordering::Relaxed);
    h.join().unwrap();
    cellctl_live::stream::cleanup_dead_nodes();
    assert!(got.len() >= 100, "{} samples", got.len());
    for s in &got {
        assert!(s.force_n[2] > 2.5 && s.force_n[2] < 3.5, "{s:?}");
        assert!((s.torque_nm[0] - 0.1).abs() < 1e-12);
    }
    // the publisher numbers its samples without gaps
    assert!(got.windows(2).all(|w| w[1].seq == w[0].seq + 1));
}

#[test]
fn a_recorded_run_is_replayed_onto_the_stream() {
    let dir = std::env::temp_dir().join(format!("cellctl-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("spring.mcap");
    let st = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args(["experiment", "--scenario", "spring-contact", "--record"])
        .arg(&mcap)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let raw: Vec<[f64; 6]> = cellctl_runtime::recorder::read_log(&mcap)
        .unwrap()
        .messages
        .iter()
        .filter(|m| m.topic == "/wrench/raw")
        .flat_map(
            |m| match cellctl_runtime::record::decode(&m.topic, &m.data).unwrap() {
                cellctl_runtime::record::Decoded::Raw(batch) => batch,
                other => panic!("{other:?} on /wrench/raw"),
            },
        )
        .map(|(_, _, w)| w)
        .collect();
    let service = format!("cellctl/ft/replay-test-{}", std::process::id());
    let mut sub = FtSubscriber::new(&service).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args(["sensor", "--source", &format!("replay:{}", mcap.display())])
        .args(["--service", &service, "--replay-speed", "2"])
        .stderr(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut got = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        sub.wait(Duration::from_millis(20)).unwrap();
        sub.drain_into(&mut got).unwrap();
        if child.try_wait().unwrap().is_some() {
            sub.drain_into(&mut got).unwrap();
            break;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    cellctl_live::stream::cleanup_dead_nodes();
    // Every recorded sample was republished: received with its recorded value (matched by sequence
    // number, which starts at 1), or counted as lost if this reader fell more than its buffer
    // behind (a loaded CI host can stall it).
    let trailing = raw.len() as u64 - got.last().map_or(0, |s| s.seq);
    assert_eq!(
        got.len() as u64 + sub.stats.lost + trailing,
        raw.len() as u64,
        "{:?}",
        sub.stats
    );
    assert_eq!(trailing, 0, "the last sample arrived");
    assert!(got.len() * 2 > raw.len(), "{} of {}", got.len(), raw.len());
    for s in &got {
        assert_eq!(s.wrench(), raw[s.seq as usize - 1], "sample {}", s.seq);
    }
}
