//! One closed-loop experiment: a scenario, a controller, a seed → metrics and a digest.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::simcell::SimCell;
use crate::testplant::{SpringCell, SpringPlant};
use crate::Result;
use cellctl_runtime::cell::Cell;
use cellctl_runtime::clock::SimClock;
use cellctl_runtime::config::{ControllerKind, LoopConfig};
use cellctl_runtime::force_loop::{run, RunOutcome};
use cellctl_runtime::metrics::{AxisMetrics, LogSeries};
use cellctl_runtime::path::{NominalPath, Waypoints};
use cellctl_runtime::record::{MemoryLog, RecordSink, Tee};
use cellctl_runtime::recorder::{Backpressure, McapRecorder};

pub use crate::scenarios::Scenario;

/// What to run.
#[derive(Debug, Clone)]
pub struct ExperimentSpec {
    /// Scenario.
    pub scenario: Scenario,
    /// Controller.
    pub controller: ControllerKind,
    /// Environment stiffness (N/m); `None` = the scenario's default.
    pub stiffness_n_per_m: Option<f64>,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Place-target offset for the `offset` scenario (mm, negative = lower than CAD).
    pub offset_mm: f64,
    /// Robot-base calibration error (mm, world frame).
    pub base_error_mm: [f64; 3],
    /// Loop configuration (the controller kind above overrides its `controller.kind`).
    pub config: LoopConfig,
    /// Build the scene from this CAD cell (cadpath) instead of the built-in one.
    pub cell: Option<std::path::PathBuf>,
    /// The link, the tool and the CAD error.
    pub variant: crate::scenarios::Variant,
    /// A sink each run's records also go to, opened at the run's start (the CLI's live view).
    pub live_view: Option<LiveSink>,
}

/// Opens the sink of one run (a live view). Kept a callback so that the lab, and the Python wheel
/// above it, link no I/O: `cellctl` hands in the live view of `cellctl-live`.
#[derive(Clone)]
pub struct LiveSink(
    #[allow(clippy::type_complexity)]
    std::sync::Arc<dyn Fn() -> std::result::Result<Box<dyn RecordSink>, String> + Send + Sync>,
);

impl LiveSink {
    /// A sink opened by `open` at the start of each run.
    pub fn new(
        open: impl Fn() -> std::result::Result<Box<dyn RecordSink>, String> + Send + Sync + 'static,
    ) -> Self {
        LiveSink(std::sync::Arc::new(open))
    }

    fn open(&self) -> Result<Box<dyn RecordSink>> {
        (self.0)().map_err(crate::Error::Sink)
    }
}

impl std::fmt::Debug for LiveSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LiveSink")
    }
}

impl ExperimentSpec {
    /// A spec with the scenario's defaults and the default loop configuration.
    pub fn new(scenario: Scenario, controller: ControllerKind) -> Self {
        ExperimentSpec {
            scenario,
            controller,
            stiffness_n_per_m: None,
            seed: 1,
            offset_mm: -10.0,
            base_error_mm: [0.0; 3],
            config: LoopConfig::default(),
            cell: None,
            variant: crate::scenarios::Variant::default(),
            live_view: None,
        }
    }

    /// The stiffness this run uses (N/m).
    pub fn stiffness(&self) -> f64 {
        self.stiffness_n_per_m
            .unwrap_or(self.scenario.default_stiffness_n_per_m())
    }

    /// The scenario's plant, nominal path and loop configuration for this spec (from its CAD cell
    /// when it names one).
    pub fn build(&self) -> Result<crate::scenarios::Built> {
        let k = self.stiffness();
        match &self.cell {
            Some(cell) => crate::scenarios::build_from_cell_with(
                self.scenario,
                cell,
                k,
                self.offset_mm,
                self.base_error_mm,
                self.seed,
                &self.config,
                &self.variant,
            ),
            None => crate::scenarios::build_with(
                self.scenario,
                k,
                self.offset_mm,
                self.base_error_mm,
                self.seed,
                &self.config,
                &self.variant,
            ),
        }
    }
}

/// What came out, in the units of the CLI's JSON.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentResult {
    /// `fuzzy-pi` or `pi`.
    pub controller: &'static str,
    /// Scenario name.
    pub scenario: &'static str,
    /// Environment stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// Seed.
    pub seed: u64,
    /// Contact happened.
    pub contact: bool,
    /// Largest contact force on the main controlled axis after contact (N), or the largest |F|
    /// without contact.
    pub peak_force_n: f64,
    /// Overshoot over the setpoint (%).
    pub overshoot_pct: Option<f64>,
    /// Settling time (s).
    pub settling_time_s: Option<f64>,
    /// Steady-state error (N).
    pub steady_state_error_n: Option<f64>,
    /// RMS error (N).
    pub rms_error_n: Option<f64>,
    /// The part was released at the target under force control.
    pub placed: bool,
    /// Latched fault causes.
    pub faults: Vec<&'static str>,
    /// Why the run ended.
    pub end: cellctl_runtime::record::EndReason,
    /// Exit code for this outcome.
    pub exit_code: i32,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall time of the run (s).
    pub wall_time_s: f64,
    /// Real-time factor (simulated s per wall s).
    pub real_time_factor: f64,
    /// SHA-256 of the recorded message stream.
    pub digest: String,
    /// Metrics of every selected axis.
    pub axes: Vec<AxisMetrics>,
    /// The largest compression of the suction cup's bellows in the run (mm; `None` without a
    /// bellows or a simulated plant). The plant refuses to go on past its stroke plus
    /// [`cellsim::STROKE_TOLERANCE_M`].
    pub max_bellows_compression_mm: Option<f64>,
    /// When the path entered its guarded approach (s; `None` for a path without one).
    pub approach_time_s: Option<f64>,
    /// The first touch on the main controlled axis after the start of the guarded approach (s;
    /// negative when the surface was met before it), as the contact benchmark reports it.
    pub first_touch_after_approach_s: Option<f64>,
    /// The unexpected contact a transfer met (`None`: none).
    pub collision: Option<cellctl_runtime::force_loop::CollisionReport>,
    /// The largest force beyond what the motion explains on the transfers (N): how close free
    /// motion came to `collision.margin_n`.
    pub transfer_peak_residual_n: Option<f64>,
    /// The run's events in order with their times (`t_s`, `kind` and the event's fields): the
    /// tare, mode changes, the guarded approach, first touch, contact, gain schedules, faults,
    /// the vacuum, the end — the `/events` channel of a recorded run.
    pub events: Vec<TimedEvent>,
    /// The controller-rate time series (not in the CLI JSON).
    #[serde(skip)]
    pub series: LogSeries,
    /// The loop's outcome (not in the CLI JSON).
    #[serde(skip)]
    pub outcome: Option<RunOutcome>,
}

/// One event of a run with its time.
#[derive(Debug, Clone, Serialize)]
pub struct TimedEvent {
    /// Run time (s).
    pub t_s: f64,
    /// The event (`kind` and its fields).
    #[serde(flatten)]
    pub event: cellctl_runtime::record::Event,
}

/// Runs `cell` along `path` with the simulated clock, recording to memory and optionally MCAP.
pub fn run_cell(
    spec: &ExperimentSpec,
    cfg: &LoopConfig,
    cell: &mut dyn Cell,
    path: &dyn NominalPath,
    record: Option<&Path>,
) -> Result<(RunOutcome, MemoryLog, f64)> {
    let mut cfg = cfg.clone();
    cfg.controller.kind = spec.controller;
    let mut clock = SimClock::new(cfg.schedule.tick_us as u64 * 1000);
    let mut log = MemoryLog::new(false);
    let mut live = spec.live_view.as_ref().map(LiveSink::open).transpose()?;
    let mut mcap = record
        .map(|p| McapRecorder::create(p, Backpressure::Lossless))
        .transpose()?;
    let start = Instant::now();
    let outcome = {
        let mut outputs = Tee(&mut mcap, &mut live);
        let mut tee = Tee(&mut log, &mut outputs);
        run(&cfg, cell, path, &mut clock, &mut tee)?
    };
    if let Some(m) = mcap {
        m.finish()?;
    }
    Ok((outcome, log, start.elapsed().as_secs_f64()))
}

/// Turns a finished run into the result record.
pub fn summarise(
    spec: &ExperimentSpec,
    outcome: RunOutcome,
    log: &MemoryLog,
    wall_time_s: f64,
    placed: bool,
) -> ExperimentResult {
    let series = LogSeries::from_records(&log.records);
    let axes = series.axis_metrics();
    let main = axes.first().copied();
    let events = log
        .records
        .iter()
        .filter_map(|r| match r {
            cellctl_runtime::record::Record::Event { t_ns, event } => Some(TimedEvent {
                t_s: *t_ns as f64 * 1e-9,
                event: *event,
            }),
            _ => None,
        })
        .collect();
    let approach_time_s = series.approach_time_s;
    let first_touch_after_approach_s = main
        .map(|m| m.first_touch_s)
        .zip(approach_time_s)
        .map(|(t, a)| t - a);
    ExperimentResult {
        controller: spec.controller.name(),
        scenario: spec.scenario.name(),
        stiffness_n_per_m: spec.stiffness(),
        seed: spec.seed,
        contact: outcome.contact_time_s.is_some(),
        peak_force_n: main.map_or(series.peak_force_magnitude_n(), |m| m.peak),
        overshoot_pct: main.map(|m| m.overshoot_pct),
        settling_time_s: main.and_then(|m| m.settling_time_s),
        steady_state_error_n: main.map(|m| m.steady_state_error),
        rms_error_n: main.map(|m| m.rms_error),
        placed,
        faults: outcome.faults.iter().map(|f| f.cause.name()).collect(),
        end: outcome.end,
        exit_code: outcome.exit_code,
        sim_time_s: outcome.time_s,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            outcome.time_s / wall_time_s
        } else {
            f64::INFINITY
        },
        digest: log.digest(),
        axes,
        max_bellows_compression_mm: None,
        approach_time_s,
        first_touch_after_approach_s,
        collision: outcome.collision,
        transfer_peak_residual_n: outcome.transfer_peak_residual_n,
        events,
        series,
        outcome: Some(outcome),
    }
}

/// Runs one experiment.
pub fn run_experiment(spec: &ExperimentSpec, record: Option<&Path>) -> Result<ExperimentResult> {
    let k = spec.stiffness();
    if !(k.is_finite() && k > 0.0) {
        return Err(crate::Error::Value {
            field: "stiffness_n_per_m",
            value: k.to_string(),
            expected: "a finite stiffness > 0 N/m",
        });
    }
    match spec.scenario {
        Scenario::SpringContact => {
            let plant = SpringPlant {
                stiffness_n_per_m: k,
                seed: spec.seed,
                ..SpringPlant::default()
            };
            let mut cell = SpringCell::new(plant);
            let path = Waypoints::vertical_approach([0.4, 0.0, 0.02], 0.03, 0.02, 1.0);
            let (outcome, log, wall) = run_cell(spec, &spec.config, &mut cell, &path, record)?;
            let placed = outcome.released;
            Ok(summarise(spec, outcome, &log, wall, placed))
        }
        scenario => {
            let built = spec.build()?;
            if spec.variant.plant == crate::fastplant::PlantKind::Fast {
                if scenario != Scenario::Contact {
                    return Err(crate::Error::Value {
                        field: "plant",
                        value: format!("fast, for the {} scenario", scenario.name()),
                        expected:
                            "the full plant (the fast plant models the contact scenario only)",
                    });
                }
                let mut cell = crate::fastplant::FastCell::new(&built.plant)?;
                let (outcome, log, wall) =
                    run_cell(spec, &built.config, &mut cell, &built.path, record)?;
                let mut result = summarise(spec, outcome, &log, wall, false);
                result.max_bellows_compression_mm = built
                    .plant
                    .bellows
                    .map(|_| cell.max_bellows_compression_m() * 1e3);
                return Ok(result);
            }
            let plant = cellsim::Plant::new(built.plant)?;
            let mut cell = SimCell::new(plant);
            let (outcome, log, wall) =
                run_cell(spec, &built.config, &mut cell, &built.path, record)?;
            let placed = outcome.released
                && built
                    .place_check
                    .is_some_and(|target| cup_rests_at(cell.plant(), target));
            let mut result = summarise(spec, outcome, &log, wall, placed);
            result.max_bellows_compression_mm = cell
                .plant()
                .config()
                .bellows
                .map(|_| cell.plant().max_bellows_compression_m() * 1e3);
            Ok(result)
        }
    }
}

/// True if cup 0 is free, upright within 5°, its bottom centre within 5 mm of `target` in x/y and
/// within 3 mm in z.
fn cup_rests_at(plant: &cellsim::Plant, target: [f64; 3]) -> bool {
    if plant.grasped().is_some() {
        return false;
    }
    let Some(p) = plant.cup_pose(0) else {
        return false;
    };
    let t = p.translation.vector;
    let tilt = (p.rotation * nalgebra::Vector3::z()).angle(&nalgebra::Vector3::z());
    let dxy = ((t.x - target[0]).powi(2) + (t.y - target[1]).powi(2)).sqrt();
    dxy < 0.005 && (t.z - target[2]).abs() < 0.003 && tilt < 5f64.to_radians()
}
