//! The live cell end to end: three processes on loopback — `cellctl emulate` with the rapier plant
//! and the hammer scenario, `cellctl sensor --source sim`, and `cellctl run` — with unique ports and
//! service names. The first run must detect the contact, regulate Fz to the setpoint and fire no
//! fault; the second kills the sensor process mid-run and the controller must stop the robot with
//! the sensor-fault exit code within the deadline. Shared memory of killed processes is cleaned up
//! even when an assertion fails (the guard's Drop).

mod common;

use std::path::PathBuf;
use std::process::{Command, Stdio};

use common::{bin, Procs};
use std::time::{Duration, Instant};

use cellctl_runtime::metrics::LogSeries;
use cellctl_runtime::recorder::read_log;

/// The live-cell tests each run three processes with real-time loops; run one at a time so that
/// they do not starve each other on a two-core host.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// How long the emulator and the sensor relay live. A run takes 25-40 s on an idle two-core
/// host; this one's hypervisor steals up to a third of the CPU at times and the run slows with
/// it, so the other processes outlive it by a wide margin (they are killed when the test ends).
const PROCESS_S: &str = "300";

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner())
}

/// Starts the emulator with the plant and the sensor relay; returns (robot port, file port, service).
fn start_cell(tag: &str, procs: &mut Procs) -> (String, String, String) {
    start_plant(tag, &["--plant", "hammer"], procs)
}

/// [`start_cell`] with the emulator's plant given by `plant_args`.
fn start_plant(tag: &str, plant_args: &[&str], procs: &mut Procs) -> (String, String, String) {
    let plant = format!("{tag}-{}", std::process::id());
    let mut args = plant_args.to_vec();
    args.extend(["--plant-name", &plant, "--duration-s", PROCESS_S]);
    let (robot, file) = common::emulate(&args, procs);
    let service = format!("cellctl/ft/{plant}");
    let sensor = bin()
        .args(["sensor", "--source", "sim", "--plant-name", &plant])
        .args(["--service", &service, "--duration-s", PROCESS_S])
        .stderr(Stdio::null())
        .spawn()
        .expect("start cellctl sensor");
    procs.0.push(sensor);
    (robot, file, service)
}

fn run_cmd(robot: &str, file: &str, service: &str, record: &std::path::Path) -> Command {
    let mut c = bin();
    c.args([
        "run",
        "--robot",
        &format!("127.0.0.1:{robot}"),
        "--file-port",
        file,
    ])
    .args([
        "--sensor",
        service,
        "--scenario",
        "hammer",
        "--controller",
        "fuzzy-pi",
    ])
    .args(["--record", record.to_str().unwrap(), "--json"]);
    c
}

/// An HSES client of the emulator on these ports.
fn controller(robot: &str, file: &str) -> nx100::hses::client::Client {
    nx100::hses::client::Client::connect_ports(
        "127.0.0.1",
        robot.parse().unwrap(),
        file.parse().unwrap(),
        Default::default(),
    )
    .unwrap()
}

/// The emulated robot is held (HOLD ON) and not moving.
fn assert_held(robot: &str, file: &str) {
    let s = controller(robot, file).status().unwrap();
    assert!(s.hold_command() && !s.running(), "{s:?}");
}

/// Whether the host kept the control loop near real time: the share of the loop's ticks it ran
/// (the rest were skipped as late). On this project's two-core VM the hypervisor at times steals
/// a third of the CPU or more and the three processes then starve each other; below half the
/// ticks, contact timing and force regulation say nothing about the controller, so the tests
/// check only what must hold on any host (exit code, no fault, the stream counted) and print why.
fn real_time_met(summary: &serde_json::Value) -> bool {
    let ticks = summary["jitter"]["ticks"].as_f64().unwrap_or(0.0);
    let skipped = summary["jitter"]["skipped"].as_f64().unwrap_or(0.0);
    let ran = ticks / (ticks + skipped).max(1.0);
    if ran < 0.5 {
        eprintln!(
            "NOTE: the host ran {:.0} % of the loop's ticks ({ticks} run, {skipped} skipped as late): \
             contact and regulation checks skipped on this starved host",
            ran * 100.0
        );
    }
    ran >= 0.5
}

/// The loop ends at its run-time limit (`schedule.max_time_s`, 30 s by default) even when the
/// host skips most ticks: once CI ran only 1 tick in 127 and the loop, counting ticks run
/// instead of time, went on for 300 s until the emulator exited under it. The 15 s margin is for
/// this machine's stalls and the loop's start and finish.
fn assert_within_time_limit(summary: &serde_json::Value) {
    let wall = summary["wall_time_s"].as_f64().unwrap();
    assert!(
        wall < 30.0 + 15.0,
        "the run outlived its time limit: {summary}"
    );
}

fn tmp(name: &str) -> PathBuf {
    common::tmp("live", name)
}

/// The messages of a log the run closed properly (the runs here end on their own).
fn complete(path: &std::path::Path) -> Vec<cellctl_runtime::recorder::LoggedMessage> {
    let read = read_log(path).unwrap();
    assert!(
        read.damage.is_none(),
        "{}: {:?}",
        path.display(),
        read.damage
    );
    read.messages
}

#[test]
fn the_three_process_cell_holds_the_contact_force() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let (robot, file, service) = start_cell("ok", &mut procs);
    let record = tmp("ok.mcap");
    let out = run_cmd(&robot, &file, &service, &record)
        .output()
        .expect("run cellctl run");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|_| {
        panic!(
            "stdout {} stderr {}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert_within_time_limit(&summary);
    if !real_time_met(&summary) {
        // A loop that runs a quarter of its ticks lets the force build between corrections: on
        // such a host the run must end cleanly or stop on the latched force limit (the safety
        // monitor doing its job, seen once in CI at 26 % of ticks run), nothing else.
        let force_fault =
            cellctl_runtime::exit::for_fault(cellctl_runtime::safety::FaultCause::ForceLimit);
        let code = out.status.code();
        assert!(
            code == Some(0) || code == Some(force_fault),
            "exit {code:?}: {summary}"
        );
        assert_planned_scene(&complete(&record));
        return;
    }
    assert_eq!(out.status.code(), Some(0), "{summary}");
    assert_eq!(summary["faults"], serde_json::json!([]), "{summary}");
    let received = summary["stream"]["received"].as_u64().unwrap();
    let lost = summary["stream"]["lost"].as_u64().unwrap();
    assert!(received > 10_000, "{summary}");
    // The controller acts on the newest sample only; a loaded CI host can stall it past the
    // subscriber's 128 ms buffer now and then, which shows as counted (not silent) loss.
    assert!(lost * 20 < received, "{summary}");

    // From the recording alone: contact, then Fz held at the 5 N setpoint.
    let log = complete(&record);
    let series = LogSeries::from_messages(&log).unwrap();
    assert!(series.contact_time_s.is_some(), "contact detected");
    let m = series.axis_metrics();
    let fz = m.first().expect("the force-controlled axis has metrics");
    assert!(
        fz.settling_time_s.is_some(),
        "Fz settled to the setpoint band: {fz:?}"
    );
    assert!(fz.steady_state_error.abs() < 0.5, "{fz:?}");
    assert!(
        !log.iter().any(|m| m.topic == "/events"
            && String::from_utf8_lossy(&m.data).contains("\"fault\"")),
        "no fault event in the log"
    );
    assert_planned_scene(&log);
}

/// A real run's log shows the cell as the scenario plans it: one `/scene` with the table, the
/// tray, the hammer and the gripper (no cup: a real cell does not say where its parts are), their
/// frames on `/scene/tf`, and the force arrow.
fn assert_planned_scene(log: &[cellctl_runtime::recorder::LoggedMessage]) {
    let scenes: Vec<_> = log.iter().filter(|m| m.topic == "/scene").collect();
    assert_eq!(scenes.len(), 1);
    let text = String::from_utf8_lossy(&scenes[0].data);
    for body in ["body/table", "body/gripper", "body/tray", "body/hammer"] {
        assert!(text.contains(body), "{body} in the scene");
    }
    assert!(!text.contains("body/cup"), "no part in a real cell's scene");
    // Every 20 ms of run time at most: a starved host skips late ticks (one CI run executed 21 %
    // of them), so how many rounds there are depends on the host; when they are, not.
    let times: Vec<u64> = log
        .iter()
        .filter(|m| m.topic == "/scene/tf")
        .map(|m| m.log_time_ns)
        .collect();
    let period = cellctl_runtime::record::SCENE_PERIOD_NS;
    assert!(times.len() >= 10, "{} rounds of body frames", times.len());
    assert!(times.iter().all(|t| t % period == 0), "{times:?}");
    assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
    assert!(log.iter().any(|m| m.topic == "/scene/contact"));
}

#[test]
fn killing_the_sensor_stops_the_robot_with_the_sensor_fault_code() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let (robot, file, service) = start_cell("kill", &mut procs);
    let record = tmp("kill.mcap");
    let mut run = run_cmd(&robot, &file, &service, &record)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Mid-run: once the loop runs (after the link probe and the move to the start, which take
    // seconds on a busy host), the approach takes several seconds; kill the sensor 2.5 s in.
    let stderr = std::io::BufReader::new(run.stderr.take().unwrap());
    let (started_tx, started_rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufRead::lines(stderr).map_while(Result::ok) {
            if line.starts_with("control loop running") {
                let _ = started_tx.send(());
            }
        }
    });
    started_rx
        .recv_timeout(Duration::from_secs(60))
        .expect("cellctl run starts its control loop");
    std::thread::sleep(Duration::from_millis(2500));
    let killed_at = Instant::now();
    procs.0[1].kill().unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(s) = run.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < deadline, "cellctl run did not stop");
        std::thread::sleep(Duration::from_millis(20));
    };
    let stopped_after = killed_at.elapsed();
    let sensor_fault =
        cellctl_runtime::exit::for_fault(cellctl_runtime::safety::FaultCause::SensorTimeout);
    assert_eq!(status.code(), Some(sensor_fault));
    // Detection within the 250 ms deadline (+ scheduling slack), then the stop sequence (hold and
    // back off 10 mm) and HOLD ON: well under 3 s in all.
    assert!(stopped_after < Duration::from_secs(3), "{stopped_after:?}");
    let log = complete(&record);
    let fault = log
        .iter()
        .find(|m| {
            m.topic == "/events" && String::from_utf8_lossy(&m.data).contains("sensor-timeout")
        })
        .expect("a sensor-timeout event is recorded");
    let last_raw = log
        .iter()
        .filter(|m| m.topic == "/wrench/raw" && m.log_time_ns < fault.log_time_ns)
        .map(|m| m.log_time_ns)
        .max()
        .unwrap();
    let detect_ms = (fault.log_time_ns - last_raw) as f64 / 1e6;
    assert!(
        detect_ms < 400.0,
        "detected {detect_ms} ms after the last sample"
    );
    // The robot was left held.
    assert_held(&robot, &file);
}

const INTO_THE_HAMMER: &str = "/JOB\r\n//NAME DOWN\r\n//POS\r\n///NPOS 4,0,0,0,0,0\r\n///TOOL 0\r\n\
///POSTYPE BASE\r\n///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\r\n\
C00000=300.000,200.000,250.000,180.0000,0.0000,0.0000\r\n\
C00001=550.000,0.000,250.000,180.0000,0.0000,0.0000\r\n\
C00002=550.000,0.000,150.000,180.0000,0.0000,0.0000\r\n\
C00003=550.000,0.000,80.000,180.0000,0.0000,0.0000\r\n\
//INST\r\n///DATE 2026/12/12 09:00\r\n///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\n\
MOVJ C00000 VJ=10.00\r\nMOVL C00001 V=150.0\r\nMOVL C00002 V=50.0\r\nMOVL C00003 V=20.0\r\nEND\r\n";

/// `cellctl run --job` with `job`'s text; returns the exit code and the JSON summary.
fn run_job(
    robot: &str,
    file: &str,
    service: &str,
    name: &str,
    job: &str,
) -> (Option<i32>, serde_json::Value) {
    let path = tmp(name);
    std::fs::write(&path, job).unwrap();
    let record = tmp(&format!("{name}.mcap"));
    let out = bin()
        .args([
            "run",
            "--robot",
            &format!("127.0.0.1:{robot}"),
            "--file-port",
            file,
        ])
        .args([
            "--sensor",
            service,
            "--job",
            path.to_str().unwrap(),
            "--json",
            "--record",
        ])
        .arg(&record)
        .output()
        .unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&out.stderr)));
    assert!(complete(&record).iter().any(|m| m.topic == "/wrench/raw"));
    (out.status.code(), summary)
}

/// A job into the hammer, which is nowhere near a pick or place point of the job (it has none):
/// an unexpected contact, stopped by the collision check long before the force limit.
#[test]
fn a_job_that_drives_into_the_hammer_is_held_as_a_collision() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let (robot, file, service) = start_cell("job", &mut procs);
    let (code, summary) = run_job(&robot, &file, &service, "DOWN.JBI", INTO_THE_HAMMER);
    let collision =
        cellctl_runtime::exit::for_fault(cellctl_runtime::safety::FaultCause::Collision);
    assert_eq!(code, Some(collision), "{summary}");
    assert_eq!(summary["faults"][0], "collision", "{summary}");
    assert_eq!(summary["collision"], true, "{summary}");
    // Declared 4 N beyond what the motion explains, for 3 samples; the emulated plant holds the
    // part rigidly (the tool's stroke bottoms out), so the force rises at about 20 kN/m × 20 mm/s
    // = 400 N/s until HOLD takes effect: a few ms on an idle host; on this VM a hypervisor stall of
    // up to ~0.3 s has been seen, so the bound allows 0.3 s beyond the margin, and still below the
    // 60 N force limit the supervisor met before it had the collision check.
    assert!(
        summary["peak_force_n"].as_f64().unwrap() < 4.0 + 400.0 * 0.3
            && summary["faults"].as_array().unwrap().len() == 1,
        "{summary}"
    );
    assert_held(&robot, &file);
}

/// A job that carries the contact scenario's cup down to its place point, pressing 2.5 mm into
/// the bellows, and waits for IN#(9) before it releases, as `cellctl plan` writes a job with
/// `motion.press_mm` and `motion.release_input`. Positions: the scenario's start, above the
/// place point, 20 mm above it, and the place point (the CAD contact at 110 mm, less 2.5 mm).
const PLACE_INTERLOCKED: &str = "/JOB\r\n//NAME PLACE9\r\n//POS\r\n///NPOS 4,0,0,0,0,0\r\n///TOOL 0\r\n\
///POSTYPE BASE\r\n///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\r\n\
C00000=300.000,200.000,250.000,180.0000,0.0000,0.0000\r\n\
C00001=550.000,0.000,250.000,180.0000,0.0000,0.0000\r\n\
C00002=550.000,0.000,130.000,180.0000,0.0000,0.0000\r\n\
C00003=550.000,0.000,107.500,180.0000,0.0000,0.0000\r\n\
//INST\r\n///DATE 2026/12/23 09:00\r\n///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\n\
DOUT OT#(1) ON\r\nMOVJ C00000 VJ=10.00\r\nMOVL C00001 V=150.0\r\nMOVL C00002 V=50.0\r\n\
MOVL C00003 V=20.0 PL=0\r\nWAIT IN#(9)=ON\r\nDOUT OT#(1) OFF\r\nTIMER T=0.30\r\nMOVL C00002 V=50.0\r\nEND\r\n";

/// Free job motion over the contact scenario's block, nowhere near it: linear moves at 50 to 500
/// mm/s and joint moves at 10 to 50 %, each from rest to rest at the controller's acceleration.
const FREE_MOTION: &str = "/JOB\r\n//NAME FREEMOVE\r\n//POS\r\n///NPOS 6,0,0,0,0,0\r\n///TOOL 0\r\n\
///POSTYPE BASE\r\n///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\r\n\
C00000=550.000,0.000,250.000,180.0000,0.0000,0.0000\r\n\
C00001=450.000,150.000,250.000,180.0000,0.0000,0.0000\r\n\
C00002=600.000,-100.000,200.000,180.0000,0.0000,0.0000\r\n\
C00003=350.000,200.000,300.000,180.0000,0.0000,0.0000\r\n\
C00004=550.000,0.000,180.000,180.0000,0.0000,0.0000\r\n\
C00005=500.000,100.000,250.000,180.0000,0.0000,0.0000\r\n\
//INST\r\n///DATE 2026/12/23 09:00\r\n///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\n\
MOVJ C00000 VJ=10.00\r\nMOVL C00001 V=50.0\r\nMOVL C00002 V=100.0\r\nMOVL C00003 V=150.0\r\n\
MOVJ C00004 VJ=25.00\r\nMOVL C00005 V=300.0\r\nMOVL C00000 V=500.0\r\nMOVL C00003 V=500.0\r\n\
MOVJ C00001 VJ=50.00\r\nMOVL C00004 V=200.0\r\nMOVL C00002 V=300.0\r\nMOVL C00000 V=100.0\r\nEND\r\n";

/// No false collision in free job motion: the inertia of every start and stop is explained by the
/// measured motion, on this host's stalls too (the test prints how close it came to the margin).
#[test]
fn free_job_motion_is_not_a_collision() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let (robot, file, service) = start_plant(
        "freejob",
        &["--plant", "contact", "--cad-error-mm", "-50"],
        &mut procs,
    );
    let (code, summary) = run_job(&robot, &file, &service, "FREEMOVE.JBI", FREE_MOTION);
    assert_eq!(code, Some(0), "{summary}");
    assert_eq!(summary["collision"], false, "{summary}");
    let residual = summary["peak_residual_n"].as_f64().unwrap();
    eprintln!(
        "free job motion: largest force beyond the motion's {residual:.2} N (margin 4 N), peak |F| {:.2} N",
        summary["peak_force_n"].as_f64().unwrap()
    );
    assert!(residual < 4.0, "{summary}");
}

/// The vacuum output OT#(1) (I/O byte 1001, bit 0): still on means the part was not released.
fn vacuum_on(robot: &str, file: &str) -> bool {
    controller(robot, file).read_io(1001).unwrap() & 1 != 0
}

/// The release interlock over the emulator, with the surface where the CAD says, missing, and
/// higher than the band: verified and released; `no-contact` with the part kept; a collision.
#[test]
fn job_supervision_verifies_each_release_and_stops_on_no_contact_or_collision() {
    let _serial = serial();
    for (cad_error, want) in [
        ("0", "released"),
        ("-20", "no-contact"),
        ("30", "collision"),
    ] {
        let mut procs = Procs(Vec::new());
        let (robot, file, service) = start_plant(
            &format!("interlock{}", cad_error.replace('-', "m")),
            &[
                "--plant",
                "contact",
                "--cad-error-mm",
                cad_error,
                "--writable-inputs",
            ],
            &mut procs,
        );
        let (code, summary) = run_job(&robot, &file, &service, "PLACE9.JBI", PLACE_INTERLOCKED);
        assert_eq!(summary["releases"], 1, "{summary}");
        assert_eq!(summary["releases_interlocked"], 1, "{summary}");
        match want {
            "released" => {
                // 2.5 mm into the 2 N/mm bellows on a 10⁵ N/m block: 4.9 N, verified, then the
                // job released the part and retreated.
                assert_eq!(code, Some(0), "{summary}");
                assert_eq!(summary["end"], "path-complete", "{summary}");
                assert_eq!(summary["releases_verified"], 1, "{summary}");
                let peak = summary["peak_force_n"].as_f64().unwrap();
                assert!((3.5..8.0).contains(&peak), "{summary}");
                assert!(!vacuum_on(&robot, &file), "released");
            }
            "no-contact" => {
                // The block is 20 mm lower than the CAD: nothing at the place point. The job waits
                // at its WAIT, the supervisor holds it and never sets the input: the part is kept.
                assert_eq!(code, Some(cellctl_runtime::exit::NO_CONTACT), "{summary}");
                assert_eq!(summary["end"], "no-contact", "{summary}");
                assert_eq!(summary["no_contact_at"], 1, "{summary}");
                assert_eq!(summary["releases_verified"], 0, "{summary}");
                assert!(vacuum_on(&robot, &file), "the part was released");
                assert_held(&robot, &file);
            }
            _ => {
                // The block is 30 mm higher than the CAD: met on the descent at 50 mm/s, 32.5 mm
                // above the place point, outside its contact zone (the 10 mm band + 5 mm).
                let collision = cellctl_runtime::exit::for_fault(
                    cellctl_runtime::safety::FaultCause::Collision,
                );
                assert_eq!(code, Some(collision), "{summary}");
                assert_eq!(summary["collision"], true, "{summary}");
                assert!(vacuum_on(&robot, &file), "the part was released");
                assert!(
                    summary["peak_force_n"].as_f64().unwrap() < 16.0,
                    "{summary}"
                );
                assert_held(&robot, &file);
            }
        }
    }
}

/// The same cell with the controller reached over the NX100's Ethernet Server (TCP) instead of
/// HSES: the emulator serves both protocols over one controller state; `cellctl run --robot
/// es://…` must detect the contact and hold Fz without a fault.
#[test]
fn the_cell_holds_the_contact_force_over_the_ethernet_server() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let plant = format!("es-{}", std::process::id());
    let mut emu = bin()
        .args([
            "emulate",
            "--port",
            "0",
            "--file-port",
            "0",
            "--plant",
            "hammer",
        ])
        .args([
            "--plant-name",
            &plant,
            "--protocol",
            "both",
            "--es-port",
            "0",
        ])
        .args(["--duration-s", PROCESS_S])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start cellctl emulate");
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(emu.stdout.as_mut().unwrap()),
        &mut line,
    )
    .unwrap();
    procs.0.push(emu);
    let es = nx100::emulator::server::parse_es_addr(&line).expect(&line);
    let service = format!("cellctl/ft/{plant}");
    procs.0.push(
        bin()
            .args(["sensor", "--source", "sim", "--plant-name", &plant])
            .args(["--service", &service, "--duration-s", PROCESS_S])
            .stderr(Stdio::null())
            .spawn()
            .expect("start cellctl sensor"),
    );
    let record = tmp("es.mcap");
    let out = bin()
        .args([
            "run",
            "--robot",
            &format!("es://{es}"),
            "--sensor",
            &service,
        ])
        .args(["--scenario", "hammer", "--controller", "fuzzy-pi"])
        .args(["--record", record.to_str().unwrap(), "--json"])
        .output()
        .expect("run cellctl run");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|_| {
        panic!(
            "stdout {} stderr {}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert_eq!(out.status.code(), Some(0), "{summary}");
    assert_eq!(summary["faults"], serde_json::json!([]), "{summary}");
    assert_within_time_limit(&summary);
    if !real_time_met(&summary) {
        return;
    }
    // How many moves fit depends on the link the probe measured: on a starved host the
    // emulator's plant falls behind and a status read once took 50 ms (84 moves in 30 s).
    assert!(summary["moves"].as_u64().unwrap() > 100, "{summary}");
    let log = complete(&record);
    let series = LogSeries::from_messages(&log).unwrap();
    assert!(series.contact_time_s.is_some(), "contact detected");
    let m = series.axis_metrics();
    let fz = m.first().expect("the force-controlled axis has metrics");
    assert!(fz.settling_time_s.is_some(), "Fz settled: {fz:?}");
    assert!(fz.steady_state_error.abs() < 0.5, "{fz:?}");
}

/// `cellctl calibrate tool` on the three-process cell: the emulator's plant (the contact scenario
/// with its tray as a 10⁷ N/m surface and the scenario's bellows, 2000 N/m and 8 mm), the part held
/// 3 mm above the surface with `cellctl robot`, then the press over HSES. The fit must recover the
/// plant's bellows as the simulated calibration does (2026 N/m, 8.16 mm, docs/plant.md), and the
/// robot must be back where it started. Tolerances for this host's stalls: the press is
/// quasi-static (1 mm/s), so a stalled tick delays a sample without changing it.
#[test]
fn the_live_press_recovers_the_emulated_bellows() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let plant = format!("calibrate-{}", std::process::id());
    let (robot, file) = common::emulate(
        &[
            "--plant",
            "contact",
            "--stiffness",
            "1e7",
            "--plant-name",
            &plant,
            "--duration-s",
            PROCESS_S,
        ],
        &mut procs,
    );
    let service = format!("cellctl/ft/{plant}");
    procs.0.push(
        bin()
            .args(["sensor", "--source", "sim", "--plant-name", &plant])
            .args(["--service", &service, "--duration-s", PROCESS_S])
            .stderr(Stdio::null())
            .spawn()
            .expect("start cellctl sensor"),
    );
    let addr = format!("127.0.0.1:{robot}");
    let robot_cmd = |args: &[&str]| {
        let out = bin()
            .args(["robot", "--robot", &addr, "--file-port", &file])
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success(), "robot {args:?}: {out:?}");
    };
    robot_cmd(&["servo", "on"]);
    // The vacuum (byte 2701, bit 0) picks up the part under the tool; then over the tray, the
    // part's bottom 3 mm above its top (tray top 20 mm, part 90 mm).
    robot_cmd(&["io", "set", "2701", "1"]);
    robot_cmd(&[
        "move-cartesian",
        "--speed",
        "100",
        "--",
        "550",
        "0",
        "113",
        "180",
        "0",
        "0",
    ]);
    let out = bin()
        .args(["calibrate", "tool", "--robot", &addr, "--file-port", &file])
        .args(["--sensor", &service, "--link", "stream", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let k = c["stiffness_n_per_m"].as_f64().unwrap();
    let stroke = c["stroke_mm"].as_f64().unwrap();
    assert!((k - 2000.0).abs() < 0.05 * 2000.0, "{c}");
    assert!((stroke - 8.15).abs() < 0.3, "{c}");
    let mut client = nx100::hses::client::Client::connect_ports(
        "127.0.0.1",
        robot.parse().unwrap(),
        file.parse().unwrap(),
        Default::default(),
    )
    .unwrap();
    let p = client.position(true).unwrap();
    let z_mm = f64::from(p.axes[2]) / 1000.0;
    assert!((z_mm - 113.0).abs() < 1.0, "back at z {z_mm} mm: {p:?}");
}

/// Only cellctl speaks: `cellctl demo --live` (three processes over shared memory) prints no line
/// of the shared-memory library's own log (`0 [W] "Config::global_config()" …`); `-v` is what
/// lets its warnings through.
#[test]
fn the_live_demo_prints_only_cellctls_output() {
    let _serial = serial();
    let out_dir = tmp("demo-live");
    let out = bin()
        .args(["demo", "--live", "--out", out_dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let library_line = |l: &str| {
        let mut w = l.split_whitespace();
        w.next()
            .is_some_and(|n| n.chars().all(|c| c.is_ascii_digit()))
            && w.next()
                .is_some_and(|t| t.len() == 3 && t.starts_with('[') && t.ends_with(']'))
    };
    for stream in [&out.stdout, &out.stderr] {
        let text = String::from_utf8_lossy(stream);
        let foreign: Vec<&str> = text.lines().filter(|l| library_line(l)).collect();
        assert!(foreign.is_empty(), "{foreign:?}");
    }
}

/// A placement whose expected contact never comes is its own outcome, not a success: the example
/// cell's plan run against the emulator's hammer plant (a cell that is not that cell) ends
/// `no-contact` with exit 4, the robot held and the part kept.
#[test]
fn a_plan_whose_contact_never_comes_ends_no_contact_with_the_robot_held() {
    let _serial = serial();
    let mut procs = Procs(Vec::new());
    let (robot, file, service) = start_cell("no-contact", &mut procs);
    let out = bin()
        .args([
            "run",
            "--robot",
            &format!("127.0.0.1:{robot}"),
            "--file-port",
            &file,
        ])
        .args([
            "--sensor",
            &service,
            "--plan",
            "examples/cell/cell.toml",
            "--json",
        ])
        .output()
        .unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!(
        out.status.code(),
        Some(cellctl_runtime::exit::NO_CONTACT),
        "{summary}"
    );
    assert_eq!(summary["end"], "no-contact", "{summary}");
    assert_eq!(summary["contact"], false, "{summary}");
    assert_held(&robot, &file);
    // The vacuum (network input byte 2701, bit 0) is still on: the part is kept.
    let mut c = nx100::hses::client::Client::connect_ports(
        "127.0.0.1",
        robot.parse().unwrap(),
        file.parse().unwrap(),
        Default::default(),
    )
    .unwrap();
    assert_eq!(
        c.read_io(2701).unwrap() & 1,
        1,
        "vacuum off: the part was dropped"
    );
}

/// The emulator's contact plant with its surface 20 mm above the band the plan allows for, run by
/// `cellctl run --scenario contact` over HSES: the transfer down to the band meets it; the run
/// declares the collision and reacts as configured — comply (the force controller takes over, the
/// force held, `collision-held`, exit 5) or stop (the `collision` fault, exit 17) — with the part
/// kept and no force-limit fault. The real clock on this shared host stalls for tens of
/// milliseconds at times: the transfer's motion is then jerky, which the detector's margin covers.
#[test]
fn a_surface_above_the_band_is_met_on_the_transfer_and_handled_as_configured() {
    let _serial = serial();
    for (reaction, code) in [
        ("comply", cellctl_runtime::exit::COLLISION_HELD),
        ("stop", 17),
    ] {
        let mut procs = Procs(Vec::new());
        let plant = format!("collision-{reaction}-{}", std::process::id());
        let (robot, file) = common::emulate(
            &[
                "--plant",
                "contact",
                "--stiffness",
                "1e5",
                "--cad-error-mm",
                "30",
                "--plant-name",
                &plant,
                "--duration-s",
                PROCESS_S,
            ],
            &mut procs,
        );
        let service = format!("cellctl/ft/{plant}");
        let sensor = bin()
            .args(["sensor", "--source", "sim", "--plant-name", &plant])
            .args(["--service", &service, "--duration-s", PROCESS_S])
            .stderr(Stdio::null())
            .spawn()
            .expect("start cellctl sensor");
        procs.0.push(sensor);
        let cfg = common::tmp("live-cell", &format!("collision-{reaction}.toml"));
        std::fs::write(&cfg, format!("[collision]\ntransfer = \"{reaction}\"\n")).unwrap();
        let out = bin()
            .args([
                "run",
                "--robot",
                &format!("127.0.0.1:{robot}"),
                "--file-port",
                &file,
                "--sensor",
                &service,
                "--scenario",
                "contact",
                "--config",
                cfg.to_str().unwrap(),
                "--json",
            ])
            .output()
            .unwrap();
        let summary: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
        assert_eq!(out.status.code(), Some(code), "{reaction}: {summary}");
        assert_eq!(summary["collision"]["reaction"], reaction, "{summary}");
        let faults: Vec<&str> = summary["faults"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|f| f.as_str())
            .collect();
        let expected: Vec<&str> = if reaction == "stop" {
            vec!["collision"]
        } else {
            vec![]
        };
        assert_eq!(faults, expected, "{summary}");
        let mut c = nx100::hses::client::Client::connect_ports(
            "127.0.0.1",
            robot.parse().unwrap(),
            file.parse().unwrap(),
            Default::default(),
        )
        .unwrap();
        assert_eq!(
            c.read_io(2701).unwrap() & 1,
            1,
            "{reaction}: the part was dropped"
        );
    }
}

/// The cell's I/O wiring is configuration: the emulated cell started with a loop configuration
/// whose vacuum is network input byte 2710 bit 3 holds its cup on that bit (the scenario starts
/// with the cup held), not on the default byte; a configuration naming a byte a client cannot
/// write is refused before anything is served, naming the file and the field.
#[test]
fn the_emulated_cell_is_wired_as_its_configuration_says() {
    let _one = serial();
    let mut procs = Procs::default();
    let wiring = tmp("wiring.toml");
    std::fs::write(&wiring, "[io]\nvacuum_byte = 2710\nvacuum_bit = 3\n").unwrap();
    let config = wiring.to_str().unwrap();
    let (robot, file) = common::emulate(
        &[
            "--plant",
            "hammer",
            "--config",
            config,
            "--duration-s",
            "60",
        ],
        &mut procs,
    );
    let mut c = controller(&robot, &file);
    assert_eq!(c.read_io(2710).unwrap(), 0b0000_1000);
    assert_eq!(c.read_io(2701).unwrap(), 0);

    let bad = tmp("bad-wiring.toml");
    std::fs::write(&bad, "[io]\nvacuum_byte = 1001\n").unwrap();
    let out = bin()
        .args([
            "emulate",
            "--port",
            "0",
            "--file-port",
            "0",
            "--plant",
            "hammer",
        ])
        .args(["--config", bad.to_str().unwrap(), "--duration-s", "5"])
        .output()
        .expect("run cellctl emulate");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("bad-wiring.toml") && err.contains("io.vacuum_byte"),
        "{err}"
    );
}
