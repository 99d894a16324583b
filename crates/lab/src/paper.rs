//! The paper's Figs. 8 and 9 — both controllers on the hammer scenario — and the same gains on
//! hammers of other stiffness (`cellctl paper`, part of `cellctl demo`).

use std::path::{Path, PathBuf};

use cellctl_runtime::config::{ControllerKind, LoopConfig};
use cellctl_runtime::metrics::LogSeries;

use crate::experiment::{run_experiment, ExperimentResult, ExperimentSpec, Scenario};
use crate::plot::time_series;
use crate::report::wrench_panels;
use crate::{Error, Result};

/// The series from 0.3 s before contact on.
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

/// Both runs and the files written.
#[derive(Debug)]
pub struct PaperRun {
    /// The fuzzy-PI and PI runs at the scenario's stiffness.
    pub results: Vec<ExperimentResult>,
    /// The comparison table and the stiffness sweep (Markdown).
    pub table_md: String,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// One Markdown row per run: peak, overshoot, settling, errors, faults.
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

/// Runs both controllers on the hammer (Figs. 8 and 9 and their overlay), then the same gains on
/// hammers of other stiffness on two threads (`progress` is called after each sweep run), and
/// writes the logs, figures and `comparison.md` into `out`.
pub fn run_paper(
    out: &Path,
    cfg: &LoopConfig,
    stiffness: Option<f64>,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<PaperRun> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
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
    let sweep = stiffness_sweep(cfg, seed, progress)?;
    table_md.push_str("\nSame gains, other hammer stiffness (robustness):\n\n");
    table_md.push_str(&comparison_table(&sweep));
    let md_path = out.join("comparison.md");
    std::fs::write(
        &md_path,
        format!("# Hammer scenario: fuzzy-PI vs PI\n\nsetpoint Fz = 5 N (pressing down), seed {seed}\n\n{table_md}"),
    )
    .map_err(|e| Error::io(&md_path, e))?;
    files.push(md_path);
    Ok(PaperRun {
        results,
        table_md,
        files,
    })
}

/// Both controllers with the same gains on hammers of 10³ … 3·10⁵ N/m, on two threads.
fn stiffness_sweep(
    cfg: &LoopConfig,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<ExperimentResult>> {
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
    let done: Vec<Result<ExperimentResult>> = std::thread::scope(|scope| {
        let handles: Vec<_> = specs
            .chunks(specs.len().div_ceil(2))
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|s| {
                            let r = run_experiment(s, None);
                            progress();
                            r
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join().unwrap_or_else(|_| {
                    vec![Err(Error::Value {
                        field: "stiffness sweep",
                        value: "a thread that panicked".into(),
                        expected: "every sweep thread to finish",
                    })]
                })
            })
            .collect()
    });
    done.into_iter().collect()
}
