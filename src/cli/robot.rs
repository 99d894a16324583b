//! `cellctl robot --robot URL <command>`: the human front end of [`nx100::robot::Robot`] over
//! HSES or the NX100's Ethernet Server, `--json` for scripts. Every subcommand goes through the
//! one interface; what only HSES has (files, plural reads, system information) asks for the HSES
//! client and is an input error over the Ethernet Server.
//!
//! (Longer than 600 lines: the subcommands' arguments and one small printer per subcommand;
//! every robot operation itself is a library method.)

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context};
use clap::{Args, Subcommand, ValueEnum};
use nx100::connect::{ConnectOptions, Connection};
use nx100::es::client::{EsClientError, EsConfig};
use nx100::hses::client::{job_stem, Client, ClientConfig, ClientError, FILE_PORT, ROBOT_PORT};
use nx100::hses::command::{Cycle, Value, Var};
use nx100::hses::reply::Status;
use nx100::robot::{ActiveAlarm, Protocol, Robot, RobotError};
use nx100::url::RobotUrl;
use serde_json::json;

#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Controller address (name or IP), spoken to over HSES.
    #[arg(long, required_unless_present = "robot", conflicts_with = "robot")]
    host: Option<String>,
    /// The controller as a URL: `hses://HOST[:PORT]`, `es://HOST[:PORT]` (the NX100's Ethernet
    /// Server, TCP; default port 10080, the emulator's — a controller uses 80), or a plain HOST
    /// (HSES).
    #[arg(long)]
    robot: Option<String>,
    /// Robot-control port.
    #[arg(long, default_value_t = ROBOT_PORT)]
    port: u16,
    /// File-control port.
    #[arg(long, default_value_t = FILE_PORT)]
    file_port: u16,
    /// Reply timeout (ms).
    #[arg(long, default_value_t = 500)]
    timeout_ms: u64,
    /// HSES: wait for replies by polling instead of sleeping in `recv` (lower latency, spins a
    /// core while a request is outstanding).
    #[arg(long)]
    busy_poll: bool,
    /// Print JSON.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    cmd: RobotCmd,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(super) enum OnOff {
    On,
    Off,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(super) enum CycleArg {
    Step,
    Once,
    Continuous,
}

#[derive(Debug, Subcommand)]
pub(super) enum RobotCmd {
    /// Status words, decoded.
    Status,
    /// Cartesian (base frame) and pulse position of robot 1.
    Position,
    /// Servo power.
    Servo { state: OnOff },
    /// Command hold.
    Hold { state: OnOff },
    /// Alarm reset and error cancel.
    Reset,
    /// Current alarms.
    Alarms,
    /// Variables: `var get D5 [--count N]`, `var set D5 123`.
    Var {
        #[command(subcommand)]
        op: VarOp,
    },
    /// I/O bytes: `io get 2701`, `io set 2701 5` (network inputs 2701-2956 are writable).
    Io {
        #[command(subcommand)]
        op: IoOp,
    },
    /// Move the TCP to X Y Z (mm) RX RY RZ (degrees) in the base frame.
    MoveCartesian {
        #[arg(allow_negative_numbers = true, num_args = 6)]
        pose: Vec<f64>,
        /// Linear speed (mm/s).
        #[arg(long, default_value_t = 50.0)]
        speed: f64,
        /// Joint interpolation (speed in % of maximum then).
        #[arg(long)]
        joint: bool,
        /// The values are an offset from the current pose.
        #[arg(long)]
        incremental: bool,
        /// Return once the move is accepted instead of waiting until it ends.
        #[arg(long)]
        no_wait: bool,
    },
    /// Move to axis positions in pulses (joint interpolation).
    MovePulse {
        #[arg(allow_negative_numbers = true, num_args = 6)]
        pulses: Vec<i32>,
        /// Joint speed (% of maximum).
        #[arg(long, default_value_t = 10.0)]
        speed_pct: f64,
        /// Return once the move is accepted.
        #[arg(long)]
        no_wait: bool,
    },
    /// File names on the controller (pattern, default `*.JBI`).
    Files { pattern: Option<String> },
    /// Upload a file (job) to the controller.
    Upload {
        file: PathBuf,
        /// Name on the controller (default: the file's name).
        #[arg(long = "as")]
        name: Option<String>,
        /// Delete an existing file of that name first (a real controller may refuse to overwrite).
        #[arg(long)]
        replace: bool,
    },
    /// Download a file from the controller.
    Download {
        name: String,
        /// Output path (default: the name, in the current directory).
        #[arg(short = 'o', long)]
        out: Option<PathBuf>,
    },
    /// Delete a file on the controller.
    Delete { name: String },
    /// Select a job and start it.
    Start {
        job: String,
        /// Wait until it has finished.
        #[arg(long)]
        wait: bool,
        /// Give up waiting after this many seconds.
        #[arg(long, default_value_t = 600.0)]
        wait_timeout_s: f64,
    },
    /// Cycle mode.
    Cycle { mode: CycleArg },
    /// The executing job.
    Job,
    /// System information and power-on time.
    Info,
    /// Measure read-position round trips: p50 / p99 latency and the sustained request rate.
    Bench {
        /// Requests to time.
        #[arg(long, default_value_t = 20_000)]
        requests: usize,
    },
}

#[derive(Debug, Subcommand)]
pub(super) enum VarOp {
    /// Read `D5`, `B0`, `R3`, `S1`, `P2`, `M10` …
    Get {
        var: String,
        /// Read this many consecutive values.
        #[arg(long, default_value_t = 1)]
        count: u32,
    },
    /// Write a scalar variable.
    Set {
        var: String,
        #[arg(allow_negative_numbers = true)]
        value: String,
    },
}

#[derive(Debug, Subcommand)]
pub(super) enum IoOp {
    /// Read one I/O byte.
    Get { byte: u16 },
    /// Write one I/O byte.
    Set { byte: u16, value: u8 },
}

fn parse_var(s: &str) -> anyhow::Result<(Var, u16)> {
    nx100::hses::command::parse_var_name(s).map_err(anyhow::Error::msg)
}

fn parse_value(var: Var, s: &str) -> anyhow::Result<Value> {
    let int = |what: &str| -> anyhow::Result<i64> {
        s.parse::<i64>()
            .with_context(|| format!("value `{s}`: expected an integer for {what}"))
    };
    let ranged = |what: &str, lo: i64, hi: i64| -> anyhow::Result<i64> {
        let v = int(what)?;
        if !(lo..=hi).contains(&v) {
            bail!("value {v}: {what} holds {lo}..={hi}");
        }
        Ok(v)
    };
    Ok(match var {
        Var::B => Value::B(ranged("B", 0, 255)? as u8),
        Var::I => Value::I(ranged("I", i16::MIN as i64, i16::MAX as i64)? as i16),
        Var::D => Value::D(ranged("D", i32::MIN as i64, i32::MAX as i64)? as i32),
        Var::M => Value::M(ranged("M", 0, 65535)? as u16),
        Var::R => Value::R(
            s.parse::<f32>()
                .with_context(|| format!("value `{s}`: expected a number for R"))?,
        ),
        Var::S => Value::S(s.as_bytes().to_vec()),
        Var::S32 => Value::S32(s.as_bytes().to_vec()),
        Var::Io => Value::Io(ranged("I/O", 0, 255)? as u8),
        Var::P | Var::Bp | Var::Ex => {
            bail!("position variables are written through the library API, not the command line")
        }
    })
}

fn value_json(v: &Value) -> serde_json::Value {
    match v {
        Value::B(x) | Value::Io(x) => json!(x),
        Value::I(x) => json!(x),
        Value::D(x) => json!(x),
        Value::M(x) => json!(x),
        Value::R(x) => json!(x),
        Value::S(s) | Value::S32(s) => json!(String::from_utf8_lossy(s)),
        Value::P(p) => json!({"data_type": p.data_type, "figure": p.figure, "tool": p.tool,
            "user_frame": p.user_frame, "axes": p.axes}),
        Value::Bp(r) | Value::Ex(r) => json!({"data_type": r.data_type, "axes": r.axes}),
    }
}

pub(super) fn status_json(s: &Status) -> serde_json::Value {
    json!({
        "data1": s.data1, "data2": s.data2,
        "cycle": if s.step() { "step" } else if s.one_cycle() { "one-cycle" } else { "continuous" },
        "running": s.running(), "mode": if s.teach() { "teach" } else { "play" },
        "remote": s.remote(), "servo_on": s.servo_on(),
        "hold": {"pendant": s.hold_pendant(), "external": s.hold_external(), "command": s.hold_command()},
        "alarm": s.alarm(), "error": s.error(),
    })
}

pub(super) fn status_text(s: &Status) -> String {
    let flag = |b: bool, t: &str| if b { t.to_string() } else { String::new() };
    let mut parts = vec![
        if s.teach() { "teach" } else { "play" }.to_string(),
        if s.step() {
            "step"
        } else if s.one_cycle() {
            "one-cycle"
        } else {
            "continuous"
        }
        .to_string(),
        if s.servo_on() {
            "servo on"
        } else {
            "servo off"
        }
        .to_string(),
        flag(s.remote(), "command remote"),
        flag(s.running(), "RUNNING"),
        flag(s.hold_pendant(), "hold (pendant)"),
        flag(s.hold_external(), "hold (external)"),
        flag(s.hold_command(), "hold (command)"),
        flag(s.alarm(), "ALARM"),
        flag(s.error(), "ERROR"),
    ];
    parts.retain(|p| !p.is_empty());
    format!(
        "{}  (data1 {:#04x}, data2 {:#04x})",
        parts.join(", "),
        s.data1,
        s.data2
    )
}

pub(super) struct Out {
    json: bool,
}

impl Out {
    pub(super) fn emit(&self, j: serde_json::Value, text: impl FnOnce() -> String) {
        if self.json {
            println!("{j}");
        } else {
            println!("{}", text());
        }
    }
}

/// The controller address of `--robot`, or a refusal that names the flag.
pub(super) fn parse_url(url: &str) -> anyhow::Result<RobotUrl> {
    RobotUrl::parse(url).map_err(|e| anyhow::anyhow!("--robot {e}"))
}

fn wait_motion(r: &mut dyn Robot, timeout: Duration) -> anyhow::Result<()> {
    if !r.wait_idle(timeout, Duration::from_millis(20))? {
        bail!("motion still running after {:.0} s", timeout.as_secs_f64());
    }
    let s = r.status()?;
    if s.alarm() {
        let list: Vec<String> = r.alarms()?.iter().map(alarm_text).collect();
        bail!("the controller raised an alarm: {}", list.join("; "));
    }
    Ok(())
}

fn alarm_text(a: &ActiveAlarm) -> String {
    match (&a.time, &a.name, a.data) {
        (Some(t), Some(n), Some(d)) => format!("{:4} {t}  {n} (data {d})", a.code),
        _ => format!("{:4}", a.code),
    }
}

fn connect(a: &RobotArgs, timeout: Duration) -> anyhow::Result<Connection> {
    let url = match (&a.robot, &a.host) {
        (Some(url), _) => parse_url(url)?,
        (None, Some(h)) => RobotUrl {
            protocol: Protocol::Hses,
            host: h.clone(),
            port: None,
        },
        (None, None) => bail!("give --host HOST or --robot URL"),
    };
    let url = RobotUrl {
        port: url.port.or(match url.protocol {
            Protocol::Hses => Some(a.port),
            Protocol::EthernetServer => None,
        }),
        ..url
    };
    let options = ConnectOptions {
        hses: ClientConfig {
            timeout,
            busy_poll: a.busy_poll,
            ..ClientConfig::default()
        },
        file_port: a.file_port,
        es: EsConfig {
            timeout: timeout.max(Duration::from_millis(200)),
            keep_alive: -1,
        },
    };
    Ok(nx100::connect::connect(&url, &options)?)
}

pub fn run(a: RobotArgs) -> anyhow::Result<i32> {
    let out = Out { json: a.json };
    let timeout = Duration::from_millis(a.timeout_ms.max(1));
    let result = connect(&a, timeout).and_then(|mut link| execute(&mut link, a.cmd, &out));
    match result {
        Ok(()) => Ok(cellctl_runtime::exit::OK),
        Err(e) => {
            // Refusals, timeouts and bad replies are the robot link's errors (exit 3); bad
            // arguments and operations the protocol lacks are input errors (exit 1).
            let link = e.chain().any(|c| {
                c.downcast_ref::<RobotError>()
                    .is_some_and(RobotError::is_link)
                    || c.downcast_ref::<ClientError>().is_some()
                    || c.downcast_ref::<EsClientError>().is_some()
            });
            if a.json {
                println!("{}", json!({"error": format!("{e:#}")}));
            }
            eprintln!("error: {e:#}");
            Ok(if link {
                cellctl_runtime::exit::CELL_ERROR
            } else {
                cellctl_runtime::exit::INPUT_ERROR
            })
        }
    }
}

fn var_cmd(link: &mut Connection, op: VarOp, out: &Out) -> anyhow::Result<()> {
    match op {
        VarOp::Get { var, count } => {
            let (kind, n) = parse_var(&var)?;
            let values = if count == 1 {
                vec![link.robot().read_var(kind, n)?]
            } else {
                link.hses("plural variable read (var get --count)")?
                    .read_vars(kind, n, count)?
            };
            let j: Vec<_> = values.iter().map(value_json).collect();
            out.emit(if count == 1 { j[0].clone() } else { json!(j) }, || {
                values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| {
                        format!(
                            "{}{} = {}",
                            kind.letter(),
                            n as u32 + i as u32,
                            value_json(v)
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("\n")
            });
        }
        VarOp::Set { var, value } => {
            let (kind, n) = parse_var(&var)?;
            let v = parse_value(kind, &value)?;
            link.robot().write_var(n, &v)?;
            out.emit(json!({"var": var, "value": value_json(&v)}), || {
                format!("{}{n} = {}", kind.letter(), value_json(&v))
            });
        }
    };
    Ok(())
}

fn io_cmd(r: &mut dyn Robot, op: IoOp, out: &Out) -> anyhow::Result<()> {
    match op {
        IoOp::Get { byte } => {
            let v = r.read_io(byte)?;
            out.emit(json!({"byte": byte, "value": v}), || {
                format!("I/O byte {byte} = {v:#010b}")
            });
        }
        IoOp::Set { byte, value } => {
            r.write_io(byte, value)?;
            out.emit(json!({"byte": byte, "value": value}), || {
                format!("I/O byte {byte} = {value:#010b}")
            });
        }
    };
    Ok(())
}

fn move_cartesian_cmd(
    r: &mut dyn Robot,
    pose: &[f64],
    speed: f64,
    (joint, incremental): (bool, bool),
    no_wait: bool,
    out: &Out,
) -> anyhow::Result<()> {
    if joint && incremental {
        bail!("move-cartesian: --joint and --incremental cannot be combined (neither protocol has an incremental joint move)");
    }
    let pose: [f64; 6] = std::array::from_fn(|i| pose[i]);
    r.check_ready()?;
    if incremental {
        r.move_incremental(&pose, speed)?;
    } else {
        r.move_to(&pose, speed, joint)?;
    }
    if !no_wait {
        wait_motion(r, Duration::from_secs(600))?;
    }
    let (p, _) = r.tcp_mm_deg()?;
    out.emit(json!({"xyz_mm": &p[..3], "rxyz_deg": &p[3..]}), || {
        format!(
            "at X {:.3} Y {:.3} Z {:.3} mm  Rx {:.4} Ry {:.4} Rz {:.4} deg",
            p[0], p[1], p[2], p[3], p[4], p[5]
        )
    });
    Ok(())
}

fn move_pulse_cmd(
    r: &mut dyn Robot,
    pulses: &[i32],
    speed_pct: f64,
    no_wait: bool,
    out: &Out,
) -> anyhow::Result<()> {
    if !(speed_pct > 0.0 && speed_pct <= 100.0) {
        bail!("move-pulse: --speed-pct {speed_pct}: expected 0 < pct <= 100");
    }
    let pulses: [i32; 6] = std::array::from_fn(|i| pulses[i]);
    r.check_ready()?;
    r.move_pulses(&pulses, speed_pct)?;
    if !no_wait {
        wait_motion(r, Duration::from_secs(600))?;
    }
    let p = r.pulses()?;
    out.emit(json!({"pulses": p}), || format!("at pulses {p:?}"));
    Ok(())
}

fn upload_cmd(
    c: &mut Client,
    file: &std::path::Path,
    name: Option<String>,
    replace: bool,
    out: &Out,
) -> anyhow::Result<()> {
    let data = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    let name = name.unwrap_or_else(|| {
        file.file_name()
            .map(|n| n.to_string_lossy().to_ascii_uppercase())
            .unwrap_or_default()
    });
    if replace && c.files("")?.iter().any(|f| f.eq_ignore_ascii_case(&name)) {
        c.delete(&name)?;
    }
    c.upload(&name, &data)?;
    out.emit(json!({"uploaded": name, "bytes": data.len()}), || {
        format!("uploaded {name} ({} bytes)", data.len())
    });
    Ok(())
}

fn position_cmd(r: &mut dyn Robot, out: &Out) -> anyhow::Result<()> {
    let (p, tool) = r.tcp_mm_deg()?;
    let pulses = r.pulses()?;
    out.emit(
        json!({"xyz_mm": &p[..3], "rxyz_deg": &p[3..], "tool": tool, "pulses": pulses}),
        || {
            format!(
                "X {:.3} Y {:.3} Z {:.3} mm  Rx {:.4} Ry {:.4} Rz {:.4} deg  (tool {tool})\npulses {pulses:?}",
                p[0], p[1], p[2], p[3], p[4], p[5]
            )
        },
    );
    Ok(())
}

fn alarms_cmd(r: &mut dyn Robot, out: &Out) -> anyhow::Result<()> {
    let alarms = r.alarms()?;
    let j: Vec<_> = alarms
        .iter()
        .map(|a| json!({"code": a.code, "data": a.data, "type": a.data_type, "time": a.time, "name": a.name}))
        .collect();
    out.emit(json!(j), || {
        if alarms.is_empty() {
            "no alarm".into()
        } else {
            alarms.iter().map(alarm_text).collect::<Vec<_>>().join("\n")
        }
    });
    Ok(())
}

fn start_cmd(
    r: &mut dyn Robot,
    job: &str,
    wait_timeout_s: Option<f64>,
    out: &Out,
) -> anyhow::Result<()> {
    let wait = wait_timeout_s.is_some();
    r.start_job(job)?;
    if let Some(t) = wait_timeout_s {
        wait_motion(r, Duration::from_secs_f64(t.max(0.1)))?;
    }
    let j = r.job()?;
    let stem = job_stem(job);
    out.emit(
        json!({"job": stem, "finished": wait, "line": j.line, "step": j.step}),
        || {
            if wait {
                format!("{stem} finished")
            } else {
                format!("{stem} started")
            }
        },
    );
    Ok(())
}

fn bench_cmd(r: &mut dyn Robot, requests: usize, out: &Out) -> anyhow::Result<()> {
    if requests == 0 {
        bail!("bench --requests 0: expected at least 1");
    }
    let b = r.bench(requests)?;
    out.emit(
        json!({"command": b.command, "requests": b.requests, "p50_us": b.p50_us, "p99_us": b.p99_us,
               "max_us": b.max_us, "rate_per_s": b.rate_per_s, "retries": b.retries,
               "reconnects": b.reconnects}),
        || format!(
            "{} {} round trips: p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; {:.0} requests/s sustained ({} retries, {} reconnects)",
            b.requests, b.command, b.p50_us, b.p99_us, b.max_us, b.rate_per_s, b.retries, b.reconnects
        ),
    );
    Ok(())
}

fn print_status(r: &mut dyn Robot, out: &Out) -> anyhow::Result<()> {
    let s = r.status()?;
    out.emit(status_json(&s), || status_text(&s));
    Ok(())
}

fn download_cmd(
    link: &mut Connection,
    name: &str,
    path: Option<PathBuf>,
    out: &Out,
) -> anyhow::Result<()> {
    let data = link
        .hses("download (the Ethernet Server has no file transfer)")?
        .download(name)?;
    let path = path.unwrap_or_else(|| PathBuf::from(name));
    std::fs::write(&path, &data).with_context(|| format!("writing {}", path.display()))?;
    out.emit(
        json!({"downloaded": name, "bytes": data.len(), "path": path}),
        || format!("{name}: {} bytes → {}", data.len(), path.display()),
    );
    Ok(())
}

fn job_cmd(r: &mut dyn Robot, out: &Out) -> anyhow::Result<()> {
    let j = r.job()?;
    out.emit(
        json!({"name": j.name, "line": j.line, "step": j.step, "speed_override_pct": j.speed_override_pct}),
        || {
            let o = j
                .speed_override_pct
                .map_or(String::new(), |o| format!(" override {o:.2} %"));
            format!("{} line {} step {}{o}", j.name, j.line, j.step)
        },
    );
    Ok(())
}

fn execute(link: &mut Connection, cmd: RobotCmd, out: &Out) -> anyhow::Result<()> {
    match cmd {
        RobotCmd::Status => print_status(link.robot(), out)?,
        RobotCmd::Position => position_cmd(link.robot(), out)?,
        RobotCmd::Servo { state } => {
            link.robot().servo(matches!(state, OnOff::On))?;
            print_status(link.robot(), out)?;
        }
        RobotCmd::Hold { state } => {
            link.robot().hold(matches!(state, OnOff::On))?;
            print_status(link.robot(), out)?;
        }
        RobotCmd::Reset => {
            link.robot().reset()?;
            print_status(link.robot(), out)?;
        }
        RobotCmd::Alarms => alarms_cmd(link.robot(), out)?,
        RobotCmd::Var { op } => var_cmd(link, op, out)?,
        RobotCmd::Io { op } => io_cmd(link.robot(), op, out)?,
        RobotCmd::MoveCartesian {
            pose,
            speed,
            joint,
            incremental,
            no_wait,
        } => move_cartesian_cmd(link.robot(), &pose, speed, (joint, incremental), no_wait, out)?,
        RobotCmd::MovePulse {
            pulses,
            speed_pct,
            no_wait,
        } => move_pulse_cmd(link.robot(), &pulses, speed_pct, no_wait, out)?,
        RobotCmd::Files { pattern } => {
            let names = link
                .hses("file listing (the Ethernet Server has no file transfer; RJDIR lists jobs)")?
                .files(pattern.as_deref().unwrap_or(""))?;
            out.emit(json!(names), || names.join("\n"));
        }
        RobotCmd::Upload {
            file,
            name,
            replace,
        } => upload_cmd(
            link.hses("upload (the Ethernet Server has no file transfer: load jobs from the pendant's card or by FTP)")?,
            &file,
            name,
            replace,
            out,
        )?,
        RobotCmd::Download { name, out: path } => download_cmd(link, &name, path, out)?,
        RobotCmd::Delete { name } => {
            match link {
                Connection::Hses(c) => c.delete(&name)?,
                // The Ethernet Server deletes jobs only (DELETE), not arbitrary files.
                Connection::Es(c) => Robot::delete_job(c, &name)?,
            }
            out.emit(json!({"deleted": name}), || format!("deleted {name}"));
        }
        RobotCmd::Start {
            job,
            wait,
            wait_timeout_s,
        } => start_cmd(link.robot(), &job, wait.then_some(wait_timeout_s), out)?,
        RobotCmd::Cycle { mode } => {
            link.robot().cycle(match mode {
                CycleArg::Step => Cycle::Step,
                CycleArg::Once => Cycle::OneCycle,
                CycleArg::Continuous => Cycle::Continuous,
            })?;
            print_status(link.robot(), out)?;
        }
        RobotCmd::Job => job_cmd(link.robot(), out)?,
        RobotCmd::Bench { requests } => bench_cmd(link.robot(), requests, out)?,
        RobotCmd::Info => {
            let c = link.hses("system information")?;
            let i = c.system_info(11)?;
            let t = c.management_time(1)?;
            out.emit(
                json!({"version": i.version, "model": i.model, "parameter_version": i.parameter_version,
                       "power_on_since": t.start, "power_on_elapsed": t.elapsed}),
                || format!("{} {} (parameters {}), powered on since {} ({})", i.model, i.version, i.parameter_version, t.start, t.elapsed),
            );
        }
    }
    Ok(())
}
