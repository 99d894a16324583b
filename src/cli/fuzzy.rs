//! `cellctl fuzzy …`: control surfaces and the step benchmark.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use cellctl_lab::surface::{surface, DefuzzName, RulesName};
use clap::{Args, Subcommand};
use fuzzy_pi::{Controller, Defuzz, FuzzyPi, Gains, Limits, Mamdani, TABLE_1};

#[derive(Debug, Subcommand)]
pub enum FuzzyCmd {
    /// Print the control surface Δu(e, de) as CSV (header e,de,du); optionally draw it.
    Surface(SurfaceArgs),
    /// Time the single-axis fuzzy-PI step (Table I, singleton); median of 5 repeats.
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
    /// Steps per repeat.
    #[arg(long, default_value_t = 10_000_000, value_parser = clap::value_parser!(u64).range(1..))]
    iters: u64,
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
            let ns = bench_step(a.iters)?;
            if a.json {
                println!(
                    "{}",
                    serde_json::json!({ "fuzzy_pi_step_ns": ns, "iters": a.iters, "repeats": 5 })
                );
            } else {
                println!("fuzzy_pi_step_ns={ns:.2}");
            }
        }
    }
    Ok(cellctl_runtime::exit::OK)
}

/// Median ns per step over 5 repeats of `iters` steps on a varying error signal.
fn bench_step(iters: u64) -> anyhow::Result<f64> {
    let mut ctl = FuzzyPi::new(
        Mamdani::new(TABLE_1, Defuzz::Singleton),
        Gains::new(0.1, 0.1, 0.5)?,
        Limits::symmetric(0.5, 20.0)?,
    );
    let signal: Vec<f64> = (0..1024)
        .map(|k| 12.0 * ((k as f64) * 0.377).sin() + 3.0 * ((k as f64) * 2.1).cos())
        .collect();
    let mut per_step = Vec::with_capacity(5);
    for _ in 0..5 {
        let start = Instant::now();
        for k in 0..iters {
            let e = signal[(k & 1023) as usize];
            black_box(ctl.step(black_box(e))?);
        }
        per_step.push(start.elapsed().as_nanos() as f64 / iters as f64);
    }
    per_step.sort_by(f64::total_cmp);
    Ok(per_step[2])
}
