//! A global allocator that counts allocations (and reallocations) per thread, for the tests that
//! prove a hot path allocates nothing: the one copy in the workspace, included by path from each
//! crate's allocation test (`#[path = ".../tests/common/counting_alloc.rs"] mod counting_alloc;`).
//! Counting per thread keeps the test harness's and a server's own threads out of the count (a
//! process-wide count was flaky on a loaded machine).

// A counting `GlobalAlloc` needs `unsafe`; it forwards to `System` unchanged.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

/// Allocations made on this thread so far.
pub fn allocs() -> u64 {
    ALLOCS.with(Cell::get)
}

struct Counting;

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Panics unless an allocation on this thread is counted: a count that stays 0 proves nothing.
pub fn assert_counting() {
    let before = allocs();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(
        allocs() > before && v.len() == 16,
        "the counting allocator is not installed"
    );
}
