//! `fmi2DoStep` (and the setters and getters a master calls around it) does
//! not allocate, in every wave and hull mode: a counting global allocator
//! proves it. One test per binary, so no other test thread allocates meanwhile.

use fmi2::Status;
use fmi2_testkit::binary::value_reference;
use fmi2_testkit::counting_allocator::{assert_stepping_does_not_allocate, CountingAllocator};
use fmu_plant::Plant;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn do_step_does_not_allocate() {
    let vr = value_reference::<Plant>;
    let rudder = vr("rudder_command");
    let outputs = [vr("heading"), vr("heading_measured"), vr("wave_yaw_moment")];
    let settings = [vr("wave_model"), vr("hull_model"), vr("sea_state")];
    assert_stepping_does_not_allocate::<Plant, _>(
        &[(0, 0), (1, 0), (2, 0), (1, 1), (2, 1)],
        |(wave_model, hull_model)| format!("wave model {wave_model}, hull model {hull_model}"),
        |p, (wave_model, hull_model)| {
            assert_eq!(
                p.set_integer(&settings, &[wave_model, hull_model, 4]),
                Status::Ok
            );
        },
        |p, k| {
            let command = 0.2 * libm::sin(k as f64 * 0.003);
            let mut values = [0.0; 3];
            assert_eq!(p.set_real(&[rudder], &[command]), Status::Ok);
            assert_eq!(p.do_step(k as f64 * 0.01, 0.01), Status::Ok);
            assert_eq!(p.get_real(&outputs, &mut values), Status::Ok);
        },
        5000,
    );
}
