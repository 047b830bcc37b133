//! The C boundary: every FMI entry point null-checks its pointers, turns
//! them into slices, catches panics and calls a safe [`Instance`] method.
//! This module and the [`export_fmi2!`](crate::export_fmi2) macro are the only
//! `unsafe` code of an FMU.

use crate::instance::{Api, Instance};
use crate::logger::Logger;
use crate::model::Model;
use crate::state_machine::allowed;
use crate::types::*;
use std::any::Any;
use std::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// `fmi2GetTypesPlatform`.
pub const TYPES_PLATFORM: &CStr = c"default";
/// `fmi2GetVersion`.
pub const VERSION: &CStr = c"2.0";

fn panic_text(payload: &(dyn Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("unknown panic")
}

/// What the C boundary holds behind an instance pointer: the FMI 2.0 layer
/// hands out an [`Instance`] itself, the FMI 3.0 layer a wrapper around one.
/// The calls that are the same in both versions are written once against this.
pub trait Handle {
    type Model: Model;
    fn core(&mut self) -> &mut Instance<Self::Model>;
}

impl<M: Model> Handle for Instance<M> {
    type Model = M;
    fn core(&mut self) -> &mut Instance<M> {
        self
    }
}

/// Run `body` on the instance behind `c`, catching panics. A NULL instance
/// cannot be logged (there is no logger) and returns `on_failure`. `function`
/// picks the C name for the panic's log line from the instance's version.
///
/// # Safety
/// `c` is NULL or a live instance of type `H` created by this library.
pub unsafe fn with_instance<H: Handle, R>(
    c: *mut std::ffi::c_void,
    function: impl FnOnce(&Api) -> &'static str,
    on_failure: R,
    body: impl FnOnce(&mut H) -> R,
) -> R {
    if c.is_null() {
        return on_failure;
    }
    // SAFETY: a non-NULL pointer is one that this layer's instantiate returned.
    let handle = unsafe { &mut *(c as *mut H) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *handle))) {
        Ok(result) => result,
        Err(payload) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                let instance = handle.core();
                instance.enter_error_state();
                let (function, reset) = (function(instance.api()), instance.api().reset);
                instance.logger.error(format_args!(
                    "{function}: internal error ({}); the instance is in the Error state \
                     ({reset} to recover)",
                    panic_text(&*payload)
                ));
            }));
            on_failure
        }
    }
}

/// A slice from a C array, or `None` if the pointer cannot be one (NULL with
/// `n > 0`, misaligned, or a length no allocation can have).
///
/// # Safety
/// A non-NULL `ptr` points to `n` elements owned by the importer.
pub unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if ptr.is_null() || !ptr.is_aligned() || n > isize::MAX as usize / size_of::<T>().max(1) {
        return None;
    }
    // SAFETY: non-NULL, aligned, bounded length; the importer owns n elements.
    Some(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// # Safety
/// As [`slice`], and the importer gave exclusive use of the array.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if ptr.is_null() || !ptr.is_aligned() || n > isize::MAX as usize / size_of::<T>().max(1) {
        return None;
    }
    // SAFETY: as in `slice`, and the importer gave us exclusive use of the array.
    Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// # Safety
/// A non-NULL `ptr` is a NUL-terminated string.
pub unsafe fn c_str<'a>(ptr: *const c_char) -> Option<&'a CStr> {
    // SAFETY: FMI strings are NUL-terminated.
    (!ptr.is_null()).then(|| unsafe { CStr::from_ptr(ptr) })
}

pub fn null_arrays<M: Model>(instance: &mut Instance<M>, function: &str, nvr: usize) -> Status {
    instance.logger.error(format_args!(
        "{function}: vr or value array is NULL or invalid (nvr = {nvr})"
    ));
    Status::Error
}

/// # Safety
/// The arguments of `fmi2Instantiate`: NUL-terminated strings or NULL, and a
/// `functions` pointer that is NULL or points to a `fmi2CallbackFunctions`.
pub unsafe fn instantiate<M: Model>(
    instance_name: FmiString,
    fmu_type: c_int,
    guid: FmiString,
    resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: checked for NULL; the importer owns the struct during the call.
        let callbacks = (!functions.is_null()).then(|| unsafe { *functions });
        let (logger_fn, env) = callbacks.map_or((None, std::ptr::null_mut()), |f| {
            (f.logger, f.component_environment)
        });
        let Some(name) = (unsafe { c_str(instance_name) }) else {
            let mut logger = Logger::new(logger_fn, env, c"?".into(), true);
            logger.error(format_args!("fmi2Instantiate: instanceName is NULL"));
            return std::ptr::null_mut();
        };
        let logger = Logger::new(logger_fn, env, name.to_owned(), logging_on != FALSE);
        let guid = unsafe { c_str(guid) }.map(|g| g.to_string_lossy().into_owned());
        let resources =
            unsafe { c_str(resource_location) }.map(|r| r.to_string_lossy().into_owned());
        match Instance::<M>::instantiate(guid.as_deref(), fmu_type, resources, logger) {
            Some(instance) => Box::into_raw(Box::new(instance)) as Component,
            None => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or an instance from `fmi2Instantiate` that is not used afterwards.
pub unsafe fn free_instance<M: Model>(c: Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the component was created by Box::into_raw in `instantiate`.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }));
}

/// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`.
///
/// # Safety
/// `c` is NULL or a live `H`; `categories` is NULL or an array of `n`
/// NUL-terminated strings.
pub unsafe fn set_debug_logging<H: Handle>(
    c: *mut std::ffi::c_void,
    logging_on: bool,
    n: usize,
    categories: *const FmiString,
) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.set_debug_logging,
            Status::Error,
            |handle| {
                let inst = handle.core();
                let f = inst.api().set_debug_logging;
                let Some(pointers) = slice(categories, n) else {
                    inst.logger.error(format_args!(
                        "{f}: categories array is NULL or invalid (nCategories = {n})"
                    ));
                    return Status::Error;
                };
                let mut names: Vec<&str> = Vec::with_capacity(n);
                for &p in pointers {
                    match c_str(p).map(|s| s.to_str()) {
                        Some(Ok(s)) => names.push(s),
                        _ => {
                            inst.logger
                                .error(format_args!("{f}: a category name is NULL or not UTF-8"));
                            return Status::Error;
                        }
                    }
                }
                inst.set_debug_logging(logging_on, &names)
            },
        )
    }
}

/// # Safety
/// `c` is NULL or a live instance.
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    tolerance_defined: Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Boolean,
    stop_time: f64,
) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| "fmi2SetupExperiment",
            Status::Error,
            |inst| {
                inst.setup_experiment(
                    (tolerance_defined != FALSE).then_some(tolerance),
                    start_time,
                    (stop_time_defined != FALSE).then_some(stop_time),
                )
            },
        )
    }
}

/// Entry points that take only the instance, the same in both versions.
macro_rules! simple_call {
    ($(#[$doc:meta])* $fn_name:ident, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        /// `c` is NULL or a live `H`.
        pub unsafe fn $fn_name<H: Handle>(c: *mut std::ffi::c_void) -> Status {
            unsafe {
                with_instance::<H, _>(c, |api| api.$method, Status::Error, |h| {
                    h.core().$method()
                })
            }
        }
    };
}

simple_call!(
    /// `fmi2EnterInitializationMode` (FMI 3.0 passes the experiment along).
    enter_initialization_mode,
    enter_initialization_mode
);
simple_call!(
    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode`.
    exit_initialization_mode,
    exit_initialization_mode
);
simple_call!(
    /// `fmi2Terminate` / `fmi3Terminate`.
    terminate,
    terminate
);
simple_call!(
    /// `fmi2Reset` / `fmi3Reset`.
    reset,
    reset
);

/// Getter entry points: (vr[], nvr, value[]).
macro_rules! get_call {
    ($fn_name:ident, $c_name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` and `value` are NULL or arrays of `nvr` elements.
        pub unsafe fn $fn_name<M: Model>(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> Status {
            unsafe {
                with_instance::<Instance<M>, _>(
                    c,
                    move |_| $c_name,
                    Status::Error,
                    |inst| match (slice(vr, nvr), slice_mut(value, nvr)) {
                        (Some(vrs), Some(out)) => inst.$method(vrs, out),
                        _ => null_arrays(inst, $c_name, nvr),
                    },
                )
            }
        }
    };
}

/// Setter entry points: (vr[], nvr, value[]).
macro_rules! set_call {
    ($fn_name:ident, $c_name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` and `value` are NULL or arrays of `nvr` elements.
        pub unsafe fn $fn_name<M: Model>(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> Status {
            unsafe {
                with_instance::<Instance<M>, _>(
                    c,
                    move |_| $c_name,
                    Status::Error,
                    |inst| match (slice(vr, nvr), slice(value, nvr)) {
                        (Some(vrs), Some(values)) => inst.$method(vrs, values),
                        _ => null_arrays(inst, $c_name, nvr),
                    },
                )
            }
        }
    };
}

get_call!(get_real, "fmi2GetReal", f64, get_real);
get_call!(get_integer, "fmi2GetInteger", c_int, get_integer);
get_call!(get_boolean, "fmi2GetBoolean", Boolean, get_boolean);
set_call!(set_real, "fmi2SetReal", f64, set_real);
set_call!(set_integer, "fmi2SetInteger", c_int, set_integer);
set_call!(set_boolean, "fmi2SetBoolean", Boolean, set_boolean);

/// # Safety
/// `vr` and `value` are NULL or arrays of `nvr` elements.
pub unsafe fn get_string<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut FmiString,
) -> Status {
    const F: &str = "fmi2GetString";
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| F,
            Status::Error,
            |inst| match (slice(vr, nvr), slice_mut(value, nvr)) {
                (Some(vrs), Some(_)) => inst.get_or_set_string(F, vrs, allowed::GET),
                _ => null_arrays(inst, F, nvr),
            },
        )
    }
}

/// # Safety
/// `vr` and `value` are NULL or arrays of `nvr` elements.
pub unsafe fn set_string<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const FmiString,
) -> Status {
    const F: &str = "fmi2SetString";
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| F,
            Status::Error,
            |inst| match (slice(vr, nvr), slice(value, nvr)) {
                (Some(vrs), Some(_)) => inst.get_or_set_string(F, vrs, allowed::SET),
                _ => null_arrays(inst, F, nvr),
            },
        )
    }
}

/// # Safety
/// `state` is NULL or points to a writable `fmi2FMUstate`.
pub unsafe fn get_fmu_state<H: Handle>(c: *mut std::ffi::c_void, state: *mut FmuState) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.get_fmu_state,
            Status::Error,
            |handle| {
                let inst = handle.core();
                let f = inst.api().get_fmu_state;
                if state.is_null() || !state.is_aligned() {
                    inst.logger
                        .error(format_args!("{f}: FMUstate pointer is NULL"));
                    return Status::Error;
                }
                match inst.get_fmu_state(*state as usize) {
                    Ok(handle) => {
                        *state = handle as FmuState;
                        Status::Ok
                    }
                    Err(status) => status,
                }
            },
        )
    }
}

/// # Safety
/// `c` is NULL or a live instance; `state` is only compared, never dereferenced.
pub unsafe fn set_fmu_state<H: Handle>(c: *mut std::ffi::c_void, state: FmuState) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.set_fmu_state,
            Status::Error,
            |handle| handle.core().set_fmu_state(state as usize),
        )
    }
}

/// # Safety
/// `state` is NULL or points to a writable `fmi2FMUstate`.
pub unsafe fn free_fmu_state<H: Handle>(c: *mut std::ffi::c_void, state: *mut FmuState) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.free_fmu_state,
            Status::Error,
            |handle| {
                let inst = handle.core();
                if state.is_null() || !state.is_aligned() {
                    return Status::Ok; // nothing to free
                }
                let status = inst.free_fmu_state(*state as usize);
                if status == Status::Ok {
                    *state = std::ptr::null_mut();
                }
                status
            },
        )
    }
}

/// # Safety
/// `size` is NULL or points to a writable `size_t`.
pub unsafe fn serialized_fmu_state_size<H: Handle>(
    c: *mut std::ffi::c_void,
    state: FmuState,
    size: *mut usize,
) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.serialized_size,
            Status::Error,
            |handle| {
                let inst = handle.core();
                let f = inst.api().serialized_size;
                if size.is_null() || !size.is_aligned() {
                    inst.logger.error(format_args!("{f}: size pointer is NULL"));
                    return Status::Error;
                }
                match inst.serialized_size(state as usize) {
                    Ok(n) => {
                        *size = n;
                        Status::Ok
                    }
                    Err(status) => status,
                }
            },
        )
    }
}

/// # Safety
/// `bytes` is NULL or an array of `size` bytes.
pub unsafe fn serialize_fmu_state<H: Handle>(
    c: *mut std::ffi::c_void,
    state: FmuState,
    bytes: *mut Byte,
    size: usize,
) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.serialize,
            Status::Error,
            |handle| {
                let inst = handle.core();
                let f = inst.api().serialize;
                match slice_mut(bytes as *mut u8, size) {
                    Some(out) if !bytes.is_null() => inst.serialize(state as usize, out),
                    _ => {
                        inst.logger
                            .error(format_args!("{f}: serializedState is NULL (size = {size})"));
                        Status::Error
                    }
                }
            },
        )
    }
}

/// # Safety
/// `bytes` is NULL or an array of `size` bytes; `state` is NULL or writable.
pub unsafe fn deserialize_fmu_state<H: Handle>(
    c: *mut std::ffi::c_void,
    bytes: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    unsafe {
        with_instance::<H, _>(
            c,
            |api| api.deserialize,
            Status::Error,
            |handle| {
                let inst = handle.core();
                let f = inst.api().deserialize;
                if state.is_null() || !state.is_aligned() {
                    inst.logger
                        .error(format_args!("{f}: FMUstate pointer is NULL"));
                    return Status::Error;
                }
                let Some(blob) = slice(bytes as *const u8, size) else {
                    inst.logger
                        .error(format_args!("{f}: serializedState is NULL (size = {size})"));
                    return Status::Error;
                };
                match inst.deserialize(blob, *state as usize) {
                    Ok(handle) => {
                        *state = handle as FmuState;
                        Status::Ok
                    }
                    Err(status) => status,
                }
            },
        )
    }
}

/// # Safety
/// `c` is NULL or a live instance; the arrays are not touched.
pub unsafe fn unsupported<M: Model>(
    c: Component,
    function: &'static str,
    mask: u8,
    capability: &'static str,
) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| function,
            Status::Error,
            |inst| inst.unsupported(function, mask, capability),
        )
    }
}

/// # Safety
/// `c` is NULL or a live instance.
pub unsafe fn do_step<M: Model>(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| "fmi2DoStep",
            Status::Error,
            |inst| inst.do_step(current_communication_point, communication_step_size),
        )
    }
}

/// # Safety
/// `c` is NULL or a live instance.
pub unsafe fn cancel_step<M: Model>(c: Component) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| "fmi2CancelStep",
            Status::Error,
            |inst| {
                inst.unsupported(
                    "fmi2CancelStep",
                    allowed::CANCEL_STEP,
                    "no step runs asynchronously",
                )
            },
        )
    }
}

/// # Safety
/// `value` is NULL or writable.
pub unsafe fn get_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| "fmi2GetStatus",
            Status::Error,
            |inst| {
                let _ = value;
                inst.get_status(kind)
            },
        )
    }
}

/// Shared body of the typed status getters.
unsafe fn write_status<M: Model, T>(
    c: Component,
    function: &'static str,
    value: *mut T,
    query: impl FnOnce(&mut Instance<M>) -> Result<T, Status>,
) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| function,
            Status::Error,
            |inst| {
                if value.is_null() || !value.is_aligned() {
                    inst.logger
                        .error(format_args!("{function}: value pointer is NULL"));
                    return Status::Error;
                }
                match query(inst) {
                    Ok(v) => {
                        *value = v;
                        Status::Ok
                    }
                    Err(status) => status,
                }
            },
        )
    }
}

/// # Safety
/// `value` is NULL or writable.
pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> Status {
    unsafe { write_status::<M, _>(c, "fmi2GetRealStatus", value, |i| i.get_real_status(kind)) }
}

/// # Safety
/// `value` is NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(
    c: Component,
    kind: c_int,
    value: *mut Boolean,
) -> Status {
    unsafe {
        write_status::<M, _>(c, "fmi2GetBooleanStatus", value, |i| {
            i.get_boolean_status(kind).map(|b| b as Boolean)
        })
    }
}

/// # Safety
/// `c` is NULL or a live instance; `value` is not touched.
pub unsafe fn get_unavailable_status<M: Model>(
    c: Component,
    function: &'static str,
    kind: c_int,
) -> Status {
    unsafe {
        with_instance::<Instance<M>, _>(
            c,
            move |_| function,
            Status::Error,
            |inst| inst.get_unavailable_status(function, kind),
        )
    }
}
