//! `fmi2DoStep` (and the setters and getters a master calls around it) does
//! not allocate, in every strategy: a counting global allocator proves it.
//! One test per binary, so no other test thread allocates meanwhile.

use fmi2::Status;
use fmi2_testkit::binary::value_reference;
use fmi2_testkit::counting_allocator::{assert_stepping_does_not_allocate, CountingAllocator};
use fmu_controller::Controller;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn do_step_does_not_allocate() {
    let vr = value_reference::<Controller>;
    let (heading, reference) = (vr("heading_measured"), vr("heading_reference"));
    let outputs = [vr("rudder_command"), vr("heading_error"), vr("cost_adrc")];
    let settings = [vr("strategy"), vr("sea_state")];
    assert_stepping_does_not_allocate::<Controller, _>(
        &[(1, 1), (2, 3), (3, 4), (0, 3), (0, -1)],
        |(strategy, sea_state)| format!("strategy {strategy}, sea state {sea_state}"),
        |c, (strategy, sea_state)| {
            assert_eq!(c.set_integer(&settings, &[strategy, sea_state]), Status::Ok);
            assert_eq!(c.set_real(&[reference], &[0.14]), Status::Ok);
        },
        |c, k| {
            let psi = 0.1 * libm::sin(k as f64 * 0.01);
            let mut values = [0.0; 3];
            assert_eq!(c.set_real(&[heading], &[psi]), Status::Ok);
            assert_eq!(c.do_step(k as f64 * 0.01, 0.01), Status::Ok);
            assert_eq!(c.get_real(&outputs, &mut values), Status::Ok);
        },
        5000,
    );
}
