//! STEP assemblies (the `step` feature) against files this project did not write: the CAx-IF AS1
//! assembly as six CAD systems exported it, an Onshape export, cells written by OpenCASCADE's STEP
//! writer through OCP (PyPI `cadquery-ocp-novtk`) with every instance's world placement computed
//! by the writing script from its construction numbers, bad files, and the example cell as STEP
//! planned against the glTF one. Sources and licences: `tests/data/step/README.md`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cadpath::assembly::{AssemblyNode, UpAxis};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/step")
        .join(name)
}

fn load(path: &Path) -> Vec<AssemblyNode> {
    cadpath::step::load(path, UpAxis::Z).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `L-BRACKET`, `l_bracket`, `LBRACKET` and Pro/E's `BOLT_AS1` as one product name.
fn product_key(product: &str) -> String {
    let k: String = product
        .to_ascii_lowercase()
        .chars()
        .filter(char::is_ascii_alphabetic)
        .collect();
    k.strip_suffix("as").map_or(k.clone(), str::to_string)
}

/// Each solid's box edge lengths, sorted (mm).
fn sorted_size_mm(n: &AssemblyNode) -> [f64; 3] {
    let (lo, hi) = n.aabb.expect("a solid");
    let mut s = [0, 1, 2].map(|i| (hi[i] - lo[i]) * 1000.0);
    s.sort_by(f64::total_cmp);
    s
}

#[test]
fn the_as1_assembly_reads_the_same_from_six_cad_systems() {
    // Product → (instances, sorted box size in mm); the bolt is 40 mm long in three exports and
    // 37 mm in the Unigraphics one (the CAx-IF files differ there).
    let expected: BTreeMap<&str, (usize, [f64; 3])> = [
        ("plate", (1, [20.0, 150.0, 180.0])),
        ("lbracket", (2, [50.0, 60.0, 100.0])),
        ("bolt", (6, [15.0, 15.0, 40.0])),
        ("nut", (8, [3.0, 15.0, 20.0])),
        ("rod", (1, [10.0, 10.0, 200.0])),
    ]
    .into_iter()
    .collect();
    // (file, length scale, bolt length (mm), how deep its solids sit).
    for (file, scale, bolt_mm, depth) in [
        ("trj2_as1-ac-214.stp", 1.0, 40.0, 3),
        ("trj2_as1-in-203.stp", 1.0, 40.0, 3),
        ("trj2_as1-md-214.stp", 1.0, 40.0, 3),
        ("trj2_as1-ug-214.stp", 1.0, 37.0, 3),
        ("trj2_as1-id-203.stp", 1.0, 40.0, 3),
        // Pro/ENGINEER's representations declare inches for the millimetre numbers: read as
        // declared, every length is 25.4 times the others'; it places every solid directly in
        // the top assembly.
        ("trj2_as1-pe-203.stp", 25.4, 40.0, 1),
    ] {
        let nodes = load(&data(file));
        let solids: Vec<&AssemblyNode> = nodes.iter().filter(|n| n.aabb.is_some()).collect();
        assert_eq!(solids.len(), 18, "{file}: 18 solids");
        assert!(solids.iter().all(|n| !n.group), "{file}");
        let mut seen: BTreeMap<String, Vec<[f64; 3]>> = BTreeMap::new();
        for n in &solids {
            let s = n.step.as_ref().expect("a STEP node");
            seen.entry(product_key(&s.product))
                .or_default()
                .push(sorted_size_mm(n));
        }
        let keys: Vec<&str> = seen.keys().map(String::as_str).collect();
        assert_eq!(keys, expected.keys().copied().collect::<Vec<_>>(), "{file}");
        for (p, sizes) in &seen {
            let (count, mut size) = expected[p.as_str()];
            if p == "bolt" {
                size[2] = bolt_mm;
            }
            assert_eq!(sizes.len(), count, "{file}: {p}");
            for s in sizes {
                for i in 0..3 {
                    assert!(
                        (s[i] - size[i] * scale).abs() < 0.01 * scale,
                        "{file}: {p} {s:?} vs {size:?} × {scale}"
                    );
                }
            }
        }
        // Sub-assemblies compose and are not parts: the nuts of the nut-bolt sub-assemblies sit
        // three levels down (AS1 / L-bracket assembly / nut-bolt assembly / nut), and a repeated
        // instance name is replaced by the instance's path.
        assert!(nodes.iter().any(|n| n.group), "{file}: sub-assemblies");
        let deepest = solids.iter().map(|n| n.path.matches('/').count()).max();
        assert_eq!(deepest, Some(depth), "{file}: nesting");
        let mut names: Vec<&str> = solids.iter().map(|n| n.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 18, "{file}: every part its own name");
        for n in &solids {
            let s = n.step.as_ref().unwrap();
            assert_eq!(n.name == n.path, s.named_by_path, "{file}: {}", n.path);
            assert!(s.triangles > 0, "{file}: {} tessellated", n.path);
        }
    }
}

#[test]
fn an_onshape_export_in_metres() {
    let nodes = load(&data("red_cube_blue_cylinder.step"));
    let by_product = |p: &str| {
        nodes
            .iter()
            .find(|n| n.step.as_ref().is_some_and(|s| s.product == p))
            .unwrap_or_else(|| panic!("{p} in {nodes:#?}"))
    };
    // The cube's corners in the file: x −0.01…0, y 0…0.01, z 0…0.01 (m).
    let (lo, hi) = by_product("red_cube").aabb.unwrap();
    for (v, want) in lo.iter().chain(&hi).zip([-0.01, 0.0, 0.0, 0.0, 0.01, 0.01]) {
        assert!((v - want).abs() < 1e-6, "{lo:?} {hi:?}");
    }
    // The cylinder's CYLINDRICAL_SURFACE has radius 0.005 (m).
    let s = sorted_size_mm(by_product("blue_cylinder"));
    assert!(
        (s[0] - 10.0).abs() < 1e-3 && (s[1] - 10.0).abs() < 1e-3,
        "{s:?}"
    );
}

/// The Python with OCP: `CELLCTL_STEP_PYTHON`, else `python3`.
fn python() -> String {
    std::env::var("CELLCTL_STEP_PYTHON").unwrap_or_else(|_| "python3".into())
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cadpath-step-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn cells_from_an_independent_writer_read_as_they_were_built() {
    let out = tmp("writer");
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/step/write_cells.py");
    let run = std::process::Command::new(python())
        .arg(&script)
        .arg(&out)
        .output()
        .expect("run the STEP writer");
    assert!(
        run.status.success(),
        "the writer (OCP from PyPI `cadquery-ocp-novtk`; set CELLCTL_STEP_PYTHON to a Python \
         that has it) failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let expected: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("expected.json")).unwrap()).unwrap();
    let files = expected.as_object().unwrap();
    assert_eq!(files.len(), 5);
    for (file, want) in files {
        let nodes = load(&out.join(file));
        let by_path: BTreeMap<&str, &AssemblyNode> =
            nodes.iter().map(|n| (n.path.as_str(), n)).collect();
        let leaves = want["leaves"].as_array().unwrap();
        assert_eq!(
            nodes.iter().filter(|n| !n.group).count(),
            leaves.len(),
            "{file}"
        );
        for l in leaves {
            let path = l["path"].as_str().unwrap();
            let n = by_path
                .get(path)
                .unwrap_or_else(|| panic!("{file}: {path} in {:?}", by_path.keys()));
            let s = n.step.as_ref().unwrap();
            assert_eq!(s.product, l["product"].as_str().unwrap(), "{file}: {path}");
            let f = |v: &serde_json::Value| v.as_f64().unwrap();
            // Placement: the inch file's numbers went through inches and back (±1 nm).
            let t = n.pose.translation.vector;
            for i in 0..3 {
                let w = f(&l["translation"][i]) / 1000.0;
                assert!(
                    (t[i] - w).abs() < 1e-9,
                    "{file}: {path} t[{i}] {} vs {w}",
                    t[i]
                );
            }
            let r = n.pose.rotation.to_rotation_matrix();
            for i in 0..3 {
                for j in 0..3 {
                    let w = f(&l["rotation"][i][j]);
                    assert!((r[(i, j)] - w).abs() < 1e-9, "{file}: {path} R[{i}][{j}]");
                }
            }
            match (&n.aabb, l["bounds"].as_array()) {
                (Some((lo, hi)), Some(b)) => {
                    for i in 0..3 {
                        let (wl, wh) = (f(&b[0][i]) / 1000.0, f(&b[1][i]) / 1000.0);
                        assert!(
                            (lo[i] - wl).abs() < 1e-6 && (hi[i] - wh).abs() < 1e-6,
                            "{file}: {path} bounds[{i}] {}..{} vs {wl}..{wh}",
                            lo[i],
                            hi[i]
                        );
                    }
                }
                (None, None) => {}
                (a, b) => panic!("{file}: {path}: read {a:?}, built {b:?}"),
            }
        }
        // Naming: unique instance names name the part; repeated ones give way to the path.
        let cup = by_path
            .values()
            .find(|n| n.path.ends_with("cup1") || n.path.ends_with("cup_1"))
            .unwrap();
        if file == "repeated_names.step" {
            assert_eq!(cup.name, cup.path, "{file}");
        } else {
            assert_eq!(cup.name, "cup1", "{file}");
        }
    }
    // The \X2\ escapes decode to the same names as the UTF-8 file.
    let utf8 = load(&out.join("unicode_names.step"));
    let escaped = load(&out.join("unicode_x2.step"));
    let products = |n: &[AssemblyNode]| -> Vec<String> {
        n.iter()
            .map(|n| n.step.as_ref().unwrap().product.clone())
            .collect()
    };
    assert_eq!(products(&utf8), products(&escaped));
    assert!(products(&escaped).iter().any(|p| p == "Tisch ü 台"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn roles_match_instance_names_product_names_or_paths() {
    let out = tmp("roles");
    let file = out.join("cell.step");
    std::fs::copy(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.step"),
        &file,
    )
    .unwrap();
    let parts = cadpath::spec::parts_from_assembly(&load(&file));
    let cups: Vec<_> = parts.iter().filter(|p| p.answers("cup")).collect();
    assert_eq!(cups.len(), 4, "the product `cup` names its four instances");
    assert!(parts.iter().filter(|p| p.answers("cup*")).count() == 4);
    let in_tray: Vec<&str> = parts
        .iter()
        .filter(|p| p.answers("cell/tray/*"))
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(
        in_tray,
        ["fixture_tray", "target1", "target2", "target3", "target4"]
    );
    let origin = cups[0].origin.as_deref().unwrap();
    assert!(
        origin.contains("STEP instance `cell/cup1` of product `cup`")
            && origin.contains("named by its instance name"),
        "{origin}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_step_files_are_refused_naming_the_file_and_what_is_wrong() {
    let out = tmp("bad");
    let whole = std::fs::read(data("trj2_as1-ug-214.stp")).unwrap();
    let truncated = out.join("truncated.stp");
    std::fs::write(&truncated, &whole[..30_000]).unwrap();
    let empty = out.join("empty.step");
    std::fs::write(&empty, b"").unwrap();
    let not_step = out.join("cell.step");
    std::fs::copy(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell/cell.gltf"),
        &not_step,
    )
    .unwrap();
    let missing = out.join("missing.stp");
    let external = data("trj4_xr1-tc-214.stp");
    for (path, says) in [
        (&truncated, "Line "),
        (&truncated, "not a readable STEP"),
        (&empty, "the file is empty"),
        (&not_step, "not a readable STEP"),
        (&missing, "cannot be opened"),
        (&external, "external file(s) `xr1-tc-"),
        (
            &external,
            "`XR1/l-bracket-assembly_1/l-bracket_1` (product `l-bracket`)",
        ),
    ] {
        let e = cadpath::step::load(path, UpAxis::Z)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(&path.display().to_string()), "{e}");
        assert!(e.contains(says), "{}: {e}", path.display());
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_example_cell_as_step_plans_to_the_gltf_cells_job() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell");
    let gltf = cadpath::plan::plan_file(&dir.join("cell.gltf")).unwrap();
    let step = cadpath::plan::plan_file(&dir.join("cell.step")).unwrap();
    assert_eq!(gltf.job.instructions, step.job.instructions);
    assert_eq!(gltf.job.positions.len(), step.job.positions.len());
    for (a, b) in gltf.job.positions.iter().zip(&step.job.positions) {
        assert_eq!((a.pulse, a.rconf, a.tool), (b.pulse, b.rconf, b.tool));
        for i in 0..6 {
            assert!((a.values[i] - b.values[i]).abs() <= 0.01, "{a:?} vs {b:?}");
        }
    }
    let names = |p: &cadpath::plan::Plan| -> Vec<(String, String)> {
        p.parts
            .iter()
            .map(|x| (x.name.clone(), x.target.clone()))
            .collect()
    };
    assert_eq!(names(&gltf), names(&step));
    // The plan says which name each STEP part goes by.
    let origin = step.parts[0].origin.as_deref().unwrap();
    assert!(origin.contains("named by its instance name"), "{origin}");
    assert!(gltf.parts[0]
        .origin
        .as_deref()
        .unwrap()
        .starts_with("glTF node"));
}
