//! `cellctl fuzzy …`: control surfaces and the step benchmark.

use std::path::PathBuf;

use anyhow::Context;
use cellctl_lab::surface::{surface, DefuzzName, RulesName};
use clap::{Args, Subcommand};

#[derive(Debug, Subcommand)]
pub enum FuzzyCmd {
    /// Print the control surface Δu(e, de) as CSV (header e,de,du); optionally draw it.
    Surface(SurfaceArgs),
    /// Time the fuzzy-PI step and its parts (the workloads of `cargo bench -p cellctl-lab --bench
    /// fuzzy`, same names), one after the other in this process; ratio to the singleton step.
    Bench(BenchArgs),
}

#[derive(Debug, Args)]
pub struct SurfaceArgs {
    /// Rule base.
    #[arg(long, value_parser = crate::cli::named::<RulesName>(), default_value_t = RulesName::Table1)]
    rules: RulesName,
    /// Defuzzification method.
    #[arg(long, value_parser = crate::cli::named::<DefuzzName>(), default_value_t = DefuzzName::Singleton)]
    defuzz: DefuzzName,
    /// Grid points per axis (e and de from -1 to 1 inclusive).
    #[arg(long, default_value_t = 21, value_parser = clap::value_parser!(u32).range(2..=2001))]
    grid: u32,
    /// Also draw the surface as a heat map PNG.
    #[arg(long)]
    png: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Operations per repeat.
    #[arg(long, default_value_t = 5_000_000, value_parser = clap::value_parser!(u64).range(1..))]
    iters: u64,
    /// Repeats per workload (the median and the fastest are printed).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeats: u32,
    /// Print JSON instead of key=value.
    #[arg(long)]
    json: bool,
}

pub fn run(cmd: FuzzyCmd) -> anyhow::Result<i32> {
    match cmd {
        FuzzyCmd::Surface(a) => {
            let s = surface(a.rules.rules(), a.defuzz.defuzz(), a.grid as usize);
            print!("{}", s.to_csv());
            if let Some(png) = a.png {
                let title = format!("Δu surface: {:?}, {:?}", a.rules, a.defuzz);
                cellctl_lab::plot::surface_heatmap(&png, &title, &s.grid, &s.du)
                    .with_context(|| format!("drawing {}", png.display()))?;
                eprintln!("wrote {}", png.display());
            }
        }
        FuzzyCmd::Bench(a) => {
            let t = cellctl_lab::fuzzybench::run(a.iters, a.repeats as usize);
            if a.json {
                println!(
                    "{}",
                    serde_json::json!({ "iters": a.iters, "repeats": a.repeats, "timings": t })
                );
            } else {
                let base = t.first().map_or(1.0, |t| t.median_ns);
                println!(
                    "{:<26} {:>10} {:>10} {:>8}",
                    "workload", "median ns", "min ns", "ratio"
                );
                for w in &t {
                    println!(
                        "{:<26} {:>10.2} {:>10.2} {:>8.2}",
                        w.name,
                        w.median_ns,
                        w.min_ns,
                        w.median_ns / base
                    );
                }
            }
        }
    }
    Ok(cellctl_runtime::exit::OK)
}
