//! Reliability tests of the built `AuvHeadingPlant` binary, driven
//! only through its FMI 2.0 C symbols (`target/<profile>/deps/libfmu_plant.so`).
//! One test per item of docs/reliability.md; the checks live in
//! `fmi2::reliability`, `fmi2::fuzz` and `fmi2::conformance`, shared with
//! the controller FMU.
//!
//! The tests take a common lock so that none runs while another does: the
//! resident-memory and cost-per-step measurements must not see other tests'
//! threads.
//!
//! `FUZZ_CALLS` and `FUZZ_SEED` change the fuzz run (tools/fuzz_long.sh);
//! `FUZZ_TRACE=1` appends the calls leading to each violation.

use fmi2::conformance as abi;
use fmi2::fuzz::{self, FuzzConfig};
use fmi2::reliability;
use fmi2::Status;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

fn library() -> PathBuf {
    abi::cdylib_path("fmu_plant")
}

fn other_library() -> PathBuf {
    abi::cdylib_path("fmu_controller")
}

static SERIAL: Mutex<()> = Mutex::new(());

fn alone() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Default seed of the CI run.
const SEED: u64 = 0x0F1A_0001;

fn fuzz_config(calls: u64) -> FuzzConfig {
    let mut cfg = FuzzConfig::new(fuzz::seed_from_env(SEED), calls);
    // Positive yaw damping makes the hull diverge: the next excited step
    // fails into the Error state, so that state is fuzzed too.
    cfg.diverging = Some(("N_r", 1e300));
    cfg.foreign_blobs = fuzz::state_blobs::<Controller>(&other_library(), 3);
    cfg
}

/// Items 1 and 2: random call sequences (>= 1e5 calls) checked against the
/// README status table, with reference episodes proving that rejected calls
/// lose nothing.
#[test]
fn fuzz_random_call_sequences() {
    let _alone = alone();
    let cfg = fuzz_config(fuzz::calls_from_env(100_000));
    reliability::fuzz_random_call_sequences::<Plant>(&library(), &cfg, &[]);
}

/// Item 3: hostile FMU-state blobs.
#[test]
fn hostile_state_blobs_are_refused() {
    let _alone = alone();
    abi::hostile_state_blobs::<Plant, Controller>(&library(), &other_library());
}

/// States taken before initialization survive serialization (found by the fuzzer).
#[test]
fn states_before_initialization_round_trip() {
    let _alone = alone();
    abi::fmu_state_before_initialization::<Plant>(&library());
}

/// Largest growth of resident memory over 10 000 instance lives after a
/// warm-up of 500: allocator noise, far below one leaked state per cycle
/// (a plant blob alone is about 1 KiB: a leak would grow 10 MB).
const MEMORY_SLACK_KIB: i64 = 1024;

/// Item 4: no growth of resident memory.
#[test]
fn no_memory_growth_over_10000_instance_lives() {
    let _alone = alone();
    reliability::no_memory_growth::<Plant>(&library(), 500, 10_000, MEMORY_SLACK_KIB);
}

/// Item 4: what tools/leak_check.sh runs under valgrind (short versions of
/// the other tests).
#[test]
#[ignore = "run under valgrind by tools/leak_check.sh"]
fn leak_check_driver() {
    let _alone = alone();
    let cfg = fuzz_config(fuzz::calls_from_env(5_000));
    reliability::leak_check_driver::<Plant, Controller>(&library(), &other_library(), &cfg, 200);
}

/// Item 5: 16 instances stepped from 8 threads.
#[test]
fn sixteen_instances_on_eight_threads() {
    let _alone = alone();
    abi::parallel_instances_migrating::<Plant>(&library(), 16, 8);
}

/// Item 6: 24 h of simulated time at 0.01 s (8.64 million steps), paper
/// waves and Gauss-Markov current at sea state 4.
#[test]
fn day_long_run_without_drift() {
    let _alone = alone();
    let sea_state = abi::value_reference::<Plant>("sea_state");
    let steps = 8_640_000;
    let report = abi::long_run::<Plant>(&library(), steps, 100_000, 1_000_000, |s| {
        assert_eq!(s.set_integer(&[sea_state], &[4]), Status::Ok);
    });
    println!(
        "{} steps of {} s: final time {} s, {} time mismatches, {} non-finite output reads, \
         {:.0} ns/step in the first million, {:.0} ns/step in the last (ratio {:.3})",
        report.steps,
        report.step_size,
        report.final_time,
        report.time_mismatches,
        report.non_finite_reads,
        report.first_ns_per_step,
        report.last_ns_per_step,
        report.cost_ratio()
    );
    assert_eq!(report.time_mismatches, 0, "the FMU time drifted");
    assert_eq!(report.final_time, 86_400.0);
    assert_eq!(report.non_finite_reads, 0, "an output went non-finite");
    // A coarse guard against cost that grows with the run (state that
    // accumulates would make the last million steps many times dearer than
    // the first: an O(n) step gives about 16x here), not a timing benchmark:
    // on a loaded 2-core machine the same code has measured 1.65x.
    assert!(
        report.cost_ratio() <= 3.0,
        "the cost per step grew from {:.0} to {:.0} ns",
        report.first_ns_per_step,
        report.last_ns_per_step
    );
}
