//! Reliability tests of the built FMU binaries, one module per row of
//! `fmu_conformance::for_each_fmu!`, driven only through their FMI 2.0 C
//! symbols (the `fmi3_` tests: through their FMI 3.0 symbols). One test per
//! item of docs/reliability.md; the checks live in
//! `fmi2_testkit::reliability`, `fmi2_testkit::fuzz` and
//! `fmi2_testkit::conformance`.
//!
//! The tests take a common lock so that none runs while another does: the
//! resident-memory and cost-per-step measurements must not see other tests'
//! threads.
//!
//! `FUZZ_CALLS` and `FUZZ_SEED` change the fuzz run (tools/fuzz_long.sh);
//! `FUZZ_TRACE=1` appends the calls leading to each violation.

use std::sync::{Mutex, MutexGuard};

static SERIAL: Mutex<()> = Mutex::new(());

fn alone() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

macro_rules! reliability_suite {
    (@each $table:tt $($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {$(
        mod $name {
            use super::alone;
            use fmi2_testkit::conformance as abi;
            use fmi2_testkit::fuzz::{self, FuzzConfig};
            use fmi2_testkit::reliability;
            use fmu_conformance::{library, Fmu};

            type M = $fmu;

            /// The FMU's fuzz settings, with three state blobs of every
            /// other FMU as foreign blobs.
            fn fuzz_config(calls: u64) -> FuzzConfig {
                let mut cfg = FuzzConfig::new(fuzz::seed_from_env(M::FUZZ_SEED), calls);
                M::configure_fuzz(&mut cfg);
                fmu_conformance::for_each_other_fmu!($table, M, O => {
                    cfg.foreign_blobs.extend(fuzz::state_blobs::<O>(&library::<O>(), 3));
                });
                cfg
            }

            /// The hostile blobs, with every other FMU's blobs among them.
            fn hostile_state_blobs() {
                fmu_conformance::for_each_other_fmu!($table, M, O => {
                    abi::hostile_state_blobs::<M, O>(&library::<M>(), &library::<O>());
                });
            }

            /// Items 1 and 2: random call sequences (>= 1e5 calls) checked
            /// against the README status table, with reference episodes
            /// proving that rejected calls lose nothing.
            #[test]
            fn fuzz_random_call_sequences() {
                let _alone = alone();
                let cfg = fuzz_config(fuzz::calls_from_env(100_000));
                reliability::fuzz_random_call_sequences::<M>(
                    &library::<M>(),
                    &cfg,
                    M::UNREACHABLE_STATES,
                );
            }

            /// Items 1 and 2 for the FMI 3.0 interface of the same binary:
            /// random call sequences (>= 1e5 calls) checked against the
            /// FMI 3.0 contract, refused calls checked to change nothing,
            /// reference episodes. The foreign blobs come from the other
            /// FMUs' FMI 2.0 interface: the blob format is shared.
            #[test]
            fn fmi3_fuzz_random_call_sequences() {
                let _alone = alone();
                let mut cfg = fuzz_config(fuzz::calls_from_env(100_000));
                cfg.seed = fuzz::seed_from_env(M::FUZZ3_SEED);
                reliability::fuzz3_random_call_sequences::<M>(
                    &library::<M>(),
                    &cfg,
                    M::UNREACHABLE_STATES,
                );
            }

            /// Item 3: hostile FMU-state blobs.
            #[test]
            fn hostile_state_blobs_are_refused() {
                let _alone = alone();
                hostile_state_blobs();
            }

            /// States taken before initialization survive serialization (found
            /// by the fuzzer: before the fix the controller refused its own
            /// blobs).
            #[test]
            fn states_before_initialization_round_trip() {
                let _alone = alone();
                abi::fmu_state_before_initialization::<M>(&library::<M>());
            }

            /// Item 4: no growth of resident memory over 10 000 instance lives
            /// after a warm-up of 500.
            #[test]
            fn no_memory_growth_over_10000_instance_lives() {
                let _alone = alone();
                reliability::no_memory_growth::<M>(&library::<M>(), 500, 10_000, M::MEMORY_SLACK_KIB);
            }

            /// Item 4: what tools/leak_check.sh runs under valgrind (short
            /// versions of the other tests).
            #[test]
            #[ignore = "run under valgrind by tools/leak_check.sh"]
            fn leak_check_driver() {
                let _alone = alone();
                let cfg = fuzz_config(fuzz::calls_from_env(5_000));
                reliability::leak_check_driver::<M>(&library::<M>(), &cfg, M::LEAK_CHECK_CYCLES);
                hostile_state_blobs();
                M::leak_check_extra(&library::<M>());
            }

            /// Item 5: 16 instances stepped from 8 threads.
            #[test]
            fn sixteen_instances_on_eight_threads() {
                let _alone = alone();
                abi::parallel_instances_migrating::<M>(&library::<M>(), 16, 8);
            }

            /// Item 5 through FMI 3.0: 16 instances stepped from 8 threads.
            #[test]
            fn fmi3_sixteen_instances_on_eight_threads() {
                let _alone = alone();
                fmi2_testkit::fmi3::conformance::parallel_instances_migrating3::<M>(&library::<M>(), 16, 8);
            }

            /// Item 6: 24 h of simulated time at 0.01 s (8.64 million steps).
            #[test]
            fn day_long_run_without_drift() {
                let _alone = alone();
                M::day_long_run(&library::<M>());
            }
        }
    )*};
    // The table's rows: every module gets the whole table for its pairings.
    ($($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {
        reliability_suite!(@each [$($name: $fmu [$($extra),*]),*] $($name: $fmu [$($extra),*]),*);
    };
}

fmu_conformance::for_each_fmu!(reliability_suite);
