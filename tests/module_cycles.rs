//! No import cycle between the top-level modules of any crate: a module-import scan over the
//! sources. Module `a` uses `b` when a file of `a` (`src/a.rs` or `src/a/…`) names `crate::b`
//! outside a comment; the test fails naming every cycle it finds.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The names `crate::<name>` in `text`, comments left out.
fn crate_paths(text: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
                .collect();
            if !name.is_empty() {
                names.insert(name);
            }
        }
    }
    names
}

/// Module → the modules it uses, for the crate whose sources are in `src`.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let module = |f: &Path| {
        let rel = f.strip_prefix(src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        first.trim_end_matches(".rs").to_string()
    };
    let mods: BTreeSet<String> = files
        .iter()
        .map(|f| module(f))
        .filter(|m| m != "lib" && m != "main")
        .collect();
    let mut g: BTreeMap<String, BTreeSet<String>> =
        mods.iter().map(|m| (m.clone(), BTreeSet::new())).collect();
    for f in &files {
        let m = module(f);
        let Some(uses) = g.get_mut(&m) else { continue };
        let text = std::fs::read_to_string(f).unwrap();
        uses.extend(
            crate_paths(&text)
                .into_iter()
                .filter(|n| *n != m && mods.contains(n)),
        );
    }
    g
}

/// Every cycle of `g`, each as `a -> b -> a` starting from its smallest module.
fn cycles(g: &BTreeMap<String, BTreeSet<String>>) -> BTreeSet<String> {
    fn walk(
        g: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        found: &mut BTreeSet<String>,
    ) {
        let last = path.last().unwrap().clone();
        for next in &g[&last] {
            if let Some(i) = path.iter().position(|p| p == next) {
                let mut c: Vec<String> = path[i..].to_vec();
                let start = (0..c.len()).min_by_key(|&k| &c[k]).unwrap();
                c.rotate_left(start);
                c.push(c[0].clone());
                found.insert(c.join(" -> "));
            } else {
                path.push(next.clone());
                walk(g, path, found);
                path.pop();
            }
        }
    }
    let mut found = BTreeSet::new();
    for m in g.keys() {
        walk(g, &mut vec![m.clone()], &mut found);
    }
    found
}

#[test]
fn the_scan_finds_a_cycle_when_there_is_one() {
    let g: BTreeMap<String, BTreeSet<String>> = [
        ("a", &["b"][..]),
        ("b", &["c"][..]),
        ("c", &["a"][..]),
        ("d", &["a"][..]),
    ]
    .into_iter()
    .map(|(m, u)| (m.to_string(), u.iter().map(|s| s.to_string()).collect()))
    .collect();
    assert_eq!(
        cycles(&g).into_iter().collect::<Vec<_>>(),
        ["a -> b -> c -> a"]
    );
    assert_eq!(
        crate_paths("use crate::a::X; // crate::b\nlet y = crate::c_2::f();"),
        ["a", "c_2"].iter().map(|s| s.to_string()).collect()
    );
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut srcs = vec![root.join("src")];
    for e in std::fs::read_dir(root.join("crates")).unwrap() {
        let src = e.unwrap().path().join("src");
        if src.is_dir() {
            srcs.push(src);
        }
    }
    srcs.push(root.join("python/src"));
    let mut all = Vec::new();
    let mut modules = 0;
    for src in &srcs {
        let g = graph(src);
        modules += g.len();
        for c in cycles(&g) {
            all.push(format!("{}: {c}", src.display()));
        }
    }
    // The scan saw the workspace (a single-file crate has no modules to scan).
    assert!(modules > 80, "{modules} modules");
    assert!(all.is_empty(), "import cycles:\n{}", all.join("\n"));
}
