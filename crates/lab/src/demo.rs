//! `cellctl demo`: everything that exists, run end to end on the shipped example, with the
//! outputs in one directory — the cell planned into a job, the job run on an emulated controller
//! over HSES, the control surface, the free and offset placements, the hammer in the CAD cell and
//! the paper's experiment.

use std::path::{Path, PathBuf};

use cellctl_runtime::config::{ControllerKind, LoopConfig};
use fuzzy_pi::{Defuzz, TABLE_1};

use crate::experiment::{run_experiment, ExperimentSpec, Scenario};
use crate::surface::surface;
use crate::{Error, Result};

/// What the demo did.
#[derive(Debug)]
pub struct Demo {
    /// `summary.md`'s text.
    pub summary_md: String,
    /// The main files written.
    pub files: Vec<PathBuf>,
    /// The first non-zero exit code of its runs, else 0.
    pub exit_code: i32,
}

/// Runs everything on the shipped example cell `cell` with the configuration `cfg` and writes the
/// outputs into `out`; `step` is told what runs next, with the number of steps it completes.
/// With `live_view`, the free, offset and CAD-cell hammer runs are served live in turn (the
/// paper's runs go in parallel and are not).
pub fn run_demo(
    out: &Path,
    cell: &Path,
    cfg: &LoopConfig,
    live_view: Option<crate::experiment::LiveSink>,
    step: &(dyn Fn(&str, u64) + Sync),
) -> Result<Demo> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    step("plan the example cell", 0);
    let cad = |source| Error::Cad {
        path: cell.to_path_buf(),
        source: Box::new(source),
    };
    let plan = cadpath::plan::plan_file(cell).map_err(cad)?;
    let jbi = out.join(format!("{}.JBI", plan.job.name));
    let text = plan
        .job
        .write(cadpath::jbi::Target::Dx100)
        .map_err(|e| cad(e.into()))?;
    std::fs::write(&jbi, text).map_err(|e| Error::io(&jbi, e))?;

    step(
        "run the job on the emulated controller (HSES, HP6 model)",
        0,
    );
    let emulated = run_on_emulator(&plan).map_err(|message| Error::Emulated {
        job: plan.job.name.clone(),
        message,
    })?;

    step("control surface", 0);
    let s = surface(TABLE_1, Defuzz::Singleton, 41);
    let surface_png = out.join("surface_table1_singleton.png");
    crate::plot::surface_heatmap(
        &surface_png,
        "Table I, singleton: Δu(e, de)",
        &s.grid,
        &s.du,
    )?;
    step("free placement (fuzzy-PI)", 1);
    let mut free = Vec::new();
    for scenario in [Scenario::Free, Scenario::Offset] {
        let mut spec = ExperimentSpec::new(scenario, ControllerKind::FuzzyPi);
        spec.config = cfg.clone();
        spec.live_view.clone_from(&live_view);
        let log = out.join(format!("{}-fuzzy-pi.mcap", scenario.name()));
        let r = run_experiment(&spec, Some(&log))?;
        crate::report::write_report(&log, &out.join(format!("report-{}", scenario.name())))?;
        free.push(r);
    }
    step("the hammer in the CAD cell (fuzzy-PI)", 1);
    let mut from_cad = ExperimentSpec::new(Scenario::Hammer, ControllerKind::FuzzyPi);
    from_cad.config = cfg.clone();
    from_cad.cell = Some(cell.to_path_buf());
    from_cad.live_view = live_view;
    let cad_log = out.join("hammer-cad-cell-fuzzy-pi.mcap");
    let cad_run = run_experiment(&from_cad, Some(&cad_log))?;

    step("the paper: hammer, fuzzy-PI vs PI, stiffness sweep", 0);
    let paper = crate::paper::run_paper(&out.join("paper"), cfg, None, 1, &|| {})?;
    step("done", 2);

    let md = summary_md(&Summary {
        free: &free,
        cad_run: &cad_run,
        cad_log: &cad_log,
        cell,
        paper: &paper,
        plan: &plan,
        jbi: &jbi,
        emulated: &emulated,
    });
    let summary = out.join("summary.md");
    std::fs::write(&summary, &md).map_err(|e| Error::io(&summary, e))?;
    let mut files = vec![jbi, surface_png, summary];
    files.extend(paper.files.iter().cloned());
    let exit_code = free
        .iter()
        .chain(paper.results.iter())
        .chain(std::iter::once(&cad_run))
        .map(|r| r.exit_code)
        .find(|&c| c != 0)
        .unwrap_or(cellctl_runtime::exit::OK);
    Ok(Demo {
        summary_md: md,
        files,
        exit_code,
    })
}

/// What `summary.md` reports.
struct Summary<'a> {
    free: &'a [crate::experiment::ExperimentResult],
    cad_run: &'a crate::experiment::ExperimentResult,
    cad_log: &'a Path,
    cell: &'a Path,
    paper: &'a crate::paper::PaperRun,
    plan: &'a cadpath::plan::Plan,
    jbi: &'a Path,
    emulated: &'a str,
}

fn summary_md(s: &Summary<'_>) -> String {
    let Summary {
        free,
        cad_run,
        cad_log,
        cell,
        paper,
        plan,
        jbi,
        emulated,
    } = *s;
    let mut md = String::from("# cellctl demo\n\n");
    md.push_str(
        "Rapier plant, 8 kHz sensor, 1 kHz controller, gains from `examples/tuned.toml`.\n\n",
    );
    md.push_str("## Placement without and with a 10 mm lower tray (fuzzy-PI)\n\n");
    for r in free {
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
    md
}

/// Uploads the planned job to an in-process emulated controller (HP6 arm, 20× simulated time) over
/// loopback HSES, runs it, and says how it went.
fn run_on_emulator(plan: &cadpath::plan::Plan) -> std::result::Result<String, String> {
    use cadpath::arm::ArmRobot;
    use nx100::emulator::server::{Emulator, ServerConfig};
    use nx100::emulator::{Controller, EmulatorConfig};
    use nx100::hses::client::{Client, ClientConfig};
    let s = |e: &dyn std::fmt::Display| e.to_string();
    let kin = cadpath::hp6().map_err(|e| s(&e))?;
    let first = plan
        .job
        .positions
        .first()
        .ok_or("the planned job has no positions")?
        .values;
    // Start at the first position: its TCP (robot frame, tool `plan.tool`) as a flange pose in
    // the URDF's frame.
    let flange = plan.robot_frame
        * nx100::pose::pose_from_mm_deg(&first)
        * nx100::pose::pose_from_mm_deg(&plan.tool_file).inverse();
    let q0 = kin
        .ik(&flange, &[0.0, 0.0, 0.0, 0.0, -90f64.to_radians(), 0.0])
        .map_err(|e| s(&e))?;
    // The tool file `plan` says to enter, entered: the job's positions are the suction TCP.
    let ctl = Controller::new(
        EmulatorConfig {
            servo: true,
            tools: std::collections::BTreeMap::from([(plan.tool, plan.tool_file)]),
            ..EmulatorConfig::default()
        },
        Box::new(ArmRobot::new(kin, q0)),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.time_scale = 20.0;
    let emu =
        Emulator::spawn(ctl, sc).map_err(|e| format!("starting the emulated controller: {e}"))?;
    let robot = |e: nx100::hses::client::ClientError| e.to_string();
    let mut c = Client::with_addrs(emu.robot_addr, emu.file_addr, ClientConfig::default())
        .map_err(robot)?;
    let name = format!("{}.JBI", plan.job.name);
    let text = plan
        .job
        .write(cadpath::jbi::Target::Dx100)
        .map_err(|e| s(&e))?;
    c.upload(&name, text.as_bytes()).map_err(robot)?;
    let listed = c.files("").map_err(robot)?;
    c.select_job(&name).map_err(robot)?;
    let t0 = emu.controller().now_s();
    c.start_job().map_err(robot)?;
    let done = c
        .wait_idle(
            std::time::Duration::from_secs(60),
            std::time::Duration::from_millis(10),
        )
        .map_err(robot)?;
    if !done {
        return Err("the job did not finish on the emulated controller in 60 s".into());
    }
    let t1 = emu.controller().now_s();
    let alarms = c.alarms().map_err(robot)?;
    let (xyz, _) = c.position(true).map_err(robot)?.mm_deg();
    Ok(format!(
        "listed as {listed:?}, ran in {:.1} s of emulated time, {} alarm(s), ended at X {:.1} Y {:.1} Z {:.1} mm.",
        t1 - t0,
        alarms.len(),
        xyz[0],
        xyz[1],
        xyz[2]
    ))
}
