//! ABI tests of the built FMU binaries, one module per row of
//! `fmu_conformance::for_each_fmu!`: every check loads the cdylib that
//! `cargo test` built (`target/<profile>/deps/libfmu_plant.so`, or the copy
//! in `FMI2_BINARY_DIR`) and drives it only through its FMI 2.0 C symbols.
//! The checks live in `fmi2_testkit::conformance`.

macro_rules! abi_suite {
    (@each $table:tt $($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {$(
        mod $name {
            use fmi2_testkit::conformance as abi;
            use fmu_conformance::{library, Fmu};

            type M = $fmu;

            #[test]
            fn exports_exactly_the_fmi2_and_fmi3_functions() {
                abi::exported_symbols::<M>(&library::<M>());
            }

            #[test]
            fn instantiate_checks_its_arguments() {
                abi::instantiate_arguments::<M>(&library::<M>());
            }

            #[test]
            fn illegal_call_sequences_are_refused_and_harmless() {
                abi::illegal_call_sequences::<M>(&library::<M>());
            }

            #[test]
            fn null_pointers_are_refused() {
                abi::null_pointers::<M>(&library::<M>());
            }

            #[test]
            fn unknown_value_references_are_refused() {
                abi::unknown_value_references::<M>(&library::<M>());
            }

            #[test]
            fn inputs_are_validated() {
                abi::input_validation::<M>(&library::<M>());
            }

            #[test]
            fn do_step_checks_its_arguments() {
                abi::do_step_arguments::<M>(&library::<M>());
            }

            #[test]
            fn variable_communication_step_sizes() {
                abi::variable_step_sizes::<M>(
                    &library::<M>(),
                    M::STEP_PATTERN,
                    M::STEP_PATTERN_REPEATS,
                    M::COMPARE_TO_UNIFORM,
                );
            }

            #[test]
            fn debug_logging_categories_and_escaping() {
                abi::debug_logging::<M>(&library::<M>());
            }

            #[test]
            fn fmu_state_get_set_serialize() {
                abi::fmu_state_round_trip::<M>(&library::<M>());
            }

            #[test]
            fn corrupt_state_blobs_are_refused() {
                abi::corrupt_state_blobs::<M>(&library::<M>());
            }

            #[test]
            fn other_fmus_states_are_refused() {
                fmu_conformance::for_each_other_fmu!($table, M, O => {
                    abi::foreign_state_rejected::<M, O>(&library::<M>(), &library::<O>());
                });
            }

            #[test]
            fn reset_reproduces_the_first_run() {
                abi::reset::<M>(&library::<M>());
            }

            #[test]
            fn parallel_instances_match_sequential_runs() {
                abi::parallel_instances::<M>(&library::<M>(), 2);
            }

            #[test]
            fn unsupported_functions_and_status_queries() {
                abi::unsupported_functions::<M>(&library::<M>());
            }

            /// The committed cross-check reference, recorded by FMPy from the
            /// Linux binary, is reproduced bit for bit (the determinism
            /// guarantee; run on every platform's binary by
            /// scripts/test-platforms.sh).
            #[test]
            fn reproduces_the_committed_cross_check_reference() {
                fmi2_testkit::cross_check::committed_reference_reproduced::<M>(&library::<M>());
            }

            $(
                #[test]
                fn $extra() {
                    fmu_conformance::optional::$extra::<M>();
                }
            )*
        }
    )*};
    // The table's rows: every module gets the whole table for its pairings.
    ($($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {
        abi_suite!(@each [$($name: $fmu [$($extra),*]),*] $($name: $fmu [$($extra),*]),*);
    };
}

fmu_conformance::for_each_fmu!(abi_suite);
