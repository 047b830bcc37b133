//! A global allocator that counts allocations, for tests that prove a hot
//! path allocation-free. Install it in a test binary of its own:
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOCATOR: fmi2_testkit::counting_allocator::CountingAllocator = fmi2_testkit::counting_allocator::CountingAllocator;
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicIsize, AtomicUsize, Ordering};

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);

thread_local! {
    /// Allocations made on this thread: the test harness's own threads
    /// allocate while a test runs (more so on a loaded machine), and must not
    /// count against the code under test. A const-initialised `Cell` needs no
    /// allocation to reach.
    static THREAD_ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

#[inline]
fn counted() {
    ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    // try_with: the slot is gone while the thread is being torn down.
    let _ = THREAD_ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

/// Forwards to the system allocator; counts every allocation and
/// reallocation, and the bytes currently allocated.
pub struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to `System`.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        counted();
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        LIVE_BYTES.fetch_add(
            new_size as isize - layout.size() as isize,
            Ordering::Relaxed,
        );
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations so far (process-wide).
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}

/// Bytes currently allocated (process-wide).
pub fn live_bytes() -> isize {
    LIVE_BYTES.load(Ordering::Relaxed)
}

/// Allocations so far on the calling thread.
pub fn thread_allocations() -> usize {
    THREAD_ALLOCATIONS.with(Cell::get)
}

/// How many allocations `body` made on the calling thread.
pub fn count(body: impl FnOnce()) -> usize {
    let before = thread_allocations();
    body();
    thread_allocations() - before
}

/// Allocations made by `steps` communication steps of an instance of `M`
/// (after `configure` set its parameters, initialization, and one warm-up
/// step). `step(instance, k)` does what a master does at step k: set inputs,
/// `fmi2DoStep`, get outputs. Panics if any call fails.
pub fn allocations_while_stepping<M: fmi2::Model>(
    configure: impl FnOnce(&mut fmi2::Instance<M>),
    mut step: impl FnMut(&mut fmi2::Instance<M>, u64),
    steps: u64,
) -> usize {
    use fmi2::Status;
    let guid = M::GUID;
    let logger = fmi2::Logger::silent();
    let mut instance = fmi2::Instance::<M>::instantiate(Some(guid), 1, None, logger)
        .expect("instantiate with the FMU's own GUID");
    configure(&mut instance);
    assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    assert_eq!(instance.exit_initialization_mode(), Status::Ok);
    step(&mut instance, 0);
    count(|| (1..=steps).for_each(|k| step(&mut instance, k)))
}

/// Asserts that stepping an instance of `M` allocates nothing in any of
/// `cases`: per case, `configure(instance, case)` before initialization,
/// then [`allocations_while_stepping`] with `step` for `steps` steps;
/// `name(case)` says which case failed. First asserts that the counter sees
/// allocations at all, so a binary without [`CountingAllocator`] as its
/// global allocator cannot pass.
pub fn assert_stepping_does_not_allocate<M: fmi2::Model, C: Copy>(
    cases: &[C],
    name: impl Fn(C) -> String,
    configure: impl Fn(&mut fmi2::Instance<M>, C),
    mut step: impl FnMut(&mut fmi2::Instance<M>, u64),
    steps: u64,
) {
    assert!(
        count(|| drop(vec![1u8; 16])) >= 1,
        "the counter sees allocations (is CountingAllocator the #[global_allocator]?)"
    );
    for &case in cases {
        let allocations =
            allocations_while_stepping::<M>(|instance| configure(instance, case), &mut step, steps);
        assert_eq!(
            allocations,
            0,
            "{}, {}: allocations in {steps} steps",
            M::MODEL_IDENTIFIER,
            name(case)
        );
    }
}
