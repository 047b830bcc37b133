//! NULL instances and NULL arrays.

use super::*;

/// Every status-returning function with a NULL instance returns `fmi3Error`
/// without crashing, and fmi3FreeInstance(NULL) is a no-op; NULL value
/// reference or value arrays with `n > 0` are refused with a line from the
/// function that says NULL, and nothing is written; empty calls with NULL
/// arrays are `fmi3OK`, and so is fmi3FreeFMUState(NULL) (nothing to free,
/// as in FMI 2.0); NULL FMU-state, size and buffer pointers are refused; fmi3SetDebugLogging with a NULL category array and n > 0 is
/// refused.
pub fn null_pointers3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Iface3::<M>::new();
    let api = &lib.api;
    let n: Inst = null_mut();
    let mut f = [0.5f64; 4];
    let mut b = [false; 6];
    let mut i = [0i32; 2];
    let mut l = [0i64; 2];
    let mut z = 0usize;
    let mut state: super::super::loader::State3 = null_mut();
    let bytes = [0u8; 16];
    let vr = [0u32];
    let (fp, bp, ip, lp, zp, sp, v) = (
        f.as_mut_ptr(),
        b.as_mut_ptr(),
        i.as_mut_ptr(),
        l.as_mut_ptr(),
        &raw mut z,
        &raw mut state,
        vr.as_ptr(),
    );
    // SAFETY (every call): a NULL instance, which the FMU must check first;
    // other pointers are valid.
    let calls: Vec<(&str, i32)> = unsafe {
        vec![
            (
                "fmi3SetDebugLogging",
                (api.set_debug_logging)(n, true, 0, null()),
            ),
            (
                "fmi3EnterInitializationMode",
                (api.enter_initialization_mode)(n, false, 0.0, 0.0, false, 0.0),
            ),
            (
                "fmi3ExitInitializationMode",
                (api.exit_initialization_mode)(n),
            ),
            ("fmi3EnterEventMode", (api.enter_event_mode)(n)),
            ("fmi3Terminate", (api.terminate)(n)),
            ("fmi3Reset", (api.reset)(n)),
            ("fmi3GetFloat64", (api.get_float64)(n, v, 1, fp, 1)),
            ("fmi3SetFloat64", (api.set_float64)(n, v, 1, fp, 1)),
            ("fmi3GetInt32", (api.get_int32)(n, v, 1, ip, 1)),
            ("fmi3SetInt32", (api.set_int32)(n, v, 1, ip, 1)),
            ("fmi3GetInt64", (api.get_int64)(n, v, 1, lp, 1)),
            ("fmi3SetInt64", (api.set_int64)(n, v, 1, lp, 1)),
            ("fmi3GetBoolean", (api.get_boolean)(n, v, 1, bp, 1)),
            ("fmi3SetBoolean", (api.set_boolean)(n, v, 1, bp, 1)),
            (
                "fmi3GetFloat32",
                (api.get_float32)(n, null(), 0, null_mut(), 0),
            ),
            ("fmi3SetUInt64", (api.set_uint64)(n, null(), 0, null(), 0)),
            (
                "fmi3GetString",
                (api.get_string)(n, null(), 0, null_mut(), 0),
            ),
            ("fmi3GetFMUState", (api.get_fmu_state)(n, sp)),
            ("fmi3SetFMUState", (api.set_fmu_state)(n, state)),
            ("fmi3FreeFMUState", (api.free_fmu_state)(n, sp)),
            (
                "fmi3SerializedFMUStateSize",
                (api.serialized_fmu_state_size)(n, state, zp),
            ),
            (
                "fmi3SerializeFMUState",
                (api.serialize_fmu_state)(n, state, bytes.as_ptr() as *mut u8, 0),
            ),
            (
                "fmi3DeserializeFMUState",
                (api.deserialize_fmu_state)(n, bytes.as_ptr(), 16, sp),
            ),
            (
                "fmi3DoStep",
                (api.do_step)(n, 0.0, 0.01, true, bp, bp.add(1), bp.add(2), fp),
            ),
            ("fmi3EnterStepMode", (api.enter_step_mode)(n)),
            (
                "fmi3EnterConfigurationMode",
                (api.enter_configuration_mode)(n),
            ),
            (
                "fmi3UpdateDiscreteStates",
                (api.update_discrete_states)(n, bp, bp.add(1), bp.add(2), bp.add(3), bp.add(4), fp),
            ),
            (
                "fmi3GetNumberOfContinuousStates",
                (api.get_number_of_continuous_states)(n, zp),
            ),
            ("fmi3SetTime", (api.set_time)(n, 0.0)),
            (
                "fmi3ActivateModelPartition",
                (api.activate_model_partition)(n, 0, 0.0),
            ),
        ]
    };
    for (function, code) in calls {
        assert_eq!(st(code), Status::Error, "{function} with a NULL instance");
    }
    // SAFETY: a NULL instance is a no-op.
    unsafe { (api.free_instance)(null_mut()) };
    assert!(
        f == [0.5; 4] && i == [0; 2] && l == [0; 2] && state.is_null(),
        "a call with a NULL instance wrote"
    );

    let s = instance::<M>(&lib, "null");
    let (api, c) = raw(&s);
    let vf = [iface.base.output.value_reference];
    let ve = [iface.enumeration.value_reference];
    let vi = [iface
        .int32
        .map_or(iface.base.unknown_vr, |v| v.value_reference)];
    let vb = [iface
        .boolean
        .map_or(iface.base.unknown_vr, |v| v.value_reference)];
    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            ok(&s, "initialize", || s.initialize());
        }
        let mut f = [-7.5f64];
        let mut l = [-7i64];
        let (fp, lp) = (f.as_mut_ptr(), l.as_mut_ptr());
        let (vfp, vep, vip, vbp) = (vf.as_ptr(), ve.as_ptr(), vi.as_ptr(), vb.as_ptr());
        let mut int = [0i32];
        let mut boo = [false];
        let (ip, bp) = (int.as_mut_ptr(), boo.as_mut_ptr());
        // SAFETY (these closures): NULL or one-element arrays; the FMU must
        // check NULL before touching anything.
        let rows: Vec<Case> = unsafe {
            vec![
                (
                    "fmi3GetFloat64",
                    "vr = NULL",
                    Box::new(|| st((api.get_float64)(c, null(), 1, fp, 1))),
                ),
                (
                    "fmi3GetFloat64",
                    "values = NULL",
                    Box::new(|| st((api.get_float64)(c, vfp, 1, null_mut(), 1))),
                ),
                (
                    "fmi3SetFloat64",
                    "vr = NULL",
                    Box::new(|| st((api.set_float64)(c, null(), 1, fp, 1))),
                ),
                (
                    "fmi3SetFloat64",
                    "values = NULL",
                    Box::new(|| st((api.set_float64)(c, vfp, 1, null(), 1))),
                ),
                (
                    "fmi3GetInt64",
                    "vr = NULL",
                    Box::new(|| st((api.get_int64)(c, null(), 1, lp, 1))),
                ),
                (
                    "fmi3GetInt64",
                    "values = NULL",
                    Box::new(|| st((api.get_int64)(c, vep, 1, null_mut(), 1))),
                ),
                (
                    "fmi3SetInt64",
                    "values = NULL",
                    Box::new(|| st((api.set_int64)(c, vep, 1, null(), 1))),
                ),
                (
                    "fmi3GetInt32",
                    "values = NULL",
                    Box::new(|| st((api.get_int32)(c, vip, 1, null_mut(), 1))),
                ),
                (
                    "fmi3SetInt32",
                    "vr = NULL",
                    Box::new(|| st((api.set_int32)(c, null(), 1, ip, 1))),
                ),
                (
                    "fmi3GetBoolean",
                    "values = NULL",
                    Box::new(|| st((api.get_boolean)(c, vbp, 1, null_mut(), 1))),
                ),
                (
                    "fmi3SetBoolean",
                    "vr = NULL",
                    Box::new(|| st((api.set_boolean)(c, null(), 1, bp, 1))),
                ),
                (
                    "fmi3GetFMUState",
                    "state = NULL",
                    Box::new(|| st((api.get_fmu_state)(c, null_mut()))),
                ),
                (
                    "fmi3DeserializeFMUState",
                    "bytes = NULL",
                    Box::new(|| {
                        let mut t: super::super::loader::State3 = null_mut();
                        st((api.deserialize_fmu_state)(c, null(), 16, &mut t))
                    }),
                ),
                (
                    "fmi3SetDebugLogging",
                    "categories = NULL",
                    Box::new(|| st((api.set_debug_logging)(c, true, 1, null()))),
                ),
            ]
        };
        for (function, case, call) in &rows {
            expect(
                &s,
                &format!("{function} with {case} {phase}"),
                Status::Error,
                function,
                &["NULL"],
                call,
            );
        }
        assert!(f == [-7.5] && l == [-7], "{phase}: a refused getter wrote");
        let empty: Vec<Named> = unsafe {
            vec![
                (
                    "fmi3GetFloat64",
                    Box::new(|| st((api.get_float64)(c, null(), 0, null_mut(), 0))),
                ),
                (
                    "fmi3SetFloat64",
                    Box::new(|| st((api.set_float64)(c, null(), 0, null(), 0))),
                ),
                (
                    "fmi3GetInt64",
                    Box::new(|| st((api.get_int64)(c, null(), 0, null_mut(), 0))),
                ),
                (
                    "fmi3SetBoolean",
                    Box::new(|| st((api.set_boolean)(c, null(), 0, null(), 0))),
                ),
                // As fmi2FreeFMUstate: nothing to free.
                (
                    "fmi3FreeFMUState",
                    Box::new(|| st((api.free_fmu_state)(c, null_mut()))),
                ),
            ]
        };
        for (function, call) in &empty {
            ok(
                &s,
                &format!("{function} with no references and NULL arrays {phase}"),
                call,
            );
        }
    }
    // FMU-state size and buffer pointers.
    let (status, h) = s.get_state();
    assert_eq!(status, Status::Ok, "{}", show(&s.take_log()));
    // SAFETY: live instance; NULL where the FMU must refuse.
    let size_null = || st(unsafe { (api.serialized_fmu_state_size)(c, h.0, null_mut()) });
    expect(
        &s,
        "fmi3SerializedFMUStateSize with size = NULL",
        Status::Error,
        "fmi3SerializedFMUStateSize",
        &["NULL"],
        size_null,
    );
    // SAFETY: as above.
    let buffer_null = || st(unsafe { (api.serialize_fmu_state)(c, h.0, null_mut(), 64) });
    expect(
        &s,
        "fmi3SerializeFMUState with buffer = NULL",
        Status::Error,
        "fmi3SerializeFMUState",
        &["NULL"],
        buffer_null,
    );
    ok(&s, "fmi3FreeFMUState", || s.free_state(h));
}
