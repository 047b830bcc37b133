//! `fmi2SetDebugLogging`: categories, filtering and escaping.

use super::*;

/// `fmi2SetDebugLogging` refuses unknown categories (changing nothing) and
/// accepts the four declared ones; every line carries the instance name
/// unchanged; `%` in a message reaches the logger as `%%`; errors are
/// delivered even with every category off; `logStatusWarning` filters warnings.
pub fn debug_logging<M: Model>(library: &Path) {
    let lib = load(library);
    let name = "abi %s %d 100% instance";
    let s = instance::<M>(&lib, name);
    for (what, categories) in [
        ("an unknown category", &["logNope"][..]),
        ("a known and an unknown category", &["logEvents", "bogus"]),
    ] {
        // The line names the unknown one, the last.
        let needle = categories[categories.len() - 1];
        let what = format!("fmi2SetDebugLogging with {what}");
        expect(
            &s,
            &what,
            Status::Error,
            "fmi2SetDebugLogging",
            &[needle],
            || set_debug_logging(&s, true, categories),
        );
    }
    ok(&s, "logEvents", || {
        set_debug_logging(&s, true, &["logEvents"])
    });
    ok(&s, "all four categories", || {
        set_debug_logging(
            &s,
            true,
            &["logEvents", "logStatusWarning", "logStatusError", "logAll"],
        )
    });
    ok(&s, "no categories", || set_debug_logging(&s, true, &[]));
    let nul: *const c_char = null();
    // SAFETY: an array with one NULL string.
    expect(
        &s,
        "a NULL category name",
        Status::Error,
        "fmi2SetDebugLogging",
        &[],
        || st(unsafe { (s.api.set_debug_logging)(s.component, 1, 1, &nul) }),
    );

    // A message with '%': the unknown category name is quoted in the error.
    let _ = s.take_log();
    let status = set_debug_logging(&s, true, &["50%_%s_%n"]);
    assert_eq!(status, Status::Error);
    let log = s.take_log();
    let line = log
        .iter()
        .find(|r| r.message.starts_with("fmi2SetDebugLogging:") && r.message.contains("50%_%s_%n"))
        .unwrap_or_else(|| panic!("no log line quotes the category name:{}", show(&log)));
    assert!(
        line.raw_message.contains("50%%_%%s_%%n"),
        "'%' not escaped as '%%': {:?}",
        line.raw_message
    );
    let mut chars = line.raw_message.chars();
    while let Some(ch) = chars.next() {
        if ch == '%' {
            assert_eq!(
                chars.next(),
                Some('%'),
                "a lone '%' in {:?} would be read as a printf conversion",
                line.raw_message
            );
        }
    }
    assert_eq!(
        line.instance, name,
        "the instance name must reach the logger unchanged (not escaped)"
    );

    // Errors are delivered with every category off; warnings follow logStatusWarning.
    ok(&s, "all categories off", || {
        set_debug_logging(&s, false, &[])
    });
    expect(
        &s,
        "an error with logging off",
        Status::Error,
        "fmi2DoStep",
        &["illegal call sequence"],
        || s.do_step(0.0, 0.01),
    );
    initialize(&s);
    let get_status = || {
        let mut value = 0;
        // SAFETY: live component, writable value.
        st(unsafe { (s.api.get_status)(s.component, status_kind::DO_STEP_STATUS, &mut value) })
    };
    let _ = s.take_log();
    assert_eq!(get_status(), Status::Discard);
    let log = s.take_log();
    assert!(
        log.is_empty(),
        "a warning was delivered with logStatusWarning off:{}",
        show(&log)
    );
    ok(&s, "logStatusWarning on", || {
        set_debug_logging(&s, true, &["logStatusWarning"])
    });
    expect(
        &s,
        "fmi2GetStatus warning with logStatusWarning on",
        Status::Discard,
        "fmi2GetStatus",
        &[],
        get_status,
    );

    // An instance created with loggingOn = false still reports errors.
    let quiet = Slave::instantiate(&lib, "quiet", &description::guid::<M>(), false)
        .expect("fmi2Instantiate");
    expect(
        &quiet,
        "an error with loggingOn = false",
        Status::Error,
        "fmi2DoStep",
        &["illegal call sequence"],
        || quiet.do_step(0.0, 0.01),
    );
}
