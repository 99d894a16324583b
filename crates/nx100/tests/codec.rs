//! HSES codec: the reference's example packets byte for byte, round trips of generated requests,
//! and decoders that never panic on any byte sequence.

use nx100::hses::command::{AxisRecord, MoveCartesian, MovePulse, Position, Record, Value, Var};
use nx100::hses::header::{Division, ReplyHeader, RequestHeader};
use nx100::hses::reply::{check, Status};
use nx100::hses::units::{Micrometres, Speed, TenThousandthDeg};
use nx100::hses::{command::Request, error::CodecError};
use proptest::prelude::*;

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

const HDR_REQ_STATUS: &str = "59 45 52 43 20 00 00 00 03 01 00 2a 00 00 00 00 39 39 39 39 39 39 39 39 72 00 01 00 00 01 00 00";

#[test]
fn status_read_request_and_reply_match_the_reference() {
    assert_eq!(Request::STATUS.encode(0x2A).unwrap(), hex(HDR_REQ_STATUS));
    let reply = hex(
        "59 45 52 43 20 00 08 00 03 01 01 2a 00 00 00 80 39 39 39 39 39 39 39 39 81 00 00 00 00 00 00 00 \
         c4 00 00 00 40 00 00 00",
    );
    let (h, data) = ReplyHeader::decode(&reply).unwrap();
    assert_eq!(
        (h.request_id, h.service, h.status, h.block),
        (0x2A, 0x81, 0, 0x8000_0000)
    );
    check(&h).unwrap();
    let s = Status::decode(data).unwrap();
    assert!(s.continuous() && s.play() && s.remote() && s.servo_on());
    assert!(!s.running() && !s.teach() && !s.alarm());
    // and our encoder writes the same reply
    let (req, _) = RequestHeader::decode(&hex(HDR_REQ_STATUS)).unwrap();
    assert_eq!(ReplyHeader::ok(&req).encode(&s.encode()).unwrap(), reply);
}

#[test]
fn d_variable_write_matches_the_reference() {
    let w = Request::WriteVar {
        index: 10,
        value: Value::D(-1000),
    };
    let expect = hex(
        "59 45 52 43 20 00 04 00 03 01 00 2b 00 00 00 00 39 39 39 39 39 39 39 39 7c 00 0a 00 01 10 00 00 18 fc ff ff",
    );
    assert_eq!(w.encode(0x2B).unwrap(), expect);
    assert_eq!(Request::decode(&expect).unwrap(), (0x2B, w));
}

#[test]
fn linear_move_matches_the_reference() {
    let m = Request::MoveCartesian(MoveCartesian {
        kind: 2,
        robot_group: 1,
        speed: Speed::linear_mm_s(50.0),
        frame: 16,
        xyz: [450.0, 150.0, 300.0].map(|v| Micrometres::from_mm(v).unwrap()),
        rxyz: [180.0, 0.0, 0.0].map(|v| TenThousandthDeg::from_deg(v).unwrap()),
        figure: 0,
        extended_figure: 0,
        tool: 0,
        user_frame: 0,
    });
    let mut expect = hex(
        "59 45 52 43 20 00 68 00 03 01 00 2c 00 00 00 00 39 39 39 39 39 39 39 39 8a 00 02 00 01 02 00 00 \
         01 00 00 00 00 00 00 00 01 00 00 00 f4 01 00 00 10 00 00 00 d0 dd 06 00 f0 49 02 00 e0 93 04 00 \
         40 77 1b 00",
    );
    expect.resize(32 + 104, 0);
    assert_eq!(m.encode(0x2C).unwrap(), expect);
    assert_eq!(Request::decode(&expect).unwrap(), (0x2C, m));
}

#[test]
fn error_reply_names_the_added_status() {
    let r = hex("59 45 52 43 20 00 00 00 03 01 01 2d 00 00 00 80 39 39 39 39 39 39 39 39 90 1f 01 00 70 20 00 00");
    let (h, _) = ReplyHeader::decode(&r).unwrap();
    let e = check(&h).unwrap_err();
    assert_eq!((e.status, e.added), (0x1F, 0x2070));
    assert!(e.to_string().contains("servo off"), "{e}");
}

#[test]
fn malformed_datagrams_are_typed_errors() {
    let good = hex(HDR_REQ_STATUS);
    assert!(matches!(
        RequestHeader::decode(&good[..31]),
        Err(CodecError::Short { len: 31 })
    ));
    let mut b = good.clone();
    b[0] = b'X';
    assert!(matches!(
        RequestHeader::decode(&b),
        Err(CodecError::Identifier { .. })
    ));
    let mut b = good.clone();
    b[4] = 0x21;
    assert!(matches!(
        RequestHeader::decode(&b),
        Err(CodecError::HeaderSize { found: 0x21 })
    ));
    let mut b = good.clone();
    b[6] = 4;
    assert!(matches!(
        RequestHeader::decode(&b),
        Err(CodecError::DataSize {
            declared: 4,
            actual: 0
        })
    ));
    let mut b = good.clone();
    b[9] = 7;
    assert!(matches!(
        RequestHeader::decode(&b),
        Err(CodecError::Field { offset: 9, .. })
    ));
    let mut b = good.clone();
    b[24] = 0x99;
    assert!(matches!(
        Request::decode(&b),
        Err(CodecError::UnknownCommand { command: 0x99, .. })
    ));
    // wrong data size for the command
    let mut b = Request::WriteVar {
        index: 1,
        value: Value::D(5),
    }
    .encode(1)
    .unwrap();
    b.truncate(34);
    b[6] = 2;
    assert!(matches!(
        Request::decode(&b),
        Err(CodecError::PayloadSize { command: 0x7C, .. })
    ));
    // a plural B read with an odd count
    let odd = RequestHeader {
        division: Division::Robot,
        request_id: 0,
        block: 0,
        command: 0x302,
        instance: 0,
        attribute: 0,
        service: 0x33,
    }
    .encode(&3u32.to_le_bytes())
    .unwrap();
    assert!(matches!(
        Request::decode(&odd),
        Err(CodecError::PayloadSize { command: 0x302, .. })
    ));
    // encoding refuses what does not fit
    assert!(Request::SelectJob {
        instance: 1,
        name: vec![b'A'; 33],
        line: 0
    }
    .encode(0)
    .is_err());
    assert!(Request::ReadVars {
        var: Var::D,
        first: 0,
        count: 119
    }
    .encode(0)
    .is_err());
}

fn speed() -> impl Strategy<Value = Speed> {
    prop_oneof![
        any::<u32>().prop_map(Speed::JointHundredthPct),
        any::<u32>().prop_map(Speed::LinearTenthMmS),
        any::<u32>().prop_map(Speed::RotationTenthDegS),
    ]
}

fn position() -> impl Strategy<Value = Position> {
    (any::<[u32; 5]>(), any::<[i32; 8]>()).prop_map(|(w, axes)| Position {
        data_type: w[0],
        figure: w[1],
        tool: w[2],
        user_frame: w[3],
        extended_figure: w[4],
        axes,
    })
}

fn axis_record() -> impl Strategy<Value = AxisRecord> {
    (any::<u32>(), any::<[i32; 8]>()).prop_map(|(data_type, axes)| AxisRecord { data_type, axes })
}

fn value_of(var: Var) -> BoxedStrategy<Value> {
    match var {
        Var::B => any::<u8>().prop_map(Value::B).boxed(),
        Var::Io => any::<u8>().prop_map(Value::Io).boxed(),
        Var::I => any::<i16>().prop_map(Value::I).boxed(),
        Var::M => any::<u16>().prop_map(Value::M).boxed(),
        Var::D => any::<i32>().prop_map(Value::D).boxed(),
        Var::R => any::<f32>()
            .prop_filter("NaN != NaN", |f| !f.is_nan())
            .prop_map(Value::R)
            .boxed(),
        Var::S => proptest::collection::vec(1u8..=255, 0..=16)
            .prop_map(Value::S)
            .boxed(),
        Var::S32 => proptest::collection::vec(1u8..=255, 0..=32)
            .prop_map(Value::S32)
            .boxed(),
        Var::P => position().prop_map(Value::P).boxed(),
        Var::Bp => axis_record().prop_map(Value::Bp).boxed(),
        Var::Ex => axis_record().prop_map(Value::Ex).boxed(),
    }
}

fn var() -> impl Strategy<Value = Var> {
    proptest::sample::select(&Var::ALL[..])
}

fn request() -> impl Strategy<Value = Request> {
    prop_oneof![
        (
            proptest::sample::select(&Record::ALL[..]),
            any::<u16>(),
            0u8..=13
        )
            .prop_filter_map("element exists", |(record, instance, element)| {
                record.reply_size(element).map(|_| Request::Read {
                    record,
                    instance,
                    // A whole-only record read as element 1 is the same request as element 0.
                    element: if record.elements().len() == 1 {
                        0
                    } else {
                        element
                    },
                })
            }),
        (var(), any::<u16>(), 0u8..=13).prop_filter_map("element exists", |(var, index, e)| {
            let element = if var.is_record() { e } else { 0 };
            (element as usize <= var.size() / 4).then_some(Request::ReadVar {
                var,
                index,
                element,
            })
        }),
        (var(), any::<u16>()).prop_flat_map(
            |(v, index)| value_of(v).prop_map(move |value| Request::WriteVar { index, value })
        ),
        (var(), any::<u16>(), any::<u32>()).prop_map(|(var, first, c)| Request::ReadVars {
            var,
            first,
            count: {
                let max = var.max_plural() as u32;
                let c = 1 + c % max;
                if var.even_counts() {
                    (c + 1).min(max) & !1
                } else {
                    c
                }
            }
        }),
        (var(), any::<u16>(), any::<usize>()).prop_flat_map(|(v, first, n)| {
            let mut n = 1 + n % v.max_plural();
            if v.even_counts() {
                n = (n + 1).min(v.max_plural()) & !1;
            }
            proptest::collection::vec(value_of(v), n)
                .prop_map(move |values| Request::WriteVars { first, values })
        }),
        any::<bool>().prop_map(Request::Hold),
        any::<bool>().prop_map(Request::Servo),
        Just(Request::StartJob),
        (proptest::collection::vec(b'A'..=b'Z', 1..=32), 0u32..=9999).prop_map(|(name, line)| {
            Request::SelectJob {
                instance: 1,
                name,
                line,
            }
        }),
        (
            1u16..=3,
            speed(),
            any::<[i32; 3]>(),
            any::<[i32; 3]>(),
            any::<u32>()
        )
            .prop_map(|(kind, speed, x, r, tool)| {
                Request::MoveCartesian(MoveCartesian {
                    kind,
                    robot_group: 1,
                    speed,
                    frame: 16,
                    xyz: x.map(Micrometres),
                    rxyz: r.map(TenThousandthDeg),
                    figure: 0,
                    extended_figure: 0,
                    tool,
                    user_frame: 0,
                })
            }),
        (speed(), any::<[i32; 8]>()).prop_map(|(speed, axes)| Request::MovePulse(MovePulse {
            kind: 1,
            robot_group: 1,
            speed,
            axes,
            tool: 0
        })),
    ]
}

proptest! {
    #[test]
    fn decode_of_encode_is_identity(req in request(), id in any::<u8>()) {
        let bytes = req.encode(id).unwrap();
        prop_assert!(bytes.len() <= 32 + 479);
        prop_assert_eq!(Request::decode(&bytes).unwrap(), (id, req));
    }

    #[test]
    fn encode_into_writes_what_encode_does(req in request(), id in any::<u8>()) {
        let mut buf = vec![0xAA; 7]; // stale content is cleared
        req.encode_into(id, &mut buf).unwrap();
        prop_assert_eq!(buf, req.encode(id).unwrap());
    }

    #[test]
    fn decoders_never_panic_on_any_bytes(b in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = Request::decode(&b);
        let _ = ReplyHeader::decode(&b);
        let _ = Status::decode(&b);
        let _ = Position::decode(&b);
        let _ = nx100::hses::reply::Alarm::decode(&b);
        for v in Var::ALL {
            let _ = Value::decode(v, &b);
        }
    }

    #[test]
    fn decoders_never_panic_on_valid_headers_with_any_payload(
        cmd in prop_oneof![0x70u16..=0x8C, 0x300u16..=0x30C, 0x411u16..=0x413, any::<u16>()],
        inst in any::<u16>(), attr in any::<u8>(),
        svc in prop_oneof![Just(0x01u8), Just(0x02), Just(0x0E), Just(0x10), Just(0x33), Just(0x34), any::<u8>()],
        data in proptest::collection::vec(any::<u8>(), 0..=479),
    ) {
        let b = RequestHeader { division: Division::Robot, request_id: 0, block: 0, command: cmd, instance: inst, attribute: attr, service: svc }
            .encode(&data).unwrap();
        let _ = Request::decode(&b);
    }
}
