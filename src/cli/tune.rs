//! `cellctl tune`: the documented gain sweep; writes a loop configuration with the winners.

use std::path::PathBuf;

use anyhow::Context;
use cellctl_lab::experiment::{ExperimentSpec, Scenario};
use cellctl_lab::tune::{best, factors, sweep, SweepPoint};
use cellctl_runtime::config::ControllerKind;
use clap::Args;

#[derive(Debug, Args)]
pub struct TuneArgs {
    /// Scenario to tune on.
    #[arg(long, value_parser = crate::cli::named::<Scenario>(), default_value_t = Scenario::Hammer)]
    scenario: Scenario,
    /// Grid points per gain (n × n runs per controller).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(2..=15))]
    grid: u32,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Starting configuration (TOML); the grid spans ×1/4 … ×4 around its gains.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Write the tuned configuration here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn table(controller: &str, points: &[SweepPoint]) -> String {
    let mut s = format!("\n{controller}: K_P × K_I grid, cost J (lower is better)\n\n| K_P | K_I | J | overshoot % | settling s | RMS N | faults |\n|---|---|---|---|---|---|---|\n");
    for p in points {
        s.push_str(&format!(
            "| {:.4} | {:.5} | {:.3} | {} | {} | {} | {} |\n",
            p.kp,
            p.ki,
            p.cost,
            p.overshoot_pct.map_or("—".into(), |v| format!("{v:.1}")),
            p.settling_time_s.map_or("—".into(), |v| format!("{v:.3}")),
            p.rms_error_n.map_or("—".into(), |v| format!("{v:.3}")),
            p.faults.join(",")
        ));
    }
    s
}

pub fn run(a: TuneArgs) -> anyhow::Result<i32> {
    let mut cfg = cellctl_runtime::config::LoopConfig::load(
        a.config.as_deref(),
        cellctl_runtime::config::Shipped::Default,
    )?;
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mut report = serde_json::Map::new();
    let mut md = format!(
        "# Gain sweep on `{}` (grid factors {:?})\n",
        a.scenario.name(),
        factors(a.grid as usize)
            .iter()
            .map(|f| (f * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    for controller in [ControllerKind::FuzzyPi, ControllerKind::Pi] {
        let mut spec = ExperimentSpec::new(a.scenario, controller);
        spec.config = cfg.clone();
        let bar = indicatif::ProgressBar::new_spinner().with_message(format!(
            "sweeping {} ({}×{} runs)",
            controller.name(),
            a.grid,
            a.grid
        ));
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        let points = sweep(&spec, a.grid as usize, threads)?;
        bar.finish_and_clear();
        let Some(b) = best(&points).cloned() else {
            anyhow::bail!("empty sweep");
        };
        let g = match controller {
            ControllerKind::FuzzyPi => &mut cfg.controller.fuzzy_pi.force,
            ControllerKind::Pi => &mut cfg.controller.pi.force,
        };
        g.kp = b.kp;
        g.ki = b.ki;
        md.push_str(&table(controller.name(), &points));
        md.push_str(&format!(
            "\nbest {}: K_P = {}, K_I = {}, J = {:.3}\n",
            controller.name(),
            b.kp,
            b.ki,
            b.cost
        ));
        report.insert(
            controller.name().into(),
            serde_json::json!({ "best": b, "points": points }),
        );
    }
    if let Some(out) = &a.out {
        let text = format!(
            "# Written by `cellctl tune --scenario {} --grid {}`: the force gains are the sweep's winners.\n{}",
            a.scenario.name(),
            a.grid,
            cfg.to_toml()?
        );
        std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))?;
    }
    if a.json {
        println!("{}", serde_json::Value::Object(report));
    } else {
        print!("{md}");
        if let Some(out) = &a.out {
            println!("\nwrote {}", out.display());
        }
    }
    Ok(cellctl_runtime::exit::OK)
}
