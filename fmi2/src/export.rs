//! [`export_fmi2!`]: the 34 FMI 2.0 common and co-simulation C symbols of one model.

/// Export the FMI 2.0 co-simulation API for a [`Model`](crate::Model) type.
///
/// Invoke once in the model crate's `lib.rs`: `fmi2::export_fmi2!(MyModel);`.
/// Every function is a one-line shim into [`crate::ffi`]; nothing else is exported.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// FMI 2.0 C API of this model. See the FMI 2.0.4 standard for each function.
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_api {
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::ffi;
            use $crate::types::*;
            type M = $model;
            type H = $crate::Instance<$model>;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::TYPES_PLATFORM.as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::VERSION.as_ptr()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Component,
                logging_on: Boolean,
                n: usize,
                categories: *const FmiString,
            ) -> Status {
                unsafe { ffi::set_debug_logging::<H>(c, logging_on != FALSE, n, categories) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                instance_name: FmiString,
                fmu_type: c_int,
                guid: FmiString,
                resource_location: FmiString,
                functions: *const CallbackFunctions,
                visible: Boolean,
                logging_on: Boolean,
            ) -> Component {
                unsafe {
                    ffi::instantiate::<M>(
                        instance_name,
                        fmu_type,
                        guid,
                        resource_location,
                        functions,
                        visible,
                        logging_on,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Component,
                tolerance_defined: Boolean,
                tolerance: f64,
                start_time: f64,
                stop_time_defined: Boolean,
                stop_time: f64,
            ) -> Status {
                unsafe {
                    ffi::setup_experiment::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start_time,
                        stop_time_defined,
                        stop_time,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
                unsafe { ffi::enter_initialization_mode::<H>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
                unsafe { ffi::exit_initialization_mode::<H>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
                unsafe { ffi::terminate::<H>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
                unsafe { ffi::reset::<H>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut f64,
            ) -> Status {
                unsafe { ffi::get_real::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut c_int,
            ) -> Status {
                unsafe { ffi::get_integer::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut Boolean,
            ) -> Status {
                unsafe { ffi::get_boolean::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut FmiString,
            ) -> Status {
                unsafe { ffi::get_string::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *const f64,
            ) -> Status {
                unsafe { ffi::set_real::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *const c_int,
            ) -> Status {
                unsafe { ffi::set_integer::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *const Boolean,
            ) -> Status {
                unsafe { ffi::set_boolean::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: Component,
                vr: *const ValueReference,
                nvr: usize,
                value: *const FmiString,
            ) -> Status {
                unsafe { ffi::set_string::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status {
                unsafe { ffi::get_fmu_state::<H>(c, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status {
                unsafe { ffi::set_fmu_state::<H>(c, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: Component,
                state: *mut FmuState,
            ) -> Status {
                unsafe { ffi::free_fmu_state::<H>(c, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Component,
                state: FmuState,
                size: *mut usize,
            ) -> Status {
                unsafe { ffi::serialized_fmu_state_size::<H>(c, state, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Component,
                state: FmuState,
                bytes: *mut Byte,
                size: usize,
            ) -> Status {
                unsafe { ffi::serialize_fmu_state::<H>(c, state, bytes, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Component,
                bytes: *const Byte,
                size: usize,
                state: *mut FmuState,
            ) -> Status {
                unsafe { ffi::deserialize_fmu_state::<H>(c, bytes, size, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Component,
                _unknown: *const ValueReference,
                _n_unknown: usize,
                _known: *const ValueReference,
                _n_known: usize,
                _dv_known: *const f64,
                _dv_unknown: *mut f64,
            ) -> Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        $crate::state_machine::allowed::DIRECTIONAL_DERIVATIVE,
                        "providesDirectionalDerivative=\"false\" in modelDescription.xml",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Component,
                _vr: *const ValueReference,
                _nvr: usize,
                _order: *const c_int,
                _value: *const f64,
            ) -> Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        $crate::state_machine::allowed::INPUT_DERIVATIVES,
                        "canInterpolateInputs=\"false\" in modelDescription.xml",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Component,
                _vr: *const ValueReference,
                _nvr: usize,
                _order: *const c_int,
                _value: *mut f64,
            ) -> Status {
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        $crate::state_machine::allowed::OUTPUT_DERIVATIVES,
                        "maxOutputDerivativeOrder=\"0\" in modelDescription.xml",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Component,
                current_communication_point: f64,
                communication_step_size: f64,
                no_set_fmu_state_prior: Boolean,
            ) -> Status {
                unsafe {
                    ffi::do_step::<M>(
                        c,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
                unsafe { ffi::cancel_step::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Component,
                kind: c_int,
                value: *mut c_int,
            ) -> Status {
                unsafe { ffi::get_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: Component,
                kind: c_int,
                value: *mut f64,
            ) -> Status {
                unsafe { ffi::get_real_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Component,
                kind: c_int,
                _value: *mut c_int,
            ) -> Status {
                unsafe { ffi::get_unavailable_status::<M>(c, "fmi2GetIntegerStatus", kind) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Component,
                kind: c_int,
                value: *mut Boolean,
            ) -> Status {
                unsafe { ffi::get_boolean_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Component,
                kind: c_int,
                _value: *mut FmiString,
            ) -> Status {
                unsafe { ffi::get_unavailable_status::<M>(c, "fmi2GetStringStatus", kind) }
            }
        }
    };
}

/// Names of the 34 exported symbols, for tests that check `nm -D`.
pub const EXPORTED_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];
