//! The committed header is what cbindgen makes of the sources now: the check CI runs for drift.
//! `FPI_BLESS=1 cargo test -p fuzzy-pi-c --test header` rewrites it.

use std::path::Path;

#[test]
fn header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut fresh = Vec::new();
    bindings.write(&mut fresh);
    let path = dir.join("include/fuzzy_pi.h");
    if std::env::var_os("FPI_BLESS").is_some() {
        std::fs::write(&path, &fresh).expect("writing the header");
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "{} is stale: regenerate it with `FPI_BLESS=1 cargo test -p fuzzy-pi-c --test header` \
         and commit it",
        path.display()
    );
}
