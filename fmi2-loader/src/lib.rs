//! Load a built FMI 2.0 FMU binary through its C symbols: the ABI tests, the
//! packager's GUID check and the co-simulation engine drive the real `.so`
//! with this, exactly as an importer would.

use fmi2::types::{CallbackFunctions, Component, FmuState, Status};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::sync::Mutex;

type Vrs = *const u32;

/// Every FMI 2.0 common and co-simulation function, resolved from a library.
#[allow(clippy::type_complexity)]
pub struct Api {
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging:
        unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> c_int,
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const CallbackFunctions,
        c_int,
        c_int,
    ) -> Component,
    pub free_instance: unsafe extern "C" fn(Component),
    pub setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int,
    pub enter_initialization_mode: unsafe extern "C" fn(Component) -> c_int,
    pub exit_initialization_mode: unsafe extern "C" fn(Component) -> c_int,
    pub terminate: unsafe extern "C" fn(Component) -> c_int,
    pub reset: unsafe extern "C" fn(Component) -> c_int,
    pub get_real: unsafe extern "C" fn(Component, Vrs, usize, *mut f64) -> c_int,
    pub get_integer: unsafe extern "C" fn(Component, Vrs, usize, *mut c_int) -> c_int,
    pub get_boolean: unsafe extern "C" fn(Component, Vrs, usize, *mut c_int) -> c_int,
    pub get_string: unsafe extern "C" fn(Component, Vrs, usize, *mut *const c_char) -> c_int,
    pub set_real: unsafe extern "C" fn(Component, Vrs, usize, *const f64) -> c_int,
    pub set_integer: unsafe extern "C" fn(Component, Vrs, usize, *const c_int) -> c_int,
    pub set_boolean: unsafe extern "C" fn(Component, Vrs, usize, *const c_int) -> c_int,
    pub set_string: unsafe extern "C" fn(Component, Vrs, usize, *const *const c_char) -> c_int,
    pub get_fmu_state: unsafe extern "C" fn(Component, *mut FmuState) -> c_int,
    pub set_fmu_state: unsafe extern "C" fn(Component, FmuState) -> c_int,
    pub free_fmu_state: unsafe extern "C" fn(Component, *mut FmuState) -> c_int,
    pub serialized_fmu_state_size: unsafe extern "C" fn(Component, FmuState, *mut usize) -> c_int,
    pub serialize_fmu_state: unsafe extern "C" fn(Component, FmuState, *mut c_char, usize) -> c_int,
    pub deserialize_fmu_state:
        unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuState) -> c_int,
    pub get_directional_derivative:
        unsafe extern "C" fn(Component, Vrs, usize, Vrs, usize, *const f64, *mut f64) -> c_int,
    pub set_real_input_derivatives:
        unsafe extern "C" fn(Component, Vrs, usize, *const c_int, *const f64) -> c_int,
    pub get_real_output_derivatives:
        unsafe extern "C" fn(Component, Vrs, usize, *const c_int, *mut f64) -> c_int,
    pub do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int,
    pub cancel_step: unsafe extern "C" fn(Component) -> c_int,
    pub get_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    pub get_real_status: unsafe extern "C" fn(Component, c_int, *mut f64) -> c_int,
    pub get_integer_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    pub get_boolean_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    pub get_string_status: unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> c_int,
}

/// A loaded FMU binary.
pub struct Library {
    pub api: Api,
    _library: libloading::Library,
}

impl Library {
    /// `dlopen` the library and resolve all 34 functions.
    pub fn load(path: &Path) -> Result<Library, String> {
        // SAFETY: loading runs the library's initializers; FMU binaries have none
        // beyond Rust's runtime.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the symbol has the FMI 2.0 signature declared in Api.
                *unsafe { library.get(concat!($name, "\0").as_bytes()) }
                    .map_err(|e| format!("{}: {}: {e}", path.display(), $name))?
            };
        }
        let api = Api {
            get_types_platform: sym!("fmi2GetTypesPlatform"),
            get_version: sym!("fmi2GetVersion"),
            set_debug_logging: sym!("fmi2SetDebugLogging"),
            instantiate: sym!("fmi2Instantiate"),
            free_instance: sym!("fmi2FreeInstance"),
            setup_experiment: sym!("fmi2SetupExperiment"),
            enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
            exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
            terminate: sym!("fmi2Terminate"),
            reset: sym!("fmi2Reset"),
            get_real: sym!("fmi2GetReal"),
            get_integer: sym!("fmi2GetInteger"),
            get_boolean: sym!("fmi2GetBoolean"),
            get_string: sym!("fmi2GetString"),
            set_real: sym!("fmi2SetReal"),
            set_integer: sym!("fmi2SetInteger"),
            set_boolean: sym!("fmi2SetBoolean"),
            set_string: sym!("fmi2SetString"),
            get_fmu_state: sym!("fmi2GetFMUstate"),
            set_fmu_state: sym!("fmi2SetFMUstate"),
            free_fmu_state: sym!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: sym!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: sym!("fmi2SerializeFMUstate"),
            deserialize_fmu_state: sym!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: sym!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: sym!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
            do_step: sym!("fmi2DoStep"),
            cancel_step: sym!("fmi2CancelStep"),
            get_status: sym!("fmi2GetStatus"),
            get_real_status: sym!("fmi2GetRealStatus"),
            get_integer_status: sym!("fmi2GetIntegerStatus"),
            get_boolean_status: sym!("fmi2GetBooleanStatus"),
            get_string_status: sym!("fmi2GetStringStatus"),
        };
        Ok(Library {
            api,
            _library: library,
        })
    }
}

/// Convert a raw `fmi2Status`.
pub fn status(code: c_int) -> Status {
    match code {
        0 => Status::Ok,
        1 => Status::Warning,
        2 => Status::Discard,
        3 => Status::Error,
        4 => Status::Fatal,
        5 => Status::Pending,
        other => panic!("FMU returned an invalid fmi2Status {other}"),
    }
}

/// One line that reached the importer's logger.
#[derive(Clone, Debug)]
pub struct LogRecord {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    /// The message with `%%` turned back into `%`, as printf would show it.
    pub message: String,
    /// The message exactly as the FMU passed it (a printf format: every `%` doubled).
    pub raw_message: String,
}

/// Where the recording logger appends (the callbacks' `componentEnvironment`).
pub type Records = Mutex<Vec<LogRecord>>;

/// A C string from an FMU's log call as text ("<NULL>" for NULL).
///
/// # Safety
/// `p` is NULL or NUL-terminated.
pub unsafe fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        String::from("<NULL>")
    } else {
        // SAFETY: the caller's promise.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// An importer-side FMI 2.0 logger written without varargs.
pub type PlainLogger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `logger` as the variadic `fmi2CallbackLogger`. FMI declares the logger
/// variadic; a non-variadic function with the same leading parameters that
/// reads no varargs is what every C and Python importer passes in practice
/// (FMPy does the same with ctypes).
pub fn variadic_logger(logger: PlainLogger) -> fmi2::types::CallbackLogger {
    type Variadic =
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
    // SAFETY: same leading parameters; the callee reads no variadic arguments.
    Some(unsafe { std::mem::transmute::<PlainLogger, Variadic>(logger) })
}

/// The recording logger: appends every line to the [`Records`] that
/// `environment` points to.
unsafe extern "C" fn record_log(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `environment` is the Records box owned by the Slave; the FMU
    // passes NUL-terminated strings.
    let (records, raw_message) = unsafe { (&*(environment as *const Records), c_text(message)) };
    // Never panic here: this runs inside the FMU's call stack (extern "C").
    let mut records = records
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    records.push(LogRecord {
        // SAFETY: as above.
        instance: unsafe { c_text(instance) },
        status,
        category: unsafe { c_text(category) },
        message: raw_message.replace("%%", "%"),
        raw_message,
    });
}

/// Callbacks whose logger appends to `records`.
pub fn recording_callbacks(records: &Records) -> CallbackFunctions {
    CallbackFunctions {
        logger: variadic_logger(record_log),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: records as *const Records as *mut c_void,
    }
}

/// An opaque `fmi2FMUstate` handle returned by the FMU (never dereferenced here).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateHandle(pub FmuState);

/// One instance of a loaded FMU with a recording logger.
pub struct Slave<'l> {
    pub api: &'l Api,
    pub component: Component,
    records: Box<Records>,
    _callbacks: Box<CallbackFunctions>,
}

// SAFETY: an FMU instance may move between threads (never used concurrently).
unsafe impl Send for Slave<'_> {}

impl<'l> Slave<'l> {
    /// `fmi2Instantiate` as co-simulation; `Err` carries the log on failure.
    pub fn instantiate(
        library: &'l Library,
        name: &str,
        guid: &str,
        logging_on: bool,
    ) -> Result<Slave<'l>, Vec<LogRecord>> {
        let records: Box<Records> = Box::default();
        let callbacks = Box::new(recording_callbacks(&records));
        let name = CString::new(name).expect("no NUL in instance name");
        let guid = CString::new(guid).expect("no NUL in GUID");
        // SAFETY: valid strings and callbacks that outlive the instance.
        let component = unsafe {
            (library.api.instantiate)(
                name.as_ptr(),
                fmi2::types::FMI2_CO_SIMULATION,
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*callbacks,
                0,
                logging_on as c_int,
            )
        };
        if component.is_null() {
            return Err(records.lock().unwrap().clone());
        }
        Ok(Slave {
            api: &library.api,
            component,
            records,
            _callbacks: callbacks,
        })
    }

    /// Messages logged since the last call.
    pub fn take_log(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.records.lock().unwrap())
    }

    /// setup (start 0, no stop time), enter and exit initialization.
    pub fn initialize(&self) -> Status {
        let setup = self.setup_experiment(None, 0.0, None);
        let enter = self.enter_initialization_mode();
        setup.worst(enter).worst(self.exit_initialization_mode())
    }

    /// `fmi2SetupExperiment` with an optional tolerance and stop time.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: live component.
        status(unsafe {
            (self.api.setup_experiment)(
                self.component,
                tolerance.is_some() as c_int,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&self) -> Status {
        // SAFETY: live component.
        status(unsafe { (self.api.enter_initialization_mode)(self.component) })
    }

    pub fn exit_initialization_mode(&self) -> Status {
        // SAFETY: live component.
        status(unsafe { (self.api.exit_initialization_mode)(self.component) })
    }

    pub fn do_step(&self, time: f64, step: f64) -> Status {
        // SAFETY: live component.
        status(unsafe { (self.api.do_step)(self.component, time, step, 1) })
    }

    pub fn reset(&self) -> Status {
        // SAFETY: live component.
        status(unsafe { (self.api.reset)(self.component) })
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of nvr elements.
        status(unsafe {
            (self.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of nvr elements.
        status(unsafe {
            (self.api.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let s = unsafe {
            (self.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        (status(s), out)
    }

    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut out = vec![i32::MIN; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let s = unsafe {
            (self.api.get_integer)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        (status(s), out)
    }

    /// `fmi2GetFMUstate` into a new snapshot.
    pub fn get_state(&self) -> (Status, StateHandle) {
        let mut state: FmuState = std::ptr::null_mut();
        // SAFETY: writable pointer.
        let s = unsafe { (self.api.get_fmu_state)(self.component, &mut state) };
        (status(s), StateHandle(state))
    }

    pub fn set_state(&self, state: StateHandle) -> Status {
        // SAFETY: the FMU only compares the handle.
        status(unsafe { (self.api.set_fmu_state)(self.component, state.0) })
    }

    pub fn free_state(&self, state: StateHandle) -> Status {
        let mut raw = state.0;
        // SAFETY: writable pointer.
        status(unsafe { (self.api.free_fmu_state)(self.component, &mut raw) })
    }

    /// Size query plus serialization.
    pub fn serialize(&self, state: StateHandle) -> Result<Vec<u8>, Status> {
        let state = state.0;
        let mut size = 0usize;
        // SAFETY: writable pointers, buffer of `size` bytes.
        unsafe {
            let s = status((self.api.serialized_fmu_state_size)(
                self.component,
                state,
                &mut size,
            ));
            if s != Status::Ok {
                return Err(s);
            }
            let mut bytes = vec![0u8; size];
            let s = status((self.api.serialize_fmu_state)(
                self.component,
                state,
                bytes.as_mut_ptr() as *mut c_char,
                size,
            ));
            if s != Status::Ok {
                return Err(s);
            }
            Ok(bytes)
        }
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (Status, StateHandle) {
        let mut state: FmuState = std::ptr::null_mut();
        // SAFETY: buffer of `len` bytes, writable pointer.
        let s = unsafe {
            (self.api.deserialize_fmu_state)(
                self.component,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut state,
            )
        };
        (status(s), StateHandle(state))
    }
}

impl Drop for Slave<'_> {
    fn drop(&mut self) {
        // SAFETY: the component is live and not used after this.
        unsafe { (self.api.free_instance)(self.component) }
    }
}
