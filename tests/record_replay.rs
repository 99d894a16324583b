//! The MCAP log says what the loop did: digest, metrics and message counts read back equal the
//! in-memory record; the digest of the reference run is pinned.

use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
use cellctl_runtime::config::ControllerKind;
use cellctl_runtime::metrics::LogSeries;
use cellctl_runtime::record::{decode, Decoded, StreamDigest, CHANNELS};
use cellctl_runtime::recorder::read_log;

fn spec(controller: ControllerKind) -> ExperimentSpec {
    ExperimentSpec::new(Scenario::SpringContact, controller)
}

mod common;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("test", name)
}

/// Pinned digest of `cellctl experiment --scenario spring-contact --controller fuzzy-pi --seed 1`.
/// A change here means the recorded behaviour changed: check why before updating it. (Changed with
/// the contact issue: gains scheduled from k̂, first-touch and schedule events. Changed with the log
/// issue: protobuf channels, raw samples in batches of 8; the old and new logs of this run decode
/// to the same values, see the session note. Changed with the run-log scene: this cell has no
/// scene, so only `/scene/contact`, the force arrow, was added; without it the digest is the
/// previous pin, c0f25414…)
const SPRING_CONTACT_FUZZY_SEED1: &str =
    "b22f9c2d8957835b5f9e76051a61770cfa10bd3ba2b1780c1364da4a8d5fd74a";

#[test]
fn reference_run_digest_is_pinned() {
    let r = run_experiment(&spec(ControllerKind::FuzzyPi), None).unwrap();
    assert_eq!(r.digest, SPRING_CONTACT_FUZZY_SEED1);
}

#[test]
fn mcap_log_replays_to_the_same_digest_and_metrics() {
    let path = tmp("replay.mcap");
    let r = run_experiment(&spec(ControllerKind::Pi), Some(&path)).unwrap();
    let read = read_log(&path).unwrap();
    assert!(read.damage.is_none(), "{:?}", read.damage);
    let msgs = read.messages;
    let mut d = StreamDigest::default();
    for m in &msgs {
        d.update(&m.topic, m.log_time_ns, &m.data);
    }
    assert_eq!(d.hex(), r.digest, "file digest == in-memory digest");
    let replay = LogSeries::from_messages(&msgs).unwrap();
    assert_eq!(
        replay, r.series,
        "time series read back equal the live ones"
    );
    assert_eq!(replay.axis_metrics(), r.axes);
    // Every channel but the scene's: the spring cell has no scene (the force arrow it has).
    for c in CHANNELS
        .iter()
        .filter(|c| !matches!(c.topic, "/scene" | "/scene/tf"))
    {
        assert!(
            msgs.iter().any(|m| m.topic == c.topic),
            "channel {} present",
            c.topic
        );
    }
    assert!(!msgs.iter().any(|m| m.topic == "/scene"));
    // every sensor sample is in the log, once and in order: 8 kHz raw, in batches
    let mut samples = Vec::new();
    for m in msgs.iter().filter(|m| m.topic == "/wrench/raw") {
        match decode(&m.topic, &m.data).unwrap() {
            Decoded::Raw(batch) => {
                assert!(
                    !batch.is_empty() && batch.len() <= 8,
                    "{} samples",
                    batch.len()
                );
                assert_eq!(
                    m.log_time_ns, batch[0].0,
                    "a batch is logged at its first sample"
                );
                samples.extend(batch);
            }
            other => panic!("{other:?} on /wrench/raw"),
        }
    }
    assert!(
        samples
            .windows(2)
            .all(|w| w[1].1 == w[0].1 + 1 && w[1].0 > w[0].0),
        "consecutive sequence numbers, increasing times"
    );
    let raw = samples.len() as f64;
    assert!(
        (raw - r.sim_time_s * 8000.0).abs() <= 2.0,
        "{raw} raw samples in {} s",
        r.sim_time_s
    );
    std::fs::remove_file(&path).ok();
}

#[test]
fn report_writes_plots_and_summary() {
    let path = tmp("report.mcap");
    run_experiment(&spec(ControllerKind::FuzzyPi), Some(&path)).unwrap();
    let out = tmp("report-out");
    let (summary, files) = cellctl_lab::report::write_report(&path, &out).unwrap();
    assert_eq!(summary.axes.len(), 1);
    for f in [&files.force_png, &files.correction_png] {
        let bytes = std::fs::read(f).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{f:?}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files.summary_json).unwrap()).unwrap();
    assert_eq!(json["axes"][0]["axis"], 2);
    assert!(std::fs::read_to_string(&files.summary_md)
        .unwrap()
        .contains("| Fz [N] |"));
}

#[test]
fn report_on_a_non_log_names_the_file() {
    let path = tmp("not-a-log.mcap");
    std::fs::write(&path, b"hello").unwrap();
    let err = cellctl_lab::report::write_report(&path, &tmp("x"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("not-a-log.mcap"), "{err}");
}

/// A log whose channel has another message encoding than this version writes (a JSON log from
/// before the protobuf channels) is refused naming the message, its channel and the encodings,
/// instead of being decoded as protobuf by chance.
#[test]
fn a_log_in_another_encoding_is_refused_naming_the_channel() {
    let path = tmp("json-era.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let sid = w
        .add_schema("cellctl.Wrench", "jsonschema", br#"{"type":"object"}"#)
        .unwrap();
    let ch = w
        .add_channel(sid, "/wrench/filtered", "json", &Default::default())
        .unwrap();
    let body = br#"{"timestamp":{"sec":0,"nsec":0},"force":{"x":0,"y":0,"z":5},"torque":{"x":0,"y":0,"z":0}}"#;
    let header = mcap::records::MessageHeader {
        channel_id: ch,
        sequence: 1,
        log_time: 0,
        publish_time: 0,
    };
    w.write_to_known_channel(&header, body).unwrap();
    w.finish().unwrap();
    drop(w);
    let read = read_log(&path).unwrap();
    let err = LogSeries::from_messages(&read.messages).unwrap_err();
    assert!(
        err.contains("message 0 on /wrench/filtered")
            && err.contains("\"json\"")
            && err.contains("\"protobuf\""),
        "{err}"
    );
    std::fs::remove_file(&path).ok();
}

/// The log-size work holds: the `hammer` recording (every channel, every raw sample) stays under
/// 0.40 MB per second of run (0.36 measured when the protobuf channels came in; JSON with one
/// message per raw sample was 0.68), with one message per 1 kHz channel per tick and one per 8 raw
/// samples.
#[test]
fn the_hammer_log_is_small_enough_to_keep() {
    let path = tmp("size.mcap");
    let r = run_experiment(
        &ExperimentSpec::new(Scenario::Hammer, ControllerKind::FuzzyPi),
        Some(&path),
    )
    .unwrap();
    let bytes = std::fs::metadata(&path).unwrap().len() as f64;
    let mb_per_s = bytes * 1e-6 / r.sim_time_s;
    assert!(mb_per_s < 0.40, "{mb_per_s:.3} MB/s");
    let msgs = read_log(&path).unwrap().messages;
    let ticks = msgs.iter().filter(|m| m.topic == "/controller").count() as f64;
    let raw = msgs.iter().filter(|m| m.topic == "/wrench/raw").count() as f64;
    assert!(
        (raw - ticks).abs() <= 2.0,
        "{raw} raw batches, {ticks} ticks"
    );
    // Eight channels at the tick rate, the raw batches (one per tick at 8 kHz and 1 kHz), the
    // scene's two channels at 50 Hz (one per 20 ticks), events.
    assert!(
        (msgs.len() as f64) < 9.1 * ticks + 50.0,
        "{} messages",
        msgs.len()
    );
    std::fs::remove_file(&path).ok();
}
