//! `PlantConfig::layout` (the scene from the configuration, no physics built) against what the
//! plant itself reads back from rapier after building: the same bodies, solids and poses.

use cellsim::{
    Bellows, CupSpec, Mount, ObstacleShape, ObstacleSpec, Plant, PlantConfig, Pose, Solid,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

/// A cell with something of every kind: a rotated, offset robot base, a tilted start, two cups,
/// a fixed box, a sprung rotated hammer and a sprung block.
fn busy_cell(bellows: Option<Bellows>) -> PlantConfig {
    let mut cfg = PlantConfig {
        bellows,
        robot_base: Pose::from_parts(
            Translation3::new(0.003, -0.002, 0.001),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.02),
        ),
        start_tcp: Pose::from_parts(
            Translation3::new(0.4, 0.1, 0.3),
            UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.1, -0.3),
        ),
        ..PlantConfig::default()
    };
    cfg.cups.push(CupSpec::at("cup1", [0.4, 0.1, 0.2]));
    cfg.cups.push(CupSpec::at("cup2", [0.6, -0.1, 0.0]));
    let spring = |axis| Mount::Spring {
        axis,
        stiffness_n_per_m: 1e4,
        damping_n_s_per_m: 100.0,
    };
    cfg.obstacles.push(ObstacleSpec {
        name: "fence".into(),
        shape: ObstacleShape::Box {
            half_extents_m: [0.01, 0.2, 0.05],
        },
        pose: Pose::translation(0.8, 0.0, 0.05),
        mass_kg: 1.0,
        mount: Mount::Fixed,
    });
    cfg.obstacles.push(ObstacleSpec {
        name: "hammer".into(),
        shape: ObstacleShape::HAMMER,
        pose: Pose::from_parts(
            Translation3::new(0.4, 0.01, 0.021),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
        ),
        mass_kg: 0.6,
        mount: spring([0.0, 0.0, -1.0]),
    });
    cfg.obstacles.push(ObstacleSpec {
        name: "wall".into(),
        shape: ObstacleShape::Box {
            half_extents_m: [0.01, 0.12, 0.12],
        },
        pose: Pose::translation(0.65, 0.0, 0.15),
        mass_kg: 2.0,
        mount: spring([1.0, 0.0, 0.0]),
    });
    cfg
}

fn assert_pose_near(what: &str, a: &Pose, b: &Pose) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(
        dt < 1e-12 && dr < 1e-12,
        "{what}: {a:?} vs {b:?} ({dt} m, {dr} rad)"
    );
}

fn assert_solid_near(what: &str, a: &Solid, b: &Solid) {
    let near = |x: f64, y: f64| (x - y).abs() < 1e-12;
    let same = match (a, b) {
        (Solid::Box { size_m: p }, Solid::Box { size_m: q }) => {
            p.iter().zip(q).all(|(x, y)| near(*x, *y))
        }
        (
            Solid::Cylinder {
                radius_m: r1,
                height_m: h1,
            },
            Solid::Cylinder {
                radius_m: r2,
                height_m: h2,
            },
        ) => near(*r1, *r2) && near(*h1, *h2),
        _ => false,
    };
    assert!(same, "{what}: {a:?} vs {b:?}");
}

#[test]
fn the_layout_is_the_scene_the_plant_builds() {
    for bellows in [None, Some(Bellows::default())] {
        let cfg = busy_cell(bellows);
        let layout = cfg.layout();
        let plant = Plant::new(cfg).unwrap();
        let built = plant.bodies();
        assert_eq!(layout.len(), built.len());
        assert_eq!(built.len(), 7, "table, gripper, two cups, three obstacles");
        for (i, ((planned, pose), b)) in layout.iter().zip(&built).enumerate() {
            assert_eq!(planned.name, b.name);
            assert_eq!(planned.kind, b.kind, "{}", b.name);
            assert_eq!(planned.solids.len(), b.solids.len(), "{}", b.name);
            for (j, ((s, at), (bs, bat))) in planned.solids.iter().zip(&b.solids).enumerate() {
                let what = format!("{} solid {j} (bellows {})", b.name, bellows.is_some());
                assert_solid_near(&what, s, bs);
                assert_pose_near(&what, at, bat);
            }
            assert_pose_near(&b.name, pose, &plant.body_pose(i).unwrap());
        }
    }
}

#[test]
fn the_gripper_is_shorter_by_the_bellows_stroke() {
    let b = Bellows::default();
    let rigid = busy_cell(None).layout();
    let soft = busy_cell(Some(b)).layout();
    let height = |l: &[(cellsim::BodyView, Pose)]| match l[1].0.solids[0].0 {
        Solid::Cylinder { height_m, .. } => height_m,
        Solid::Box { .. } => panic!("the gripper is a cylinder"),
    };
    let tool = PlantConfig::default().tool.length_m;
    assert!((height(&rigid) - tool).abs() < 1e-15);
    assert!((height(&soft) - (tool - b.stroke_m)).abs() < 1e-15);
}
