//! Shared by the tests that compile C and C++ against the library: where the built libraries are,
//! and compiling a program against them.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The crate's directory.
pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The directory holding `libfuzzy_pi_c.a` and `libfuzzy_pi_c.so`: cargo builds every crate type
/// of the library next to this test binary (`target/<profile>/deps`).
pub fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe.parent().expect("deps directory").to_path_buf();
    for lib in ["libfuzzy_pi_c.a", "libfuzzy_pi_c.so"] {
        assert!(
            dir.join(lib).exists(),
            "{} not found in {}: the crate's staticlib/cdylib outputs",
            lib,
            dir.display()
        );
    }
    dir
}

/// A scratch directory for this test's programs.
pub fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// The system libraries a Rust staticlib needs on Linux (`rustc --print native-static-libs`).
pub const NATIVE_LIBS: &[&str] = &[
    "-lgcc_s",
    "-lutil",
    "-lrt",
    "-lpthread",
    "-lm",
    "-ldl",
    "-lc",
];

/// How the program links the library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// `libfuzzy_pi_c.a`.
    Static,
    /// `libfuzzy_pi_c.so` (found at run time through an rpath).
    Shared,
}

/// Compiles `sources` with `compiler` (`$CC`/`$CXX` or `cc`/`c++`) and `flags` into `out`,
/// linked against the library; panics with the compiler's output on failure.
pub fn compile(compiler: &str, flags: &[&str], sources: &[&Path], link: Link, out: &Path) {
    let lib = lib_dir();
    let mut cmd = Command::new(compiler);
    cmd.args(flags)
        .arg("-I")
        .arg(crate_dir().join("include"))
        .args(sources)
        .arg("-o")
        .arg(out);
    match link {
        Link::Static => {
            cmd.arg(lib.join("libfuzzy_pi_c.a"));
        }
        Link::Shared => {
            cmd.arg("-L")
                .arg(&lib)
                .arg("-lfuzzy_pi_c")
                .arg(format!("-Wl,-rpath,{}", lib.display()));
        }
    }
    cmd.args(NATIVE_LIBS);
    let o = cmd
        .output()
        .unwrap_or_else(|e| panic!("running {compiler}: {e}"));
    assert!(
        o.status.success(),
        "{compiler} failed ({:?}):\n{}{}",
        cmd,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The C compiler: `$CC`, else `cc`.
pub fn cc() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".into())
}

/// The C++ compiler: `$CXX`, else `c++`.
pub fn cxx() -> String {
    std::env::var("CXX").unwrap_or_else(|_| "c++".into())
}

/// A command running a compiled test program with the library beside this test binary: cargo's
/// `LD_LIBRARY_PATH` also names `target/<profile>`, where an older `cargo build` may have left
/// another `libfuzzy_pi_c.so`, and it outranks the program's rpath.
pub fn command(exe: &Path) -> Command {
    let mut cmd = Command::new(exe);
    cmd.env("LD_LIBRARY_PATH", lib_dir());
    cmd
}

/// Runs a compiled test program with `args` ([`command`]); panics with its stderr unless it
/// succeeds, and returns its stdout.
pub fn run<I, A>(exe: &Path, args: I) -> String
where
    I: IntoIterator<Item = A>,
    A: AsRef<std::ffi::OsStr>,
{
    let o = command(exe)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("running {}: {e}", exe.display()));
    assert!(
        o.status.success(),
        "{} failed:\n{}{}",
        exe.display(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("ASCII output")
}
