//! The run log's scene channels as the encoder writes them: the scene once, the bodies' frames one
//! message per round, the contact-force arrow every 20 ms. (The Foxglove app's view of them is
//! checked in python/tests/test_run_scene.py with Foxglove's published schemas.)

use cellctl_runtime::cell::{BodyRole, Pose, Scene, SceneBody, Solid};
use cellctl_runtime::record::{
    LogEncoder, Record, CONTACT, FILTERED, SCENE, SCENE_PERIOD_NS, SCENE_TF,
};
use foxglove::messages::{FrameTransforms, SceneUpdate};
use nalgebra::Translation3;
use prost::Message as _;

fn scene() -> Scene {
    let body = |name: &str, role| SceneBody {
        name: name.into(),
        role,
        solids: vec![(
            Solid::Box {
                size_m: [0.1, 0.2, 0.3],
            },
            Pose::identity(),
        )],
    };
    Scene {
        robot_base: Pose::from_parts(Translation3::new(0.0, 0.0, 0.5), Default::default()),
        bodies: vec![body("table", BodyRole::Fixed), body("cup", BodyRole::Part)],
    }
}

fn push(enc: &mut LogEncoder, r: Record) -> Vec<(usize, u64, Vec<u8>)> {
    let mut out = Vec::new();
    enc.push(&r, |ch, t, d| -> Result<(), ()> {
        out.push((ch, t, d.to_vec()));
        Ok(())
    })
    .unwrap();
    out
}

fn body(t_ns: u64, body: u16, z: f64) -> Record {
    Record::Body {
        t_ns,
        body,
        pose: Pose::from_parts(Translation3::new(0.0, 0.0, z), Default::default()),
    }
}

#[test]
fn without_a_scene_body_records_log_nothing() {
    let mut enc = LogEncoder::new(1);
    assert!(push(&mut enc, body(0, 0, 0.1)).is_empty());
}

#[test]
fn the_scene_is_logged_once_and_the_bodies_once_per_round() {
    let mut enc = LogEncoder::new(1);
    let mut first = Vec::new();
    enc.scene(&scene(), |ch, t, d| -> Result<(), ()> {
        first.push((ch, t, d.to_vec()));
        Ok(())
    })
    .unwrap();
    let [(ch, 0, data)] = first.as_slice() else {
        panic!("{first:?}")
    };
    assert_eq!(*ch, SCENE);
    let u = SceneUpdate::decode(data.as_slice()).unwrap();
    let ids: Vec<_> = u.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["body/table", "body/cup"]);
    assert!(u
        .entities
        .iter()
        .all(|e| e.frame_id == e.id && e.frame_locked));
    // The first body of a round logs nothing; the last logs every frame.
    assert!(push(&mut enc, body(40, 0, 0.1)).is_empty());
    let out = push(&mut enc, body(40, 1, 0.2));
    let [(SCENE_TF, 40, data)] = out.as_slice() else {
        panic!("{out:?}")
    };
    let tf = FrameTransforms::decode(data.as_slice()).unwrap();
    let frames: Vec<_> = tf
        .transforms
        .iter()
        .map(|t| {
            (
                t.parent_frame_id.as_str(),
                t.child_frame_id.as_str(),
                t.translation.unwrap().z,
            )
        })
        .collect();
    assert_eq!(
        frames,
        [
            ("world", "base", 0.5),
            ("world", "body/table", 0.1),
            ("world", "body/cup", 0.2)
        ]
    );
    // A body the scene does not have is ignored.
    assert!(push(&mut enc, body(60, 2, 0.3)).is_empty());
}

#[test]
fn the_contact_arrow_comes_every_scene_period_and_only_above_the_noise() {
    let mut enc = LogEncoder::new(1);
    let mut arrows = Vec::new();
    for tick in 0..100u64 {
        let t_ns = tick * 1_000_000;
        let fz = if tick < 50 { 0.1 } else { 5.0 };
        for (ch, t, d) in push(
            &mut enc,
            Record::FilteredWrench {
                t_ns,
                wrench: [0.0, 0.0, fz, 0.0, 0.0, 0.0],
            },
        ) {
            if ch == CONTACT {
                let u = SceneUpdate::decode(d.as_slice()).unwrap();
                let e = &u.entities[0];
                assert_eq!(e.frame_id, "tcp");
                let len: Vec<f64> = e
                    .arrows
                    .iter()
                    .map(|a| a.shaft_length + a.head_length)
                    .collect();
                arrows.push((t, len));
            } else {
                assert_eq!(ch, FILTERED);
            }
        }
    }
    let times: Vec<u64> = arrows.iter().map(|a| a.0).collect();
    assert_eq!(
        times,
        (0..5).map(|k| k * SCENE_PERIOD_NS).collect::<Vec<_>>()
    );
    // 0.1 N is below the arrow's threshold; 5 N is a 50 mm arrow.
    assert!(arrows[..3].iter().all(|a| a.1.is_empty()));
    for a in &arrows[3..] {
        assert_eq!(a.1.len(), 1);
        assert!((a.1[0] - 0.05).abs() < 1e-12, "{a:?}");
    }
}
