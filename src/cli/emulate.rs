//! `cellctl emulate`: an emulated HSES controller on loopback (by default) that real clients drive.

use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use cadpath::arm::ArmRobot;
use cellctl_runtime::config::{Io, LoopConfig, Shipped};
use clap::{Args, ValueEnum};
use nx100::emulator::server::{Emulator, Faults, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, Family, PointRobot, RobotModel};

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FamilyArg {
    Dx100,
    Dx200,
}

#[derive(Debug, Args)]
pub struct EmulateArgs {
    /// Address to bind. HSES has no authentication: anything but loopback must be explicit and
    /// is warned about.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Robot-control port (0 = any free port; the chosen ports are printed).
    #[arg(long, default_value_t = 10040)]
    port: u16,
    /// File-control port (0 = any free port).
    #[arg(long, default_value_t = 10041)]
    file_port: u16,
    /// The robot behind the controller: `point` (a Cartesian point), `hp6` (the shipped HP6
    /// kinematics) or a URDF file of an ortho-parallel 6R arm.
    #[arg(long, default_value = "hp6")]
    robot: String,
    /// Controller family (DX100: no 32-byte S variables).
    #[arg(long, value_enum, default_value_t = FamilyArg::Dx200)]
    family: FamilyArg,
    /// Start in teach mode (default: play, as left in remote playback).
    #[arg(long)]
    teach: bool,
    /// Start with command remote off.
    #[arg(long)]
    remote_off: bool,
    /// Start with the servo on.
    #[arg(long)]
    servo_on: bool,
    /// Start with a command hold.
    #[arg(long)]
    hold: bool,
    /// Start with this alarm active.
    #[arg(long)]
    alarm: Option<u32>,
    /// Safety circuit open: servo on is refused (3450).
    #[arg(long)]
    estop: bool,
    /// Bare status bytes 0x08/0x09/0x28 instead of 0x1F + A000/A002/A001.
    #[arg(long)]
    strict: bool,
    /// Refuse B/I/register/I/O writes whose size is not the natural one (B003).
    #[arg(long)]
    strict_sizes: bool,
    /// Refuse a load over an existing job (E28C) instead of overwriting it.
    #[arg(long)]
    strict_overwrite: bool,
    /// The controller's move semantics, stated so a client's choice is testable: `replace` (a
    /// move sent while one runs replaces its target, the default) or `wait` (it is refused with
    /// 2010 "running": move-and-wait).
    #[arg(long, default_value = "replace", value_parser = ["replace", "wait"])]
    moves: String,
    /// Number a one-block list or file 0x8000_0000 instead of 0x8000_0001, as some controller
    /// emulators do (clients must take bit 31 as the end).
    #[arg(long)]
    one_block_zero: bool,
    /// Protocols served: `hses` (UDP), `es` (the NX100's Ethernet Server, TCP) or `both`; one
    /// controller state behind them.
    #[arg(long, default_value = "hses", value_parser = ["hses", "es", "both"])]
    protocol: String,
    /// Ethernet Server port (a controller uses 80, which needs privileges; 0 = any free port).
    #[arg(long, default_value_t = nx100::es::client::EMULATOR_PORT)]
    es_port: u16,
    /// Product letters of the Ethernet Server banner.
    #[arg(long, default_value = "NX", value_parser = ["NX", "DX", "YR"])]
    es_product: String,
    /// Processing time of every Ethernet Server command before its answer (ms; 0 allowed). The
    /// `OK:` line goes out at once and the answer as its own segment after this time; default:
    /// each command's own (reads 10 ms, settings and I/O 20 ms, motion and START 30 ms).
    #[arg(long)]
    es_delay_ms: Option<u64>,
    /// Write each Ethernet Server answer in pieces of this many bytes (partial writes; 0 = whole).
    #[arg(long, default_value_t = 0)]
    es_chunk: usize,
    /// Percentage of Ethernet Server commands after which the connection is closed instead of
    /// answered (the command has run; seeded by --seed).
    #[arg(long, default_value_t = 0.0)]
    es_close_pct: f64,
    /// A tool file, `N=X,Y,Z,RX,RY,RZ` (the TCP in the flange frame, mm and degrees), as
    /// `cellctl plan` prints it; repeat for more tools. Without one, tool N is the bare flange.
    #[arg(long = "tool", value_parser = parse_tool)]
    tools: Vec<(u8, [f64; 6])>,
    /// Let HSES write general inputs (so job WAITs can be satisfied in tests).
    #[arg(long)]
    writable_inputs: bool,
    /// Load every `*.JBI` in this directory at start (checked as an HSES load would be).
    #[arg(long)]
    jobs: Option<PathBuf>,
    /// Fault injection: percentage of replies dropped.
    #[arg(long, default_value_t = 0.0)]
    drop_pct: f64,
    /// Fault injection: percentage of replies sent twice.
    #[arg(long, default_value_t = 0.0)]
    duplicate_pct: f64,
    /// Fault injection: percentage of replies held back and sent after the next one.
    #[arg(long, default_value_t = 0.0)]
    reorder_pct: f64,
    /// Fault injection: delay before every reply (ms).
    #[arg(long, default_value_t = 0)]
    delay_ms: u64,
    /// Seed of the fault generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulated seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0)]
    time_scale: f64,
    /// Put the rapier plant of this scenario behind the controller (a full virtual cell):
    /// moves drive the plant's TCP, the vacuum is wired as the loop configuration's `io` says
    /// (`--config`; by default network input byte 2701 bit 0), and the raw F/T of every physics
    /// step is published on `cellctl/plant/<--plant-name>` for `cellctl sensor --source sim`.
    #[arg(long, value_parser = crate::cli::named::<cellctl_lab::scenarios::Scenario>())]
    plant: Option<cellctl_lab::scenarios::Scenario>,
    /// Build the plant's scene from this cell file (as `cellctl run --plan` plans it).
    #[arg(long, requires = "plant")]
    plant_cell: Option<PathBuf>,
    /// Name of the plant's raw-sensor service.
    #[arg(long, default_value = "default")]
    plant_name: String,
    /// The robot link the plant's servo behaves as: a streaming profile sets its delay,
    /// interpolation cycle and lag; `hses-step` also makes the controller refuse a move while one
    /// runs (as `--moves wait`).
    #[arg(long, requires = "plant", value_parser = crate::cli::named::<cellctl_lab::link::LinkProfile>())]
    link: Option<cellctl_lab::link::LinkProfile>,
    /// Environment stiffness of the plant scenario (N/m; default: the scenario's).
    #[arg(long)]
    stiffness: Option<f64>,
    /// Seed of the plant's sensor noise.
    #[arg(long, default_value_t = 1)]
    plant_seed: u64,
    /// The plant's contact surface is this much higher than the CAD says (mm; `--plant contact`):
    /// more than the approach's band, and the transfer meets it.
    #[arg(
        long,
        requires = "plant",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    cad_error_mm: f64,
    /// The loop configuration (TOML) the cell runs with: the plant's vacuum is wired where its
    /// `io` section says, as `cellctl run --config` drives it.
    #[arg(long, requires = "plant")]
    config: Option<PathBuf>,
    /// Stop after this many seconds (default: run until killed).
    #[arg(long)]
    duration_s: Option<f64>,
    /// Serve the HSES robot port by polling instead of sleeping in `recv` (lower latency; the
    /// receiving thread spins a core).
    #[arg(long)]
    busy_poll: bool,
}

fn parse_tool(s: &str) -> Result<(u8, [f64; 6]), String> {
    let bad = || format!("`{s}`: expected N=X,Y,Z,RX,RY,RZ with N 0-63 (mm, degrees)");
    let (n, v) = s.split_once('=').ok_or_else(bad)?;
    let n: u8 = n.trim().parse().ok().filter(|n| *n <= 63).ok_or_else(bad)?;
    let v: Vec<f64> = v
        .split(',')
        .map(|x| x.trim().parse::<f64>().ok().filter(|f| f.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    let v: [f64; 6] = v.try_into().map_err(|_| bad())?;
    Ok((n, v))
}

fn robot_model(spec: &str) -> anyhow::Result<Box<dyn RobotModel>> {
    Ok(match spec {
        "point" => Box::new(PointRobot::new([400.0, 0.0, 300.0, 180.0, 0.0, 0.0])),
        "hp6" => Box::new(ArmRobot::new(cadpath::hp6()?, [0.0; 6])),
        path => {
            let text =
                std::fs::read_to_string(path).with_context(|| format!("reading robot {path}"))?;
            let robot = cadpath::Robot::from_urdf_str(&text, path, None)?;
            Box::new(ArmRobot::new(
                cadpath::Kinematics::from_urdf(robot)?,
                [0.0; 6],
            ))
        }
    })
}

/// The controller's state at start and its strictness, from the arguments.
fn emulator_config(a: &EmulateArgs) -> EmulatorConfig {
    EmulatorConfig {
        family: match a.family {
            FamilyArg::Dx100 => Family::Dx100,
            FamilyArg::Dx200 => Family::Dx200,
        },
        teach: a.teach,
        remote: !a.remote_off,
        servo: a.servo_on,
        hold: a.hold,
        alarm: a.alarm,
        estop: a.estop,
        strict_status: a.strict,
        strict_sizes: a.strict_sizes,
        strict_overwrite: a.strict_overwrite,
        refuse_move_while_moving: a.moves == "wait"
            || a.link == Some(cellctl_lab::link::LinkProfile::HsesStep),
        one_block_as_zero: a.one_block_zero,
        tools: a.tools.iter().copied().collect(),
        writable_inputs: a.writable_inputs,
        start_unix_s: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0),
        ..EmulatorConfig::default()
    }
}

/// Where to listen, the protocols, timing and fault injection, from the arguments.
fn server_config(a: &EmulateArgs) -> ServerConfig {
    ServerConfig {
        robot: SocketAddr::new(a.bind, a.port),
        file: SocketAddr::new(a.bind, a.file_port),
        faults: Faults {
            drop_pct: a.drop_pct,
            duplicate_pct: a.duplicate_pct,
            reorder_pct: a.reorder_pct,
            delay_ms: a.delay_ms,
            seed: a.seed,
        },
        // The plant publishes its sensor as it steps: tick at 1 kHz so samples arrive in small
        // bursts (8 per tick) rather than 16.
        tick: if a.plant.is_some() {
            Duration::from_millis(1)
        } else {
            Duration::from_millis(2)
        },
        time_scale: a.time_scale,
        es: (a.protocol != "hses").then(|| SocketAddr::new(a.bind, a.es_port)),
        es_product: match a.es_product.as_str() {
            "DX" => "DX",
            "YR" => "YR",
            _ => "NX",
        },
        es_delay: a.es_delay_ms.map(Duration::from_millis),
        es_chunk: a.es_chunk,
        es_close_pct: a.es_close_pct,
        busy_poll: a.busy_poll,
    }
}

/// The rapier plant of `scenario` as the controller's robot, its raw F/T published on the live
/// stream's plant service.
fn plant_robot(
    scenario: cellctl_lab::experiment::Scenario,
    a: &EmulateArgs,
    io: Io,
) -> anyhow::Result<Box<dyn RobotModel>> {
    let service = cellctl_live::source::plant_service(&a.plant_name);
    let mut stream = cellctl_live::stream::FtPublisher::new(&service)?;
    let publisher: cellctl_lab::plantrobot::RawPublisher = Box::new(move |t_ns, wrench| {
        stream
            .publish(t_ns, wrench, 0)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    Ok(Box::new(
        cellctl_lab::plantrobot::for_scenario(
            scenario,
            a.plant_cell.as_deref(),
            a.stiffness,
            a.plant_seed,
            Some(publisher),
            a.link.unwrap_or_default(),
            a.cad_error_mm,
        )?
        .with_io(io),
    ))
}

pub fn run(a: EmulateArgs) -> anyhow::Result<i32> {
    for (name, v) in [
        ("--drop-pct", a.drop_pct),
        ("--duplicate-pct", a.duplicate_pct),
        ("--reorder-pct", a.reorder_pct),
        ("--es-close-pct", a.es_close_pct),
    ] {
        if !(0.0..=100.0).contains(&v) {
            bail!("{name} {v}: expected 0..=100");
        }
    }
    if a.cad_error_mm != 0.0 && a.plant != Some(cellctl_lab::experiment::Scenario::Contact) {
        bail!(
            "--cad-error-mm {}: only the `contact` plant has a surface the CAD misplaces (give --plant contact)",
            a.cad_error_mm
        );
    }
    if !a.cad_error_mm.is_finite() {
        bail!(
            "--cad-error-mm {}: expected a finite height (mm)",
            a.cad_error_mm
        );
    }
    if !(a.time_scale.is_finite() && a.time_scale > 0.0) {
        bail!("--time-scale {}: expected > 0", a.time_scale);
    }
    if !a.bind.is_loopback() {
        eprintln!(
            "warning: binding {} — HSES has no authentication; anyone who can reach this address can \
             move the emulated robot and change its files",
            a.bind
        );
    }
    let cfg = emulator_config(&a);
    // The cell's wiring, checked before anything is served.
    let io = LoopConfig::load(a.config.as_deref(), Shipped::Tuned)?.io;
    let robot: Box<dyn RobotModel> = match a.plant {
        Some(scenario) => plant_robot(scenario, &a, io)?,
        None => robot_model(&a.robot)?,
    };
    let described = robot.describe();
    let mut ctl = Controller::new(cfg, robot);
    if a.plant.is_some() {
        // The scenario's cup hangs under the suction cup at the start: the valve is on.
        ctl.set_io(io.vacuum_byte, io.vacuum_value(true));
    }
    if let Some(dir) = &a.jobs {
        ctl.install_jobs_dir(dir).map_err(anyhow::Error::msg)?;
    }
    let server = server_config(&a);
    let emu = Emulator::spawn(ctl, server.clone()).with_context(|| {
        format!(
            "binding {} and {} (is another emulator running? use --port 0 --file-port 0)",
            server.robot, server.file
        )
    })?;
    // One parseable line first: scripts and tests read the ports from it.
    println!(
        "{}",
        nx100::emulator::server::banner(emu.robot_addr, emu.file_addr, &described)
            + &emu
                .es_addr
                .map_or(String::new(), |a| format!(" es-server {a}"))
    );
    if server.faults.any() {
        println!("fault injection: {:?}", server.faults);
    }
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let start = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(100));
        if a.duration_s
            .is_some_and(|d| start.elapsed().as_secs_f64() >= d)
        {
            break;
        }
    }
    let counters = emu.controller().counters;
    let slipped = emu.slipped();
    emu.shutdown();
    if !slipped.is_zero() {
        // The model ran slower than real time (a busy host): say so, the robot's clock lagged.
        println!(
            "the model fell behind real time: {:.3} s of wall time not simulated",
            slipped.as_secs_f64()
        );
    }
    println!(
        "served {} requests ({} refused, {} dropped), {} files loaded, {} jobs finished",
        counters.ok + counters.refused,
        counters.refused,
        counters.dropped,
        counters.loads,
        counters.jobs_finished
    );
    Ok(cellctl_runtime::exit::OK)
}
