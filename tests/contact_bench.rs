//! `cellctl bench contact --quick --json`: the keys a user scripts against, and the same digests
//! twice.

use std::process::Command;

fn quick() -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args([
            "bench",
            "contact",
            "--quick",
            "--json",
            "--controller",
            "fuzzy-pi",
        ])
        .output()
        .expect("cellctl runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn quick_contact_bench_has_its_keys_and_is_deterministic() {
    let a = quick();
    let cells = a["cells"].as_array().expect("cells");
    assert_eq!(cells.len(), 4);
    for c in cells {
        for key in [
            "stiffness_n_per_m",
            "link",
            "cad_error_mm",
            "controller",
            "first_touch_s",
            "peak_force_n",
            "bound_n",
            "peak_ratio",
            "settled",
            "settling_s",
            "time_to_settled_s",
            "rms_error_n",
            "faults",
            "lost_contact",
            "digest",
        ] {
            assert!(c.get(key).is_some(), "missing {key} in {c}");
        }
        // The matrix's point: no cell faults, each touches and settles.
        assert_eq!(c["faults"].as_array().map(Vec::len), Some(0), "{c}");
        assert_eq!(c["settled"], true, "{c}");
    }
    assert!(a["summary"]["cells"].as_u64() == Some(4));
    let b = quick();
    let digests = |v: &serde_json::Value| -> Vec<String> {
        v["cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["digest"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(digests(&a), digests(&b));
}
