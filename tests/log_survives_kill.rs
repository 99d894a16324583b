//! A recording process killed with SIGKILL leaves a log that still reads: every message of its
//! complete chunks — exactly the first messages of the same run left to finish (the run is
//! deterministic) — with the damage said, at most one unfinished chunk lost; `cellctl report`
//! works on it with a warning, and `cellctl log recover` rewrites it as a complete file.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cellctl_runtime::recorder::{read_log, LoggedMessage, CHUNK_BYTES};

fn cellctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cellctl"))
}

fn record(path: &Path) -> Command {
    let mut c = cellctl();
    c.args(["experiment", "--scenario", "hammer", "--record"])
        .arg(path)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

/// Starts a recording and kills it once its file has grown past `bytes`.
fn killed_at(dir: &Path, bytes: u64) -> PathBuf {
    let path = dir.join(format!("killed-{bytes}.mcap"));
    let mut child = record(&path).spawn().unwrap();
    // Generous: on a starved host the debug run takes tens of seconds.
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let size = std::fs::metadata(&path).map_or(0, |m| m.len());
        if size >= bytes {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before its log reached {bytes} bytes");
        }
        assert!(
            Instant::now() < deadline,
            "the log never reached {bytes} bytes"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    path
}

fn same(a: &LoggedMessage, b: &LoggedMessage) -> bool {
    a.topic == b.topic && a.log_time_ns == b.log_time_ns && a.data == b.data
}

#[test]
fn a_killed_recording_reads_up_to_its_last_complete_chunk() {
    let dir = std::env::temp_dir().join(format!("cellctl-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let full_path = dir.join("complete.mcap");
    assert!(record(&full_path).status().unwrap().success());
    let full = read_log(&full_path).unwrap();
    assert!(full.damage.is_none());
    let file_bytes = std::fs::metadata(&full_path).unwrap().len();

    for bytes in [1, file_bytes / 20, file_bytes / 4, file_bytes / 2] {
        let path = killed_at(&dir, bytes.max(1));
        let read = read_log(&path).unwrap();
        let size = std::fs::metadata(&path).unwrap().len();
        let damage = read.damage.as_ref().expect("a killed log is cut short");
        assert_eq!(damage.file_bytes, size);
        assert!(
            damage.lost_bytes < CHUNK_BYTES,
            "{}: {} bytes lost: more than one chunk",
            path.display(),
            damage.lost_bytes
        );
        assert!(read.messages.len() < full.messages.len());
        for (i, (m, f)) in read.messages.iter().zip(&full.messages).enumerate() {
            assert!(same(m, f), "{}: message {i} differs", path.display());
        }
        assert_eq!(
            damage.last_time_ns,
            read.messages.iter().map(|m| m.log_time_ns).max()
        );

        // The recovered file is complete and holds the same messages.
        let fixed = path.with_extension("recovered.mcap");
        let out = cellctl()
            .args(["log", "recover"])
            .arg(&path)
            .arg("-o")
            .arg(&fixed)
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
        let again = read_log(&fixed).unwrap();
        assert!(again.damage.is_none(), "{:?}", again.damage);
        assert_eq!(again.messages.len(), read.messages.len());
        assert!(again
            .messages
            .iter()
            .zip(&read.messages)
            .all(|(a, b)| same(a, b)));

        // The report reads what there is, and says what is missing.
        let has_wrench = read.messages.iter().any(|m| m.topic == "/wrench/filtered");
        let out = cellctl()
            .arg("report")
            .arg(&path)
            .arg("--out")
            .arg(path.with_extension("report"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        if has_wrench {
            assert!(out.status.success(), "{stderr}");
            assert!(stderr.contains("cut short"), "{stderr}");
        } else {
            // Killed before the first complete chunk: a clear error, not a crash.
            assert!(!out.status.success());
            assert!(stderr.contains("no /wrench/filtered"), "{stderr}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
