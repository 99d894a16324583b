//! The cyclic executive: order within a tick, periods, stop, and the clocks.

use cellctl_runtime::clock::{Clock, RealClock, SimClock};
use cellctl_runtime::scheduler::{Executive, Flow, TaskSpec};

#[derive(Default)]
struct Trace(Vec<(u64, &'static str)>);

fn spec(name: &'static str, period_ticks: u32, phase: u32) -> TaskSpec {
    TaskSpec {
        name,
        period_ticks,
        phase,
    }
}

#[test]
fn tasks_run_in_registration_order_at_their_periods() {
    let mut ex: Executive<Trace> = Executive::new();
    ex.add(spec("sensor", 1, 0), |t, i| {
        t.0.push((i.tick, "sensor"));
        Flow::Continue
    })
    .unwrap();
    ex.add(spec("control", 4, 0), |t, i| {
        t.0.push((i.tick, "control"));
        Flow::Continue
    })
    .unwrap();
    ex.add(spec("record", 4, 2), |t, i| {
        t.0.push((i.tick, "record"));
        Flow::Continue
    })
    .unwrap();
    let mut trace = Trace::default();
    let end = ex.run(&mut SimClock::new(125_000), &mut trace, 8);
    assert_eq!(end.ticks, 8);
    assert!(!end.stopped);
    let expect = vec![
        (0, "sensor"),
        (0, "control"),
        (1, "sensor"),
        (2, "sensor"),
        (2, "record"),
        (3, "sensor"),
        (4, "sensor"),
        (4, "control"),
        (5, "sensor"),
        (6, "sensor"),
        (6, "record"),
        (7, "sensor"),
    ];
    assert_eq!(trace.0, expect);
    let names: Vec<_> = ex.order().map(|s| s.name).collect();
    assert_eq!(names, ["sensor", "control", "record"]);
}

#[test]
fn a_stop_finishes_the_tick_then_ends() {
    let mut ex: Executive<Trace> = Executive::new();
    ex.add(spec("a", 1, 0), |t, i| {
        t.0.push((i.tick, "a"));
        if i.tick == 3 {
            Flow::Stop
        } else {
            Flow::Continue
        }
    })
    .unwrap();
    ex.add(spec("b", 1, 0), |t, i| {
        t.0.push((i.tick, "b"));
        Flow::Continue
    })
    .unwrap();
    let mut trace = Trace::default();
    let end = ex.run(&mut SimClock::new(1000), &mut trace, 100);
    assert!(end.stopped);
    assert_eq!(end.last_tick, 3);
    assert_eq!(trace.0.last(), Some(&(3, "b")));
}

#[test]
fn bad_periods_are_rejected() {
    let mut ex: Executive<Trace> = Executive::new();
    assert!(ex.add(spec("zero", 0, 0), |_, _| Flow::Continue).is_err());
    assert!(ex.add(spec("phase", 4, 4), |_, _| Flow::Continue).is_err());
}

#[test]
fn sim_clock_time_is_tick_times_period() {
    let mut c = SimClock::new(125_000);
    for k in 0..10 {
        let t = c.next_tick();
        assert_eq!(t.tick, k);
        assert_eq!(t.lateness_ns, 0);
    }
    assert_eq!(c.time_ns(8000), 1_000_000_000);
}

#[test]
fn real_clock_skips_instead_of_bursting() {
    // 1 ms period; stall 5.5 ms after the first tick: the next tick index jumps, counted as skipped.
    let mut c = RealClock::new(1_000_000);
    let first = c.next_tick();
    assert_eq!(first.tick, 0);
    std::thread::sleep(std::time::Duration::from_micros(5_500));
    let next = c.next_tick();
    assert!(next.tick >= 5, "jumped to {}", next.tick);
    assert!(next.skipped >= 4);
    let s = c.stats();
    assert_eq!(s.overruns, 1);
    assert_eq!(s.skipped, next.skipped);
    // and then back on schedule: the following tick is the next index — unless this machine
    // stalled the thread again (it does, for tens of ms at times), in which case the indices it
    // missed are counted as skipped, never delivered in a burst.
    let after = c.next_tick();
    assert!(after.tick > next.tick);
    assert_eq!(after.skipped, after.tick - next.tick - 1, "{after:?}");
}

/// A clock that runs one tick in ten, as a starved host's real clock does (the nine between
/// are skipped as late).
struct StarvedClock {
    next: u64,
}

impl Clock for StarvedClock {
    fn period_ns(&self) -> u64 {
        1_000_000
    }
    fn next_tick(&mut self) -> cellctl_runtime::clock::TickInfo {
        let tick = self.next;
        self.next += 10;
        cellctl_runtime::clock::TickInfo {
            tick,
            lateness_ns: if tick == 0 { 0 } else { 9_000_000 },
            skipped: if tick == 0 { 0 } else { 9 },
        }
    }
    fn stats(&self) -> cellctl_runtime::clock::ClockStats {
        cellctl_runtime::clock::ClockStats::default()
    }
}

#[test]
fn the_time_limit_is_run_time_even_when_ticks_are_skipped() {
    let mut ex: Executive<Trace> = Executive::new();
    ex.add(spec("sensor", 1, 0), |t, i| {
        t.0.push((i.tick, "sensor"));
        Flow::Continue
    })
    .unwrap();
    let mut trace = Trace::default();
    // 100 ticks of run time; the clock gives ticks 0, 10, …, 90, then 100 which is past the limit.
    let end = ex.run(&mut StarvedClock { next: 0 }, &mut trace, 100);
    assert!(!end.stopped);
    assert_eq!(end.ticks, 10, "ticks run");
    assert_eq!(end.last_tick, 90);
    let ran: Vec<u64> = trace.0.iter().map(|(t, _)| *t).collect();
    assert_eq!(ran, (0..10).map(|i| i * 10).collect::<Vec<_>>());
}
