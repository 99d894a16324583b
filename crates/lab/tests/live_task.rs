//! The task a real run is given (`scenarios::task`): its scene is the one the scenario's plant
//! would build, read here from rapier after building it (the task itself builds none), less the
//! parts; its path and configuration are the scenario's.

use std::path::PathBuf;

use cellctl_lab::scenarios::{self, Scenario, Variant};
use cellctl_lab::simcell::scene_of;
use cellctl_runtime::cell::BodyRole;
use cellctl_runtime::config::{LoopConfig, Shipped};
use cellctl_runtime::path::NominalPath;
use cellsim::Plant;

fn cell() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.toml")
}

#[test]
fn the_task_scene_is_the_built_plant_without_its_parts() {
    let base = LoopConfig::load(None, Shipped::Tuned).unwrap();
    let cases: Vec<(Scenario, Option<PathBuf>)> = [
        Scenario::Hammer,
        Scenario::Free,
        Scenario::Offset,
        Scenario::StiffWall,
        Scenario::Contact,
    ]
    .into_iter()
    .map(|s| (s, None))
    .chain([
        (Scenario::Hammer, Some(cell())),
        (Scenario::Free, Some(cell())),
    ])
    .collect();
    for (scenario, cell) in cases {
        let what = format!("{} {:?}", scenario.name(), cell.as_ref().map(|_| "cell"));
        let task = scenarios::task(scenario, cell.as_deref(), &base, None).unwrap();
        // The same scenario built for the simulator, and its plant built.
        let k = scenario.default_stiffness_n_per_m();
        let built = match &cell {
            Some(c) => scenarios::build_from_cell_with(
                scenario,
                c,
                k,
                0.0,
                [0.0; 3],
                1,
                &base,
                &Variant::default(),
            ),
            None => {
                scenarios::build_with(scenario, k, 0.0, [0.0; 3], 1, &base, &Variant::default())
            }
        }
        .unwrap();
        assert_eq!(task.config(), &built.config, "{what}");
        for t in [0.0, 1.0, 2.5, task.path().duration_s()] {
            assert_eq!(
                task.path().sample(t).pose,
                built.path.sample(t).pose,
                "{what} at {t} s"
            );
        }
        let plant = Plant::new(built.plant.clone()).unwrap();
        let all = scene_of(&plant);
        let planned = task.scene();
        assert_eq!(planned.scene.robot_base, all.robot_base, "{what}");
        let kept: Vec<usize> = (0..all.bodies.len())
            .filter(|&i| all.bodies[i].role != BodyRole::Part)
            .collect();
        assert!(kept.len() < all.bodies.len(), "{what}: the plant has parts");
        assert_eq!(planned.scene.bodies.len(), kept.len(), "{what}");
        for (j, &i) in kept.iter().enumerate() {
            let (p, b) = (&planned.scene.bodies[j], &all.bodies[i]);
            assert_eq!((&p.name, p.role), (&b.name, b.role), "{what}");
            assert_eq!(p.solids.len(), b.solids.len(), "{what} {}", b.name);
            for ((s, at), (bs, bat)) in p.solids.iter().zip(&b.solids) {
                assert_eq!(format!("{s:?}"), format!("{bs:?}"), "{what} {}", b.name);
                let d = (at.translation.vector - bat.translation.vector).norm();
                assert!(
                    d < 1e-12 && at.rotation.angle_to(&bat.rotation) < 1e-12,
                    "{what} {}",
                    b.name
                );
            }
            let pose = plant.body_pose(i).unwrap();
            let d = (planned.poses[j].translation.vector - pose.translation.vector).norm();
            assert!(d < 1e-12, "{what} {}: {d} m", b.name);
            assert!(planned.poses[j].rotation.angle_to(&pose.rotation) < 1e-12);
        }
        let (tool, _) = planned.tool.expect("the gripper follows the TCP");
        assert_eq!(planned.scene.bodies[tool].role, BodyRole::Tool, "{what}");
    }
}

#[test]
fn a_scenario_without_a_real_cell_path_is_refused() {
    let base = LoopConfig::load(None, Shipped::Tuned).unwrap();
    let e = scenarios::task(Scenario::SpringContact, None, &base, None).unwrap_err();
    assert!(e.to_string().contains("spring-contact"), "{e}");
    let e = scenarios::task(Scenario::StiffWall, Some(&cell()), &base, None).unwrap_err();
    assert!(e.to_string().contains("stiff-wall"), "{e}");
}
