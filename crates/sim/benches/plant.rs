//! One plant step with a cup held over a spring-mounted hammer. `cargo bench -p cellsim`.

use std::hint::black_box;

use cellsim::{CupSpec, Mount, ObstacleShape, ObstacleSpec, Plant, PlantConfig, Pose};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

fn bench(c: &mut Criterion) {
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let mut cfg = PlantConfig::default();
    let cup = CupSpec::at("cup1", [0.45, 0.0, 0.0]);
    cfg.start_tcp = Pose::from_parts(Translation3::new(0.45, 0.0, cup.height_m), down);
    cfg.cups.push(cup);
    cfg.cups.push(CupSpec::at("cup2", [0.3, 0.2, 0.0]));
    cfg.obstacles.push(ObstacleSpec {
        name: "hammer".into(),
        shape: ObstacleShape::HAMMER,
        pose: Pose::translation(0.5, -0.2, 0.0),
        mass_kg: 0.6,
        mount: Mount::Spring {
            axis: [0.0, 0.0, -1.0],
            stiffness_n_per_m: 1e5,
            damping_n_s_per_m: 100.0,
        },
    });
    let mut p = Plant::new(cfg).unwrap();
    p.set_vacuum(true);
    for _ in 0..100 {
        p.step().unwrap();
    }
    c.bench_function("plant_step", |b| {
        b.iter(|| {
            p.step().unwrap();
            black_box(p.read_sensor())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
