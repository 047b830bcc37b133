//! The functions of capabilities these FMUs do not have.

use super::*;

/// Each function of a capability the description declares absent (event
/// mode, configuration mode, clocks, derivatives, dependencies, model
/// partitions, Model Exchange) returns `fmi3Error` in Step Mode with a line
/// from that function, writes nothing, and the instance steps on as before.
pub fn unsupported_functions3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let s = initialized::<M>(&lib, "unsupported");
    let (api, c) = raw(&s);
    let vr = [iface.output.value_reference];
    let known = [iface.drive.value_reference];
    let (v, k) = (vr.as_ptr(), known.as_ptr());
    let order = [1i32];
    let seed = [1.0f64];
    let mut out = [-3.25f64; 4];
    let mut n = 77usize;
    let mut flags = [true; 6];
    let mut u = [7u64; 2];
    let mut q = [9i32; 1];
    let (o, np, fl, up, qp) = (
        out.as_mut_ptr(),
        &raw mut n,
        flags.as_mut_ptr(),
        u.as_mut_ptr(),
        q.as_mut_ptr(),
    );
    let (op, sp) = (order.as_ptr(), seed.as_ptr());
    // SAFETY (these closures): arrays of at least the counts passed.
    let calls: Vec<Named> = unsafe {
        vec![
            (
                "fmi3EnterEventMode",
                Box::new(|| st((api.enter_event_mode)(c))),
            ),
            (
                "fmi3EnterStepMode",
                Box::new(|| st((api.enter_step_mode)(c))),
            ),
            (
                "fmi3EnterConfigurationMode",
                Box::new(|| st((api.enter_configuration_mode)(c))),
            ),
            (
                "fmi3ExitConfigurationMode",
                Box::new(|| st((api.exit_configuration_mode)(c))),
            ),
            (
                "fmi3EvaluateDiscreteStates",
                Box::new(|| st((api.evaluate_discrete_states)(c))),
            ),
            (
                "fmi3UpdateDiscreteStates",
                Box::new(|| {
                    st((api.update_discrete_states)(
                        c,
                        fl,
                        fl.add(1),
                        fl.add(2),
                        fl.add(3),
                        fl.add(4),
                        o,
                    ))
                }),
            ),
            (
                "fmi3GetClock",
                Box::new(|| st((api.get_clock)(c, v, 1, fl))),
            ),
            (
                "fmi3SetClock",
                Box::new(|| st((api.set_clock)(c, v, 1, fl))),
            ),
            (
                "fmi3GetIntervalDecimal",
                Box::new(|| st((api.get_interval_decimal)(c, v, 1, o, qp))),
            ),
            (
                "fmi3GetIntervalFraction",
                Box::new(|| st((api.get_interval_fraction)(c, v, 1, up, up.add(1), qp))),
            ),
            (
                "fmi3GetShiftDecimal",
                Box::new(|| st((api.get_shift_decimal)(c, v, 1, o))),
            ),
            (
                "fmi3GetShiftFraction",
                Box::new(|| st((api.get_shift_fraction)(c, v, 1, up, up.add(1)))),
            ),
            (
                "fmi3SetIntervalDecimal",
                Box::new(|| st((api.set_interval_decimal)(c, v, 1, sp))),
            ),
            (
                "fmi3SetIntervalFraction",
                Box::new(|| st((api.set_interval_fraction)(c, v, 1, up, up.add(1)))),
            ),
            (
                "fmi3SetShiftDecimal",
                Box::new(|| st((api.set_shift_decimal)(c, v, 1, sp))),
            ),
            (
                "fmi3SetShiftFraction",
                Box::new(|| st((api.set_shift_fraction)(c, v, 1, up, up.add(1)))),
            ),
            (
                "fmi3GetOutputDerivatives",
                Box::new(|| st((api.get_output_derivatives)(c, v, 1, op, o, 1))),
            ),
            (
                "fmi3GetDirectionalDerivative",
                Box::new(|| st((api.get_directional_derivative)(c, v, 1, k, 1, sp, 1, o, 1))),
            ),
            (
                "fmi3GetAdjointDerivative",
                Box::new(|| st((api.get_adjoint_derivative)(c, v, 1, k, 1, sp, 1, o, 1))),
            ),
            (
                "fmi3GetNumberOfVariableDependencies",
                Box::new(|| st((api.get_number_of_variable_dependencies)(c, vr[0], np))),
            ),
            (
                "fmi3GetVariableDependencies",
                Box::new(|| {
                    let mut e = [5usize; 2];
                    let mut i = [5u32; 1];
                    let mut d = [5i32; 1];
                    st((api.get_variable_dependencies)(
                        c,
                        vr[0],
                        e.as_mut_ptr(),
                        i.as_mut_ptr(),
                        e.as_mut_ptr().add(1),
                        d.as_mut_ptr(),
                        1,
                    ))
                }),
            ),
            (
                "fmi3ActivateModelPartition",
                Box::new(|| st((api.activate_model_partition)(c, vr[0], 0.0))),
            ),
            (
                "fmi3EnterContinuousTimeMode",
                Box::new(|| st((api.enter_continuous_time_mode)(c))),
            ),
            (
                "fmi3CompletedIntegratorStep",
                Box::new(|| st((api.completed_integrator_step)(c, true, fl, fl.add(1)))),
            ),
            ("fmi3SetTime", Box::new(|| st((api.set_time)(c, 1.0)))),
            (
                "fmi3SetContinuousStates",
                Box::new(|| st((api.set_continuous_states)(c, sp, 1))),
            ),
            (
                "fmi3GetContinuousStateDerivatives",
                Box::new(|| st((api.get_continuous_state_derivatives)(c, o, 1))),
            ),
            (
                "fmi3GetEventIndicators",
                Box::new(|| st((api.get_event_indicators)(c, o, 1))),
            ),
            (
                "fmi3GetContinuousStates",
                Box::new(|| st((api.get_continuous_states)(c, o, 1))),
            ),
            (
                "fmi3GetNominalsOfContinuousStates",
                Box::new(|| st((api.get_nominals_of_continuous_states)(c, o, 1))),
            ),
            (
                "fmi3GetNumberOfEventIndicators",
                Box::new(|| st((api.get_number_of_event_indicators)(c, np))),
            ),
            (
                "fmi3GetNumberOfContinuousStates",
                Box::new(|| st((api.get_number_of_continuous_states)(c, np))),
            ),
        ]
    };
    let reference = reference_run(&lib, &iface, 20, h);
    let mut rows = run(&s, &iface, 0, 0, 10, h);
    for (function, call) in &calls {
        expect(
            &s,
            &format!("{function} in Step Mode"),
            Status::Error,
            function,
            &[],
            call,
        );
    }
    assert!(
        out.iter().all(|x| *x == -3.25),
        "an unsupported function wrote a Float64 output: {out:?}"
    );
    assert!(
        n == 77 && flags.iter().all(|f| *f) && u == [7, 7] && q == [9],
        "an unsupported function wrote an output"
    );
    rows.extend(run(&s, &iface, 0, 10, 10, h));
    assert_same(
        &iface,
        "a run with the unsupported calls vs a clean run",
        &reference,
        &rows,
    );
    drop(calls);
}
