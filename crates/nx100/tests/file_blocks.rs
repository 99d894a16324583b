//! Bit 31 of a file block number ends the transfer whatever the count (docs/hses.md §6.2): the
//! client accepts a one-block list or file numbered `0x8000_0000` (as some controller emulators
//! send it) as well as `0x8000_0001`, refuses a block that cannot be right with an error naming it,
//! and never waits past its deadline — also against a sender that repeats a block for ever.
//! The misbehaving senders are written here from the spec's packet layout, not with the crate's
//! codec.

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::client::{Client, ClientConfig, ClientError};

const JOB: &str = "/JOB\r\n//NAME SMALL\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\n///DATE 2026/01/01 00:00\r\n///ATTR SC,RW\r\nNOP\r\nEND\r\n";

fn fast() -> ClientConfig {
    ClientConfig {
        timeout: Duration::from_millis(150),
        file_timeout: Duration::from_millis(200),
        retries: 2,
        ..ClientConfig::default()
    }
}

#[test]
fn one_block_transfers_numbered_0x8000_0000_end_at_once() {
    for zero in [false, true] {
        let ctl = Controller::new(
            EmulatorConfig {
                one_block_as_zero: zero,
                ..EmulatorConfig::default()
            },
            Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
        );
        let e = Emulator::spawn(ctl, ServerConfig::loopback(0, 0)).unwrap();
        let mut c = Client::with_addrs(e.robot_addr, e.file_addr, fast()).unwrap();
        c.upload("SMALL.JBI", JOB.as_bytes()).unwrap();
        let t0 = Instant::now();
        assert_eq!(
            c.files("").unwrap(),
            vec!["SMALL.JBI".to_string()],
            "zero={zero}"
        );
        assert_eq!(
            c.download("SMALL.JBI").unwrap(),
            JOB.as_bytes(),
            "zero={zero}"
        );
        // Both within one round trip each, far inside the 200 ms block timeout.
        assert!(
            t0.elapsed() < Duration::from_millis(190),
            "{:?}",
            t0.elapsed()
        );
        assert_eq!(c.stats.retries, 0, "zero={zero}");
    }
}

/// A file-port peer that answers each request it receives with `blocks` (block number, data),
/// built byte by byte from the spec's layout (§2.1, §2.3), until `run_for` has passed.
fn sender(
    blocks: Vec<(u32, Vec<u8>)>,
    repeat_last: bool,
    run_for: Duration,
) -> std::net::SocketAddr {
    let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
    let addr = sock.local_addr().unwrap();
    sock.set_read_timeout(Some(Duration::from_millis(20)))
        .unwrap();
    std::thread::spawn(move || {
        let end = Instant::now() + run_for;
        let mut buf = [0u8; 600];
        while Instant::now() < end {
            let Ok((n, peer)) = sock.recv_from(&mut buf) else {
                continue;
            };
            if n < 32 || buf[10] != 0 {
                // ACKs from the client: a repeating sender answers them with its block again.
                if repeat_last && n >= 32 {
                    let (b, d) = blocks.last().unwrap();
                    let _ = sock.send_to(&packet(buf[11], buf[29], *b, d), peer);
                }
                continue;
            }
            for (b, d) in &blocks {
                let _ = sock.send_to(&packet(buf[11], buf[29], *b, d), peer);
            }
        }
    });
    addr
}

fn packet(id: u8, service: u8, block: u32, data: &[u8]) -> Vec<u8> {
    let mut p = Vec::with_capacity(32 + data.len());
    p.extend_from_slice(b"YERC");
    p.extend_from_slice(&32u16.to_le_bytes());
    p.extend_from_slice(&(data.len() as u16).to_le_bytes());
    p.extend_from_slice(&[3, 2, 1, id]); // reserve, division 2 (file), ACK 1, request ID
    p.extend_from_slice(&block.to_le_bytes());
    p.extend_from_slice(b"99999999");
    p.extend_from_slice(&[service | 0x80, 0, 0, 0, 0, 0, 0, 0]);
    p.extend_from_slice(data);
    p
}

fn client_to(file: std::net::SocketAddr) -> Client {
    // The robot port is not used by file operations.
    Client::with_addrs("127.0.0.1:9".parse().unwrap(), file, fast()).unwrap()
}

#[test]
fn a_raw_sender_of_0x8000_0000_is_understood() {
    let addr = sender(
        vec![(0x8000_0000, b"A.JBI\r\nB.JBI\r\n".to_vec())],
        false,
        Duration::from_secs(5),
    );
    let mut c = client_to(addr);
    assert_eq!(
        c.files("").unwrap(),
        vec!["A.JBI".to_string(), "B.JBI".to_string()]
    );
}

#[test]
fn a_block_that_cannot_be_right_is_named() {
    // Block 1, then 0x8000_0000: a "last block 0" after block 1.
    let addr = sender(
        vec![
            (1, b"A.JBI\r\n".to_vec()),
            (0x8000_0000, b"B.JBI\r\n".to_vec()),
        ],
        false,
        Duration::from_secs(5),
    );
    let mut c = client_to(addr);
    let e = c.files("").unwrap_err();
    assert!(
        matches!(&e, ClientError::BadReply { detail, .. } if detail.contains("0x80000000")),
        "{e}"
    );
    // A jump from block 1 to block 3.
    let addr = sender(
        vec![
            (1, b"A.JBI\r\n".to_vec()),
            (0x8000_0003, b"B.JBI\r\n".to_vec()),
        ],
        false,
        Duration::from_secs(5),
    );
    let e = client_to(addr).files("").unwrap_err();
    assert!(
        matches!(&e, ClientError::BadReply { detail, .. } if detail.contains("expected block 2")),
        "{e}"
    );
}

#[test]
fn a_sender_that_repeats_a_block_for_ever_cannot_hold_the_client_past_its_deadline() {
    // Block 1 answered to every ACK, never a last block: the client's allowance is
    // file_timeout × (retries + 1) = 600 ms from the last new block.
    let addr = sender(
        vec![(1, b"A.JBI\r\n".to_vec())],
        true,
        Duration::from_secs(10),
    );
    let mut c = client_to(addr);
    let t0 = Instant::now();
    let e = c.files("").unwrap_err();
    let took = t0.elapsed();
    assert!(matches!(e, ClientError::Timeout { .. }), "{e}");
    // Generous upper bound: this machine stalls threads for tens of milliseconds at times.
    assert!(took < Duration::from_millis(1500), "{took:?}");
}
