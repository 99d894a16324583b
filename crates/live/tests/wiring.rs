//! The vacuum valve is wired where the loop configuration's `io` says: the live link writes that
//! network input byte and bit over either protocol, and nothing else. Read back from the emulated
//! controller's I/O table by the other protocol's client.

use std::net::SocketAddr;
use std::time::Duration;

use cellctl_live::link::RobotLink;
use cellctl_runtime::config::{Io, LoopConfig};
use nx100::emulator::server::{Emulator, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::es::client::{EsClient, EsConfig};
use nx100::hses::client::{Client, ClientConfig};

fn emulator() -> Emulator {
    let ctl = Controller::new(
        EmulatorConfig::default(),
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.es = Some(SocketAddr::from(([127, 0, 0, 1], 0)));
    Emulator::spawn(ctl, sc).expect("bind loopback")
}

fn hses(e: &Emulator) -> Client {
    Client::with_addrs(e.robot_addr, e.file_addr, ClientConfig::default()).expect("HSES client")
}

fn es(e: &Emulator) -> EsClient {
    let cfg = EsConfig {
        timeout: Duration::from_secs(2),
        keep_alive: -1,
    };
    EsClient::new("127.0.0.1", e.es_addr.expect("ES port").port(), cfg).expect("ES client")
}

fn wiring() -> Io {
    LoopConfig::from_toml("[io]\nvacuum_byte = 2710\nvacuum_bit = 3\n", "wiring.toml")
        .expect("valid")
        .io
}

#[test]
fn the_vacuum_is_written_to_the_configured_byte_and_bit_over_hses() {
    let e = emulator();
    let io = wiring();
    let mut link = hses(&e);
    let mut other = es(&e);
    link.set_vacuum(&io, true).expect("vacuum on");
    assert_eq!(other.read_io(2710).expect("read 2710"), 0b0000_1000);
    assert_eq!(
        other.read_io(2701).expect("read 2701"),
        0,
        "the default byte untouched"
    );
    link.set_vacuum(&io, false).expect("vacuum off");
    assert_eq!(other.read_io(2710).expect("read 2710"), 0);
}

#[test]
fn the_vacuum_is_written_to_the_configured_byte_and_bit_over_the_ethernet_server() {
    let e = emulator();
    let io = wiring();
    let mut link = es(&e);
    let mut other = hses(&e);
    link.set_vacuum(&io, true).expect("vacuum on");
    assert_eq!(other.read_io(2710).expect("read 2710"), 0b0000_1000);
    assert_eq!(other.read_io(2701).expect("read 2701"), 0);
    // Unconfigured: byte 2701, bit 0.
    link.set_vacuum(&Io::default(), true).expect("vacuum on");
    assert_eq!(other.read_io(2701).expect("read 2701"), 1);
}
