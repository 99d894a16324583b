//! `cellctl paper`: the paper's Figs. 8 and 9 — both controllers on the hammer scenario.

use std::path::{Path, PathBuf};

use cellctl_lab::paper::PaperRun;
use cellctl_runtime::config::{LoopConfig, Shipped};
use clap::Args;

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

/// The paper's experiment with a progress bar over the stiffness sweep.
pub fn run_paper(
    out: &Path,
    cfg: &LoopConfig,
    stiffness: Option<f64>,
    seed: u64,
) -> anyhow::Result<PaperRun> {
    let bar = indicatif::ProgressBar::new(12).with_message("stiffness sweep");
    let p = cellctl_lab::paper::run_paper(out, cfg, stiffness, seed, &|| bar.inc(1))?;
    bar.finish_and_clear();
    Ok(p)
}

pub fn run(a: PaperArgs) -> anyhow::Result<i32> {
    let cfg = LoopConfig::load(a.config.as_deref(), Shipped::Tuned)?;
    let p = run_paper(&a.out, &cfg, a.stiffness, a.seed)?;
    print!("{}", p.table_md);
    for f in &p.files {
        println!("wrote {}", f.display());
    }
    Ok(p.results
        .iter()
        .map(|r| r.exit_code)
        .find(|&c| c != 0)
        .unwrap_or(cellctl_runtime::exit::OK))
}
