//! A cell file's values are checked where the user wrote them: a copy of the example cell with one
//! value changed is refused naming the file, the field, the value and what is allowed, once —
//! not as a collision, a non-finite pose or an error in the generated job.

use std::path::{Path, PathBuf};

fn example_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell")
}

/// The example cell with `from` replaced by `to`, written beside the example's assembly (so the
/// relative paths resolve), as a file named for the case.
fn cell_with(case: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(example_dir().join("cell.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    // One directory per case: the tests run in parallel, and a copy of the glTF being written
    // while another case reads it is a torn file.
    let dir = std::env::temp_dir().join(format!("cadpath-checks-{}-{case}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(example_dir().join("cell.gltf"), dir.join("cell.gltf")).unwrap();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/motoman_hp6.urdf");
    let text = text.replace(
        "urdf = \"../robots/motoman_hp6.urdf\"",
        &format!("urdf = {:?}", urdf.display().to_string()),
    );
    let path = dir.join(format!("{case}.toml"));
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

fn refused(case: &str, from: &str, to: &str, says: &[&str]) {
    let path = cell_with(case, from, to);
    let e = cadpath::plan::plan_file_with_robot(&path, None)
        .err()
        .unwrap_or_else(|| panic!("{case}: `{to}` was accepted"));
    let text = e.to_string();
    assert!(text.contains(&path.display().to_string()), "{case}: {text}");
    for s in says {
        assert!(text.contains(s), "{case}: `{s}` not in: {text}");
        assert_eq!(text.matches(s).count(), 1, "{case}: said twice: {text}");
    }
    assert!(
        !text.contains(".JBI"),
        "{case}: reported in the job: {text}"
    );
}

#[test]
fn bad_values_are_refused_where_they_were_written() {
    refused(
        "linear",
        "linear_mm_s = 100.0",
        "linear_mm_s = 0",
        &["motion.linear_mm_s = 0", "0.1-1500 mm/s"],
    );
    refused(
        "approach",
        "approach_mm = 150.0",
        "approach_mm = -150",
        &["motion.approach_mm = -150", "0.1-1000 mm"],
    );
    refused(
        "tcp",
        "tcp_z_m = 0.10",
        "tcp_z_m = -0.5",
        &["robot.tcp_z_m = -0.5", "0.001-1 m"],
    );
    refused(
        "tcp-nan",
        "tcp_z_m = 0.10",
        "tcp_z_m = nan",
        &["robot.tcp_z_m = NaN", "0.001-1 m"],
    );
    refused(
        "vacuum",
        "vacuum_output = 1",
        "vacuum_output = 70000",
        &[
            "70000: expected an output number OT#(1)-OT#(4096)",
            "line 24",
        ],
    );
    refused(
        "joint",
        "joint_pct = 25.0",
        "joint_pct = 250",
        &["motion.joint_pct = 250", "0.01-100 %"],
    );
    refused(
        "dwell",
        "dwell_s = 0.3",
        "dwell_s = 0",
        &["motion.dwell_s = 0", "0.01-655.35 s"],
    );
}

#[test]
fn the_example_cell_passes_its_checks() {
    let path = cell_with("as-shipped", "job = \"PICKPLC\"", "job = \"PICKPLC\"");
    cadpath::plan::plan_file_with_robot(&path, None).unwrap();
}
