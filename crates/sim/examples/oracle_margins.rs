//! The physics oracles' numbers for each solver iteration count, to choose the count by the
//! margins and not by a pass/fail: `cargo run --release -p cellsim --example oracle_margins`.
//! (The tests in `tests/physics.rs` are the pass/fail; this prints how close each one is.)

use cellsim::{CupSpec, Mount, ObstacleShape, ObstacleSpec, Plant, PlantConfig, Pose};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use std::time::Instant;

const G: f64 = 9.80665;

fn tcp_at(x: f64, y: f64, z: f64) -> Pose {
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Pose::from_parts(Translation3::new(x, y, z), down)
}

fn settle(p: &mut Plant, seconds: f64) {
    for _ in 0..(seconds / p.config().physics_dt_s) as usize {
        p.step().expect("the plant steps");
    }
}

/// Relative error of the resting tool weight.
fn weight(iters: usize) -> f64 {
    let mut cfg = PlantConfig {
        solver_iterations: iters,
        ..PlantConfig::default()
    };
    cfg.sensor.bias = [0.0; 6];
    let w = cfg.tool.mass_kg * G;
    let mut p = Plant::new(cfg).expect("a valid plant");
    settle(&mut p, 0.2);
    (p.true_wrench()[2] - w) / w
}

/// Relative error of tool + held cup weight after a lift.
fn held_weight(iters: usize) -> f64 {
    let mut cfg = PlantConfig {
        solver_iterations: iters,
        ..PlantConfig::default()
    };
    cfg.sensor.bias = [0.0; 6];
    let cup = CupSpec::at("cup1", [0.45, 0.0, 0.0]);
    cfg.start_tcp = tcp_at(0.45, 0.0, cup.height_m);
    let total = cfg.tool.mass_kg + cup.mass_kg;
    cfg.cups.push(cup);
    let mut p = Plant::new(cfg).expect("a valid plant");
    p.set_vacuum(true);
    settle(&mut p, 0.05);
    let n = (0.5 / p.config().physics_dt_s) as usize;
    for k in 1..=n {
        p.command_tcp(tcp_at(0.45, 0.0, 0.09 + 0.05 * k as f64 / n as f64));
        p.step().expect("the plant steps");
    }
    settle(&mut p, 0.5);
    (p.true_wrench()[2] - total * G) / (total * G)
}

/// (sensor − k·δ)/(k·δ) and k·δ/(k·depth) pressing a spring-mounted block.
fn press(iters: usize, k: f64, depth: f64) -> (f64, f64) {
    let mut cfg = PlantConfig {
        solver_iterations: iters,
        ..PlantConfig::default()
    };
    cfg.sensor.bias = [0.0; 6];
    let top = 0.05;
    cfg.obstacles.push(ObstacleSpec {
        name: "block".into(),
        shape: ObstacleShape::Box {
            half_extents_m: [0.05, 0.05, 0.025],
        },
        pose: Pose::translation(0.45, 0.0, top - 0.025),
        mass_kg: 0.5,
        mount: Mount::Spring {
            axis: [0.0, 0.0, -1.0],
            stiffness_n_per_m: k,
            damping_n_s_per_m: 2.0 * (k * 0.5).sqrt(),
        },
    });
    cfg.start_tcp = tcp_at(0.45, 0.0, top + 0.01);
    let tool_w = cfg.tool.mass_kg * G;
    let mut p = Plant::new(cfg).expect("a valid plant");
    p.command_tcp(tcp_at(0.45, 0.0, top - depth));
    settle(&mut p, 0.6);
    let sensor = -(p.true_wrench()[2] - tool_w);
    let spring = k * p.obstacle_deflection_m(0).expect("a spring mount");
    ((sensor - spring) / spring, spring / (k * depth))
}

fn main() {
    println!("oracle limits: weight ±2 %, sensor vs k·δ ±5 % (±1 % at 10⁶ N/m), k·δ/(k·depth) in 0.80..1.05");
    for iters in [1, 2, 3, 4] {
        let start = Instant::now();
        print!(
            "iterations {iters}: weight {:+.3} %, held {:+.3} %",
            100.0 * weight(iters),
            100.0 * held_weight(iters)
        );
        for (k, depth) in [(1e3, 0.005), (1e4, 0.001), (1e5, 2e-4), (1e6, 2e-5)] {
            let (err, share) = press(iters, k, depth);
            print!(" | k {k:.0e}: {:+.3} %, {share:.3}", 100.0 * err);
        }
        println!("  ({:.1} s)", start.elapsed().as_secs_f64());
    }
}
