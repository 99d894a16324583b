//! Planning the shipped example cell, and bad cells.

use std::path::Path;

use cadpath::jbi::{Job, Target};
use cadpath::plan::plan_file;

fn example() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.toml")
}

#[test]
fn the_example_cell_plans_into_a_job_that_parses_back() {
    let plan = plan_file(&example()).unwrap();
    assert_eq!(plan.parts.len(), 4);
    // 6 moves per part plus home twice
    assert_eq!(plan.moves.len(), 4 * 6 + 2);
    let p = &plan.parts[0];
    assert_eq!((p.name.as_str(), p.target.as_str()), ("cup1", "target1"));
    // pick at the top centre of cup1: z = 0.2 + 0.09 m, tool pointing down
    // (glTF stores f32: positions agree to about 1e-5 mm)
    assert!(
        (p.pick[0] - 550.0).abs() < 1e-3 && (p.pick[1] - 250.0).abs() < 1e-3,
        "{:?}",
        p.pick
    );
    assert!(
        (p.pick[2] - 290.0).abs() < 1e-3 && (p.pick[3].abs() - 180.0).abs() < 1e-6,
        "{:?}",
        p.pick
    );
    // place: target origin (a child of the tray group: composed transform) + cup height
    assert!(
        (p.place[0] - 530.0).abs() < 1e-3 && (p.place[1] + 230.0).abs() < 1e-3,
        "{:?}",
        p.place
    );
    assert!((p.place[2] - 310.0).abs() < 1e-3, "{:?}", p.place);
    // the sampled trajectory starts and ends at home and passes through every planned pose
    let k = cadpath::hp6().unwrap();
    let samples = plan.trajectory.sample(&k, 250.0).unwrap();
    let first = samples.first().unwrap().tcp.translation.vector * 1000.0;
    assert!(
        (first.x - plan.moves[0].tcp[0]).abs() < 1e-6
            && (first.z - plan.moves[0].tcp[2]).abs() < 1e-6
    );
    assert!((samples.last().unwrap().t_s - plan.cycle_time_s).abs() < 1e-9);
    let text = plan.job.write(Target::Dx100).unwrap();
    let back = Job::parse(&text, "PICKPLC.JBI").unwrap();
    assert_eq!(back, plan.job);
    assert!(
        plan.cycle_time_s > 1.0 && plan.cycle_time_s < 120.0,
        "{}",
        plan.cycle_time_s
    );
}

fn write_cell(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cadpath-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn unreachable_parts_and_unknown_roles_are_named() {
    let inline = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/inline_cell.toml");
    let base = std::fs::read_to_string(inline).unwrap();
    plan_file(&write_cell("ok.toml", &base)).expect("the inline fixture plans");
    let far = base.replace("xyz_m = [0.65, 0.35, 0.2]", "xyz_m = [2.65, 0.35, 0.2]");
    let e = plan_file(&write_cell("far.toml", &far))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cup4") && e.contains("unreachable"), "{e}");
    let stray = base.replace("name = \"fixture1\"", "name = \"lamp\"");
    let e = plan_file(&write_cell("stray.toml", &stray))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`lamp` matches no role"), "{e}");
    let nan = base.replace("xyz_m = [0.55, 0.25, 0.2]", "xyz_m = [nan, 0.25, 0.2]");
    let e = plan_file(&write_cell("nan.toml", &nan))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cup1") && e.contains("not finite"), "{e}");
    let e = plan_file(Path::new("/nonexistent/cell.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/cell.toml"), "{e}");
    // a short approach makes the transfer drag the held cup through the cups already placed
    let low = base.replace("approach_mm = 150.0", "approach_mm = 40.0");
    let e = plan_file(&write_cell("low.toml", &low))
        .unwrap_err()
        .to_string();
    assert!(e.contains("collides") && e.contains("held cup"), "{e}");
    let typo = base.replace("approach_mm", "aproach_mm");
    let e = plan_file(&write_cell("typo.toml", &typo))
        .unwrap_err()
        .to_string();
    assert!(e.contains("aproach_mm"), "{e}");
}

#[test]
fn a_bare_gltf_plans_with_default_roles_and_the_shipped_robot() {
    let gltf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.gltf");
    let plan = plan_file(&gltf).unwrap();
    assert_eq!(plan.parts.len(), 4);
}

#[test]
fn assembly_problems_name_the_file() {
    let cell = "assembly = \"missing.gltf\"\n";
    let e = plan_file(&write_cell("missing.toml", cell))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.gltf"), "{e}");
    let junk = write_cell("junk.gltf", "{ not gltf");
    let e = plan_file(&junk).unwrap_err().to_string();
    assert!(
        e.contains("junk.gltf") && e.contains("not a valid glTF"),
        "{e}"
    );
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.gltf"),
    )
    .unwrap();
    let dup = text.replace("\"fixture1\"", "\"cup1\"");
    let e = plan_file(&write_cell("dup.gltf", &dup))
        .unwrap_err()
        .to_string();
    assert!(e.contains("two nodes are named `cup1`"), "{e}");
}
