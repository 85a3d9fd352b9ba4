//! The integration loop allocates nothing per step: halving the RK4 step (twice the
//! steps, the same output samples) leaves the number of heap allocations unchanged.

mod common;

use diveplane::scenario::{Integrator, Scenario};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the measuring thread counts: the test harness's own threads allocate at times of
    // their own, which made the count differ by a few between two runs. A `const` cell with
    // no destructor needs no allocation of its own.
    static MEASURING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if MEASURING.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_of_a_run(s: &Scenario) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    MEASURING.with(|m| m.set(true));
    let r = s.run();
    MEASURING.with(|m| m.set(false));
    std::hint::black_box(&r.unwrap());
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn no_heap_allocation_per_step() {
    for name in ["fig3_nominal", "fig6_waves"] {
        let mut s = Scenario::load(&common::paper_scenario(name)).unwrap();
        s.integrator = Integrator::Rk4 { step: 1e-3 };
        let coarse = allocations_of_a_run(&s);
        s.integrator = Integrator::Rk4 { step: 5e-4 };
        let fine = allocations_of_a_run(&s);
        assert_eq!(coarse, fine, "{name}: allocations grew with the step count");
        assert!(coarse < 100, "{name}: {coarse} allocations for a whole run");
        // Not vacuous: the counter sees the run's own buffers (its samples, its log).
        assert!(coarse > 0, "{name}: the counter saw nothing");
    }
}
