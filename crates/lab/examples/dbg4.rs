//! debug
use cellctl_lab::scenarios::*;
use cellctl_runtime::path::NominalPath;
fn main() {
    let cfg = cellctl_runtime::config::LoopConfig::default();
    let b = build_with(Scenario::Contact, 1e6, 0.0, [0.0;3], 1, &cfg, &Variant::default()).unwrap();
    let mut p = cellsim::Plant::new(b.plant.clone()).unwrap();
    p.set_vacuum(true);
    for i in 0..42000u64 {
        let t = i as f64 / 8000.0;
        if i % 8 == 0 { p.command_tcp(b.path.sample(t - 0.05).pose); }
        p.step().unwrap();
        if t > 4.99 && t < 5.03 && i % 8 == 0 { let w = p.true_wrench(); println!("{:.4} z {:.5} fz {:8.3} br {} comp {:?} cup {:?} obst {:?}", p.time_s(), p.tcp().translation.z, w[2], p.grasp_breaks(), p.bellows_compression_m(), p.cup_pose(0).map(|c| c.translation.z), p.obstacle_deflection_m(0)); }
    }
}
