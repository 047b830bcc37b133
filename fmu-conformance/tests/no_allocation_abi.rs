//! Stepping the built binaries allocates nothing, through either interface:
//! fmi2DoStep and fmi3DoStep after the first steps. The in-process checks
//! (`fmu-plant/tests/no_allocation.rs`) count the Rust allocator of a
//! statically linked model; here the cdylib is `dlopen`ed and allocates
//! through the C library, so this binary interposes the C allocator's entry
//! points (glibc: a `malloc` defined in the executable replaces the
//! library's for every shared object) and counts the calls per thread.
#![cfg(all(target_os = "linux", target_env = "gnu"))]

use std::cell::Cell;
use std::ffi::c_void;

thread_local! {
    /// Allocations on this thread: the harness's threads allocate too. A
    /// const-initialised `Cell` needs no allocation to reach.
    static CALLS: Cell<usize> = const { Cell::new(0) };
}

extern "C" {
    fn __libc_malloc(size: usize) -> *mut c_void;
    fn __libc_calloc(n: usize, size: usize) -> *mut c_void;
    fn __libc_realloc(p: *mut c_void, size: usize) -> *mut c_void;
    fn __libc_memalign(align: usize, size: usize) -> *mut c_void;
}

fn counted() {
    // try_with: the slot is gone while the thread is torn down.
    let _ = CALLS.try_with(|c| c.set(c.get() + 1));
}

/// Counts, then forwards to glibc's own allocator.
///
/// # Safety
/// The C `malloc` contract.
#[no_mangle]
pub unsafe extern "C" fn malloc(size: usize) -> *mut c_void {
    counted();
    // SAFETY: forwarded unchanged.
    unsafe { __libc_malloc(size) }
}

/// # Safety
/// The C `calloc` contract.
#[no_mangle]
pub unsafe extern "C" fn calloc(n: usize, size: usize) -> *mut c_void {
    counted();
    // SAFETY: forwarded unchanged.
    unsafe { __libc_calloc(n, size) }
}

/// # Safety
/// The C `realloc` contract.
#[no_mangle]
pub unsafe extern "C" fn realloc(p: *mut c_void, size: usize) -> *mut c_void {
    counted();
    // SAFETY: forwarded unchanged.
    unsafe { __libc_realloc(p, size) }
}

/// # Safety
/// The C `posix_memalign` contract.
#[no_mangle]
pub unsafe extern "C" fn posix_memalign(out: *mut *mut c_void, align: usize, size: usize) -> i32 {
    counted();
    // SAFETY: forwarded; `out` is writable by contract.
    unsafe {
        let p = __libc_memalign(align, size);
        if p.is_null() {
            return 12; // ENOMEM
        }
        *out = p;
    }
    0
}

/// # Safety
/// The C `aligned_alloc` contract.
#[no_mangle]
pub unsafe extern "C" fn aligned_alloc(align: usize, size: usize) -> *mut c_void {
    counted();
    // SAFETY: forwarded unchanged.
    unsafe { __libc_memalign(align, size) }
}

fn allocations() -> usize {
    CALLS.with(Cell::get)
}

macro_rules! allocation_suite {
    ($($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {$(
        mod $name {
            use fmu_conformance::library;
            type M = $fmu;

            #[test]
            fn fmi2_do_step_does_not_allocate() {
                fmi2_testkit::conformance::no_allocation_in_steps::<M>(&library::<M>(), 2000, &super::allocations);
            }

            #[test]
            fn fmi3_do_step_does_not_allocate() {
                fmi2_testkit::fmi3::conformance::no_allocation_in_steps3::<M>(&library::<M>(), 2000, &super::allocations);
            }
        }
    )*};
}

fmu_conformance::for_each_fmu!(allocation_suite);
