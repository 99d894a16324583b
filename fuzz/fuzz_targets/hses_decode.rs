//! Every HSES decoder on arbitrary bytes: none may panic or read out of bounds.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nx100::hses::command::{Position, Value, Var};
use nx100::hses::header::{ReplyHeader, RequestHeader};
use nx100::hses::reply;


fuzz_target!(|b: &[u8]| {
    if let Ok((_, req)) = nx100::hses::command::Request::decode(b) {
        // What decodes must encode back to a datagram that decodes to the same request.
        if let Ok(again) = req.encode(b[11]) {
            let (_, r2) = nx100::hses::command::Request::decode(&again).expect("re-decode");
            assert_eq!(format!("{req:?}"), format!("{r2:?}"));
        }
    }
    let _ = RequestHeader::decode_any(b, None);
    if let Ok((h, d)) = ReplyHeader::decode(b) {
        let _ = reply::check(&h);
        let _ = reply::Status::decode(d);
        let _ = reply::Alarm::decode(d);
        let _ = reply::AlarmDetailed::decode(d);
        let _ = reply::ExecutingJob::decode(d);
        let _ = reply::SystemInfo::decode(d);
        let _ = reply::ManagementTime::decode(d);
        let _ = reply::axis_names(d);
        let _ = reply::axis_words(0x76, d);
        let _ = Position::decode(d);
        for v in Var::ALL {
            let _ = Value::decode(v, d);
            let count = d.get(..4).map_or(0, |c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]));
            let _ = reply::plural(v, count, d);
        }
    }
    let _ = nx100::hses::file::parse_list(b);
});
