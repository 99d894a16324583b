//! `cellctl paper`: the paper's Figs. 8 and 9 — both controllers on the hammer scenario.

use std::path::{Path, PathBuf};

use anyhow::Context;
use cellctl::config::{ControllerKind, LoopConfig};
use cellctl::experiment::{run_experiment, ExperimentResult, ExperimentSpec, Scenario};
use cellctl::metrics::LogSeries;
use cellctl::plot::time_series;
use cellctl::report::wrench_panels;
use clap::Args;

use super::experiment::load_config;

/// The tuned gains shipped with the project (written by `cellctl tune`, see the file's header).
pub const TUNED: &str = include_str!("../../examples/tuned.toml");

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output directory.
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
    /// Loop configuration; default: the shipped `examples/tuned.toml`.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Environment stiffness of the hammer (N/m); default: the scenario's.
    #[arg(long)]
    pub stiffness: Option<f64>,
    /// Sensor noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Both runs and the files written.
pub struct PaperRun {
    pub results: Vec<ExperimentResult>,
    pub table_md: String,
    pub files: Vec<PathBuf>,
}

fn from_contact(s: &LogSeries) -> LogSeries {
    let t0 = s.contact_time_s.map_or(0.0, |t| t - 0.3);
    let keep: Vec<usize> = (0..s.t.len()).filter(|&i| s.t[i] >= t0).collect();
    LogSeries {
        t: keep.iter().map(|&i| s.t[i]).collect(),
        wrench: keep.iter().map(|&i| s.wrench[i]).collect(),
        correction: keep.iter().map(|&i| s.correction[i]).collect(),
        ..s.clone()
    }
}

pub fn comparison_table(results: &[ExperimentResult]) -> String {
    let mut md = String::from(
        "| controller | k N/m | peak Fz N | overshoot % | settling s | steady-state error N | RMS error N | IAE N·s | max correction mm | faults |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let a = r.axes.first();
        let f = |v: Option<f64>, p: usize| v.map_or("—".into(), |x| format!("{x:.p$}"));
        md.push_str(&format!(
            "| {} | {:.0} | {:.2} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.controller,
            r.stiffness_n_per_m,
            r.peak_force_n,
            f(r.overshoot_pct, 1),
            f(r.settling_time_s, 3),
            f(r.steady_state_error_n, 3),
            f(r.rms_error_n, 3),
            f(a.map(|a| a.iae), 3),
            f(a.map(|a| a.max_correction), 3),
            if r.faults.is_empty() {
                "none".into()
            } else {
                r.faults.join(", ")
            }
        ));
    }
    md
}

pub fn config_or_tuned(path: Option<&PathBuf>) -> anyhow::Result<LoopConfig> {
    match path {
        Some(_) => load_config(path),
        None => Ok(LoopConfig::from_toml(
            TUNED,
            "examples/tuned.toml (built in)",
        )?),
    }
}

pub fn run_paper(
    out: &Path,
    cfg: &LoopConfig,
    stiffness: Option<f64>,
    seed: u64,
) -> anyhow::Result<PaperRun> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut results = Vec::new();
    let mut files = Vec::new();
    for (controller, fig) in [
        (ControllerKind::FuzzyPi, "fig8_fuzzy_pi"),
        (ControllerKind::Pi, "fig9_pi"),
    ] {
        let mut spec = ExperimentSpec::new(Scenario::Hammer, controller);
        spec.config = cfg.clone();
        spec.stiffness_n_per_m = stiffness;
        spec.seed = seed;
        let log = out.join(format!("hammer-{}.mcap", controller.name()));
        let r = run_experiment(&spec, Some(&log))?;
        let png = out.join(format!("{fig}.png"));
        let title = format!(
            "{}: cup meets the hammer (k = {:.0} N/m), contact wrench",
            controller.name(),
            r.stiffness_n_per_m
        );
        time_series(
            &png,
            &title,
            &wrench_panels(&[(controller.name(), &from_contact(&r.series))]),
            2,
        )?;
        files.push(log);
        files.push(png);
        results.push(r);
    }
    let overlay = out.join("fz_comparison.png");
    let (a, b) = (
        from_contact(&results[0].series),
        from_contact(&results[1].series),
    );
    let panels = wrench_panels(&[("fuzzy-pi", &a), ("pi", &b)]);
    time_series(
        &overlay,
        "Fz after contact: fuzzy-PI vs PI",
        &panels[2..3],
        1,
    )?;
    files.push(overlay);
    let mut table_md = comparison_table(&results);
    // Robustness: the same (tuned) gains on hammers of other stiffness — the paper's point is that a
    // fixed-gain controller meets environments it was not tuned for.
    let mut sweep = Vec::new();
    let ks = [1e3, 3e3, 1e4, 2e4, 1e5, 3e5];
    let specs: Vec<ExperimentSpec> = ks
        .iter()
        .flat_map(|&k| {
            [ControllerKind::FuzzyPi, ControllerKind::Pi].map(|c| {
                let mut s = ExperimentSpec::new(Scenario::Hammer, c);
                s.config = cfg.clone();
                s.stiffness_n_per_m = Some(k);
                s.seed = seed;
                s
            })
        })
        .collect();
    let bar = indicatif::ProgressBar::new(specs.len() as u64).with_message("stiffness sweep");
    let done: Vec<anyhow::Result<ExperimentResult>> = std::thread::scope(|scope| {
        let handles: Vec<_> = specs
            .chunks(specs.len().div_ceil(2))
            .map(|chunk| {
                let bar = bar.clone();
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|s| {
                            let r = run_experiment(s, None).map_err(anyhow::Error::from);
                            bar.inc(1);
                            r
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec![Err(anyhow::anyhow!("sweep thread panicked"))])
            })
            .collect()
    });
    bar.finish_and_clear();
    for r in done {
        sweep.push(r?);
    }
    table_md.push_str("\nSame gains, other hammer stiffness (robustness):\n\n");
    table_md.push_str(&comparison_table(&sweep));
    let md_path = out.join("comparison.md");
    std::fs::write(
        &md_path,
        format!("# Hammer scenario: fuzzy-PI vs PI\n\nsetpoint Fz = 5 N (pressing down), seed {seed}\n\n{table_md}"),
    )
    .with_context(|| format!("writing {}", md_path.display()))?;
    files.push(md_path);
    Ok(PaperRun {
        results,
        table_md,
        files,
    })
}

pub fn run(a: PaperArgs) -> anyhow::Result<i32> {
    let cfg = config_or_tuned(a.config.as_ref())?;
    let p = run_paper(&a.out, &cfg, a.stiffness, a.seed)?;
    print!("{}", p.table_md);
    for f in &p.files {
        println!("wrote {}", f.display());
    }
    Ok(p.results
        .iter()
        .map(|r| r.exit_code)
        .find(|&c| c != 0)
        .unwrap_or(cellctl::exit::OK))
}
