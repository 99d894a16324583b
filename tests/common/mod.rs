//! Helpers shared by the cross-crate and CLI tests: the binary, temporary files, processes that
//! are killed when the test ends (even when it fails), and an emulator started on free ports.

#![allow(
    dead_code,
    reason = "each test binary uses a different subset of the helpers"
)]

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

/// The `cellctl` binary, run from the repository root.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cellctl"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs `cellctl args…` to completion.
pub fn cellctl(args: &[&str]) -> std::process::Output {
    bin().args(args).output().expect("run cellctl")
}

/// A file `name` in this test process's own temporary directory (`tag` names the test binary).
pub fn tmp(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cellctl-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("create the test's temporary directory");
    d.join(name)
}

/// Child processes killed and reaped on drop; the shared-memory resources of dead iceoryx2 nodes
/// are removed too.
#[derive(Debug, Default)]
pub struct Procs(pub Vec<Child>);

impl Drop for Procs {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
        cellctl_live::stream::cleanup_dead_nodes();
    }
}

/// Starts `cellctl emulate --port 0 --file-port 0 extra…`, keeps it in `procs`, and returns the
/// robot and file ports it printed on its first line.
pub fn emulate(extra: &[&str], procs: &mut Procs) -> (String, String) {
    let mut child = bin()
        .args(["emulate", "--port", "0", "--file-port", "0"])
        .args(extra)
        .stdout(Stdio::piped())
        .spawn()
        .expect("start cellctl emulate");
    let mut line = String::new();
    BufReader::new(child.stdout.as_mut().expect("the emulator's stdout"))
        .read_line(&mut line)
        .expect("the emulator's first line");
    procs.0.push(child);
    let (robot, file) = nx100::emulator::server::parse_banner(&line).expect(&line);
    (robot.port().to_string(), file.port().to_string())
}
