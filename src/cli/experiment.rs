//! `cellctl experiment`: one closed-loop run, metrics printed (or JSON).

use std::path::PathBuf;

use cellctl_lab::experiment::{run_experiment, ExperimentResult, ExperimentSpec, Scenario};
use cellctl_lab::fastplant::PlantKind;
use cellctl_lab::link::LinkProfile;
use cellctl_lab::scenarios::Variant;
use cellctl_runtime::config::{ControllerKind, LoopConfig};
use clap::Args;

#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Scenario to run.
    #[arg(long, value_parser = crate::cli::named::<Scenario>())]
    scenario: Scenario,
    /// Force controller.
    #[arg(long, value_parser = crate::cli::named::<ControllerKind>(), default_value_t = ControllerKind::FuzzyPi)]
    controller: ControllerKind,
    /// Environment stiffness (N/m); default: the scenario's (hammer 2e4, free/offset 5e4, stiff-wall 1e5).
    #[arg(long)]
    stiffness: Option<f64>,
    /// Place-target offset for `offset` (mm; negative = lower than in CAD).
    #[arg(long, default_value_t = -10.0, allow_hyphen_values = true)]
    offset_mm: f64,
    /// Robot-base calibration error X,Y,Z (mm), one comma-separated value: `0,0,-1.2`.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_xyz_mm, allow_hyphen_values = true)]
    base_error_mm: Option<[f64; 3]>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Build the scene from this CAD cell (cell.toml or glTF) instead of the built-in one.
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Loop configuration (TOML); defaults for everything not given.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Record the run to this MCAP file.
    #[arg(long)]
    record: Option<PathBuf>,
    /// The robot link the plant is driven through.
    #[arg(long, value_parser = crate::cli::named::<LinkProfile>(), default_value_t = LinkProfile::Stream1Khz)]
    link: LinkProfile,
    /// A rigid grasp instead of the suction cup's bellows (on by default in hammer and contact).
    #[arg(long)]
    rigid_tool: bool,
    /// The bellows even where the scenario's default is a rigid grasp.
    #[arg(long, conflicts_with = "rigid_tool")]
    bellows: bool,
    /// The contact surface is this much higher than the CAD says (mm; scenario `contact`).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    cad_error_mm: f64,
    /// The plant that judges the run: `full` (rapier) or `fast` (the contact chain along the tool
    /// axis; scenario `contact` only).
    #[arg(long, value_parser = crate::cli::named::<PlantKind>(), default_value_t = PlantKind::Full)]
    plant: PlantKind,
    /// The link's real transport delay over its profile's (the approach stays planned for the
    /// profile's).
    #[arg(long)]
    delay_scale: Option<f64>,
    /// The held part's real mass (kg; the loop compensates the CAD's).
    #[arg(long)]
    payload_mass_kg: Option<f64>,
    /// The F/T sensor's force noise (standard deviation, N).
    #[arg(long)]
    sensor_noise_n: Option<f64>,
    /// The F/T sensor's force bias X,Y,Z (N), one comma-separated value.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_xyz_n, allow_hyphen_values = true)]
    sensor_bias_n: Option<[f64; 3]>,
    /// A loop configuration key in TOML's dotted form, over --config: `--set
    /// collision.transfer="stop"` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run a robustness study's trial: a JSON object of its inputs (`python -m cellctl.study SPEC
    /// --trial N` prints one; a results row works too), `-` for stdin. Same inputs, same digest
    /// as the study's row; scenario `contact`.
    #[arg(long, value_name = "FILE", conflicts_with_all = [
        "controller", "stiffness", "base_error_mm", "seed", "cell", "config", "link", "rigid_tool",
        "bellows", "cad_error_mm", "plant", "delay_scale", "payload_mass_kg", "sensor_noise_n",
        "sensor_bias_n", "set",
    ])]
    trial_inputs: Option<PathBuf>,
    #[command(flatten)]
    live: crate::cli::LiveViewArgs,
}

pub fn print_result(r: &ExperimentResult, json: bool) {
    if json {
        println!("{}", serde_json::to_string(r).unwrap_or_default());
        return;
    }
    let opt =
        |v: Option<f64>, unit: &str| v.map_or("—".to_string(), |x| format!("{x:.3} {unit}"));
    println!(
        "scenario {} · controller {} · k = {} N/m · seed {}",
        r.scenario, r.controller, r.stiffness_n_per_m, r.seed
    );
    println!(
        "  end: {}   contact: {}   placed: {}   faults: {:?}",
        r.end, r.contact, r.placed, r.faults
    );
    println!("  peak force      {:.3} N", r.peak_force_n);
    println!("  overshoot       {}", opt(r.overshoot_pct, "%"));
    println!("  settling time   {}", opt(r.settling_time_s, "s"));
    println!("  steady error    {}", opt(r.steady_state_error_n, "N"));
    println!("  RMS error       {}", opt(r.rms_error_n, "N"));
    println!(
        "  sim {:.3} s in {:.3} s wall (×{:.1} real time)",
        r.sim_time_s, r.wall_time_s, r.real_time_factor
    );
    println!("  digest {}", r.digest);
}

/// The loop configuration: the file (or the defaults) with the `--set` keys over it.
fn loop_config(a: &ExperimentArgs) -> anyhow::Result<LoopConfig> {
    let cfg = LoopConfig::load(
        a.config.as_deref(),
        cellctl_runtime::config::Shipped::Default,
    )?;
    if a.set.is_empty() {
        return Ok(cfg);
    }
    let mut text = cfg.to_toml()?;
    let mut table: toml::Table = toml::from_str(&text)?;
    for kv in &a.set {
        let Some((key, value)) = kv.split_once('=') else {
            anyhow::bail!("--set `{kv}`: expected KEY=VALUE, e.g. collision.transfer=\"stop\"");
        };
        let one: toml::Table = toml::from_str(&format!("{} = {}", key.trim(), value.trim()))
            .map_err(|e| anyhow::anyhow!("--set `{kv}`: {e}"))?;
        merge(&mut table, one);
    }
    text = toml::to_string(&table)?;
    Ok(LoopConfig::from_toml(&text, "--config with --set")?)
}

fn merge(into: &mut toml::Table, from: toml::Table) {
    for (k, v) in from {
        match (into.get_mut(&k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge(a, b),
            (_, v) => {
                into.insert(k, v);
            }
        }
    }
}

pub fn run(a: ExperimentArgs) -> anyhow::Result<i32> {
    if let Some(path) = &a.trial_inputs {
        let (text, origin) = if path.as_os_str() == "-" {
            (std::io::read_to_string(std::io::stdin())?, "-".to_string())
        } else {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            (text, path.display().to_string())
        };
        let mut spec = cellctl_lab::trial::spec_from_json(&text, &origin)?;
        spec.live_view = a.live.sink()?;
        return finish(&spec, &a);
    }
    if let Some(k) = a.stiffness {
        if !(k.is_finite() && k > 0.0) {
            anyhow::bail!("--stiffness {k}: expected a finite stiffness > 0 N/m");
        }
    }
    let base = a.base_error_mm.unwrap_or([0.0; 3]);
    let spec = ExperimentSpec {
        scenario: a.scenario,
        controller: a.controller,
        stiffness_n_per_m: a.stiffness,
        seed: a.seed,
        offset_mm: a.offset_mm,
        base_error_mm: base,
        config: loop_config(&a)?,
        cell: a.cell.clone(),
        variant: Variant {
            link: a.link,
            bellows: match (a.rigid_tool, a.bellows) {
                (true, _) => Some(false),
                (_, true) => Some(true),
                _ => None,
            },
            cad_error_mm: a.cad_error_mm,
            plant: a.plant,
            delay_scale: a.delay_scale,
            payload_mass_kg: a.payload_mass_kg,
            sensor_noise_n: a.sensor_noise_n,
            sensor_bias_n: a.sensor_bias_n,
            ..Default::default()
        },
        live_view: a.live.sink()?,
    };
    spec.variant.validate()?;
    finish(&spec, &a)
}

fn finish(spec: &ExperimentSpec, a: &ExperimentArgs) -> anyhow::Result<i32> {
    let r = run_experiment(spec, a.record.as_deref())?;
    print_result(&r, a.json);
    if let Some(p) = &a.record {
        if !a.json {
            println!("  recorded {}", p.display());
        }
    }
    Ok(r.exit_code)
}

/// `X,Y,Z` in mm: three finite numbers separated by commas.
fn parse_xyz_mm(s: &str) -> Result<[f64; 3], String> {
    parse_xyz(
        s,
        "three finite numbers in mm separated by commas, e.g. 0,0,-1.2",
    )
}

/// `X,Y,Z` in N: three finite numbers separated by commas.
fn parse_xyz_n(s: &str) -> Result<[f64; 3], String> {
    parse_xyz(
        s,
        "three finite forces in N separated by commas, e.g. 0.15,-0.08,0.3",
    )
}

fn parse_xyz(s: &str, expected: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "`{s}`: {} value(s); expected {expected}",
            parts.len()
        ));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{s}`: `{p}` is not a number; expected {expected}"))?;
    }
    Ok(v)
}
