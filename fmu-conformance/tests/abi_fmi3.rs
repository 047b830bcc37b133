//! FMI 3.0 ABI tests of the built FMU binaries, one module per row of
//! `fmu_conformance::for_each_fmu!`: every check loads the same cdylib as
//! `tests/abi.rs` and drives it only through its `fmi3*` C symbols,
//! instantiating with the token of `modelDescription/fmi3/<id>.xml`. The
//! checks live in `fmi2_testkit::fmi3::conformance`.

macro_rules! abi3_suite {
    (@each $table:tt $($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {$(
        mod $name {
            use fmi2_testkit::fmi3::conformance as abi3;
            use fmu_conformance::library;

            type M = $fmu;

            #[test]
            fn exports_the_fmi3_and_fmi2_functions_and_nothing_else() {
                abi3::exported_symbols3::<M>(&library::<M>());
            }

            #[test]
            fn instantiate_checks_its_arguments() {
                abi3::instantiate_arguments3::<M>(&library::<M>());
            }

            #[test]
            fn illegal_call_sequences_are_refused_and_harmless() {
                abi3::illegal_call_sequences3::<M>(&library::<M>());
            }

            #[test]
            fn null_pointers_are_refused() {
                abi3::null_pointers3::<M>(&library::<M>());
            }

            #[test]
            fn value_references_types_and_arrays() {
                abi3::value_references3::<M>(&library::<M>());
            }

            #[test]
            fn inputs_are_validated() {
                abi3::input_validation3::<M>(&library::<M>());
            }

            #[test]
            fn do_step_checks_its_arguments_and_outputs() {
                abi3::do_step_arguments3::<M>(&library::<M>());
            }

            #[test]
            fn debug_logging_categories_and_plain_messages() {
                abi3::debug_logging3::<M>(&library::<M>());
            }

            #[test]
            fn fmu_state_round_trip_and_shared_blob_format() {
                abi3::fmu_state_round_trip3::<M>(&library::<M>());
            }

            #[test]
            fn hostile_state_blobs_are_refused() {
                fmu_conformance::for_each_other_fmu!($table, M, O => {
                    abi3::hostile_state_blobs3::<M, O>(&library::<M>(), &library::<O>());
                });
            }

            #[test]
            fn reset_reproduces_the_first_run() {
                abi3::reset3::<M>(&library::<M>());
            }

            #[test]
            fn parallel_instances_match_sequential_runs() {
                abi3::parallel_instances3::<M>(&library::<M>(), 2);
            }

            #[test]
            fn unsupported_functions_are_refused() {
                abi3::unsupported_functions3::<M>(&library::<M>());
            }

            $(
                #[test]
                fn $extra() {
                    fmu_conformance::optional3::$extra::<M>();
                }
            )*
        }
    )*};
    // The table's rows: every module gets the whole table for its pairings.
    ($($name:ident: $fmu:ty [$($extra:ident),*]),* $(,)?) => {
        abi3_suite!(@each [$($name: $fmu [$($extra),*]),*] $($name: $fmu [$($extra),*]),*);
    };
}

fmu_conformance::for_each_fmu!(abi3_suite);
