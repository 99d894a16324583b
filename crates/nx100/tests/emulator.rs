//! The emulated controller without sockets: reply framing byte for byte (§8, §9), the header
//! checks in the documented order, strict modes, the file-transfer state machine.

use std::net::SocketAddr;

use nx100::emulator::{Controller, EmulatorConfig, Family, PointRobot};
use nx100::hses::command::{Record, Request};
use nx100::hses::file::{self, FileService, LAST_BLOCK};
use nx100::hses::header::{Division, ReplyHeader, RequestHeader};
use proptest::prelude::*;

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

fn controller(cfg: EmulatorConfig) -> Controller {
    Controller::new(
        cfg,
        Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
    )
}

fn added(reply: &[u8]) -> (u8, Option<u16>) {
    let (h, d) = ReplyHeader::decode(reply).unwrap();
    assert!(d.is_empty(), "error replies carry no data");
    (h.status, h.added[0])
}

#[test]
fn start_refused_with_servo_off_is_the_reference_reply_byte_for_byte() {
    let mut c = controller(EmulatorConfig::default());
    let select_free_start = Request::StartJob.encode(0x2D).unwrap();
    let reply = c.handle_robot(&select_free_start).unwrap();
    assert_eq!(
        reply,
        hex("59 45 52 43 20 00 00 00 03 01 01 2d 00 00 00 80 \
             39 39 39 39 39 39 39 39 90 1f 01 00 70 20 00 00")
    );
}

#[test]
fn status_reply_matches_the_reference_framing() {
    let mut c = controller(EmulatorConfig {
        servo: true,
        ..EmulatorConfig::default()
    });
    let reply = c
        .handle_robot(&Request::STATUS.encode(0x2A).unwrap())
        .unwrap();
    // one cycle (bit 1) + play + remote = 0xC2; servo on = 0x40
    assert_eq!(
        reply,
        hex("59 45 52 43 20 00 08 00 03 01 01 2a 00 00 00 80 \
             39 39 39 39 39 39 39 39 81 00 00 00 00 00 00 00 c2 00 00 00 40 00 00 00")
    );
}

#[test]
fn header_faults_get_the_documented_codes_in_order() {
    let mut c = controller(EmulatorConfig::default());
    let good = Request::STATUS.encode(7).unwrap();
    // shorter than 12 bytes: dropped
    assert_eq!(c.handle_robot(&good[..11]), None);
    // shorter than 32: E4A7, with the ID echoed
    let r = c.handle_robot(&good[..20]).unwrap();
    assert_eq!(r[11], 7);
    assert_eq!(added(&r), (0x1F, Some(0xE4A7)));
    let mut b = good.clone();
    b[0] = b'X';
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xE4A6)));
    let mut b = good.clone();
    b[4] = 0x30;
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xE4A5)));
    let mut big = good.clone();
    big.resize(600, 0);
    assert_eq!(added(&c.handle_robot(&big).unwrap()), (0x1F, Some(0xE49E)));
    let mut b = good.clone();
    b[6] = 4;
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xE4A7)));
    let mut b = good.clone();
    b[9] = 2; // file division on the robot port
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xE4A3)));
    let mut b = good.clone();
    b[10] = 5;
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xE4A2)));
    let mut b = good.clone();
    b[10] = 1; // an ACK on the robot port: no transfer, dropped
    assert_eq!(c.handle_robot(&b), None);
    let mut b = good.clone();
    b[12] = 1;
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xE4A1)));
    let mut b = good.clone();
    b[24] = 0x99;
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x1F, Some(0xA000)));
    // status read with instance 2: A001; attribute 3: A002
    let h = |instance: u16, attribute: u8, service: u8, data: &[u8]| {
        RequestHeader {
            division: Division::Robot,
            request_id: 1,
            block: 0,
            command: 0x72,
            instance,
            attribute,
            service,
        }
        .encode(data)
        .unwrap()
    };
    assert_eq!(
        added(&c.handle_robot(&h(2, 0, 1, &[])).unwrap()),
        (0x1F, Some(0xA001))
    );
    assert_eq!(
        added(&c.handle_robot(&h(1, 3, 0x0E, &[])).unwrap()),
        (0x1F, Some(0xA002))
    );
    assert_eq!(
        added(&c.handle_robot(&h(1, 0, 0x10, &[])).unwrap()),
        (0x1F, Some(0xA000))
    );
    // a D write with no data: E49D; with 3 bytes: B003
    let dw = |data: &[u8]| {
        RequestHeader {
            division: Division::Robot,
            request_id: 1,
            block: 0,
            command: 0x7C,
            instance: 1,
            attribute: 1,
            service: 0x10,
        }
        .encode(data)
        .unwrap()
    };
    assert_eq!(
        added(&c.handle_robot(&dw(&[])).unwrap()),
        (0x1F, Some(0xE49D))
    );
    assert_eq!(
        added(&c.handle_robot(&dw(&[1, 2, 3])).unwrap()),
        (0x1F, Some(0xB003))
    );
}

#[test]
fn strict_mode_uses_bare_status_bytes_and_dx100_lacks_0x8c() {
    let mut c = controller(EmulatorConfig {
        strict_status: true,
        family: Family::Dx100,
        ..EmulatorConfig::default()
    });
    let mut b = Request::STATUS.encode(1).unwrap();
    b[24] = 0x99;
    assert_eq!(added(&c.handle_robot(&b).unwrap()), (0x08, None));
    let s32 = Request::ReadVar {
        var: nx100::hses::command::Var::S32,
        index: 0,
        element: 0,
    }
    .encode(1)
    .unwrap();
    assert_eq!(added(&c.handle_robot(&s32).unwrap()), (0x08, None));
    let bad_instance = Request::Read {
        record: Record::Status,
        instance: 9,
        element: 0,
    }
    .encode(1)
    .unwrap();
    assert_eq!(added(&c.handle_robot(&bad_instance).unwrap()), (0x28, None));
}

#[test]
fn lenient_writes_take_the_low_bytes_and_strict_sizes_refuse_them() {
    let b_write = |data: &[u8]| {
        RequestHeader {
            division: Division::Robot,
            request_id: 1,
            block: 0,
            command: 0x7A,
            instance: 3,
            attribute: 0, // §9 rule 8a: attribute 0 accepted too
            service: 0x10,
        }
        .encode(data)
        .unwrap()
    };
    let mut c = controller(EmulatorConfig::default());
    let r = c.handle_robot(&b_write(&[0x34, 0x12, 0, 0])).unwrap();
    assert_eq!(ReplyHeader::decode(&r).unwrap().0.status, 0);
    let read = Request::ReadVar {
        var: nx100::hses::command::Var::B,
        index: 3,
        element: 0,
    }
    .encode(2)
    .unwrap();
    let r = c.handle_robot(&read).unwrap();
    assert_eq!(ReplyHeader::decode(&r).unwrap().1, &[0x34]);
    let mut strict = controller(EmulatorConfig {
        strict_sizes: true,
        ..EmulatorConfig::default()
    });
    assert_eq!(
        added(&strict.handle_robot(&b_write(&[1, 0, 0, 0])).unwrap()),
        (0x1F, Some(0xB003))
    );
}

#[test]
fn every_record_element_has_its_natural_size() {
    let mut c = controller(EmulatorConfig::default());
    let cases: &[(Record, u16)] = &[
        (Record::Alarm, 1),
        (Record::AlarmHistory, 1),
        (Record::Status, 1),
        (Record::ExecutingJob, 1),
        (Record::AxisConfig, 1),
        (Record::Position, 101),
        (Record::PositionError, 1),
        (Record::Torque, 1),
        (Record::ManagementTime, 1),
        (Record::SystemInfo, 11),
        (Record::AlarmDetailed, 1),
        (Record::AlarmHistoryDetailed, 1),
        (Record::EncoderTemperature, 1),
        (Record::RegenerativePower, 1),
        (Record::ConverterTemperature, 1),
    ];
    for &(record, instance) in cases {
        for element in 0..=record.elements().len() as u8 {
            let req = Request::Read {
                record,
                instance,
                element,
            };
            let Ok(b) = req.encode(1) else { continue };
            let r = c.handle_robot(&b).unwrap();
            let (h, d) = ReplyHeader::decode(&r).unwrap();
            assert_eq!(h.status, 0, "{record:?} element {element}");
            assert_eq!(r.len(), 32 + d.len(), "datagram length = 32 + data size");
            assert_eq!(
                Some(d.len()),
                record.reply_size(element),
                "{record:?} element {element}"
            );
        }
    }
}

const JOB: &str =
    "/JOB\r\n//NAME T1\r\n//POS\r\n///NPOS 1,0,0,0,0,0\r\n///TOOL 0\r\n///POSTYPE BASE\r\n\
///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\r\n\
C00000=420.000,10.000,300.000,180.0000,0.0000,0.0000\r\n//INST\r\n///DATE 2026/12/12 09:00\r\n\
///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\nMOVJ C00000 VJ=10.00\r\nEND\r\n";

#[test]
fn a_repeated_load_block_is_acked_again_and_stored_once() {
    let peer: SocketAddr = "127.0.0.1:5555".parse().unwrap();
    let mut c = controller(EmulatorConfig::default());
    let req = file::request(FileService::Load, 9, b"T1.JBI").unwrap();
    let r = c.handle_file(peer, &req).unwrap();
    let (h, _) = ReplyHeader::decode(&r).unwrap();
    assert_eq!((h.status, h.block, h.service), (0, 0, 0x95));
    let bytes = JOB.as_bytes();
    let (a, b) = bytes.split_at(200);
    let p1 = file::pc_packet(FileService::Load, 9, 1, a).unwrap();
    for _ in 0..2 {
        let r = c.handle_file(peer, &p1).unwrap();
        assert_eq!(ReplyHeader::decode(&r).unwrap().0.block, 1);
    }
    // another peer meanwhile: busy
    let other: SocketAddr = "127.0.0.1:6666".parse().unwrap();
    let r = c
        .handle_file(
            other,
            &file::request(FileService::List, 1, b"*.JBI").unwrap(),
        )
        .unwrap();
    assert_eq!(added(&r), (0x1F, Some(0xE444)));
    let p2 = file::pc_packet(FileService::Load, 9, LAST_BLOCK | 2, b).unwrap();
    for _ in 0..2 {
        let r = c.handle_file(peer, &p2).unwrap();
        let (h, _) = ReplyHeader::decode(&r).unwrap();
        assert_eq!((h.status, h.block), (0, LAST_BLOCK | 2));
    }
    assert_eq!(c.file("t1.jbi").unwrap(), bytes);
    // a late ACK for a transfer that does not exist is dropped
    let late = file::pc_packet(FileService::Save, 77, 1, &[]).unwrap();
    assert_eq!(c.handle_file(peer, &late), None);
    // a delete whose name ends in NUL: E49D
    let mut del = file::request(FileService::Delete, 3, b"T1.JBI").unwrap();
    del.push(0);
    del[6] += 1;
    assert_eq!(
        added(&c.handle_file(peer, &del).unwrap()),
        (0x1F, Some(0xE49D))
    );
}

#[test]
fn a_save_sends_479_byte_blocks_and_a_single_block_file_is_0x80000001() {
    let peer: SocketAddr = "127.0.0.1:5555".parse().unwrap();
    let mut c = controller(EmulatorConfig::default());
    c.install_job("T1.JBI", JOB.as_bytes()).unwrap();
    let r = c
        .handle_file(
            peer,
            &file::request(FileService::Save, 4, b"T1.JBI").unwrap(),
        )
        .unwrap();
    let (h, d) = ReplyHeader::decode(&r).unwrap();
    assert_eq!((h.block, h.service), (LAST_BLOCK | 1, 0x96));
    assert_eq!(d, JOB.as_bytes());
    // the final ACK gets no answer
    let ack = file::pc_packet(FileService::Save, 4, LAST_BLOCK | 1, &[]).unwrap();
    assert_eq!(c.handle_file(peer, &ack), None);
}

#[test]
fn the_transfer_of_a_silent_peer_is_discarded_after_the_timeout() {
    let peer: SocketAddr = "127.0.0.1:5555".parse().unwrap();
    let other: SocketAddr = "127.0.0.1:6666".parse().unwrap();
    let mut c = controller(EmulatorConfig::default());
    c.handle_file(
        peer,
        &file::request(FileService::Load, 9, b"T1.JBI").unwrap(),
    );
    let list = file::request(FileService::List, 1, b"*.JBI").unwrap();
    assert_eq!(
        added(&c.handle_file(other, &list).unwrap()),
        (0x1F, Some(0xE444))
    );
    c.advance(6.0);
    let r = c.handle_file(other, &list).unwrap();
    assert_eq!(ReplyHeader::decode(&r).unwrap().0.status, 0);
}

proptest! {
    #[test]
    fn any_datagram_gets_a_conformant_reply_or_is_dropped(
        b in proptest::collection::vec(any::<u8>(), 0..600),
        as_request in any::<bool>(),
        cmd in prop_oneof![0x70u16..=0x8C, 0x300u16..=0x30C, 0x411u16..=0x413],
    ) {
        let mut c = controller(EmulatorConfig { servo: true, ..EmulatorConfig::default() });
        let peer: SocketAddr = "127.0.0.1:5555".parse().unwrap();
        // Either raw bytes, or a valid header for a real command with a random payload.
        let dgram = if as_request {
            let mut h = RequestHeader { division: Division::Robot, request_id: 3, block: 0, command: cmd,
                instance: u16::from(b.first().copied().unwrap_or(1)), attribute: b.get(1).copied().unwrap_or(0) % 14,
                service: [0x01, 0x02, 0x0E, 0x10, 0x33, 0x34][b.len() % 6] }
                .encode(&b[..b.len().min(479)]).unwrap();
            h.truncate(511);
            h
        } else { b.clone() };
        for reply in [c.handle_robot(&dgram), c.handle_file(peer, &dgram)].into_iter().flatten() {
            let (h, d) = ReplyHeader::decode(&reply).expect("replies decode");
            prop_assert_eq!(reply.len(), 32 + d.len());
            if dgram.len() >= 12 { prop_assert_eq!(h.request_id, dgram[11]); }
            if h.status != 0 { prop_assert!(d.is_empty()); }
        }
        c.advance(0.01);
    }
}
