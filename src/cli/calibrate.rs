//! `cellctl calibrate tool`: the tool's compliance from a slow press onto a rigid surface.

use std::path::PathBuf;

use clap::{Args, Subcommand};

#[derive(Debug, Subcommand)]
pub enum CalibrateCmd {
    /// Press the held part slowly onto a rigid surface on the simulated cell, fit the series
    /// stiffness, the free stroke and the bottomed stiffness, and write the stiffness into a loop
    /// configuration (`approach.tool_stiffness_n_per_m`). A live cell is not wired to it yet.
    Tool(ToolArgs),
}

#[derive(Debug, Args)]
pub struct ToolArgs {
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
    let c = cellctl_lab::calibrate::calibrate_simulated(Some(b))?;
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
