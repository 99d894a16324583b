//! Log messages back into values (the report, the replay, the tests).

use super::*;

/// A log message decoded (the channels a reader of runs needs).
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// `/wrench/raw`: (run time ns, seq, wrench) per sample.
    Raw(Vec<(u64, u64, [f64; 6])>),
    /// `/wrench/filtered`.
    Filtered([f64; 6]),
    /// `/setpoint`: setpoint and selection.
    Setpoint([f64; 6], [bool; 6]),
    /// `/controller`: u per axis.
    Correction([f64; 6]),
    /// `/events`.
    Event(Event),
    /// A channel these readers do not need.
    Other,
}

pub(super) fn six<T: Copy + Default>(field: &str, v: &[T]) -> std::result::Result<[T; 6], String> {
    <[T; 6]>::try_from(v).map_err(|_| format!("{field}: {} values, expected 6", v.len()))
}

/// Decodes one message of `topic` in its channel's message `encoding`; an error says what was
/// wrong with it (its channel and index are the caller's to add).
pub fn decode_as(topic: &str, encoding: &str, data: &[u8]) -> std::result::Result<Decoded, String> {
    let want = CHANNELS
        .iter()
        .find(|c| c.topic == topic)
        .map_or(encoding, |c| c.message_encoding);
    if encoding != want {
        return Err(format!(
            "message encoding {encoding:?}, expected {want:?} (a log recorded before the protobuf channels?)"
        ));
    }
    decode(topic, data)
}

/// Decodes one message of `topic`, assuming this version's encoding of its channel (see
/// [`decode_as`] to check it); an error says what was wrong with it.
pub fn decode(topic: &str, data: &[u8]) -> std::result::Result<Decoded, String> {
    use prost::Message as _;
    let pb =
        |e: prost::DecodeError| format!("not a protobuf message of this channel's schema ({e})");
    let channel = CHANNELS.iter().position(|c| c.topic == topic);
    Ok(match channel {
        Some(RAW) => {
            let b = proto::WrenchBatch::decode(data).map_err(pb)?;
            Decoded::Raw(b.samples().ok_or("columns of different lengths")?)
        }
        Some(FILTERED) => Decoded::Filtered(proto::Wrench::decode(data).map_err(pb)?.wrench()),
        Some(SETPOINT) => {
            let s = proto::Setpoint::decode(data).map_err(pb)?;
            Decoded::Setpoint(
                six("setpoint", &s.setpoint)?,
                six("selection", &s.selection)?,
            )
        }
        Some(CONTROLLER) => {
            let c = proto::Controller::decode(data).map_err(pb)?;
            Decoded::Correction(six("u", &c.u)?)
        }
        Some(EVENTS) => {
            let e: EventMsg = serde_json::from_slice(data).map_err(|e| e.to_string())?;
            Decoded::Event(e.event)
        }
        _ => Decoded::Other,
    })
}
