//! The controller steering the plant, both through their C ABI: the
//! controller's day-long run and its valgrind driver.

use fmi2::types::status_kind;
use fmi2::{Model, Status};
use fmi2_testkit::binary::value_reference;
use fmi2_testkit::loader::{Library, Slave};
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::time::Instant;

/// What [`closed_loop`] measured.
pub(crate) struct ClosedLoop {
    pub(crate) final_time: [f64; 2],
    pub(crate) time_mismatches: u64,
    pub(crate) non_finite: u64,
    pub(crate) first_ns_per_step: f64,
    pub(crate) last_ns_per_step: f64,
    pub(crate) switches: i32,
}

/// `$s.$f(args)` through the C ABI of instance `$s`, asserting fmi2OK
/// (`$what` and the instance's log on failure).
macro_rules! call {
    ($s:ident . $f:ident ( $($arg:expr),* ), $what:literal) => {
        let code = ($s.api.$f)($s.component, $($arg),*);
        assert_eq!(code, 0, "{}: {:?}", $what, $s.take_log());
    };
}

/// The controller (fusion, the default) steering the plant (paper waves at
/// sea state 4) through a 90 deg heading change every 10 minutes, for
/// `steps` steps of 0.01 s with the master's time from integers. Checks the
/// FMU time of both after every step, every output after every step, and
/// times windows of `window` steps (the fastest window of the first and
/// last `span` steps).
pub(crate) fn closed_loop(
    controller: &std::path::Path,
    plant: &std::path::Path,
    steps: u64,
    window: u64,
    span: u64,
) -> ClosedLoop {
    let (clib, plib) = (
        Library::load(controller).unwrap(),
        Library::load(plant).unwrap(),
    );
    let guid = Controller::GUID.to_string();
    let c = Slave::instantiate(&clib, "controller", &guid, false).unwrap();
    let p = Slave::instantiate(&plib, "plant", Plant::GUID, false).unwrap();
    let cvr = value_reference::<Controller>;
    let pvr = value_reference::<Plant>;
    let (reference, heading, sea_state_c) = (
        cvr("heading_reference"),
        cvr("heading_measured"),
        cvr("sea_state"),
    );
    let (rudder, switch_count) = (cvr("rudder_command"), cvr("switch_count"));
    let c_outputs: Vec<u32> = Controller::VARIABLES
        .iter()
        .filter(|v| v.causality == fmi2::variables::Causality::Output)
        .filter(|v| v.var_type() == fmi2::variables::VarType::Real)
        .map(|v| v.value_reference)
        .collect();
    let (p_rudder, p_heading, p_sea_state) = (
        pvr("rudder_command"),
        pvr("heading_measured"),
        pvr("sea_state"),
    );
    assert_eq!(c.set_integer(&[sea_state_c], &[4]), Status::Ok);
    assert_eq!(p.set_integer(&[p_sea_state], &[4]), Status::Ok);
    assert_eq!(c.initialize(), Status::Ok, "{:?}", c.take_log());
    assert_eq!(p.initialize(), Status::Ok, "{:?}", p.take_log());
    let h = 0.01;
    let h_ns = 10_000_000u64;
    let mut outputs = vec![0.0; c_outputs.len()];
    let (mut mismatches, mut non_finite) = (0u64, 0u64);
    let (mut first, mut last) = (f64::INFINITY, f64::INFINITY);
    let mut final_time = [0.0; 2];
    let mut started = Instant::now();
    for n in 0..steps {
        let t = (n * h_ns) as f64 / 1e9;
        let expected = ((n + 1) * h_ns) as f64 / 1e9;
        // 0, 90, 180, 270 deg, a new heading every 10 minutes
        let target = ((n / 60_000) % 4) as f64 * std::f64::consts::FRAC_PI_2;
        let (mut psi, mut delta) = (0.0, 0.0);
        let (mut tc, mut tp) = (f64::NAN, f64::NAN);
        // SAFETY: live components, arrays of the stated lengths, writable values.
        unsafe {
            call!(p.get_real(&p_heading, 1, &mut psi), "plant fmi2GetReal");
            call!(c.set_real(&heading, 1, &psi), "controller fmi2SetReal");
            call!(c.set_real(&reference, 1, &target), "controller fmi2SetReal");
            call!(c.do_step(t, h, 1), "controller fmi2DoStep");
            let (n_out, out) = (c_outputs.len(), outputs.as_mut_ptr());
            call!(
                c.get_real(c_outputs.as_ptr(), n_out, out),
                "controller fmi2GetReal"
            );
            call!(c.get_real(&rudder, 1, &mut delta), "controller fmi2GetReal");
            call!(p.set_real(&p_rudder, 1, &delta), "plant fmi2SetReal");
            call!(p.do_step(t, h, 1), "plant fmi2DoStep");
            let kind = status_kind::LAST_SUCCESSFUL_TIME;
            call!(
                c.get_real_status(kind, &mut tc),
                "controller fmi2GetRealStatus"
            );
            call!(p.get_real_status(kind, &mut tp), "plant fmi2GetRealStatus");
        }
        mismatches += (tc.to_bits() != expected.to_bits()) as u64;
        mismatches += (tp.to_bits() != expected.to_bits()) as u64;
        non_finite += (outputs.iter().any(|x| !x.is_finite()) || !psi.is_finite()) as u64;
        final_time = [tc, tp];
        if (n + 1) % window == 0 {
            let ns = started.elapsed().as_nanos() as f64 / window as f64;
            if n < span {
                first = first.min(ns);
            }
            if n >= steps - span {
                last = last.min(ns);
            }
            started = Instant::now();
        }
    }
    let (status, switches) = c.get_integer(&[switch_count]);
    assert_eq!(status, Status::Ok);
    ClosedLoop {
        final_time,
        time_mismatches: mismatches,
        non_finite,
        first_ns_per_step: first,
        last_ns_per_step: last,
        switches: switches[0],
    }
}
