//! ABI tests of the built `AuvHeadingController` binary: every check loads
//! the cdylib that `cargo test` built
//! (`target/<profile>/deps/libfmu_controller.so`) and drives it only through
//! its FMI 2.0 C symbols. The checks themselves live in `fmi2::conformance`,
//! shared with the plant FMU.

use fmi2::conformance as abi;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::path::PathBuf;

fn library() -> PathBuf {
    abi::cdylib_path("fmu_controller")
}

#[test]
fn exports_exactly_the_fmi2_functions() {
    abi::exported_symbols::<Controller>(&library());
}

#[test]
fn instantiate_checks_its_arguments() {
    abi::instantiate_arguments::<Controller>(&library());
}

#[test]
fn illegal_call_sequences_are_refused_and_harmless() {
    abi::illegal_call_sequences::<Controller>(&library());
}

#[test]
fn null_pointers_are_refused() {
    abi::null_pointers::<Controller>(&library());
}

#[test]
fn unknown_value_references_are_refused() {
    abi::unknown_value_references::<Controller>(&library());
}

#[test]
fn inputs_are_validated() {
    abi::input_validation::<Controller>(&library());
}

#[test]
fn do_step_checks_its_arguments() {
    abi::do_step_arguments::<Controller>(&library());
}

#[test]
fn whole_sample_communication_steps() {
    // Steps that are whole multiples of sample_period (0.01 s) run the same
    // samples as 0.01 s steps: bit-identical to the uniform run.
    abi::variable_step_sizes::<Controller>(
        &library(),
        &[0.01, 0.02, 0.05, 0.03],
        100,
        abi::CompareToUniform {
            outputs: &["rudder_command", "heading_error"],
            tolerance: 0.0,
        },
    );
}

#[test]
fn step_not_a_multiple_of_the_sample_period_is_refused() {
    abi::step_size_rejected::<Controller>(&library(), 0.015);
}

#[test]
fn debug_logging_categories_and_escaping() {
    abi::debug_logging::<Controller>(&library());
}

#[test]
fn fmu_state_get_set_serialize() {
    abi::fmu_state_round_trip::<Controller>(&library());
}

#[test]
fn corrupt_state_blobs_are_refused() {
    abi::corrupt_state_blobs::<Controller>(&library());
}

#[test]
fn plant_state_is_refused() {
    abi::foreign_state_rejected::<Controller, Plant>(&library(), &abi::cdylib_path("fmu_plant"));
}

#[test]
fn reset_reproduces_the_first_run() {
    abi::reset::<Controller>(&library());
}

#[test]
fn parallel_instances_match_sequential_runs() {
    abi::parallel_instances::<Controller>(&library(), 2);
}

#[test]
fn unsupported_functions_and_status_queries() {
    abi::unsupported_functions::<Controller>(&library());
}

/// The committed cross-check reference, recorded by FMPy from the Linux
/// binary, is reproduced bit for bit (the determinism guarantee; run on every
/// platform's binary by scripts/test-platforms.sh).
#[test]
fn reproduces_the_committed_cross_check_reference() {
    fmi2::cross_check::committed_reference_reproduced::<Controller>(&library());
}
