//! Physics oracles for the plant: weight at rest, stiffness × deflection, grasp and release,
//! determinism.

use cellsim::{CupSpec, Mount, ObstacleShape, ObstacleSpec, Plant, PlantConfig};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

const G: f64 = 9.80665;

fn down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

fn tcp_at(x: f64, y: f64, z: f64) -> cellsim::Pose {
    cellsim::Pose::from_parts(Translation3::new(x, y, z), down())
}

/// A cup under the TCP, its top exactly at the suction point.
fn cell_with_cup_under_tool() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    let cup = CupSpec::at("cup1", [0.45, 0.0, 0.0]);
    cfg.start_tcp = tcp_at(0.45, 0.0, cup.height_m);
    cfg.cups.push(cup);
    cfg
}

/// Moves the TCP in a straight line at `speed` (a real robot follows a trajectory, not a step).
fn ramp(p: &mut Plant, from: [f64; 3], to: [f64; 3], speed_m_s: f64) {
    let d = Vector3::from(to) - Vector3::from(from);
    let dt = p.config().physics_dt_s;
    let n = ((d.norm() / speed_m_s) / dt).ceil().max(1.0) as usize;
    for k in 1..=n {
        let q = Vector3::from(from) + d * (k as f64 / n as f64);
        p.command_tcp(tcp_at(q.x, q.y, q.z));
        p.step().unwrap();
    }
}

fn settle(p: &mut Plant, seconds: f64) {
    let n = (seconds / p.config().physics_dt_s) as usize;
    for _ in 0..n {
        p.step().unwrap();
    }
}

fn mean_reading(p: &mut Plant, seconds: f64) -> [f64; 6] {
    let n = (seconds / p.config().physics_dt_s) as usize;
    let mut acc = [0.0; 6];
    for _ in 0..n {
        p.step().unwrap();
        let r = p.read_sensor();
        for (a, w) in acc.iter_mut().zip(r.wrench) {
            *a += w / n as f64;
        }
    }
    acc
}

#[test]
fn at_rest_the_sensor_reads_the_tool_weight() {
    let mut cfg = PlantConfig::default();
    cfg.sensor.bias = [0.0; 6];
    let tool_kg = cfg.tool.mass_kg;
    let mut p = Plant::new(cfg).unwrap();
    settle(&mut p, 0.2);
    let w = p.true_wrench();
    assert!(
        (w[2] - tool_kg * G).abs() < 0.02 * tool_kg * G,
        "Fz {} vs m·g {}",
        w[2],
        tool_kg * G
    );
    assert!(w[0].abs() < 1e-3 && w[1].abs() < 1e-3, "{w:?}");
    // noisy, quantised readings average to the same
    let m = mean_reading(&mut p, 0.2);
    assert!((m[2] - tool_kg * G).abs() < 0.02 * tool_kg * G, "{m:?}");
}

#[test]
fn holding_a_cup_the_sensor_reads_tool_plus_cup_weight() {
    let mut cfg = cell_with_cup_under_tool();
    cfg.sensor.bias = [0.0; 6];
    let total = cfg.tool.mass_kg + cfg.cups[0].mass_kg;
    let mut p = Plant::new(cfg).unwrap();
    p.set_vacuum(true);
    settle(&mut p, 0.05);
    assert_eq!(p.grasped(), Some(0));
    // lift 50 mm at 100 mm/s and hang there
    ramp(&mut p, [0.45, 0.0, 0.09], [0.45, 0.0, 0.14], 0.1);
    settle(&mut p, 0.5);
    assert_eq!(p.grasp_breaks(), 0);
    let cup = p.cup_pose(0).unwrap();
    assert!(
        cup.translation.z > 0.045,
        "cup lifted with the tool: z = {}",
        cup.translation.z
    );
    let w = p.true_wrench();
    assert!(
        (w[2] - total * G).abs() < 0.02 * total * G,
        "Fz {} vs {}",
        w[2],
        total * G
    );
    // release: the cup drops back to the table
    p.set_vacuum(false);
    settle(&mut p, 0.5);
    assert_eq!(p.grasped(), None);
    let cup = p.cup_pose(0).unwrap();
    assert!(
        cup.translation.z.abs() < 0.003,
        "cup on the table: z = {}",
        cup.translation.z
    );
}

#[test]
fn a_grasp_breaks_above_its_pull_limit() {
    let mut cfg = cell_with_cup_under_tool();
    cfg.suction.pull_limit_n = 0.1; // less than the cup's weight (0.29 N)
    let mut p = Plant::new(cfg).unwrap();
    p.set_vacuum(true);
    settle(&mut p, 0.02);
    assert_eq!(p.grasped(), Some(0));
    ramp(&mut p, [0.45, 0.0, 0.09], [0.45, 0.0, 0.14], 0.1);
    settle(&mut p, 0.3);
    assert_eq!(p.grasped(), None);
    // the seal stays lost while the vacuum is on: no re-grasp
    let cup = p.cup_pose(0).unwrap();
    assert!(
        cup.translation.z < 0.01,
        "the cup fell: {}",
        cup.translation.z
    );
    assert!(p.grasp_breaks() >= 1);
}

/// A 0.5 kg box under x = 0.45 m, its top at `top` (m), on a vertical spring mount of stiffness `k`,
/// critically damped.
fn block_on_spring(top: f64, k: f64) -> ObstacleSpec {
    ObstacleSpec {
        name: "block".into(),
        shape: ObstacleShape::Box {
            half_extents_m: [0.05, 0.05, 0.025],
        },
        pose: cellsim::Pose::translation(0.45, 0.0, top - 0.025),
        mass_kg: 0.5,
        mount: Mount::Spring {
            axis: [0.0, 0.0, -1.0],
            stiffness_n_per_m: k,
            damping_n_s_per_m: 2.0 * (k * 0.5).sqrt(),
        },
    }
}

/// Presses the bare tool onto a box on a vertical spring mount: at equilibrium, the sensor's contact
/// force equals stiffness × the obstacle's deflection.
fn press(stiffness: f64, depth_m: f64) -> (f64, f64) {
    let mut cfg = PlantConfig::default();
    cfg.sensor.bias = [0.0; 6];
    cfg.sensor.noise_force_n = 0.0;
    let top = 0.05;
    cfg.obstacles.push(block_on_spring(top, stiffness));
    cfg.start_tcp = tcp_at(0.45, 0.0, top + 0.01);
    let tool_w = cfg.tool.mass_kg * G;
    let mut p = Plant::new(cfg).unwrap();
    p.command_tcp(tcp_at(0.45, 0.0, top - depth_m));
    settle(&mut p, 0.6);
    let contact = -(p.true_wrench()[2] - tool_w); // reaction pushes the tool up: −Fz
    let defl = p.obstacle_deflection_m(0).unwrap();
    (contact, stiffness * defl)
}

#[test]
fn static_contact_force_is_stiffness_times_deflection_from_foam_to_steel() {
    for &(k, depth) in &[(1e3, 0.005), (1e4, 0.001), (1e5, 2e-4), (1e6, 2e-5)] {
        let (sensor, spring) = press(k, depth);
        assert!(sensor > 1.0, "k = {k}: contact made ({sensor} N)");
        assert!(
            (sensor - spring).abs() < 0.05 * spring,
            "k = {k}: sensor {sensor} N vs k·δ {spring} N"
        );
        // and nearly all the commanded depth goes into the obstacle (contacts are rigid)
        let expected = k * depth;
        assert!(
            spring > 0.8 * expected && spring < 1.05 * expected,
            "k = {k}: {spring} vs {expected}"
        );
    }
}

#[test]
fn f64_resolves_micrometre_deflections() {
    // The reason for rapier's f64 build: 5 N on a 10⁶ N/m mount is a 5 µm deflection, computed as a
    // difference of positions about 1 m from the cell origin. One f32 ulp at 1 m is 0.12 µm, i.e. a
    // force quantum of 0.12 N (2.4 % of 5 N); one f64 ulp is 2e-10 N.
    let k = 1e6;
    let f32_quantum_n = k * f32::EPSILON as f64;
    let f64_quantum_n = k * f64::EPSILON;
    assert!(f32_quantum_n > 0.02 * 5.0, "{f32_quantum_n}");
    assert!(f64_quantum_n < 1e-6 * 5.0);
    // and the plant, in f64, measures a 1e6 N/m contact to well within the 5 % oracle
    let (sensor, spring) = press(1e6, 2e-5);
    assert!(
        (sensor - spring).abs() < 0.01 * spring,
        "{sensor} vs {spring}"
    );
}

#[test]
fn same_scene_same_readings() {
    let run = || {
        let mut p = Plant::new(cell_with_cup_under_tool()).unwrap();
        p.set_vacuum(true);
        p.command_tcp(tcp_at(0.5, 0.05, 0.15));
        (0..2000)
            .map(|_| {
                p.step().unwrap();
                p.read_sensor().wrench
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

/// A cup dropped from `drop_m` onto a spring-mounted block (no damping): the block's deepest
/// deflection (m), and the closed form's. The contact does not bounce (restitution 0), so the
/// impact is perfectly inelastic: momentum gives the common speed v' = m·v / (m + M), then the
/// pair is a mass m + M on the spring k with the cup's weight on it (the mount carries the
/// block's): x_max = m·g/k + √((m·g/k)² + (m + M)·v'²/k).
fn drop_on_spring(k: f64, drop_m: f64) -> (f64, f64) {
    let (m_block, top) = (0.2, 0.05);
    let mut cfg = PlantConfig::default();
    cfg.obstacles.push(ObstacleSpec {
        name: "block".into(),
        shape: ObstacleShape::Box {
            half_extents_m: [0.05, 0.05, 0.025],
        },
        pose: cellsim::Pose::translation(0.45, 0.0, top - 0.025),
        mass_kg: m_block,
        mount: Mount::Spring {
            axis: [0.0, 0.0, -1.0],
            stiffness_n_per_m: k,
            damping_n_s_per_m: 0.0,
        },
    });
    let cup = CupSpec::at("cup1", [0.45, 0.0, top + drop_m]);
    let m_cup = cup.mass_kg;
    cfg.cups.push(cup);
    // The tool well away, above and to the side.
    cfg.start_tcp = tcp_at(0.2, 0.3, 0.4);
    let mut p = Plant::new(cfg).unwrap();
    let dt = p.config().physics_dt_s;
    let mut deepest: f64 = 0.0;
    // The fall (√(2h/g) ≈ 0.1 s for 5 cm) and a quarter period of the pair on the spring.
    let t_end = (2.0 * drop_m / G).sqrt() + 0.05;
    for _ in 0..(t_end / dt) as usize {
        p.step().unwrap();
        deepest = deepest.max(p.obstacle_deflection_m(0).unwrap());
    }
    let v = (2.0 * G * drop_m).sqrt();
    let v_common = m_cup * v / (m_cup + m_block);
    let w = m_cup * G / k;
    let closed = w + (w * w + (m_cup + m_block) * v_common * v_common / k).sqrt();
    (deepest, closed)
}

#[test]
fn an_impact_deflects_the_mount_as_momentum_and_energy_say() {
    // Soft to stiff mounts, a 5 cm drop: the peak of a dynamic event, which the static oracles
    // above do not test (the solver's iteration count changed impacts and not statics). Measured
    // (2026-12-17, ITER set by a temporary edit): four iterations −0.3 / −0.7 / −1.3 %, two
    // −0.5 / −1.3 / −3.2 % (fails at 2·10⁵ N/m), one −6.9 % at 2·10⁵, eight 0.0 %: the error is
    // the solver's and shrinks with its iterations.
    for k in [2e3, 2e4, 2e5] {
        let (sim, closed) = drop_on_spring(k, 0.05);
        let err = (sim - closed) / closed;
        assert!(
            err.abs() < 0.03,
            "k {k:e} N/m: peak deflection {sim:.4e} m, closed form {closed:.4e} m ({:+.1} %)",
            100.0 * err
        );
    }
}

/// Presses a held cup through the bellows onto a block on a 10⁴ N/m mount, the flange `depth_m`
/// below first contact; returns (contact force from the sensor, the mount's k·δ, the bellows'
/// compression, its largest compression in the run).
fn press_held_cup(depth_m: f64) -> (f64, f64, f64, f64) {
    let k = 1e4;
    let mut cfg = cell_with_cup_under_tool();
    cfg.sensor.bias = [0.0; 6];
    cfg.sensor.noise_force_n = 0.0;
    cfg.bellows = Some(cellsim::Bellows::default());
    // The cup's bottom is 10 mm above the block at the start.
    let cup_h = cfg.cups[0].height_m;
    cfg.start_tcp = tcp_at(0.45, 0.0, cup_h + 0.06);
    cfg.cups[0].pose = cellsim::Pose::translation(0.45, 0.0, 0.06);
    let top = 0.05;
    cfg.obstacles.push(block_on_spring(top, k));
    let held_w = (cfg.tool.mass_kg + cfg.cups[0].mass_kg) * G;
    let mut p = Plant::new(cfg).unwrap();
    p.set_vacuum(true);
    settle(&mut p, 0.05);
    assert_eq!(p.grasped(), Some(0));
    let z0 = cup_h + 0.06;
    let z1 = cup_h + top - depth_m;
    ramp(&mut p, [0.45, 0.0, z0], [0.45, 0.0, z1], 0.02);
    settle(&mut p, 0.6);
    let contact = -(p.true_wrench()[2] - held_w);
    let defl = p.obstacle_deflection_m(0).unwrap();
    (
        contact,
        k * defl,
        p.bellows_compression_m().expect("the grasp holds"),
        p.max_bellows_compression_m(),
    )
}

#[test]
fn the_bellows_is_a_series_spring_until_its_stroke_then_the_part_bottoms_out() {
    let b = cellsim::Bellows::default();
    let k_env = 1e4;
    // 4 mm past first contact: the bellows (2·10³ N/m) and the mount in series share it. Within
    // 10 %, not 5: measured 7.27 N at the sensor, 6.91 N in the mount, 6.67 N by the series
    // spring (2026-12-18); the sensor and the mount differ by 5 % as in the bare-tool press
    // above.
    let (f, spring, c, _) = press_held_cup(0.004);
    let series = 1.0 / (1.0 / b.stiffness_n_per_m + 1.0 / k_env);
    let expected = series * 0.004;
    assert!(
        (f - spring).abs() < 0.10 * spring,
        "{f} N vs k·δ {spring} N"
    );
    assert!(
        (f - expected).abs() < 0.10 * expected,
        "{f} N vs {expected} N"
    );
    assert!(c < b.stroke_m, "compression {c} m");
    // 10 mm past: the series spring alone would compress the bellows 8.3 mm; the stroke stops it
    // at 8 mm and the rest goes into the mount.
    let (f, spring, c, c_max) = press_held_cup(0.0100);
    assert!(
        c > b.stroke_m - 1e-4 && c_max <= b.stroke_m + cellsim::STROKE_TOLERANCE_M,
        "compression {c} m, largest {c_max} m, stroke {} m",
        b.stroke_m
    );
    let bottomed = k_env * (0.0100 - b.stroke_m);
    assert!(
        (f - spring).abs() < 0.10 * spring,
        "{f} N vs k·δ {spring} N"
    );
    assert!(
        (f - bottomed).abs() < 0.10 * bottomed,
        "{f} N vs the mount's share past the stroke {bottomed} N"
    );
}
