//! The paper's experiment and its variations, as rapier scenes with their CAD paths.
//!
//! Cell layout (world = robot base frame unless a calibration error is injected; metres, Z up): the
//! table top at z = 0; a tray on the table whose top is the place target at (0.55, 0, 0.02); a
//! plastic cup (r 35 mm, h 90 mm, 30 g) held by the suction gripper at the start, above the pick
//! area at (0.30, 0.20). The CAD path lifts nothing (the cup is already picked), transfers to 40 mm
//! above the CAD place point, then descends at a constant 20 mm/s to 20 mm below it (a guarded
//! move: contact ends it wherever it happens).

use cellsim::{CupSpec, Mount, ObstacleShape, ObstacleSpec, PlantConfig, Pose};
use nalgebra::Translation3;

use crate::Result;
use cellctl_runtime::config::{AfterContact, LoopConfig};
use cellctl_runtime::path::{Interp, Waypoints};

/// The scenarios `cellctl experiment` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scenario {
    /// The paper: a hammer lies where the cup meets it; force control holds 5 N down on it.
    Hammer,
    /// No foreign object: the cup is placed on the tray under force control and released.
    Free,
    /// The tray is `offset_mm` lower (negative) or higher than in CAD; force control completes the
    /// placement.
    Offset,
    /// Lateral contact: the cup is pushed sideways against a wall, Fx held at 5 N.
    StiffWall,
    /// The runtime's test plant (no rapier): a vertical approach onto a spring surface.
    SpringContact,
    /// The contact benchmark's cell: the held cup pressed with 5 N onto a block of stiffness k whose
    /// top the CAD places at the place target (really `cad_error_mm` higher), through the CAD-aware
    /// guarded approach.
    Contact,
}

impl Scenario {
    /// CLI/JSON name.
    pub fn name(self) -> &'static str {
        cellctl_runtime::named::Named::name(self)
    }

    /// The environment stiffness used when none is given (N/m).
    pub fn default_stiffness_n_per_m(self) -> f64 {
        match self {
            Scenario::Hammer => 2e4,
            Scenario::Free | Scenario::Offset => 5e4,
            Scenario::StiffWall => 1e5,
            Scenario::SpringContact => 1e4,
            Scenario::Contact => 1e5,
        }
    }

    /// Whether the held part hangs on the suction cup's bellows unless told otherwise: in every
    /// vertical placement (the bellows is axial; the lateral push of `stiff-wall` meets the rigid
    /// cup lip).
    pub fn default_bellows(self) -> bool {
        !matches!(self, Scenario::StiffWall | Scenario::SpringContact)
    }
}

cellctl_runtime::named_enum!(Scenario, "scenario", {
    Hammer => "hammer",
    Free => "free",
    Offset => "offset",
    StiffWall => "stiff-wall",
    SpringContact => "spring-contact",
    Contact => "contact",
});

/// What a scenario is run through: the robot link, the tool, the CAD's error.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Variant {
    /// The robot link.
    pub link: crate::link::LinkProfile,
    /// The suction cup's bellows on (`Some(true)`), off (a rigid grasp), or the scenario's default.
    pub bellows: Option<bool>,
    /// How much higher than the CAD says the contact surface really is (mm; `contact` only).
    pub cad_error_mm: f64,
    /// The link the guarded speed is planned for, when it is not the plant's own (a live run
    /// plans for the link it measured).
    pub assumed_link: Option<cellctl_runtime::cell::LinkInfo>,
    /// The link's real transport delay as a multiple of the profile's (`None` = 1). The guarded
    /// speed stays planned for the profile's own delay: the cell's latency differs from the
    /// datasheet's.
    pub delay_scale: Option<f64>,
    /// The real mass of the held part (kg; `None` = the CAD's). The loop's payload compensation
    /// keeps the CAD mass.
    pub payload_mass_kg: Option<f64>,
    /// The sensor's force noise standard deviation (N; `None` = the sensor's default).
    pub sensor_noise_n: Option<f64>,
    /// The sensor's force bias (N, sensor frame; `None` = the sensor's default).
    pub sensor_bias_n: Option<[f64; 3]>,
    /// The plant that judges the run (the fast one models the `contact` scenario only).
    pub plant: crate::fastplant::PlantKind,
}

impl Variant {
    /// Checks the uncertain inputs: each a finite value in its physical range.
    pub fn validate(&self) -> Result<()> {
        let check = |field: &'static str, v: Option<f64>, ok: fn(f64) -> bool, expected| match v {
            Some(x) if !(x.is_finite() && ok(x)) => Err(crate::Error::Value {
                field,
                value: x.to_string(),
                expected,
            }),
            _ => Ok(()),
        };
        check(
            "cad_error_mm",
            Some(self.cad_error_mm),
            |_| true,
            "a finite CAD error (mm)",
        )?;
        check(
            "delay_scale",
            self.delay_scale,
            |x| x >= 0.0,
            "a finite delay factor >= 0",
        )?;
        check(
            "payload_mass_kg",
            self.payload_mass_kg,
            |x| x > 0.0,
            "a finite mass > 0 kg",
        )?;
        check(
            "sensor_noise_n",
            self.sensor_noise_n,
            |x| x >= 0.0,
            "a finite noise >= 0 N",
        )?;
        for b in self.sensor_bias_n.into_iter().flatten() {
            check("sensor_bias_n", Some(b), |_| true, "finite biases (N)")?;
        }
        Ok(())
    }
}

/// The plant-side uncertainties of `variant`, applied after the loop was configured from the CAD
/// so that the loop does not know them.
fn apply_uncertainty(plant: &mut PlantConfig, variant: &Variant) -> Result<()> {
    variant.validate()?;
    if let Some(f) = variant.delay_scale {
        plant.servo.delay_s *= f;
    }
    if let (Some(m), Some(held)) = (variant.payload_mass_kg, plant.cups.first_mut()) {
        held.mass_kg = m;
    }
    if let Some(n) = variant.sensor_noise_n {
        plant.sensor.noise_force_n = n;
    }
    if let Some(b) = variant.sensor_bias_n {
        plant.sensor.bias[..3].copy_from_slice(&b);
    }
    Ok(())
}

/// The speeds a path is planned with (m/s).
#[derive(Debug, Clone, Copy)]
struct Speeds {
    /// Through the band ([`cellctl_runtime::approach::guarded_speed_m_s`]).
    guarded: f64,
    /// Down to the band from `collision.above_band_mm` above it
    /// ([`cellctl_runtime::approach::transfer_speed_m_s`]).
    transfer: f64,
}

/// The link, the tool and the guarded speed applied to a built scene; returns the speeds.
fn apply_variant(
    scenario: Scenario,
    plant: &mut PlantConfig,
    config: &mut LoopConfig,
    variant: &Variant,
) -> Speeds {
    plant.servo = variant.link.servo();
    if variant.bellows.unwrap_or(scenario.default_bellows()) {
        plant.bellows = Some(cellsim::Bellows::default());
    } else {
        plant.bellows = None;
        // The loop's model of the tool must be the tool.
        config.approach.tool_stiffness_n_per_m = 0.0;
    }
    let link = variant
        .assumed_link
        .unwrap_or_else(|| crate::simcell::link_of(&plant.servo));
    Speeds {
        guarded: cellctl_runtime::approach::guarded_speed_m_s(config, &link),
        transfer: cellctl_runtime::approach::transfer_speed_m_s(config, &link),
    }
}

/// The descent from `from` (reached at `t_from`) straight down to `top_z`, the band's top edge, as
/// waypoints: minimum jerk at `fast` peak speed, and, when the transfer speed is slower, the last
/// `above_m` at that speed (minimum jerk with that peak), so a surface up to `above_m` above the
/// band is met slowly enough to stop. Returns the waypoints and the time `top_z` is reached.
fn descent(
    from: [f64; 3],
    t_from: f64,
    top_z: f64,
    fast: f64,
    speeds: Speeds,
    above_m: f64,
) -> (Vec<([f64; 3], f64, Interp)>, f64) {
    let peak = cadpath::trajectory::MIN_JERK_PEAK;
    let [x, y, z] = from;
    let slow_from = (top_z + above_m).min(z);
    if speeds.transfer >= fast * (1.0 - 1e-9) || slow_from <= top_z {
        let t_top = t_from + peak * (z - top_z).abs() / fast;
        return (vec![([x, y, top_z], t_top, Interp::MinJerk)], t_top);
    }
    let mut out = Vec::new();
    let mut t = t_from;
    if slow_from < z {
        t += peak * (z - slow_from) / fast;
        out.push(([x, y, slow_from], t, Interp::MinJerk));
    }
    t += peak * (slow_from - top_z) / speeds.transfer;
    out.push(([x, y, top_z], t, Interp::MinJerk));
    (out, t)
}

/// CAD place point of the cup's bottom centre (m).
pub const PLACE_TARGET_M: [f64; 3] = [0.55, 0.0, 0.02];
/// Start TCP (m).
const START_M: [f64; 3] = [0.30, 0.20, 0.25];
const CUP_HEIGHT_M: f64 = 0.09;
const TRAY_HALF_M: [f64; 3] = [0.08, 0.08, 0.01];
const TRAY_MASS_KG: f64 = 0.5;

/// A built scenario: the plant, the CAD path, the loop configuration it needs, and where the cup
/// should end up if it is placed.
#[derive(Debug)]
pub struct Built {
    /// The plant.
    pub plant: PlantConfig,
    /// The nominal (CAD) path.
    pub path: Waypoints,
    /// The loop configuration (the caller's, with the scenario's axis selection and contact policy).
    pub config: LoopConfig,
    /// Bottom centre where a placed cup must rest, if this scenario places (the real tray top).
    pub place_check: Option<[f64; 3]>,
}

/// The default plant with the sensor seed and a robot-base calibration error (mm).
fn base_plant(seed: u64, base_error_mm: [f64; 3]) -> PlantConfig {
    let mut plant = PlantConfig::default();
    plant.sensor.seed = seed;
    plant.robot_base = Pose::translation(
        base_error_mm[0] * 1e-3,
        base_error_mm[1] * 1e-3,
        base_error_mm[2] * 1e-3,
    );
    plant
}

/// `cfg` for a tool carrying the plant's first cup: gravity compensation for tool + cup, and a
/// contact threshold above the inertial loads of the transfer.
fn carrying_cup(cfg: &LoopConfig, plant: &PlantConfig) -> LoopConfig {
    let mut config = cfg.clone();
    config.conditioning.tool_mass_kg = plant.tool.mass_kg + plant.cups[0].mass_kg;
    config.conditioning.tool_com_m = plant.tool.com_m();
    config.contact.threshold_n = config.contact.threshold_n.max(2.0);
    config
}

/// The loop's configuration for carrying the plant's first cup through `variant` (the loop
/// configured from the CAD, then the plant's uncertainties applied); returns it with the guarded
/// speed (m/s).
fn configure(
    scenario: Scenario,
    cfg: &LoopConfig,
    plant: &mut PlantConfig,
    variant: &Variant,
) -> Result<(LoopConfig, Speeds)> {
    let mut config = carrying_cup(cfg, plant);
    let speeds = apply_variant(scenario, plant, &mut config, variant);
    apply_uncertainty(plant, variant)?;
    Ok((config, speeds))
}

fn spring(axis: [f64; 3], k: f64, mass_kg: f64) -> Mount {
    Mount::Spring {
        axis,
        stiffness_n_per_m: k,
        // critically damped with the obstacle's own mass
        damping_n_s_per_m: 2.0 * (k * mass_kg).sqrt(),
    }
}

fn tray(top_z: f64, k: f64) -> ObstacleSpec {
    ObstacleSpec {
        name: "tray".into(),
        shape: ObstacleShape::Box {
            half_extents_m: TRAY_HALF_M,
        },
        pose: Pose::translation(PLACE_TARGET_M[0], PLACE_TARGET_M[1], top_z - TRAY_HALF_M[2]),
        mass_kg: TRAY_MASS_KG,
        mount: spring([0.0, 0.0, -1.0], k, TRAY_MASS_KG),
    }
}

/// The hammer lying on a surface at height `z` (1 mm above it: its own mount is its support), its
/// handle under a descent at (`x`, `y`), on a spring of stiffness `k`.
fn hammer_on(x: f64, y: f64, z: f64, k: f64) -> ObstacleSpec {
    ObstacleSpec {
        name: "hammer".into(),
        shape: ObstacleShape::HAMMER,
        pose: Pose::translation(x - 0.15, y + 0.01, z + 0.001),
        mass_kg: 0.6,
        mount: spring([0.0, 0.0, -1.0], k, 0.6),
    }
}

/// The lateral-contact scene: the tray, a wall of stiffness `k` across +X, and the path that pushes
/// the cup sideways into it (guarded from 3.2 s).
fn stiff_wall(plant: &mut PlantConfig, k: f64, y: f64, place_tcp_z: f64) -> Result<Waypoints> {
    plant.obstacles.push(tray(PLACE_TARGET_M[2], 5e4));
    let face_x = 0.64;
    let half = [0.01, 0.12, 0.12];
    plant.obstacles.push(ObstacleSpec {
        name: "wall".into(),
        shape: ObstacleShape::Box {
            half_extents_m: half,
        },
        pose: Pose::translation(face_x + half[0], y, 0.03 + half[2]),
        mass_kg: 2.0,
        mount: spring([1.0, 0.0, 0.0], k, 2.0),
    });
    let z = place_tcp_z + 0.06;
    let from_x = face_x - 0.035 - 0.03;
    let to_x = face_x - 0.035 + 0.02;
    Ok(Waypoints::down_through(
        &[
            (START_M, 0.0, Interp::MinJerk),
            ([from_x, y, START_M[2]], 2.0, Interp::MinJerk),
            ([from_x, y, z], 3.2, Interp::MinJerk),
            ([to_x, y, z], 3.2 + (to_x - from_x) / 0.02, Interp::Linear),
        ],
        true,
    )?
    .guarded_from(3.2))
}

/// Builds `scenario` with environment stiffness `k`, place-target offset `offset_mm` (offset
/// scenario only), robot-base calibration error `base_error_mm`, sensor seed `seed`, on top of `cfg`,
/// through the default link with the scenario's default tool.
pub fn build(
    scenario: Scenario,
    k: f64,
    offset_mm: f64,
    base_error_mm: [f64; 3],
    seed: u64,
    cfg: &LoopConfig,
) -> Result<Built> {
    build_with(
        scenario,
        k,
        offset_mm,
        base_error_mm,
        seed,
        cfg,
        &Variant::default(),
    )
}

/// [`build`] through `variant`'s link, tool and CAD error.
pub fn build_with(
    scenario: Scenario,
    k: f64,
    offset_mm: f64,
    base_error_mm: [f64; 3],
    seed: u64,
    cfg: &LoopConfig,
    variant: &Variant,
) -> Result<Built> {
    let mut plant = base_plant(seed, base_error_mm);
    plant.start_tcp = Pose::from_parts(
        Translation3::new(START_M[0], START_M[1], START_M[2]),
        cellctl_runtime::path::tool_down(),
    );
    // The cup hangs under the suction point at the start; the vacuum (on from the first command)
    // grasps it on the first step.
    let start_world = plant.robot_base * plant.start_tcp;
    let t = start_world.translation.vector;
    plant
        .cups
        .push(CupSpec::at("cup1", [t.x, t.y, t.z - CUP_HEIGHT_M]));

    let (mut config, speeds) = configure(scenario, cfg, &mut plant, variant)?;
    let v_guard = speeds.guarded;

    let place_tcp_z = PLACE_TARGET_M[2] + CUP_HEIGHT_M;
    let (x, y) = (PLACE_TARGET_M[0], PLACE_TARGET_M[1]);
    let hover = [x, y, START_M[2]];
    let search_from = place_tcp_z + 0.04;
    let search_to = place_tcp_z - 0.02;
    let search_s = (search_from - search_to) / v_guard;
    // The guarded approach is the linear search; the descent above it is a transfer.
    let vertical = |t_hover: f64| -> Result<Waypoints> {
        Ok(Waypoints::down_through(
            &[
                (START_M, 0.0, Interp::MinJerk),
                (hover, t_hover, Interp::MinJerk),
                ([x, y, search_from], t_hover + 1.2, Interp::MinJerk),
                ([x, y, search_to], t_hover + 1.2 + search_s, Interp::Linear),
            ],
            true,
        )?
        .guarded_from(t_hover + 1.2))
    };
    let mut place_check = None;
    let mut selection = [false; 6];
    let mut setpoint = [0.0; 6];
    let path = match scenario {
        Scenario::Hammer => {
            plant.obstacles.push(tray(PLACE_TARGET_M[2], 5e4));
            // The hammer lies on the tray (1 mm above it: its own mount is its support), its
            // handle under the cup's descent.
            plant.obstacles.push(hammer_on(x, y, PLACE_TARGET_M[2], k));
            selection[2] = true;
            setpoint[2] = 5.0;
            config.contact.after = AfterContact::HoldThenEnd;
            vertical(2.0)?
        }
        Scenario::Free | Scenario::Offset => {
            let dz = if scenario == Scenario::Offset {
                offset_mm * 1e-3
            } else {
                0.0
            };
            let top = PLACE_TARGET_M[2] + dz;
            plant.obstacles.push(tray(top, k));
            place_check = Some([x, y, top]);
            selection[2] = true;
            setpoint[2] = 5.0;
            config.contact.after = AfterContact::HoldThenRelease;
            config.contact.hold_s = config.contact.hold_s.min(1.0);
            vertical(2.0)?
        }
        Scenario::StiffWall => {
            // The lateral push runs at a fixed 20 mm/s, outside the guarded-approach rule: at
            // 10⁵ N/m its impact needs the configured (fast) gains, not the scheduled ones.
            config.adapt.enabled = false;
            selection[0] = true;
            setpoint[0] = 5.0;
            config.contact.after = AfterContact::HoldThenEnd;
            stiff_wall(&mut plant, k, y, place_tcp_z)?
        }
        Scenario::Contact => {
            // The block's CAD top is the place target; really it is `cad_error_mm` higher.
            let top = PLACE_TARGET_M[2] + variant.cad_error_mm * 1e-3;
            plant.obstacles.push(tray(top, k));
            selection[2] = true;
            setpoint[2] = 5.0;
            config.contact.after = AfterContact::HoldThenEnd;
            guarded_approach(&config, hover, place_tcp_z, speeds)?
        }
        Scenario::SpringContact => {
            return Err(crate::Error::Value {
                field: "scenario",
                value: "spring-contact".into(),
                expected: "a rapier scenario (spring-contact runs on the test plant)",
            })
        }
    };
    config.controller.selection = selection;
    config.controller.setpoint = setpoint;
    Ok(Built {
        plant,
        path,
        config,
        place_check,
    })
}

/// The CAD-aware approach: the transfer to `hover`, fast (minimum jerk at `approach.fast_speed_mm_s`
/// peak) down to the top of the band ±`approach.uncertainty_mm` around the CAD contact
/// `contact_tcp_z`, then guarded at `v_guard` through the band and 10 mm beyond it.
fn guarded_approach(
    cfg: &LoopConfig,
    hover: [f64; 3],
    contact_tcp_z: f64,
    speeds: Speeds,
) -> Result<Waypoints> {
    let a = &cfg.approach;
    let band = a.uncertainty_mm * 1e-3;
    let top = contact_tcp_z + band;
    let bottom = contact_tcp_z - band - 0.01;
    let fast = a.fast_speed_mm_s * 1e-3;
    let t_hover = 2.0;
    let above = cfg.collision.above_band_mm * 1e-3;
    let (down, t_top) = descent(hover, t_hover, top, fast, speeds, above);
    let (x, y) = (hover[0], hover[1]);
    let mut points = vec![
        (START_M, 0.0, Interp::MinJerk),
        (hover, t_hover, Interp::MinJerk),
    ];
    points.extend(down);
    points.push((
        [x, y, bottom],
        t_top + (top - bottom) / speeds.guarded,
        Interp::Linear,
    ));
    Ok(Waypoints::down_through(&points, true)?.guarded_from(t_top))
}

/// Builds `scenario` from a CAD cell (`cell.toml` / glTF) planned by cadpath: the table, the other
/// cups and the fixed obstacles come from the cell model; the part under the first place target
/// becomes the compliant tray (stiffness `k` for free/offset); the CAD path is the first part's
/// transfer from its lift point to above its target, sampled from cadpath's timed trajectory, followed
/// by the guarded descent (the CAD job's own place move, at the guarded speed). `hammer` lays the
/// hammer on the first target. `stiff-wall` is not available from a cell.
pub fn build_from_cell(
    scenario: Scenario,
    cell: &std::path::Path,
    k: f64,
    offset_mm: f64,
    base_error_mm: [f64; 3],
    seed: u64,
    cfg: &LoopConfig,
) -> Result<Built> {
    build_from_cell_with(
        scenario,
        cell,
        k,
        offset_mm,
        base_error_mm,
        seed,
        cfg,
        &Variant::default(),
    )
}

/// [`build_from_cell`] through `variant`'s link and tool.
#[allow(
    clippy::too_many_arguments,
    reason = "the scenario's knobs, each a plain number"
)]
pub fn build_from_cell_with(
    scenario: Scenario,
    cell: &std::path::Path,
    k: f64,
    offset_mm: f64,
    base_error_mm: [f64; 3],
    seed: u64,
    cfg: &LoopConfig,
    variant: &Variant,
) -> Result<Built> {
    use cadpath::plan::Shape;
    let cad = |source: cadpath::CadError| crate::Error::Cad {
        path: cell.to_path_buf(),
        source: Box::new(source),
    };
    let missing = |message: String| crate::Error::CellPlan {
        path: cell.to_path_buf(),
        message,
    };
    if matches!(
        scenario,
        Scenario::StiffWall | Scenario::SpringContact | Scenario::Contact
    ) {
        return Err(crate::Error::Value {
            field: "scenario",
            value: scenario.name().into(),
            expected: "hammer, free or offset with --cell",
        });
    }
    let plan = cadpath::plan::plan_file(cell).map_err(cad)?;
    let kin = cadpath::plan::kinematics_for(cell, None).map_err(cad)?;
    let (spec_parts, first) = cadpath::plan::resolved_parts(cell).map_err(cad)?;
    let part = &plan.parts[0];
    let (px, py, place_z) = (
        part.place_mount[0] * 1e-3,
        part.place_mount[1] * 1e-3,
        part.place_mount[2] * 1e-3,
    );
    let speeds = {
        let mut probe = cfg.clone();
        let mut plant = PlantConfig::default();
        apply_variant(scenario, &mut plant, &mut probe, variant)
    };
    let (path, start_tcp) = cad_path(&plan, &kin, speeds, cfg).map_err(|e| match e {
        CadPathError::Cad(source) => cad(source),
        CadPathError::Missing(m) => missing(m),
        CadPathError::Runtime(e) => e.into(),
    })?;
    let mut plant = base_plant(seed, base_error_mm);
    plant.start_tcp = start_tcp;
    let held = &spec_parts[first];
    let held_h = match held.shape {
        Shape::Box { size_m } => size_m[2],
        Shape::Cylinder { height_m, .. } => height_m,
        Shape::Frame => CUP_HEIGHT_M,
    };
    let start_world = plant.robot_base * plant.start_tcp;
    let t = start_world.translation.vector;
    let mut cup = CupSpec::at(&held.name, [t.x, t.y, t.z - held_h]);
    cup.height_m = held_h;
    plant.cups.push(cup);
    let dz = if scenario == Scenario::Offset {
        offset_mm * 1e-3
    } else {
        0.0
    };
    let target_z = place_z - held_h;
    let tray_k = if scenario == Scenario::Hammer { 5e4 } else { k };
    let place = [px, py, target_z];
    let tray_found = cell_scene(
        &mut plant,
        &plan,
        &spec_parts,
        &held.name,
        place,
        dz,
        tray_k,
    );
    let mut place_check = tray_found.then_some([px, py, target_z + dz]);
    if !tray_found {
        return Err(crate::Error::CellPlan {
            path: cell.to_path_buf(),
            message: format!(
                "no box part under target `{}` to act as the place surface",
                part.target
            ),
        });
    }
    let (mut config, _) = configure(scenario, cfg, &mut plant, variant)?;
    let mut selection = [false; 6];
    selection[2] = true;
    let mut setpoint = [0.0; 6];
    setpoint[2] = 5.0;
    config.controller.selection = selection;
    config.controller.setpoint = setpoint;
    if scenario == Scenario::Hammer {
        plant.obstacles.push(hammer_on(px, py, target_z, k));
        config.contact.after = AfterContact::HoldThenEnd;
        place_check = None;
    } else {
        config.contact.after = AfterContact::HoldThenRelease;
        config.contact.hold_s = config.contact.hold_s.min(1.0);
    }
    Ok(Built {
        plant,
        path,
        config,
        place_check,
    })
}

/// Why [`cad_path`] failed.
enum CadPathError {
    Cad(cadpath::CadError),
    Missing(String),
    Runtime(cellctl_runtime::Error),
}

/// The nominal path from a plan: the first part's transfer from its lift point to above its target
/// (cadpath's timed trajectory at 100 Hz), then the guarded descent through the place point at
/// `v_guard`. Returns it with the start TCP.
fn cad_path(
    plan: &cadpath::plan::Plan,
    kin: &cadpath::Kinematics,
    speeds: Speeds,
    cfg: &LoopConfig,
) -> std::result::Result<(Waypoints, Pose), CadPathError> {
    let part = &plan.parts[0];
    let segs = &plan.trajectory.segments;
    let find = |label: String| {
        segs.iter()
            .position(|s| s.label == label)
            .ok_or_else(|| CadPathError::Missing(format!("the plan has no move `{label}`")))
    };
    let lift = find(format!("lift {}", part.name))?;
    let above = find(format!("above {}", part.target))?;
    let samples = plan
        .trajectory
        .sample(kin, 100.0)
        .map_err(CadPathError::Cad)?;
    let transfer: Vec<_> = samples
        .iter()
        .filter(|s| s.segment > lift && s.segment <= above)
        .collect();
    let (Some(first_s), Some(last_s)) = (transfer.first(), transfer.last()) else {
        return Err(CadPathError::Missing(format!(
            "empty transfer for {}",
            part.name
        )));
    };
    let place_z = part.place_mount[2] * 1e-3;
    let (px, py) = (part.place_mount[0] * 1e-3, part.place_mount[1] * 1e-3);
    let mut points: Vec<cellctl_runtime::path::Waypoint> = transfer
        .iter()
        .map(|s| cellctl_runtime::path::Waypoint {
            t_s: s.t_s - first_s.t_s,
            pose: s.tcp,
            vacuum: true,
            interp: Interp::Linear,
        })
        .collect();
    let down = last_s.tcp.rotation;
    let at = |z: f64| Pose::from_parts(Translation3::new(px, py, z), down);
    let t_end = last_s.t_s - first_s.t_s;
    let hover_z = last_s.tcp.translation.z;
    let (from_z, to_z) = (place_z + 0.04, place_z - 0.02);
    let (down, t_slow) = descent(
        [px, py, hover_z],
        t_end,
        from_z,
        0.1,
        speeds,
        cfg.collision.above_band_mm * 1e-3,
    );
    for (p, t_s, interp) in down {
        points.push(cellctl_runtime::path::Waypoint {
            t_s,
            pose: at(p[2]),
            vacuum: true,
            interp,
        });
    }
    points.push(cellctl_runtime::path::Waypoint {
        t_s: t_slow + (from_z - to_z) / speeds.guarded,
        pose: at(to_z),
        vacuum: true,
        interp: Interp::Linear,
    });
    let path = Waypoints::new(points)
        .map_err(CadPathError::Runtime)?
        .guarded_from(t_slow);
    Ok((path, first_s.tcp))
}

/// The cell's box parts as the plant's scene: other parts to pick become cups, a `table*` part the
/// table, the first box under the place point `place` (its top at the held part's bottom) the
/// compliant tray (raised by `dz`, stiffness `tray_k`), the rest fixed obstacles. True when a
/// tray was found.
fn cell_scene(
    plant: &mut PlantConfig,
    plan: &cadpath::plan::Plan,
    spec_parts: &[cadpath::plan::PartSpec],
    held: &str,
    place: [f64; 3],
    dz: f64,
    tray_k: f64,
) -> bool {
    use cadpath::plan::Shape;
    let [px, py, target_z] = place;
    let mut tray_found = false;
    for p in spec_parts {
        let Shape::Box { size_m } = p.shape else {
            continue;
        };
        let [x, y, z] = p.xyz_m;
        let top = z + size_m[2];
        let is_pick = plan.parts.iter().any(|pp| pp.name == p.name);
        if is_pick {
            if p.name != held {
                let mut c = CupSpec::at(&p.name, [x, y, z]);
                c.radius_m = 0.5 * size_m[0].min(size_m[1]);
                c.height_m = size_m[2];
                plant.cups.push(c);
            }
            continue;
        }
        let under_target = (px - x).abs() <= 0.5 * size_m[0]
            && (py - y).abs() <= 0.5 * size_m[1]
            && (top - target_z).abs() < 1e-3;
        if p.name.starts_with("table") && !under_target {
            plant.table = cellsim::TableSpec {
                top_centre_m: [x, y, top],
                half_size_m: [0.5 * size_m[0], 0.5 * size_m[1]],
                thickness_m: size_m[2],
            };
            continue;
        }
        let half = [0.5 * size_m[0], 0.5 * size_m[1], 0.5 * size_m[2]];
        let (pose, mount, mass) = if under_target && !tray_found {
            tray_found = true;
            (
                Pose::translation(x, y, z + dz + half[2]),
                spring([0.0, 0.0, -1.0], tray_k, TRAY_MASS_KG),
                TRAY_MASS_KG,
            )
        } else {
            (
                Pose::translation(x, y, z + half[2]),
                cellsim::Mount::Fixed,
                1.0,
            )
        };
        plant.obstacles.push(ObstacleSpec {
            name: p.name.clone(),
            shape: ObstacleShape::Box {
                half_extents_m: half,
            },
            pose,
            mass_kg: mass,
            mount,
        });
    }
    tray_found
}

/// A task to plan once the link is known: `scenario` (planned from the cell file `cell` when
/// given) with the loop configuration `base`, as [`task`] plans it.
#[derive(Debug, Clone, Copy)]
pub struct TaskPlan<'a> {
    /// The scenario whose path the task runs.
    pub scenario: Scenario,
    /// The cell file it is planned from (`None`: the built-in cell).
    pub cell: Option<&'a std::path::Path>,
    /// The loop configuration the scenario's settings go over.
    pub base: &'a LoopConfig,
}

impl cellctl_runtime::task::TaskPlanner for TaskPlan<'_> {
    fn plan_task(
        &self,
        link: Option<cellctl_runtime::cell::LinkInfo>,
    ) -> std::result::Result<cellctl_runtime::task::Task, cellctl_runtime::task::PlanError> {
        Ok(task(self.scenario, self.cell, self.base, link)?)
    }
}

/// The task of running `scenario`'s nominal path on a real cell (planned from `cell` when given):
/// the scenario at its default stiffness with no CAD or calibration error, its guarded speed
/// planned for `link` (the simulated link when none is known yet), the loop configuration `base`
/// with the scenario's settings (checked when the task is made); the scene the plan describes (no
/// physics is built).
pub fn task(
    scenario: Scenario,
    cell: Option<&std::path::Path>,
    base: &LoopConfig,
    link: Option<cellctl_runtime::cell::LinkInfo>,
) -> Result<cellctl_runtime::task::Task> {
    let k = scenario.default_stiffness_n_per_m();
    let variant = Variant {
        assumed_link: link,
        ..Default::default()
    };
    let built = match cell {
        Some(cell) => build_from_cell_with(scenario, cell, k, 0.0, [0.0; 3], 1, base, &variant)?,
        None => build_with(scenario, k, 0.0, [0.0; 3], 1, base, &variant)?,
    };
    let scene = crate::simcell::planned_scene(&built.plant);
    Ok(cellctl_runtime::task::Task::new(
        built.config,
        built.path,
        scene,
    )?)
}
