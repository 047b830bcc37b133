//! One FMI 2.0 co-simulation FMU, extracted on disk, loaded through its C
//! symbols ([`fmi2_loader`]) and instantiated with a logger that keeps every
//! line (a failed run reports them) and, if asked, appends it to a file as
//! it arrives (a run that crashes the process leaves its lines there).

use crate::description::ModelDescription;
use fmi2::types::{CallbackFunctions, Component};
use fmi2_loader::{c_text, variadic_logger, Api, Library};
use std::ffi::{c_char, c_int, c_void, CString};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// `fmi2Warning`: statuses above it fail a run (as FMPy's wrapper checks them).
pub const WARNING: c_int = 1;

/// The platform folder and file suffix of this build's FMU binaries.
#[cfg(target_os = "windows")]
const PLATFORM: (&str, &str) = ("win64", "dll");
#[cfg(target_os = "macos")]
const PLATFORM: (&str, &str) = ("darwin64", "dylib");
#[cfg(not(any(target_os = "windows", target_os = "macos")))]
const PLATFORM: (&str, &str) = ("linux64", "so");

/// An instantiated FMU. Dropping it terminates (if needed) and frees the
/// instance before the library is unloaded.
pub struct Fmu {
    pub description: ModelDescription,
    pub directory: PathBuf,
    pub instance_name: String,
    component: Component,
    initialized: bool,
    sink: Box<LogSink>,
    _callbacks: Box<CallbackFunctions>,
    library: Library,
}

/// Where the FMU's log lines go: kept for the failure message, and written
/// to `file` at once.
#[derive(Default)]
struct LogSink {
    lines: Mutex<Vec<String>>,
    file: Option<Mutex<std::fs::File>>,
}

/// The engine's logger (made variadic by [`variadic_logger`]); `%%` is shown as `%`.
unsafe extern "C" fn log_line(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `environment` is the LogSink box owned by the Fmu.
    let sink = unsafe { &*(environment as *const LogSink) };
    // SAFETY: the FMU passes NUL-terminated strings.
    let (instance, category, message) =
        unsafe { (c_text(instance), c_text(category), c_text(message)) };
    let line = format!(
        "[{}] {instance} {category}: {}",
        status_name(status),
        message.replace("%%", "%")
    );
    // Never panic here: this runs inside the FMU's call (extern "C").
    if let Some(file) = &sink.file {
        let mut file = file.lock().unwrap_or_else(|e| e.into_inner());
        let _ = writeln!(file, "{line}");
    }
    sink.lines
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(line);
}

fn callbacks(sink: &LogSink) -> CallbackFunctions {
    CallbackFunctions {
        logger: variadic_logger(log_line),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: sink as *const LogSink as *mut c_void,
    }
}

impl Fmu {
    /// Read `directory/modelDescription.xml`, load the binary and instantiate
    /// it; `log_file`: also append every log line there.
    pub fn open(
        directory: &Path,
        instance_name: &str,
        logging_on: bool,
        log_file: Option<&Path>,
    ) -> Result<Fmu, String> {
        let xml_path = directory.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| format!("{}: {e}", xml_path.display()))?;
        let description = ModelDescription::parse(&xml)?;
        let id = description.co_simulation_identifier.clone();
        if description.fmi_version != "2.0" {
            return Err(format!(
                "{}: FMI version {}: the engine runs FMI 2.0 co-simulation FMUs",
                directory.display(),
                description.fmi_version
            ));
        }
        if id.is_empty() {
            return Err(format!(
                "{}: the FMU does not support co-simulation",
                directory.display()
            ));
        }
        if description.generation_tool.starts_with("PythonFMU") {
            return Err(format!(
                "{id} was made with {}: its binary runs Python code and needs a host that \
                 provides libpython and the interpreter; the engine is not such a host. Run it \
                 with the Python master (master=\"python\", or --master python).",
                description.generation_tool
            ));
        }
        let (folder, suffix) = PLATFORM;
        let binary = directory
            .join("binaries")
            .join(folder)
            .join(format!("{id}.{suffix}"));
        let library = Library::load(&binary)?;
        let file = match log_file {
            Some(path) => Some(Mutex::new(
                std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(path)
                    .map_err(|e| format!("{}: {e}", path.display()))?,
            )),
            None => None,
        };
        let sink = Box::new(LogSink {
            lines: Mutex::default(),
            file,
        });
        let callbacks = Box::new(callbacks(&sink));
        let text = |what: &str, s: &str| {
            CString::new(s).map_err(|_| format!("{id}: the {what} contains a NUL byte"))
        };
        let name = text("instance name", instance_name)?;
        let guid = text("GUID", &description.guid)?;
        let resources = text("resource location", &file_uri(&directory.join("resources")))?;
        // SAFETY: NUL-terminated strings and callbacks that outlive the instance
        // (both are owned by the Fmu, which frees the instance first).
        let component = unsafe {
            (library.api.instantiate)(
                name.as_ptr(),
                fmi2::types::FMI2_CO_SIMULATION,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        if component.is_null() {
            let log = sink.lines.lock().unwrap_or_else(|e| e.into_inner()).clone();
            return Err(format!(
                "{id}: fmi2Instantiate returned NULL{}",
                log_suffix(&log)
            ));
        }
        Ok(Fmu {
            description,
            directory: directory.to_path_buf(),
            instance_name: instance_name.to_string(),
            component,
            initialized: false,
            sink,
            _callbacks: callbacks,
            library,
        })
    }

    pub fn model_identifier(&self) -> &str {
        &self.description.co_simulation_identifier
    }

    pub fn api(&self) -> &Api {
        &self.library.api
    }

    pub fn component(&self) -> Component {
        self.component
    }

    /// Whether the instance is between initialization and termination.
    pub fn set_initialized(&mut self, initialized: bool) {
        self.initialized = initialized;
    }

    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// The log lines since the last call, as "[status] instance category: message".
    pub fn take_log(&self) -> Vec<String> {
        std::mem::take(&mut *self.sink.lines.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the component came from this library's fmi2Instantiate and
        // is freed exactly once, before the library is unloaded.
        unsafe {
            if self.initialized {
                (self.library.api.terminate)(self.component);
            }
            (self.library.api.free_instance)(self.component);
        }
    }
}

/// " (log: a | b)" or "".
pub fn log_suffix(lines: &[String]) -> String {
    if lines.is_empty() {
        String::new()
    } else {
        format!(" (log: {})", lines.join(" | "))
    }
}

/// The C name of an `fmi2Status` code (any integer a foreign FMU returns).
pub fn status_name(status: c_int) -> String {
    match status {
        0 => "fmi2OK".into(),
        1 => "fmi2Warning".into(),
        2 => "fmi2Discard".into(),
        3 => "fmi2Error".into(),
        4 => "fmi2Fatal".into(),
        5 => "fmi2Pending".into(),
        other => format!("invalid status {other}"),
    }
}

/// A `file://` URI of an absolute path, percent-encoding what a URI path
/// may not hold (as Python's `Path.as_uri`, which FMPy passes).
fn file_uri(path: &Path) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let text = absolute.to_string_lossy().replace('\\', "/");
    let mut uri = String::from(if text.starts_with('/') {
        "file://"
    } else {
        "file:///"
    });
    for byte in text.bytes() {
        if byte.is_ascii_alphanumeric() || b"/-._~:".contains(&byte) {
            uri.push(byte as char);
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_encode_what_a_path_may_not_hold() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/r%s")),
            "file:///tmp/a%20b/r%25s"
        );
    }

    #[test]
    fn every_status_code_has_a_name() {
        assert_eq!(status_name(3), "fmi2Error");
        assert_eq!(status_name(17), "invalid status 17");
    }
}
