//! `cellctl bench contact`: the contact benchmark matrix, stiffness × link × CAD error ×
//! controller, each cell one [`Scenario::Contact`] run with the one shipped default configuration.

use serde::Serialize;

use crate::experiment::{run_experiment, ExperimentSpec, Scenario};
use crate::link::LinkProfile;
use crate::scenarios::Variant;
use crate::Result;
use cellctl_runtime::config::{ControllerKind, LoopConfig};

/// The stiffnesses of the matrix (N/m).
pub const STIFFNESSES: [f64; 4] = [1e3, 1e4, 1e5, 1e6];
/// The CAD errors of the matrix (mm: the surface this much higher than the CAD says).
pub const CAD_ERRORS_MM: [f64; 2] = [0.0, 8.0];
/// The links of the matrix.
pub const LINKS: [LinkProfile; 4] = [
    LinkProfile::Stream1Khz,
    LinkProfile::Rt4Ms,
    LinkProfile::HsesStep,
    LinkProfile::Slow150Ms,
];

/// One cell of the matrix.
#[derive(Debug, Clone, Serialize)]
pub struct ContactCell {
    /// Environment stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// Link profile.
    pub link: LinkProfile,
    /// CAD error (mm).
    pub cad_error_mm: f64,
    /// Controller.
    pub controller: &'static str,
    /// The plant that judged the run.
    pub plant: crate::fastplant::PlantKind,
    /// First touch, from the start of the guarded approach (s).
    pub first_touch_s: Option<f64>,
    /// Peak force on the controlled axis from first touch (N).
    pub peak_force_n: f64,
    /// What the physics alone adds to the setpoint at this touch speed (N): the force rising at
    /// k_chain·v for the reaction time τ, k_chain the environment in series with the tool, the
    /// grasp and the sensor, plus the swing of the environment's and the part's mass on the
    /// chain's compliance ([`impact_bound_n`]).
    pub bound_n: f64,
    /// peak / bound.
    pub peak_ratio: f64,
    /// Within ±max(5 %, 0.25 N) of the setpoint from some time on to the end of the hold.
    pub settled: bool,
    /// Settling time from first touch (s).
    pub settling_s: Option<f64>,
    /// From the start of the guarded approach to settled (s).
    pub time_to_settled_s: Option<f64>,
    /// RMS force error from first touch (N).
    pub rms_error_n: Option<f64>,
    /// Latched fault causes.
    pub faults: Vec<&'static str>,
    /// The force fell below 10 % of the setpoint after first touch.
    pub lost_contact: bool,
    /// The largest bellows compression (mm; `None` for a rigid tool): at most the stroke plus
    /// the solver's tolerance, or the run is refused.
    pub max_bellows_compression_mm: Option<f64>,
    /// Why the run ended.
    pub end: cellctl_runtime::record::EndReason,
    /// The unexpected contact a transfer met, with its reaction (`None`: none; on the benchmark's
    /// cells, whose surfaces lie within the band, any is a false positive).
    pub collision: Option<cellctl_runtime::config::CollisionReaction>,
    /// The largest force beyond what the motion explains on the transfer (N).
    pub transfer_peak_residual_n: Option<f64>,
    /// Log digest.
    pub digest: String,
}

/// The matrix and its summary.
#[derive(Debug, Clone, Serialize)]
pub struct ContactBench {
    /// Every cell.
    pub cells: Vec<ContactCell>,
    /// Counts and worst values.
    pub summary: Summary,
}

/// Counts over the matrix and the worst values.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Cells run.
    pub cells: usize,
    /// Cells with a fault.
    pub faulted: usize,
    /// Cells that lost contact.
    pub lost_contact: usize,
    /// Cells that did not settle.
    pub not_settled: usize,
    /// Cells where a transfer declared an unexpected contact (false positives: every surface of the
    /// matrix lies within the band).
    pub collisions: usize,
    /// The largest force beyond what the motion explains on any transfer (N), against
    /// `collision.margin_n`.
    pub worst_transfer_residual_n: Option<f64>,
    /// Largest peak ratio.
    pub worst_peak_ratio: f64,
    /// Largest settling time (s).
    pub worst_settling_s: Option<f64>,
    /// Cells over the targets (peak ratio ≤ 1.1, settling ≤ 0.3 s on streaming links at
    /// 1 and 4 ms and ≤ 10 × latency on the others, time to settled ≤ 1.5 s on stream-1khz).
    pub over_target: Vec<String>,
}

/// The quick subset: {10³, 10⁶} N/m × {stream-1khz, hses-step} × 8 mm CAD error.
pub fn quick_cells() -> Vec<(f64, LinkProfile, f64)> {
    let mut v = Vec::new();
    for k in [1e3, 1e6] {
        for link in [LinkProfile::Stream1Khz, LinkProfile::HsesStep] {
            v.push((k, link, 8.0));
        }
    }
    v
}

/// The full matrix.
pub fn all_cells() -> Vec<(f64, LinkProfile, f64)> {
    let mut v = Vec::new();
    for k in STIFFNESSES {
        for link in LINKS {
            for e in CAD_ERRORS_MM {
                v.push((k, link, e));
            }
        }
    }
    v
}

fn run_cell(
    k: f64,
    link: LinkProfile,
    cad_error_mm: f64,
    controller: ControllerKind,
    plant: crate::fastplant::PlantKind,
) -> Result<ContactCell> {
    let mut spec = ExperimentSpec::new(Scenario::Contact, controller);
    spec.stiffness_n_per_m = Some(k);
    spec.config = LoopConfig::default();
    spec.variant = Variant {
        link,
        cad_error_mm,
        plant,
        ..Default::default()
    };
    contact_trial(&spec)
}

/// The contact chain of `spec`'s cell along the tool axis, as its plant configuration describes
/// it: the input of an independent model of the same chain (the scenario must be `contact`).
pub fn contact_chain(spec: &ExperimentSpec) -> Result<crate::fastplant::ChainSpec> {
    if spec.scenario != Scenario::Contact {
        return Err(crate::Error::Value {
            field: "scenario",
            value: spec.scenario.name().into(),
            expected: "contact (the chain is the contact scenario's)",
        });
    }
    crate::fastplant::ChainSpec::of(&spec.build()?.plant)
}

/// One contact run of `spec` (its scenario must be [`Scenario::Contact`]) measured as a cell of
/// the matrix: the unit of work of the matrix and of robustness studies.
pub fn contact_trial(spec: &ExperimentSpec) -> Result<ContactCell> {
    contact_trial_recorded(spec, None)
}

/// [`contact_trial`], recording the run to the MCAP file `record` when given (the same channels
/// as `cellctl experiment --record`).
pub fn contact_trial_recorded(
    spec: &ExperimentSpec,
    record: Option<&std::path::Path>,
) -> Result<ContactCell> {
    if spec.scenario != Scenario::Contact {
        return Err(crate::Error::Value {
            field: "scenario",
            value: spec.scenario.name().into(),
            expected: "contact (the benchmark cell's scenario)",
        });
    }
    let (k, link, cad_error_mm, controller) = (
        spec.stiffness(),
        spec.variant.link,
        spec.variant.cad_error_mm,
        spec.controller,
    );
    let r = run_experiment(spec, record)?;
    let cfg = &spec.config;
    let link_info = crate::simcell::link_of(&link.servo());
    let v = cellctl_runtime::approach::guarded_speed_m_s(cfg, &link_info);
    let setpoint = 5.0;
    let built = crate::scenarios::build_with(
        spec.scenario,
        k,
        spec.offset_mm,
        spec.base_error_mm,
        spec.seed,
        cfg,
        &spec.variant,
    )?;
    let tau = cellctl_runtime::approach::reaction_s(cfg, &link_info);
    let bound_n = setpoint + impact_bound_n(&built.plant, k, v, tau);
    let axis = r.axes.first();
    let approach = r.series.approach_time_s;
    let touch = axis.map(|a| a.first_touch_s);
    let lost_contact = touch.is_some_and(|t0| {
        r.series
            .t
            .iter()
            .zip(&r.series.wrench)
            .any(|(t, w)| *t > t0 + 0.05 && w[2] < 0.1 * setpoint)
    });
    let peak = axis.map_or(r.peak_force_n, |a| a.peak);
    let settled = axis.is_some_and(|a| a.settling_time_s.is_some());
    Ok(ContactCell {
        stiffness_n_per_m: k,
        link,
        cad_error_mm,
        controller: controller.name(),
        plant: spec.variant.plant,
        first_touch_s: touch.zip(approach).map(|(t, a)| t - a),
        peak_force_n: peak,
        bound_n,
        peak_ratio: peak / bound_n,
        settled,
        settling_s: axis.and_then(|a| a.settling_time_s),
        time_to_settled_s: axis
            .and_then(|a| a.settled_at_s)
            .zip(approach)
            .map(|(s, a)| s - a),
        rms_error_n: axis.map(|a| a.rms_error),
        faults: r.faults.clone(),
        lost_contact,
        max_bellows_compression_mm: r.max_bellows_compression_mm,
        end: r.end,
        collision: r.collision.map(|c| c.reaction),
        transfer_peak_residual_n: r.transfer_peak_residual_n,
        digest: r.digest,
    })
}

/// The force a touch at `v_m_s` adds before the robot reacts `tau_s` later, from the plant's
/// chain (N): the flange keeps pressing the sensor, the grasp (the bellows, or the rigid suction
/// grasp), and the environment in series, k_chain·v·τ; and the environment's mass (with the
/// part's, which hits it at `v_m_s` and moves on with it) swings on the tool side's compliance
/// k_c, undamped, about the drift at v·k_c/(k_c + k): k_c·|v_drift − v·m_part/m|/ω with
/// ω = √((k_c + k)/m). The second term is what the 0.5 kg block adds on soft mounts; the series
/// compliance is what makes a rigid tool on a stiff block softer than the block.
pub fn impact_bound_n(plant: &cellsim::PlantConfig, k_env: f64, v_m_s: f64, tau_s: f64) -> f64 {
    let series = |ks: &[f64]| 1.0 / ks.iter().map(|k| 1.0 / k).sum::<f64>();
    let grasp = plant
        .bellows
        .map_or(plant.suction.stiffness_n_per_m, |b| b.stiffness_n_per_m);
    let k_c = series(&[plant.sensor.stiffness_n_per_m, grasp]);
    let k_chain = series(&[k_c, k_env]);
    let m_part = plant.cups.first().map_or(0.0, |c| c.mass_kg);
    let m_env = plant
        .obstacles
        .iter()
        .find(|o| matches!(o.mount, cellsim::Mount::Spring { .. }))
        .map_or(0.0, |o| o.mass_kg);
    let m = m_part + m_env;
    let swing = if m > 0.0 {
        let omega = ((k_c + k_env) / m).sqrt();
        let drift = v_m_s * k_c / (k_c + k_env);
        k_c * (drift - v_m_s * m_part / m).abs() / omega
    } else {
        0.0
    };
    k_chain * v_m_s * tau_s + swing
}

/// `f` on every job on `threads` threads, the results in job order; the first error, or an error
/// naming `what` if a worker panicked (no job's result is dropped silently).
pub(crate) fn run_parallel<J: Sync, R: Send>(
    jobs: &[J],
    threads: usize,
    what: &'static str,
    f: impl Fn(&J) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<R>>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(job) = jobs.get(i) else {
                    break;
                };
                let r = f(job);
                if let Ok(mut slot) = results[i].lock() {
                    *slot = Some(r);
                }
            });
        }
    });
    let mut out = Vec::with_capacity(jobs.len());
    for slot in results {
        match slot.into_inner().ok().flatten() {
            Some(r) => out.push(r?),
            None => {
                return Err(crate::Error::Value {
                    field: what,
                    value: "a worker".into(),
                    expected: "every job run (a worker thread panicked)",
                })
            }
        }
    }
    Ok(out)
}

/// Runs `cells` × `controllers` on `plant` on `threads` threads; the result is in matrix order
/// whatever the threads.
pub fn contact_bench(
    cells: &[(f64, LinkProfile, f64)],
    controllers: &[ControllerKind],
    plant: crate::fastplant::PlantKind,
    threads: usize,
) -> Result<ContactBench> {
    let jobs: Vec<(f64, LinkProfile, f64, ControllerKind)> = cells
        .iter()
        .flat_map(|&(k, l, e)| controllers.iter().map(move |&c| (k, l, e, c)))
        .collect();
    let out = run_parallel(&jobs, threads, "bench contact", |&(k, l, e, c)| {
        run_cell(k, l, e, c, plant)
    })?;
    let summary = summarise(&out);
    Ok(ContactBench {
        cells: out,
        summary,
    })
}

fn summarise(cells: &[ContactCell]) -> Summary {
    let mut over = Vec::new();
    for c in cells {
        let id = format!(
            "{} {} k={:e} cad+{}mm",
            c.controller,
            c.link.name(),
            c.stiffness_n_per_m,
            c.cad_error_mm
        );
        let latency = crate::simcell::link_of(&c.link.servo()).latency_s;
        let settle_limit = match c.link {
            LinkProfile::Stream1Khz | LinkProfile::Rt4Ms => 0.3,
            _ => 10.0 * latency,
        };
        let mut why = Vec::new();
        if !c.faults.is_empty() {
            why.push(format!("faults {:?}", c.faults));
        }
        if let Some(r) = c.collision {
            why.push(format!("collision ({r}) on the transfer"));
        }
        if c.lost_contact {
            why.push("lost contact".into());
        }
        match c.settling_s {
            None => why.push("not settled".into()),
            Some(s) if s > settle_limit => {
                why.push(format!("settling {s:.3} s > {settle_limit:.3} s"))
            }
            _ => {}
        }
        if c.peak_ratio > 1.1 {
            why.push(format!("peak ratio {:.2} > 1.1", c.peak_ratio));
        }
        if c.link == LinkProfile::Stream1Khz {
            if let Some(t) = c.time_to_settled_s {
                if t > 1.5 {
                    why.push(format!("time to settled {t:.2} s > 1.5 s"));
                }
            }
        }
        if !why.is_empty() {
            over.push(format!("{id}: {}", why.join(", ")));
        }
    }
    Summary {
        cells: cells.len(),
        faulted: cells.iter().filter(|c| !c.faults.is_empty()).count(),
        lost_contact: cells.iter().filter(|c| c.lost_contact).count(),
        not_settled: cells.iter().filter(|c| !c.settled).count(),
        collisions: cells.iter().filter(|c| c.collision.is_some()).count(),
        worst_transfer_residual_n: cells
            .iter()
            .filter_map(|c| c.transfer_peak_residual_n)
            .reduce(f64::max),
        worst_peak_ratio: cells.iter().map(|c| c.peak_ratio).fold(0.0, f64::max),
        worst_settling_s: cells.iter().filter_map(|c| c.settling_s).reduce(f64::max),
        over_target: over,
    }
}

/// The matrix as a Markdown table.
pub fn markdown(b: &ContactBench) -> String {
    let mut s = String::from(
        "| controller | link | k (N/m) | CAD error (mm) | first touch (s) | peak (N) | bound (N) | peak ratio | settling (s) | to settled (s) | RMS (N) | faults | lost |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let o = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
    for c in &b.cells {
        s.push_str(&format!(
            "| {} | {} | {:.0e} | {} | {} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {} | {} |\n",
            c.controller,
            c.link.name(),
            c.stiffness_n_per_m,
            c.cad_error_mm,
            o(c.first_touch_s),
            c.peak_force_n,
            c.bound_n,
            c.peak_ratio,
            o(c.settling_s),
            o(c.time_to_settled_s),
            o(c.rms_error_n),
            if c.faults.is_empty() {
                "—".to_string()
            } else {
                c.faults.join(",")
            },
            if c.lost_contact { "yes" } else { "no" },
        ));
    }
    s
}

/// Heat maps of the matrix: peak ratio, settling and time to settled, one PNG per metric,
/// controller and CAD error (rows: links, columns: stiffness). Returns the files written.
pub fn heatmaps(b: &ContactBench, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    let mut written = Vec::new();
    let mut controllers: Vec<&'static str> = b.cells.iter().map(|c| c.controller).collect();
    controllers.sort_unstable();
    controllers.dedup();
    let mut errors: Vec<f64> = b.cells.iter().map(|c| c.cad_error_mm).collect();
    errors.sort_by(f64::total_cmp);
    errors.dedup();
    let mut ks: Vec<f64> = b.cells.iter().map(|c| c.stiffness_n_per_m).collect();
    ks.sort_by(f64::total_cmp);
    ks.dedup();
    let links: Vec<LinkProfile> = LINKS
        .iter()
        .copied()
        .filter(|l| b.cells.iter().any(|c| c.link == *l))
        .collect();
    type Metric = (
        &'static str,
        &'static str,
        fn(&ContactCell) -> Option<f64>,
        (f64, f64),
    );
    let metrics: [Metric; 3] = [
        (
            "peak_ratio",
            "peak / bound",
            |c| Some(c.peak_ratio),
            (0.8, 1.3),
        ),
        (
            "settling",
            "settling from first touch (s)",
            |c| c.settling_s,
            (0.0, 1.5),
        ),
        (
            "time_to_settled",
            "approach start to settled (s)",
            |c| c.time_to_settled_s,
            (0.0, 5.0),
        ),
    ];
    for controller in &controllers {
        for &e in &errors {
            for (file, what, get, range) in &metrics {
                let values: Vec<Vec<Option<f64>>> = links
                    .iter()
                    .map(|l| {
                        ks.iter()
                            .map(|k| {
                                b.cells
                                    .iter()
                                    .find(|c| {
                                        c.controller == *controller
                                            && c.link == *l
                                            && c.cad_error_mm == e
                                            && c.stiffness_n_per_m == *k
                                    })
                                    .and_then(get)
                            })
                            .collect()
                    })
                    .collect();
                let path = dir.join(format!("{file}_{controller}_cad{e}mm.png"));
                crate::plot::category_heatmap(
                    &path,
                    &format!("{what}: {controller}, CAD error {e} mm"),
                    &links
                        .iter()
                        .map(|l| l.name().to_string())
                        .collect::<Vec<_>>(),
                    &ks.iter()
                        .map(|k| format!("{k:.0e} N/m"))
                        .collect::<Vec<_>>(),
                    &values,
                    *range,
                )?;
                written.push(path);
            }
        }
    }
    Ok(written)
}

/// The approach trade-off: for ΔF = `approach.max_excess_n` ∈ {0.25, 0.5, 1, 2, 4} N (the speed cap
/// lifted to 200 mm/s), the time from the top of the band to first touch against the peak force, at
/// 10⁶ N/m and 0 mm CAD error, fuzzy-PI, on `stream-1khz` and `hses-step`. Writes
/// `approach_tradeoff.png` in `dir`; returns (link, ΔF, approach s, peak N) per run.
pub fn approach_tradeoff(dir: &std::path::Path) -> Result<Vec<(LinkProfile, f64, f64, f64)>> {
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for link in [LinkProfile::Stream1Khz, LinkProfile::HsesStep] {
        let mut points = Vec::new();
        for excess in [0.25, 0.5, 1.0, 2.0, 4.0] {
            let mut spec = ExperimentSpec::new(Scenario::Contact, ControllerKind::FuzzyPi);
            spec.stiffness_n_per_m = Some(1e6);
            spec.config.approach.max_excess_n = excess;
            spec.config.approach.max_guarded_speed_mm_s = 200.0;
            spec.variant.link = link;
            let r = run_experiment(&spec, None)?;
            let (Some(a), Some(t0)) = (r.axes.first(), r.series.approach_time_s) else {
                continue;
            };
            let approach_s = a.first_touch_s - t0;
            points.push((approach_s, a.peak));
            rows.push((link, excess, approach_s, a.peak));
        }
        panels.push(crate::plot::Panel {
            y_desc: format!("peak force [N], {}", link.name()),
            series: vec![crate::plot::Series {
                label: "ΔF 0.25 … 4 N".into(),
                points,
            }],
            setpoint: Some(5.0),
            band: None,
        });
    }
    crate::plot::time_series(
        &dir.join("approach_tradeoff.png"),
        "peak force against approach time (x: band top to first touch, s), 10⁶ N/m",
        &panels,
        2,
    )?;
    Ok(rows)
}
