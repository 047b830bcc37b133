//! NULL pointers are refused by every function that takes one.

use super::*;

/// NULL arrays with `nvr > 0` give `fmi2Error` and a log line for every
/// getter and setter (nothing is written); `nvr = 0` with NULL arrays is
/// `fmi2OK`; every function with a NULL component returns `fmi2Error` (or is
/// a no-op) without crashing; NULL FMU-state, size and value pointers are
/// refused; `fmi2FreeFMUstate(NULL)` is `fmi2OK`.
pub fn null_pointers<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "null");
    let c = s.component;
    let api = &lib.api;
    let vr_real = [iface.output.value_reference];
    let vr_int = [iface.integer_input.map_or(0, |v| v.value_reference)];
    const NULL_ARRAY: &str = "NULL";

    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            initialize(&s);
        }
        let mut real = [-7.5f64];
        let mut int = [-7i32];
        // Raw pointers, so that the closures below only read their captures.
        let (real_out, int_out) = (real.as_mut_ptr(), int.as_mut_ptr());
        let (vr_r, vr_i) = (vr_real.as_ptr(), vr_int.as_ptr());
        // SAFETY (all calls below): NULL or one-element arrays; the FMU must
        // check NULL before touching anything.
        unsafe {
            expect_each(
                &s,
                Status::Error,
                &[NULL_ARRAY],
                phase,
                &[
                    ("fmi2GetReal", "with vr = NULL", &|| {
                        st((api.get_real)(c, null(), 1, real_out))
                    }),
                    ("fmi2GetReal", "with value = NULL", &|| {
                        st((api.get_real)(c, vr_r, 1, null_mut()))
                    }),
                    ("fmi2SetReal", "with vr = NULL", &|| {
                        st((api.set_real)(c, null(), 1, real_out))
                    }),
                    ("fmi2SetReal", "with value = NULL", &|| {
                        st((api.set_real)(c, vr_r, 1, null()))
                    }),
                    ("fmi2GetInteger", "with vr = NULL", &|| {
                        st((api.get_integer)(c, null(), 1, int_out))
                    }),
                    ("fmi2GetInteger", "with value = NULL", &|| {
                        st((api.get_integer)(c, vr_i, 1, null_mut()))
                    }),
                    ("fmi2SetInteger", "with vr = NULL", &|| {
                        st((api.set_integer)(c, null(), 1, int_out))
                    }),
                    ("fmi2SetInteger", "with value = NULL", &|| {
                        st((api.set_integer)(c, vr_i, 1, null()))
                    }),
                    ("fmi2GetBoolean", "with vr = NULL", &|| {
                        st((api.get_boolean)(c, null(), 1, int_out))
                    }),
                    ("fmi2GetBoolean", "with value = NULL", &|| {
                        st((api.get_boolean)(c, vr_i, 1, null_mut()))
                    }),
                    ("fmi2SetBoolean", "with vr = NULL", &|| {
                        st((api.set_boolean)(c, null(), 1, int_out))
                    }),
                    ("fmi2SetBoolean", "with value = NULL", &|| {
                        st((api.set_boolean)(c, vr_i, 1, null()))
                    }),
                    ("fmi2GetString", "with value = NULL", &|| {
                        st((api.get_string)(c, vr_i, 1, null_mut()))
                    }),
                    ("fmi2SetString", "with value = NULL", &|| {
                        st((api.set_string)(c, vr_i, 1, null()))
                    }),
                ],
            );
            assert_eq!(real[0], -7.5, "a refused fmi2GetReal wrote its output");
            assert_eq!(
                int[0], -7,
                "a refused fmi2GetInteger/Boolean wrote its output"
            );

            // A misaligned array is refused like a NULL one.
            let mut bytes = [0u8; 16];
            let misaligned = bytes.as_mut_ptr().add(1) as *mut f64;
            expect(
                &s,
                &format!("fmi2GetReal with a misaligned value array {phase}"),
                Status::Error,
                "fmi2GetReal",
                &[],
                || st((api.get_real)(c, vr_r, 1, misaligned)),
            );

            let empty = "with nvr = 0 and NULL arrays";
            expect_each(
                &s,
                Status::Ok,
                &[],
                phase,
                &[
                    ("fmi2GetReal", empty, &|| {
                        st((api.get_real)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetReal", empty, &|| {
                        st((api.set_real)(c, null(), 0, null()))
                    }),
                    ("fmi2GetInteger", empty, &|| {
                        st((api.get_integer)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetInteger", empty, &|| {
                        st((api.set_integer)(c, null(), 0, null()))
                    }),
                    ("fmi2GetBoolean", empty, &|| {
                        st((api.get_boolean)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetBoolean", empty, &|| {
                        st((api.set_boolean)(c, null(), 0, null()))
                    }),
                    ("fmi2GetString", empty, &|| {
                        st((api.get_string)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetString", empty, &|| {
                        st((api.set_string)(c, null(), 0, null()))
                    }),
                ],
            );

            expect(
                &s,
                &format!("fmi2GetFMUstate with FMUstate = NULL {phase}"),
                Status::Error,
                "fmi2GetFMUstate",
                &[NULL_ARRAY],
                || st((api.get_fmu_state)(c, null_mut())),
            );
            expect_each(
                &s,
                Status::Ok,
                &[],
                phase,
                &[
                    ("fmi2FreeFMUstate", "with FMUstate = NULL", &|| {
                        st((api.free_fmu_state)(c, null_mut()))
                    }),
                    ("fmi2FreeFMUstate", "with *FMUstate = NULL", &|| {
                        let mut none: FmuState = null_mut();
                        st((api.free_fmu_state)(c, &mut none))
                    }),
                ],
            );
            let state = take_state(&s);
            let blob = serialize(&s, state);
            expect_each(
                &s,
                Status::Error,
                &[NULL_ARRAY],
                phase,
                &[
                    ("fmi2SerializedFMUstateSize", "with size = NULL", &|| {
                        st((api.serialized_fmu_state_size)(c, state.0, null_mut()))
                    }),
                    (
                        "fmi2SerializeFMUstate",
                        "with serializedState = NULL",
                        &|| st((api.serialize_fmu_state)(c, state.0, null_mut(), 100)),
                    ),
                    (
                        "fmi2DeSerializeFMUstate",
                        "with serializedState = NULL",
                        &|| {
                            let mut out: FmuState = null_mut();
                            st((api.deserialize_fmu_state)(c, null(), 100, &mut out))
                        },
                    ),
                    ("fmi2DeSerializeFMUstate", "with FMUstate = NULL", &|| {
                        let bytes = blob.as_ptr() as *const c_char;
                        st((api.deserialize_fmu_state)(
                            c,
                            bytes,
                            blob.len(),
                            null_mut(),
                        ))
                    }),
                ],
            );
            ok(&s, "fmi2FreeFMUstate", || s.free_state(state));
        }
    }
    // SAFETY: live component; NULL value pointers must be refused.
    unsafe {
        expect_each(
            &s,
            Status::Error,
            &[NULL_ARRAY],
            "",
            &[
                ("fmi2GetRealStatus", "with value = NULL", &|| {
                    let kind = status_kind::LAST_SUCCESSFUL_TIME;
                    st((api.get_real_status)(c, kind, null_mut()))
                }),
                ("fmi2GetBooleanStatus", "with value = NULL", &|| {
                    let kind = status_kind::TERMINATED;
                    st((api.get_boolean_status)(c, kind, null_mut()))
                }),
            ],
        );
        expect(
            &s,
            "fmi2SetDebugLogging with categories = NULL, n = 1",
            Status::Error,
            "fmi2SetDebugLogging",
            &[],
            || st((api.set_debug_logging)(c, 1, 1, null())),
        );
    }

    // A NULL component: refused, never dereferenced.
    let z: Component = null_mut();
    let mut real = [0.0f64];
    let mut int = [0i32];
    let mut state: FmuState = null_mut();
    let mut size = 0usize;
    let mut string: *const c_char = null();
    let vr = vr_real.as_ptr();
    // SAFETY: the FMU must check the component before anything else.
    let results = unsafe {
        [
            (
                "fmi2SetDebugLogging",
                (api.set_debug_logging)(z, 1, 0, null()),
            ),
            (
                "fmi2SetupExperiment",
                (api.setup_experiment)(z, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                (api.enter_initialization_mode)(z),
            ),
            (
                "fmi2ExitInitializationMode",
                (api.exit_initialization_mode)(z),
            ),
            ("fmi2Terminate", (api.terminate)(z)),
            ("fmi2Reset", (api.reset)(z)),
            ("fmi2GetReal", (api.get_real)(z, vr, 1, real.as_mut_ptr())),
            (
                "fmi2GetInteger",
                (api.get_integer)(z, vr, 1, int.as_mut_ptr()),
            ),
            (
                "fmi2GetBoolean",
                (api.get_boolean)(z, vr, 1, int.as_mut_ptr()),
            ),
            ("fmi2GetString", (api.get_string)(z, vr, 1, &mut string)),
            ("fmi2SetReal", (api.set_real)(z, vr, 1, real.as_ptr())),
            ("fmi2SetInteger", (api.set_integer)(z, vr, 1, int.as_ptr())),
            ("fmi2SetBoolean", (api.set_boolean)(z, vr, 1, int.as_ptr())),
            ("fmi2SetString", (api.set_string)(z, vr, 1, &string)),
            ("fmi2GetFMUstate", (api.get_fmu_state)(z, &mut state)),
            ("fmi2SetFMUstate", (api.set_fmu_state)(z, state)),
            ("fmi2FreeFMUstate", (api.free_fmu_state)(z, &mut state)),
            (
                "fmi2SerializedFMUstateSize",
                (api.serialized_fmu_state_size)(z, state, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                (api.serialize_fmu_state)(z, state, [0 as c_char; 8].as_mut_ptr(), 8),
            ),
            (
                "fmi2DeSerializeFMUstate",
                (api.deserialize_fmu_state)(z, [0 as c_char; 8].as_ptr(), 8, &mut state),
            ),
            (
                "fmi2GetDirectionalDerivative",
                (api.get_directional_derivative)(z, vr, 1, vr, 1, real.as_ptr(), real.as_mut_ptr()),
            ),
            (
                "fmi2SetRealInputDerivatives",
                (api.set_real_input_derivatives)(z, vr, 1, int.as_ptr(), real.as_ptr()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                (api.get_real_output_derivatives)(z, vr, 1, int.as_ptr(), real.as_mut_ptr()),
            ),
            ("fmi2DoStep", (api.do_step)(z, 0.0, 0.01, 1)),
            ("fmi2CancelStep", (api.cancel_step)(z)),
            ("fmi2GetStatus", (api.get_status)(z, 0, int.as_mut_ptr())),
            (
                "fmi2GetRealStatus",
                (api.get_real_status)(z, 2, real.as_mut_ptr()),
            ),
            (
                "fmi2GetIntegerStatus",
                (api.get_integer_status)(z, 0, int.as_mut_ptr()),
            ),
            (
                "fmi2GetBooleanStatus",
                (api.get_boolean_status)(z, 3, int.as_mut_ptr()),
            ),
            (
                "fmi2GetStringStatus",
                (api.get_string_status)(z, 0, &mut string),
            ),
        ]
    };
    for (f, code) in results {
        assert_eq!(st(code), Status::Error, "{f} with component = NULL");
    }
    assert!(
        state.is_null() && size == 0 && string.is_null(),
        "a NULL-component call wrote an output"
    );
    // SAFETY: NULL must be ignored.
    unsafe { (api.free_instance)(null_mut()) };
    // The real instance was never disturbed.
    ok(&s, "fmi2DoStep after the NULL calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}
