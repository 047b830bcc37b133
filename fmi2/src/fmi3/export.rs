//! [`export_fmi3!`]: the 75 FMI 3.0 C symbols of one model.

/// Export the FMI 3.0 co-simulation API for a [`Model`](crate::Model) type,
/// beside [`export_fmi2!`](crate::export_fmi2)'s FMI 2.0 API in the same binary.
///
/// Invoke once in the model crate's `lib.rs`: `fmi2::export_fmi3!(MyModel);`.
/// Every function is a one-line shim into [`crate::fmi3::ffi`] or the
/// version-neutral [`crate::ffi`]. Functions of interface types and
/// capabilities the FMU does not have are exported too (importers resolve
/// the whole header) and refuse with `fmi3Error` and a log line.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        /// FMI 3.0 C API of this model. See the FMI 3.0 standard for each function.
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        pub mod fmi3_api {
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::fmi3::ffi as ffi3;
            use $crate::fmi3::types::*;
            use $crate::state_machine::allowed;
            use $crate::types::Status;
            type M = $model;
            type H = $crate::fmi3::Instance3<$model>;
            const ANY: u8 = ffi3::ANY_STATE;

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                ffi3::VERSION.as_ptr()
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: Instance,
                logging_on: Boolean,
                n: usize,
                categories: *const FmiString,
            ) -> Status {
                unsafe { $crate::ffi::set_debug_logging::<H>(c, logging_on != FALSE, n, categories) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                instance_name: FmiString,
                _token: FmiString,
                _resource_path: FmiString,
                _visible: Boolean,
                _logging_on: Boolean,
                environment: InstanceEnvironment,
                log_message: LogMessageCallback,
            ) -> Instance {
                unsafe {
                    ffi3::instantiate_other::<M>(
                        "fmi3InstantiateModelExchange",
                        "ModelExchange",
                        instance_name,
                        environment,
                        log_message,
                    )
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instance_name: FmiString,
                token: FmiString,
                resource_path: FmiString,
                visible: Boolean,
                logging_on: Boolean,
                event_mode_used: Boolean,
                early_return_allowed: Boolean,
                required_intermediate_variables: *const ValueReference,
                n_required_intermediate_variables: usize,
                environment: InstanceEnvironment,
                log_message: LogMessageCallback,
                intermediate_update: IntermediateUpdateCallback,
            ) -> Instance {
                unsafe {
                    ffi3::instantiate_co_simulation::<M>(
                        instance_name,
                        token,
                        resource_path,
                        visible,
                        logging_on,
                        event_mode_used,
                        early_return_allowed,
                        required_intermediate_variables,
                        n_required_intermediate_variables,
                        environment,
                        log_message,
                        intermediate_update,
                    )
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                instance_name: FmiString,
                _token: FmiString,
                _resource_path: FmiString,
                _visible: Boolean,
                _logging_on: Boolean,
                environment: InstanceEnvironment,
                log_message: LogMessageCallback,
                _clock_update: ClockUpdateCallback,
                _lock_preemption: PreemptionCallback,
                _unlock_preemption: PreemptionCallback,
            ) -> Instance {
                unsafe {
                    ffi3::instantiate_other::<M>(
                        "fmi3InstantiateScheduledExecution",
                        "ScheduledExecution",
                        instance_name,
                        environment,
                        log_message,
                    )
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Instance) {
                unsafe { ffi3::free_instance::<M>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: Instance,
                tolerance_defined: Boolean,
                tolerance: f64,
                start_time: f64,
                stop_time_defined: Boolean,
                stop_time: f64,
            ) -> Status {
                unsafe {
                    ffi3::enter_initialization_mode::<M>(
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
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Instance) -> Status {
                unsafe { $crate::ffi::exit_initialization_mode::<H>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: Instance) -> Status {
                unsafe { $crate::ffi::terminate::<H>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: Instance) -> Status {
                unsafe { $crate::ffi::reset::<H>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(
                c: Instance,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3EnterEventMode", ANY, "hasEventMode=\"false\" in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut f32,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetFloat32", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut f64,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::get_float64::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut i8,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetInt8", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut u8,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetUInt8", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut i16,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetInt16", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut u16,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetUInt16", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut i32,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::get_int32::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut u32,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetUInt32", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut i64,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::get_int64::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut u64,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetUInt64", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *mut Boolean,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::get_boolean::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut FmiString,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetString", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value_sizes: *mut usize,
                _value: *mut Binary,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetBinary", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *mut Clock,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3GetClock", allowed::GET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const f32,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetFloat32", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *const f64,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::set_float64::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const i8,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetInt8", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const u8,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetUInt8", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const i16,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetInt16", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const u16,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetUInt16", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *const i32,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::set_int32::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const u32,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetUInt32", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *const i64,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::set_int64::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const u64,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetUInt64", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                value: *const Boolean,
                n_values: usize,
            ) -> Status {
                unsafe { ffi3::set_boolean::<M>(c, vr, nvr, value, n_values) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const FmiString,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetString", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value_sizes: *const usize,
                _value: *const Binary,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetBinary", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: Instance,
                vr: *const ValueReference,
                nvr: usize,
                _value: *const Clock,
            ) -> Status {
                unsafe { ffi3::no_variables_of_type::<M>(c, "fmi3SetClock", allowed::SET, vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: Instance,
                _vr: ValueReference,
                _n: *mut usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies", ANY, "the FMU does not provide dependency information (no Dependencies in ModelStructure)") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: Instance,
                _dependent: ValueReference,
                _element_indices_of_dependent: *mut usize,
                _independents: *mut ValueReference,
                _element_indices_of_independents: *mut usize,
                _kinds: *mut DependencyKind,
                _n: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetVariableDependencies", ANY, "the FMU does not provide dependency information (no Dependencies in ModelStructure)") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: Instance, state: *mut FmuState) -> Status {
                unsafe { $crate::ffi::get_fmu_state::<H>(c, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Instance, state: FmuState) -> Status {
                unsafe { $crate::ffi::set_fmu_state::<H>(c, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Instance, state: *mut FmuState) -> Status {
                unsafe { $crate::ffi::free_fmu_state::<H>(c, state) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: Instance,
                state: FmuState,
                size: *mut usize,
            ) -> Status {
                unsafe { $crate::ffi::serialized_fmu_state_size::<H>(c, state, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: Instance,
                state: FmuState,
                bytes: *mut Byte,
                size: usize,
            ) -> Status {
                unsafe { $crate::ffi::serialize_fmu_state::<H>(c, state, bytes as *mut c_char, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: Instance,
                bytes: *const Byte,
                size: usize,
                state: *mut FmuState,
            ) -> Status {
                unsafe {
                    $crate::ffi::deserialize_fmu_state::<H>(c, bytes as *const c_char, size, state)
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: Instance,
                _unknowns: *const ValueReference,
                _n_unknowns: usize,
                _knowns: *const ValueReference,
                _n_knowns: usize,
                _seed: *const f64,
                _n_seed: usize,
                _sensitivity: *mut f64,
                _n_sensitivity: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetDirectionalDerivative", ANY, "providesDirectionalDerivatives=\"false\" in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: Instance,
                _unknowns: *const ValueReference,
                _n_unknowns: usize,
                _knowns: *const ValueReference,
                _n_knowns: usize,
                _seed: *const f64,
                _n_seed: usize,
                _sensitivity: *mut f64,
                _n_sensitivity: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetAdjointDerivative", ANY, "providesAdjointDerivatives=\"false\" in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(
                c: Instance,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3EnterConfigurationMode", ANY, "the FMU has no structural parameters to configure") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(
                c: Instance,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3ExitConfigurationMode", ANY, "the FMU has no structural parameters to configure") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _intervals: *mut f64,
                _qualifiers: *mut IntervalQualifier,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetIntervalDecimal", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _counters: *mut u64,
                _resolutions: *mut u64,
                _qualifiers: *mut IntervalQualifier,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetIntervalFraction", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _shifts: *mut f64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetShiftDecimal", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _counters: *mut u64,
                _resolutions: *mut u64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetShiftFraction", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _intervals: *const f64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3SetIntervalDecimal", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _counters: *const u64,
                _resolutions: *const u64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3SetIntervalFraction", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _shifts: *const f64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3SetShiftDecimal", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _counters: *const u64,
                _resolutions: *const u64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3SetShiftFraction", ANY, "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(
                c: Instance,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", ANY, "providesEvaluateDiscreteStates=\"false\" in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: Instance,
                _discrete_states_need_update: *mut Boolean,
                _terminate_simulation: *mut Boolean,
                _nominals_changed: *mut Boolean,
                _values_changed: *mut Boolean,
                _next_event_time_defined: *mut Boolean,
                _next_event_time: *mut f64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3UpdateDiscreteStates", ANY, "hasEventMode=\"false\" in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(
                c: Instance,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3EnterContinuousTimeMode", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: Instance,
                _no_set_fmu_state_prior: Boolean,
                _enter_event_mode: *mut Boolean,
                _terminate_simulation: *mut Boolean,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3CompletedIntegratorStep", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(
                c: Instance,
                _time: f64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3SetTime", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: Instance,
                _x: *const f64,
                _n: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3SetContinuousStates", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: Instance,
                _dx: *mut f64,
                _n: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetContinuousStateDerivatives", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: Instance,
                _indicators: *mut f64,
                _n: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetEventIndicators", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: Instance,
                _x: *mut f64,
                _n: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetContinuousStates", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: Instance,
                _nominals: *mut f64,
                _n: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetNominalsOfContinuousStates", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: Instance,
                _n: *mut usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetNumberOfEventIndicators", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: Instance,
                _n: *mut usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetNumberOfContinuousStates", ANY, "a model-exchange function; this is a co-simulation FMU") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(
                c: Instance,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3EnterStepMode", ANY, "hasEventMode=\"false\": there is no Event Mode to leave") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: Instance,
                _vr: *const ValueReference,
                _nvr: usize,
                _orders: *const i32,
                _values: *mut f64,
                _n_values: usize,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3GetOutputDerivatives", ANY, "maxOutputDerivativeOrder=\"0\" in modelDescription.xml") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: Instance,
                current_communication_point: f64,
                communication_step_size: f64,
                no_set_fmu_state_prior: Boolean,
                event_handling_needed: *mut Boolean,
                terminate_simulation: *mut Boolean,
                early_return: *mut Boolean,
                last_successful_time: *mut f64,
            ) -> Status {
                unsafe {
                    ffi3::do_step::<M>(
                        c,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior,
                        event_handling_needed,
                        terminate_simulation,
                        early_return,
                        last_successful_time,
                    )
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: Instance,
                _clock: ValueReference,
                _activation_time: f64,
            ) -> Status {
                unsafe { ffi3::unsupported::<M>(c, "fmi3ActivateModelPartition", ANY, "a scheduled-execution function; this is a co-simulation FMU") }
            }
        }
    };
}

/// Names of the 75 exported FMI 3.0 symbols, for tests that check the dynamic symbol table.
pub const EXPORTED_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3EnterEventMode",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];
