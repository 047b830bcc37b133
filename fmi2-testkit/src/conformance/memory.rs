//! Resident memory over many instance lives.

use super::*;

/// Resident memory of this process (`VmRSS` of /proc/self/status), KiB;
/// `None` where there is no procfs.
#[cfg(not(windows))]
pub fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resident memory of this process (the working set), KiB.
#[cfg(windows)]
pub fn resident_kib() -> Option<u64> {
    /// PROCESS_MEMORY_COUNTERS of psapi.h.
    #[repr(C)]
    #[derive(Default)]
    struct Counters {
        cb: u32,
        page_fault_count: u32,
        peak_working_set_size: usize,
        working_set_size: usize,
        quota_peak_paged_pool_usage: usize,
        quota_paged_pool_usage: usize,
        quota_peak_non_paged_pool_usage: usize,
        quota_non_paged_pool_usage: usize,
        pagefile_usage: usize,
        peak_pagefile_usage: usize,
    }
    #[link(name = "kernel32")]
    extern "system" {
        fn GetCurrentProcess() -> *mut std::ffi::c_void;
        fn K32GetProcessMemoryInfo(
            process: *mut std::ffi::c_void,
            counters: *mut Counters,
            cb: u32,
        ) -> i32;
    }
    let mut counters = Counters {
        cb: std::mem::size_of::<Counters>() as u32,
        ..Counters::default()
    };
    // SAFETY: the pseudo-handle of this process and a correctly sized struct.
    let ok = unsafe { K32GetProcessMemoryInfo(GetCurrentProcess(), &mut counters, counters.cb) };
    (ok != 0).then_some(counters.working_set_size as u64 / 1024)
}

/// Resident memory around [`memory_cycles`].
#[derive(Clone, Copy, Debug)]
pub struct MemoryReport {
    pub warm_up_cycles: u64,
    pub cycles: u64,
    /// VmRSS after the warm-up cycles, KiB.
    pub after_warm_up_kib: Option<u64>,
    /// VmRSS after all cycles, KiB.
    pub after_kib: Option<u64>,
}

impl MemoryReport {
    pub fn growth_kib(&self) -> Option<i64> {
        Some(self.after_kib? as i64 - self.after_warm_up_kib? as i64)
    }
}

/// One life of an instance: instantiate, set up, initialize, step with a
/// driven input, take, serialize, deserialize, restore and free FMU states,
/// a refused call, reset, initialize again, step, terminate, free.
fn memory_cycle<M: Model>(lib: &Library, iface: &Interface<M>, cycle: u64) {
    let h = nominal_step::<M>();
    let s = instance::<M>(lib, "memory");
    initialize(&s);
    run(&s, iface, (cycle % 4) as u32, 0, 20, h);
    let state = take_state(&s);
    let blob = serialize(&s, state);
    let (status, copy) = s.deserialize(&blob);
    assert_eq!(status, Status::Ok, "{}", show(&s.take_log()));
    ok(&s, "fmi2SetFMUstate", || s.set_state(copy));
    ok(&s, "fmi2FreeFMUstate", || s.free_state(copy));
    ok(&s, "fmi2FreeFMUstate", || s.free_state(state));
    assert_eq!(s.do_step(-1.0, h), Status::Error, "a refused step");
    let _ = s.take_log();
    ok(&s, "fmi2Reset", || s.reset());
    initialize(&s);
    run(&s, iface, 0, 0, 5, h);
    ok(&s, "fmi2Terminate", || terminate(&s));
}

/// `warm_up + cycles` instance lives (see `memory_cycle`), measuring
/// resident memory after the warm-up and at the end. Run it with no other
/// thread allocating meanwhile.
pub fn memory_cycles<M: Model>(library: &Path, warm_up: u64, cycles: u64) -> MemoryReport {
    let lib = load(library);
    let iface = Interface::<M>::new();
    for k in 0..warm_up {
        memory_cycle(&lib, &iface, k);
    }
    let after_warm_up_kib = resident_kib();
    for k in warm_up..warm_up + cycles {
        memory_cycle(&lib, &iface, k);
    }
    MemoryReport {
        warm_up_cycles: warm_up,
        cycles,
        after_warm_up_kib,
        after_kib: resident_kib(),
    }
}

/// Allocations made by the binary inside `steps` driven steps of `s` (after
/// a warm-up of 10), as `allocations()` counts them on this thread: only
/// the step call itself is bracketed, not the test's own set and get calls.
pub(crate) fn step_allocations_of<M: Model, D: Driver>(
    s: &D,
    steps: u64,
    allocations: &dyn Fn() -> usize,
) -> usize {
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    run(s, &iface, 0, 0, 10, h);
    let mut made = 0;
    for k in 10..10 + steps {
        let value = iface.drive_value(0, k);
        assert_eq!(
            s.set_reals(&[iface.drive.value_reference], &[value]),
            Status::Ok
        );
        let before = allocations();
        let status = s.step(k as f64 * h, h);
        made += allocations() - before;
        assert_eq!(status, Status::Ok, "step {k}: {}", show(&s.take_log()));
    }
    made
}

/// The FMI 2.0 binary's fmi2DoStep allocates nothing after the first steps,
/// measured by `allocations` (a counter of the process's C `malloc` calls on
/// this thread, which sees the loaded binary's allocations: panics if it
/// saw none in fmi2Instantiate).
pub fn no_allocation_in_steps<M: Model>(
    library: &Path,
    steps: u64,
    allocations: &dyn Fn() -> usize,
) {
    let lib = load(library);
    let before = allocations();
    let s = instance::<M>(&lib, "allocations");
    assert!(
        allocations() > before,
        "the counter saw no allocation in fmi2Instantiate: it does not see the binary's malloc calls"
    );
    initialize(&s);
    let made = step_allocations_of::<M, _>(&s, steps, allocations);
    assert_eq!(
        made,
        0,
        "{}: fmi2DoStep allocated {made} times in {steps} steps",
        M::MODEL_IDENTIFIER
    );
}
