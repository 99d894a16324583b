//! `cellctl plan CELL.toml`: CAD cell → checked pick-and-place moves → INFORM job.

use std::path::PathBuf;

use anyhow::Context;
use cadpath::jbi::Target;
use clap::Args;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The cell file.
    cell: PathBuf,
    /// Write the job here (without it the job is printed).
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
    /// Controller generation: 6-field RCONF and 8-character names for the NX100.
    #[arg(long)]
    nx100: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: PlanArgs) -> anyhow::Result<i32> {
    let plan = cadpath::plan::plan_file(&a.cell)?;
    let target = if a.nx100 {
        Target::Nx100
    } else {
        Target::Dx100
    };
    let text = plan.job.write(target)?;
    if let Some(out) = &a.out {
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        std::fs::write(out, &text).with_context(|| format!("writing {}", out.display()))?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "parts": plan.parts,
                "moves": plan.moves.len(),
                "cycle_time_s": plan.cycle_time_s,
                // Planning fails with a named error unless every pose is solved within the joint
                // limits and singularity margins and the swept tool and held part (sampled at
                // 100 Hz) touch no obstacle: a plan that exists passes all three.
                "checks": { "reachable": true, "within_limits": true, "collision_free": true },
                "job": plan.job.name,
                "out": a.out,
            })
        );
    } else {
        for p in &plan.parts {
            println!(
                "{} → {}: pick {:?} place {:?}",
                p.name, p.target, p.pick, p.place
            );
        }
        println!(
            "{} moves, cycle time {:.1} s; reachable, within limits, collision free",
            plan.moves.len(),
            plan.cycle_time_s
        );
        match &a.out {
            Some(out) => println!("wrote {}", out.display()),
            None => print!("{text}"),
        }
    }
    Ok(cellctl::exit::OK)
}
