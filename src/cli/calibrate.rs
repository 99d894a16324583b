//! `cellctl calibrate tool`: the tool's compliance from a slow press onto a rigid surface.

use std::path::PathBuf;

use clap::{Args, Subcommand};

#[derive(Debug, Subcommand)]
pub enum CalibrateCmd {
    /// Press the held part slowly (1 mm/s) onto a rigid surface, fit the series stiffness, the free
    /// stroke and the bottomed stiffness, and write the stiffness into a loop configuration
    /// (`approach.tool_stiffness_n_per_m`). On the simulated cell by default; with `--robot` and
    /// `--sensor` on a live cell, from where the robot stands (the part held a few millimetres
    /// above the surface), back there after the press.
    Tool(ToolArgs),
}

#[derive(Debug, Args)]
pub struct ToolArgs {
    /// Press on a live cell: the robot controller, HOST[:PORT] or hses://HOST[:PORT] (HSES), or
    /// es://HOST[:PORT] (the Ethernet Server).
    #[arg(long, requires = "sensor", conflicts_with_all = ["bellows_stiffness", "stroke_mm"])]
    robot: Option<String>,
    /// HSES file-control port (with `--robot`).
    #[arg(long, default_value_t = nx100::hses::client::FILE_PORT)]
    file_port: u16,
    /// The F/T stream's iceoryx2 service (with `--robot`).
    #[arg(long, requires = "robot")]
    sensor: Option<String>,
    /// How the live robot takes moves: `stream` (each replaces the one in progress, as the
    /// project's emulator) or `wait` (one at a time, each step of the press after the previous
    /// move ended: slower, every sample at rest).
    #[arg(long, default_value = "wait", value_parser = ["stream", "wait"])]
    link: String,
    /// Reply timeout of the robot controller (ms).
    #[arg(long, default_value_t = 500)]
    timeout_ms: u64,
    /// The cell's loop configuration (TOML), for its I/O wiring (`io`: where the vacuum valve is);
    /// the shipped tuned configuration's without it.
    #[arg(long, requires = "robot")]
    config: Option<PathBuf>,
    /// The simulated bellows' stiffness (N/m); default: the plant's.
    #[arg(long)]
    bellows_stiffness: Option<f64>,
    /// The simulated bellows' stroke (mm); default: the plant's.
    #[arg(long)]
    stroke_mm: Option<f64>,
    /// Write the loop configuration (TOML) with the measured tool stiffness here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(c: CalibrateCmd) -> anyhow::Result<i32> {
    let CalibrateCmd::Tool(a) = c;
    let mut b = cellsim::Bellows::default();
    if let Some(k) = a.bellows_stiffness {
        if !(k.is_finite() && k > 0.0) {
            anyhow::bail!("--bellows-stiffness {k}: expected a finite stiffness > 0 N/m");
        }
        b.stiffness_n_per_m = k;
    }
    if let Some(s) = a.stroke_mm {
        if !(s.is_finite() && s > 0.0) {
            anyhow::bail!("--stroke-mm {s}: expected a finite stroke > 0 mm");
        }
        b.stroke_m = s * 1e-3;
    }
    let c = match &a.robot {
        Some(url) => live(&a, url)?,
        None => cellctl_lab::calibrate::calibrate_simulated(Some(b))?,
    };
    if let Some(path) = &a.out {
        let text = format!(
            "# Written by `cellctl calibrate tool`: a 1 mm/s press onto a rigid surface.\n\
             # Free stroke {} mm, bottomed stiffness {} N/m, fit RMS residual {:.3} N.\n\
             [approach]\ntool_stiffness_n_per_m = {:.1}\n",
            c.stroke_mm
                .map_or("not reached".into(), |s| format!("{s:.2}")),
            c.bottomed_stiffness_n_per_m
                .map_or("not reached".into(), |k| format!("{k:.3e}")),
            c.rms_residual_n,
            c.stiffness_n_per_m
        );
        std::fs::write(path, text).map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot write the loop configuration: {e}",
                path.display()
            )
        })?;
        // The file is a loop configuration the other commands accept.
        cellctl_runtime::config::LoopConfig::load(
            Some(path),
            cellctl_runtime::config::Shipped::Default,
        )?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&c)?);
    } else {
        println!(
            "tool stiffness {:.1} N/m · free stroke {} · bottomed {} · {} samples, peak {:.1} N, residual {:.3} N",
            c.stiffness_n_per_m,
            c.stroke_mm.map_or("not reached".into(), |s| format!("{s:.2} mm")),
            c.bottomed_stiffness_n_per_m
                .map_or("not reached".into(), |k| format!("{k:.3e} N/m")),
            c.samples,
            c.peak_force_n,
            c.rms_residual_n
        );
        if let Some(p) = &a.out {
            println!("wrote {}", p.display());
        }
    }
    Ok(0)
}

/// The press on the live cell at `url`.
fn live(a: &ToolArgs, url: &str) -> anyhow::Result<cellctl_lab::calibrate::ToolCalibration> {
    let timeout = std::time::Duration::from_millis(a.timeout_ms.max(1));
    // The cell's wiring, checked before anything connects.
    let io = cellctl_runtime::config::LoopConfig::load(
        a.config.as_deref(),
        cellctl_runtime::config::Shipped::Tuned,
    )?
    .io;
    let url = super::robot::parse_url(url)?;
    let options = cellctl_live::run::live_options(timeout, a.file_port);
    let robot = cellctl_live::run::into_link(cellctl_live::run::connect_ready(&url, &options)?);
    let link = match a.link.as_str() {
        "stream" => cellctl_live::livecell::STREAMING_LINK,
        _ => cellctl_runtime::cell::LinkInfo::UNKNOWN,
    };
    let stop = cellctl_live::signals::StopFlag::on_signals()?;
    let sensor = a.sensor.as_deref().unwrap_or_default();
    let mut cell = cellctl_live::run::press_cell(robot, sensor, link, io, 50.0, stop)?;
    // One command every 20 ms: 0.02 mm steps at 1 mm/s.
    let press = cellctl_lab::calibrate::Press::default();
    Ok(cellctl_lab::calibrate::calibrate_cell(
        &mut cell, 0.001, 20, &press,
    )?)
}
