//! The FMI 3.0 call-state machine: illegal calls are refused and change
//! nothing; `fmi3Reset` returns to Instantiated from every state.

use super::*;

fn enter(s: &Instance3) -> Status {
    s.enter_initialization_mode(None, 0.0, None)
}

/// Calls outside their states return `fmi3Error` with a line
/// "fmi3F: illegal call sequence ...": fmi3DoStep and
/// fmi3ExitInitializationMode before initialization; fmi3DoStep,
/// fmi3EnterInitializationMode and fmi3Terminate in Initialization Mode;
/// fmi3EnterInitializationMode and fmi3ExitInitializationMode in Step Mode;
/// stepping, setting and terminating after fmi3Terminate. A refused call
/// changes nothing: the run continues bit-identically to one that never saw
/// it, and the outputs stay readable after termination.
pub fn illegal_call_sequences3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let n = 200;
    let reference = reference_run(&lib, &iface, n, h);
    let s = instance::<M>(&lib, "illegal");
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        "before initialization",
        &[
            ("fmi3DoStep", "", &|| step(&s, 0.0, h)),
            ("fmi3ExitInitializationMode", "without Enter", &|| {
                s.exit_initialization_mode()
            }),
        ],
    );
    ok(&s, "fmi3EnterInitializationMode", || enter(&s));
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        "in Initialization Mode",
        &[
            ("fmi3DoStep", "", &|| step(&s, 0.0, h)),
            ("fmi3EnterInitializationMode", "again", &|| enter(&s)),
            ("fmi3Terminate", "", &|| s.terminate()),
        ],
    );
    ok(&s, "fmi3ExitInitializationMode", || {
        s.exit_initialization_mode()
    });
    let mut rows = Vec::new();
    for round in 0..n / 50 {
        expect_each(
            &s,
            Status::Error,
            &[ILLEGAL],
            &format!("in Step Mode (round {round})"),
            &[
                ("fmi3EnterInitializationMode", "", &|| enter(&s)),
                ("fmi3ExitInitializationMode", "", &|| {
                    s.exit_initialization_mode()
                }),
            ],
        );
        rows.extend(run(&s, &iface, 0, round * 50, 50, h));
    }
    assert_same(
        &iface,
        "a run with refused calls vs a clean run",
        &reference,
        &rows,
    );
    ok(&s, "fmi3Terminate", || s.terminate());
    let t = n as f64 * h;
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        "after fmi3Terminate",
        &[
            ("fmi3DoStep", "", &|| step(&s, t, h)),
            ("fmi3SetFloat64", "", &|| {
                s.set_float64(&[iface.drive.value_reference], &[0.0])
            }),
            ("fmi3Terminate", "again", &|| s.terminate()),
            ("fmi3ExitInitializationMode", "", &|| {
                s.exit_initialization_mode()
            }),
        ],
    );
    assert_same(
        &iface,
        "outputs after fmi3Terminate",
        &reference[reference.len() - 1..],
        &[crate::conformance::observe(&s, &iface)],
    );
}

/// `fmi3Reset` from Step Mode, Terminated, after a refused call, from
/// Instantiated and from Initialization Mode returns `fmi3OK`, restores the
/// start values, and a fresh run reproduces the first bit for bit;
/// `fmi3Terminate` right after `fmi3Reset` (in Instantiated) is accepted
/// (the FMI 2.0 suite's check, through fmi3).
pub fn reset3<M: Model>(library: &Path) {
    let lib = load3(library);
    crate::conformance::reset_of::<M, _>(&instance::<M>(&lib, "reset"));
}

/// `provoke` sets a fresh instance up (before initialization, through FMI
/// 3.0) so that stepping fails into the Error state. Then the failing
/// fmi3DoStep returns `fmi3Error` with a line; stepping, setting,
/// fmi3GetFMUState and fmi3Terminate are illegal; outputs stay readable;
/// `fmi3Reset` recovers and a fresh run reproduces a clean instance.
pub fn reset_from_error_state3<M: Model>(library: &Path, provoke: impl Fn(&Instance3)) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let n = 100;
    let reference = reference_run(&lib, &iface, n, h);
    let s = instance::<M>(&lib, "error-state");
    provoke(&s);
    let _ = s.take_log();
    ok(&s, "initialize", || s.initialize());
    let failed = (0..1000u64).find(|&k| {
        let value = iface.drive_value(0, k);
        ok(&s, "set input", || {
            s.set_float64(&[iface.drive.value_reference], &[value])
        });
        step(&s, k as f64 * h, h) != Status::Ok
    });
    let k = failed.unwrap_or_else(|| panic!("provoke did not make {} fail", M::MODEL_IDENTIFIER));
    let log = s.take_log();
    assert!(
        log.iter()
            .any(|r| r.message.starts_with("fmi3DoStep:") && r.status == Status::Error as i32),
        "the failing step {k} logged no fmi3DoStep error:{}",
        show(&log)
    );
    let t = fmu_time(&s);
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        "in the Error state",
        &[
            ("fmi3DoStep", "", &|| step(&s, t, h)),
            ("fmi3SetFloat64", "", &|| {
                s.set_float64(&[iface.drive.value_reference], &[0.0])
            }),
            ("fmi3GetFMUState", "", &|| s.get_state().0),
            ("fmi3Terminate", "", &|| s.terminate()),
        ],
    );
    let (status, _) = s.get_float64(&iface.real_outputs, iface.real_outputs.len());
    assert_eq!(
        status,
        Status::Ok,
        "outputs unreadable in the Error state: {}",
        show(&s.take_log())
    );
    ok(&s, "fmi3Reset from the Error state", || s.reset());
    ok(&s, "initialize", || s.initialize());
    let rows = run(&s, &iface, 0, 0, n, h);
    assert_same(
        &iface,
        "a run after fmi3Reset from the Error state",
        &reference,
        &rows,
    );
}
