//! The force loop allocates nothing per tick once it runs: two runs that differ only in how long
//! they hold the contact (3× the ticks) make the same number of heap allocations. Counted with a
//! global allocator that counts per thread (the test harness's own threads may allocate at any
//! time, which made a process-wide count flaky under load); the sink counts records without
//! storing them. (The live cell's HSES
//! client still allocates per request: that is outside this guarantee and said in the README.)

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocs, assert_counting};

use cellctl_lab::testplant::{SpringCell, SpringPlant};
use cellctl_runtime::clock::SimClock;
use cellctl_runtime::config::LoopConfig;
use cellctl_runtime::force_loop::run;
use cellctl_runtime::path::Waypoints;
use cellctl_runtime::record::{EndReason, Record, RecordSink};

#[derive(Default)]
struct CountSink(u64);
impl RecordSink for CountSink {
    fn record(&mut self, _r: &Record) {
        self.0 += 1;
    }
}

fn allocations_for(hold_s: f64) -> (u64, u64, EndReason) {
    let mut cfg = LoopConfig::default();
    cfg.contact.hold_s = hold_s;
    let path = Waypoints::vertical_approach([0.4, 0.0, 0.02], 0.03, 0.02, 10.0);
    let mut cell = SpringCell::new(SpringPlant::default());
    let mut clock = SimClock::new(cfg.schedule.tick_us as u64 * 1000);
    let mut sink = CountSink::default();
    let before = allocs();
    let out = run(&cfg, &mut cell, &path, &mut clock, &mut sink).unwrap();
    (allocs() - before, out.ticks, out.end)
}

#[test]
fn the_loop_does_not_allocate_per_tick() {
    assert_counting();
    let (short, short_ticks, e1) = allocations_for(1.0);
    let (long, long_ticks, e2) = allocations_for(3.0);
    assert_eq!((e1, e2), (EndReason::ContactHeld, EndReason::ContactHeld));
    assert!(
        long_ticks > short_ticks + 15_000,
        "{short_ticks} vs {long_ticks}"
    );
    assert_eq!(
        short, long,
        "{short} allocations in {short_ticks} ticks vs {long} in {long_ticks}"
    );
}
