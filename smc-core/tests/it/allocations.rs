//! The engine allocates per run and per resampling event (the genealogy it returns), never per
//! particle per step: with a counting global allocator, the number of allocations of a run must
//! not depend on the number of particles.
//!
//! Only allocations of the thread running the engine are counted: the allocator is global, and
//! the test harness's own threads allocate now and then (under load a run once counted 4 more
//! allocations for the larger population, none of them the engine's).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use smc_core::{Prior, Schedule, Smc, SmcConfig};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether allocations of this thread are counted (a const-initialised `Cell`, so reading it
    /// never allocates).
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

struct Drift;

impl Prior for Drift {
    type State = [f64; 3];
    fn num_steps(&self) -> usize {
        30
    }
    fn init(&self, n: usize, _: &mut dyn Rng) -> Vec<[f64; 3]> {
        (0..n).map(|i| [i as f64; 3]).collect()
    }
    fn step(&self, _: usize, xs: &mut [[f64; 3]], _: &mut dyn Rng) {
        xs.iter_mut().for_each(|x| x[0] *= 0.9);
    }
    fn denoise(&self, _: usize, xs: &[[f64; 3]], out: &mut Vec<[f64; 3]>) {
        out.clear();
        out.extend_from_slice(xs);
    }
    fn noise_scale(&self, _: usize) -> f64 {
        0.1
    }
}

fn allocations_of_a_run(n: usize, schedule: Schedule) -> usize {
    let reward = |x: &[f64; 3]| -(x[0] - 1.0).abs();
    let smc = Smc::new(&Drift, &reward, SmcConfig::new(n, 1.0, schedule));
    let mut rng = StdRng::seed_from_u64(0);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTED.with(|c| c.set(true));
    let out = smc.run(&mut rng);
    COUNTED.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    let out = out.unwrap();
    drop(out);
    after - before
}

#[test]
fn allocations_do_not_grow_with_the_population() {
    for schedule in [
        Schedule::intermittent(0..30),
        Schedule::intermittent([20, 10, 5]),
    ] {
        let small = allocations_of_a_run(16, schedule.clone());
        let large = allocations_of_a_run(4096, schedule);
        assert_eq!(
            small, large,
            "allocations depend on N: {small} for 16 particles, {large} for 4096"
        );
        // One genealogy record per resampling event plus a fixed set of buffers.
        assert!(small < 100, "{small} allocations for a 30-step run");
    }
}
