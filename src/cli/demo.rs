//! `cellctl demo`: the README's main job — everything that exists, run end to end on the shipped
//! example, with the outputs written to one directory.

use std::path::PathBuf;

use anyhow::Context;
use cellctl_lab::experiment::{run_experiment, ExperimentSpec, Scenario};
use cellctl_lab::surface::surface;
use cellctl_runtime::config::ControllerKind;
use clap::Args;
use fuzzy_pi::{Defuzz, TABLE_1};

use super::paper::run_paper;

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// Run the live cell instead: emulated controller + sensor driver + controller, three
    /// processes on loopback.
    #[arg(long)]
    live: bool,
}

pub fn run(a: DemoArgs) -> anyhow::Result<i32> {
    if a.live {
        return super::live_demo::run(&a.out.join("live"));
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let cfg = cellctl_runtime::config::Shipped::Tuned.config()?;
    let bar = indicatif::ProgressBar::new(4).with_message("demo");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );

    bar.set_message("plan the example cell");
    // The shipped cell, relative to the working directory (the README runs from the repository
    // root), else where this binary was built from.
    let cell = [
        std::path::PathBuf::from("examples/cell/cell.toml"),
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cell/cell.toml"),
    ]
    .into_iter()
    .find(|p| p.exists())
    .unwrap_or_else(|| std::path::PathBuf::from("examples/cell/cell.toml"));
    let cell = cell.as_path();
    let plan =
        cadpath::plan::plan_file(cell).with_context(|| format!("planning {}", cell.display()))?;
    let jbi = a.out.join(format!("{}.JBI", plan.job.name));
    std::fs::write(&jbi, plan.job.write(cadpath::jbi::Target::Dx100)?)
        .with_context(|| format!("writing {}", jbi.display()))?;

    bar.set_message("run the job on the emulated controller (HSES, HP6 model)");
    let emulated = run_on_emulator(&plan)?;

    bar.set_message("control surface");
    let s = surface(TABLE_1, Defuzz::Singleton, 41);
    let surface_png = a.out.join("surface_table1_singleton.png");
    cellctl_lab::plot::surface_heatmap(
        &surface_png,
        "Table I, singleton: Δu(e, de)",
        &s.grid,
        &s.du,
    )?;
    bar.inc(1);

    bar.set_message("free placement (fuzzy-PI)");
    let mut free = Vec::new();
    for scenario in [Scenario::Free, Scenario::Offset] {
        let mut spec = ExperimentSpec::new(scenario, ControllerKind::FuzzyPi);
        spec.config = cfg.clone();
        let log = a.out.join(format!("{}-fuzzy-pi.mcap", scenario.name()));
        let r = run_experiment(&spec, Some(&log))?;
        cellctl_lab::report::write_report(
            &log,
            &a.out.join(format!("report-{}", scenario.name())),
        )?;
        free.push(r);
    }
    bar.inc(1);

    bar.set_message("the hammer in the CAD cell (fuzzy-PI)");
    let mut from_cad = ExperimentSpec::new(Scenario::Hammer, ControllerKind::FuzzyPi);
    from_cad.config = cfg.clone();
    from_cad.cell = Some(cell.to_path_buf());
    let cad_log = a.out.join("hammer-cad-cell-fuzzy-pi.mcap");
    let cad_run = run_experiment(&from_cad, Some(&cad_log))?;

    bar.set_message("the paper: hammer, fuzzy-PI vs PI, stiffness sweep");
    let paper = run_paper(&a.out.join("paper"), &cfg, None, 1)?;
    bar.inc(2);
    bar.finish_and_clear();

    let mut md = String::from("# cellctl demo\n\n");
    md.push_str(
        "Rapier plant, 8 kHz sensor, 1 kHz controller, gains from `examples/tuned.toml`.\n\n",
    );
    md.push_str("## Placement without and with a 10 mm lower tray (fuzzy-PI)\n\n");
    for r in &free {
        md.push_str(&format!(
            "- `{}`: end {:?}, placed {}, peak Fz {:.2} N, settling {}, faults {:?}, real-time factor {:.1}, digest `{}`\n",
            r.scenario,
            r.end,
            r.placed,
            r.peak_force_n,
            r.settling_time_s.map_or("—".into(), |t| format!("{t:.3} s")),
            r.faults,
            r.real_time_factor,
            &r.digest[..16]
        ));
    }
    md.push_str(&format!(
        "\n## The hammer in the CAD cell\n\nThe first part's CAD transfer from `{}` (cadpath) with a hammer on its target: end {:?}, peak Fz {:.2} N, overshoot {}, settling {}, faults {:?}; log `{}`.\n",
        cell.display(),
        cad_run.end,
        cad_run.peak_force_n,
        cad_run.overshoot_pct.map_or("—".into(), |v| format!("{v:.1} %")),
        cad_run.settling_time_s.map_or("—".into(), |v| format!("{v:.3} s")),
        cad_run.faults,
        cad_log.display()
    ));
    md.push_str("\n## The paper's experiment: the hammer\n\n");
    md.push_str(&paper.table_md);
    md.push_str("\n(the first table is the run shown in `paper/fig8_fuzzy_pi.png` and `paper/fig9_pi.png`)\n");
    md.push_str(&format!(
        "\n## The example cell\n\n`examples/cell/cell.toml` planned for the HP6: {} parts, {} moves, cycle time {:.1} s, job `{}` (every pose solved within the joint limits, swept path collision-free).\n",
        plan.parts.len(),
        plan.moves.len(),
        plan.cycle_time_s,
        jbi.display()
    ));
    md.push_str(&format!(
        "\nUploaded over HSES to `cellctl`'s emulated controller (HP6 kinematics), selected and started: {}\n",
        emulated
    ));
    let summary = a.out.join("summary.md");
    std::fs::write(&summary, &md).with_context(|| format!("writing {}", summary.display()))?;
    print!("{md}");
    println!("\nwrote {}:", a.out.display());
    for f in [jbi, surface_png, summary].iter().chain(paper.files.iter()) {
        println!("  {}", f.display());
    }
    let code = free
        .iter()
        .chain(paper.results.iter())
        .chain(std::iter::once(&cad_run))
        .map(|r| r.exit_code)
        .find(|&c| c != 0)
        .unwrap_or(cellctl_runtime::exit::OK);
    Ok(code)
}

/// Uploads the planned job to an in-process emulated controller (HP6 arm, 20× simulated time) over
/// loopback HSES, runs it, and says how it went.
fn run_on_emulator(plan: &cadpath::plan::Plan) -> anyhow::Result<String> {
    use nx100::client::{Client, ClientConfig};
    use nx100::emulator::server::{Emulator, ServerConfig};
    use nx100::emulator::{ArmRobot, Controller, EmulatorConfig};
    let kin = cadpath::hp6()?;
    let first = plan
        .job
        .positions
        .first()
        .context("the planned job has no positions")?
        .values;
    let q0 = kin.ik(
        &nx100::emulator::robot::pose_from_mm_deg(&first),
        &[0.0, 0.0, 0.0, 0.0, -90f64.to_radians(), 0.0],
    )?;
    let ctl = Controller::new(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Box::new(ArmRobot::new(kin, q0)),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.time_scale = 20.0;
    let emu = Emulator::spawn(ctl, sc).context("starting the emulated controller")?;
    let mut c = Client::with_addrs(emu.robot_addr, emu.file_addr, ClientConfig::default())?;
    let name = format!("{}.JBI", plan.job.name);
    c.upload(
        &name,
        plan.job.write(cadpath::jbi::Target::Dx100)?.as_bytes(),
    )?;
    let listed = c.files("")?;
    c.select_job(&name)?;
    let t0 = emu.controller().now_s();
    c.start_job()?;
    if !c.wait_idle(
        std::time::Duration::from_secs(60),
        std::time::Duration::from_millis(10),
    )? {
        anyhow::bail!("the job did not finish on the emulated controller");
    }
    let t1 = emu.controller().now_s();
    let alarms = c.alarms()?;
    let (xyz, _) = c.position(true)?.mm_deg();
    Ok(format!(
        "listed as {listed:?}, ran in {:.1} s of emulated time, {} alarm(s), ended at X {:.1} Y {:.1} Z {:.1} mm.",
        t1 - t0,
        alarms.len(),
        xyz[0],
        xyz[1],
        xyz[2]
    ))
}
