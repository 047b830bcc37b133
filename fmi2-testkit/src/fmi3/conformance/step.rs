//! `fmi3DoStep`: its arguments and its four outputs.

use super::*;
use crate::conformance::{ns_time, observe};
use crate::fmi3::loader::StepOutputs;

/// Bad arguments (h = 0, negative, -0, NaN, inf, below 1 ns; time NaN,
/// inf, off by 1e-3, a step ahead) are refused with `fmi3Error` and a
/// line, report the unchanged time in `lastSuccessfulTime` and change no
/// output; a NULL output pointer (each of the four) is refused without a
/// step; accepted steps report `eventHandlingNeeded = false`,
/// `terminateSimulation = false`, `earlyReturn = false` and the new FMU time;
/// off by 1e-9 s is accepted on the FMU's own clock; a master accumulating
/// `t += h` for 36 s is accepted; `stopTime` is honoured; a non-zero start
/// time is the FMU's clock. The run with all the refused calls equals a
/// clean run bit for bit.
pub fn do_step_arguments3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let n = 60;
    let reference = reference_run(&lib, &iface, n, h);
    let s = initialized::<M>(&lib, "do-step");
    let mut rows = run(&s, &iface, 0, 0, 3, h);
    let t = ns_time(3, h);
    assert_eq!(
        fmu_time(&s).to_bits(),
        t.to_bits(),
        "the FMU time after 3 steps of {h} s"
    );
    let outputs = observe(&s, &iface);
    let cases = crate::conformance::bad_step_arguments(t, h);
    for (time, size, what) in cases {
        let _ = s.take_log();
        let (status, out) = s.do_step(time, size);
        let log = s.take_log();
        crate::conformance::check_logged(
            &log,
            &format!("fmi3DoStep({time}, {size}): {what}"),
            status,
            Status::Error,
            "fmi3DoStep",
            &[],
        );
        assert_eq!(
            out.last_successful_time.to_bits(),
            t.to_bits(),
            "{what}: lastSuccessfulTime of a refused step"
        );
        assert_eq!(
            observe(&s, &iface),
            outputs,
            "{what}: the refused step changed the outputs"
        );
    }
    // NULL output pointers: refused, no step.
    let (api, c) = raw(&s);
    for null_at in 0..4 {
        let mut flags = [false; 3];
        let mut last = f64::NAN;
        let f = flags.as_mut_ptr();
        // SAFETY: live instance; the non-NULL outputs are writable.
        let status = unsafe {
            let p = |i: usize| if i == null_at { null_mut() } else { f.add(i) };
            (api.do_step)(
                c,
                t,
                h,
                true,
                p(0),
                p(1),
                p(2),
                if null_at == 3 { null_mut() } else { &mut last },
            )
        };
        let log = s.take_log();
        crate::conformance::check_logged(
            &log,
            &format!("fmi3DoStep with output {null_at} NULL"),
            st(status),
            Status::Error,
            "fmi3DoStep",
            &[],
        );
        assert_eq!(
            fmu_time(&s).to_bits(),
            t.to_bits(),
            "fmi3DoStep with output {null_at} NULL moved the time"
        );
    }
    // Off by 1e-9 s: accepted; the FMU keeps its own clock.
    ok(&s, "set input", || {
        s.set_float64(&[iface.drive.value_reference], &[iface.drive_value(0, 3)])
    });
    let (status, out) = s.do_step(t + 1e-9, h);
    assert_eq!(
        status,
        Status::Ok,
        "fmi3DoStep at time + 1e-9: {}",
        show(&s.take_log())
    );
    assert_eq!(
        out,
        StepOutputs {
            event_handling_needed: false,
            terminate_simulation: false,
            early_return: false,
            last_successful_time: ns_time(4, h),
        },
        "the outputs of an accepted step"
    );
    assert_eq!(
        fmu_time(&s).to_bits(),
        ns_time(4, h).to_bits(),
        "the independent variable time after 4 steps"
    );
    rows.push(observe(&s, &iface));
    ok(&s, "set input", || {
        s.set_float64(&[iface.drive.value_reference], &[iface.drive_value(0, 4)])
    });
    ok(&s, "fmi3DoStep at time - 1e-9", || {
        step(&s, 4.0 * h - 1e-9, h)
    });
    rows.push(observe(&s, &iface));
    rows.extend(run(&s, &iface, 0, 5, n - 5, h));
    assert_same(
        &iface,
        "a run with refused steps vs a clean run",
        &reference,
        &rows,
    );

    // A master accumulating t += h for 36 s.
    let s = initialized::<M>(&lib, "accumulated-time");
    let mut time = 0.0;
    let steps = (36.0 / h).round() as u64;
    for k in 0..steps {
        let (status, out) = s.do_step(time, h);
        assert_eq!(
            status,
            Status::Ok,
            "fmi3DoStep at accumulated time {time} (step {k}): {}",
            show(&s.take_log())
        );
        assert!(
            !out.event_handling_needed && !out.terminate_simulation && !out.early_return,
            "step {k}: {out:?}"
        );
        time += h;
    }
    let expected = (steps as f64 * h * 1e9).round() / 1e9;
    assert!(
        (fmu_time(&s) - expected).abs() < 1e-12,
        "FMU time {} after {steps} steps, expected {expected}",
        fmu_time(&s)
    );

    // A defined stop time.
    let s = instance::<M>(&lib, "stop-time");
    let stop = 5.0 * h;
    ok(&s, "fmi3EnterInitializationMode with stopTime", || {
        s.enter_initialization_mode(None, 0.0, Some(stop))
    });
    ok(&s, "exit", || s.exit_initialization_mode());
    expect(
        &s,
        "one step from 0 past stopTime",
        Status::Error,
        "fmi3DoStep",
        &["stopTime"],
        || step(&s, 0.0, 10.0 * h),
    );
    for k in 0..5 {
        ok(&s, &format!("step {k} up to stopTime"), || {
            step(&s, k as f64 * h, h)
        });
    }
    let at_stop = fmu_time(&s);
    expect(
        &s,
        "a step past stopTime",
        Status::Error,
        "fmi3DoStep",
        &["stopTime"],
        || step(&s, stop, h),
    );
    assert_eq!(
        fmu_time(&s).to_bits(),
        at_stop.to_bits(),
        "a refused step past stopTime moved the time"
    );

    // fmi3EnterInitializationMode arguments and a non-zero start time.
    let s = instance::<M>(&lib, "setup");
    for (what, needle, start, stop) in [
        ("stopTime < startTime", "stopTime", 10.0, Some(5.0)),
        ("startTime = NaN", "startTime", f64::NAN, None),
        ("stopTime = inf", "stopTime", 0.0, Some(f64::INFINITY)),
    ] {
        expect(
            &s,
            &format!("fmi3EnterInitializationMode with {what}"),
            Status::Error,
            "fmi3EnterInitializationMode",
            &[needle],
            || s.enter_initialization_mode(None, start, stop),
        );
    }
    ok(&s, "startTime = 10", || {
        s.enter_initialization_mode(Some(1e-6), 10.0, None)
    });
    ok(&s, "exit", || s.exit_initialization_mode());
    assert_eq!(fmu_time(&s), 10.0);
    expect(
        &s,
        "fmi3DoStep at 0 after startTime = 10",
        Status::Error,
        "fmi3DoStep",
        &["currentCommunicationPoint"],
        || step(&s, 0.0, h),
    );
    ok(&s, "fmi3DoStep at 10", || step(&s, 10.0, h));
    assert!((fmu_time(&s) - (10.0 + h)).abs() < 1e-12);
}

/// `bad_size` (a step size the FMU refuses) is refused by fmi3DoStep with a
/// line, without moving the time.
pub fn step_size_rejected3<M: Model>(library: &Path, bad_size: f64) {
    let lib = load3(library);
    let s = initialized::<M>(&lib, "step-size");
    expect(
        &s,
        &format!("fmi3DoStep(0, {bad_size})"),
        Status::Error,
        "fmi3DoStep",
        &[],
        || step(&s, 0.0, bad_size),
    );
    assert_eq!(fmu_time(&s), 0.0, "a refused step size moved the time");
}
