//! `fmi2Instantiate` checks its arguments.

use super::*;

/// `fmi2Instantiate` returns NULL and logs for a wrong or NULL GUID, a Model
/// Exchange or unknown `fmuType` and a NULL `instanceName`; it accepts a NULL
/// `fmuResourceLocation`, a NULL `functions` pointer and a NULL logger (and the
/// instance then survives errors without a logger); it copies the instance
/// name; `fmi2FreeInstance(NULL)` is a no-op.
pub fn instantiate_arguments<M: Model>(library: &Path) {
    let lib = load(library);
    let guid = description::guid::<M>();
    let guid_c = CString::new(guid.clone()).unwrap();
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    assert_ne!(guid, wrong);

    match Slave::instantiate(&lib, "wrong-guid", wrong, true) {
        Ok(_) => panic!("fmi2Instantiate accepted the wrong GUID {wrong}"),
        Err(log) => check_logged(
            &log,
            "fmi2Instantiate with a wrong GUID",
            Status::Error,
            Status::Error,
            "fmi2Instantiate",
            &[wrong, &guid],
        ),
    }

    let records: Mutex<Vec<LogRecord>> = Mutex::default();
    let callbacks = loader::recording_callbacks(&records);
    let raw = |name, fmu_type, guid, resources, functions| {
        records.lock().unwrap().clear();
        raw_instantiate(&lib, name, fmu_type, guid, resources, functions)
    };
    let logged = || std::mem::take(&mut *records.lock().unwrap());
    let name = Some(c"raw");
    let res = Some(c"file:///tmp/resources");

    /// (what, instanceName, fmuType, fmuGUID, needles of the log line)
    type Refused<'a> = (
        &'a str,
        Option<&'a CStr>,
        c_int,
        Option<&'a CStr>,
        &'a [&'a str],
    );
    let cases: [Refused; 4] = [
        (
            "fmuType = fmi2ModelExchange (0)",
            name,
            0,
            Some(&guid_c),
            &["fmuType"],
        ),
        ("fmuType = 7", name, 7, Some(&guid_c), &["fmuType"]),
        ("fmuGUID = NULL", name, 1, None, &["NULL"]),
        (
            "instanceName = NULL",
            None,
            1,
            Some(&guid_c),
            &["instanceName"],
        ),
    ];
    for (what, name, fmu_type, guid, needles) in cases {
        let instance = raw(name, fmu_type, guid, res, &callbacks);
        assert!(
            instance.is_none(),
            "fmi2Instantiate with {what} did not return NULL"
        );
        check_logged(
            &logged(),
            &format!("fmi2Instantiate with {what}"),
            Status::Error,
            Status::Error,
            "fmi2Instantiate",
            needles,
        );
    }

    // Accepted: NULL resource location, NULL functions, a NULL logger.
    let no_logger = CallbackFunctions {
        logger: None,
        ..callbacks
    };
    let accepted: [(&str, Option<&CStr>, *const CallbackFunctions); 3] = [
        ("fmuResourceLocation = NULL", None, &callbacks),
        ("functions = NULL", res, null()),
        ("functions->logger = NULL", res, &no_logger),
    ];
    let vr = Interface::<M>::new().drive.value_reference;
    for (what, resources, functions) in accepted {
        let instance = raw(name, 1, Some(&guid_c), resources, functions).unwrap_or_else(|| {
            panic!(
                "fmi2Instantiate with {what} returned NULL: {}",
                show(&logged())
            )
        });
        let c = instance.component;
        let api = &lib.api;
        // In call order (the instance goes through its states); the statuses
        // only, since the instance may have no logger.
        // SAFETY (these closures): live component; arrays of one element;
        // failures must only log.
        let calls: [(&str, Status, &dyn Fn() -> c_int); 8] = unsafe {
            [
                ("early fmi2DoStep", Status::Error, &|| {
                    (api.do_step)(c, 0.0, 0.01, 1)
                }),
                ("unknown vr", Status::Error, &|| {
                    let mut x = 0.0;
                    (api.get_real)(c, &99_999, 1, &mut x)
                }),
                ("setup", Status::Ok, &|| {
                    (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0)
                }),
                ("enter", Status::Ok, &|| (api.enter_initialization_mode)(c)),
                ("exit", Status::Ok, &|| (api.exit_initialization_mode)(c)),
                ("set input", Status::Ok, &|| (api.set_real)(c, &vr, 1, &0.1)),
                ("fmi2DoStep", Status::Ok, &|| (api.do_step)(c, 0.0, 0.01, 1)),
                ("NaN input", Status::Error, &|| {
                    (api.set_real)(c, &vr, 1, &f64::NAN)
                }),
            ]
        };
        for (case, want, call) in calls {
            assert_eq!(st(call()), want, "{what}: {case}");
        }
        if std::ptr::eq(functions, &callbacks) {
            let log = logged();
            assert!(
                log.iter().all(|r| r.instance == "raw"),
                "{what}: instance name not passed through:{}",
                show(&log)
            );
        }
        drop(instance);
    }

    // The instance name is copied: overwrite the caller's buffer, then log.
    let mut buffer = b"copied-name\0".to_vec();
    let instance = raw(
        Some(CStr::from_bytes_with_nul(&buffer).unwrap()),
        1,
        Some(&guid_c),
        res,
        &callbacks,
    )
    .expect("fmi2Instantiate");
    // Overwrite the caller's buffer: the FMU must have copied the name.
    buffer[..6].copy_from_slice(b"zzzzzz");
    // SAFETY: live component.
    let status = st(unsafe { (lib.api.do_step)(instance.component, 0.0, 0.01, 1) });
    assert_eq!(status, Status::Error);
    let log = logged();
    assert!(
        !log.is_empty() && log.iter().all(|r| r.instance == "copied-name"),
        "the instance name must be copied at fmi2Instantiate:{}",
        show(&log)
    );
    drop(instance);
    drop(buffer);

    // SAFETY: NULL must be ignored.
    unsafe { (lib.api.free_instance)(null_mut()) };
}
