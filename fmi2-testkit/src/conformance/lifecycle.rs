//! `fmi2Reset`: from every state, and out of the Error state.

use super::*;

/// `fmi2Reset` from StepComplete, Terminated, after a refused call, from
/// Instantiated and from InitializationMode returns `fmi2OK`, restores the
/// start values, and a fresh run reproduces the first bit for bit;
/// `fmi2Terminate` right after `fmi2Reset` is accepted.
pub fn reset<M: Model>(library: &Path) {
    let lib = load(library);
    reset_of::<M, _>(&instance::<M>(&lib, "reset"));
}

/// [`reset`] on a fresh instance `s` of either interface (FMI 3.0: from
/// Step Mode, Terminated, after a refused call, Instantiated and
/// Initialization Mode).
pub(crate) fn reset_of<M: Model, D: Driver>(s: &D) {
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 200;
    let f = |name: &str| format!("{}{name}", D::FMI);
    let drive = iface.drive.value_reference;
    let read_drive = || {
        let (status, v) = s.get_reals(&[drive]);
        assert_eq!(
            status,
            Status::Ok,
            "get {}: {}",
            iface.drive.name,
            show(&s.take_log())
        );
        v[0]
    };
    let start_value = read_drive();
    ok(s, "initialize", || s.init());
    let first = run(s, &iface, 0, 0, n, h);
    assert_nontrivial(&iface, &first);
    let again = |what: &str| {
        assert_eq!(
            read_drive().to_bits(),
            start_value.to_bits(),
            "{what}: {} did not restore the start value of {}",
            f("Reset"),
            iface.drive.name
        );
        ok(s, "initialize", || s.init());
        let rows = run(s, &iface, 0, 0, n, h);
        assert_same(&iface, what, &first, &rows);
    };
    let reset = || s.reset_instance();
    ok(s, &f("Reset from stepping"), reset);
    again(&format!("a run after {} while stepping", f("Reset")));
    ok(s, &f("Terminate"), || s.terminate_instance());
    ok(s, &f("Reset from Terminated"), reset);
    again(&format!("a run after {} from Terminated", f("Reset")));
    expect(
        s,
        &format!("a refused {}", f("DoStep")),
        Status::Error,
        &f("DoStep"),
        &[],
        || s.step(-1.0, h),
    );
    ok(s, &f("Reset after an error"), reset);
    ok(
        s,
        &format!("{} right after {}", f("Terminate"), f("Reset")),
        || s.terminate_instance(),
    );
    ok(s, &f("Reset from Terminated (again)"), reset);
    ok(s, &f("Reset from Instantiated"), reset);
    ok(s, "set input", || s.set_reals(&[drive], &[0.75]));
    ok(s, "enter initialization", || s.enter_init());
    ok(s, &f("Reset from initialization mode"), reset);
    again(&format!(
        "a run after {} from initialization mode",
        f("Reset")
    ));
}

/// `provoke` is called on a fresh instance before initialization and must set
/// it up so that stepping it fails into the Error state (e.g. parameters that
/// make the model diverge). Then: the failing step logs and returns
/// `fmi2Error`; stepping, setting and FMU-state calls are illegal; outputs
/// stay readable; `fmi2Reset` returns `fmi2OK` and a fresh run reproduces a
/// clean instance bit for bit.
pub fn reset_from_error_state<M: Model>(library: &Path, provoke: impl Fn(&Slave)) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 100;
    let reference = reference_run(&lib, &iface, n, h);
    let s = instance::<M>(&lib, "error-state");
    provoke(&s);
    let _ = s.take_log();
    initialize(&s);
    let mut failed = false;
    for k in 0..1000u64 {
        let value = iface.drive_value(0, k);
        ok(&s, "set input", || {
            s.set_real(&[iface.drive.value_reference], &[value])
        });
        let status = s.do_step(k as f64 * h, h);
        if status == Status::Ok {
            continue;
        }
        check_logged(
            &s.take_log(),
            "the failing step",
            status,
            Status::Error,
            "fmi2DoStep",
            &["Error state"],
        );
        failed = true;
        break;
    }
    assert!(
        failed,
        "provoke did not make {} fail within 1000 steps",
        M::MODEL_IDENTIFIER
    );
    const ILLEGAL: &str = "illegal call sequence (state Error)";
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        "in the Error state",
        &[
            // The time query runs after expect has cleared the log.
            ("fmi2DoStep", "", &|| s.do_step(fmu_time_unchecked(&s), h)),
            ("fmi2SetReal", "", &|| {
                s.set_real(&[iface.drive.value_reference], &[0.0])
            }),
            ("fmi2GetFMUstate", "", &|| s.get_state().0),
            ("fmi2Terminate", "", &|| terminate(&s)),
        ],
    );
    let (status, _) = s.get_real(&iface.real_outputs);
    assert_eq!(
        status,
        Status::Ok,
        "outputs must stay readable in the Error state: {}",
        show(&s.take_log())
    );
    ok(&s, "fmi2Reset from the Error state", || s.reset());
    initialize(&s);
    let rows = run(&s, &iface, 0, 0, n, h);
    assert_same(
        &iface,
        "a run after fmi2Reset from the Error state",
        &reference,
        &rows,
    );
}

/// The FMU time if available, else 0 (for calls that must fail anyway).
fn fmu_time_unchecked(s: &Slave) -> f64 {
    let mut t = 0.0;
    // SAFETY: live component, writable value.
    let _ =
        unsafe { (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut t) };
    let _ = s.take_log();
    t
}
