//! `fmi2DoStep`: its arguments, variable communication step sizes, refused step sizes.

use super::*;

/// `fmi2DoStep` refuses `h <= 0`, non-finite `h` or time, a
/// `currentCommunicationPoint` off by 1e-3 s and steps past a defined stop
/// time with `fmi2Error` and a log line, leaving the FMU time and outputs
/// unchanged (and the continuation bit-identical); it accepts a time off by
/// 1e-9 s and an importer time accumulated as `t += h` over 36 s. Also
/// `fmi2SetupExperiment` argument checks and a non-zero start time.
pub fn do_step_arguments<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 60;
    let reference = reference_run(&lib, &iface, n, h);

    let s = instance::<M>(&lib, "do-step");
    initialize(&s);
    let mut rows = run(&s, &iface, 0, 0, 3, h);
    let t = fmu_time(&s);
    assert_eq!(
        t.to_bits(),
        ns_time(3, h).to_bits(),
        "the FMU time after 3 steps of {h} s"
    );
    let outputs = observe(&s, &iface);
    let cases = bad_step_arguments(t, h);
    for (time, size, what) in cases {
        expect(
            &s,
            &format!("fmi2DoStep({time}, {size}): {what}"),
            Status::Error,
            "fmi2DoStep",
            &[],
            || s.do_step(time, size),
        );
        assert_eq!(
            fmu_time(&s).to_bits(),
            t.to_bits(),
            "{what}: the refused step moved the FMU time"
        );
        assert_eq!(
            observe(&s, &iface),
            outputs,
            "{what}: the refused step changed the outputs"
        );
    }
    // Off by 1e-9 s: accepted, and the FMU keeps its own clock.
    let value = iface.drive_value(0, 3);
    ok(&s, "set input", || {
        s.set_real(&[iface.drive.value_reference], &[value])
    });
    ok(&s, "fmi2DoStep at time + 1e-9", || s.do_step(t + 1e-9, h));
    rows.push(observe(&s, &iface));
    assert_eq!(
        fmu_time(&s).to_bits(),
        ns_time(4, h).to_bits(),
        "the FMU time after a step at time + 1e-9"
    );
    ok(&s, "set input", || {
        s.set_real(&[iface.drive.value_reference], &[iface.drive_value(0, 4)])
    });
    ok(&s, "fmi2DoStep at time - 1e-9", || {
        s.do_step(4.0 * h - 1e-9, h)
    });
    rows.push(observe(&s, &iface));
    rows.extend(run(&s, &iface, 0, 5, n - 5, h));
    assert_same(
        &iface,
        "a run with refused steps vs a clean run",
        &reference,
        &rows,
    );

    // An importer that accumulates t += h (float drift) for 36 s is accepted.
    let s = instance::<M>(&lib, "accumulated-time");
    initialize(&s);
    let mut t = 0.0;
    let steps = (36.0 / h).round() as u64;
    for k in 0..steps {
        let status = s.do_step(t, h);
        assert_eq!(
            status,
            Status::Ok,
            "fmi2DoStep at accumulated time {t} (step {k}): {}",
            show(&s.take_log())
        );
        t += h;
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
    ok(&s, "fmi2SetupExperiment with stopTime", || {
        setup(&s, 0.0, Some(stop))
    });
    ok(&s, "enter", || enter_init(&s));
    ok(&s, "exit", || exit_init(&s));
    expect(
        &s,
        "one step from 0 past stopTime",
        Status::Error,
        "fmi2DoStep",
        &["stopTime"],
        || s.do_step(0.0, 10.0 * h),
    );
    assert_eq!(fmu_time(&s), 0.0);
    for k in 0..5 {
        ok(&s, &format!("step {k} up to stopTime"), || {
            s.do_step(k as f64 * h, h)
        });
    }
    let at_stop = fmu_time(&s);
    expect(
        &s,
        "a step past stopTime",
        Status::Error,
        "fmi2DoStep",
        &["stopTime"],
        || s.do_step(stop, h),
    );
    assert_eq!(
        fmu_time(&s).to_bits(),
        at_stop.to_bits(),
        "a refused step past stopTime moved the time"
    );

    // fmi2SetupExperiment arguments and a non-zero start time.
    let s = instance::<M>(&lib, "setup");
    for (what, needle, start, stop) in [
        ("stopTime < startTime", "stopTime", 10.0, Some(5.0)),
        ("startTime = NaN", "startTime", f64::NAN, None),
        ("stopTime = inf", "stopTime", 0.0, Some(f64::INFINITY)),
    ] {
        let what = format!("fmi2SetupExperiment with {what}");
        expect(
            &s,
            &what,
            Status::Error,
            "fmi2SetupExperiment",
            &[needle],
            || setup(&s, start, stop),
        );
    }
    ok(&s, "startTime = 10", || setup(&s, 10.0, None));
    ok(&s, "enter", || enter_init(&s));
    ok(&s, "exit", || exit_init(&s));
    assert_eq!(fmu_time(&s), 10.0);
    expect(
        &s,
        "fmi2DoStep at 0 after startTime = 10",
        Status::Error,
        "fmi2DoStep",
        &["currentCommunicationPoint"],
        || s.do_step(0.0, h),
    );
    ok(&s, "fmi2DoStep at 10", || s.do_step(10.0, h));
    assert!((fmu_time(&s) - (10.0 + h)).abs() < 1e-12);
}

/// The communication points and step sizes both interfaces must refuse at
/// FMU time `t` with nominal step `h`, named: step sizes zero, negative,
/// -0, NaN, infinite or below 1 ns; times NaN, infinite, off by 1e-3 either
/// way or a step ahead.
pub(crate) fn bad_step_arguments(t: f64, h: f64) -> [(f64, f64, &'static str); 11] {
    [
        (t, 0.0, "h = 0"),
        (t, -h, "h < 0"),
        (t, -0.0, "h = -0"),
        (t, f64::NAN, "h = NaN"),
        (t, f64::INFINITY, "h = inf"),
        (f64::NAN, h, "time = NaN"),
        (f64::INFINITY, h, "time = inf"),
        (t + 1e-3, h, "time + 1e-3"),
        (t - 1e-3, h, "time - 1e-3"),
        (t + h, h, "time one step ahead"),
        (t, 1e-12, "h below 1 ns"),
    ]
}

/// Which outputs of a variable-step run must match a uniform-step run, and how
/// closely (absolute). Outputs that depend on the step grid by design (e.g.
/// noise drawn once per communication step) are left out.
pub struct CompareToUniform<'a> {
    pub outputs: &'a [&'a str],
    pub tolerance: f64,
}

/// A run with the communication steps of `pattern` (repeated `repeats` times,
/// the importer accumulating `t += h`) is accepted, keeps exact integer time
/// (the FMU time equals the sum of the steps rounded to whole nanoseconds),
/// is reproducible bit for bit, and ends with the `compare` outputs within
/// their tolerance of a run with the smallest step of the pattern (every step
/// must be a multiple of it). The drive input changes only at the start of
/// each repetition of the pattern, a time on both grids, so both runs see the
/// same input.
pub fn variable_step_sizes<M: Model>(
    library: &Path,
    pattern: &[f64],
    repeats: usize,
    compare: CompareToUniform<'_>,
) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let finest = pattern.iter().copied().fold(f64::INFINITY, f64::min);
    let set_drive = |s: &Slave, cycle: u64| {
        let value = iface.drive_value(0, cycle);
        ok(
            s,
            &format!("set input (pattern repetition {cycle})"),
            || s.set_real(&[iface.drive.value_reference], &[value]),
        );
    };
    let variable = || {
        let s = instance::<M>(&lib, "variable-steps");
        initialize(&s);
        let mut t = 0.0;
        let mut elapsed_ns = 0u64;
        let mut rows = Vec::new();
        for (i, &h) in pattern
            .iter()
            .cycle()
            .take(pattern.len() * repeats)
            .enumerate()
        {
            if i.is_multiple_of(pattern.len()) {
                set_drive(&s, (i / pattern.len()) as u64);
            }
            let status = s.do_step(t, h);
            assert_eq!(
                status,
                Status::Ok,
                "fmi2DoStep(t = {t}, h = {h}) (step {i} of the pattern {pattern:?}): {}",
                show(&s.take_log())
            );
            t += h;
            elapsed_ns += (h * 1e9).round() as u64;
            let expected = elapsed_ns as f64 / 1e9;
            assert_eq!(
                fmu_time(&s).to_bits(),
                expected.to_bits(),
                "the FMU time after step {i} is not the exact sum of the steps ({expected})"
            );
            rows.push(observe(&s, &iface));
        }
        (rows, elapsed_ns)
    };
    let (first, elapsed_ns) = variable();
    let (second, _) = variable();
    assert_nontrivial(&iface, &first);
    assert_same(
        &iface,
        "two runs with the same variable steps",
        &first,
        &second,
    );

    let finest_ns = (finest * 1e9).round() as u64;
    for &h in pattern {
        assert_eq!(
            (h * 1e9).round() as u64 % finest_ns,
            0,
            "{h} is not a multiple of {finest}"
        );
    }
    let cycle_ns: u64 = pattern.iter().map(|h| (h * 1e9).round() as u64).sum();
    let s = instance::<M>(&lib, "uniform-steps");
    initialize(&s);
    for k in 0..elapsed_ns / finest_ns {
        if (k * finest_ns).is_multiple_of(cycle_ns) {
            set_drive(&s, k * finest_ns / cycle_ns);
        }
        let status = s.do_step(k as f64 * finest, finest);
        assert_eq!(
            status,
            Status::Ok,
            "uniform step {k}: {}",
            show(&s.take_log())
        );
    }
    let uniform = observe(&s, &iface);
    let last = first.last().unwrap();
    let tolerance = compare.tolerance;
    for name in compare.outputs {
        let vr = value_reference::<M>(name);
        let i = iface
            .real_outputs
            .iter()
            .position(|&o| o == vr)
            .unwrap_or_else(|| panic!("{name} is not a Real output"));
        let (a, b) = (f64::from_bits(last[i]), f64::from_bits(uniform[i]));
        assert!(
            (a - b).abs() <= tolerance,
            "{name} after variable steps {a:e} vs uniform {finest} s steps {b:e}: differs by \
             {:e} > {tolerance:e}",
            (a - b).abs()
        );
    }
}

/// A communication step of `bad_size` (e.g. not a whole number of an
/// internal sample period) is refused with `fmi2Error` and a log line; time
/// and outputs stay, and the run continues bit-identically to a clean one.
pub fn step_size_rejected<M: Model>(library: &Path, bad_size: f64) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 40;
    let reference = reference_run(&lib, &iface, n, h);
    let s = instance::<M>(&lib, "bad-step-size");
    initialize(&s);
    let mut rows = run(&s, &iface, 0, 0, 2, h);
    let t = fmu_time(&s);
    let outputs = observe(&s, &iface);
    expect(
        &s,
        &format!("fmi2DoStep with h = {bad_size}"),
        Status::Error,
        "fmi2DoStep",
        &[],
        || s.do_step(t, bad_size),
    );
    assert_eq!(
        fmu_time(&s).to_bits(),
        t.to_bits(),
        "the refused step moved the FMU time"
    );
    assert_eq!(
        observe(&s, &iface),
        outputs,
        "the refused step changed the outputs"
    );
    rows.extend(run(&s, &iface, 0, 2, n - 2, h));
    assert_same(
        &iface,
        "a run with a refused step size vs a clean run",
        &reference,
        &rows,
    );
}
