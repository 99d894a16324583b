//! `cellctl bench contact`: the contact benchmark matrix.

use std::path::PathBuf;

use cellctl_lab::bench::{
    all_cells, approach_tradeoff, contact_bench, heatmaps, markdown, quick_cells,
};
use cellctl_lab::fastplant::PlantKind;
use cellctl_runtime::config::ControllerKind;
use clap::{Args, Subcommand};

#[derive(Debug, Subcommand)]
pub enum BenchCmd {
    /// Stiffness × link × CAD error × controller on the contact cell, default configuration.
    Contact(ContactArgs),
    /// The contact cell's surface 0–30 mm above the CAD band, met on the transfer: link ×
    /// stiffness × height × reaction (comply, stop), with the chain's bound on each peak.
    Collision(CollisionArgs),
}

#[derive(Debug, Args)]
pub struct CollisionArgs {
    /// Print `{"cells": [...], "worst_peak_n": …, "over_target": [...]}`.
    #[arg(long)]
    json: bool,
    /// The plant that judges the cells.
    #[arg(long, value_parser = crate::cli::named::<PlantKind>(), default_value_t = PlantKind::Full)]
    plant: PlantKind,
}

fn collision(a: CollisionArgs) -> anyhow::Result<i32> {
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let b = cellctl_lab::collision::collision_bench(a.plant, threads)?;
    if a.json {
        println!("{}", serde_json::to_string(&b)?);
    } else {
        print!("{}", cellctl_lab::collision::markdown(&b));
        println!(
            "\n{} cells; worst peak {:.2} N",
            b.cells.len(),
            b.worst_peak_n
        );
        for o in &b.over_target {
            println!("  over target: {o}");
        }
    }
    Ok(0)
}

#[derive(Debug, Args)]
pub struct ContactArgs {
    /// `fuzzy-pi`, `pi` or `both`.
    #[arg(long, default_value = "both", value_parser = ["fuzzy-pi", "pi", "both"])]
    controller: String,
    /// The quick subset: {1e3, 1e6} N/m × {stream-1khz, hses-step} × 8 mm CAD error.
    #[arg(long)]
    quick: bool,
    /// Print `{"cells": [...], "summary": {...}}`.
    #[arg(long)]
    json: bool,
    /// Also write `contact.md`, `contact.json` and PNG heat maps here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The plant that judges the cells: `full` (rapier) or `fast` (the contact chain along the
    /// tool axis).
    #[arg(long, value_parser = crate::cli::named::<PlantKind>(), default_value_t = PlantKind::Full)]
    plant: PlantKind,
}

pub fn run(c: BenchCmd) -> anyhow::Result<i32> {
    let a = match c {
        BenchCmd::Contact(a) => a,
        BenchCmd::Collision(a) => return collision(a),
    };
    let controllers: Vec<ControllerKind> = match a.controller.as_str() {
        "fuzzy-pi" => vec![ControllerKind::FuzzyPi],
        "pi" => vec![ControllerKind::Pi],
        _ => vec![ControllerKind::FuzzyPi, ControllerKind::Pi],
    };
    let cells = if a.quick { quick_cells() } else { all_cells() };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let b = contact_bench(&cells, &controllers, a.plant, threads)?;
    let json = serde_json::to_string(&b)?;
    let md = markdown(&b);
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("contact.md"), &md)?;
        std::fs::write(dir.join("contact.json"), &json)?;
        let pngs = heatmaps(&b, dir)?;
        let trade = approach_tradeoff(dir)?;
        let mut md = String::from(
            "| link | ΔF (N) | band top → first touch (s) | peak (N) |\n|---|---|---|---|\n",
        );
        for (link, excess, approach_s, peak) in &trade {
            md.push_str(&format!(
                "| {} | {excess} | {approach_s:.3} | {peak:.2} |\n",
                link.name()
            ));
        }
        std::fs::write(dir.join("approach_tradeoff.md"), &md)?;
        if !a.json {
            println!(
                "wrote {}, {} heat maps, approach_tradeoff.png/.md",
                dir.join("contact.md").display(),
                pngs.len()
            );
        }
    }
    if a.json {
        println!("{json}");
    } else {
        print!("{md}");
        let s = &b.summary;
        println!(
            "\n{} cells: {} faulted, {} lost contact, {} not settled, {} collisions on the transfer; worst peak ratio {:.2}",
            s.cells, s.faulted, s.lost_contact, s.not_settled, s.collisions, s.worst_peak_ratio
        );
        if let Some(r) = s.worst_transfer_residual_n {
            println!("  largest force beyond the motion's on a transfer: {r:.2} N");
        }
        for o in &s.over_target {
            println!("  over target: {o}");
        }
    }
    Ok(0)
}
