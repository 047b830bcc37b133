//! The FMUs under test and what differs between them. `tests/abi.rs`,
//! `tests/abi_fmi3.rs` (the FMI 3.0 interface of the same binaries) and
//! `tests/reliability.rs` run the `fmi2_testkit` suites over every row of
//! [`for_each_fmu!`], each FMU in a test module of its own
//! (`plant::fmu_state_get_set_serialize`); the checks that pair an FMU with
//! a foreign one pair it with every other row.
//!
//! Adding an FMU: a row in [`for_each_fmu!`], its crate as a dependency, and
//! an [`Fmu`] impl with its settings.

mod closed_loop;
mod controller;
mod plant;

use fmi2::Model;
use fmi2_testkit::conformance::CompareToUniform;
use fmi2_testkit::fmi3::loader::Instance3;
use fmi2_testkit::fuzz::FuzzConfig;
use fmi2_testkit::loader::Slave;
use std::any::TypeId;
use std::path::{Path, PathBuf};

/// The FMUs of the workspace, one row each: the test-module name, the model
/// type (which implements [`Fmu`]) and, in brackets, the optional ABI checks
/// that apply to it (functions of [`optional`], bounded by the trait that
/// holds their setting).
///
/// `for_each_fmu!(suite)` invokes `suite!` with the rows.
#[macro_export]
macro_rules! for_each_fmu {
    ($suite:ident) => {
        $suite! {
            plant: fmu_plant::Plant [reset_recovers_from_the_error_state],
            controller: fmu_controller::Controller [step_not_a_multiple_of_the_sample_period_is_refused],
        }
    };
}

/// Runs `$body` with the type alias `$other` for every row of the table
/// `[rows]` whose model is not `$me`.
#[macro_export]
macro_rules! for_each_other_fmu {
    ([$($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?], $me:ty, $other:ident => $body:block) => {
        $(
            if $crate::differ::<$fmu, $me>() {
                type $other = $fmu;
                $body
            }
        )*
    };
}

/// Whether `A` and `B` are different types.
pub fn differ<A: 'static, B: 'static>() -> bool {
    TypeId::of::<A>() != TypeId::of::<B>()
}

/// An FMU under test: its binary and the settings its checks need beyond
/// the variable table.
pub trait Fmu: Model {
    /// The crate that builds the binary, with underscores (`fmu_plant`).
    const CRATE: &'static str;
    /// `variable_step_sizes`: the pattern of communication steps, how often
    /// it is repeated, and what is compared with the uniform-step run.
    const STEP_PATTERN: &'static [f64];
    const STEP_PATTERN_REPEATS: usize;
    const COMPARE_TO_UNIFORM: CompareToUniform<'static>;
    /// Default seed of the CI fuzz run.
    const FUZZ_SEED: u64;
    /// Default seed of the CI fuzz run of the FMI 3.0 interface.
    const FUZZ3_SEED: u64;
    /// The fuzzer's settings for this FMU (the other FMUs' state blobs are
    /// added by the suite).
    fn configure_fuzz(cfg: &mut FuzzConfig);
    /// Machine states no call sequence reaches.
    const UNREACHABLE_STATES: &'static [&'static str];
    /// Largest growth of resident memory over 10 000 instance lives after a
    /// warm-up of 500.
    const MEMORY_SLACK_KIB: i64;
    /// Instance lives in the valgrind driver.
    const LEAK_CHECK_CYCLES: u64;
    /// What the valgrind driver runs beyond the shared checks.
    fn leak_check_extra(_library: &Path) {}
    /// Item 6 of docs/reliability.md: 24 h of simulated time at 0.01 s.
    fn day_long_run(library: &Path);
}

/// An FMU whose steps can fail into the Error state.
pub trait ErrorReachable: Fmu {
    /// Make the next step fail.
    fn provoke_error(s: &Slave);
    /// The same through the FMI 3.0 interface.
    fn provoke_error3(s: &Instance3);
}

/// An FMU that refuses some communication step sizes.
pub trait RefusesStepSizes: Fmu {
    /// A step size it refuses.
    const REFUSED_STEP: f64;
}

/// The binary under test of `F` (see `fmi2_testkit::binary::cdylib_path`:
/// the freshly built cdylib, or the one in `FMI2_BINARY_DIR`).
pub fn library<F: Fmu>() -> PathBuf {
    fmi2_testkit::binary::cdylib_path(F::CRATE)
}

/// ABI checks that apply to some FMUs only: a row of [`for_each_fmu!`] lists
/// the ones it runs.
pub mod optional {
    use super::{library, ErrorReachable, RefusesStepSizes};
    use fmi2_testkit::conformance as abi;

    pub fn reset_recovers_from_the_error_state<F: ErrorReachable>() {
        abi::reset_from_error_state::<F>(&library::<F>(), F::provoke_error);
    }

    pub fn step_not_a_multiple_of_the_sample_period_is_refused<F: RefusesStepSizes>() {
        abi::step_size_rejected::<F>(&library::<F>(), F::REFUSED_STEP);
    }
}

/// The FMI 3.0 versions of [`optional`], under the same names (the rows of
/// [`for_each_fmu!`] list them once for both interfaces).
pub mod optional3 {
    use super::{library, ErrorReachable, RefusesStepSizes};
    use fmi2_testkit::fmi3::conformance as abi3;

    pub fn reset_recovers_from_the_error_state<F: ErrorReachable>() {
        abi3::reset_from_error_state3::<F>(&library::<F>(), F::provoke_error3);
    }

    pub fn step_not_a_multiple_of_the_sample_period_is_refused<F: RefusesStepSizes>() {
        abi3::step_size_rejected3::<F>(&library::<F>(), F::REFUSED_STEP);
    }
}
