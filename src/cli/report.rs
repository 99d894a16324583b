//! `cellctl report RUN.mcap`: plots and a summary from a recorded run.

use std::path::PathBuf;

use clap::Args;

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The recorded run.
    log: PathBuf,
    /// Output directory (default: next to the log, named after it).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: ReportArgs) -> anyhow::Result<i32> {
    let out = a.out.unwrap_or_else(|| a.log.with_extension("report"));
    let (summary, files) = cellctl_lab::report::write_report(&a.log, &out)?;
    if let Some(d) = &summary.damage {
        eprintln!("warning: {}: {d}", a.log.display());
    }
    if a.json {
        println!(
            "{}",
            serde_json::json!({ "summary": summary, "files": files })
        );
    } else {
        print!("{}", cellctl_lab::report::metrics_markdown(&summary.axes));
        println!(
            "log: {} messages, {:.2} MB, {:.3} MB per second of run",
            summary.messages,
            summary.log_bytes as f64 * 1e-6,
            summary.log_mb_per_s
        );
        println!(
            "wrote {}, {}, {}, {}",
            files.force_png.display(),
            files.correction_png.display(),
            files.summary_json.display(),
            files.summary_md.display()
        );
    }
    Ok(cellctl_runtime::exit::OK)
}
