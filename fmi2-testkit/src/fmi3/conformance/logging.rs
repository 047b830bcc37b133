//! `fmi3SetDebugLogging` and the `fmi3LogMessageCallback` lines.

use super::*;

/// Unknown categories are refused naming the category; the four declared
/// ones are accepted; messages reach the logger as plain text (a `%` in a
/// quoted category name arrives as one `%`, not doubled); errors are
/// delivered with every category off and with `loggingOn = false`; a
/// refused setter's line names the function, the variable and the value.
pub fn debug_logging3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "abi %s %d 100% instance");
    for (what, categories) in [
        ("an unknown category", &["logNope"][..]),
        ("a known and an unknown category", &["logEvents", "bogus"]),
    ] {
        let needle = categories[categories.len() - 1];
        expect(
            &s,
            &format!("fmi3SetDebugLogging with {what}"),
            Status::Error,
            "fmi3SetDebugLogging",
            &[needle],
            || s.set_debug_logging(true, categories),
        );
    }
    ok(&s, "logEvents", || {
        s.set_debug_logging(true, &["logEvents"])
    });
    ok(&s, "all four categories", || {
        s.set_debug_logging(
            true,
            &["logEvents", "logStatusWarning", "logStatusError", "logAll"],
        )
    });
    ok(&s, "no categories", || s.set_debug_logging(true, &[]));
    let nul: *const std::ffi::c_char = null();
    expect(
        &s,
        "a NULL category name",
        Status::Error,
        "fmi3SetDebugLogging",
        &[],
        || {
            // SAFETY: an array with one NULL string.
            st(unsafe { (s.api.set_debug_logging)(s.instance, true, 1, &nul) })
        },
    );
    let _ = s.take_log();
    assert_eq!(s.set_debug_logging(true, &["50%_%s_%n"]), Status::Error);
    let log = s.take_log();
    let line = log
        .iter()
        .find(|r| r.message.starts_with("fmi3SetDebugLogging:"))
        .unwrap_or_else(|| panic!("no fmi3SetDebugLogging line:{}", show(&log)));
    assert!(
        line.message.contains("50%_%s_%n") && !line.message.contains("%%"),
        "FMI 3.0 messages are plain text, '%' must not be doubled: {:?}",
        line.message
    );

    // The line of a refused setter names function, variable and value.
    let v = iface.drive;
    let _ = s.take_log();
    assert_eq!(
        s.set_float64(&[v.value_reference], &[f64::NAN]),
        Status::Error
    );
    assert_line(
        &s.take_log(),
        "a refused fmi3SetFloat64",
        &[
            "fmi3SetFloat64",
            v.name,
            &v.value_reference.to_string(),
            "NaN",
        ],
    );

    ok(&s, "all categories off", || s.set_debug_logging(false, &[]));
    expect(
        &s,
        "an error with logging off",
        Status::Error,
        "fmi3DoStep",
        &[ILLEGAL],
        || step(&s, 0.0, 0.01),
    );
    let quiet = Instance3::instantiate(&lib, "quiet", &instantiation_token::<M>(), false)
        .expect("instantiate");
    expect(
        &quiet,
        "an error with loggingOn = false",
        Status::Error,
        "fmi3DoStep",
        &[ILLEGAL],
        || step(&quiet, 0.0, 0.01),
    );
    for r in quiet.take_log().iter().chain(&s.take_log()) {
        assert!(
            ["logEvents", "logStatusWarning", "logStatusError", "logAll"]
                .contains(&r.category.as_str()),
            "a line in an undeclared category {:?}: {}",
            r.category,
            r.message
        );
    }
}

/// Instances on `threads` threads reproduce the same runs done one after
/// the other (the FMI 2.0 suite's check, through fmi3).
pub fn parallel_instances3<M: Model>(library: &Path, threads: u32) {
    let lib = load3(library);
    crate::conformance::parallel_instances_of::<M, _>(
        &|name| initialized::<M>(&lib, name),
        threads,
    );
}

/// `instances` instances migrating between `threads` threads every 100
/// steps reproduce sequential runs (the FMI 2.0 suite's check, through fmi3).
pub fn parallel_instances_migrating3<M: Model>(library: &Path, instances: u32, threads: u32) {
    let lib = load3(library);
    crate::conformance::parallel_instances_migrating_of::<M, _>(
        &|name| initialized::<M>(&lib, name),
        instances,
        threads,
    );
}

/// fmi3DoStep allocates nothing after the first steps, measured by
/// `allocations` (a counter of the process's C `malloc` calls on this
/// thread, which must see the loaded binary's allocations: panics if it saw
/// none in fmi3InstantiateCoSimulation).
pub fn no_allocation_in_steps3<M: Model>(
    library: &Path,
    steps: u64,
    allocations: &dyn Fn() -> usize,
) {
    let lib = load3(library);
    let before = allocations();
    let s = initialized::<M>(&lib, "allocations");
    assert!(
        allocations() > before,
        "the counter saw no allocation in fmi3InstantiateCoSimulation: it does not see the \
         binary's malloc calls"
    );
    let made = crate::conformance::step_allocations_of::<M, _>(&s, steps, allocations);
    assert_eq!(
        made,
        0,
        "{}: fmi3DoStep allocated {made} times in {steps} steps",
        M::MODEL_IDENTIFIER
    );
}
