use cellctl_lab::experiment::*;
use cellctl_lab::link::LinkProfile;
use cellctl_runtime::record::Record;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mut spec = ExperimentSpec::new(Scenario::Contact, cellctl_runtime::config::ControllerKind::FuzzyPi);
    spec.stiffness_n_per_m = Some(a[1].parse().unwrap());
    spec.variant.link = a[2].parse::<LinkProfile>().unwrap();
    if a.len() > 3 { spec.variant.bellows = Some(a[3] == "1"); }
    let r = run_experiment(&spec, None).unwrap();
    let s = &r.series;
    let o = r.outcome.as_ref().unwrap();
    println!("contact {:?} end {:?} faults {:?}", o.contact_time_s, o.end, r.faults);
    let tc = o.contact_time_s.unwrap_or(0.0);
    for (i, t) in s.t.iter().enumerate() {
        if (*t > tc - 0.02 && *t < tc + 0.05) {
            println!("{t:.3} fz {:8.3} u {:8.4}", s.wrench[i][2], s.correction[i][2]);
        }
    }
    let _ = Record::Event { t_ns: 0, event: cellctl_runtime::record::Event::Guarded };
}
