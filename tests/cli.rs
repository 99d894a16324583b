//! The command line, end to end: plan, fuzzy surface, experiment JSON, exit codes.

mod common;

use common::cellctl;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("cli", name)
}

#[test]
fn plan_writes_a_job_that_parses_and_a_summary() {
    let job = tmp("PICK.JBI");
    let csv = tmp("traj.csv");
    let out = cellctl(&[
        "plan",
        "examples/cell/cell.toml",
        "-o",
        job.to_str().unwrap(),
        "--json",
        "--trajectory",
        csv.to_str().unwrap(),
        "--rate",
        "50",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["parts"].as_array().unwrap().len(), 4);
    assert_eq!(v["moves"], 26);
    assert_eq!(v["checks"]["collision_free"], true);
    let text = std::fs::read_to_string(&job).unwrap();
    let parsed = cadpath::jbi::Job::parse(&text, "PICK.JBI").unwrap();
    assert_eq!(parsed.positions.len(), 26);
    // G2: the job is named after its file, or the controller refuses it (4190).
    assert_eq!(parsed.name, "PICK");
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    let expect = (v["cycle_time_s"].as_f64().unwrap() * 50.0).ceil() as usize + 1;
    assert_eq!(rows, expect);
}

#[test]
fn bad_input_exits_1_and_names_the_file() {
    let out = cellctl(&["plan", "no/such/cell.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/cell.toml"));
    let out = cellctl(&["experiment", "--scenario", "hammer", "--stiffness=-5"]);
    assert_eq!(out.status.code(), Some(1));
    let out = cellctl(&["fuzzy", "surface", "--grid", "1"]);
    assert_eq!(out.status.code(), Some(2), "usage error");
    // A cell file that is not valid TOML: the parser's message once, with the file.
    let bad = tmp("bad-syntax.toml");
    std::fs::write(&bad, "job = \"X\"\n[motion]\nlinear_mm_s = = 3\n").unwrap();
    let out = cellctl(&["plan", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.matches("TOML parse error").count(), 1, "{err}");
    assert_eq!(err.matches(bad.to_str().unwrap()).count(), 1, "{err}");
}

/// A STEP cell: planned with the `step` feature (the example cell's job, as from its glTF), and
/// without it refused, exit 1, saying how to enable it.
#[test]
fn plan_takes_a_step_cell_or_says_how_to_enable_it() {
    let step = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/cell/cell.step");
    let out = cellctl(&["plan", step, "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    if cfg!(feature = "step") {
        assert_eq!(out.status.code(), Some(0), "{err}");
        let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(s["parts"].as_array().map(Vec::len), Some(4), "{s}");
    } else {
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains(step) && err.contains("--features step"),
            "{err}"
        );
    }
}

#[test]
fn fuzzy_surface_prints_the_grid() {
    let out = cellctl(&[
        "fuzzy",
        "surface",
        "--grid",
        "5",
        "--rules",
        "macvicar-whelan",
        "--defuzz",
        "centroid",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("e,de,du"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 25);
    assert_eq!((rows[0][0], rows[0][1]), (-1.0, -1.0));
    assert_eq!((rows[24][0], rows[24][1]), (1.0, 1.0));
    // odd symmetry of the surface
    for (a, b) in rows.iter().zip(rows.iter().rev()) {
        assert!((a[2] + b[2]).abs() < 1e-12);
    }
}

#[test]
fn experiment_json_has_the_documented_keys_and_a_fault_exit_code() {
    let out = cellctl(&[
        "experiment",
        "--scenario",
        "spring-contact",
        "--controller",
        "pi",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "controller",
        "scenario",
        "stiffness_n_per_m",
        "contact",
        "peak_force_n",
        "overshoot_pct",
        "settling_time_s",
        "steady_state_error_n",
        "rms_error_n",
        "placed",
        "faults",
        "end",
        "exit_code",
        "sim_time_s",
        "wall_time_s",
        "real_time_factor",
        "digest",
        "axes",
        "max_bellows_compression_mm",
        "approach_time_s",
        "first_touch_after_approach_s",
        "events",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // The events in time order, from the tare to the end, each with its time and kind.
    let events = v["events"].as_array().unwrap();
    let kinds: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
    assert!(
        kinds.contains(&"tare") && kinds.contains(&"contact"),
        "{kinds:?}"
    );
    assert_eq!(kinds.last(), Some(&"end"), "{kinds:?}");
    assert_eq!(events.last().unwrap()["reason"], v["end"]);
    let times: Vec<f64> = events.iter().map(|e| e["t_s"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    // a force limit below the setpoint trips: exit 11
    let cfg = tmp("low-limit.toml");
    std::fs::write(&cfg, "[safety]\nmax_force_n = 3.0\n").unwrap();
    let out = cellctl(&[
        "experiment",
        "--scenario",
        "spring-contact",
        "--config",
        cfg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(11));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["faults"][0], "force-limit");
}

#[test]
fn calibrate_tool_writes_a_loop_configuration_with_the_measured_stiffness() {
    let out_path = tmp("tool.toml");
    let out = cellctl(&[
        "calibrate",
        "tool",
        "--bellows-stiffness",
        "3000",
        "--out",
        out_path.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let k = v["stiffness_n_per_m"].as_f64().unwrap();
    assert!((k - 3000.0).abs() < 0.07 * 3000.0, "{v}");
    let cfg = cellctl_runtime::config::LoopConfig::load(
        Some(&out_path),
        cellctl_runtime::config::Shipped::Default,
    )
    .unwrap();
    assert!(
        (cfg.approach.tool_stiffness_n_per_m - k).abs() < 0.1,
        "{cfg:?}"
    );
    let bad = cellctl(&["calibrate", "tool", "--stroke-mm", "0"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--stroke-mm"));
}

/// One name per thing, from output to input: the names `bench contact --json` writes for a cell's
/// link, controller and plant, and `experiment --json` writes for its scenario and controller,
/// are what `experiment` takes, and the re-run is the same run (same digest).
#[test]
fn names_the_outputs_write_are_the_names_the_cli_takes() {
    let out = cellctl(&["bench", "contact", "--quick", "--plant", "fast", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bench: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cells = bench["cells"].as_array().unwrap();
    assert!(!cells.is_empty());
    for cell in cells.iter().take(2) {
        let name = |k: &str| cell[k].as_str().unwrap().to_string();
        let k = cell["stiffness_n_per_m"].as_f64().unwrap().to_string();
        let e = cell["cad_error_mm"].as_f64().unwrap().to_string();
        let args = [
            "experiment",
            "--scenario",
            "contact",
            "--link",
            &name("link"),
            "--controller",
            &name("controller"),
            "--plant",
            &name("plant"),
            "--stiffness",
            &k,
            "--cad-error-mm",
            &e,
            "--json",
        ];
        let out = cellctl(&args);
        assert!(
            out.status.success() || out.status.code().is_some_and(|c| c >= 10),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(r["digest"], cell["digest"], "{args:?}");
        // … and the experiment's own names go back in.
        let again = cellctl(&[
            "experiment",
            "--scenario",
            r["scenario"].as_str().unwrap(),
            "--controller",
            r["controller"].as_str().unwrap(),
            "--link",
            &name("link"),
            "--plant",
            &name("plant"),
            "--stiffness",
            &k,
            "--cad-error-mm",
            &e,
            "--json",
        ]);
        let r2: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
        assert_eq!(r2["digest"], r["digest"]);
    }
}

/// `--base-error-mm X,Y,Z` as the README writes it, anywhere on the line, and a clear refusal of
/// anything else.
#[test]
fn the_base_error_takes_the_documented_form() {
    let out = cellctl(&[
        "experiment",
        "--scenario",
        "contact",
        "--base-error-mm",
        "0,0,-1.2",
        "--plant",
        "fast",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let with: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let out = cellctl(&[
        "experiment",
        "--scenario",
        "contact",
        "--plant",
        "fast",
        "--json",
    ]);
    let without: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_ne!(
        with["digest"], without["digest"],
        "the base error reached the run"
    );
    for bad in ["1,2", "0,0,x", "0 0 1"] {
        let out = cellctl(&[
            "experiment",
            "--scenario",
            "contact",
            "--base-error-mm",
            bad,
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("--base-error-mm") && err.contains("X,Y,Z")
                || err.contains("expected three"),
            "{bad}: {err}"
        );
    }
}
