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
