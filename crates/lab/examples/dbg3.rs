//! debug
use cellctl_lab::scenarios::*;
use cellctl_lab::experiment::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mut spec = ExperimentSpec::new(Scenario::Contact, cellctl_runtime::config::ControllerKind::FuzzyPi);
    spec.variant.link = a[2].parse().unwrap();
    let b = build_with(Scenario::Contact, a[1].parse().unwrap(), 0.0, [0.0;3], 1, &spec.config, &spec.variant).unwrap();
    let plant = cellsim::Plant::new(b.plant).unwrap();
    let mut cell = cellctl_lab::simcell::SimCell::new(plant);
    let (o, log, _) = run_cell(&spec, &b.config, &mut cell, &b.path, None).unwrap();
    println!("breaks {} end {:?} contact {:?} path dur {:?}", cell.plant().grasp_breaks(), o.end, o.contact_time_s, cellctl_runtime::path::NominalPath::duration_s(&b.path));
    for r in &log.records { if let cellctl_runtime::record::Record::Event{t_ns, event} = r { println!("{:.4} {:?}", *t_ns as f64*1e-9, event); } }
    for r in &log.records { if let cellctl_runtime::record::Record::Tcp{t_ns, which: cellctl_runtime::record::TcpKind::Commanded, pose} = r { let t = *t_ns as f64*1e-9; if t > 4.99 && t < 5.01 { println!("{t:.4} meas z {:.5} x {:.4} y {:.4}", pose.translation.z, pose.translation.x, pose.translation.y); } } }
    for r in &log.records { if let cellctl_runtime::record::Record::RawWrench{t_ns, wrench, ..} = r { let t = *t_ns as f64*1e-9; if t > 4.998 && t < 5.006 { println!("{t:.5} raw {:?}", wrench.map(|v| (v*100.0).round()/100.0)); } } }
    for w in b.path.points() { println!("wp {:.3} z {:.4} x {:.3}", w.t_s, w.pose.translation.z, w.pose.translation.x); }
}
#[allow(dead_code)]
fn unused() {}
