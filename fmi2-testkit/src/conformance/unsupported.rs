//! Unsupported functions and status queries.

use super::*;

/// The optional functions the XML declares absent return `fmi2Error` with a
/// log line and write nothing; `fmi2GetBooleanStatus(fmi2Terminated)` is
/// `fmi2OK` and false; `fmi2GetStatus(fmi2DoStepStatus)` and the other
/// unavailable status kinds are `fmi2Discard` with a log line;
/// `fmi2GetRealStatus(fmi2LastSuccessfulTime)` is the FMU time.
pub fn unsupported_functions<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "unsupported");
    let c = s.component;
    let api = &lib.api;
    let input = [iface.drive.value_reference];
    let output = [iface.output.value_reference];
    let order = [1 as c_int];
    let one = [1.0f64];
    let mut out = [-3.25f64];
    let mut string: *const c_char = null();
    // Raw pointers, so that the closures below only read their captures.
    let (out_p, string_p) = (out.as_mut_ptr(), &raw mut string);
    let (input, output, order) = (input.as_ptr(), output.as_ptr(), order.as_ptr());
    // SAFETY (these closures): one-element arrays, writable values.
    let set_input_derivatives = unsafe {
        || {
            st((api.set_real_input_derivatives)(
                c,
                input,
                1,
                order,
                one.as_ptr(),
            ))
        }
    };
    let unsupported: [Call; 3] = unsafe {
        [
            ("fmi2GetDirectionalDerivative", "", &|| {
                st((api.get_directional_derivative)(
                    c,
                    output,
                    1,
                    input,
                    1,
                    one.as_ptr(),
                    out_p,
                ))
            }),
            ("fmi2SetRealInputDerivatives", "", &set_input_derivatives),
            ("fmi2GetRealOutputDerivatives", "", &|| {
                st((api.get_real_output_derivatives)(
                    c, output, 1, order, out_p,
                ))
            }),
        ]
    };
    let kind = status_kind::DO_STEP_STATUS;
    let discarded: [Call; 5] = unsafe {
        [
            ("fmi2GetStatus", "(fmi2DoStepStatus)", &|| {
                st((api.get_status)(c, kind, &mut 0))
            }),
            ("fmi2GetBooleanStatus", "(fmi2DoStepStatus)", &|| {
                st((api.get_boolean_status)(c, kind, &mut 7))
            }),
            ("fmi2GetRealStatus", "(fmi2DoStepStatus)", &|| {
                let mut t = f64::NAN;
                st((api.get_real_status)(c, kind, &mut t))
            }),
            ("fmi2GetIntegerStatus", "(fmi2DoStepStatus)", &|| {
                st((api.get_integer_status)(c, kind, &mut 0))
            }),
            ("fmi2GetStringStatus", "(fmi2PendingStatus)", &|| {
                let kind = status_kind::PENDING_STATUS;
                st((api.get_string_status)(c, kind, string_p))
            }),
        ]
    };
    expect(
        &s,
        "fmi2SetRealInputDerivatives before initialization",
        Status::Error,
        "fmi2SetRealInputDerivatives",
        &["not supported"],
        set_input_derivatives,
    );
    initialize(&s);
    ok(&s, "fmi2DoStep", || s.do_step(0.0, nominal_step::<M>()));
    expect_each(&s, Status::Error, &["not supported"], "", &unsupported);
    assert_eq!(out[0], -3.25, "an unsupported function wrote its output");

    let mut flag: c_int = 7;
    ok(&s, "fmi2GetBooleanStatus(fmi2Terminated)", || {
        // SAFETY: live component, writable value.
        st(unsafe { (api.get_boolean_status)(c, status_kind::TERMINATED, &mut flag) })
    });
    assert_eq!(flag, 0, "fmi2Terminated must be false");
    expect_each(&s, Status::Discard, &[], "", &discarded);
    assert!(string.is_null(), "fmi2GetStringStatus wrote its output");
    assert_eq!(
        fmu_time(&s),
        nominal_step::<M>(),
        "fmi2LastSuccessfulTime after one step"
    );
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(nominal_step::<M>(), nominal_step::<M>())
    });
}
