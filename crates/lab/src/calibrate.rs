//! `cellctl calibrate tool`: the tool's compliance from a measurement. The held part is pressed
//! slowly (1 mm/s) straight down onto a rigid surface; from the measured TCP and the tared force it
//! fits the series stiffness (the bellows on a rigid surface), the free stroke (where the slope
//! changes) and the bottomed stiffness, and writes the series stiffness into the loop's
//! configuration (`approach.tool_stiffness_n_per_m`).
//!
//! The press runs through any [`Cell`] ([`calibrate_cell`]): the simulated cell here (tested
//! against the plant's known bellows) or a live cell ticking on the real clock
//! (`cellctl_live::run::press_cell`, `cellctl calibrate tool --robot … --sensor …`). On a
//! move-and-wait link each step waits for the previous move to end, so every sample is at rest.
//! After the press the TCP goes back to where it started.

use nalgebra::Translation3;

use cellctl_runtime::cell::{Cell, Pose};
use cellctl_runtime::force_loop::VACUUM_OUTPUT;

use crate::simcell::SimCell;

/// What the press measured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ToolCalibration {
    /// Series stiffness from first contact to the end of the stroke (N/m).
    pub stiffness_n_per_m: f64,
    /// Travel from first contact to where the part bottoms out (mm); `None` if it did not bottom
    /// out before the force limit.
    pub stroke_mm: Option<f64>,
    /// Stiffness after the part bottomed out (N/m): the gripper, the sensor and the surface.
    pub bottomed_stiffness_n_per_m: Option<f64>,
    /// Samples of the press after first contact.
    pub samples: usize,
    /// Largest force of the press (N).
    pub peak_force_n: f64,
    /// RMS of the fit's residual (N).
    pub rms_residual_n: f64,
}

/// The press: speed, the force it stops at, how far it goes at most.
#[derive(Debug, Clone, Copy)]
pub struct Press {
    /// Pressing speed (m/s).
    pub speed_m_s: f64,
    /// The press stops when the tared force exceeds this (N).
    pub max_force_n: f64,
    /// … or after this travel (m).
    pub max_travel_m: f64,
    /// A force above this is contact (N).
    pub contact_n: f64,
}

impl Default for Press {
    fn default() -> Self {
        Press {
            speed_m_s: 0.001,
            max_force_n: 40.0,
            max_travel_m: 0.025,
            contact_n: 0.2,
        }
    }
}

/// Presses through `cell`, its TCP starting above a rigid surface with the part held, ticking the
/// cell every `dt_s` and commanding every `command_every` ticks; returns (TCP z, tared Fz pressing
/// down) per command.
pub fn press(
    cell: &mut dyn Cell,
    dt_s: f64,
    command_every: u64,
    p: &Press,
) -> crate::Result<Vec<(f64, f64)>> {
    cell.set_output(VACUUM_OUTPUT, true)?;
    let start = cell.measured_tcp();
    let mut tick = 0u64;
    let mut seq = 0u64;
    // Settle and tare: the mean Fz over 0.3 s at rest (weight and bias).
    let mut tare = 0.0;
    let mut n = 0.0f64;
    let settle_ticks = (0.5 / dt_s) as u64;
    for _ in 0..settle_ticks {
        tick += 1;
        cell.tick(tick, dt_s)?;
        if let Some(w) = cell.latest_wrench() {
            if tick > settle_ticks * 2 / 5 {
                tare += w.wrench[2];
                n += 1.0;
            }
        }
    }
    let tare = tare / n.max(1.0);
    let mut out = Vec::new();
    let step_m = p.speed_m_s * dt_s * command_every as f64;
    let mut depth = 0.0;
    let mut force = 0.0;
    let run = |cell: &mut dyn Cell, tick: &mut u64, force: &mut f64| -> crate::Result<()> {
        for _ in 0..command_every {
            *tick += 1;
            cell.tick(*tick, dt_s)?;
            if let Some(w) = cell.latest_wrench() {
                // The tool points down: pressing lowers +Fz (the reaction holds the tool up).
                *force = tare - w.wrench[2];
            }
        }
        Ok(())
    };
    // The force of the previous step: past half the limit the press also stops where two more
    // steps like the last one would pass it, so a bottomed-out tool behind a slow link does not
    // overshoot the limit.
    let mut previous = 0.0;
    while depth < p.max_travel_m
        && force < p.max_force_n
        && !(force > 0.5 * p.max_force_n
            && force + 2.0 * (force - previous).max(0.0) >= p.max_force_n)
    {
        // A move-and-wait link takes the next step once the previous move has ended.
        if cell.robot_running() {
            run(cell, &mut tick, &mut force)?;
            continue;
        }
        depth += step_m;
        let target = Pose::from_parts(
            Translation3::from(start.translation.vector - nalgebra::Vector3::z() * depth),
            start.rotation,
        );
        seq += 1;
        cell.command_tcp(seq, &target)?;
        previous = force;
        run(cell, &mut tick, &mut force)?;
        if !cell.robot_running() {
            out.push((cell.measured_tcp().translation.z, force));
        }
    }
    // Back up to the start at 10 mm/s in the same small steps, off the surface.
    let back_step_m = RETRACT_M_S * dt_s * command_every as f64;
    while depth > 0.0 {
        if !cell.robot_running() {
            depth = (depth - back_step_m).max(0.0);
            let target = Pose::from_parts(
                Translation3::from(start.translation.vector - nalgebra::Vector3::z() * depth),
                start.rotation,
            );
            seq += 1;
            cell.command_tcp(seq, &target)?;
        }
        let mut ignored = 0.0;
        run(cell, &mut tick, &mut ignored)?;
    }
    Ok(out)
}

/// The retract's speed (m/s).
const RETRACT_M_S: f64 = 0.01;

/// Presses through `cell` ([`press`]) and fits the result ([`fit`]).
pub fn calibrate_cell(
    cell: &mut dyn Cell,
    dt_s: f64,
    command_every: u64,
    p: &Press,
) -> crate::Result<ToolCalibration> {
    let samples = press(cell, dt_s, command_every, p)?;
    fit(&samples, p.contact_n)
}

/// Samples in a row above the threshold that make a contact.
pub const CONTACT_SAMPLES: usize = 3;

/// Fits the press: contact where the force first stays above `contact_n` ([`CONTACT_SAMPLES`]
/// samples in a row), then two lines, the first
/// through the contact point and the second continuous with it, the breakpoint where their squared
/// residual is least.
pub fn fit(samples: &[(f64, f64)], contact_n: f64) -> crate::Result<ToolCalibration> {
    // Contact is a sustained force: the first of CONTACT_SAMPLES samples in a row above the
    // threshold (one spike — a live link's stalled tick, a late reading — is not a contact).
    let first = samples
        .windows(CONTACT_SAMPLES)
        .position(|w| w.iter().all(|(_, f)| *f > contact_n))
        .ok_or(crate::Error::Value {
            field: "press",
            value: "no contact".into(),
            expected: "a press that reaches the surface within its travel",
        })?;
    // The contact point: the zero-force crossing of a line through the contact samples below
    // five times the threshold, so the threshold does not shorten the stroke.
    let tail: Vec<(f64, f64)> = samples[first..].to_vec();
    if tail.len() < 8 {
        return Err(crate::Error::Value {
            field: "press",
            value: format!("{} samples after contact", tail.len()),
            expected: "at least 8 samples in contact (a slower press)",
        });
    }
    let low: Vec<(f64, f64)> = tail
        .iter()
        .copied()
        .take_while(|(_, f)| *f < 5.0 * contact_n)
        .collect();
    let z_contact = if low.len() >= 3 {
        let n = low.len() as f64;
        let (mz, mf) = low
            .iter()
            .fold((0.0, 0.0), |(a, b), (z, f)| (a + z / n, b + f / n));
        let (szf, szz) = low.iter().fold((0.0, 0.0), |(a, b), (z, f)| {
            (a + (z - mz) * (f - mf), b + (z - mz) * (z - mz))
        });
        let slope = szf / szz;
        if slope.is_finite() && slope < 0.0 {
            mz - mf / slope
        } else {
            tail[0].0
        }
    } else {
        tail[0].0
    };
    let pts: Vec<(f64, f64)> = tail.iter().map(|(z, f)| (z_contact - z, *f)).collect();
    let through_origin = |s: &[(f64, f64)]| {
        let (sxy, sxx) = s
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x * y, b + x * x));
        sxy / sxx
    };
    let line_sse = |s: &[(f64, f64)], k: f64, x0: f64, y0: f64| {
        s.iter()
            .map(|(x, y)| (y - (y0 + k * (x - x0))).powi(2))
            .sum::<f64>()
    };
    let k_all = through_origin(&pts);
    let mut best = (line_sse(&pts, k_all, 0.0, 0.0), None, k_all);
    for b in 4..pts.len().saturating_sub(3) {
        let (a, c) = pts.split_at(b);
        let k1 = through_origin(a);
        let (xb, yb) = (pts[b - 1].0, k1 * pts[b - 1].0);
        let shifted: Vec<(f64, f64)> = c.iter().map(|(x, y)| (x - xb, y - yb)).collect();
        let k2 = through_origin(&shifted);
        let sse = line_sse(a, k1, 0.0, 0.0) + line_sse(c, k2, xb, yb);
        if sse < best.0 {
            best = (sse, Some((xb, k2)), k1);
        }
    }
    let (sse, knee, k1) = best;
    // A knee only where the second slope is clearly the stiffer one (bottoming out).
    let knee = knee.filter(|(_, k2)| *k2 > 3.0 * k1);
    let (stiffness, stroke, bottomed) = match knee {
        Some((xb, k2)) => (k1, Some(xb * 1e3), Some(k2)),
        None => (k_all, None, None),
    };
    Ok(ToolCalibration {
        stiffness_n_per_m: stiffness,
        stroke_mm: stroke,
        bottomed_stiffness_n_per_m: bottomed,
        samples: pts.len(),
        peak_force_n: pts.iter().fold(0.0f64, |m, (_, f)| m.max(*f)),
        rms_residual_n: (sse / pts.len() as f64).sqrt(),
    })
}

/// Calibrates the simulated cell's tool: `bellows` (or the scenario's default) over a 10⁷ N/m
/// surface 3 mm below the held part.
pub fn calibrate_simulated(bellows: Option<cellsim::Bellows>) -> crate::Result<ToolCalibration> {
    let mut plant = cellsim::PlantConfig {
        bellows: Some(bellows.unwrap_or_default()),
        ..Default::default()
    };
    let top = crate::scenarios::PLACE_TARGET_M[2];
    let [x, y, _] = crate::scenarios::PLACE_TARGET_M;
    let cup = cellsim::CupSpec::at("cup1", [x, y, top + 0.003]);
    plant.start_tcp = Pose::from_parts(
        Translation3::new(x, y, top + 0.003 + cup.height_m),
        cellctl_runtime::path::tool_down(),
    );
    plant.cups.push(cup);
    let k = 1e7;
    plant.obstacles.push(cellsim::ObstacleSpec {
        name: "surface".into(),
        shape: cellsim::ObstacleShape::Box {
            half_extents_m: [0.08, 0.08, 0.01],
        },
        pose: Pose::from_parts(
            Translation3::new(x, y, top - 0.01),
            nalgebra::UnitQuaternion::identity(),
        ),
        mass_kg: 0.5,
        mount: cellsim::Mount::Spring {
            axis: [0.0, 0.0, -1.0],
            stiffness_n_per_m: k,
            damping_n_s_per_m: 2.0 * (k * 0.5f64).sqrt(),
        },
    });
    let dt = plant.physics_dt_s;
    let mut cell = SimCell::new(cellsim::Plant::new(plant)?);
    let p = Press::default();
    let samples = press(&mut cell, dt, (0.001 / dt).round() as u64, &p)?;
    fit(&samples, p.contact_n)
}
