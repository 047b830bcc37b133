//! One FMI 2.0 co-simulation FMU, extracted on disk, loaded through its C
//! symbols ([`fmi2_loader`]) and instantiated with a logger that keeps every
//! line (a failed run reports them).

use crate::description::ModelDescription;
use fmi2::types::{CallbackFunctions, Component};
use fmi2_loader::{recording_callbacks, Api, Library, LogRecord, Records};
use std::ffi::{c_int, CString};
use std::path::{Path, PathBuf};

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
    records: Box<Records>,
    _callbacks: Box<CallbackFunctions>,
    library: Library,
}

impl Fmu {
    /// Read `directory/modelDescription.xml`, load the binary and instantiate it.
    pub fn open(directory: &Path, instance_name: &str, logging_on: bool) -> Result<Fmu, String> {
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
        let records: Box<Records> = Box::default();
        let callbacks = Box::new(recording_callbacks(&records));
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
            let log = lines(&records.lock().unwrap_or_else(|e| e.into_inner()));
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
            records,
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

    /// The log lines since the last call, as "[status] category: message".
    pub fn take_log(&self) -> Vec<String> {
        let mut records = self.records.lock().unwrap_or_else(|e| e.into_inner());
        let out = lines(&records);
        records.clear();
        out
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

fn lines(records: &[LogRecord]) -> Vec<String> {
    records
        .iter()
        .map(|r| format!("[{}] {}: {}", status_name(r.status), r.category, r.message))
        .collect()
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
