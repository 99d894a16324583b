//! The inputs the C ABI's tests (`crates/fuzzy-c/tests/c_abi.rs`) drive the C library with,
//! taken from two real runs of the force loop on the rapier plant: the paper's hammer run
//! (fuzzy-PI, `cellctl experiment --scenario hammer`) and the contact trial (`cellctl experiment
//! --scenario contact`). Each trace holds the wrench the controller was given on every step of
//! force control (`c` lines) and, for the contact trial, raw sensor samples with the sensor's
//! orientation at the start (the tare) and from the contact on (`r` lines), as f64 bits in hex. This test fails
//! when a committed trace is no longer what the runs give; `FPI_BLESS=1` rewrites them.

use std::fmt::Write as _;
use std::path::PathBuf;

use cellctl_lab::experiment::{ExperimentSpec, Scenario};
use cellctl_lab::simcell::SimCell;
use cellctl_runtime::clock::SimClock;
use cellctl_runtime::config::ControllerKind;
use cellctl_runtime::force_loop::run;
use cellctl_runtime::record::{MemoryLog, Mode, Record, TcpKind};

/// Controller steps kept per trace (0.5 s of force control), and raw samples of the contact trial
/// kept from the start (the tare) and from the first step of force control (the contact): the
/// two files stay under 200 kB together.
const CONTROL_STEPS: usize = 500;
const RAW_START: usize = 100;
const RAW_CONTACT: usize = 400;

fn hex(out: &mut String, v: &[f64]) {
    for x in v {
        let _ = write!(out, " {:016x}", x.to_bits());
    }
}

fn trace(scenario: Scenario, with_raw: bool) -> String {
    let spec = ExperimentSpec::new(scenario, ControllerKind::FuzzyPi);
    let built = spec.build().expect("scenario builds");
    let mut cfg = built.config.clone();
    cfg.controller.kind = ControllerKind::FuzzyPi;
    let mut cell = SimCell::new(cellsim::Plant::new(built.plant).expect("plant"));
    let mut clock = SimClock::new(cfg.schedule.tick_us as u64 * 1000);
    let mut log = MemoryLog::new(true);
    run(&cfg, &mut cell, &built.path, &mut clock, &mut log).expect("run");

    let mut out = format!(
        "# fuzzy-pi C ABI test trace: the {} scenario, fuzzy-PI, seed {} (crates/lab/tests/abi_traces.rs)\n",
        scenario.name(),
        spec.seed
    );
    // The controller's input on a control tick is the filtered wrench recorded at that tick.
    let mut filtered = (u64::MAX, [0.0; 6]);
    let mut steps = 0;
    let mut raw = 0;
    let mut raw_contact = 0;
    let mut q = [1.0, 0.0, 0.0, 0.0];
    for r in &log.records {
        match *r {
            Record::FilteredWrench { t_ns, wrench } => filtered = (t_ns, wrench),
            Record::Tcp {
                which: TcpKind::Measured,
                pose,
                ..
            } => {
                let rq = pose.rotation;
                q = [rq.w, rq.i, rq.j, rq.k];
            }
            Record::RawWrench { wrench, .. }
                if with_raw && (raw < RAW_START || (steps > 0 && raw_contact < RAW_CONTACT)) =>
            {
                out.push('r');
                hex(&mut out, &wrench);
                hex(&mut out, &q);
                out.push('\n');
                if steps > 0 {
                    raw_contact += 1;
                } else {
                    raw += 1;
                }
            }
            Record::Controller { t_ns, mode, .. }
                if mode == Mode::ForceControl && steps < CONTROL_STEPS =>
            {
                assert_eq!(filtered.0, t_ns, "a filtered wrench on every control tick");
                out.push('c');
                hex(&mut out, &filtered.1);
                out.push('\n');
                steps += 1;
            }
            _ => {}
        }
    }
    assert!(
        steps == CONTROL_STEPS && (!with_raw || (raw == RAW_START && raw_contact == RAW_CONTACT)),
        "{steps} control steps, {raw} + {raw_contact} raw samples"
    );
    out
}

#[test]
fn the_abi_test_traces_are_what_the_runs_give() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzzy-c/tests/data");
    for (scenario, file, with_raw) in [
        (Scenario::Hammer, "paper_hammer.trace", false),
        (Scenario::Contact, "contact_trial.trace", true),
    ] {
        let fresh = trace(scenario, with_raw);
        let path = dir.join(file);
        if std::env::var_os("FPI_BLESS").is_some() {
            std::fs::write(&path, &fresh).expect("writing the trace");
            continue;
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == fresh,
            "{} is stale: `FPI_BLESS=1 cargo test -p cellctl-lab --test abi_traces` rewrites it",
            path.display()
        );
    }
}
