//! Does an FMU binary accept a GUID (FMI 2.0) and an instantiation token
//! (FMI 3.0)? Shared by the packager (binaries of this machine's kind) and
//! `fmu-probe` (win64 DLLs, run under Wine).

use fmi2_testkit::loader::{Library, Slave};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::sync::Mutex;

/// Load `binary` and instantiate it with `guid`; the error holds the FMU's
/// log lines (or why it could not be loaded).
pub fn instantiate_with(binary: &Path, guid: &str) -> Result<(), String> {
    let library = Library::load(binary)?;
    let accepted = match Slave::instantiate(&library, "fmu-build-check", guid, false) {
        Ok(slave) => {
            drop(slave);
            Ok(())
        }
        Err(log) => {
            let reasons: Vec<String> = log.into_iter().map(|r| r.message).collect();
            Err(reasons.join("; "))
        }
    };
    accepted
}

/// `fmi3LogMessageCallback`.
type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// `fmi3InstantiateCoSimulation` (fmi3FunctionTypes.h); the last argument,
/// the intermediate-update callback, is passed as NULL.
type InstantiateCoSimulation = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    Option<LogMessage>,
    *const c_void,
) -> *mut c_void;

/// Collects the FMU's log lines into the `Mutex<Vec<String>>` passed as the
/// instance environment.
unsafe extern "C" fn collect(
    environment: *mut c_void,
    _status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() || message.is_null() {
        return;
    }
    // SAFETY: the environment is the Mutex instantiate_fmi3_with passed, alive
    // for the whole instantiation; the FMU passes a NUL-terminated message.
    let (lines, message) = unsafe {
        (
            &*(environment as *const Mutex<Vec<String>>),
            CStr::from_ptr(message),
        )
    };
    if let Ok(mut lines) = lines.lock() {
        lines.push(message.to_string_lossy().into_owned());
    }
}

/// Load `binary`, resolve its FMI 3.0 co-simulation entry points and
/// instantiate it with `token`; the error says which entry point is missing
/// or holds the FMU's log lines.
pub fn instantiate_fmi3_with(binary: &Path, token: &str) -> Result<(), String> {
    // SAFETY: loading runs the library's initializers; FMU binaries have none
    // beyond Rust's runtime.
    let library = unsafe { libloading::Library::new(binary) }
        .map_err(|e| format!("cannot load {}: {e}", binary.display()))?;
    let missing = |name: &str| format!("{} does not export {name}", binary.display());
    // SAFETY: the symbols have the FMI 3.0 signatures declared above.
    let instantiate =
        *unsafe { library.get::<InstantiateCoSimulation>(b"fmi3InstantiateCoSimulation\0") }
            .map_err(|_| missing("fmi3InstantiateCoSimulation"))?;
    let free_instance =
        *unsafe { library.get::<unsafe extern "C" fn(*mut c_void)>(b"fmi3FreeInstance\0") }
            .map_err(|_| missing("fmi3FreeInstance"))?;
    let name = CString::new("fmu-build-check").expect("no NUL");
    let token = CString::new(token).map_err(|_| "the token holds a NUL byte".to_string())?;
    let lines = Mutex::new(Vec::new());
    // SAFETY: valid C strings, no intermediate variables, the log callback's
    // environment outlives the call; the instance is freed right away.
    let instance = unsafe {
        instantiate(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            &lines as *const Mutex<Vec<String>> as *mut c_void,
            Some(collect),
            std::ptr::null(),
        )
    };
    if instance.is_null() {
        let lines = lines.into_inner().unwrap_or_default();
        return Err(format!(
            "fmi3InstantiateCoSimulation refused: {}",
            lines.join("; ")
        ));
    }
    // SAFETY: a live instance of this library, freed once.
    unsafe { free_instance(instance) };
    Ok(())
}
