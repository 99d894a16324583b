//! The unexpected-contact grid: the contact cell's surface placed above the CAD band by 0–30 mm,
//! so the transfer down to the band meets it, on every link profile, with the bellows, for both
//! reactions; plus what the chain's physics bounds each peak by (`cellctl bench collision`).

use serde::Serialize;

use crate::bench::LINKS;
use crate::experiment::{run_experiment, ExperimentSpec, Scenario};
use crate::link::LinkProfile;
use crate::scenarios::Variant;
use crate::Result;
use cellctl_runtime::config::{CollisionReaction, ControllerKind, LoopConfig};
use cellctl_runtime::record::EndReason;

/// Heights of the surface above the band's top edge (mm).
pub const ABOVE_BAND_MM: [f64; 5] = [0.0, 5.0, 10.0, 20.0, 30.0];
/// Surface stiffnesses (N/m).
pub const STIFFNESSES: [f64; 3] = [1e3, 1e4, 1e6];

/// One cell of the grid.
#[derive(Debug, Clone, Serialize)]
pub struct CollisionCell {
    /// Link profile.
    pub link: LinkProfile,
    /// Surface stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// The surface above the band's top edge (mm; 0: at the edge, where the guarded part begins).
    pub above_band_mm: f64,
    /// The reaction configured.
    pub configured: CollisionReaction,
    /// The reaction taken (`None`: the contact came in the guarded part, a planned contact).
    pub reaction: Option<CollisionReaction>,
    /// Why the run ended.
    pub end: EndReason,
    /// Exit code.
    pub exit_code: i32,
    /// Latched faults.
    pub faults: Vec<&'static str>,
    /// The part was released (it must not be, on a surface the plan did not expect).
    pub released: bool,
    /// Peak filtered force on the tool axis from the first touch (N): what the sensor reads,
    /// the contact and the tool's inertia in the stop.
    pub peak_force_n: f64,
    /// The largest contact force the bellows carried: its stiffness × its largest compression (N).
    pub contact_force_n: f64,
    /// The chain's bound on the contact force: the margin plus k_s·v·τ, k_s the bellows in series with the
    /// surface, v the fastest planned speed at that height, τ the collision reaction time (N).
    pub bound_n: f64,
    /// The bellows' largest compression (mm).
    pub max_bellows_compression_mm: Option<f64>,
    /// Run time (s).
    pub sim_time_s: f64,
}

/// The grid and its summary.
#[derive(Debug, Clone, Serialize)]
pub struct CollisionBench {
    /// Every cell.
    pub cells: Vec<CollisionCell>,
    /// The largest peak (N).
    pub worst_peak_n: f64,
    /// Cells whose reading exceeds the 30 N, whose contact force exceeds the chain's bound
    /// by 10 %, with a fault other than the configured collision stop, with the part released, or
    /// with the bellows within 0.5 mm of its stroke.
    pub over_target: Vec<String>,
}

fn run_one(
    link: LinkProfile,
    k: f64,
    above_mm: f64,
    configured: CollisionReaction,
    plant: crate::fastplant::PlantKind,
) -> Result<CollisionCell> {
    let mut spec = ExperimentSpec::new(Scenario::Contact, ControllerKind::FuzzyPi);
    spec.stiffness_n_per_m = Some(k);
    spec.config = LoopConfig::default();
    spec.config.collision.transfer = configured;
    spec.variant = Variant {
        link,
        cad_error_mm: spec.config.approach.uncertainty_mm + above_mm,
        bellows: Some(true),
        plant,
        ..Default::default()
    };
    let r = run_experiment(&spec, None)?;
    let cfg = &spec.config;
    let info = crate::simcell::link_of(&link.servo());
    let tau = cellctl_runtime::approach::collision_reaction_s(cfg, &info);
    let fast = cfg.approach.fast_speed_mm_s * 1e-3;
    let v = if above_mm <= cfg.collision.above_band_mm {
        cellctl_runtime::approach::transfer_speed_m_s(cfg, &info)
    } else {
        fast
    };
    let b = cellsim::Bellows::default();
    let k_s = 1.0 / (1.0 / b.stiffness_n_per_m + 1.0 / k);
    Ok(CollisionCell {
        link,
        stiffness_n_per_m: k,
        above_band_mm: above_mm,
        configured,
        reaction: r.collision.map(|c| c.reaction),
        end: r.end,
        exit_code: r.exit_code,
        faults: r.faults.clone(),
        released: r.outcome.as_ref().is_some_and(|o| o.released),
        peak_force_n: r.peak_force_n,
        contact_force_n: b.stiffness_n_per_m * r.max_bellows_compression_mm.unwrap_or(0.0) * 1e-3,
        bound_n: cfg.collision.margin_n + k_s * v * tau,
        max_bellows_compression_mm: r.max_bellows_compression_mm,
        sim_time_s: r.sim_time_s,
    })
}

/// Runs the grid on `threads` threads.
pub fn collision_bench(
    plant: crate::fastplant::PlantKind,
    threads: usize,
) -> Result<CollisionBench> {
    let mut jobs = Vec::new();
    for link in LINKS {
        for k in STIFFNESSES {
            for above in ABOVE_BAND_MM {
                for reaction in [CollisionReaction::Comply, CollisionReaction::Stop] {
                    jobs.push((link, k, above, reaction));
                }
            }
        }
    }
    let cells = crate::bench::run_parallel(&jobs, threads, "bench collision", |&(l, k, a, r)| {
        run_one(l, k, a, r, plant)
    })?;
    let mut over = Vec::new();
    for c in &cells {
        let id = format!(
            "{} k={:e} +{} mm {}",
            c.link.name(),
            c.stiffness_n_per_m,
            c.above_band_mm,
            c.configured
        );
        let mut why = Vec::new();
        if c.peak_force_n > 30.0 {
            why.push(format!("peak {:.1} N > 30 N", c.peak_force_n));
        }
        if c.reaction.is_some() && c.contact_force_n > 1.1 * c.bound_n {
            why.push(format!(
                "contact {:.1} N over the bound {:.1} N",
                c.contact_force_n, c.bound_n
            ));
        }
        let stroke_mm = cellsim::Bellows::default().stroke_m * 1e3;
        if c.max_bellows_compression_mm
            .is_some_and(|m| m > stroke_mm - 0.5)
        {
            why.push("bellows at its stroke".into());
        }
        if c.faults.iter().any(|f| *f != "collision") {
            why.push(format!("faults {:?}", c.faults));
        }
        if c.released {
            why.push("released".into());
        }
        if !why.is_empty() {
            over.push(format!("{id}: {}", why.join(", ")));
        }
    }
    Ok(CollisionBench {
        worst_peak_n: cells.iter().map(|c| c.peak_force_n).fold(0.0, f64::max),
        cells,
        over_target: over,
    })
}

/// The grid as a Markdown table.
pub fn markdown(b: &CollisionBench) -> String {
    let mut s = String::from(
        "| link | k (N/m) | above band (mm) | configured | taken | end | exit | reading peak (N) | contact (N) | bound (N) | bellows (mm) |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in &b.cells {
        s.push_str(&format!(
            "| {} | {:.0e} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {} |\n",
            c.link.name(),
            c.stiffness_n_per_m,
            c.above_band_mm,
            c.configured,
            c.reaction.map_or("—".to_string(), |r| r.to_string()),
            c.end,
            c.exit_code,
            c.peak_force_n,
            c.contact_force_n,
            c.bound_n,
            c.max_bellows_compression_mm
                .map_or("—".to_string(), |m| format!("{m:.2}")),
        ));
    }
    s
}
