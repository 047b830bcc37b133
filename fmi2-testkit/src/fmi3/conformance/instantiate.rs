//! `fmi3InstantiateCoSimulation` and the other two instantiation functions.

use super::*;
use crate::fmi3::loader::{record_log3, Records};
use std::ffi::{c_char, c_void, CStr};

/// A raw `fmi3InstantiateCoSimulation` call; `None` for NULL. `records`
/// receives the log.
#[allow(clippy::too_many_arguments)]
fn raw_instantiate<'l>(
    lib: &'l Library3,
    records: &Records,
    name: Option<&CStr>,
    token: Option<&CStr>,
    event_mode_used: bool,
    early_return_allowed: bool,
    required: &[u32],
) -> Option<Instance3Raw<'l>> {
    let opt = |s: Option<&CStr>| s.map_or(null(), |s| s.as_ptr());
    // SAFETY: strings NUL-terminated or NULL; `records` outlives the call and
    // the instance (the caller keeps it).
    let i = unsafe {
        (lib.api.instantiate_co_simulation)(
            opt(name),
            opt(token),
            c"/tmp/".as_ptr(),
            false,
            true,
            event_mode_used,
            early_return_allowed,
            if required.is_empty() {
                null()
            } else {
                required.as_ptr()
            },
            required.len(),
            records as *const Records as *mut c_void,
            Some(record_log3),
            null(),
        )
    };
    (!i.is_null()).then_some(Instance3Raw { lib, instance: i })
}

/// An instance from a raw call, freed on drop.
struct Instance3Raw<'l> {
    lib: &'l Library3,
    instance: Inst,
}

impl Drop for Instance3Raw<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, not used afterwards.
        unsafe { (self.lib.api.free_instance)(self.instance) }
    }
}

fn take(records: &Records) -> Vec<LogRecord> {
    std::mem::take(&mut *records.lock().unwrap())
}

/// A wrong token, a NULL token, `eventModeUsed = true` and the Model
/// Exchange and Scheduled Execution variants return NULL with an error line
/// naming the function and the reason; a NULL instance name returns NULL;
/// `earlyReturnAllowed` and required intermediate variables are accepted
/// (and ignored: the instance steps as any other); a NULL logger is
/// accepted; two instances of one library are independent.
pub fn instantiate_arguments3<M: Model>(library: &Path) {
    let lib = load3(library);
    let token = std::ffi::CString::new(instantiation_token::<M>()).unwrap();
    let records = Records::default();
    let fail = |what: &str, needles: &[&str], got: Option<Instance3Raw>| {
        assert!(got.is_none(), "{what}: returned an instance");
        let log = take(&records);
        assert!(
            log.iter().any(|r| r.status == Status::Error as i32
                && r.category == "logStatusError"
                && needles.iter().all(|n| r.message.contains(n))),
            "{what}: no error line with {needles:?}:{}",
            show(&log)
        );
    };
    let wrong = c"{00000000-0000-0000-0000-000000000000}";
    fail(
        "a wrong instantiationToken",
        &["fmi3InstantiateCoSimulation", "instantiationToken"],
        raw_instantiate(&lib, &records, Some(c"x"), Some(wrong), false, false, &[]),
    );
    fail(
        "a NULL instantiationToken",
        &["fmi3InstantiateCoSimulation"],
        raw_instantiate(&lib, &records, Some(c"x"), None, false, false, &[]),
    );
    fail(
        "eventModeUsed = true",
        &["fmi3InstantiateCoSimulation", "event"],
        raw_instantiate(&lib, &records, Some(c"x"), Some(&token), true, false, &[]),
    );
    assert!(
        raw_instantiate(&lib, &records, None, Some(&token), false, false, &[]).is_none(),
        "a NULL instanceName returned an instance"
    );
    let _ = take(&records);

    let env = &records as *const Records as *mut c_void;
    let name: *const c_char = c"x".as_ptr();
    // SAFETY: valid strings and logger environment.
    let me = unsafe {
        (lib.api.instantiate_model_exchange)(
            name,
            token.as_ptr(),
            null(),
            false,
            true,
            env,
            Some(record_log3),
        )
    };
    assert!(
        me.is_null(),
        "fmi3InstantiateModelExchange returned an instance"
    );
    fail(
        "fmi3InstantiateModelExchange",
        &["fmi3InstantiateModelExchange"],
        None,
    );
    // SAFETY: as above; NULL clock and preemption callbacks.
    let se = unsafe {
        (lib.api.instantiate_scheduled_execution)(
            name,
            token.as_ptr(),
            null(),
            false,
            true,
            env,
            Some(record_log3),
            None,
            null(),
            null(),
        )
    };
    assert!(
        se.is_null(),
        "fmi3InstantiateScheduledExecution returned an instance"
    );
    fail(
        "fmi3InstantiateScheduledExecution",
        &["fmi3InstantiateScheduledExecution"],
        None,
    );

    // Accepted and ignored: early return, required intermediate variables.
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let reference = reference_run(&lib, &iface, 50, h);
    let required = [iface.output.value_reference];
    let i = raw_instantiate(
        &lib,
        &records,
        Some(c"early"),
        Some(&token),
        false,
        true,
        &required,
    )
    .unwrap_or_else(|| panic!("earlyReturnAllowed refused:{}", show(&take(&records))));
    // SAFETY: a live instance.
    let s = unsafe { (lib.api.enter_initialization_mode)(i.instance, false, 0.0, 0.0, false, 0.0) };
    assert_eq!(st(s), Status::Ok, "{}", show(&take(&records)));
    // SAFETY: a live instance.
    assert_eq!(
        st(unsafe { (lib.api.exit_initialization_mode)(i.instance) }),
        Status::Ok
    );
    for k in 0..50u64 {
        let mut out = [false; 3];
        let mut t = f64::NAN;
        let value = [iface.drive_value(0, k)];
        // SAFETY: live instance, one-element arrays, writable outputs.
        let status = unsafe {
            (lib.api.set_float64)(
                i.instance,
                &iface.drive.value_reference,
                1,
                value.as_ptr(),
                1,
            );
            (lib.api.do_step)(
                i.instance,
                k as f64 * h,
                h,
                true,
                &mut out[0],
                &mut out[1],
                &mut out[2],
                &mut t,
            )
        };
        assert_eq!(st(status), Status::Ok, "step {k}:{}", show(&take(&records)));
        assert!(
            !out[2],
            "earlyReturn at step {k}: early return is never taken"
        );
    }
    let mut value = [f64::NAN];
    // SAFETY: live instance, one-element arrays.
    unsafe { (lib.api.get_float64)(i.instance, &iface.real_outputs[0], 1, value.as_mut_ptr(), 1) };
    assert_eq!(
        value[0].to_bits(),
        reference[49][0],
        "an instance with earlyReturnAllowed and intermediate variables ran differently"
    );
    drop(i);

    // No logger at all: instantiation and a refused call still work.
    // SAFETY: valid strings, no logger.
    let quiet = unsafe {
        (lib.api.instantiate_co_simulation)(
            name,
            token.as_ptr(),
            null(),
            false,
            true,
            false,
            false,
            null(),
            0,
            null_mut(),
            None,
            null(),
        )
    };
    assert!(!quiet.is_null(), "a NULL logMessage callback was refused");
    // SAFETY: a live instance; then freed once.
    unsafe {
        assert_eq!(st((lib.api.exit_initialization_mode)(quiet)), Status::Error);
        (lib.api.free_instance)(quiet);
    }

    let a = instance::<M>(&lib, "a");
    let b = instance::<M>(&lib, "b");
    ok(&a, "set on a", || {
        a.set_float64(&[iface.drive.value_reference], &[0.125])
    });
    assert_ne!(
        get_f64(&b, iface.drive.value_reference).to_bits(),
        0.125f64.to_bits(),
        "setting instance a changed instance b"
    );
}
