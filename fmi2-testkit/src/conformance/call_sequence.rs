//! Calls not allowed in the current state are refused and change nothing.

use super::*;

/// Calls outside their states return `fmi2Error` and log
/// "fmiX: illegal call sequence (state S)": fmi2DoStep before initialization,
/// fmi2ExitInitializationMode without Enter, fmi2SetupExperiment and
/// fmi2EnterInitializationMode after it, fmi2CancelStep always, and stepping,
/// setting and terminating after fmi2Terminate. A rejected call changes
/// nothing: the run continues bit-identically to one that never saw it.
pub fn illegal_call_sequences<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    const ILLEGAL: &str = "illegal call sequence";
    let n = 200;
    let reference = reference_run(&lib, &iface, n, h);

    let s = instance::<M>(&lib, "illegal");
    let state = |name: &'static str| format!("(state {name})");
    let instantiated = state("Instantiated");
    let before = "before initialization";
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL, &instantiated],
        before,
        &[
            ("fmi2DoStep", "", &|| s.do_step(0.0, h)),
            ("fmi2ExitInitializationMode", "without Enter", &|| {
                exit_init(&s)
            }),
        ],
    );
    let real_status = || {
        let mut t = 0.0;
        // SAFETY: live component, writable value.
        st(unsafe {
            (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut t)
        })
    };
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        before,
        &[
            ("fmi2CancelStep", "", &|| cancel_step(&s)),
            ("fmi2GetRealStatus", "", &real_status),
        ],
    );
    ok(&s, "fmi2SetupExperiment", || setup(&s, 0.0, None));
    ok(&s, "fmi2EnterInitializationMode", || enter_init(&s));
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL, &state("InitializationMode")],
        "in initialization mode",
        &[
            ("fmi2DoStep", "", &|| s.do_step(0.0, h)),
            ("fmi2SetupExperiment", "", &|| setup(&s, 0.0, None)),
            ("fmi2EnterInitializationMode", "again", &|| enter_init(&s)),
            ("fmi2Terminate", "", &|| terminate(&s)),
        ],
    );
    ok(&s, "fmi2ExitInitializationMode", || exit_init(&s));

    let complete = state("StepComplete");
    let mut rows = Vec::new();
    for round in 0..n / 50 {
        expect_each(
            &s,
            Status::Error,
            &[ILLEGAL, &complete],
            &format!("after initialization (round {round})"),
            &[
                ("fmi2SetupExperiment", "", &|| setup(&s, 0.0, None)),
                ("fmi2EnterInitializationMode", "", &|| enter_init(&s)),
                ("fmi2ExitInitializationMode", "", &|| exit_init(&s)),
                ("fmi2CancelStep", "", &|| cancel_step(&s)),
            ],
        );
        rows.extend(run(&s, &iface, 0, round * 50, 50, h));
    }
    assert_same(
        &iface,
        "a run with rejected calls vs a clean run",
        &reference,
        &rows,
    );

    ok(&s, "fmi2Terminate", || terminate(&s));
    let t = n as f64 * h;
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL, &state("Terminated")],
        "after fmi2Terminate",
        &[
            ("fmi2DoStep", "", &|| s.do_step(t, h)),
            ("fmi2SetReal", "", &|| {
                s.set_real(&[iface.drive.value_reference], &[0.0])
            }),
            ("fmi2Terminate", "again", &|| terminate(&s)),
            ("fmi2CancelStep", "", &|| cancel_step(&s)),
        ],
    );
    // Outputs stay readable after termination and are the last step's.
    assert_same(
        &iface,
        "outputs after fmi2Terminate",
        &reference[reference.len() - 1..],
        &[observe(&s, &iface)],
    );
}
