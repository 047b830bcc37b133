//! The C API through which Python drives the engine (ctypes): open a wired
//! pair of FMUs from a JSON configuration, run experiments into the
//! caller's buffers, read the failure message, close. Every entry point
//! null-checks its pointers and catches panics.

use crate::connection_map::{json_value, ConnectionMap};
use crate::master::{Master, ParameterGroup, Records, Run, Value, BLOCKS};
use crate::Fmu;
use serde::Deserialize;
use std::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// Version of [`RunArgs`], [`RunOutcome`] and the JSON formats; bump on any change.
pub const ABI_VERSION: u32 = 3;

/// [`cosim_engine_run`]: the run completed.
pub const RUN_COMPLETED: c_int = 0;
/// [`cosim_engine_run`]: the run failed; [`cosim_engine_message`] says why.
pub const RUN_FAILED: c_int = 1;
/// [`cosim_engine_run`]: the arguments were refused before any FMI call.
pub const RUN_INVALID_ARGUMENTS: c_int = -1;

/// An engine: the wired master, the plant's connection map and the message
/// of its last failure.
pub struct Engine {
    master: Master,
    connection_map: ConnectionMap,
    message: String,
}

#[derive(Deserialize)]
struct FmuConfig {
    directory: PathBuf,
    instance_name: String,
    #[serde(default)]
    logging_on: bool,
}

#[derive(Deserialize)]
struct Config {
    plant: FmuConfig,
    controller: FmuConfig,
    /// The plant's connection map: the document (the format of
    /// `scripts/auvsim/connection_map.py`), or the path of a `.json` or
    /// `.toml` map file.
    connection_map: serde_json::Value,
    /// The file a map document came from (named in messages).
    #[serde(default)]
    connection_map_source: Option<PathBuf>,
    /// Append every log line of both FMUs to this file as it arrives.
    #[serde(default)]
    log_file: Option<PathBuf>,
}

impl Engine {
    /// Open from the JSON configuration (see `scripts/auvsim/engine.py`).
    /// A connection map that is malformed or does not fit the plant is
    /// refused with a message starting "connection map".
    pub fn open(config: &str) -> Result<Engine, String> {
        let config: Config =
            serde_json::from_str(config).map_err(|e| format!("engine configuration: {e}"))?;
        let connection_map = match &config.connection_map {
            serde_json::Value::String(path) => ConnectionMap::load(path),
            document => {
                ConnectionMap::from_value(document, config.connection_map_source.as_deref())
            }
        }
        .and_then(|map| map.fixed_values().map(|_| map))
        .map_err(|e| format!("connection map: {e}"))?;
        let log_file = config.log_file.as_deref();
        let open =
            |c: &FmuConfig| Fmu::open(&c.directory, &c.instance_name, c.logging_on, log_file);
        let plant = open(&config.plant)?;
        let controller = open(&config.controller)?;
        connection_map.check(&plant.description)?;
        Ok(Engine {
            master: Master::new(plant, controller, &connection_map.roles())?,
            connection_map,
            message: String::new(),
        })
    }
}

/// The arguments of one run. Series hold `steps + 1` values; `records[i]`
/// points to `(steps / record_stride + 1) x len(layout[i])` values of block
/// `i` (f64 for the Real blocks, `int` for the others), or is NULL when that
/// is zero.
#[repr(C)]
pub struct RunArgs {
    /// JSON: `{"plant_if_declared": [[name, value], ...], "plant": [...],
    /// "controller": [...]}` (each optional), the plant's with canonical
    /// names: the engine sets the map's fixed parameters, then those of
    /// `plant_if_declared` the plant declares and those of `plant`, both
    /// translated by the connection map, then the controller's.
    pub parameters_json: *const c_char,
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub steps: usize,
    /// Record every `record_stride`-th communication point (1: all); it
    /// divides `steps`.
    pub record_stride: usize,
    pub reference: *const f64,
    pub sea_state: *const i32,
    pub controller_sea_state: *const i32,
    pub records: [*mut std::ffi::c_void; 10],
    /// NULL, or where the engine writes the communication time before each
    /// step (a shared page lets a supervisor tell where a crashed run was).
    pub progress: *mut f64,
    /// Non-zero: measure the time inside FMI calls ([`RunOutcome::fmu_ns`]).
    pub measure: c_int,
}

/// What a run did.
#[repr(C)]
#[derive(Default)]
pub struct RunOutcome {
    /// [`crate::master::Phase::code`] of a failure, 0 otherwise.
    pub phase: c_int,
    pub step: usize,
    pub time: f64,
    /// The failed call's `fmi2Status`, -1 for a check of the engine's own.
    pub status: c_int,
    pub fmu_ns: u64,
    pub calls: u64,
}

/// The canonical parameters of a run (see [`RunArgs::parameters_json`]).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Parameters {
    #[serde(default)]
    plant_if_declared: Vec<(String, serde_json::Value)>,
    #[serde(default)]
    plant: Vec<(String, serde_json::Value)>,
    #[serde(default)]
    controller: Vec<(String, serde_json::Value)>,
}

fn values(pairs: Vec<(String, serde_json::Value)>) -> Result<Vec<(String, Value)>, String> {
    pairs
        .into_iter()
        .map(|(name, value)| match json_value(&value) {
            Some(v) => Ok((name, v)),
            None => Err(format!(
                "parameter {name}: {value} is not a number or boolean"
            )),
        })
        .collect()
}

fn parse_parameters(engine: &Engine, json: &str) -> Result<Vec<ParameterGroup>, String> {
    let p: Parameters = serde_json::from_str(json).map_err(|e| format!("parameters: {e}"))?;
    engine.connection_map.parameter_groups(
        &engine.master.plant.description,
        &values(p.plant_if_declared)?,
        &values(p.plant)?,
        &values(p.controller)?,
    )
}

/// Copy `text` into `buffer` (NUL-terminated, truncated to `len - 1` bytes)
/// and return the length it needs without the NUL.
///
/// # Safety
/// `buffer` is NULL or holds `len` bytes.
unsafe fn write_text(text: &str, buffer: *mut c_char, len: usize) -> usize {
    if !buffer.is_null() && len > 0 {
        let n = text.len().min(len - 1);
        // SAFETY: the caller owns `len` bytes at `buffer`.
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr() as *const c_char, buffer, n);
            *buffer.add(n) = 0;
        }
    }
    text.len()
}

/// `ABI_VERSION`, and the sizes of the structs, for the caller's layout check.
#[no_mangle]
pub extern "C" fn cosim_engine_abi_version() -> u32 {
    ABI_VERSION
}

#[no_mangle]
pub extern "C" fn cosim_engine_run_args_size() -> usize {
    size_of::<RunArgs>()
}

#[no_mangle]
pub extern "C" fn cosim_engine_run_outcome_size() -> usize {
    size_of::<RunOutcome>()
}

/// Open an engine; NULL on failure, with the reason in `error`.
///
/// # Safety
/// `config_json` is a NUL-terminated string; `error` is NULL or holds `error_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn cosim_engine_open(
    config_json: *const c_char,
    error: *mut c_char,
    error_len: usize,
) -> *mut Engine {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if config_json.is_null() {
            return Err("the configuration is NULL".to_string());
        }
        // SAFETY: a NUL-terminated string from the caller.
        let config = unsafe { CStr::from_ptr(config_json) }
            .to_str()
            .map_err(|_| "the configuration is not UTF-8".to_string())?;
        Engine::open(config)
    }));
    let message = match result {
        Ok(Ok(engine)) => return Box::into_raw(Box::new(engine)),
        Ok(Err(message)) => message,
        Err(_) => "internal error while opening the engine".to_string(),
    };
    // SAFETY: the caller's buffer.
    unsafe { write_text(&message, error, error_len) };
    std::ptr::null_mut()
}

/// The names of each recorded block, as a JSON object `{block: [names]}`
/// (the length it needs is returned; call again with a larger buffer).
///
/// # Safety
/// `engine` is NULL or live; `buffer` is NULL or holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn cosim_engine_layout(
    engine: *mut Engine,
    buffer: *mut c_char,
    len: usize,
) -> usize {
    if engine.is_null() {
        return 0;
    }
    // SAFETY: a live engine from cosim_engine_open.
    let engine = unsafe { &*engine };
    let layout: serde_json::Map<String, serde_json::Value> = BLOCKS
        .iter()
        .zip(engine.master.layout())
        .map(|(block, names)| (block.to_string(), serde_json::json!(names)))
        .collect();
    let text = serde_json::Value::Object(layout).to_string();
    // SAFETY: the caller's buffer.
    unsafe { write_text(&text, buffer, len) }
}

/// Run one experiment ([`RUN_COMPLETED`], [`RUN_FAILED`] or [`RUN_INVALID_ARGUMENTS`]).
///
/// # Safety
/// `engine` is NULL or live; `args` and `outcome` point to the structs, and
/// every pointer in `args` to what [`RunArgs`] says.
#[no_mangle]
pub unsafe extern "C" fn cosim_engine_run(
    engine: *mut Engine,
    args: *const RunArgs,
    outcome: *mut RunOutcome,
) -> c_int {
    if engine.is_null() || args.is_null() || outcome.is_null() {
        return RUN_INVALID_ARGUMENTS;
    }
    // SAFETY: live, exclusive for the call (one thread drives an engine).
    let (engine, args) = unsafe { (&mut *engine, &*args) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the pointers of `args`, as the caller promised.
        unsafe { run(engine, args) }
    }));
    let (code, result) = match result {
        Ok(r) => r,
        Err(_) => {
            engine.message = "internal error in the engine (a panic)".into();
            (RUN_FAILED, RunOutcome::default())
        }
    };
    // SAFETY: the caller's struct.
    unsafe { *outcome = result };
    code
}

/// # Safety
/// As [`cosim_engine_run`].
unsafe fn run(engine: &mut Engine, args: &RunArgs) -> (c_int, RunOutcome) {
    let invalid = |engine: &mut Engine, message: String| {
        engine.message = message;
        (RUN_INVALID_ARGUMENTS, RunOutcome::default())
    };
    let json = if args.parameters_json.is_null() {
        Ok("{}")
    } else {
        // SAFETY: a NUL-terminated string.
        unsafe { CStr::from_ptr(args.parameters_json) }
            .to_str()
            .map_err(|_| "the parameters are not UTF-8".to_string())
    };
    let parameters = match json.and_then(|json| parse_parameters(engine, json)) {
        Ok(p) => p,
        Err(e) => return invalid(engine, e),
    };
    let rows = args.steps.saturating_add(1);
    // SAFETY (the slices below): the caller owns arrays of these lengths.
    let series = |ptr: *const f64| {
        (!ptr.is_null()).then(|| unsafe { std::slice::from_raw_parts(ptr, rows) })
    };
    let codes = |ptr: *const i32| {
        (!ptr.is_null()).then(|| unsafe { std::slice::from_raw_parts(ptr, rows) })
    };
    let (Some(reference), Some(sea_state), Some(controller_sea_state)) = (
        series(args.reference),
        codes(args.sea_state),
        codes(args.controller_sea_state),
    ) else {
        return invalid(engine, "a per-step series is NULL".into());
    };
    if args.record_stride == 0 || !args.steps.is_multiple_of(args.record_stride) {
        return invalid(
            engine,
            format!(
                "record_stride {} does not divide the {} steps",
                args.record_stride, args.steps
            ),
        );
    }
    let recorded_rows = args.steps / args.record_stride + 1;
    let widths: Vec<usize> = engine
        .master
        .layout()
        .iter()
        .map(|names| names.len() * recorded_rows)
        .collect();
    for (i, &width) in widths.iter().enumerate() {
        if width > 0 && args.records[i].is_null() {
            return invalid(engine, format!("the {} record is NULL", BLOCKS[i]));
        }
    }
    // SAFETY (both): non-NULL where the width is not zero (checked above);
    // the caller owns that many values of the block's type there.
    let (real, int) = unsafe { (record::<f64>(args, &widths), record::<i32>(args, &widths)) };
    let mut records = Records {
        real: [real(0), real(2), real(5), real(7)],
        integer: [int(1), int(3), int(4), int(6), int(8), int(9)],
    };
    let spec = Run {
        start_time: args.start_time,
        stop_time: args.stop_time,
        step_size: args.step_size,
        steps: args.steps,
        record_stride: args.record_stride,
        reference,
        sea_state,
        controller_sea_state,
        parameters: &parameters,
    };
    engine.master.measure = args.measure != 0;
    engine
        .master
        .set_progress((!args.progress.is_null()).then_some(args.progress));
    let result = engine.master.run(&spec, &mut records);
    engine.master.set_progress(None);
    match result {
        Ok(stats) => {
            engine.message.clear();
            (
                RUN_COMPLETED,
                RunOutcome {
                    fmu_ns: stats.fmu_ns,
                    calls: stats.calls,
                    ..RunOutcome::default()
                },
            )
        }
        Err(failure) => {
            engine.message = failure.message;
            (
                RUN_FAILED,
                RunOutcome {
                    phase: failure.phase.code(),
                    step: failure.step,
                    time: failure.time,
                    status: failure.status,
                    ..RunOutcome::default()
                },
            )
        }
    }
}

/// A function that gives block `i`'s record as a slice of `widths[i]` values.
///
/// # Safety
/// `args.records[i]` is non-NULL wherever `widths[i] > 0` and holds that
/// many `T`; the slices are used only during the run.
unsafe fn record<'a, T>(
    args: &'a RunArgs,
    widths: &'a [usize],
) -> impl Fn(usize) -> &'a mut [T] + 'a {
    move |i| {
        if widths[i] == 0 {
            &mut []
        } else {
            // SAFETY: the function's contract.
            unsafe { std::slice::from_raw_parts_mut(args.records[i] as *mut T, widths[i]) }
        }
    }
}

/// The message of the last failed or refused run (the length it needs).
///
/// # Safety
/// `engine` is NULL or live; `buffer` is NULL or holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn cosim_engine_message(
    engine: *mut Engine,
    buffer: *mut c_char,
    len: usize,
) -> usize {
    if engine.is_null() {
        return 0;
    }
    // SAFETY: a live engine; the caller's buffer.
    unsafe { write_text(&(*engine).message, buffer, len) }
}

/// Free both instances and unload both FMUs.
///
/// # Safety
/// `engine` is NULL or live and not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn cosim_engine_close(engine: *mut Engine) {
    if engine.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in cosim_engine_open.
        drop(unsafe { Box::from_raw(engine) });
    }));
}
