//! Without the `step` feature a STEP cell is refused with how to read it, naming the file.
#![cfg(not(feature = "step"))]

use std::path::PathBuf;

#[test]
fn a_step_cell_without_the_feature_says_how_to_enable_it() {
    let cell = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.step");
    let e = cadpath::plan::plan_file(&cell).unwrap_err().to_string();
    assert!(e.starts_with(&cell.display().to_string()), "{e}");
    for says in [
        "`step` feature",
        "libocct-data-exchange-dev",
        "--features step",
    ] {
        assert!(e.contains(says), "{e}");
    }
}
