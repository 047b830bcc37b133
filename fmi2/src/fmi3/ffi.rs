//! The FMI 3.0 C boundary: instantiation, the calls whose arguments differ
//! from FMI 2.0 (typed value access with `nValues`, `fmi3DoStep`'s outputs,
//! `fmi3EnterInitializationMode`'s experiment), and the refusal of every
//! capability the description declares absent. The calls that are the same
//! in both versions are [`crate::ffi`]'s, on an [`Instance3`].

use super::instance::{Instance3, FMI3};
use super::types::*;
use crate::ffi::{c_str, null_arrays, slice, slice_mut, with_instance};
use crate::instance::Instance as Core;
use crate::logger::Logger;
use crate::model::Model;
use crate::state_machine::allowed;
use crate::types::Status;
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// `fmi3GetVersion`.
pub const VERSION: &CStr = c"3.0";

/// The instance name for the logger, or `None` (logged) if it is NULL.
unsafe fn instance_name(
    function: &str,
    name: FmiString,
    environment: InstanceEnvironment,
    log_message: LogMessageCallback,
) -> Option<CString> {
    match unsafe { c_str(name) } {
        Some(name) => Some(name.to_owned()),
        None => {
            let mut logger = Logger::new_fmi3(log_message, environment, c"?".into(), true);
            logger.error(format_args!("{function}: instanceName is NULL"));
            None
        }
    }
}

/// `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// Strings are NUL-terminated or NULL; `log_message` has the FMI 3.0 signature.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name_ptr: FmiString,
    instantiation_token: FmiString,
    resource_path: FmiString,
    _visible: Boolean,
    logging_on: Boolean,
    event_mode_used: Boolean,
    _early_return_allowed: Boolean,
    _required_intermediate_variables: *const ValueReference,
    _n_required_intermediate_variables: usize,
    environment: InstanceEnvironment,
    log_message: LogMessageCallback,
    _intermediate_update: IntermediateUpdateCallback,
) -> Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    let result = catch_unwind(AssertUnwindSafe(|| {
        let Some(name) = (unsafe { instance_name(F, instance_name_ptr, environment, log_message) })
        else {
            return std::ptr::null_mut();
        };
        let mut logger = Logger::new_fmi3(log_message, environment, name, logging_on != FALSE);
        let token = unsafe { c_str(instantiation_token) }.map(|t| t.to_string_lossy());
        if token.as_deref() != Some(M::INSTANTIATION_TOKEN) {
            logger.error(format_args!(
                "{F}: instantiationToken = {} does not match {}'s token {}; the \
                 modelDescription.xml and the binary are from different builds",
                token.as_deref().unwrap_or("NULL"),
                M::MODEL_IDENTIFIER,
                M::INSTANTIATION_TOKEN
            ));
            return std::ptr::null_mut();
        }
        if event_mode_used != FALSE {
            logger.error(format_args!(
                "{F}: eventModeUsed = true is not supported (hasEventMode=\"false\" in \
                 modelDescription.xml)"
            ));
            return std::ptr::null_mut();
        }
        let resources = unsafe { c_str(resource_path) }.map(|r| r.to_string_lossy().into_owned());
        let core = Core::<M>::new(&FMI3, resources, logger);
        Box::into_raw(Box::new(Instance3::new(core))) as Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateScheduledExecution`:
/// interface types this FMU does not have. Logs and returns NULL.
///
/// # Safety
/// As [`instantiate_co_simulation`].
pub unsafe fn instantiate_other<M: Model>(
    function: &str,
    interface: &str,
    instance_name_ptr: FmiString,
    environment: InstanceEnvironment,
    log_message: LogMessageCallback,
) -> Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(name) =
            unsafe { instance_name(function, instance_name_ptr, environment, log_message) }
        {
            Logger::new_fmi3(log_message, environment, name, true).error(format_args!(
                "{function}: {} is a co-simulation FMU; its modelDescription.xml has no \
                 <{interface}> element",
                M::MODEL_IDENTIFIER
            ));
        }
    }));
    std::ptr::null_mut()
}

/// # Safety
/// `c` is NULL or an instance from `fmi3InstantiateCoSimulation` that is not used afterwards.
pub unsafe fn free_instance<M: Model>(c: Instance) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in `instantiate_co_simulation`.
        drop(unsafe { Box::from_raw(c as *mut Instance3<M>) });
    }));
}

/// # Safety
/// `c` is NULL or a live instance.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Instance,
    tolerance_defined: Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Boolean,
    stop_time: f64,
) -> Status {
    unsafe {
        with_instance::<Instance3<M>, _>(
            c,
            |api| api.enter_initialization_mode,
            Status::Error,
            |inst| {
                inst.enter_initialization_mode(
                    (tolerance_defined != FALSE).then_some(tolerance),
                    start_time,
                    (stop_time_defined != FALSE).then_some(stop_time),
                )
            },
        )
    }
}

/// Typed getters: (vr[], nvr, value[], nValues).
macro_rules! get_call {
    ($fn_name:ident, $c_name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` is NULL or an array of `nvr` references, `value` of `n_values` elements.
        pub unsafe fn $fn_name<M: Model>(
            c: Instance,
            vr: *const ValueReference,
            nvr: usize,
            value: *mut $t,
            n_values: usize,
        ) -> Status {
            unsafe {
                with_instance::<Instance3<M>, _>(
                    c,
                    |_| $c_name,
                    Status::Error,
                    |inst| match (slice(vr, nvr), slice_mut(value, n_values)) {
                        (Some(vrs), Some(out)) => inst.$method(vrs, out),
                        _ => null_arrays(crate::ffi::Handle::core(inst), $c_name, nvr),
                    },
                )
            }
        }
    };
}

/// Typed setters: (vr[], nvr, value[], nValues).
macro_rules! set_call {
    ($fn_name:ident, $c_name:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `vr` is NULL or an array of `nvr` references, `value` of `n_values` elements.
        pub unsafe fn $fn_name<M: Model>(
            c: Instance,
            vr: *const ValueReference,
            nvr: usize,
            value: *const $t,
            n_values: usize,
        ) -> Status {
            unsafe {
                with_instance::<Instance3<M>, _>(
                    c,
                    |_| $c_name,
                    Status::Error,
                    |inst| match (slice(vr, nvr), slice(value, n_values)) {
                        (Some(vrs), Some(values)) => inst.$method(vrs, values),
                        _ => null_arrays(crate::ffi::Handle::core(inst), $c_name, nvr),
                    },
                )
            }
        }
    };
}

get_call!(get_float64, "fmi3GetFloat64", f64, get_float64);
get_call!(get_int32, "fmi3GetInt32", i32, get_int32);
get_call!(get_int64, "fmi3GetInt64", i64, get_int64);
get_call!(get_boolean, "fmi3GetBoolean", Boolean, get_boolean);
set_call!(set_float64, "fmi3SetFloat64", f64, set_float64);
set_call!(set_int32, "fmi3SetInt32", i32, set_int32);
set_call!(set_int64, "fmi3SetInt64", i64, set_int64);
set_call!(set_boolean, "fmi3SetBoolean", Boolean, set_boolean);

/// Getters and setters of the types that no variable has (Float32, the
/// 8/16-bit and unsigned integers, String, Binary, Clock): the value array
/// is never touched.
///
/// # Safety
/// `vr` is NULL or an array of `nvr` references.
pub unsafe fn no_variables_of_type<M: Model>(
    c: Instance,
    function: &'static str,
    mask: u8,
    vr: *const ValueReference,
    nvr: usize,
) -> Status {
    unsafe {
        with_instance::<Instance3<M>, _>(
            c,
            move |_| function,
            Status::Error,
            |inst| match slice(vr, nvr) {
                Some(vrs) => inst.no_variables_of_type(function, vrs, mask),
                None => null_arrays(crate::ffi::Handle::core(inst), function, nvr),
            },
        )
    }
}

/// `fmi3DoStep`. The four outputs are written whenever the pointers are
/// valid, also after a refused step (`lastSuccessfulTime` then is the
/// unchanged FMU time).
///
/// # Safety
/// The output pointers are NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Boolean,
    event_handling_needed: *mut Boolean,
    terminate_simulation: *mut Boolean,
    early_return: *mut Boolean,
    last_successful_time: *mut f64,
) -> Status {
    const F: &str = "fmi3DoStep";
    unsafe {
        with_instance::<Instance3<M>, _>(
            c,
            |_| F,
            Status::Error,
            |inst| {
                let outputs_valid = [event_handling_needed, terminate_simulation, early_return]
                    .iter()
                    .all(|p| !p.is_null())
                    && !last_successful_time.is_null()
                    && last_successful_time.is_aligned();
                if !outputs_valid {
                    crate::ffi::Handle::core(inst).logger.error(format_args!(
                        "{F}: an output pointer (eventHandlingNeeded, terminateSimulation, \
                     earlyReturn or lastSuccessfulTime) is NULL or misaligned; no step taken"
                    ));
                    return Status::Error;
                }
                let (status, terminate) =
                    inst.do_step(current_communication_point, communication_step_size);
                *event_handling_needed = FALSE;
                *terminate_simulation = if terminate { TRUE } else { FALSE };
                *early_return = FALSE;
                *last_successful_time = inst.time();
                status
            },
        )
    }
}

/// # Safety
/// `c` is NULL or a live instance; the arguments are not touched.
pub unsafe fn unsupported<M: Model>(
    c: Instance,
    function: &'static str,
    mask: u8,
    capability: &'static str,
) -> Status {
    unsafe {
        with_instance::<Instance3<M>, _>(
            c,
            move |_| function,
            Status::Error,
            |inst| inst.unsupported(function, mask, capability),
        )
    }
}

/// Where the calls of capabilities this FMU does not have are refused with
/// their capability message rather than "illegal call sequence": every state
/// an instance can be in.
pub const ANY_STATE: u8 = allowed::RESET;
