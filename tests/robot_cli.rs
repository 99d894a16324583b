//! `cellctl robot` against `cellctl emulate`, both as processes on loopback: a planned job is
//! uploaded, listed, run, and its motion is visible in position reads; refusals exit with 3.

mod common;

use std::process::Command;

/// An emulator process and its robot and file ports.
struct Emulate(
    #[allow(dead_code, reason = "held for its Drop, which kills the emulator")] common::Procs,
    String,
    String,
);

fn emulate(extra: &[&str]) -> Emulate {
    let mut procs = common::Procs::default();
    let mut args = vec!["--duration-s", "120"];
    args.extend_from_slice(extra);
    let (r, f) = common::emulate(&args, &mut procs);
    Emulate(procs, r, f)
}

fn robot(e: &Emulate, args: &[&str]) -> (i32, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args([
            "robot",
            "--host",
            "127.0.0.1",
            "--port",
            &e.1,
            "--file-port",
            &e.2,
            "--json",
        ])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let v = serde_json::from_str(text.trim()).unwrap_or_else(|_| panic!("not JSON: {text}"));
    (out.status.code().unwrap(), v)
}

#[test]
fn a_planned_job_uploads_lists_runs_and_moves_the_emulated_hp6() {
    let dir = std::env::temp_dir().join(format!("cellctl-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let job = dir.join("PICK.JBI");
    let st = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args([
            "plan",
            "examples/cell/cell.toml",
            "-o",
            job.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(st.status.success());

    let e = emulate(&["--robot", "hp6", "--time-scale", "20"]);
    let (code, s) = robot(&e, &["status"]);
    assert_eq!(code, 0);
    assert_eq!(s["mode"], "play");
    assert_eq!(s["servo_on"], false);

    let (code, v) = robot(&e, &["upload", job.to_str().unwrap()]);
    assert_eq!(code, 0, "{v}");
    let (_, files) = robot(&e, &["files"]);
    assert_eq!(files, serde_json::json!(["PICK.JBI"]));

    // servo off: start is refused with 2070 and exit code 3
    let (code, v) = robot(&e, &["start", "PICK"]);
    assert_eq!(code, 3);
    assert!(v["error"].as_str().unwrap().contains("0x2070"), "{v}");

    let (_, before) = robot(&e, &["position"]);
    assert_eq!(robot(&e, &["servo", "on"]).0, 0);
    let (code, v) = robot(&e, &["start", "PICK", "--wait", "--wait-timeout-s", "60"]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["finished"], true);
    let (_, after) = robot(&e, &["position"]);
    assert_ne!(before["pulses"], after["pulses"], "the job moved the robot");
    let (_, alarms) = robot(&e, &["alarms"]);
    assert_eq!(alarms, serde_json::json!([]));

    let (code, v) = robot(&e, &["var", "set", "D7", "-42"]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(robot(&e, &["var", "get", "D7"]).1, serde_json::json!(-42));
    let back = dir.join("back.jbi");
    assert_eq!(
        robot(&e, &["download", "PICK.JBI", "-o", back.to_str().unwrap()]).0,
        0
    );
    assert_eq!(std::fs::read(&back).unwrap(), std::fs::read(&job).unwrap());
    assert_eq!(robot(&e, &["delete", "PICK.JBI"]).0, 0);
    let (code, v) = robot(&e, &["delete", "PICK.JBI"]);
    assert_eq!(code, 3);
    assert!(v["error"].as_str().unwrap().contains("0xe2b3"), "{v}");
}

#[test]
fn a_silent_controller_is_a_timeout_with_exit_3_and_bad_arguments_exit_1() {
    // nothing listens on this port: the read is retried, then fails
    let sock = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = sock.local_addr().unwrap().port().to_string();
    let out = Command::new(env!("CARGO_BIN_EXE_cellctl"))
        .args([
            "robot",
            "--host",
            "127.0.0.1",
            "--port",
            &port,
            "--timeout-ms",
            "50",
            "status",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no reply"));
    let e = emulate(&["--robot", "point"]);
    let (code, v) = robot(&e, &["var", "set", "B1", "300"]);
    assert_eq!(code, 1, "{v}");
}

#[test]
fn files_returns_within_its_timeout_from_a_one_block_0x8000_0000_sender() {
    let e = emulate(&["--one-block-zero"]);
    let t0 = std::time::Instant::now();
    let (code, v) = robot(&e, &["--timeout-ms", "300", "files"]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(v, serde_json::json!([]));
    // One round trip, not a timeout (300 ms per block, retried): generous for a loaded host.
    assert!(
        t0.elapsed() < std::time::Duration::from_secs(5),
        "{:?}",
        t0.elapsed()
    );
}

/// `cellctl robot --robot es://…` against `cellctl emulate --protocol es`: the same subcommands
/// over the NX100's Ethernet Server, the same exit codes.
#[test]
fn the_robot_subcommands_work_over_the_ethernet_server() {
    let mut procs = common::Procs::default();
    let mut child = common::bin()
        .args([
            "emulate",
            "--protocol",
            "es",
            "--port",
            "0",
            "--file-port",
            "0",
        ])
        .args(["--es-port", "0", "--time-scale", "20", "--duration-s", "60"])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.as_mut().unwrap()),
        &mut line,
    )
    .unwrap();
    procs.0.push(child);
    let es = nx100::emulator::server::parse_es_addr(&line).expect(&line);
    let url = format!("es://{es}");
    let es_robot = |args: &[&str]| -> (i32, serde_json::Value) {
        let out = common::bin()
            .args(["robot", "--robot", &url, "--json"])
            .args(args)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        let v = serde_json::from_str(text.trim()).unwrap_or_else(|_| panic!("not JSON: {text}"));
        (out.status.code().unwrap(), v)
    };
    let (code, s) = es_robot(&["status"]);
    assert_eq!(code, 0, "{s}");
    assert_eq!(s["servo_on"], false, "{s}");
    // A move with the servo off is not sent (RSTATS is checked first, as over HSES): exit 3
    // naming why. The controller's own refusal (2070) is checked in crates/nx100/tests.
    let (code, e) = es_robot(&["move-cartesian", "450", "0", "250", "180", "0", "0"]);
    assert_eq!(code, 3, "{e}");
    assert!(e["error"].as_str().unwrap().contains("servo off"), "{e}");
    assert_eq!(es_robot(&["servo", "on"]).0, 0);
    let (code, p) = es_robot(&[
        "move-cartesian",
        "450",
        "0",
        "250",
        "180",
        "0",
        "0",
        "--speed",
        "200",
    ]);
    assert_eq!(code, 0, "{p}");
    assert_eq!(p["xyz_mm"], serde_json::json!([450.0, 0.0, 250.0]), "{p}");
    assert_eq!(es_robot(&["var", "set", "D5", "-42"]).0, 0);
    assert_eq!(
        es_robot(&["var", "get", "D5"]).1,
        -42,
        "SAVEV parsed as a D value"
    );
    assert_eq!(es_robot(&["var", "set", "R2", "1.5"]).0, 0);
    assert_eq!(es_robot(&["var", "get", "R2"]).1, 1.5);
    // Pulse moves (PMOVJ), the job position (RJSEQ) and cycle mode go through the same
    // interface as over HSES.
    let (code, p) = es_robot(&["position"]);
    assert_eq!(code, 0, "{p}");
    let pulses: Vec<i64> = p["pulses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    let mut target: Vec<String> = pulses.iter().map(|v| v.to_string()).collect();
    target[0] = (pulses[0] + 2000).to_string();
    let mut args = vec!["move-pulse"];
    args.extend(target.iter().map(String::as_str));
    args.extend(["--speed-pct", "50"]);
    let (code, m) = es_robot(&args);
    assert_eq!(code, 0, "{m}");
    assert_eq!(m["pulses"][0].as_i64().unwrap(), pulses[0] + 2000, "{m}");
    assert_eq!(es_robot(&["cycle", "step"]).1["cycle"], "step");
    assert_eq!(es_robot(&["cycle", "continuous"]).1["cycle"], "continuous");
    let (code, j) = es_robot(&["job"]);
    assert_eq!(code, 0, "{j}");
    assert!(
        j["speed_override_pct"].is_null(),
        "RJSEQ has no override: {j}"
    );
    let (code, e) = es_robot(&["var", "get", "D5", "--count", "2"]);
    assert_eq!(code, 1, "plural reads are HSES only: {e}");
    let (code, e) = es_robot(&["start", "NOSUCHJ"]);
    assert_eq!(code, 3, "{e}");
    assert!(e["error"].as_str().unwrap().contains("4040"), "{e}");
    // File transfer does not exist on the Ethernet Server: an input error, exit 1.
    let (code, e) = es_robot(&["files"]);
    assert_eq!(code, 1, "{e}");
    let (code, b) = es_robot(&["bench", "--requests", "200"]);
    assert_eq!(code, 0, "{b}");
    assert_eq!(b["requests"], 200);
    assert_eq!(b["reconnects"], 0, "one Keep-Alive session: {b}");
}
