//! Reliability tests of the built `AuvHeadingController` binary,
//! driven only through its FMI 2.0 C symbols
//! (`target/<profile>/deps/libfmu_controller.so`). One test per item of
//! docs/reliability.md; the checks live in `fmi2::reliability`,
//! `fmi2::fuzz` and `fmi2::conformance`, shared with the plant FMU.
//!
//! The tests take a common lock so that none runs while another does: the
//! resident-memory and cost-per-step measurements must not see other tests'
//! threads.
//!
//! `FUZZ_CALLS` and `FUZZ_SEED` change the fuzz run (tools/fuzz_long.sh);
//! `FUZZ_TRACE=1` appends the calls leading to each violation.

use fmi2::conformance as abi;
use fmi2::fuzz::{self, FuzzConfig};
use fmi2::loader::{Library, Slave};
use fmi2::reliability;
use fmi2::types::status_kind;
use fmi2::{Model, Status};
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use std::time::Instant;

fn library() -> PathBuf {
    abi::cdylib_path("fmu_controller")
}

fn other_library() -> PathBuf {
    abi::cdylib_path("fmu_plant")
}

static SERIAL: Mutex<()> = Mutex::new(());

fn alone() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Default seed of the CI run.
const SEED: u64 = 0x0C7A_0001;

fn fuzz_config(calls: u64) -> FuzzConfig {
    let mut cfg = FuzzConfig::new(fuzz::seed_from_env(SEED), calls);
    // Communication steps must be whole multiples of sample_period (0.01 s).
    cfg.accepts_step = |ns| ns % 10_000_000 == 0;
    cfg.foreign_blobs = fuzz::state_blobs::<Plant>(&other_library(), 3);
    cfg
}

/// Items 1 and 2: random call sequences (>= 1e5 calls) checked against the
/// README status table, with reference episodes proving that rejected calls
/// lose nothing.
#[test]
fn fuzz_random_call_sequences() {
    let _alone = alone();
    let cfg = fuzz_config(fuzz::calls_from_env(100_000));
    // No call sequence drives the controller into the Error state: its steps
    // cannot fail once the arguments are accepted.
    reliability::fuzz_random_call_sequences::<Controller>(&library(), &cfg, &["Error"]);
}

/// Item 3: hostile FMU-state blobs.
#[test]
fn hostile_state_blobs_are_refused() {
    let _alone = alone();
    abi::hostile_state_blobs::<Controller, Plant>(&library(), &other_library());
}

/// States taken before initialization survive serialization (found by the
/// fuzzer: before the fix the controller refused its own blobs).
#[test]
fn states_before_initialization_round_trip() {
    let _alone = alone();
    abi::fmu_state_before_initialization::<Controller>(&library());
}

/// Largest growth of resident memory over 10 000 instance lives after a
/// warm-up of 500: allocator noise, far below one leaked state per cycle
/// (a controller blob alone is 57 KiB: a leak would grow 570 MB).
const MEMORY_SLACK_KIB: i64 = 1024;

/// Item 4: no growth of resident memory.
#[test]
fn no_memory_growth_over_10000_instance_lives() {
    let _alone = alone();
    reliability::no_memory_growth::<Controller>(&library(), 500, 10_000, MEMORY_SLACK_KIB);
}

/// Item 4: what tools/leak_check.sh runs under valgrind (short versions of
/// the other tests).
#[test]
#[ignore = "run under valgrind by tools/leak_check.sh"]
fn leak_check_driver() {
    let _alone = alone();
    let cfg = fuzz_config(fuzz::calls_from_env(5_000));
    reliability::leak_check_driver::<Controller, Plant>(&library(), &other_library(), &cfg, 100);
    closed_loop(&library(), &other_library(), 20_000, 10_000, 10_000);
}

/// Item 5: 16 instances stepped from 8 threads.
#[test]
fn sixteen_instances_on_eight_threads() {
    let _alone = alone();
    abi::parallel_instances_migrating::<Controller>(&library(), 16, 8);
}

/// What [`closed_loop`] measured.
struct ClosedLoop {
    final_time: [f64; 2],
    time_mismatches: u64,
    non_finite: u64,
    first_ns_per_step: f64,
    last_ns_per_step: f64,
    switches: i32,
}

/// `$s.$f(args)` through the C ABI of instance `$s`, asserting fmi2OK
/// (`$what` and the instance's log on failure).
macro_rules! call {
    ($s:ident . $f:ident ( $($arg:expr),* ), $what:literal) => {
        let code = ($s.api.$f)($s.component, $($arg),*);
        assert_eq!(code, 0, "{}: {:?}", $what, $s.take_log());
    };
}

/// The controller (fusion, the default) steering the plant (paper waves at
/// sea state 4) through a 90 deg heading change every 10 minutes, for
/// `steps` steps of 0.01 s with the master's time from integers. Checks the
/// FMU time of both after every step, every output after every step, and
/// times windows of `window` steps (the fastest window of the first and
/// last `span` steps).
fn closed_loop(
    controller: &std::path::Path,
    plant: &std::path::Path,
    steps: u64,
    window: u64,
    span: u64,
) -> ClosedLoop {
    let (clib, plib) = (
        Library::load(controller).unwrap(),
        Library::load(plant).unwrap(),
    );
    let guid = Controller::GUID.to_string();
    let c = Slave::instantiate(&clib, "controller", &guid, false).unwrap();
    let p = Slave::instantiate(&plib, "plant", Plant::GUID, false).unwrap();
    let cvr = abi::value_reference::<Controller>;
    let pvr = abi::value_reference::<Plant>;
    let (reference, heading, sea_state_c) = (
        cvr("heading_reference"),
        cvr("heading_measured"),
        cvr("sea_state"),
    );
    let (rudder, switch_count) = (cvr("rudder_command"), cvr("switch_count"));
    let c_outputs: Vec<u32> = Controller::VARIABLES
        .iter()
        .filter(|v| v.causality == fmi2::variables::Causality::Output)
        .filter(|v| v.var_type() == fmi2::variables::VarType::Real)
        .map(|v| v.value_reference)
        .collect();
    let (p_rudder, p_heading, p_sea_state) = (
        pvr("rudder_command"),
        pvr("heading_measured"),
        pvr("sea_state"),
    );
    assert_eq!(c.set_integer(&[sea_state_c], &[4]), Status::Ok);
    assert_eq!(p.set_integer(&[p_sea_state], &[4]), Status::Ok);
    assert_eq!(c.initialize(), Status::Ok, "{:?}", c.take_log());
    assert_eq!(p.initialize(), Status::Ok, "{:?}", p.take_log());
    let h = 0.01;
    let h_ns = 10_000_000u64;
    let mut outputs = vec![0.0; c_outputs.len()];
    let (mut mismatches, mut non_finite) = (0u64, 0u64);
    let (mut first, mut last) = (f64::INFINITY, f64::INFINITY);
    let mut final_time = [0.0; 2];
    let mut started = Instant::now();
    for n in 0..steps {
        let t = (n * h_ns) as f64 / 1e9;
        let expected = ((n + 1) * h_ns) as f64 / 1e9;
        // 0, 90, 180, 270 deg, a new heading every 10 minutes
        let target = ((n / 60_000) % 4) as f64 * std::f64::consts::FRAC_PI_2;
        let (mut psi, mut delta) = (0.0, 0.0);
        let (mut tc, mut tp) = (f64::NAN, f64::NAN);
        // SAFETY: live components, arrays of the stated lengths, writable values.
        unsafe {
            call!(p.get_real(&p_heading, 1, &mut psi), "plant fmi2GetReal");
            call!(c.set_real(&heading, 1, &psi), "controller fmi2SetReal");
            call!(c.set_real(&reference, 1, &target), "controller fmi2SetReal");
            call!(c.do_step(t, h, 1), "controller fmi2DoStep");
            let (n_out, out) = (c_outputs.len(), outputs.as_mut_ptr());
            call!(
                c.get_real(c_outputs.as_ptr(), n_out, out),
                "controller fmi2GetReal"
            );
            call!(c.get_real(&rudder, 1, &mut delta), "controller fmi2GetReal");
            call!(p.set_real(&p_rudder, 1, &delta), "plant fmi2SetReal");
            call!(p.do_step(t, h, 1), "plant fmi2DoStep");
            let kind = status_kind::LAST_SUCCESSFUL_TIME;
            call!(
                c.get_real_status(kind, &mut tc),
                "controller fmi2GetRealStatus"
            );
            call!(p.get_real_status(kind, &mut tp), "plant fmi2GetRealStatus");
        }
        mismatches += (tc.to_bits() != expected.to_bits()) as u64;
        mismatches += (tp.to_bits() != expected.to_bits()) as u64;
        non_finite += (outputs.iter().any(|x| !x.is_finite()) || !psi.is_finite()) as u64;
        final_time = [tc, tp];
        if (n + 1) % window == 0 {
            let ns = started.elapsed().as_nanos() as f64 / window as f64;
            if n < span {
                first = first.min(ns);
            }
            if n >= steps - span {
                last = last.min(ns);
            }
            started = Instant::now();
        }
    }
    let (status, switches) = c.get_integer(&[switch_count]);
    assert_eq!(status, Status::Ok);
    ClosedLoop {
        final_time,
        time_mismatches: mismatches,
        non_finite,
        first_ns_per_step: first,
        last_ns_per_step: last,
        switches: switches[0],
    }
}

/// Item 6: 24 h of simulated time at 0.01 s (8.64 million steps) of the
/// controller in fusion mode, in closed loop with the plant FMU.
#[test]
fn day_long_run_without_drift() {
    let _alone = alone();
    let r = closed_loop(&library(), &other_library(), 8_640_000, 100_000, 1_000_000);
    println!(
        "8640000 closed-loop steps of 0.01 s: final time {:?} s (controller, plant), {} time \
         mismatches, {} steps with a non-finite value, {} strategy switches, {:.0} ns/step in the \
         first million, {:.0} ns/step in the last (ratio {:.3})",
        r.final_time,
        r.time_mismatches,
        r.non_finite,
        r.switches,
        r.first_ns_per_step,
        r.last_ns_per_step,
        r.last_ns_per_step / r.first_ns_per_step
    );
    assert_eq!(r.time_mismatches, 0, "an FMU time drifted");
    assert_eq!(r.final_time, [86_400.0; 2]);
    assert_eq!(r.non_finite, 0, "a value went non-finite");
    assert!(
        r.last_ns_per_step <= 1.5 * r.first_ns_per_step,
        "the cost per step grew from {:.0} to {:.0} ns",
        r.first_ns_per_step,
        r.last_ns_per_step
    );
}
