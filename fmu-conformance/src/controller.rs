//! The settings of `AuvHeadingController`.

use crate::closed_loop::closed_loop;
use crate::{library, Fmu, RefusesStepSizes};
use fmi2_testkit::conformance::CompareToUniform;
use fmi2_testkit::fuzz::FuzzConfig;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::path::Path;

impl Fmu for Controller {
    const CRATE: &'static str = "fmu_controller";

    // Steps that are whole multiples of sample_period (0.01 s) run the same
    // samples as 0.01 s steps: bit-identical to the uniform run.
    const STEP_PATTERN: &'static [f64] = &[0.01, 0.02, 0.05, 0.03];
    const STEP_PATTERN_REPEATS: usize = 100;
    const COMPARE_TO_UNIFORM: CompareToUniform<'static> = CompareToUniform {
        outputs: &["rudder_command", "heading_error"],
        tolerance: 0.0,
    };

    const FUZZ_SEED: u64 = 0x0C7A_0001;
    const FUZZ3_SEED: u64 = 0x0C7A_3001;

    fn configure_fuzz(cfg: &mut FuzzConfig) {
        // Communication steps must be whole multiples of sample_period (0.01 s).
        cfg.accepts_step = |ns| ns % 10_000_000 == 0;
    }

    // No call sequence drives the controller into the Error state: its steps
    // cannot fail once the arguments are accepted.
    const UNREACHABLE_STATES: &'static [&'static str] = &["Error"];

    /// Allocator noise, far below one leaked state per cycle (a controller
    /// blob alone is 57 KiB: a leak would grow 570 MB).
    const MEMORY_SLACK_KIB: i64 = 1024;

    const LEAK_CHECK_CYCLES: u64 = 100;

    /// A short closed loop with the plant.
    fn leak_check_extra(library_path: &Path) {
        closed_loop(library_path, &library::<Plant>(), 20_000, 10_000, 10_000);
    }

    /// The controller in fusion mode, in closed loop with the plant FMU.
    fn day_long_run(library_path: &Path) {
        let r = closed_loop(
            library_path,
            &library::<Plant>(),
            8_640_000,
            100_000,
            1_000_000,
        );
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
        // The plant's coarse guard against cost that grows with the run
        // (accumulating state would make the last million steps many times
        // dearer than the first), not a timing benchmark: on this 2-core
        // machine, whose speed drifts by 1.5-2x within minutes, the same code
        // has measured 1.55x.
        assert!(
            r.last_ns_per_step <= 3.0 * r.first_ns_per_step,
            "the cost per step grew from {:.0} to {:.0} ns",
            r.first_ns_per_step,
            r.last_ns_per_step
        );
    }
}

impl RefusesStepSizes for Controller {
    /// Not a whole multiple of sample_period (0.01 s).
    const REFUSED_STEP: f64 = 0.015;
}
