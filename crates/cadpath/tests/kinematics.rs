//! The shipped HP6: URDF vs the published DH chain, OPW fit, IK round trips, bad URDFs.

use std::f64::consts::PI;

use cadpath::{hp6, CadError, Joints, OpwParams, Pose, Robot, HP6_URDF};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// Standard DH: A = Rz(θ)·Tz(d)·Tx(a)·Rx(α). The URDF's d4 is 0.640 (docs/hp6.md: parameterised).
fn dh_fk(q: &Joints, d4: f64) -> Pose {
    let dh = [
        (0.0, 0.150, -PI / 2.0),
        (0.0, 0.570, -PI),
        (0.0, 0.155, -PI / 2.0),
        (-d4, 0.0, PI / 2.0),
        (0.0, 0.0, -PI / 2.0),
        (-0.095, 0.0, PI),
    ];
    let mastering = [0.0, -PI / 2.0, 0.0, 0.0, -PI / 2.0, 0.0];
    let mut t = Pose::translation(0.0, 0.0, 0.450);
    for i in 0..6 {
        let (d, a, alpha) = dh[i];
        let theta = q[i] + mastering[i];
        t =
            t * Pose::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta),
            ) * Pose::translation(a, 0.0, d)
                * Pose::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
                );
    }
    t
}

fn joints_in_limits() -> impl Strategy<Value = Joints> {
    (
        -2.9f64..2.9,
        -1.5f64..2.6,
        -2.9f64..2.9,
        -3.0f64..3.0,
        // keep clear of the wrist singularity (θ5 = 0 is B = ±90° from flange-down here)
        prop_oneof![-2.3f64..-1.62, -1.52f64..1.52, 1.62f64..2.3],
        -6.0f64..6.0,
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
}

#[test]
fn mastering_pose_has_the_flange_pointing_down_in_front() {
    let k = hp6().unwrap();
    let p = k.fk(&[0.0; 6]);
    let t = p.translation.vector;
    assert!(
        (t.x - 0.790).abs() < 1e-12 && t.y.abs() < 1e-12 && (t.z - 1.080).abs() < 1e-12,
        "{t:?}"
    );
    let z = p.rotation * Vector3::z();
    assert!(
        (z + Vector3::z()).norm() < 1e-12,
        "flange Z points down: {z:?}"
    );
}

proptest! {
    #[test]
    fn urdf_forward_kinematics_equals_the_dh_chain(q in joints_in_limits()) {
        let k = hp6().unwrap();
        let a = k.fk(&q);
        let b = dh_fk(&q, 0.640);
        prop_assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
        prop_assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
    }

    #[test]
    fn fitted_opw_reproduces_the_urdf(q in joints_in_limits()) {
        let k = hp6().unwrap();
        let a = k.fk(&q);
        let b = k.opw.params.fk(&k.opw.to_opw(&q)) * k.opw.tool;
        prop_assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
    }

    #[test]
    fn ik_round_trips_and_returns_the_seed_configuration(q in joints_in_limits()) {
        let k = hp6().unwrap();
        let p = k.fk(&q);
        // wrist centre clear of the base axis (the shoulder singularity margin is 50 mm)
        let c = p.translation.vector - p.rotation * Vector3::z() * 0.095;
        prop_assume!((c.x * c.x + c.y * c.y).sqrt() > 0.06);
        let sol = k.ik(&p, &q).unwrap();
        let back = k.fk(&sol);
        prop_assert!((back.translation.vector - p.translation.vector).norm() < 1e-9);
        prop_assert!(back.rotation.angle_to(&p.rotation) < 1e-9);
        // the closest solution to the configuration that made the pose is that configuration
        for i in 0..6 {
            prop_assert!((sol[i] - q[i]).abs() < 1e-7, "joint {}: {} vs {}", i, sol[i], q[i]);
        }
        // every solution is a solution
        for s in k.ik_all(&p, &q) {
            prop_assert!((k.fk(&s).translation.vector - p.translation.vector).norm() < 1e-9);
            k.robot.check_limits(&s).unwrap();
        }
    }
}

#[test]
fn out_of_reach_poses_are_reported() {
    let k = hp6().unwrap();
    let far = Pose::translation(3.0, 0.0, 0.5);
    match k.ik(&far, &[0.0; 6]) {
        Err(CadError::Unreachable { pose, .. }) => assert!(pose.contains("3000.000"), "{pose}"),
        other => panic!("{other:?}"),
    }
    let nan = Pose::translation(f64::NAN, 0.0, 0.5);
    assert!(matches!(
        k.ik(&nan, &[0.0; 6]),
        Err(CadError::NonFinite { .. })
    ));
}

#[test]
fn wrong_opw_parameters_are_rejected() {
    let robot = Robot::from_urdf_str(HP6_URDF, "hp6", None).unwrap();
    let bad = OpwParams {
        c2: 0.6,
        ..OpwParams::HP6
    };
    assert!(matches!(
        cadpath::Kinematics::new(robot, bad),
        Err(CadError::OpwMismatch { .. })
    ));
}

#[test]
fn malformed_urdfs_name_what_is_wrong() {
    let e =
        Robot::from_urdf_str("<robot name='x'><link name='a'/>", "broken.urdf", None).unwrap_err();
    assert!(e.to_string().contains("broken.urdf"), "{e}");
    let five = HP6_URDF.replace(
        r#"<joint name="joint_t" type="revolute">"#,
        r#"<joint name="joint_t" type="fixed">"#,
    );
    let e = Robot::from_urdf_str(&five, "five.urdf", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("found 5 revolute joints"), "{e}");
    let e = Robot::from_urdf_str(HP6_URDF, "hp6", Some("gripper"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("gripper"), "{e}");
}

#[test]
fn opw_lengths_are_measured_from_the_urdf() {
    let robot = Robot::from_urdf_str(HP6_URDF, "hp6", None).unwrap();
    let m = cadpath::opw::derive_lengths(&robot).unwrap();
    let h = OpwParams::HP6;
    for (got, want) in [
        (m.a1, h.a1),
        (m.a2, h.a2.abs()),
        (m.b, 0.0),
        (m.c1, h.c1),
        (m.c2, h.c2),
        (m.c3, h.c3),
        (m.c4, h.c4),
    ] {
        assert!((got - want).abs() < 1e-9, "{m:?}");
    }
}

#[test]
fn another_ortho_parallel_urdf_gets_closed_form_ik_without_given_parameters() {
    // The HP6 with MH12-like lengths: nothing in the code knows these numbers.
    let other = HP6_URDF
        .replace(r#"<origin xyz="0.150 0 0""#, r#"<origin xyz="0.155 0 0""#)
        .replace(r#"<origin xyz="0.570 0 0""#, r#"<origin xyz="0.614 0 0""#)
        .replace(
            r#"<origin xyz="0.155 0 0" rpy="-1.5707963267948966 0 0"/>"#,
            r#"<origin xyz="0.200 0 0" rpy="-1.5707963267948966 0 0"/>"#,
        )
        .replace(r#"<origin xyz="0 0 -0.640""#, r#"<origin xyz="0 0 -0.700""#)
        .replace(r#"<origin xyz="0 0 -0.095""#, r#"<origin xyz="0 0 -0.100""#);
    let robot = Robot::from_urdf_str(&other, "mh12-like", None).unwrap();
    let k = cadpath::Kinematics::from_urdf(robot).unwrap();
    assert!((k.opw.params.c2 - 0.614).abs() < 1e-9 && (k.opw.params.c3 - 0.700).abs() < 1e-9);
    for q in [
        [0.3, 0.2, -0.4, 0.5, 0.7, -1.0],
        [-1.2, 0.9, 0.3, -2.0, -0.8, 2.5],
    ] {
        let p = k.fk(&q);
        let s = k.ik(&p, &q).unwrap();
        assert!((k.fk(&s).translation.vector - p.translation.vector).norm() < 1e-9);
        assert!(
            s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7),
            "{s:?} vs {q:?}"
        );
    }
}
