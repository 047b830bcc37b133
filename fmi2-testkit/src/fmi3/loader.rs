//! Load a built FMU binary through its 75 FMI 3.0 C symbols, exactly as an
//! FMI 3.0 importer does: a typed function table ([`Api3`]), a logger that
//! records every line, and an owned co-simulation instance ([`Instance3`]).
//!
//! The table is written from `fmi3FunctionTypes.h` of the standard, not
//! from the FMU's own declarations, so that a signature the FMU got wrong
//! shows up as a failing check rather than agreeing with itself.

use crate::loader::LogRecord;
use fmi2::types::Status;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

/// `fmi3Instance`.
pub type Inst = *mut c_void;
/// `fmi3FMUState`.
pub type State3 = *mut c_void;
type Vrs = *const u32;
/// `fmi3LogMessageCallback`.
pub type LogMessage = unsafe extern "C" fn(*mut c_void, i32, *const c_char, *const c_char);
type Clock = unsafe extern "C" fn(*mut c_void);

/// One table row per function: field, C name, signature. Defines [`Api3`],
/// its resolver and [`FMI3_FUNCTIONS`] from the same list, so the names that
/// are checked and the names that are called cannot drift apart.
macro_rules! api3 {
    ($($field:ident: $name:literal => $ty:ty;)*) => {
        /// Every FMI 3.0 function, resolved from a library.
        #[allow(clippy::type_complexity)]
        pub struct Api3 {
            $(pub $field: $ty,)*
        }

        /// The 75 functions of `fmi3Functions.h`.
        pub const FMI3_FUNCTIONS: &[&str] = &[$($name),*];

        impl Api3 {
            fn resolve(library: &libloading::Library, path: &Path) -> Result<Api3, String> {
                Ok(Api3 {
                    $(
                        // SAFETY: the symbol has the FMI 3.0 signature of this row.
                        $field: *unsafe { library.get::<$ty>(concat!($name, "\0").as_bytes()) }
                            .map_err(|e| format!("{}: {}: {e}", path.display(), $name))?,
                    )*
                })
            }
        }
    };
}

api3! {
    get_version: "fmi3GetVersion" => unsafe extern "C" fn() -> *const c_char;
    set_debug_logging: "fmi3SetDebugLogging" => unsafe extern "C" fn(Inst, bool, usize, *const *const c_char) -> i32;
    instantiate_model_exchange: "fmi3InstantiateModelExchange" => unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, bool, bool, *mut c_void, Option<LogMessage>) -> Inst;
    instantiate_co_simulation: "fmi3InstantiateCoSimulation" => unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool, Vrs, usize, *mut c_void, Option<LogMessage>, *const c_void) -> Inst;
    instantiate_scheduled_execution: "fmi3InstantiateScheduledExecution" => unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, bool, bool, *mut c_void, Option<LogMessage>, Option<Clock>, *const c_void, *const c_void) -> Inst;
    free_instance: "fmi3FreeInstance" => unsafe extern "C" fn(Inst);
    enter_initialization_mode: "fmi3EnterInitializationMode" => unsafe extern "C" fn(Inst, bool, f64, f64, bool, f64) -> i32;
    exit_initialization_mode: "fmi3ExitInitializationMode" => unsafe extern "C" fn(Inst) -> i32;
    enter_event_mode: "fmi3EnterEventMode" => unsafe extern "C" fn(Inst) -> i32;
    terminate: "fmi3Terminate" => unsafe extern "C" fn(Inst) -> i32;
    reset: "fmi3Reset" => unsafe extern "C" fn(Inst) -> i32;
    get_float32: "fmi3GetFloat32" => unsafe extern "C" fn(Inst, Vrs, usize, *mut f32, usize) -> i32;
    get_float64: "fmi3GetFloat64" => unsafe extern "C" fn(Inst, Vrs, usize, *mut f64, usize) -> i32;
    get_int8: "fmi3GetInt8" => unsafe extern "C" fn(Inst, Vrs, usize, *mut i8, usize) -> i32;
    get_uint8: "fmi3GetUInt8" => unsafe extern "C" fn(Inst, Vrs, usize, *mut u8, usize) -> i32;
    get_int16: "fmi3GetInt16" => unsafe extern "C" fn(Inst, Vrs, usize, *mut i16, usize) -> i32;
    get_uint16: "fmi3GetUInt16" => unsafe extern "C" fn(Inst, Vrs, usize, *mut u16, usize) -> i32;
    get_int32: "fmi3GetInt32" => unsafe extern "C" fn(Inst, Vrs, usize, *mut i32, usize) -> i32;
    get_uint32: "fmi3GetUInt32" => unsafe extern "C" fn(Inst, Vrs, usize, *mut u32, usize) -> i32;
    get_int64: "fmi3GetInt64" => unsafe extern "C" fn(Inst, Vrs, usize, *mut i64, usize) -> i32;
    get_uint64: "fmi3GetUInt64" => unsafe extern "C" fn(Inst, Vrs, usize, *mut u64, usize) -> i32;
    get_boolean: "fmi3GetBoolean" => unsafe extern "C" fn(Inst, Vrs, usize, *mut bool, usize) -> i32;
    get_string: "fmi3GetString" => unsafe extern "C" fn(Inst, Vrs, usize, *mut *const c_char, usize) -> i32;
    get_binary: "fmi3GetBinary" => unsafe extern "C" fn(Inst, Vrs, usize, *mut usize, *mut *const u8, usize) -> i32;
    get_clock: "fmi3GetClock" => unsafe extern "C" fn(Inst, Vrs, usize, *mut bool) -> i32;
    set_float32: "fmi3SetFloat32" => unsafe extern "C" fn(Inst, Vrs, usize, *const f32, usize) -> i32;
    set_float64: "fmi3SetFloat64" => unsafe extern "C" fn(Inst, Vrs, usize, *const f64, usize) -> i32;
    set_int8: "fmi3SetInt8" => unsafe extern "C" fn(Inst, Vrs, usize, *const i8, usize) -> i32;
    set_uint8: "fmi3SetUInt8" => unsafe extern "C" fn(Inst, Vrs, usize, *const u8, usize) -> i32;
    set_int16: "fmi3SetInt16" => unsafe extern "C" fn(Inst, Vrs, usize, *const i16, usize) -> i32;
    set_uint16: "fmi3SetUInt16" => unsafe extern "C" fn(Inst, Vrs, usize, *const u16, usize) -> i32;
    set_int32: "fmi3SetInt32" => unsafe extern "C" fn(Inst, Vrs, usize, *const i32, usize) -> i32;
    set_uint32: "fmi3SetUInt32" => unsafe extern "C" fn(Inst, Vrs, usize, *const u32, usize) -> i32;
    set_int64: "fmi3SetInt64" => unsafe extern "C" fn(Inst, Vrs, usize, *const i64, usize) -> i32;
    set_uint64: "fmi3SetUInt64" => unsafe extern "C" fn(Inst, Vrs, usize, *const u64, usize) -> i32;
    set_boolean: "fmi3SetBoolean" => unsafe extern "C" fn(Inst, Vrs, usize, *const bool, usize) -> i32;
    set_string: "fmi3SetString" => unsafe extern "C" fn(Inst, Vrs, usize, *const *const c_char, usize) -> i32;
    set_binary: "fmi3SetBinary" => unsafe extern "C" fn(Inst, Vrs, usize, *const usize, *const *const u8, usize) -> i32;
    set_clock: "fmi3SetClock" => unsafe extern "C" fn(Inst, Vrs, usize, *const bool) -> i32;
    get_number_of_variable_dependencies: "fmi3GetNumberOfVariableDependencies" => unsafe extern "C" fn(Inst, u32, *mut usize) -> i32;
    get_variable_dependencies: "fmi3GetVariableDependencies" => unsafe extern "C" fn(Inst, u32, *mut usize, *mut u32, *mut usize, *mut i32, usize) -> i32;
    get_fmu_state: "fmi3GetFMUState" => unsafe extern "C" fn(Inst, *mut State3) -> i32;
    set_fmu_state: "fmi3SetFMUState" => unsafe extern "C" fn(Inst, State3) -> i32;
    free_fmu_state: "fmi3FreeFMUState" => unsafe extern "C" fn(Inst, *mut State3) -> i32;
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => unsafe extern "C" fn(Inst, State3, *mut usize) -> i32;
    serialize_fmu_state: "fmi3SerializeFMUState" => unsafe extern "C" fn(Inst, State3, *mut u8, usize) -> i32;
    deserialize_fmu_state: "fmi3DeserializeFMUState" => unsafe extern "C" fn(Inst, *const u8, usize, *mut State3) -> i32;
    get_directional_derivative: "fmi3GetDirectionalDerivative" => unsafe extern "C" fn(Inst, Vrs, usize, Vrs, usize, *const f64, usize, *mut f64, usize) -> i32;
    get_adjoint_derivative: "fmi3GetAdjointDerivative" => unsafe extern "C" fn(Inst, Vrs, usize, Vrs, usize, *const f64, usize, *mut f64, usize) -> i32;
    enter_configuration_mode: "fmi3EnterConfigurationMode" => unsafe extern "C" fn(Inst) -> i32;
    exit_configuration_mode: "fmi3ExitConfigurationMode" => unsafe extern "C" fn(Inst) -> i32;
    get_interval_decimal: "fmi3GetIntervalDecimal" => unsafe extern "C" fn(Inst, Vrs, usize, *mut f64, *mut i32) -> i32;
    get_interval_fraction: "fmi3GetIntervalFraction" => unsafe extern "C" fn(Inst, Vrs, usize, *mut u64, *mut u64, *mut i32) -> i32;
    get_shift_decimal: "fmi3GetShiftDecimal" => unsafe extern "C" fn(Inst, Vrs, usize, *mut f64) -> i32;
    get_shift_fraction: "fmi3GetShiftFraction" => unsafe extern "C" fn(Inst, Vrs, usize, *mut u64, *mut u64) -> i32;
    set_interval_decimal: "fmi3SetIntervalDecimal" => unsafe extern "C" fn(Inst, Vrs, usize, *const f64) -> i32;
    set_interval_fraction: "fmi3SetIntervalFraction" => unsafe extern "C" fn(Inst, Vrs, usize, *const u64, *const u64) -> i32;
    set_shift_decimal: "fmi3SetShiftDecimal" => unsafe extern "C" fn(Inst, Vrs, usize, *const f64) -> i32;
    set_shift_fraction: "fmi3SetShiftFraction" => unsafe extern "C" fn(Inst, Vrs, usize, *const u64, *const u64) -> i32;
    evaluate_discrete_states: "fmi3EvaluateDiscreteStates" => unsafe extern "C" fn(Inst) -> i32;
    update_discrete_states: "fmi3UpdateDiscreteStates" => unsafe extern "C" fn(Inst, *mut bool, *mut bool, *mut bool, *mut bool, *mut bool, *mut f64) -> i32;
    enter_continuous_time_mode: "fmi3EnterContinuousTimeMode" => unsafe extern "C" fn(Inst) -> i32;
    completed_integrator_step: "fmi3CompletedIntegratorStep" => unsafe extern "C" fn(Inst, bool, *mut bool, *mut bool) -> i32;
    set_time: "fmi3SetTime" => unsafe extern "C" fn(Inst, f64) -> i32;
    set_continuous_states: "fmi3SetContinuousStates" => unsafe extern "C" fn(Inst, *const f64, usize) -> i32;
    get_continuous_state_derivatives: "fmi3GetContinuousStateDerivatives" => unsafe extern "C" fn(Inst, *mut f64, usize) -> i32;
    get_event_indicators: "fmi3GetEventIndicators" => unsafe extern "C" fn(Inst, *mut f64, usize) -> i32;
    get_continuous_states: "fmi3GetContinuousStates" => unsafe extern "C" fn(Inst, *mut f64, usize) -> i32;
    get_nominals_of_continuous_states: "fmi3GetNominalsOfContinuousStates" => unsafe extern "C" fn(Inst, *mut f64, usize) -> i32;
    get_number_of_event_indicators: "fmi3GetNumberOfEventIndicators" => unsafe extern "C" fn(Inst, *mut usize) -> i32;
    get_number_of_continuous_states: "fmi3GetNumberOfContinuousStates" => unsafe extern "C" fn(Inst, *mut usize) -> i32;
    enter_step_mode: "fmi3EnterStepMode" => unsafe extern "C" fn(Inst) -> i32;
    get_output_derivatives: "fmi3GetOutputDerivatives" => unsafe extern "C" fn(Inst, Vrs, usize, *const i32, *mut f64, usize) -> i32;
    do_step: "fmi3DoStep" => unsafe extern "C" fn(Inst, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> i32;
    activate_model_partition: "fmi3ActivateModelPartition" => unsafe extern "C" fn(Inst, u32, f64) -> i32;
}

/// A loaded FMU binary, seen through its FMI 3.0 symbols.
pub struct Library3 {
    pub api: Api3,
    _library: libloading::Library,
}

impl Library3 {
    /// `dlopen` the library and resolve all 75 functions.
    pub fn load(path: &Path) -> Result<Library3, String> {
        // SAFETY: loading runs the library's initializers; FMU binaries have
        // none beyond Rust's runtime.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let api = Api3::resolve(&library, path)?;
        Ok(Library3 {
            api,
            _library: library,
        })
    }

    /// `fmi3GetVersion`.
    pub fn version(&self) -> String {
        // SAFETY: returns a static NUL-terminated string.
        unsafe { CStr::from_ptr((self.api.get_version)()) }
            .to_string_lossy()
            .into_owned()
    }
}

/// Load the FMU binary at `path` through its FMI 3.0 symbols (panics if it
/// cannot be loaded or lacks one of the 75).
pub fn load3(path: &Path) -> Library3 {
    Library3::load(path).unwrap_or_else(|e| panic!("cannot load the FMU binary as FMI 3.0: {e}"))
}

/// Convert a raw `fmi3Status` (the same codes as `fmi2Status`, without
/// Pending); anything else is a contract violation.
pub fn status3(code: i32) -> Status {
    match code {
        0 => Status::Ok,
        1 => Status::Warning,
        2 => Status::Discard,
        3 => Status::Error,
        4 => Status::Fatal,
        other => panic!("FMU returned an invalid fmi3Status {other}"),
    }
}

/// The FMI 3.0 name of a status, for messages.
pub fn name3(s: Status) -> &'static str {
    match s {
        Status::Ok => "fmi3OK",
        Status::Warning => "fmi3Warning",
        Status::Discard => "fmi3Discard",
        Status::Error => "fmi3Error",
        Status::Fatal => "fmi3Fatal",
        Status::Pending => "fmi3Pending (not an FMI 3.0 status)",
    }
}

/// The lines an instance logged; the environment pointer of its callback.
pub type Records = Mutex<Vec<LogRecord>>;

/// The importer-side `fmi3LogMessageCallback`: appends (status, category,
/// message) to the [`Records`] that `environment` points to. FMI 3.0
/// messages are plain text (no printf escaping), so `raw_message` and
/// `message` are the same; there is no instance-name argument, the
/// recording keeps "" there.
///
/// # Safety
/// `environment` is NULL or points to live [`Records`]; `category` and
/// `message` are NULL or NUL-terminated.
pub unsafe extern "C" fn record_log3(
    environment: *mut c_void,
    status: i32,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes NUL-terminated strings (or NULL).
    let text = |p: *const c_char| unsafe { crate::loader::c_text(p) };
    if environment.is_null() {
        return;
    }
    // SAFETY: `environment` is the Records box owned by the Instance3.
    let records = unsafe { &*(environment as *const Records) };
    let message = text(message);
    // Never panic here: this runs inside the FMU's call stack (extern "C").
    let mut records = records.lock().unwrap_or_else(|p| p.into_inner());
    records.push(LogRecord {
        instance: String::new(),
        status,
        category: text(category),
        raw_message: message.clone(),
        message,
    });
}

/// An opaque `fmi3FMUState` handle (never dereferenced here).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Handle3(pub State3);

/// The four outputs of one `fmi3DoStep`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutputs {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// One co-simulation instance with a recording logger, freed on drop.
pub struct Instance3<'l> {
    pub api: &'l Api3,
    pub instance: Inst,
    records: Box<Records>,
}

// SAFETY: an FMU instance may move between threads (never used concurrently).
unsafe impl Send for Instance3<'_> {}

impl<'l> Instance3<'l> {
    /// `fmi3InstantiateCoSimulation` without event mode, early return or
    /// intermediate variables; `Err` carries the log when it returns NULL.
    pub fn instantiate(
        library: &'l Library3,
        name: &str,
        token: &str,
        logging_on: bool,
    ) -> Result<Instance3<'l>, Vec<LogRecord>> {
        let records: Box<Records> = Box::default();
        let name = CString::new(name).expect("no NUL in instance name");
        let token = CString::new(token).expect("no NUL in the token");
        // SAFETY: valid strings; the records outlive the instance.
        let instance = unsafe {
            (library.api.instantiate_co_simulation)(
                name.as_ptr(),
                token.as_ptr(),
                c"/tmp/".as_ptr(),
                false,
                logging_on,
                false,
                false,
                null(),
                0,
                &*records as *const Records as *mut c_void,
                Some(record_log3),
                null(),
            )
        };
        if instance.is_null() {
            return Err(records.lock().unwrap().clone());
        }
        Ok(Instance3 {
            api: &library.api,
            instance,
            records,
        })
    }

    /// Messages logged since the last call.
    pub fn take_log(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.records.lock().unwrap())
    }

    /// `fmi3EnterInitializationMode` with an optional tolerance and stop time.
    pub fn enter_initialization_mode(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: live instance.
        status3(unsafe {
            (self.api.enter_initialization_mode)(
                self.instance,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn exit_initialization_mode(&self) -> Status {
        // SAFETY: live instance.
        status3(unsafe { (self.api.exit_initialization_mode)(self.instance) })
    }

    /// Enter (start 0, no stop time) and exit initialization.
    pub fn initialize(&self) -> Status {
        self.enter_initialization_mode(None, 0.0, None)
            .worst(self.exit_initialization_mode())
    }

    pub fn terminate(&self) -> Status {
        // SAFETY: live instance.
        status3(unsafe { (self.api.terminate)(self.instance) })
    }

    pub fn reset(&self) -> Status {
        // SAFETY: live instance.
        status3(unsafe { (self.api.reset)(self.instance) })
    }

    /// `fmi3DoStep(t, h)` with `noSetFMUStatePriorToCurrentPoint = true`.
    pub fn do_step(&self, time: f64, step: f64) -> (Status, StepOutputs) {
        let mut out = StepOutputs {
            event_handling_needed: true,
            terminate_simulation: true,
            early_return: true,
            last_successful_time: f64::NAN,
        };
        // SAFETY: live instance, four writable outputs.
        let s = unsafe {
            (self.api.do_step)(
                self.instance,
                time,
                step,
                true,
                &mut out.event_handling_needed,
                &mut out.terminate_simulation,
                &mut out.early_return,
                &mut out.last_successful_time,
            )
        };
        (status3(s), out)
    }

    pub fn set_float64(&self, vrs: &[u32], values: &[f64]) -> Status {
        // SAFETY: arrays of their lengths.
        status3(unsafe {
            (self.api.set_float64)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// `fmi3GetFloat64` of `n` values in all (arrays count their length).
    pub fn get_float64(&self, vrs: &[u32], n: usize) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; n];
        // SAFETY: arrays of their lengths.
        let s = unsafe {
            (self.api.get_float64)(self.instance, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
        };
        (status3(s), out)
    }

    pub fn set_int32(&self, vrs: &[u32], values: &[i32]) -> Status {
        // SAFETY: arrays of their lengths.
        status3(unsafe {
            (self.api.set_int32)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    pub fn get_int32(&self, vrs: &[u32], n: usize) -> (Status, Vec<i32>) {
        let mut out = vec![i32::MIN; n];
        // SAFETY: arrays of their lengths.
        let s = unsafe {
            (self.api.get_int32)(self.instance, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
        };
        (status3(s), out)
    }

    pub fn set_int64(&self, vrs: &[u32], values: &[i64]) -> Status {
        // SAFETY: arrays of their lengths.
        status3(unsafe {
            (self.api.set_int64)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    pub fn get_int64(&self, vrs: &[u32], n: usize) -> (Status, Vec<i64>) {
        let mut out = vec![i64::MIN; n];
        // SAFETY: arrays of their lengths.
        let s = unsafe {
            (self.api.get_int64)(self.instance, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
        };
        (status3(s), out)
    }

    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> Status {
        // SAFETY: arrays of their lengths.
        status3(unsafe {
            (self.api.set_boolean)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    pub fn get_boolean(&self, vrs: &[u32], n: usize) -> (Status, Vec<bool>) {
        let mut out = vec![false; n];
        // SAFETY: arrays of their lengths.
        let s = unsafe {
            (self.api.get_boolean)(self.instance, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
        };
        (status3(s), out)
    }

    /// `fmi3GetFMUState` into a new snapshot.
    pub fn get_state(&self) -> (Status, Handle3) {
        let mut state: State3 = null_mut();
        // SAFETY: writable pointer.
        let s = unsafe { (self.api.get_fmu_state)(self.instance, &mut state) };
        (status3(s), Handle3(state))
    }

    pub fn set_state(&self, state: Handle3) -> Status {
        // SAFETY: the FMU only compares the handle.
        status3(unsafe { (self.api.set_fmu_state)(self.instance, state.0) })
    }

    pub fn free_state(&self, state: Handle3) -> Status {
        let mut raw = state.0;
        // SAFETY: writable pointer.
        status3(unsafe { (self.api.free_fmu_state)(self.instance, &mut raw) })
    }

    /// Size query plus serialization.
    pub fn serialize(&self, state: Handle3) -> Result<Vec<u8>, Status> {
        let mut size = 0usize;
        // SAFETY: writable pointers, a buffer of `size` bytes.
        unsafe {
            let s = status3((self.api.serialized_fmu_state_size)(
                self.instance,
                state.0,
                &mut size,
            ));
            if s != Status::Ok {
                return Err(s);
            }
            let mut bytes = vec![0u8; size];
            let s = status3((self.api.serialize_fmu_state)(
                self.instance,
                state.0,
                bytes.as_mut_ptr(),
                size,
            ));
            if s != Status::Ok {
                return Err(s);
            }
            Ok(bytes)
        }
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (Status, Handle3) {
        let mut state: State3 = null_mut();
        // SAFETY: a buffer of `len` bytes, a writable pointer.
        let s = unsafe {
            (self.api.deserialize_fmu_state)(self.instance, bytes.as_ptr(), bytes.len(), &mut state)
        };
        (status3(s), Handle3(state))
    }

    /// `fmi3SetDebugLogging` with the named categories.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).expect("no NUL in a category"))
            .collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: an array of n NUL-terminated strings (or NULL for n = 0).
        status3(unsafe {
            (self.api.set_debug_logging)(
                self.instance,
                on,
                pointers.len(),
                if pointers.is_empty() {
                    null()
                } else {
                    pointers.as_ptr()
                },
            )
        })
    }
}

impl Drop for Instance3<'_> {
    fn drop(&mut self) {
        // SAFETY: the instance is live and not used after this.
        unsafe { (self.api.free_instance)(self.instance) }
    }
}
