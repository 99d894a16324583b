//! debug
use cellctl_lab::scenarios::*;
fn main() {
    let cfg = cellctl_runtime::config::LoopConfig::default();
    let b = build_with(Scenario::Contact, 1e6, 0.0, [0.0;3], 1, &cfg, &Variant::default()).unwrap();
    println!("bellows {:?}", b.plant.bellows);
    let mut p = cellsim::Plant::new(b.plant.clone()).unwrap();
    p.set_vacuum(true);
    let start = p.tcp();
    for i in 0..48000 {
        let t = i as f64 / 8000.0; let z = if t < 2.5 { 0.25 - 0.05 * t } else { 0.125 - 0.02 * (t - 2.5) };
        let z = z.max(0.105);
        let mut pose = start; pose.translation.z = z; let tt = (t / 2.0).min(1.0); pose.translation.x = 0.30 + 0.25 * tt; pose.translation.y = 0.20 - 0.20 * tt;
        p.command_tcp(pose);
        p.step().unwrap();
        if i % 4000 == 0 || (z < 0.111 && z > 0.105 && i % 8 == 0) { let w = p.true_wrench(); println!("{:.3} z {:.4} fz {:8.3} grasp {:?} br {} comp {:?} cup {:?}", p.time_s(), p.tcp().translation.z, w[2], p.grasped(), p.grasp_breaks(), p.bellows_compression_m(), p.cup_pose(0).map(|c| c.translation.z)); }
    }
}
