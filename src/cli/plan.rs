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
    /// Robot URDF (overrides the cell's; default for a bare glTF: the shipped HP6).
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Also write the timed trajectory as CSV (t_s, x_mm … rz_deg, q1_deg … q6_deg, vacuum).
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Sample rate of the CSV trajectory (Hz).
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Write the cell and its planned motion as a Foxglove 3D scene (MCAP: `/tf`, `/scene`).
    #[arg(long, value_name = "PLAN.mcap")]
    record: Option<PathBuf>,
    /// Sample rate of the recorded motion (Hz).
    #[arg(long, default_value_t = 50.0)]
    record_rate: f64,
    /// Controller generation: 8-field RCONF and 8-character names for the NX100.
    #[arg(long)]
    nx100: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// The sampled motion's outputs: the 3D scene (`--record`) and the CSV (`--trajectory`).
fn write_motion(a: &PlanArgs, plan: &cadpath::plan::Plan) -> anyhow::Result<()> {
    if a.trajectory.is_none() && a.record.is_none() {
        return Ok(());
    }
    let kin = cadpath::plan::kinematics_for(&a.cell, a.robot.as_deref())?;
    if let Some(mcap) = &a.record {
        let scene = cellctl_lab::view::write_plan_scene(plan, &kin, a.record_rate, mcap)?;
        let robot = match &scene.robot {
            cellctl_lab::view::RobotLook::Visuals { meshes, primitives } => {
                format!("the robot as its URDF visuals: {meshes} meshes, {primitives} shapes")
            }
            cellctl_lab::view::RobotLook::Cylinders { unresolved } if unresolved.is_empty() => {
                "the robot as cylinders (its URDF has no visuals)".to_string()
            }
            cellctl_lab::view::RobotLook::Cylinders { unresolved } => format!(
                "the robot as cylinders: mesh files not found or not drawable: {}",
                unresolved.join(", ")
            ),
        };
        eprintln!(
            "wrote {}: {} messages ({} samples, {} scene entities; {robot})",
            mcap.display(),
            scene.messages,
            scene.samples,
            scene.entities
        );
    }
    if let Some(csv) = &a.trajectory {
        let file =
            std::fs::File::create(csv).with_context(|| format!("creating {}", csv.display()))?;
        let mut w = std::io::BufWriter::new(file);
        plan.write_trajectory_csv(&kin, a.rate, &mut w)
            .and_then(|()| std::io::Write::flush(&mut w).map_err(Into::into))
            .with_context(|| format!("writing {}", csv.display()))?;
    }
    Ok(())
}

pub fn run(a: PlanArgs) -> anyhow::Result<i32> {
    if a.trajectory.is_some() && !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= 10_000.0) {
        anyhow::bail!("--rate {}: expected 0 < rate <= 10000 Hz", a.rate);
    }
    let started = std::time::Instant::now();
    let plan = cadpath::plan::plan_file_with_robot(&a.cell, a.robot.as_deref())?;
    // Reading the cell and its files, planning and the collision check; not the outputs.
    let plan_time_s = started.elapsed().as_secs_f64();
    write_motion(&a, &plan)?;
    let target = if a.nx100 {
        Target::Nx100
    } else {
        Target::Dx100
    };
    // G2: the job's //NAME must equal its file name, so `-o DIR/NAME.JBI` names the job.
    let mut plan = plan;
    if let Some(out) = &a.out {
        let stem = out
            .file_stem()
            .map(|s| s.to_string_lossy().to_ascii_uppercase())
            .unwrap_or_default();
        let ext_ok = out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("jbi"));
        if !ext_ok {
            anyhow::bail!(
                "-o {}: a job file is NAME.JBI (the controller takes the job name from it)",
                out.display()
            );
        }
        plan.job.name = stem;
    }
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
                "frame": plan.frame,
                "flange": plan.flange,
                "tool": plan.tool,
                "tool_file": plan.tool_file,
                "unmatched": plan.unmatched,
                "plan_time_s": plan_time_s,
                // The process's peak resident memory so far (Linux; null elsewhere).
                "peak_memory_mb": peak_memory_mb(),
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
        println!(
            "positions (mm, deg) in the {}; flange: {}",
            plan.frame, plan.flange
        );
        for u in &plan.unmatched {
            println!(
                "part `{}`{} matches no role: {}",
                u.name,
                u.origin
                    .as_ref()
                    .map_or(String::new(), |o| format!(" ({o})")),
                u.treated_as
            );
        }
        let t = plan.tool_file;
        println!(
            "on the controller, tool file {}: X {:.3} Y {:.3} Z {:.3} mm, Rx {:.4} Ry {:.4} Rz {:.4} deg",
            plan.tool, t[0], t[1], t[2], t[3], t[4], t[5]
        );
        match &a.out {
            Some(out) => println!("wrote {}", out.display()),
            None => print!("{text}"),
        }
    }
    Ok(cellctl_runtime::exit::OK)
}

/// `VmHWM` of `/proc/self/status` in MB: the peak resident set of this process.
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
