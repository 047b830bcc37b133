//! The instance logger: categories, pre-formatting, `%` escaping.
//!
//! Messages are formatted in Rust into a reusable buffer. For FMI 2.0 every
//! `%` is doubled (importers treat the message as a printf format) and the
//! instance name and `componentEnvironment` are passed through unchanged; the
//! FMI 3.0 callback takes the message as plain text and no instance name.

use crate::fmi3::types::LogMessageCallback;
use crate::types::FmiString;
use crate::types::{CallbackLogger, ComponentEnvironment, Status};
use std::ffi::{c_char, c_int, CStr, CString};
use std::fmt::{self, Write};

/// The log categories declared in every modelDescription.xml.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Discrete events, e.g. a controller's strategy switch.
    Events = 0,
    /// Messages that accompany an `fmi2Warning`.
    StatusWarning = 1,
    /// Messages that accompany an `fmi2Error` or `fmi2Fatal`.
    StatusError = 2,
    /// Everything, including a trace of every API call.
    All = 3,
}

impl Category {
    pub const ALL: [Category; 4] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusError,
        Category::All,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusError => "logStatusError",
            Category::All => "logAll",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Events => "Discrete events such as a strategy switch or a clamped input",
            Category::StatusWarning => "Messages returned with fmi2Warning",
            Category::StatusError => {
                "Messages returned with fmi2Error or fmi2Fatal (always logged)"
            }
            Category::All => "Every message, including a trace of each FMI call",
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The importer's callback, in the form of its FMI version.
#[derive(Clone, Copy)]
enum Sink {
    Fmi2(unsafe extern "C" fn(ComponentEnvironment, FmiString, c_int, FmiString, FmiString, ...)),
    Fmi3(unsafe extern "C" fn(ComponentEnvironment, c_int, FmiString, FmiString)),
}

/// Where log lines go: the importer's callback, filtered by category.
pub struct Logger {
    sink: Option<Sink>,
    environment: ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; 4],
    line: String,
    escaped: Vec<u8>,
}

// SAFETY: the environment pointer is only handed back to the importer's own
// callback; FMI forbids concurrent calls on one instance, so moving the logger
// between threads (as libcosim does) is sound.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for `instance_name`. With `logging_on` every category is
    /// enabled; without it only the status categories (warnings and errors).
    pub fn new(
        callback: CallbackLogger,
        environment: ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Logger {
        Logger {
            sink: callback.map(Sink::Fmi2),
            environment,
            instance_name,
            enabled: [logging_on, true, true, logging_on],
            line: String::with_capacity(256),
            escaped: Vec::with_capacity(256),
        }
    }

    /// A logger for an FMI 3.0 instance (`fmi3LogMessageCallback`).
    pub fn new_fmi3(
        callback: LogMessageCallback,
        environment: ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Logger {
        let mut logger = Logger::new(None, environment, instance_name, logging_on);
        logger.sink = callback.map(Sink::Fmi3);
        logger
    }

    /// A logger that drops everything (tests, tools).
    pub fn silent() -> Logger {
        Logger::new(None, std::ptr::null_mut(), CString::default(), false)
    }

    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// `fmi2SetDebugLogging`: with no categories, switch all of them; otherwise
    /// the named ones. Unknown names are rejected before anything changes.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; 4];
            return Ok(());
        }
        let mut parsed = Vec::with_capacity(categories.len());
        for name in categories {
            match Category::from_name(name) {
                Some(c) => parsed.push(c),
                None => {
                    return Err(format!(
                        "unknown log category \"{name}\" (known: logEvents, logStatusWarning, logStatusError, logAll)"
                    ))
                }
            }
        }
        for c in parsed {
            self.enabled[c as usize] = on;
        }
        Ok(())
    }

    /// Whether a message of this category and status would reach the importer.
    /// Errors are always delivered: a host must learn why a call failed.
    pub fn is_enabled(&self, category: Category, status: Status) -> bool {
        self.sink.is_some()
            && (status >= Status::Error
                || self.enabled[category as usize]
                || self.enabled[Category::All as usize])
    }

    /// Log a pre-formatted message. Does nothing (and formats nothing) when filtered.
    pub fn log(&mut self, status: Status, category: Category, args: fmt::Arguments<'_>) {
        if !self.is_enabled(category, status) {
            return;
        }
        let Some(sink) = self.sink else {
            return;
        };
        self.line.clear();
        let _ = self.line.write_fmt(args);
        self.escaped.clear();
        let printf_format = matches!(sink, Sink::Fmi2(_));
        for &b in self.line.as_bytes() {
            match b {
                b'%' if printf_format => self.escaped.extend_from_slice(b"%%"),
                0 => self.escaped.push(b'?'),
                _ => self.escaped.push(b),
            }
        }
        self.escaped.push(0);
        let category_name: &CStr = match category {
            Category::Events => c"logEvents",
            Category::StatusWarning => c"logStatusWarning",
            Category::StatusError => c"logStatusError",
            Category::All => c"logAll",
        };
        // SAFETY: every pointer is a NUL-terminated string that outlives the
        // call; the importer promised a logger with this signature.
        let message = self.escaped.as_ptr() as *const c_char;
        unsafe {
            match sink {
                Sink::Fmi2(callback) => callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status as c_int,
                    category_name.as_ptr(),
                    message,
                ),
                Sink::Fmi3(callback) => callback(
                    self.environment,
                    status as c_int,
                    category_name.as_ptr(),
                    message,
                ),
            }
        }
    }

    pub fn error(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Error, Category::StatusError, args);
    }

    pub fn warning(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Warning, Category::StatusWarning, args);
    }

    pub fn event(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Ok, Category::Events, args);
    }

    pub fn trace(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Ok, Category::All, args);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the importer's callback received (environment as an address).
    type Seen = std::sync::Mutex<Vec<(usize, String, i32, String, String)>>;

    unsafe extern "C" fn capture(
        env: ComponentEnvironment,
        instance: *const c_char,
        status: i32,
        category: *const c_char,
        message: *const c_char,
    ) {
        // SAFETY: the logger passes NUL-terminated strings; `env` is a `Seen`.
        let text = |p| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
        let seen = unsafe { &*(env as *const Seen) };
        seen.lock().unwrap_or_else(|e| e.into_inner()).push((
            env as usize,
            text(instance),
            status,
            text(category),
            text(message),
        ));
    }

    fn capturing_logger(seen: &Seen, name: &CStr) -> Logger {
        type Plain = unsafe extern "C" fn(
            ComponentEnvironment,
            *const c_char,
            i32,
            *const c_char,
            *const c_char,
        );
        type Variadic = unsafe extern "C" fn(
            ComponentEnvironment,
            *const c_char,
            i32,
            *const c_char,
            *const c_char,
            ...
        );
        // SAFETY: same leading parameters; the callee reads no variadic arguments.
        let callback = unsafe { std::mem::transmute::<Plain, Variadic>(capture) };
        let env = seen as *const Seen as ComponentEnvironment;
        Logger::new(Some(callback), env, name.to_owned(), true)
    }

    #[test]
    fn percent_is_doubled_nul_replaced_name_and_environment_passed_through() {
        let seen = Seen::default();
        let name = c"inst %s 100%";
        let mut log = capturing_logger(&seen, name);
        log.error(format_args!("fmi2X: 50% of {}%d done", "%s"));
        log.event(format_args!("nul\0byte"));
        log.warning(format_args!("no percent"));
        let env = &seen as *const Seen as usize;
        let seen = seen.into_inner().unwrap();
        assert_eq!(
            seen,
            vec![
                (
                    env,
                    "inst %s 100%".into(),
                    Status::Error as i32,
                    "logStatusError".into(),
                    "fmi2X: 50%% of %%s%%d done".into()
                ),
                (
                    env,
                    "inst %s 100%".into(),
                    0,
                    "logEvents".into(),
                    "nul?byte".into()
                ),
                (
                    env,
                    "inst %s 100%".into(),
                    Status::Warning as i32,
                    "logStatusWarning".into(),
                    "no percent".into()
                ),
            ]
        );
    }

    #[test]
    fn errors_are_delivered_with_every_category_off() {
        let seen = Seen::default();
        let mut log = capturing_logger(&seen, c"quiet");
        log.set_debug_logging(false, &[]).unwrap();
        log.event(format_args!("dropped"));
        log.warning(format_args!("dropped"));
        log.error(format_args!("kept"));
        let seen = seen.into_inner().unwrap();
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].4, "kept");
    }

    #[test]
    fn unknown_category_changes_nothing() {
        let mut log = Logger::silent();
        log.set_debug_logging(false, &[]).unwrap();
        assert!(log
            .set_debug_logging(true, &["logEvents", "logNope"])
            .is_err());
        assert!(!log.enabled[Category::Events as usize]);
        log.set_debug_logging(true, &["logEvents"]).unwrap();
        assert!(log.enabled[Category::Events as usize]);
        assert!(!log.enabled[Category::All as usize]);
    }
}
