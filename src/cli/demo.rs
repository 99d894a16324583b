//! `cellctl demo`: the README's main job — everything that exists, run end to end on the shipped
//! example, with the outputs written to one directory.

use std::path::PathBuf;

use anyhow::Context;
use cellctl::config::ControllerKind;
use cellctl::experiment::{run_experiment, ExperimentSpec, Scenario};
use cellctl::surface::surface;
use clap::Args;
use fuzzy_pi::{Defuzz, TABLE_1};

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
}

pub fn run(a: DemoArgs) -> anyhow::Result<i32> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let s = surface(TABLE_1, Defuzz::Singleton, 41);
    let surface_png = a.out.join("surface_table1_singleton.png");
    cellctl::plot::surface_heatmap(
        &surface_png,
        "Table I, singleton: Δu(e, de)",
        &s.grid,
        &s.du,
    )?;
    let mut md = String::from("# cellctl demo\n\n");
    md.push_str(
        "Scenario `spring-contact` (the runtime's test plant, k = 10 kN/m, setpoint Fz = 5 N).\n\n",
    );
    md.push_str("| controller | peak N | overshoot % | settling s | steady error N | RMS error N | RTF | digest |\n|---|---|---|---|---|---|---|---|\n");
    let mut code = cellctl::exit::OK;
    for controller in [ControllerKind::FuzzyPi, ControllerKind::Pi] {
        let spec = ExperimentSpec::new(Scenario::SpringContact, controller);
        let log = a
            .out
            .join(format!("spring-contact-{}.mcap", controller.name()));
        let r = run_experiment(&spec, Some(&log))?;
        let report_dir = a.out.join(format!("report-{}", controller.name()));
        cellctl::report::write_report(&log, &report_dir)?;
        let f = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.3}"));
        md.push_str(&format!(
            "| {} | {:.3} | {} | {} | {} | {} | {:.0} | `{}` |\n",
            r.controller,
            r.peak_force_n,
            f(r.overshoot_pct),
            f(r.settling_time_s),
            f(r.steady_state_error_n),
            f(r.rms_error_n),
            r.real_time_factor,
            &r.digest[..16]
        ));
        println!(
            "{:9} {:?}: log {}, report {}",
            r.controller,
            r.end,
            log.display(),
            report_dir.display()
        );
        if r.exit_code != 0 {
            code = r.exit_code;
        }
    }
    let summary = a.out.join("summary.md");
    std::fs::write(&summary, &md).with_context(|| format!("writing {}", summary.display()))?;
    print!("{md}");
    println!(
        "\nwrote {} and {}",
        surface_png.display(),
        summary.display()
    );
    Ok(code)
}
