//! The settings of `AuvHeadingPlant`.

use crate::{ErrorReachable, Fmu};
use fmi2::Status;
use fmi2_testkit::binary::value_reference;
use fmi2_testkit::conformance::{self as abi, CompareToUniform};
use fmi2_testkit::fmi3::loader::Instance3;
use fmi2_testkit::fuzz::FuzzConfig;
use fmi2_testkit::loader::Slave;
use fmu_plant::Plant;
use std::path::Path;

impl Fmu for Plant {
    const CRATE: &'static str = "fmu_plant";

    // Any step size: RK4 sub-steps of at most max_internal_step, so the
    // mixed run stays within integration error of a uniform 5 ms run (about
    // 4e-7 rad after 11 s, from the servo's rate-limit kink). heading_measured
    // is left out: its noise is drawn once per communication step.
    const STEP_PATTERN: &'static [f64] = &[0.01, 0.02, 0.005, 0.015, 0.005];
    const STEP_PATTERN_REPEATS: usize = 200;
    const COMPARE_TO_UNIFORM: CompareToUniform<'static> = CompareToUniform {
        outputs: &["heading", "yaw_rate", "sway_velocity", "rudder_angle"],
        tolerance: 1e-5,
    };

    const FUZZ_SEED: u64 = 0x0F1A_0001;
    const FUZZ3_SEED: u64 = 0x0F1A_3001;

    fn configure_fuzz(cfg: &mut FuzzConfig) {
        // Positive yaw damping makes the hull diverge: the next excited step
        // fails into the Error state, so that state is fuzzed too.
        cfg.diverging = Some(("N_r", 1e300));
    }

    const UNREACHABLE_STATES: &'static [&'static str] = &[];

    /// Allocator noise, far below one leaked state per cycle (a plant blob
    /// alone is about 1 KiB: a leak would grow 10 MB).
    const MEMORY_SLACK_KIB: i64 = 1024;

    const LEAK_CHECK_CYCLES: u64 = 200;

    /// Paper waves and Gauss-Markov current at sea state 4.
    fn day_long_run(library: &Path) {
        let sea_state = value_reference::<Plant>("sea_state");
        let steps = 8_640_000;
        let report = abi::long_run::<Plant>(library, steps, 100_000, 1_000_000, |s| {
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
}

impl ErrorReachable for Plant {
    // Positive yaw damping N_r makes the hull violently unstable: the state
    // overflows to infinity within a step and the step fails.
    fn provoke_error(s: &Slave) {
        let n_r = value_reference::<Plant>("N_r");
        assert_eq!(s.set_real(&[n_r], &[1e300]), Status::Ok);
    }

    fn provoke_error3(s: &Instance3) {
        let n_r = value_reference::<Plant>("N_r");
        assert_eq!(s.set_float64(&[n_r], &[1e300]), Status::Ok);
    }
}
