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
    // pick at the top centre of cup1: z = 0.2 + 0.09 m above the mounting face, tool pointing
    // down; the plan reports it in the controller's robot frame, the HP6's `base` link 0.450 m
    // higher (glTF stores f32: positions agree to about 1e-5 mm)
    assert!(plan.frame.contains("`base`"), "{}", plan.frame);
    assert!((p.pick_mount[2] - 290.0).abs() < 1e-3, "{:?}", p.pick_mount);
    assert!(
        (p.pick[0] - 550.0).abs() < 1e-3 && (p.pick[1] - 250.0).abs() < 1e-3,
        "{:?}",
        p.pick
    );
    assert!(
        (p.pick[2] - (290.0 - 450.0)).abs() < 1e-3 && (p.pick[3].abs() - 180.0).abs() < 1e-6,
        "{:?}",
        p.pick
    );
    // place: target origin (a child of the tray group: composed transform) + cup height
    assert!(
        (p.place[0] - 530.0).abs() < 1e-3 && (p.place[1] + 230.0).abs() < 1e-3,
        "{:?}",
        p.place
    );
    assert!((p.place[2] - (310.0 - 450.0)).abs() < 1e-3, "{:?}", p.place);
    // the sampled trajectory starts and ends at home and passes through every planned pose
    let k = cadpath::hp6().unwrap();
    let samples = plan.trajectory.sample(&k, 250.0).unwrap();
    let first = plan
        .in_robot_frame(&samples.first().unwrap().tcp)
        .translation
        .vector
        * 1000.0;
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
    // … naming the point and the frame it is in, and why.
    assert!(
        e.contains("TCP [") && e.contains("controller's robot frame") && e.contains("flange ["),
        "{e}"
    );
    assert!(e.contains("out of reach"), "{e}");
    // A solid that matches no role is an obstacle by default, listed as unmatched…
    let stray = base.replace("name = \"fixture1\"", "name = \"lamp\"");
    let p = plan_file(&write_cell("stray.toml", &stray)).unwrap();
    assert_eq!(
        p.unmatched
            .iter()
            .map(|u| (u.name.as_str(), u.treated_as))
            .collect::<Vec<_>>(),
        [("lamp", "obstacle")]
    );
    // …and an error naming it with `roles.unmatched = "error"`.
    let strict = stray.replace("[roles]\n", "[roles]\nunmatched = \"error\"\n");
    let e = plan_file(&write_cell("strict.toml", &strict))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`lamp` matches no role"), "{e}");
    assert!(!e.contains("URDF"), "{e}");
    let nan = base.replace("xyz_m = [0.55, 0.25, 0.2]", "xyz_m = [nan, 0.25, 0.2]");
    let e = plan_file(&write_cell("nan.toml", &nan))
        .unwrap_err()
        .to_string();
    // … refused where it was written: the file, the part, the field, the value.
    assert!(
        e.contains("nan.toml") && e.contains("`cup1`.xyz_m = [NaN") && e.contains("finite"),
        "{e}"
    );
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
    assert!(
        e.contains("`cup1`") && e.contains("the same name") && e.contains("dup.gltf"),
        "{e}"
    );
}

#[test]
fn stl_and_obj_parts_with_poses_pairs_and_a_moved_base() {
    // A cup as a binary STL (a triangle fan is enough for its bounding box) and as an OBJ, placed by
    // pose; the robot base 100 mm above the cell origin; explicit pairing.
    let dir = std::env::temp_dir().join(format!("cadpath-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut stl = vec![0u8; 80];
    let tris: Vec<[[f32; 3]; 3]> = (0..8)
        .map(|k| {
            let a = k as f32 / 8.0 * std::f32::consts::TAU;
            let b = (k + 1) as f32 / 8.0 * std::f32::consts::TAU;
            [
                [35.0 * a.cos(), 35.0 * a.sin(), 0.0],
                [35.0 * b.cos(), 35.0 * b.sin(), 0.0],
                [0.0, 0.0, 90.0],
            ]
        })
        .collect();
    stl.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in &tris {
        stl.extend_from_slice(&[0u8; 12]);
        for v in t {
            for x in v {
                stl.extend_from_slice(&x.to_le_bytes());
            }
        }
        stl.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(dir.join("cup.stl"), &stl).unwrap();
    let obj: String = tris
        .iter()
        .flatten()
        .map(|v| format!("v {} {} {}\n", v[0], v[1], v[2]))
        .collect();
    std::fs::write(dir.join("cup.obj"), obj).unwrap();
    let cell = r#"
unit = "mm"
[robot]
base_xyz_m = [0.0, 0.0, 0.1]
[pairs]
cup_a = "target_2"
cup_b = "target_1"
[[part]]
name = "cup_a"
mesh = "cup.stl"
xyz_m = [0.55, 0.25, 0.3]
[[part]]
name = "cup_b"
mesh = "cup.obj"
xyz_m = [0.65, 0.25, 0.3]
quat_xyzw = [0.0, 0.0, 0.0, 1.0]
[[part]]
name = "target_1"
xyz_m = [0.55, -0.25, 0.3]
[[part]]
name = "target_2"
xyz_m = [0.65, -0.25, 0.3]
"#;
    std::fs::write(dir.join("cell.toml"), cell).unwrap();
    let plan = plan_file(&dir.join("cell.toml")).unwrap();
    let a = &plan.parts[0];
    assert_eq!((a.name.as_str(), a.target.as_str()), ("cup_a", "target_2"));
    // top of the cup: 0.3 + 0.09 m in the cell, 0.1 m lower on the mounting face (the moved
    // base), and the HP6's L-axis height (0.450 m) lower again in the controller's robot frame
    assert!((a.pick_mount[2] - 290.0).abs() < 1e-3, "{:?}", a.pick_mount);
    assert!((a.pick[2] - (290.0 - 450.0)).abs() < 1e-3, "{:?}", a.pick);
    assert!(
        (a.place[0] - 650.0).abs() < 1e-6 && (a.place[2] - (290.0 - 450.0)).abs() < 1e-3,
        "{:?}",
        a.place
    );
    let bad = cell.replace("cup_b = \"target_1\"", "cup_b = \"target_9\"");
    std::fs::write(dir.join("bad.toml"), bad).unwrap();
    let e = plan_file(&dir.join("bad.toml")).unwrap_err().to_string();
    assert!(e.contains("target_9"), "{e}");
}

/// An unreachable pose says why, with the numbers a person can act on; the numbers here are
/// computed from the HP6's geometry in the test (the wrist centre 95 mm above a tool-down
/// flange, the shoulder 150 mm out and 450 mm up, upper arm 570 mm, forearm √(155² + 640²) mm).
#[test]
fn unreachable_poses_say_why() {
    let k = cadpath::hp6().unwrap();
    let down = nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let at = |x: f64, y: f64, z: f64| {
        cadpath::robot::Pose::from_parts(nalgebra::Translation3::new(x, y, z), down)
    };
    let why = |x, y, z| k.ik(&at(x, y, z), &[0.0; 6]).unwrap_err().to_string();

    // Out of reach: the wrist centre's distance from the shoulder against the arm's span.
    let e = why(-1.2, -1.2, -0.4);
    let (cx, cy, cz): (f64, f64, f64) = (-1.2, -1.2, -0.4 + 0.095);
    let rho = (cx * cx + cy * cy).sqrt();
    let s = ((rho - 0.150).powi(2) + (cz - 0.450).powi(2)).sqrt();
    let span = 0.570 + (0.155f64.powi(2) + 0.640f64.powi(2)).sqrt();
    assert!(e.contains("out of reach"), "{e}");
    assert!(
        e.contains(&format!("{:.0} mm from the shoulder", s * 1e3)),
        "{e}"
    );
    assert!(
        e.contains(&format!("{:.0} mm beyond", (s - span) * 1e3)),
        "{e}"
    );

    // Joint 1 past its ±170°: the base turns to the wrist centre's azimuth.
    let e = why(-1.2, -0.2, -0.2);
    let j1 = (-0.2f64).atan2(-1.2).to_degrees();
    assert!(
        e.contains(&format!("joint 1 would be at {j1:.1} deg")),
        "{e}"
    );
    assert!(e.contains("past its limits -170.0..170.0 deg"), "{e}");

    // Near the straight wrist: θ5 against the 2° margin, and what helps. A pose tilted 5° is
    // reachable where the vertical one is not.
    let e = why(-0.8, -0.4, -0.3);
    assert!(
        e.contains("deg from straight") && e.contains("the margin is 2.0 deg"),
        "{e}"
    );
    assert!(e.contains("off vertical"), "{e}");
}

/// `motion.press_mm` and `motion.release_input` (examples/cell/supervised.toml): each release
/// waits for the input, and its pose is the CAD contact pressed along the tool axis (down here);
/// the rest of the job is the example's.
#[test]
fn a_supervised_cell_presses_its_places_and_waits_for_the_interlock_before_each_release() {
    use cadpath::jbi::Inst;
    let plain = plan_file(&example()).unwrap();
    let sup = plan_file(&example().with_file_name("supervised.toml")).unwrap();
    assert_eq!(sup.job.positions.len(), plain.job.positions.len());
    let mut releases = 0;
    for (i, inst) in sup.job.instructions.iter().enumerate() {
        if let Inst::Dout {
            output: 1,
            on: false,
        } = inst
        {
            releases += 1;
            assert_eq!(
                sup.job.instructions[i - 1],
                Inst::Other("WAIT IN#(9)=ON".into()),
                "before release {releases}"
            );
            let Inst::MovL { pos, .. } = sup.job.instructions[i - 2] else {
                panic!("{:?}", sup.job.instructions[i - 2])
            };
            let (a, b) = (
                &plain.job.positions[pos].values,
                &sup.job.positions[pos].values,
            );
            assert!((b[2] - (a[2] - 2.5)).abs() < 1e-9, "{a:?} {b:?}");
            assert_eq!(
                (a[0], a[1], a[3], a[4], a[5]),
                (b[0], b[1], b[3], b[4], b[5])
            );
        }
    }
    assert_eq!(releases, 4);
    // Every other position (picks, approaches, retreats) is the example's.
    let pressed: Vec<usize> = sup
        .job
        .instructions
        .windows(3)
        .filter_map(|w| match (&w[0], &w[2]) {
            (Inst::MovL { pos, .. }, Inst::Dout { on: false, .. }) => Some(*pos),
            _ => None,
        })
        .collect();
    for (i, (a, b)) in plain
        .job
        .positions
        .iter()
        .zip(&sup.job.positions)
        .enumerate()
    {
        if !pressed.contains(&i) {
            assert_eq!(a.values, b.values, "C{i:05}");
        }
    }
    // The job parses back with its WAITs.
    let text = sup.job.write(Target::Dx100).unwrap();
    assert_eq!(text.matches("WAIT IN#(9)=ON").count(), 4);
    assert_eq!(Job::parse(&text, "PICKSUP.JBI").unwrap(), sup.job);
}

#[test]
fn a_release_input_without_a_press_is_refused_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("cadpath-interlock-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(example()).unwrap();
    let text = text
        .replace(
            "assembly = \"cell.gltf\"",
            &format!("assembly = {:?}", example().with_file_name("cell.gltf")),
        )
        .replace(
            "urdf = \"../robots/motoman_hp6.urdf\"",
            &format!(
                "urdf = {:?}",
                example().with_file_name("../robots/motoman_hp6.urdf")
            ),
        )
        .replace("vacuum_output = 1", "vacuum_output = 1\nrelease_input = 9");
    let cell = dir.join("cell.toml");
    // The same cell with a press plans: the refusal is the missing press, nothing else.
    std::fs::write(
        &cell,
        text.replace("release_input = 9", "release_input = 9\npress_mm = 1.0"),
    )
    .unwrap();
    plan_file(&cell).unwrap();
    std::fs::write(&cell, text).unwrap();
    let e = plan_file(&cell).unwrap_err().to_string();
    assert!(
        e.contains("motion.release_input") && e.contains("press_mm"),
        "{e}"
    );
}
