//! debug
use cellctl_lab::scenarios::*;
use cellctl_lab::experiment::*;
use cellctl_runtime::cell::*;
struct W(cellctl_lab::simcell::SimCell);
impl Cell for W {
    fn tick(&mut self, tick: u64, dt: f64) -> cellctl_runtime::Result<()> {
        let r = self.0.tick(tick, dt);
        let p = self.0.plant();
        let t = p.time_s();
        if (t > 4.98 && t < 4.996) || ((t * 8000.0).round() as u64 % 800 == 0) { println!("{t:.5} fz {:8.3} comp {:?} cup {:?} tcp {:.5} ob {:?}", p.true_wrench()[2], p.bellows_compression_m(), p.cup_pose(0).map(|c| c.translation.z), p.tcp().translation.z, p.obstacle_deflection_m(0)); }
        r
    }
    fn latest_wrench(&mut self) -> Option<WrenchSample> { self.0.latest_wrench() }
    fn measured_tcp(&self) -> Pose { self.0.measured_tcp() }
    fn command_tcp(&mut self, seq: u64, pose: &Pose) -> cellctl_runtime::Result<()> { self.0.command_tcp(seq, pose) }
    fn acked_seq(&self) -> Option<u64> { self.0.acked_seq() }
    fn set_output(&mut self, o: u16, on: bool) -> cellctl_runtime::Result<()> { println!("out {o} {on} at {}", self.0.plant().time_s()); self.0.set_output(o, on) }
    fn link(&self) -> LinkInfo { self.0.link() }
    fn robot_running(&self) -> bool { self.0.robot_running() }
}
fn main() {
    let spec = ExperimentSpec::new(Scenario::Contact, cellctl_runtime::config::ControllerKind::FuzzyPi);
    let b = build_with(Scenario::Contact, 1e6, 0.0, [0.0;3], 1, &spec.config, &spec.variant).unwrap();
    let plant = cellsim::Plant::new(b.plant).unwrap();
    let mut cell = W(cellctl_lab::simcell::SimCell::new(plant));
    let _ = run_cell(&spec, &b.config, &mut cell, &b.path, None).unwrap();
}
