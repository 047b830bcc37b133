//! ABI tests of the built `AuvHeadingPlant` binary: every check loads the
//! cdylib that `cargo test` built (`target/<profile>/deps/libfmu_plant.so`)
//! and drives it only through its FMI 2.0 C symbols. The checks themselves
//! live in `fmi2::conformance`, shared with the controller FMU.

use fmi2::conformance as abi;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::path::PathBuf;

fn library() -> PathBuf {
    abi::cdylib_path("fmu_plant")
}

#[test]
fn exports_exactly_the_fmi2_functions() {
    abi::exported_symbols::<Plant>(&library());
}

#[test]
fn instantiate_checks_its_arguments() {
    abi::instantiate_arguments::<Plant>(&library());
}

#[test]
fn illegal_call_sequences_are_refused_and_harmless() {
    abi::illegal_call_sequences::<Plant>(&library());
}

#[test]
fn null_pointers_are_refused() {
    abi::null_pointers::<Plant>(&library());
}

#[test]
fn unknown_value_references_are_refused() {
    abi::unknown_value_references::<Plant>(&library());
}

#[test]
fn inputs_are_validated() {
    abi::input_validation::<Plant>(&library());
}

#[test]
fn do_step_checks_its_arguments() {
    abi::do_step_arguments::<Plant>(&library());
}

#[test]
fn variable_communication_step_sizes() {
    // Any step size: RK4 sub-steps of at most max_internal_step, so the
    // mixed run stays within integration error of a uniform 5 ms run (about
    // 4e-7 rad after 11 s, from the servo's rate-limit kink). heading_measured
    // is left out: its noise is drawn once per communication step.
    abi::variable_step_sizes::<Plant>(
        &library(),
        &[0.01, 0.02, 0.005, 0.015, 0.005],
        200,
        abi::CompareToUniform {
            outputs: &["heading", "yaw_rate", "sway_velocity", "rudder_angle"],
            tolerance: 1e-5,
        },
    );
}

#[test]
fn debug_logging_categories_and_escaping() {
    abi::debug_logging::<Plant>(&library());
}

#[test]
fn fmu_state_get_set_serialize() {
    abi::fmu_state_round_trip::<Plant>(&library());
}

#[test]
fn corrupt_state_blobs_are_refused() {
    abi::corrupt_state_blobs::<Plant>(&library());
}

#[test]
fn controller_state_is_refused() {
    abi::foreign_state_rejected::<Plant, Controller>(
        &library(),
        &abi::cdylib_path("fmu_controller"),
    );
}

#[test]
fn reset_reproduces_the_first_run() {
    abi::reset::<Plant>(&library());
}

#[test]
fn reset_recovers_from_the_error_state() {
    // Positive yaw damping N_r makes the hull violently unstable: the state
    // overflows to infinity within a step and the step fails.
    let n_r = abi::value_reference::<Plant>("N_r");
    abi::reset_from_error_state::<Plant>(&library(), |s| {
        assert_eq!(s.set_real(&[n_r], &[1e300]), fmi2::Status::Ok);
    });
}

#[test]
fn parallel_instances_match_sequential_runs() {
    abi::parallel_instances::<Plant>(&library(), 2);
}

#[test]
fn unsupported_functions_and_status_queries() {
    abi::unsupported_functions::<Plant>(&library());
}

/// The committed cross-check reference, recorded by FMPy from the Linux
/// binary, is reproduced bit for bit (the determinism guarantee; run on every
/// platform's binary by scripts/test-platforms.sh).
#[test]
fn reproduces_the_committed_cross_check_reference() {
    fmi2::cross_check::committed_reference_reproduced::<Plant>(&library());
}
