//! `cellctl demo`: the README's main job — everything that exists, run end to end on the shipped
//! example, with the outputs written to one directory.

use std::path::PathBuf;

use cellctl_lab::demo::run_demo;
use clap::Args;

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// Run the live cell instead: emulated controller + sensor driver + controller, three
    /// processes on loopback.
    #[arg(long)]
    live: bool,
    #[command(flatten)]
    live_view: crate::cli::LiveViewArgs,
}

pub fn run(a: DemoArgs) -> anyhow::Result<i32> {
    if a.live {
        if a.live_view.spec()?.is_some() {
            anyhow::bail!("--live-view with --live: serve the view from `cellctl run --live-view` of the live cell");
        }
        return super::live_demo::run(&a.out.join("live"));
    }
    let cfg = cellctl_runtime::config::Shipped::Tuned.config()?;
    // The shipped cell, relative to the working directory (the README runs from the repository
    // root), else where this binary was built from.
    let cell = [
        PathBuf::from("examples/cell/cell.toml"),
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cell/cell.toml"),
    ]
    .into_iter()
    .find(|p| p.exists())
    .unwrap_or_else(|| PathBuf::from("examples/cell/cell.toml"));
    let bar = indicatif::ProgressBar::new(4).with_message("demo");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let live_view = a.live_view.sink()?;
    let d = run_demo(&a.out, &cell, &cfg, live_view, &|what, done| {
        bar.inc(done);
        bar.set_message(what.to_string());
    })?;
    bar.finish_and_clear();
    print!("{}", d.summary_md);
    println!("\nwrote {}:", a.out.display());
    for f in &d.files {
        println!("  {}", f.display());
    }
    Ok(d.exit_code)
}
