//! FMI 2.0 ABI conformance checks of a built FMU binary (feature `loader`).
//!
//! Every check `dlopen`s the shared library and drives it only through its C
//! symbols, as an importer would. The model type `M` is used for metadata
//! only: the variable table picks the variables to exercise and
//! [`Model::GUID`] gives the GUID. Each check panics with a message that
//! names the failing call, the expected and actual status, and the log.
//!
//! A model crate runs each check as its own test:
//!
//! ```ignore
//! use fmi2::conformance as abi;
//! fn library() -> std::path::PathBuf { abi::cdylib_path("fmu_plant") }
//! #[test]
//! fn exports() { abi::exported_symbols::<fmu_plant::Plant>(&library()) }
//! ```
//!
//! Trajectories are compared bit for bit (`f64::to_bits`): a restored state,
//! a reset instance or a thread must reproduce the future exactly.

use crate::description;
use crate::export::EXPORTED_FUNCTIONS;
use crate::fmu_state;
use crate::loader::{self, Library, LogRecord, Slave, StateHandle};
use crate::model::Model;
use crate::types::{status_kind, CallbackFunctions, Component, FmuState, Status};
use crate::variables::{Causality, OutOfRange, VarType, Variability, Variable};
use std::collections::BTreeSet;
use std::ffi::{c_char, c_int, CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

// ---- locating the binary ----------------------------------------------------

/// The cdylib of `crate_name` (underscores, e.g. `"fmu_plant"`) that `cargo test`
/// built for the running test binary, or, when `FMI2_BINARY_DIR` is set, the
/// file of that name in that folder (the packager's copies of the shipped
/// binaries: the platform tests check exactly what goes into the `.fmu`).
///
/// Cargo compiles a `crate-type = ["cdylib", "rlib"]` library once for both
/// types into `target/<profile>/deps/` next to the integration-test binary.
/// `cargo build` additionally copies it to `target/<profile>/`, but `cargo
/// test` does not refresh that copy, so it may be stale; this function never
/// uses it. The path follows `CARGO_TARGET_DIR` and `--target` because it is
/// derived from [`std::env::current_exe`].
pub fn cdylib_path(crate_name: &str) -> PathBuf {
    let file = format!(
        "{}{crate_name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    if let Some(dir) = std::env::var_os("FMI2_BINARY_DIR") {
        let path = Path::new(&dir).join(&file);
        assert!(
            path.is_file(),
            "FMI2_BINARY_DIR: {} not found",
            path.display()
        );
        return path;
    }
    let exe = std::env::current_exe().expect("current_exe");
    let deps = exe
        .parent()
        .expect("the test binary has a parent directory");
    let path = deps.join(&file);
    assert!(
        path.is_file(),
        "{} not found next to the test binary {}: cargo builds the cdylib there when the \
         test target depends on the library (crate-type = [\"cdylib\", \"rlib\"])",
        path.display(),
        exe.display()
    );
    path
}

/// Value reference of the variable called `name` (panics if there is none).
pub fn value_reference<M: Model>(name: &str) -> u32 {
    M::VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name}", M::MODEL_IDENTIFIER))
        .value_reference
}

// ---- the interface under test ---------------------------------------------

/// The variables a check drives and observes, picked from the table.
struct Interface<M: 'static> {
    /// The first Real input: set before every step so the trajectory moves.
    drive: &'static Variable<M>,
    /// The first Real output.
    output: &'static Variable<M>,
    real_outputs: Vec<u32>,
    integer_outputs: Vec<u32>,
    integer_input: Option<&'static Variable<M>>,
    fixed_parameter: Option<&'static Variable<M>>,
    /// A reference that no variable of any type has.
    unknown_vr: u32,
}

impl<M: Model> Interface<M> {
    fn new() -> Interface<M> {
        let vars = M::VARIABLES;
        let find = |pred: &dyn Fn(&Variable<M>) -> bool| vars.iter().find(|v| pred(v));
        let drive = find(&|v| v.causality == Causality::Input && v.var_type() == VarType::Real)
            .unwrap_or_else(|| panic!("{} has no Real input to drive", M::MODEL_IDENTIFIER));
        let output = find(&|v| v.causality == Causality::Output && v.var_type() == VarType::Real)
            .unwrap_or_else(|| panic!("{} has no Real output to observe", M::MODEL_IDENTIFIER));
        let outputs = |ty: VarType| -> Vec<u32> {
            vars.iter()
                .filter(|v| v.causality == Causality::Output && v.var_type() == ty)
                .map(|v| v.value_reference)
                .collect()
        };
        let mut unknown_vr = 99_999;
        while vars.iter().any(|v| v.value_reference == unknown_vr) {
            unknown_vr += 1;
        }
        Interface {
            drive,
            output,
            real_outputs: outputs(VarType::Real),
            integer_outputs: outputs(VarType::Integer),
            integer_input: find(&|v| {
                v.causality == Causality::Input && v.var_type() == VarType::Integer
            }),
            fixed_parameter: find(&|v| {
                v.causality == Causality::Parameter
                    && v.variability == Variability::Fixed
                    && v.var_type() == VarType::Real
            }),
            unknown_vr,
        }
    }

    /// The drive input at step `k` of run `variant`: non-zero, slowly varying,
    /// inside the variable's range.
    // Compared only within one process: the platform sin is fine here.
    #[allow(clippy::disallowed_methods)]
    fn drive_value(&self, variant: u32, k: u64) -> f64 {
        let x = 0.1 + 0.05 * variant as f64 + 0.08 * (0.05 * k as f64).sin();
        x.clamp(
            self.drive.min.unwrap_or(f64::NEG_INFINITY),
            self.drive.max.unwrap_or(f64::INFINITY),
        )
    }

    /// A Real reference that is not also an Integer reference.
    fn real_vr_not_integer(&self) -> u32 {
        let integers: BTreeSet<u32> = M::VARIABLES
            .iter()
            .filter(|v| v.var_type() == VarType::Integer)
            .map(|v| v.value_reference)
            .collect();
        M::VARIABLES
            .iter()
            .filter(|v| v.var_type() == VarType::Real)
            .map(|v| v.value_reference)
            .find(|vr| !integers.contains(vr))
            .expect("a Real reference that no Integer variable uses")
    }

    /// An Integer reference that is not also a Real reference.
    fn integer_vr_not_real(&self) -> Option<u32> {
        let reals: BTreeSet<u32> = M::VARIABLES
            .iter()
            .filter(|v| v.var_type() == VarType::Real)
            .map(|v| v.value_reference)
            .collect();
        M::VARIABLES
            .iter()
            .filter(|v| v.var_type() == VarType::Integer)
            .map(|v| v.value_reference)
            .find(|vr| !reals.contains(vr))
    }
}

/// All outputs after a step, as bits (Reals via `to_bits`, Integers widened).
type Row = Vec<u64>;

// ---- small wrappers over the raw API -----------------------------------------

fn load(path: &Path) -> Library {
    Library::load(path).unwrap_or_else(|e| panic!("cannot load the FMU binary: {e}"))
}

fn instance<'l, M: Model>(library: &'l Library, name: &str) -> Slave<'l> {
    Slave::instantiate(library, name, M::GUID, true).unwrap_or_else(|log| {
        panic!(
            "fmi2Instantiate of {} returned NULL (is the binary from another build?): {}",
            M::MODEL_IDENTIFIER,
            show(&log)
        )
    })
}

fn show(log: &[LogRecord]) -> String {
    if log.is_empty() {
        return "<no log lines>".into();
    }
    log.iter()
        .map(|r| {
            format!(
                "\n    [{} status {} {}] {}",
                r.instance, r.status, r.category, r.message
            )
        })
        .collect()
}

fn st(code: c_int) -> Status {
    loader::status(code)
}

/// Run `call` with a clean log and check its status and log line.
///
/// `Ok` must log nothing at warning level or above. Any other status must
/// come with a line that starts with `"{function}:"` and contains every
/// needle; for `fmi2Warning` and `fmi2Error` the line carries that status and
/// category (`logStatusWarning`, `logStatusError`).
#[track_caller]
fn expect(
    s: &Slave,
    what: &str,
    want: Status,
    function: &str,
    needles: &[&str],
    call: impl FnOnce() -> Status,
) {
    let _ = s.take_log();
    let got = call();
    let log = s.take_log();
    check_logged(&log, what, got, want, function, needles);
}

#[track_caller]
fn check_logged(
    log: &[LogRecord],
    what: &str,
    got: Status,
    want: Status,
    function: &str,
    needles: &[&str],
) {
    assert_eq!(
        got,
        want,
        "{what}: expected {}, got {}; log:{}",
        want.name(),
        got.name(),
        show(log)
    );
    if want == Status::Ok {
        assert!(
            log.iter().all(|r| r.status < Status::Warning as c_int),
            "{what}: returned fmi2OK but logged a warning or error:{}",
            show(log)
        );
        return;
    }
    let prefix = format!("{function}:");
    let line = log
        .iter()
        .find(|r| r.message.starts_with(&prefix) && needles.iter().all(|n| r.message.contains(n)));
    let Some(line) = line else {
        panic!(
            "{what}: returned {} but no log line starts with {prefix:?} and contains {needles:?}; \
             log:{}",
            got.name(),
            show(log)
        );
    };
    let category = match want {
        Status::Warning => Some("logStatusWarning"),
        Status::Error | Status::Fatal => Some("logStatusError"),
        _ => None,
    };
    if let Some(category) = category {
        assert!(
            line.status == want as c_int && line.category == category,
            "{what}: the line for {} has status {} / category {}: {}",
            want.name(),
            line.status,
            line.category,
            line.message
        );
    }
}

#[track_caller]
fn ok(s: &Slave, what: &str, call: impl FnOnce() -> Status) {
    expect(s, what, Status::Ok, "", &[], call);
}

/// One row of a table of calls: the FMI function it calls (which must log
/// the line), the case (may be empty) and the call.
type Call<'a> = (&'a str, &'a str, &'a dyn Fn() -> Status);

/// [`expect`] for every row of `calls`, in order: each returns `want` and,
/// unless that is `fmi2OK`, logs a line from its function with every needle.
/// A failure is named "function case context" (empty parts left out).
#[track_caller]
fn expect_each(s: &Slave, want: Status, needles: &[&str], context: &str, calls: &[Call]) {
    for &(function, case, call) in calls {
        let what: Vec<&str> = [function, case, context]
            .into_iter()
            .filter(|p| !p.is_empty())
            .collect();
        expect(s, &what.join(" "), want, function, needles, call);
    }
}

fn setup(s: &Slave, start: f64, stop: Option<f64>) -> Status {
    // SAFETY: live component.
    st(unsafe {
        (s.api.setup_experiment)(
            s.component,
            0,
            0.0,
            start,
            stop.is_some() as c_int,
            stop.unwrap_or(0.0),
        )
    })
}

fn enter_init(s: &Slave) -> Status {
    // SAFETY: live component.
    st(unsafe { (s.api.enter_initialization_mode)(s.component) })
}

fn exit_init(s: &Slave) -> Status {
    // SAFETY: live component.
    st(unsafe { (s.api.exit_initialization_mode)(s.component) })
}

fn terminate(s: &Slave) -> Status {
    // SAFETY: live component.
    st(unsafe { (s.api.terminate)(s.component) })
}

fn cancel_step(s: &Slave) -> Status {
    // SAFETY: live component.
    st(unsafe { (s.api.cancel_step)(s.component) })
}

#[track_caller]
fn initialize(s: &Slave) {
    ok(s, "setup + enter + exit initialization", || s.initialize());
}

/// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
#[track_caller]
fn fmu_time(s: &Slave) -> f64 {
    let mut t = f64::NAN;
    // SAFETY: live component, writable value.
    let status = st(unsafe {
        (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut t)
    });
    assert_eq!(
        status,
        Status::Ok,
        "fmi2GetRealStatus(fmi2LastSuccessfulTime): {}",
        show(&s.take_log())
    );
    t
}

#[track_caller]
fn get_real1(s: &Slave, vr: u32) -> f64 {
    let (status, v) = s.get_real(&[vr]);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2GetReal(vr {vr}): {}",
        show(&s.take_log())
    );
    v[0]
}

#[track_caller]
fn get_integer1(s: &Slave, vr: u32) -> i32 {
    let (status, v) = s.get_integer(&[vr]);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2GetInteger(vr {vr}): {}",
        show(&s.take_log())
    );
    v[0]
}

/// `v = value` (a Real or an Integer variable) is refused with `fmi2Error`
/// and a line from its setter with every needle, and `v` keeps its value.
#[track_caller]
fn refuse_set<M: Model>(s: &Slave, v: &Variable<M>, value: f64, what: &str, needles: &[&str]) {
    let vr = [v.value_reference];
    // Bits to compare exactly, text for the message.
    let read = || match v.var_type() {
        VarType::Real => {
            let x = get_real1(s, vr[0]);
            (x.to_bits(), format!("{x:e} (bits {:#018x})", x.to_bits()))
        }
        VarType::Integer => {
            let i = get_integer1(s, vr[0]);
            (i as u64, i.to_string())
        }
        VarType::Boolean => panic!("{what}: {} is a Boolean", v.name),
    };
    let before = read();
    if v.var_type() == VarType::Real {
        expect(s, what, Status::Error, "fmi2SetReal", needles, || {
            s.set_real(&vr, &[value])
        });
    } else {
        expect(s, what, Status::Error, "fmi2SetInteger", needles, || {
            s.set_integer(&vr, &[value as i32])
        });
    }
    let after = read();
    assert!(
        after.0 == before.0,
        "{what}: refused, but {} changed from {} to {}",
        v.name,
        before.1,
        after.1
    );
}

fn set_debug_logging(s: &Slave, on: bool, categories: &[&str]) -> Status {
    let owned: Vec<CString> = categories
        .iter()
        .map(|c| CString::new(*c).unwrap())
        .collect();
    let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
    // SAFETY: an array of n NUL-terminated strings.
    st(unsafe {
        (s.api.set_debug_logging)(
            s.component,
            on as c_int,
            pointers.len(),
            if pointers.is_empty() {
                null()
            } else {
                pointers.as_ptr()
            },
        )
    })
}

/// `fmi2GetFMUstate` into `*state` (which may name a snapshot to update).
fn get_state_into(s: &Slave, state: &mut FmuState) -> Status {
    // SAFETY: writable pointer.
    st(unsafe { (s.api.get_fmu_state)(s.component, state) })
}

fn free_state(s: &Slave, state: &mut FmuState) -> Status {
    // SAFETY: writable pointer.
    st(unsafe { (s.api.free_fmu_state)(s.component, state) })
}

fn deserialize_into(s: &Slave, bytes: &[u8], state: &mut FmuState) -> Status {
    // SAFETY: a buffer of bytes.len() bytes and a writable state pointer.
    st(unsafe {
        (s.api.deserialize_fmu_state)(
            s.component,
            bytes.as_ptr() as *const c_char,
            bytes.len(),
            state,
        )
    })
}

#[track_caller]
fn take_state(s: &Slave) -> StateHandle {
    let (status, handle) = s.get_state();
    assert_eq!(
        status,
        Status::Ok,
        "fmi2GetFMUstate: {}",
        show(&s.take_log())
    );
    assert!(!handle.0.is_null(), "fmi2GetFMUstate returned NULL");
    handle
}

#[track_caller]
fn serialize(s: &Slave, state: StateHandle) -> Vec<u8> {
    s.serialize(state).unwrap_or_else(|status| {
        panic!(
            "fmi2SerializeFMUstate: {}: {}",
            status.name(),
            show(&s.take_log())
        )
    })
}

/// The outputs now.
#[track_caller]
fn observe<M: Model>(s: &Slave, iface: &Interface<M>) -> Row {
    let (status, reals) = s.get_real(&iface.real_outputs);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2GetReal(outputs): {}",
        show(&s.take_log())
    );
    let (status, integers) = s.get_integer(&iface.integer_outputs);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2GetInteger(outputs): {}",
        show(&s.take_log())
    );
    reals
        .iter()
        .map(|x| x.to_bits())
        .chain(integers.iter().map(|&i| i as u32 as u64))
        .collect()
}

/// Steps `k0..k0 + n` of size `h` from start time 0, setting the drive input
/// of `variant` before each; the outputs after every step.
#[track_caller]
fn run<M: Model>(
    s: &Slave,
    iface: &Interface<M>,
    variant: u32,
    k0: u64,
    n: u64,
    h: f64,
) -> Vec<Row> {
    let mut rows = Vec::with_capacity(n as usize);
    for k in k0..k0 + n {
        let value = iface.drive_value(variant, k);
        let status = s.set_real(&[iface.drive.value_reference], &[value]);
        assert_eq!(
            status,
            Status::Ok,
            "fmi2SetReal({} = {value}) before step {k}: {}",
            iface.drive.name,
            show(&s.take_log())
        );
        let status = s.do_step(k as f64 * h, h);
        assert_eq!(
            status,
            Status::Ok,
            "fmi2DoStep(t = {}, h = {h}) at step {k}: {}",
            k as f64 * h,
            show(&s.take_log())
        );
        rows.push(observe(s, iface));
    }
    rows
}

fn output_name<M: Model>(iface: &Interface<M>, column: usize) -> String {
    let vr = iface
        .real_outputs
        .iter()
        .chain(&iface.integer_outputs)
        .nth(column)
        .copied();
    M::VARIABLES
        .iter()
        .find(|v| {
            Some(v.value_reference) == vr
                && v.causality == Causality::Output
                && (column < iface.real_outputs.len()) == (v.var_type() == VarType::Real)
        })
        .map_or_else(|| format!("column {column}"), |v| v.name.to_string())
}

/// Bit-exact comparison of two runs, naming the first difference.
#[track_caller]
fn assert_same<M: Model>(iface: &Interface<M>, what: &str, expected: &[Row], actual: &[Row]) {
    assert_eq!(expected.len(), actual.len(), "{what}: run lengths differ");
    for (step, (e, a)) in expected.iter().zip(actual).enumerate() {
        if let Some(column) = (0..e.len()).find(|&i| e[i] != a[i]) {
            let real = column < iface.real_outputs.len();
            let text = |bits: u64| {
                if real {
                    format!("{:e}", f64::from_bits(bits))
                } else {
                    (bits as u32 as i32).to_string()
                }
            };
            panic!(
                "{what}: output {} differs at row {step}: expected {} (bits {:#018x}), got {} \
                 (bits {:#018x})",
                output_name(iface, column),
                text(e[column]),
                e[column],
                text(a[column]),
                a[column]
            );
        }
    }
}

/// What lives at byte `offset` of a serialized state of `M`.
fn blob_field<M: Model>(offset: usize) -> String {
    let guid_len = M::GUID.len();
    let payload = 22 + guid_len;
    if offset < payload {
        return format!("frame header byte {offset}");
    }
    let mut at = payload + core_field::FIRST_VARIABLE;
    if offset < at {
        return format!("core field at payload byte {}", offset - payload);
    }
    for v in M::VARIABLES.iter().filter(|v| v.is_settable()) {
        let size = match v.var_type() {
            VarType::Real => 8,
            VarType::Integer => 4,
            VarType::Boolean => 1,
        };
        if offset < at + size {
            return format!("settable variable {} (vr {})", v.name, v.value_reference);
        }
        at += size;
    }
    format!("model state (Model::save_state) byte {}", offset - at)
}

/// Byte comparison of two state blobs of `M` that names the first
/// difference and the field it is in.
#[track_caller]
fn assert_same_bytes<M: Model>(what: &str, expected: &[u8], actual: &[u8]) {
    if expected == actual {
        return;
    }
    let differing: Vec<usize> = (0..expected.len().min(actual.len()))
        .filter(|&i| expected[i] != actual[i])
        .collect();
    let at = differing
        .first()
        .copied()
        .unwrap_or(expected.len().min(actual.len()));
    let window = |b: &[u8]| b[at.min(b.len())..(at + 8).min(b.len())].to_vec();
    let fields: BTreeSet<String> = differing.iter().map(|&i| blob_field::<M>(i)).collect();
    panic!(
        "{what}: blobs differ ({} vs {} bytes, {} differing bytes in {fields:?}); first \
         difference at offset {at}: expected {:02x?}, got {:02x?}",
        expected.len(),
        actual.len(),
        differing.len(),
        window(expected),
        window(actual)
    );
}

/// Guard against vacuous comparisons: some Real output must move.
#[track_caller]
fn assert_nontrivial<M: Model>(iface: &Interface<M>, rows: &[Row]) {
    let moving = (0..iface.real_outputs.len()).any(|i| rows.iter().any(|r| r[i] != rows[0][i]));
    assert!(
        moving,
        "no Real output of {} changed while {} was driven: the trajectory is trivial and \
         comparisons would prove nothing",
        M::MODEL_IDENTIFIER,
        iface.drive.name
    );
}

/// A fresh instance, initialized, after `n` driven steps of `h`.
fn reference_run<M: Model>(library: &Library, iface: &Interface<M>, n: u64, h: f64) -> Vec<Row> {
    let s = instance::<M>(library, "reference");
    initialize(&s);
    let rows = run(&s, iface, 0, 0, n, h);
    assert_nontrivial(iface, &rows);
    rows
}

/// The FMU time after `k` steps of `h` from 0, as the core keeps it (whole ns).
fn ns_time(k: u64, h: f64) -> f64 {
    (k * (h * 1e9).round() as u64) as f64 / 1e9
}

fn nominal_step<M: Model>() -> f64 {
    M::DEFAULT_EXPERIMENT.step_size
}

/// An instance of the library whose component was made by a raw
/// `fmi2Instantiate` call (freed on drop).
struct Raw<'l> {
    api: &'l loader::Api,
    component: Component,
}

impl Drop for Raw<'_> {
    fn drop(&mut self) {
        // SAFETY: a live component, not used afterwards.
        unsafe { (self.api.free_instance)(self.component) }
    }
}

/// `fmi2Instantiate` with raw arguments (NULL for `None`); `None` for NULL.
fn raw_instantiate<'l>(
    lib: &'l Library,
    name: Option<&CStr>,
    fmu_type: c_int,
    guid: Option<&CStr>,
    resources: Option<&CStr>,
    functions: *const CallbackFunctions,
) -> Option<Raw<'l>> {
    let opt = |s: Option<&CStr>| s.map_or(null(), |s| s.as_ptr());
    // SAFETY: strings are NUL-terminated or NULL; `functions` is NULL or valid.
    let c = unsafe {
        (lib.api.instantiate)(
            opt(name),
            fmu_type,
            opt(guid),
            opt(resources),
            functions,
            0,
            1,
        )
    };
    (!c.is_null()).then_some(Raw {
        api: &lib.api,
        component: c,
    })
}

// ---- 1. exported symbols --------------------------------------------------------

/// Names an FMI 2.0 co-simulation FMU must not export.
const NOT_EXPORTED: &[&str] = &[
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi3InstantiateCoSimulation",
    "fmi3GetVersion",
    "rust_eh_personality",
    "main",
];

/// The library resolves every one of [`EXPORTED_FUNCTIONS`] and nothing
/// else: no Model Exchange or FMI 3 names, and (`nm -D --defined-only`, if
/// `nm` is installed) its defined dynamic symbols are exactly those 34
/// functions. `fmi2GetVersion` is "2.0", `fmi2GetTypesPlatform` "default", and
/// the binary accepts `M`'s GUID.
pub fn exported_symbols<M: Model>(library: &Path) {
    let names: BTreeSet<&str> = EXPORTED_FUNCTIONS.iter().copied().collect();
    assert_eq!(names.len(), 34, "EXPORTED_FUNCTIONS has duplicates");

    let lib = load(library); // resolves all 34 or fails
                             // SAFETY: both return static NUL-terminated strings.
    let (version, platform) = unsafe {
        (
            CStr::from_ptr((lib.api.get_version)()),
            CStr::from_ptr((lib.api.get_types_platform)()),
        )
    };
    assert_eq!(version, c"2.0", "fmi2GetVersion");
    assert_eq!(platform, c"default", "fmi2GetTypesPlatform");
    drop(instance::<M>(&lib, "guid-check"));

    // SAFETY: loading an FMU binary runs no initializers beyond Rust's runtime.
    let raw = unsafe { libloading::Library::new(library) }
        .unwrap_or_else(|e| panic!("{}: {e}", library.display()));
    for name in EXPORTED_FUNCTIONS {
        let symbol = format!("{name}\0");
        // SAFETY: only the address is looked up, never called.
        let found = unsafe { raw.get::<*const ()>(symbol.as_bytes()) };
        assert!(found.is_ok(), "{name} does not resolve");
    }
    for name in NOT_EXPORTED {
        let symbol = format!("{name}\0");
        // SAFETY: as above.
        let found = unsafe { raw.get::<*const ()>(symbol.as_bytes()) };
        assert!(
            found.is_err(),
            "{name} resolves: the binary exports more than FMI 2.0 co-simulation"
        );
    }

    let expected: BTreeSet<String> = names.iter().map(|s| s.to_string()).collect();
    if cfg!(windows) {
        let bytes = std::fs::read(library).unwrap_or_else(|e| panic!("{}: {e}", library.display()));
        let exported: BTreeSet<String> = pe_exported_names(&bytes)
            .unwrap_or_else(|e| panic!("{}: {e}", library.display()))
            .into_iter()
            .collect();
        assert_same_names(
            &expected,
            &exported,
            &format!("export table of {}", library.display()),
        );
        return;
    }

    let output = match std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library)
        .output()
    {
        Ok(output) => output,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("nm is not installed: skipped the nm -D --defined-only check");
            return;
        }
        Err(e) => panic!("running nm: {e}"),
    };
    assert!(
        output.status.success(),
        "nm -D --defined-only {} failed: {}",
        library.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    let mut text_symbols = BTreeSet::new();
    let mut other_symbols = Vec::new();
    for line in text.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let (kind, name) = match fields.as_slice() {
            [_, kind, name] => (*kind, *name),
            [kind, name] => (*kind, *name),
            _ => continue,
        };
        let name = name.split('@').next().unwrap_or(name);
        if matches!(kind, "T" | "t" | "i") {
            text_symbols.insert(name.to_string());
        } else {
            other_symbols.push(format!("{kind} {name}"));
        }
    }
    assert_same_names(
        &expected,
        &text_symbols,
        &format!("nm -D --defined-only {}", library.display()),
    );
    assert!(
        other_symbols.is_empty(),
        "nm -D --defined-only {}: unexpected non-function dynamic symbols {other_symbols:?}",
        library.display()
    );
}

/// Panics, naming `source`, unless `found` holds exactly the `expected` names.
fn assert_same_names(expected: &BTreeSet<String>, found: &BTreeSet<String>, source: &str) {
    let missing: Vec<_> = expected.difference(found).collect();
    let extra: Vec<_> = found.difference(expected).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{source}: missing {missing:?}, unexpected {extra:?}"
    );
}

/// The names in a PE (Windows DLL) export table.
pub fn pe_exported_names(dll: &[u8]) -> Result<Vec<String>, String> {
    let u16_at = |at: usize| -> Result<usize, String> {
        dll.get(at..at + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]) as usize)
            .ok_or_else(|| format!("truncated at byte {at}"))
    };
    let u32_at = |at: usize| -> Result<usize, String> {
        dll.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| format!("truncated at byte {at}"))
    };
    let pe = u32_at(0x3c)?;
    if dll.get(pe..pe + 4) != Some(b"PE\0\0") {
        return Err("no PE signature".into());
    }
    let sections = u16_at(pe + 6)?;
    let optional = pe + 24;
    if u16_at(optional)? != 0x20b {
        return Err("not a PE32+ (64-bit) image".into());
    }
    // Data directory 0 of a PE32+ optional header: the export table.
    let export_rva = u32_at(optional + 112)?;
    let section_table = optional + u16_at(pe + 20)?;
    let to_offset = |rva: usize| -> Result<usize, String> {
        for i in 0..sections {
            let header = section_table + 40 * i;
            let (size, address, raw) = (
                u32_at(header + 8)?,
                u32_at(header + 12)?,
                u32_at(header + 20)?,
            );
            if (address..address + size).contains(&rva) {
                return Ok(rva - address + raw);
            }
        }
        Err(format!("RVA {rva:#x} is in no section"))
    };
    if export_rva == 0 {
        return Ok(Vec::new());
    }
    let directory = to_offset(export_rva)?;
    let count = u32_at(directory + 24)?;
    let names = to_offset(u32_at(directory + 32)?)?;
    (0..count)
        .map(|i| {
            let start = to_offset(u32_at(names + 4 * i)?)?;
            let len = dll[start..]
                .iter()
                .position(|&b| b == 0)
                .ok_or("unterminated export name")?;
            Ok(String::from_utf8_lossy(&dll[start..start + len]).into_owned())
        })
        .collect()
}

// ---- 2. fmi2Instantiate --------------------------------------------------------

/// `fmi2Instantiate` returns NULL and logs for a wrong or NULL GUID, a Model
/// Exchange or unknown `fmuType` and a NULL `instanceName`; it accepts a NULL
/// `fmuResourceLocation`, a NULL `functions` pointer and a NULL logger (and the
/// instance then survives errors without a logger); it copies the instance
/// name; `fmi2FreeInstance(NULL)` is a no-op.
pub fn instantiate_arguments<M: Model>(library: &Path) {
    let lib = load(library);
    let guid = description::guid::<M>();
    let guid_c = CString::new(guid.clone()).unwrap();
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    assert_ne!(guid, wrong);

    match Slave::instantiate(&lib, "wrong-guid", wrong, true) {
        Ok(_) => panic!("fmi2Instantiate accepted the wrong GUID {wrong}"),
        Err(log) => check_logged(
            &log,
            "fmi2Instantiate with a wrong GUID",
            Status::Error,
            Status::Error,
            "fmi2Instantiate",
            &[wrong, &guid],
        ),
    }

    let records: Mutex<Vec<LogRecord>> = Mutex::default();
    let callbacks = loader::recording_callbacks(&records);
    let raw = |name, fmu_type, guid, resources, functions| {
        records.lock().unwrap().clear();
        raw_instantiate(&lib, name, fmu_type, guid, resources, functions)
    };
    let logged = || std::mem::take(&mut *records.lock().unwrap());
    let name = Some(c"raw");
    let res = Some(c"file:///tmp/resources");

    /// (what, instanceName, fmuType, fmuGUID, needles of the log line)
    type Refused<'a> = (
        &'a str,
        Option<&'a CStr>,
        c_int,
        Option<&'a CStr>,
        &'a [&'a str],
    );
    let cases: [Refused; 4] = [
        (
            "fmuType = fmi2ModelExchange (0)",
            name,
            0,
            Some(&guid_c),
            &["fmuType"],
        ),
        ("fmuType = 7", name, 7, Some(&guid_c), &["fmuType"]),
        ("fmuGUID = NULL", name, 1, None, &["NULL"]),
        (
            "instanceName = NULL",
            None,
            1,
            Some(&guid_c),
            &["instanceName"],
        ),
    ];
    for (what, name, fmu_type, guid, needles) in cases {
        let instance = raw(name, fmu_type, guid, res, &callbacks);
        assert!(
            instance.is_none(),
            "fmi2Instantiate with {what} did not return NULL"
        );
        check_logged(
            &logged(),
            &format!("fmi2Instantiate with {what}"),
            Status::Error,
            Status::Error,
            "fmi2Instantiate",
            needles,
        );
    }

    // Accepted: NULL resource location, NULL functions, a NULL logger.
    let no_logger = CallbackFunctions {
        logger: None,
        ..callbacks
    };
    let accepted: [(&str, Option<&CStr>, *const CallbackFunctions); 3] = [
        ("fmuResourceLocation = NULL", None, &callbacks),
        ("functions = NULL", res, null()),
        ("functions->logger = NULL", res, &no_logger),
    ];
    let vr = Interface::<M>::new().drive.value_reference;
    for (what, resources, functions) in accepted {
        let instance = raw(name, 1, Some(&guid_c), resources, functions).unwrap_or_else(|| {
            panic!(
                "fmi2Instantiate with {what} returned NULL: {}",
                show(&logged())
            )
        });
        let c = instance.component;
        let api = &lib.api;
        // In call order (the instance goes through its states); the statuses
        // only, since the instance may have no logger.
        // SAFETY (these closures): live component; arrays of one element;
        // failures must only log.
        let calls: [(&str, Status, &dyn Fn() -> c_int); 8] = unsafe {
            [
                ("early fmi2DoStep", Status::Error, &|| {
                    (api.do_step)(c, 0.0, 0.01, 1)
                }),
                ("unknown vr", Status::Error, &|| {
                    let mut x = 0.0;
                    (api.get_real)(c, &99_999, 1, &mut x)
                }),
                ("setup", Status::Ok, &|| {
                    (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0)
                }),
                ("enter", Status::Ok, &|| (api.enter_initialization_mode)(c)),
                ("exit", Status::Ok, &|| (api.exit_initialization_mode)(c)),
                ("set input", Status::Ok, &|| (api.set_real)(c, &vr, 1, &0.1)),
                ("fmi2DoStep", Status::Ok, &|| (api.do_step)(c, 0.0, 0.01, 1)),
                ("NaN input", Status::Error, &|| {
                    (api.set_real)(c, &vr, 1, &f64::NAN)
                }),
            ]
        };
        for (case, want, call) in calls {
            assert_eq!(st(call()), want, "{what}: {case}");
        }
        if std::ptr::eq(functions, &callbacks) {
            let log = logged();
            assert!(
                log.iter().all(|r| r.instance == "raw"),
                "{what}: instance name not passed through:{}",
                show(&log)
            );
        }
        drop(instance);
    }

    // The instance name is copied: overwrite the caller's buffer, then log.
    let mut buffer = b"copied-name\0".to_vec();
    let instance = raw(
        Some(CStr::from_bytes_with_nul(&buffer).unwrap()),
        1,
        Some(&guid_c),
        res,
        &callbacks,
    )
    .expect("fmi2Instantiate");
    // Overwrite the caller's buffer: the FMU must have copied the name.
    buffer[..6].copy_from_slice(b"zzzzzz");
    // SAFETY: live component.
    let status = st(unsafe { (lib.api.do_step)(instance.component, 0.0, 0.01, 1) });
    assert_eq!(status, Status::Error);
    let log = logged();
    assert!(
        !log.is_empty() && log.iter().all(|r| r.instance == "copied-name"),
        "the instance name must be copied at fmi2Instantiate:{}",
        show(&log)
    );
    drop(instance);
    drop(buffer);

    // SAFETY: NULL must be ignored.
    unsafe { (lib.api.free_instance)(null_mut()) };
}

// ---- 3. illegal call sequences ----------------------------------------------------

/// Calls outside their states return `fmi2Error` and log
/// "fmiX: illegal call sequence (state S)": fmi2DoStep before initialization,
/// fmi2ExitInitializationMode without Enter, fmi2SetupExperiment and
/// fmi2EnterInitializationMode after it, fmi2CancelStep always, and stepping,
/// setting and terminating after fmi2Terminate. A rejected call changes
/// nothing: the run continues bit-identically to one that never saw it.
pub fn illegal_call_sequences<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    const ILLEGAL: &str = "illegal call sequence";
    let n = 200;
    let reference = reference_run(&lib, &iface, n, h);

    let s = instance::<M>(&lib, "illegal");
    let state = |name: &'static str| format!("(state {name})");
    let instantiated = state("Instantiated");
    let before = "before initialization";
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL, &instantiated],
        before,
        &[
            ("fmi2DoStep", "", &|| s.do_step(0.0, h)),
            ("fmi2ExitInitializationMode", "without Enter", &|| {
                exit_init(&s)
            }),
        ],
    );
    let real_status = || {
        let mut t = 0.0;
        // SAFETY: live component, writable value.
        st(unsafe {
            (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut t)
        })
    };
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        before,
        &[
            ("fmi2CancelStep", "", &|| cancel_step(&s)),
            ("fmi2GetRealStatus", "", &real_status),
        ],
    );
    ok(&s, "fmi2SetupExperiment", || setup(&s, 0.0, None));
    ok(&s, "fmi2EnterInitializationMode", || enter_init(&s));
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL, &state("InitializationMode")],
        "in initialization mode",
        &[
            ("fmi2DoStep", "", &|| s.do_step(0.0, h)),
            ("fmi2SetupExperiment", "", &|| setup(&s, 0.0, None)),
            ("fmi2EnterInitializationMode", "again", &|| enter_init(&s)),
            ("fmi2Terminate", "", &|| terminate(&s)),
        ],
    );
    ok(&s, "fmi2ExitInitializationMode", || exit_init(&s));

    let complete = state("StepComplete");
    let mut rows = Vec::new();
    for round in 0..n / 50 {
        expect_each(
            &s,
            Status::Error,
            &[ILLEGAL, &complete],
            &format!("after initialization (round {round})"),
            &[
                ("fmi2SetupExperiment", "", &|| setup(&s, 0.0, None)),
                ("fmi2EnterInitializationMode", "", &|| enter_init(&s)),
                ("fmi2ExitInitializationMode", "", &|| exit_init(&s)),
                ("fmi2CancelStep", "", &|| cancel_step(&s)),
            ],
        );
        rows.extend(run(&s, &iface, 0, round * 50, 50, h));
    }
    assert_same(
        &iface,
        "a run with rejected calls vs a clean run",
        &reference,
        &rows,
    );

    ok(&s, "fmi2Terminate", || terminate(&s));
    let t = n as f64 * h;
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL, &state("Terminated")],
        "after fmi2Terminate",
        &[
            ("fmi2DoStep", "", &|| s.do_step(t, h)),
            ("fmi2SetReal", "", &|| {
                s.set_real(&[iface.drive.value_reference], &[0.0])
            }),
            ("fmi2Terminate", "again", &|| terminate(&s)),
            ("fmi2CancelStep", "", &|| cancel_step(&s)),
        ],
    );
    // Outputs stay readable after termination and are the last step's.
    assert_same(
        &iface,
        "outputs after fmi2Terminate",
        &reference[reference.len() - 1..],
        &[observe(&s, &iface)],
    );
}

// ---- 4. NULL pointers -------------------------------------------------------------------

/// NULL arrays with `nvr > 0` give `fmi2Error` and a log line for every
/// getter and setter (nothing is written); `nvr = 0` with NULL arrays is
/// `fmi2OK`; every function with a NULL component returns `fmi2Error` (or is
/// a no-op) without crashing; NULL FMU-state, size and value pointers are
/// refused; `fmi2FreeFMUstate(NULL)` is `fmi2OK`.
pub fn null_pointers<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "null");
    let c = s.component;
    let api = &lib.api;
    let vr_real = [iface.output.value_reference];
    let vr_int = [iface.integer_input.map_or(0, |v| v.value_reference)];
    const NULL_ARRAY: &str = "NULL";

    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            initialize(&s);
        }
        let mut real = [-7.5f64];
        let mut int = [-7i32];
        // Raw pointers, so that the closures below only read their captures.
        let (real_out, int_out) = (real.as_mut_ptr(), int.as_mut_ptr());
        let (vr_r, vr_i) = (vr_real.as_ptr(), vr_int.as_ptr());
        // SAFETY (all calls below): NULL or one-element arrays; the FMU must
        // check NULL before touching anything.
        unsafe {
            expect_each(
                &s,
                Status::Error,
                &[NULL_ARRAY],
                phase,
                &[
                    ("fmi2GetReal", "with vr = NULL", &|| {
                        st((api.get_real)(c, null(), 1, real_out))
                    }),
                    ("fmi2GetReal", "with value = NULL", &|| {
                        st((api.get_real)(c, vr_r, 1, null_mut()))
                    }),
                    ("fmi2SetReal", "with vr = NULL", &|| {
                        st((api.set_real)(c, null(), 1, real_out))
                    }),
                    ("fmi2SetReal", "with value = NULL", &|| {
                        st((api.set_real)(c, vr_r, 1, null()))
                    }),
                    ("fmi2GetInteger", "with vr = NULL", &|| {
                        st((api.get_integer)(c, null(), 1, int_out))
                    }),
                    ("fmi2GetInteger", "with value = NULL", &|| {
                        st((api.get_integer)(c, vr_i, 1, null_mut()))
                    }),
                    ("fmi2SetInteger", "with vr = NULL", &|| {
                        st((api.set_integer)(c, null(), 1, int_out))
                    }),
                    ("fmi2SetInteger", "with value = NULL", &|| {
                        st((api.set_integer)(c, vr_i, 1, null()))
                    }),
                    ("fmi2GetBoolean", "with vr = NULL", &|| {
                        st((api.get_boolean)(c, null(), 1, int_out))
                    }),
                    ("fmi2GetBoolean", "with value = NULL", &|| {
                        st((api.get_boolean)(c, vr_i, 1, null_mut()))
                    }),
                    ("fmi2SetBoolean", "with vr = NULL", &|| {
                        st((api.set_boolean)(c, null(), 1, int_out))
                    }),
                    ("fmi2SetBoolean", "with value = NULL", &|| {
                        st((api.set_boolean)(c, vr_i, 1, null()))
                    }),
                    ("fmi2GetString", "with value = NULL", &|| {
                        st((api.get_string)(c, vr_i, 1, null_mut()))
                    }),
                    ("fmi2SetString", "with value = NULL", &|| {
                        st((api.set_string)(c, vr_i, 1, null()))
                    }),
                ],
            );
            assert_eq!(real[0], -7.5, "a refused fmi2GetReal wrote its output");
            assert_eq!(
                int[0], -7,
                "a refused fmi2GetInteger/Boolean wrote its output"
            );

            // A misaligned array is refused like a NULL one.
            let mut bytes = [0u8; 16];
            let misaligned = bytes.as_mut_ptr().add(1) as *mut f64;
            expect(
                &s,
                &format!("fmi2GetReal with a misaligned value array {phase}"),
                Status::Error,
                "fmi2GetReal",
                &[],
                || st((api.get_real)(c, vr_r, 1, misaligned)),
            );

            let empty = "with nvr = 0 and NULL arrays";
            expect_each(
                &s,
                Status::Ok,
                &[],
                phase,
                &[
                    ("fmi2GetReal", empty, &|| {
                        st((api.get_real)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetReal", empty, &|| {
                        st((api.set_real)(c, null(), 0, null()))
                    }),
                    ("fmi2GetInteger", empty, &|| {
                        st((api.get_integer)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetInteger", empty, &|| {
                        st((api.set_integer)(c, null(), 0, null()))
                    }),
                    ("fmi2GetBoolean", empty, &|| {
                        st((api.get_boolean)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetBoolean", empty, &|| {
                        st((api.set_boolean)(c, null(), 0, null()))
                    }),
                    ("fmi2GetString", empty, &|| {
                        st((api.get_string)(c, null(), 0, null_mut()))
                    }),
                    ("fmi2SetString", empty, &|| {
                        st((api.set_string)(c, null(), 0, null()))
                    }),
                ],
            );

            expect(
                &s,
                &format!("fmi2GetFMUstate with FMUstate = NULL {phase}"),
                Status::Error,
                "fmi2GetFMUstate",
                &[NULL_ARRAY],
                || st((api.get_fmu_state)(c, null_mut())),
            );
            expect_each(
                &s,
                Status::Ok,
                &[],
                phase,
                &[
                    ("fmi2FreeFMUstate", "with FMUstate = NULL", &|| {
                        st((api.free_fmu_state)(c, null_mut()))
                    }),
                    ("fmi2FreeFMUstate", "with *FMUstate = NULL", &|| {
                        let mut none: FmuState = null_mut();
                        st((api.free_fmu_state)(c, &mut none))
                    }),
                ],
            );
            let state = take_state(&s);
            let blob = serialize(&s, state);
            expect_each(
                &s,
                Status::Error,
                &[NULL_ARRAY],
                phase,
                &[
                    ("fmi2SerializedFMUstateSize", "with size = NULL", &|| {
                        st((api.serialized_fmu_state_size)(c, state.0, null_mut()))
                    }),
                    (
                        "fmi2SerializeFMUstate",
                        "with serializedState = NULL",
                        &|| st((api.serialize_fmu_state)(c, state.0, null_mut(), 100)),
                    ),
                    (
                        "fmi2DeSerializeFMUstate",
                        "with serializedState = NULL",
                        &|| {
                            let mut out: FmuState = null_mut();
                            st((api.deserialize_fmu_state)(c, null(), 100, &mut out))
                        },
                    ),
                    ("fmi2DeSerializeFMUstate", "with FMUstate = NULL", &|| {
                        let bytes = blob.as_ptr() as *const c_char;
                        st((api.deserialize_fmu_state)(
                            c,
                            bytes,
                            blob.len(),
                            null_mut(),
                        ))
                    }),
                ],
            );
            ok(&s, "fmi2FreeFMUstate", || s.free_state(state));
        }
    }
    // SAFETY: live component; NULL value pointers must be refused.
    unsafe {
        expect_each(
            &s,
            Status::Error,
            &[NULL_ARRAY],
            "",
            &[
                ("fmi2GetRealStatus", "with value = NULL", &|| {
                    let kind = status_kind::LAST_SUCCESSFUL_TIME;
                    st((api.get_real_status)(c, kind, null_mut()))
                }),
                ("fmi2GetBooleanStatus", "with value = NULL", &|| {
                    let kind = status_kind::TERMINATED;
                    st((api.get_boolean_status)(c, kind, null_mut()))
                }),
            ],
        );
        expect(
            &s,
            "fmi2SetDebugLogging with categories = NULL, n = 1",
            Status::Error,
            "fmi2SetDebugLogging",
            &[],
            || st((api.set_debug_logging)(c, 1, 1, null())),
        );
    }

    // A NULL component: refused, never dereferenced.
    let z: Component = null_mut();
    let mut real = [0.0f64];
    let mut int = [0i32];
    let mut state: FmuState = null_mut();
    let mut size = 0usize;
    let mut string: *const c_char = null();
    let vr = vr_real.as_ptr();
    // SAFETY: the FMU must check the component before anything else.
    let results = unsafe {
        [
            (
                "fmi2SetDebugLogging",
                (api.set_debug_logging)(z, 1, 0, null()),
            ),
            (
                "fmi2SetupExperiment",
                (api.setup_experiment)(z, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                (api.enter_initialization_mode)(z),
            ),
            (
                "fmi2ExitInitializationMode",
                (api.exit_initialization_mode)(z),
            ),
            ("fmi2Terminate", (api.terminate)(z)),
            ("fmi2Reset", (api.reset)(z)),
            ("fmi2GetReal", (api.get_real)(z, vr, 1, real.as_mut_ptr())),
            (
                "fmi2GetInteger",
                (api.get_integer)(z, vr, 1, int.as_mut_ptr()),
            ),
            (
                "fmi2GetBoolean",
                (api.get_boolean)(z, vr, 1, int.as_mut_ptr()),
            ),
            ("fmi2GetString", (api.get_string)(z, vr, 1, &mut string)),
            ("fmi2SetReal", (api.set_real)(z, vr, 1, real.as_ptr())),
            ("fmi2SetInteger", (api.set_integer)(z, vr, 1, int.as_ptr())),
            ("fmi2SetBoolean", (api.set_boolean)(z, vr, 1, int.as_ptr())),
            ("fmi2SetString", (api.set_string)(z, vr, 1, &string)),
            ("fmi2GetFMUstate", (api.get_fmu_state)(z, &mut state)),
            ("fmi2SetFMUstate", (api.set_fmu_state)(z, state)),
            ("fmi2FreeFMUstate", (api.free_fmu_state)(z, &mut state)),
            (
                "fmi2SerializedFMUstateSize",
                (api.serialized_fmu_state_size)(z, state, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                (api.serialize_fmu_state)(z, state, [0 as c_char; 8].as_mut_ptr(), 8),
            ),
            (
                "fmi2DeSerializeFMUstate",
                (api.deserialize_fmu_state)(z, [0 as c_char; 8].as_ptr(), 8, &mut state),
            ),
            (
                "fmi2GetDirectionalDerivative",
                (api.get_directional_derivative)(z, vr, 1, vr, 1, real.as_ptr(), real.as_mut_ptr()),
            ),
            (
                "fmi2SetRealInputDerivatives",
                (api.set_real_input_derivatives)(z, vr, 1, int.as_ptr(), real.as_ptr()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                (api.get_real_output_derivatives)(z, vr, 1, int.as_ptr(), real.as_mut_ptr()),
            ),
            ("fmi2DoStep", (api.do_step)(z, 0.0, 0.01, 1)),
            ("fmi2CancelStep", (api.cancel_step)(z)),
            ("fmi2GetStatus", (api.get_status)(z, 0, int.as_mut_ptr())),
            (
                "fmi2GetRealStatus",
                (api.get_real_status)(z, 2, real.as_mut_ptr()),
            ),
            (
                "fmi2GetIntegerStatus",
                (api.get_integer_status)(z, 0, int.as_mut_ptr()),
            ),
            (
                "fmi2GetBooleanStatus",
                (api.get_boolean_status)(z, 3, int.as_mut_ptr()),
            ),
            (
                "fmi2GetStringStatus",
                (api.get_string_status)(z, 0, &mut string),
            ),
        ]
    };
    for (f, code) in results {
        assert_eq!(st(code), Status::Error, "{f} with component = NULL");
    }
    assert!(
        state.is_null() && size == 0 && string.is_null(),
        "a NULL-component call wrote an output"
    );
    // SAFETY: NULL must be ignored.
    unsafe { (api.free_instance)(null_mut()) };
    // The real instance was never disturbed.
    ok(&s, "fmi2DoStep after the NULL calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}

// ---- 5. unknown value references --------------------------------------------------

/// Unknown references (an unused number, a Real reference used as Integer,
/// any Boolean or String reference) give `fmi2Error` with a log line that
/// names the reference; a getter writes nothing (not even the valid entries
/// of the same call) and a setter changes nothing.
pub fn unknown_value_references<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "unknown-vr");
    let c = s.component;
    let api = &lib.api;
    let unknown = iface.unknown_vr;
    let unknown_text = unknown.to_string();
    let real_vr = iface.real_vr_not_integer();
    let real_text = real_vr.to_string();
    let int_vr = iface.integer_vr_not_real();
    let int_text = int_vr.map(|vr| vr.to_string());
    let int_vr = int_vr.unwrap_or(unknown);
    let max_text = u32::MAX.to_string();
    let drive = iface.drive.value_reference;
    const SENTINEL: f64 = -12345.678;
    const INT_SENTINEL: i32 = i32::MIN + 1;

    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            initialize(&s);
        }
        let before = get_real1(&s, drive);
        // What the getters write into; raw pointers, so that the closures
        // below only read their captures.
        let mut real = [SENTINEL; 2];
        let mut int = [INT_SENTINEL; 2];
        let mut string: *const c_char = null();
        let (real_out, int_out) = (real.as_mut_ptr(), int.as_mut_ptr());
        let string_out = &raw mut string;
        let output_unknown = [iface.output.value_reference, unknown];
        let input_unknown = [drive, unknown];
        let values = [before + 0.5, 1.0];
        let text = c"x".as_ptr();
        let (unknown_t, real_t, max_t) =
            (Some(&*unknown_text), Some(&*real_text), Some(&*max_text));
        // (function, the references, the one the log line names, call); a
        // row whose reference the model does not have (None) is skipped.
        type Row<'a> = (&'a str, &'a str, Option<&'a str>, &'a dyn Fn() -> Status);
        // SAFETY (these closures): arrays of at least nvr elements.
        let rows: [Row; 12] = unsafe {
            [
                ("fmi2GetReal", "[output, unknown]", unknown_t, &|| {
                    st((api.get_real)(c, output_unknown.as_ptr(), 2, real_out))
                }),
                ("fmi2GetInteger", "Real vr", real_t, &|| {
                    st((api.get_integer)(c, &real_vr, 1, int_out))
                }),
                ("fmi2GetInteger", "unknown", unknown_t, &|| {
                    st((api.get_integer)(c, &unknown, 1, int_out))
                }),
                ("fmi2GetBoolean", "Real vr", real_t, &|| {
                    st((api.get_boolean)(c, &real_vr, 1, int_out))
                }),
                ("fmi2GetString", "Real vr", real_t, &|| {
                    st((api.get_string)(c, &real_vr, 1, string_out))
                }),
                ("fmi2SetString", "Real vr", real_t, &|| {
                    st((api.set_string)(c, &real_vr, 1, &text))
                }),
                ("fmi2SetReal", "[input, unknown]", unknown_t, &|| {
                    s.set_real(&input_unknown, &values)
                }),
                ("fmi2SetInteger", "Real vr", real_t, &|| {
                    s.set_integer(&[real_vr], &[1])
                }),
                ("fmi2SetBoolean", "Real vr", real_t, &|| {
                    st((api.set_boolean)(c, &real_vr, 1, &1))
                }),
                ("fmi2SetReal", "Integer vr", int_text.as_deref(), &|| {
                    s.set_real(&[int_vr], &[1.0])
                }),
                ("fmi2GetReal", "Integer vr", int_text.as_deref(), &|| {
                    st((api.get_real)(c, &int_vr, 1, real_out))
                }),
                ("fmi2SetReal", "u32::MAX", max_t, &|| {
                    s.set_real(&[u32::MAX], &[0.0])
                }),
            ]
        };
        for (function, vrs, needle, call) in rows {
            let Some(needle) = needle else { continue };
            let what = format!("{function}({vrs}) {phase}");
            expect(&s, &what, Status::Error, function, &[needle], call);
            // Checked after every call, whichever output it could write.
            assert!(
                real.iter().all(|x| x.to_bits() == SENTINEL.to_bits())
                    && int == [INT_SENTINEL; 2]
                    && string.is_null(),
                "{what}: a refused call wrote an output: Real {real:?}, Integer/Boolean \
                 {int:?}, String {string:?}"
            );
            assert_eq!(
                get_real1(&s, drive).to_bits(),
                before.to_bits(),
                "{what}: a refused call changed {} (a valid entry of the same call or not)",
                iface.drive.name
            );
        }
    }
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}

// ---- 6. input validation ------------------------------------------------------------

/// Non-finite Reals are refused with `fmi2Error` and a log line naming the
/// variable, and the previous value stays (also in a multi-value call);
/// outputs cannot be set; fixed parameters cannot be set after
/// initialization; a value outside a rejecting range is refused; an
/// out-of-range value of a clamping Integer input gives `fmi2Warning` and
/// reads back clamped.
pub fn input_validation<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "validation");
    let drive = iface.drive;
    let vr = drive.value_reference;

    // The core restores FMU states by writing each settable variable's value
    // back through its setter, so whatever a getter returns must be a fixed
    // point: set(get()) leaves get() bit-identical. Checked for the start
    // value and after a few other writes (on a scratch instance; writes the
    // setter refuses are skipped; a setter may normalise, e.g. "negative =
    // automatic", as long as the normalised value is stable).
    let scratch = instance::<M>(&lib, "round-trip");
    let mut broken = Vec::new();
    for v in M::VARIABLES.iter().filter(|v| v.is_settable()) {
        let vr = v.value_reference;
        match v.var_type() {
            VarType::Real => {
                let start = get_real1(&scratch, vr);
                for x in [start, 0.3, 1.7, 12.5, 0.0123, 3.3e-4, -0.77, start * 1.1] {
                    let _ = scratch.take_log();
                    if scratch.set_real(&[vr], &[x]) != Status::Ok {
                        continue;
                    }
                    let g = get_real1(&scratch, vr);
                    let status = scratch.set_real(&[vr], &[g]);
                    let g2 = get_real1(&scratch, vr);
                    if status != Status::Ok || g2.to_bits() != g.to_bits() {
                        broken.push(format!(
                            "{} (vr {vr}): after writing {x:e} it reads {g:e}; writing that back \
                             gives {} and reads {g2:e}",
                            v.name,
                            status.name()
                        ));
                    }
                }
                let _ = scratch.set_real(&[vr], &[start]);
            }
            VarType::Integer => {
                let x = get_integer1(&scratch, vr);
                ok(
                    &scratch,
                    &format!("{} = its start value {x}", v.name),
                    || scratch.set_integer(&[vr], &[x]),
                );
                if get_integer1(&scratch, vr) != x {
                    broken.push(format!("{} (vr {vr}): set {x}", v.name));
                }
            }
            VarType::Boolean => {}
        }
    }
    let _ = scratch.take_log();
    assert!(
        broken.is_empty(),
        "getter values are not stable under set(get()) (getter and setter are not exact \
         inverses, e.g. a unit conversion), so FMU states restored through the setters \
         differ:\n    {}",
        broken.join("\n    ")
    );
    drop(scratch);

    // A parameter with a rejecting range: refused before initialization.
    for v in M::VARIABLES.iter().filter(|v| {
        v.is_settable()
            && v.var_type() != VarType::Boolean
            && v.out_of_range == OutOfRange::Reject
            && (v.min.is_some() || v.max.is_some())
    }) {
        let bad = v.max.map_or_else(|| v.min.unwrap() - 1.0, |max| max + 1.0);
        let what = format!("{} = {bad} (out of range)", v.name);
        refuse_set(&s, v, bad, &what, &[v.name, "outside"]);
    }

    let fixed_value = iface
        .fixed_parameter
        .map(|p| get_real1(&s, p.value_reference));
    if let (Some(p), Some(x)) = (iface.fixed_parameter, fixed_value) {
        ok(
            &s,
            &format!("setting fixed parameter {} before initialization", p.name),
            || s.set_real(&[p.value_reference], &[x]),
        );
        let what = format!("{} = NaN", p.name);
        refuse_set(&s, p, f64::NAN, &what, &[p.name, "not finite"]);
    }

    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            initialize(&s);
        }
        let good = if phase.starts_with("before") {
            0.25
        } else {
            -0.125
        };
        ok(&s, &format!("{} = {good} {phase}", drive.name), || {
            s.set_real(&[vr], &[good])
        });
        assert_eq!(get_real1(&s, vr), good);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let what = format!("{} = {bad} {phase}", drive.name);
            refuse_set(&s, drive, bad, &what, &[drive.name, "not finite"]);
        }
        // All or nothing: a NaN later in the call keeps the earlier entry.
        expect(
            &s,
            &format!("[{0}, {0}] = [1.5, NaN] {phase}", drive.name),
            Status::Error,
            "fmi2SetReal",
            &[drive.name],
            || s.set_real(&[vr, vr], &[1.5, f64::NAN]),
        );
        assert_eq!(
            get_real1(&s, vr).to_bits(),
            good.to_bits(),
            "a refused multi-value fmi2SetReal changed its first entry"
        );

        let out = iface.output;
        let what = format!("setting output {} {phase}", out.name);
        refuse_set(&s, out, 1.0, &what, &[out.name]);

        if let Some(v) = iface.integer_input {
            let (lo, hi) = (v.min.map(|x| x as i32), v.max.map(|x| x as i32));
            if let (Some(lo), Some(hi), OutOfRange::Clamp) = (lo, hi, v.out_of_range) {
                ok(&s, &format!("{} = {lo} {phase}", v.name), || {
                    s.set_integer(&[v.value_reference], &[lo])
                });
                for (bad, clamped) in [(hi + 3, hi), (lo - 4, lo)] {
                    let bad_text = bad.to_string();
                    expect(
                        &s,
                        &format!("{} = {bad} {phase}", v.name),
                        Status::Warning,
                        "fmi2SetInteger",
                        &[v.name, &bad_text, "clamped"],
                        || s.set_integer(&[v.value_reference], &[bad]),
                    );
                    assert_eq!(
                        get_integer1(&s, v.value_reference),
                        clamped,
                        "{} = {bad} {phase} reads back",
                        v.name
                    );
                }
                ok(&s, &format!("{} = {hi} {phase}", v.name), || {
                    s.set_integer(&[v.value_reference], &[hi])
                });
                assert_eq!(get_integer1(&s, v.value_reference), hi);
            }
        }
    }

    if let (Some(p), Some(x)) = (iface.fixed_parameter, fixed_value) {
        let what = format!("fixed parameter {} after initialization", p.name);
        refuse_set(&s, p, x, &what, &[p.name, "fixed"]);
        assert_eq!(get_real1(&s, p.value_reference).to_bits(), x.to_bits());
    }
    for p in M::VARIABLES.iter().filter(|v| {
        v.causality == Causality::Parameter
            && v.variability == Variability::Tunable
            && v.var_type() == VarType::Real
    }) {
        let x = get_real1(&s, p.value_reference);
        ok(
            &s,
            &format!("tunable parameter {} after initialization", p.name),
            || s.set_real(&[p.value_reference], &[x]),
        );
    }
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}

// ---- 7. fmi2DoStep arguments ------------------------------------------------------

/// `fmi2DoStep` refuses `h <= 0`, non-finite `h` or time, a
/// `currentCommunicationPoint` off by 1e-3 s and steps past a defined stop
/// time with `fmi2Error` and a log line, leaving the FMU time and outputs
/// unchanged (and the continuation bit-identical); it accepts a time off by
/// 1e-9 s and an importer time accumulated as `t += h` over 36 s. Also
/// `fmi2SetupExperiment` argument checks and a non-zero start time.
pub fn do_step_arguments<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 60;
    let reference = reference_run(&lib, &iface, n, h);

    let s = instance::<M>(&lib, "do-step");
    initialize(&s);
    let mut rows = run(&s, &iface, 0, 0, 3, h);
    let t = fmu_time(&s);
    assert_eq!(
        t.to_bits(),
        ns_time(3, h).to_bits(),
        "the FMU time after 3 steps of {h} s"
    );
    let outputs = observe(&s, &iface);
    let cases: [(f64, f64, &str); 11] = [
        (t, 0.0, "h = 0"),
        (t, -h, "h < 0"),
        (t, -0.0, "h = -0"),
        (t, f64::NAN, "h = NaN"),
        (t, f64::INFINITY, "h = inf"),
        (f64::NAN, h, "time = NaN"),
        (f64::INFINITY, h, "time = inf"),
        (t + 1e-3, h, "time + 1e-3"),
        (t - 1e-3, h, "time - 1e-3"),
        (t + h, h, "time one step ahead"),
        (t, 1e-12, "h below 1 ns"),
    ];
    for (time, size, what) in cases {
        expect(
            &s,
            &format!("fmi2DoStep({time}, {size}): {what}"),
            Status::Error,
            "fmi2DoStep",
            &[],
            || s.do_step(time, size),
        );
        assert_eq!(
            fmu_time(&s).to_bits(),
            t.to_bits(),
            "{what}: the refused step moved the FMU time"
        );
        assert_eq!(
            observe(&s, &iface),
            outputs,
            "{what}: the refused step changed the outputs"
        );
    }
    // Off by 1e-9 s: accepted, and the FMU keeps its own clock.
    let value = iface.drive_value(0, 3);
    ok(&s, "set input", || {
        s.set_real(&[iface.drive.value_reference], &[value])
    });
    ok(&s, "fmi2DoStep at time + 1e-9", || s.do_step(t + 1e-9, h));
    rows.push(observe(&s, &iface));
    assert_eq!(
        fmu_time(&s).to_bits(),
        ns_time(4, h).to_bits(),
        "the FMU time after a step at time + 1e-9"
    );
    ok(&s, "set input", || {
        s.set_real(&[iface.drive.value_reference], &[iface.drive_value(0, 4)])
    });
    ok(&s, "fmi2DoStep at time - 1e-9", || {
        s.do_step(4.0 * h - 1e-9, h)
    });
    rows.push(observe(&s, &iface));
    rows.extend(run(&s, &iface, 0, 5, n - 5, h));
    assert_same(
        &iface,
        "a run with refused steps vs a clean run",
        &reference,
        &rows,
    );

    // An importer that accumulates t += h (float drift) for 36 s is accepted.
    let s = instance::<M>(&lib, "accumulated-time");
    initialize(&s);
    let mut t = 0.0;
    let steps = (36.0 / h).round() as u64;
    for k in 0..steps {
        let status = s.do_step(t, h);
        assert_eq!(
            status,
            Status::Ok,
            "fmi2DoStep at accumulated time {t} (step {k}): {}",
            show(&s.take_log())
        );
        t += h;
    }
    let expected = (steps as f64 * h * 1e9).round() / 1e9;
    assert!(
        (fmu_time(&s) - expected).abs() < 1e-12,
        "FMU time {} after {steps} steps, expected {expected}",
        fmu_time(&s)
    );

    // A defined stop time.
    let s = instance::<M>(&lib, "stop-time");
    let stop = 5.0 * h;
    ok(&s, "fmi2SetupExperiment with stopTime", || {
        setup(&s, 0.0, Some(stop))
    });
    ok(&s, "enter", || enter_init(&s));
    ok(&s, "exit", || exit_init(&s));
    expect(
        &s,
        "one step from 0 past stopTime",
        Status::Error,
        "fmi2DoStep",
        &["stopTime"],
        || s.do_step(0.0, 10.0 * h),
    );
    assert_eq!(fmu_time(&s), 0.0);
    for k in 0..5 {
        ok(&s, &format!("step {k} up to stopTime"), || {
            s.do_step(k as f64 * h, h)
        });
    }
    let at_stop = fmu_time(&s);
    expect(
        &s,
        "a step past stopTime",
        Status::Error,
        "fmi2DoStep",
        &["stopTime"],
        || s.do_step(stop, h),
    );
    assert_eq!(
        fmu_time(&s).to_bits(),
        at_stop.to_bits(),
        "a refused step past stopTime moved the time"
    );

    // fmi2SetupExperiment arguments and a non-zero start time.
    let s = instance::<M>(&lib, "setup");
    for (what, needle, start, stop) in [
        ("stopTime < startTime", "stopTime", 10.0, Some(5.0)),
        ("startTime = NaN", "startTime", f64::NAN, None),
        ("stopTime = inf", "stopTime", 0.0, Some(f64::INFINITY)),
    ] {
        let what = format!("fmi2SetupExperiment with {what}");
        expect(
            &s,
            &what,
            Status::Error,
            "fmi2SetupExperiment",
            &[needle],
            || setup(&s, start, stop),
        );
    }
    ok(&s, "startTime = 10", || setup(&s, 10.0, None));
    ok(&s, "enter", || enter_init(&s));
    ok(&s, "exit", || exit_init(&s));
    assert_eq!(fmu_time(&s), 10.0);
    expect(
        &s,
        "fmi2DoStep at 0 after startTime = 10",
        Status::Error,
        "fmi2DoStep",
        &["currentCommunicationPoint"],
        || s.do_step(0.0, h),
    );
    ok(&s, "fmi2DoStep at 10", || s.do_step(10.0, h));
    assert!((fmu_time(&s) - (10.0 + h)).abs() < 1e-12);
}

/// Which outputs of a variable-step run must match a uniform-step run, and how
/// closely (absolute). Outputs that depend on the step grid by design (e.g.
/// noise drawn once per communication step) are left out.
pub struct CompareToUniform<'a> {
    pub outputs: &'a [&'a str],
    pub tolerance: f64,
}

/// A run with the communication steps of `pattern` (repeated `repeats` times,
/// the importer accumulating `t += h`) is accepted, keeps exact integer time
/// (the FMU time equals the sum of the steps rounded to whole nanoseconds),
/// is reproducible bit for bit, and ends with the `compare` outputs within
/// their tolerance of a run with the smallest step of the pattern (every step
/// must be a multiple of it). The drive input changes only at the start of
/// each repetition of the pattern, a time on both grids, so both runs see the
/// same input.
pub fn variable_step_sizes<M: Model>(
    library: &Path,
    pattern: &[f64],
    repeats: usize,
    compare: CompareToUniform<'_>,
) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let finest = pattern.iter().copied().fold(f64::INFINITY, f64::min);
    let set_drive = |s: &Slave, cycle: u64| {
        let value = iface.drive_value(0, cycle);
        ok(
            s,
            &format!("set input (pattern repetition {cycle})"),
            || s.set_real(&[iface.drive.value_reference], &[value]),
        );
    };
    let variable = || {
        let s = instance::<M>(&lib, "variable-steps");
        initialize(&s);
        let mut t = 0.0;
        let mut elapsed_ns = 0u64;
        let mut rows = Vec::new();
        for (i, &h) in pattern
            .iter()
            .cycle()
            .take(pattern.len() * repeats)
            .enumerate()
        {
            if i.is_multiple_of(pattern.len()) {
                set_drive(&s, (i / pattern.len()) as u64);
            }
            let status = s.do_step(t, h);
            assert_eq!(
                status,
                Status::Ok,
                "fmi2DoStep(t = {t}, h = {h}) (step {i} of the pattern {pattern:?}): {}",
                show(&s.take_log())
            );
            t += h;
            elapsed_ns += (h * 1e9).round() as u64;
            let expected = elapsed_ns as f64 / 1e9;
            assert_eq!(
                fmu_time(&s).to_bits(),
                expected.to_bits(),
                "the FMU time after step {i} is not the exact sum of the steps ({expected})"
            );
            rows.push(observe(&s, &iface));
        }
        (rows, elapsed_ns)
    };
    let (first, elapsed_ns) = variable();
    let (second, _) = variable();
    assert_nontrivial(&iface, &first);
    assert_same(
        &iface,
        "two runs with the same variable steps",
        &first,
        &second,
    );

    let finest_ns = (finest * 1e9).round() as u64;
    for &h in pattern {
        assert_eq!(
            (h * 1e9).round() as u64 % finest_ns,
            0,
            "{h} is not a multiple of {finest}"
        );
    }
    let cycle_ns: u64 = pattern.iter().map(|h| (h * 1e9).round() as u64).sum();
    let s = instance::<M>(&lib, "uniform-steps");
    initialize(&s);
    for k in 0..elapsed_ns / finest_ns {
        if (k * finest_ns).is_multiple_of(cycle_ns) {
            set_drive(&s, k * finest_ns / cycle_ns);
        }
        let status = s.do_step(k as f64 * finest, finest);
        assert_eq!(
            status,
            Status::Ok,
            "uniform step {k}: {}",
            show(&s.take_log())
        );
    }
    let uniform = observe(&s, &iface);
    let last = first.last().unwrap();
    let tolerance = compare.tolerance;
    for name in compare.outputs {
        let vr = value_reference::<M>(name);
        let i = iface
            .real_outputs
            .iter()
            .position(|&o| o == vr)
            .unwrap_or_else(|| panic!("{name} is not a Real output"));
        let (a, b) = (f64::from_bits(last[i]), f64::from_bits(uniform[i]));
        assert!(
            (a - b).abs() <= tolerance,
            "{name} after variable steps {a:e} vs uniform {finest} s steps {b:e}: differs by \
             {:e} > {tolerance:e}",
            (a - b).abs()
        );
    }
}

/// A communication step of `bad_size` (e.g. not a whole number of an
/// internal sample period) is refused with `fmi2Error` and a log line; time
/// and outputs stay, and the run continues bit-identically to a clean one.
pub fn step_size_rejected<M: Model>(library: &Path, bad_size: f64) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 40;
    let reference = reference_run(&lib, &iface, n, h);
    let s = instance::<M>(&lib, "bad-step-size");
    initialize(&s);
    let mut rows = run(&s, &iface, 0, 0, 2, h);
    let t = fmu_time(&s);
    let outputs = observe(&s, &iface);
    expect(
        &s,
        &format!("fmi2DoStep with h = {bad_size}"),
        Status::Error,
        "fmi2DoStep",
        &[],
        || s.do_step(t, bad_size),
    );
    assert_eq!(
        fmu_time(&s).to_bits(),
        t.to_bits(),
        "the refused step moved the FMU time"
    );
    assert_eq!(
        observe(&s, &iface),
        outputs,
        "the refused step changed the outputs"
    );
    rows.extend(run(&s, &iface, 0, 2, n - 2, h));
    assert_same(
        &iface,
        "a run with a refused step size vs a clean run",
        &reference,
        &rows,
    );
}

// ---- 8. logging --------------------------------------------------------------

/// `fmi2SetDebugLogging` refuses unknown categories (changing nothing) and
/// accepts the four declared ones; every line carries the instance name
/// unchanged; `%` in a message reaches the logger as `%%`; errors are
/// delivered even with every category off; `logStatusWarning` filters warnings.
pub fn debug_logging<M: Model>(library: &Path) {
    let lib = load(library);
    let name = "abi %s %d 100% instance";
    let s = instance::<M>(&lib, name);
    for (what, categories) in [
        ("an unknown category", &["logNope"][..]),
        ("a known and an unknown category", &["logEvents", "bogus"]),
    ] {
        // The line names the unknown one, the last.
        let needle = categories[categories.len() - 1];
        let what = format!("fmi2SetDebugLogging with {what}");
        expect(
            &s,
            &what,
            Status::Error,
            "fmi2SetDebugLogging",
            &[needle],
            || set_debug_logging(&s, true, categories),
        );
    }
    ok(&s, "logEvents", || {
        set_debug_logging(&s, true, &["logEvents"])
    });
    ok(&s, "all four categories", || {
        set_debug_logging(
            &s,
            true,
            &["logEvents", "logStatusWarning", "logStatusError", "logAll"],
        )
    });
    ok(&s, "no categories", || set_debug_logging(&s, true, &[]));
    let nul: *const c_char = null();
    // SAFETY: an array with one NULL string.
    expect(
        &s,
        "a NULL category name",
        Status::Error,
        "fmi2SetDebugLogging",
        &[],
        || st(unsafe { (s.api.set_debug_logging)(s.component, 1, 1, &nul) }),
    );

    // A message with '%': the unknown category name is quoted in the error.
    let _ = s.take_log();
    let status = set_debug_logging(&s, true, &["50%_%s_%n"]);
    assert_eq!(status, Status::Error);
    let log = s.take_log();
    let line = log
        .iter()
        .find(|r| r.message.starts_with("fmi2SetDebugLogging:") && r.message.contains("50%_%s_%n"))
        .unwrap_or_else(|| panic!("no log line quotes the category name:{}", show(&log)));
    assert!(
        line.raw_message.contains("50%%_%%s_%%n"),
        "'%' not escaped as '%%': {:?}",
        line.raw_message
    );
    let mut chars = line.raw_message.chars();
    while let Some(ch) = chars.next() {
        if ch == '%' {
            assert_eq!(
                chars.next(),
                Some('%'),
                "a lone '%' in {:?} would be read as a printf conversion",
                line.raw_message
            );
        }
    }
    assert_eq!(
        line.instance, name,
        "the instance name must reach the logger unchanged (not escaped)"
    );

    // Errors are delivered with every category off; warnings follow logStatusWarning.
    ok(&s, "all categories off", || {
        set_debug_logging(&s, false, &[])
    });
    expect(
        &s,
        "an error with logging off",
        Status::Error,
        "fmi2DoStep",
        &["illegal call sequence"],
        || s.do_step(0.0, 0.01),
    );
    initialize(&s);
    let get_status = || {
        let mut value = 0;
        // SAFETY: live component, writable value.
        st(unsafe { (s.api.get_status)(s.component, status_kind::DO_STEP_STATUS, &mut value) })
    };
    let _ = s.take_log();
    assert_eq!(get_status(), Status::Discard);
    let log = s.take_log();
    assert!(
        log.is_empty(),
        "a warning was delivered with logStatusWarning off:{}",
        show(&log)
    );
    ok(&s, "logStatusWarning on", || {
        set_debug_logging(&s, true, &["logStatusWarning"])
    });
    expect(
        &s,
        "fmi2GetStatus warning with logStatusWarning on",
        Status::Discard,
        "fmi2GetStatus",
        &[],
        get_status,
    );

    // An instance created with loggingOn = false still reports errors.
    let quiet = Slave::instantiate(&lib, "quiet", &description::guid::<M>(), false)
        .expect("fmi2Instantiate");
    expect(
        &quiet,
        "an error with loggingOn = false",
        Status::Error,
        "fmi2DoStep",
        &["illegal call sequence"],
        || quiet.do_step(0.0, 0.01),
    );
}

// ---- 9. FMU state -------------------------------------------------------------

/// Get the state at t = 1 s, run to 2 s, set the state, run again: the two
/// runs are bit-identical. The same after serializing and deserializing into a
/// fresh initialized instance; serialization is deterministic and round-trips
/// byte for byte. Updating a state in place, independent states, foreign,
/// stale, NULL and invented handles (refused), freeing (the handle becomes
/// NULL) and handles surviving `fmi2Reset`.
pub fn fmu_state_round_trip<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = (1.0 / h).round() as u64;
    let s = instance::<M>(&lib, "state");
    initialize(&s);
    run(&s, &iface, 0, 0, n, h);
    let t1 = fmu_time(&s);
    let input_at_1 = get_real1(&s, iface.drive.value_reference);
    let at_1 = take_state(&s);
    let first = run(&s, &iface, 0, n, n, h);
    assert_nontrivial(&iface, &first);
    let at_2 = take_state(&s);
    let t2 = fmu_time(&s);

    ok(&s, "fmi2SetFMUstate(t = 1)", || s.set_state(at_1));
    assert_eq!(
        fmu_time(&s).to_bits(),
        t1.to_bits(),
        "time after fmi2SetFMUstate"
    );
    assert_eq!(
        get_real1(&s, iface.drive.value_reference).to_bits(),
        input_at_1.to_bits(),
        "input after fmi2SetFMUstate"
    );
    let second = run(&s, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation after fmi2SetFMUstate",
        &first,
        &second,
    );
    ok(&s, "fmi2SetFMUstate(t = 2)", || s.set_state(at_2));
    assert_eq!(fmu_time(&s).to_bits(), t2.to_bits());
    ok(&s, "fmi2SetFMUstate(t = 1) again", || s.set_state(at_1));
    assert_eq!(
        fmu_time(&s).to_bits(),
        t1.to_bits(),
        "states are independent"
    );

    // Update in place: fmi2GetFMUstate with an existing handle.
    let mut reused = at_2.0;
    run(&s, &iface, 0, n, 10, h);
    let t_reused = fmu_time(&s);
    ok(&s, "fmi2GetFMUstate into an existing state", || {
        get_state_into(&s, &mut reused)
    });
    assert!(!reused.is_null());
    ok(&s, "fmi2SetFMUstate(t = 1)", || s.set_state(at_1));
    ok(&s, "fmi2SetFMUstate(updated)", || {
        s.set_state(StateHandle(reused))
    });
    assert_eq!(
        fmu_time(&s).to_bits(),
        t_reused.to_bits(),
        "the updated state holds the new time"
    );
    let at_2 = StateHandle(reused);

    // Serialization: deterministic, round trip, fresh instance.
    let blob = serialize(&s, at_1);
    assert_same_bytes::<M>("serializing one state twice", &blob, &serialize(&s, at_1));
    let mut size = 0usize;
    // SAFETY: writable size.
    ok(&s, "fmi2SerializedFMUstateSize", || {
        st(unsafe { (s.api.serialized_fmu_state_size)(s.component, at_1.0, &mut size) })
    });
    assert_eq!(size, blob.len());
    let mut short = vec![0u8; blob.len() - 1];
    // SAFETY: a buffer of short.len() bytes.
    expect(
        &s,
        "fmi2SerializeFMUstate into a short buffer",
        Status::Error,
        "fmi2SerializeFMUstate",
        &[],
        || {
            st(unsafe {
                (s.api.serialize_fmu_state)(
                    s.component,
                    at_1.0,
                    short.as_mut_ptr() as *mut c_char,
                    short.len(),
                )
            })
        },
    );

    let fresh = instance::<M>(&lib, "fresh");
    initialize(&fresh);
    let (status, restored) = fresh.deserialize(&blob);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2DeSerializeFMUstate of a valid blob: {}",
        show(&fresh.take_log())
    );
    ok(&fresh, "fmi2SetFMUstate(deserialized)", || {
        fresh.set_state(restored)
    });
    assert_eq!(fmu_time(&fresh).to_bits(), t1.to_bits());
    let third = run(&fresh, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation in a fresh instance after deserialization",
        &first,
        &third,
    );
    assert_same_bytes::<M>(
        "deserialize + serialize (round trip)",
        &blob,
        &serialize(&fresh, restored),
    );

    // Handles that are not this instance's.
    let foreign = take_state(&fresh);
    let mut local = 0u64;
    let invented = StateHandle(&mut local as *mut u64 as FmuState);
    for (what, handle) in [
        ("another instance's state", foreign),
        ("an invented pointer", invented),
        ("NULL", StateHandle(null_mut())),
    ] {
        expect(
            &s,
            &format!("fmi2SetFMUstate with {what}"),
            Status::Error,
            "fmi2SetFMUstate",
            &[],
            || s.set_state(handle),
        );
        expect(
            &s,
            &format!("fmi2SerializedFMUstateSize with {what}"),
            Status::Error,
            "fmi2SerializedFMUstateSize",
            &[],
            || st(unsafe { (s.api.serialized_fmu_state_size)(s.component, handle.0, &mut size) }),
        );
    }
    expect(
        &s,
        "fmi2FreeFMUstate of another instance's state",
        Status::Error,
        "fmi2FreeFMUstate",
        &[],
        || s.free_state(foreign),
    );
    ok(
        &fresh,
        "the foreign state is still valid in its owner",
        || fresh.set_state(foreign),
    );
    assert_eq!(local, 0, "an invented handle was written through");

    // Handles survive fmi2Reset.
    ok(&s, "fmi2Reset", || s.reset());
    ok(&s, "fmi2SetFMUstate after fmi2Reset", || s.set_state(at_1));
    let fourth = run(&s, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation of a state set after fmi2Reset",
        &first,
        &fourth,
    );

    // Free everything; freed handles are refused.
    for (slave, handle) in [
        (&s, at_1),
        (&s, at_2),
        (&fresh, restored),
        (&fresh, foreign),
    ] {
        let mut raw = handle.0;
        ok(slave, "fmi2FreeFMUstate", || free_state(slave, &mut raw));
        assert!(
            raw.is_null(),
            "fmi2FreeFMUstate must set the handle to NULL"
        );
    }
    expect(
        &s,
        "fmi2SetFMUstate with a freed state",
        Status::Error,
        "fmi2SetFMUstate",
        &[],
        || s.set_state(at_1),
    );
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(2.0 * t1, h)
    });
}

/// Offsets in the core part of the payload (see `Instance::serialize_snapshot`).
mod core_field {
    pub const MACHINE: usize = 0;
    pub const START: usize = 1;
    pub const HAS_STOP: usize = 9;
    pub const STOP: usize = 10;
    pub const ELAPSED: usize = 18;
    pub const TERMINATED: usize = 26;
    pub const FIRST_VARIABLE: usize = 27;
}

/// Recompute the CRC of a blob after editing its header.
fn recrc(mut blob: Vec<u8>) -> Vec<u8> {
    let n = blob.len() - 4;
    let crc = crc32fast::hash(&blob[..n]);
    blob[n..].copy_from_slice(&crc.to_le_bytes());
    blob
}

/// A copy of `base` with `bytes` written at `at`.
fn edited(base: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
    let mut b = base.to_vec();
    b[at..at + bytes.len()].copy_from_slice(bytes);
    b
}

/// A copy of the framed `blob` with `bytes` written at `at` of its header
/// and a valid CRC.
fn with_header(blob: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
    recrc(edited(blob, at, bytes))
}

/// Deterministic xorshift64 for random payloads (a seed gives the same cases
/// on every run).
fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}

/// fmi2DeSerializeFMUstate refuses `bytes` with `fmi2Error` and a line that
/// contains every needle, and leaves `*target` (the caller's state pointer)
/// as it was.
#[track_caller]
fn refuse_blob(s: &Slave, what: &str, needles: &[&str], bytes: &[u8], target: &mut FmuState) {
    let before = *target;
    expect(
        s,
        what,
        Status::Error,
        "fmi2DeSerializeFMUstate",
        needles,
        || deserialize_into(s, bytes, target),
    );
    assert_eq!(
        *target, before,
        "{what}: a refused fmi2DeSerializeFMUstate changed the state pointer"
    );
}

/// Positions `0..len` to corrupt: all of them up to `limit`; beyond that the
/// first 192 (frame header and core fields), the last 64 (end of the payload
/// and the checksum) and evenly spaced ones in between.
fn sample_positions(len: usize, limit: usize) -> Vec<usize> {
    if len <= limit {
        return (0..len).collect();
    }
    let mut positions: BTreeSet<usize> = (0..192).chain(len - 64..len).collect();
    let middle = limit.saturating_sub(positions.len()).max(1);
    let span = len - 256;
    positions.extend((0..middle).map(|i| 192 + i * span / middle));
    positions.into_iter().collect()
}

/// Run `body(library, progress)` on its own thread; panic with the last
/// `progress` text if it does not finish within `limit`, and pass its panic on.
fn watchdog(library: &Path, limit: std::time::Duration, body: fn(&Path, &Mutex<String>)) {
    use std::sync::{mpsc, Arc};
    let progress = Arc::new(Mutex::new(String::from("start")));
    let (done, finished) = mpsc::channel::<()>();
    let (path, shared) = (library.to_path_buf(), Arc::clone(&progress));
    let worker = std::thread::spawn(move || {
        let _disconnect_on_exit = done; // dropped on return and on panic
        body(&path, &shared);
    });
    if let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(limit) {
        panic!(
            "no answer within {limit:?}: the FMU hangs (last case: {})",
            progress.lock().unwrap_or_else(|e| e.into_inner())
        );
    }
    if let Err(payload) = worker.join() {
        std::panic::resume_unwind(payload);
    }
}

/// Deserializing a corrupt blob returns `fmi2Error` with a log line from
/// fmi2DeSerializeFMUstate, leaves the caller's state pointer and the target
/// state untouched, and never crashes: every truncation and every single-bit
/// flip (sampled for blobs over 1 KiB, see [`sample_positions`]), forged
/// frames with a valid checksum (wrong GUID, versions, lengths, absurd length
/// fields, short/long payloads, invalid core fields, a NaN in the first
/// settable variable) and random payloads. Byte-wise payload corruption with
/// a valid checksum is either refused or gives a state that can be set and
/// stepped without a panic inside the FMU. The check fails (naming the case)
/// if the FMU does not answer within 120 s.
pub fn corrupt_state_blobs<M: Model>(library: &Path) {
    watchdog(
        library,
        std::time::Duration::from_secs(120),
        corrupt_state_blobs_body::<M>,
    );
}

fn corrupt_state_blobs_body<M: Model>(library: &Path, progress: &Mutex<String>) {
    let note = |what: &str| {
        *progress.lock().unwrap_or_else(|e| e.into_inner()) = what.to_string();
    };
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let guid = description::guid::<M>();
    let s = instance::<M>(&lib, "corrupt");
    initialize(&s);
    run(&s, &iface, 0, 0, 25, h);
    let good = take_state(&s);
    let blob = serialize(&s, good);
    let good_time = fmu_time(&s);
    run(&s, &iface, 0, 25, 5, h);

    let mut target = good.0;
    let refused = |what: &str, bytes: &[u8], target: &mut FmuState| {
        note(what);
        refuse_blob(&s, what, &[], bytes, target);
    };
    for len in sample_positions(blob.len(), 1024) {
        refused(
            &format!("blob truncated to {len} of {} bytes", blob.len()),
            &blob[..len],
            &mut target,
        );
    }
    for byte in sample_positions(blob.len(), 1024) {
        for bit in 0..8 {
            let mut bad = blob.clone();
            bad[byte] ^= 1 << bit;
            refused(
                &format!("bit {bit} of byte {byte} of {} flipped", blob.len()),
                &bad,
                &mut target,
            );
        }
    }

    // Forged frames with a valid checksum.
    let payload = fmu_state::unframe(&guid, M::STATE_VERSION, &blob)
        .expect("own blob")
        .to_vec();
    let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
    let edit = |at: usize, bytes: &[u8]| frame(&edited(&payload, at, bytes));
    let length_at = 14 + guid.len();
    let mut forged: Vec<(String, Vec<u8>)> = Vec::new();
    for len in [
        u64::MAX,
        fmu_state::MAX_PAYLOAD + 1,
        payload.len() as u64 + 1,
        payload.len() as u64 - 1,
        0,
    ] {
        let bytes = with_header(&blob, length_at, &len.to_le_bytes());
        forged.push((format!("payload length field = {len}"), bytes));
    }
    let mut other_guid = guid.clone().into_bytes();
    other_guid[1] = if other_guid[1] == b'0' { b'1' } else { b'0' };
    let other_guid = String::from_utf8(other_guid).unwrap();
    let mut long = payload.clone();
    long.push(0);
    let version = (fmu_state::FORMAT_VERSION + 1).to_le_bytes();
    let frames = [
        (
            "GUID length field = 65535",
            with_header(&blob, 12, &u16::MAX.to_le_bytes()),
        ),
        ("frame format version + 1", with_header(&blob, 8, &version)),
        (
            "model state version + 1",
            fmu_state::frame(&guid, M::STATE_VERSION.wrapping_add(1), &payload),
        ),
        (
            "another GUID of the same length",
            fmu_state::frame(&other_guid, M::STATE_VERSION, &payload),
        ),
        (
            "payload one byte short",
            frame(&payload[..payload.len() - 1]),
        ),
        ("payload one byte long", frame(&long)),
        ("empty payload", frame(&[])),
    ];
    forged.extend(frames.map(|(what, bytes)| (what.to_string(), bytes)));
    use core_field::*;
    for code in [0u8, 32, 64, 255] {
        forged.push((format!("machine state code {code}"), edit(MACHINE, &[code])));
    }
    let has_stop = edited(&payload, HAS_STOP, &[1]);
    let core = [
        ("start time NaN", edit(START, &f64::NAN.to_le_bytes())),
        ("start time inf", edit(START, &f64::INFINITY.to_le_bytes())),
        ("stop-time flag 2", edit(HAS_STOP, &[2])),
        ("terminated flag 2", edit(TERMINATED, &[2])),
        (
            "elapsed time u64::MAX ns",
            edit(ELAPSED, &u64::MAX.to_le_bytes()),
        ),
        (
            "stop time NaN",
            frame(&edited(&has_stop, STOP, &f64::NAN.to_le_bytes())),
        ),
        (
            "stop time before start time",
            frame(&edited(&has_stop, STOP, &(-1.0f64).to_le_bytes())),
        ),
    ];
    forged.extend(core.map(|(what, bytes)| (what.to_string(), bytes)));
    if let Some(v) = M::VARIABLES.iter().find(|v| v.is_settable()) {
        if v.var_type() == VarType::Real {
            let nan = edit(FIRST_VARIABLE, &f64::NAN.to_le_bytes());
            forged.push((format!("{} = NaN", v.name), nan));
        }
    }
    let mut next = xorshift(0x9E37_79B9_7F4A_7C15);
    for i in 0..200 {
        let len = (next() % (2 * payload.len() as u64)) as usize;
        let random: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        forged.push((format!("random payload {i} of {len} bytes"), frame(&random)));
    }
    for (what, bytes) in &forged {
        refused(what, bytes, &mut target);
    }
    ok(&s, "fmi2SetFMUstate after the refused blobs", || {
        s.set_state(good)
    });
    assert_eq!(
        fmu_time(&s).to_bits(),
        good_time.to_bits(),
        "the target state changed"
    );

    // Byte-wise corruption with a valid checksum: refused, or a usable state.
    let panicked = |log: &[LogRecord]| log.iter().any(|r| r.message.contains("internal error"));
    let mut accepted = 0;
    for at in sample_positions(payload.len(), 512) {
        for value in [0x00u8, 0xFF, payload[at] ^ 0x80] {
            if payload[at] == value {
                continue;
            }
            let what = format!("payload byte {at} = {value:#04x} (valid checksum)");
            note(&what);
            let mut p = payload.clone();
            p[at] = value;
            let mut state: FmuState = null_mut();
            let _ = s.take_log();
            let status = deserialize_into(&s, &frame(&p), &mut state);
            let log = s.take_log();
            assert!(!panicked(&log), "{what}: the FMU panicked:{}", show(&log));
            match status {
                Status::Error => check_logged(
                    &log,
                    &what,
                    status,
                    Status::Error,
                    "fmi2DeSerializeFMUstate",
                    &[],
                ),
                Status::Ok => {
                    accepted += 1;
                    ok(&s, &what, || s.set_state(StateHandle(state)));
                    note(&format!("{what}: fmi2DoStep on the accepted state"));
                    // SAFETY: live component.
                    let _ = st(unsafe { (s.api.do_step)(s.component, fmu_time(&s), h, 1) });
                    let log = s.take_log();
                    assert!(
                        !panicked(&log),
                        "{what}: stepping the accepted state panicked:{}",
                        show(&log)
                    );
                    ok(&s, "fmi2FreeFMUstate", || free_state(&s, &mut state));
                    ok(&s, "fmi2Reset", || s.reset());
                    ok(&s, "fmi2SetFMUstate(good)", || s.set_state(good));
                }
                other => panic!("{what}: fmi2DeSerializeFMUstate returned {}", other.name()),
            }
        }
    }
    eprintln!(
        "{}: {accepted} byte-wise corrupted payloads of {} bytes were valid states",
        M::MODEL_IDENTIFIER,
        payload.len()
    );
    ok(&s, "fmi2FreeFMUstate", || s.free_state(good));
}

/// A state of another FMU (`O`, loaded from `other_library`) is refused:
/// its blob by fmi2DeSerializeFMUstate (naming the GUID), its handle by
/// fmi2SetFMUstate.
pub fn foreign_state_rejected<M: Model, O: Model>(library: &Path, other_library: &Path) {
    let lib = load(library);
    let other_lib = load(other_library);
    let iface = Interface::<O>::new();
    let other = instance::<O>(&other_lib, "other");
    initialize(&other);
    run(&other, &iface, 0, 0, 10, nominal_step::<O>());
    let handle = take_state(&other);
    let blob = serialize(&other, handle);

    let s = instance::<M>(&lib, "foreign");
    initialize(&s);
    let mut target: FmuState = null_mut();
    // With equal state versions the frame check reaches (and names) the GUID.
    let needles: &[&str] = if M::STATE_VERSION == O::STATE_VERSION {
        &["GUID"]
    } else {
        &[]
    };
    let what = format!("fmi2DeSerializeFMUstate of a {} blob", O::MODEL_IDENTIFIER);
    refuse_blob(&s, &what, needles, &blob, &mut target);
    expect(
        &s,
        &format!("fmi2SetFMUstate with a {} state", O::MODEL_IDENTIFIER),
        Status::Error,
        "fmi2SetFMUstate",
        &[],
        || s.set_state(handle),
    );
    ok(&other, "fmi2FreeFMUstate", || other.free_state(handle));
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}

// ---- 10. fmi2Reset ---------------------------------------------------------------

/// `fmi2Reset` from StepComplete, Terminated, after a refused call, from
/// Instantiated and from InitializationMode returns `fmi2OK`, restores the
/// start values, and a fresh run reproduces the first bit for bit;
/// `fmi2Terminate` right after `fmi2Reset` is accepted.
pub fn reset<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 200;
    let s = instance::<M>(&lib, "reset");
    let start_value = get_real1(&s, iface.drive.value_reference);
    initialize(&s);
    let first = run(&s, &iface, 0, 0, n, h);
    assert_nontrivial(&iface, &first);
    let again = |what: &str| {
        assert_eq!(
            get_real1(&s, iface.drive.value_reference).to_bits(),
            start_value.to_bits(),
            "{what}: fmi2Reset did not restore the start value of {}",
            iface.drive.name
        );
        initialize(&s);
        let rows = run(&s, &iface, 0, 0, n, h);
        assert_same(&iface, what, &first, &rows);
    };
    ok(&s, "fmi2Reset from StepComplete", || s.reset());
    again("a run after fmi2Reset from StepComplete");
    ok(&s, "fmi2Terminate", || terminate(&s));
    ok(&s, "fmi2Reset from Terminated", || s.reset());
    again("a run after fmi2Reset from Terminated");
    expect(
        &s,
        "a refused fmi2DoStep",
        Status::Error,
        "fmi2DoStep",
        &[],
        || s.do_step(-1.0, h),
    );
    ok(&s, "fmi2Reset after fmi2Error", || s.reset());
    ok(&s, "fmi2Terminate right after fmi2Reset", || terminate(&s));
    ok(&s, "fmi2Reset from Terminated (again)", || s.reset());
    ok(&s, "fmi2Reset from Instantiated", || s.reset());
    ok(&s, "set input", || {
        s.set_real(&[iface.drive.value_reference], &[0.75])
    });
    ok(&s, "setup", || setup(&s, 0.0, None));
    ok(&s, "enter", || enter_init(&s));
    ok(&s, "fmi2Reset from InitializationMode", || s.reset());
    again("a run after fmi2Reset from InitializationMode");
}

/// `provoke` is called on a fresh instance before initialization and must set
/// it up so that stepping it fails into the Error state (e.g. parameters that
/// make the model diverge). Then: the failing step logs and returns
/// `fmi2Error`; stepping, setting and FMU-state calls are illegal; outputs
/// stay readable; `fmi2Reset` returns `fmi2OK` and a fresh run reproduces a
/// clean instance bit for bit.
pub fn reset_from_error_state<M: Model>(library: &Path, provoke: impl Fn(&Slave)) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 100;
    let reference = reference_run(&lib, &iface, n, h);
    let s = instance::<M>(&lib, "error-state");
    provoke(&s);
    let _ = s.take_log();
    initialize(&s);
    let mut failed = false;
    for k in 0..1000u64 {
        let value = iface.drive_value(0, k);
        ok(&s, "set input", || {
            s.set_real(&[iface.drive.value_reference], &[value])
        });
        let status = s.do_step(k as f64 * h, h);
        if status == Status::Ok {
            continue;
        }
        check_logged(
            &s.take_log(),
            "the failing step",
            status,
            Status::Error,
            "fmi2DoStep",
            &["Error state"],
        );
        failed = true;
        break;
    }
    assert!(
        failed,
        "provoke did not make {} fail within 1000 steps",
        M::MODEL_IDENTIFIER
    );
    const ILLEGAL: &str = "illegal call sequence (state Error)";
    expect_each(
        &s,
        Status::Error,
        &[ILLEGAL],
        "in the Error state",
        &[
            // The time query runs after expect has cleared the log.
            ("fmi2DoStep", "", &|| s.do_step(fmu_time_unchecked(&s), h)),
            ("fmi2SetReal", "", &|| {
                s.set_real(&[iface.drive.value_reference], &[0.0])
            }),
            ("fmi2GetFMUstate", "", &|| s.get_state().0),
            ("fmi2Terminate", "", &|| terminate(&s)),
        ],
    );
    let (status, _) = s.get_real(&iface.real_outputs);
    assert_eq!(
        status,
        Status::Ok,
        "outputs must stay readable in the Error state: {}",
        show(&s.take_log())
    );
    ok(&s, "fmi2Reset from the Error state", || s.reset());
    initialize(&s);
    let rows = run(&s, &iface, 0, 0, n, h);
    assert_same(
        &iface,
        "a run after fmi2Reset from the Error state",
        &reference,
        &rows,
    );
}

/// The FMU time if available, else 0 (for calls that must fail anyway).
fn fmu_time_unchecked(s: &Slave) -> f64 {
    let mut t = 0.0;
    // SAFETY: live component, writable value.
    let _ =
        unsafe { (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut t) };
    let _ = s.take_log();
    t
}

// ---- 11. threads -----------------------------------------------------------------

/// Instances of one library stepped concurrently in threads (2000 steps each,
/// different inputs) give bit-identical outputs to the same runs done one
/// after the other: no shared mutable state between instances.
pub fn parallel_instances<M: Model>(library: &Path, threads: u32) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 2000;
    let sequential: Vec<Vec<Row>> = (0..threads)
        .map(|variant| {
            let s = instance::<M>(&lib, &format!("sequential-{variant}"));
            initialize(&s);
            run(&s, &iface, variant, 0, n, h)
        })
        .collect();
    for rows in &sequential {
        assert_nontrivial(&iface, rows);
    }
    assert_ne!(
        sequential[0], sequential[1],
        "different inputs must give different runs"
    );
    let slaves: Vec<Slave> = (0..threads)
        .map(|variant| {
            let s = instance::<M>(&lib, &format!("parallel-{variant}"));
            initialize(&s);
            s
        })
        .collect();
    let barrier = std::sync::Barrier::new(threads as usize);
    let parallel: Vec<Vec<Row>> = std::thread::scope(|scope| {
        let handles: Vec<_> = slaves
            .into_iter()
            .enumerate()
            .map(|(variant, s)| {
                let (iface, barrier) = (&iface, &barrier);
                scope.spawn(move || {
                    barrier.wait();
                    run(&s, iface, variant as u32, 0, n, h)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|t| t.join().expect("stepping thread panicked"))
            .collect()
    });
    for (variant, (seq, par)) in sequential.iter().zip(&parallel).enumerate() {
        assert_same(
            &iface,
            &format!("instance {variant}: threaded vs sequential"),
            seq,
            par,
        );
    }
}

// ---- 12. unsupported functions and status queries ----------------------------------

/// The optional functions the XML declares absent return `fmi2Error` with a
/// log line and write nothing; `fmi2GetBooleanStatus(fmi2Terminated)` is
/// `fmi2OK` and false; `fmi2GetStatus(fmi2DoStepStatus)` and the other
/// unavailable status kinds are `fmi2Discard` with a log line;
/// `fmi2GetRealStatus(fmi2LastSuccessfulTime)` is the FMU time.
pub fn unsupported_functions<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "unsupported");
    let c = s.component;
    let api = &lib.api;
    let input = [iface.drive.value_reference];
    let output = [iface.output.value_reference];
    let order = [1 as c_int];
    let one = [1.0f64];
    let mut out = [-3.25f64];
    let mut string: *const c_char = null();
    // Raw pointers, so that the closures below only read their captures.
    let (out_p, string_p) = (out.as_mut_ptr(), &raw mut string);
    let (input, output, order) = (input.as_ptr(), output.as_ptr(), order.as_ptr());
    // SAFETY (these closures): one-element arrays, writable values.
    let set_input_derivatives = unsafe {
        || {
            st((api.set_real_input_derivatives)(
                c,
                input,
                1,
                order,
                one.as_ptr(),
            ))
        }
    };
    let unsupported: [Call; 3] = unsafe {
        [
            ("fmi2GetDirectionalDerivative", "", &|| {
                st((api.get_directional_derivative)(
                    c,
                    output,
                    1,
                    input,
                    1,
                    one.as_ptr(),
                    out_p,
                ))
            }),
            ("fmi2SetRealInputDerivatives", "", &set_input_derivatives),
            ("fmi2GetRealOutputDerivatives", "", &|| {
                st((api.get_real_output_derivatives)(
                    c, output, 1, order, out_p,
                ))
            }),
        ]
    };
    let kind = status_kind::DO_STEP_STATUS;
    let discarded: [Call; 5] = unsafe {
        [
            ("fmi2GetStatus", "(fmi2DoStepStatus)", &|| {
                st((api.get_status)(c, kind, &mut 0))
            }),
            ("fmi2GetBooleanStatus", "(fmi2DoStepStatus)", &|| {
                st((api.get_boolean_status)(c, kind, &mut 7))
            }),
            ("fmi2GetRealStatus", "(fmi2DoStepStatus)", &|| {
                let mut t = f64::NAN;
                st((api.get_real_status)(c, kind, &mut t))
            }),
            ("fmi2GetIntegerStatus", "(fmi2DoStepStatus)", &|| {
                st((api.get_integer_status)(c, kind, &mut 0))
            }),
            ("fmi2GetStringStatus", "(fmi2PendingStatus)", &|| {
                let kind = status_kind::PENDING_STATUS;
                st((api.get_string_status)(c, kind, string_p))
            }),
        ]
    };
    expect(
        &s,
        "fmi2SetRealInputDerivatives before initialization",
        Status::Error,
        "fmi2SetRealInputDerivatives",
        &["not supported"],
        set_input_derivatives,
    );
    initialize(&s);
    ok(&s, "fmi2DoStep", || s.do_step(0.0, nominal_step::<M>()));
    expect_each(&s, Status::Error, &["not supported"], "", &unsupported);
    assert_eq!(out[0], -3.25, "an unsupported function wrote its output");

    let mut flag: c_int = 7;
    ok(&s, "fmi2GetBooleanStatus(fmi2Terminated)", || {
        // SAFETY: live component, writable value.
        st(unsafe { (api.get_boolean_status)(c, status_kind::TERMINATED, &mut flag) })
    });
    assert_eq!(flag, 0, "fmi2Terminated must be false");
    expect_each(&s, Status::Discard, &[], "", &discarded);
    assert!(string.is_null(), "fmi2GetStringStatus wrote its output");
    assert_eq!(
        fmu_time(&s),
        nominal_step::<M>(),
        "fmi2LastSuccessfulTime after one step"
    );
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(nominal_step::<M>(), nominal_step::<M>())
    });
}

// ---- 13. reliability ----------------------------------------------------------------

/// Hostile FMU-state blobs are refused with `fmi2Error` and a line from
/// fmi2DeSerializeFMUstate (naming the reason where it is a header field),
/// leave the caller's state pointer untouched, and change nothing: after
/// them the instance restores its own state and continues bit-identically.
/// Cases (adding to [`corrupt_state_blobs`]): an older (and every other)
/// frame format version and model state version with a valid checksum;
/// absurd payload and GUID length fields with a valid checksum, and a real
/// payload of [`fmu_state::MAX_PAYLOAD`] + 1 bytes; the other FMU's blob,
/// its payload in this FMU's frame and this FMU's payload under the other's
/// GUID; random payloads with a valid checksum (random lengths and exactly
/// the real length); unframed random bytes; core fields that no call
/// sequence can produce (Instantiated with the clock running, StepComplete
/// with fmi2Terminated, StepFailed without, a state without model data
/// claiming StepComplete); every truncation and a bit flip in every byte
/// (sampled beyond 1 KiB). The states serialized before initialization and
/// in Terminated right after instantiation are valid and accepted.
pub fn hostile_state_blobs<M: Model, O: Model>(library: &Path, other_library: &Path) {
    let lib = load(library);
    let other_lib = load(other_library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let guid = description::guid::<M>();
    let s = instance::<M>(&lib, "hostile");
    let unset = take_state(&s);
    let unset_blob = serialize(&s, unset);
    ok(&s, "fmi2FreeFMUstate", || s.free_state(unset));
    ok(&s, "fmi2Terminate right after instantiation", || {
        terminate(&s)
    });
    let never_initialized = take_state(&s);
    let never_initialized_blob = serialize(&s, never_initialized);
    ok(&s, "fmi2FreeFMUstate", || s.free_state(never_initialized));
    ok(&s, "fmi2Reset", || s.reset());
    initialize(&s);
    run(&s, &iface, 0, 0, 25, h);
    let good = take_state(&s);
    let blob = serialize(&s, good);
    let good_time = fmu_time(&s);
    let continuation = run(&s, &iface, 0, 25, 20, h);

    let other_iface = Interface::<O>::new();
    let other = instance::<O>(&other_lib, "other");
    initialize(&other);
    run(&other, &other_iface, 0, 0, 10, nominal_step::<O>());
    let other_handle = take_state(&other);
    let other_blob = serialize(&other, other_handle);
    let other_guid = description::guid::<O>();

    let payload = fmu_state::unframe(&guid, M::STATE_VERSION, &blob)
        .expect("own blob")
        .to_vec();
    let unset_payload = fmu_state::unframe(&guid, M::STATE_VERSION, &unset_blob)
        .expect("own blob before initialization")
        .to_vec();
    let other_payload = fmu_state::unframe(&other_guid, O::STATE_VERSION, &other_blob)
        .expect("the other FMU's own blob")
        .to_vec();
    let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
    let length_at = 14 + guid.len();
    let header = |at: usize, bytes: &[u8]| with_header(&blob, at, bytes);
    type Case = (String, Vec<u8>, &'static [&'static str]);
    let mut cases: Vec<Case> = Vec::new();
    for v in [0u16, 2, 3, 0x100, u16::MAX] {
        if v != fmu_state::FORMAT_VERSION {
            cases.push((
                format!("frame format version {v} (valid CRC)"),
                header(8, &v.to_le_bytes()),
                &["format version"],
            ));
        }
    }
    for v in [
        0u16,
        M::STATE_VERSION.wrapping_sub(1),
        M::STATE_VERSION.wrapping_add(1),
        u16::MAX,
    ] {
        if v != M::STATE_VERSION {
            cases.push((
                format!(
                    "model state version {v} (this FMU: {}, valid CRC)",
                    M::STATE_VERSION
                ),
                fmu_state::frame(&guid, v, &payload),
                &["model state version"],
            ));
        }
    }
    let real = payload.len() as u64;
    for v in [
        u64::MAX,
        i64::MAX as u64,
        1 << 63,
        1 << 32,
        fmu_state::MAX_PAYLOAD,
        fmu_state::MAX_PAYLOAD + 1,
        real + 1,
        real - 1,
        0,
    ] {
        cases.push((
            format!("payload length field {v} (valid CRC)"),
            header(length_at, &v.to_le_bytes()),
            &["payload length"],
        ));
    }
    for v in [
        0u16,
        1,
        guid.len() as u16 - 1,
        guid.len() as u16 + 1,
        u16::MAX,
    ] {
        cases.push((
            format!("GUID length field {v} (valid CRC)"),
            header(12, &v.to_le_bytes()),
            &[],
        ));
    }
    cases.push((
        format!(
            "a payload of MAX_PAYLOAD + 1 = {} bytes (valid CRC)",
            fmu_state::MAX_PAYLOAD + 1
        ),
        frame(&vec![0u8; fmu_state::MAX_PAYLOAD as usize + 1]),
        &["payload length"],
    ));
    cases.push((
        format!("a {} state blob", O::MODEL_IDENTIFIER),
        other_blob.clone(),
        &["GUID"],
    ));
    cases.push((
        format!("a {} payload in this FMU's frame", O::MODEL_IDENTIFIER),
        frame(&other_payload),
        &[],
    ));
    cases.push((
        format!(
            "this FMU's payload under the GUID of {}",
            O::MODEL_IDENTIFIER
        ),
        fmu_state::frame(&other_guid, M::STATE_VERSION, &payload),
        &["GUID"],
    ));
    use core_field::*;
    let edit = |base: &[u8], edits: &[(usize, u8)]| {
        let mut p = base.to_vec();
        for &(at, v) in edits {
            p[at] = v;
        }
        frame(&p)
    };
    let code = |m: crate::state_machine::MachineState| m.code();
    use crate::state_machine::MachineState as MS;
    for (what, bytes) in [
        (
            "Instantiated with the clock running",
            edit(&payload, &[(MACHINE, code(MS::Instantiated))]),
        ),
        (
            "InitializationMode with the clock running",
            edit(&payload, &[(MACHINE, code(MS::InitializationMode))]),
        ),
        (
            "StepComplete with fmi2Terminated = true",
            edit(&payload, &[(TERMINATED, 1)]),
        ),
        (
            "StepFailed with fmi2Terminated = false",
            edit(&payload, &[(MACHINE, code(MS::StepFailed))]),
        ),
        (
            "the Error state",
            edit(&payload, &[(MACHINE, code(MS::Error))]),
        ),
        (
            "StepComplete without model data",
            edit(&unset_payload, &[(MACHINE, code(MS::StepComplete))]),
        ),
        (
            "Instantiated with fmi2Terminated = true",
            edit(&unset_payload, &[(TERMINATED, 1)]),
        ),
        (
            "Terminated without model data, with fmi2Terminated = true",
            edit(
                &unset_payload,
                &[(MACHINE, code(MS::Terminated)), (TERMINATED, 1)],
            ),
        ),
    ] {
        cases.push((format!("{what} (valid CRC)"), bytes, &[]));
    }
    let mut next = xorshift(0x2545_F491_4F6C_DD1D);
    for i in 0..300 {
        let len = match i % 3 {
            0 => payload.len(),
            1 => (next() % (2 * payload.len() as u64 + 1)) as usize,
            _ => (next() % 64) as usize,
        };
        let random: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        cases.push((
            format!("random payload {i} of {len} bytes (valid CRC)"),
            frame(&random),
            &[],
        ));
    }
    for i in 0..50 {
        let len = (next() % 512) as usize;
        let mut random: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        if i % 2 == 0 {
            let mut b = fmu_state::MAGIC.to_vec();
            b.append(&mut random);
            random = b;
        }
        cases.push((
            format!("{} unframed random bytes", random.len()),
            random,
            &[],
        ));
    }
    for len in sample_positions(blob.len(), 1024) {
        cases.push((
            format!("truncated to {len} of {} bytes", blob.len()),
            blob[..len].to_vec(),
            &[],
        ));
    }
    for (i, byte) in sample_positions(blob.len(), 1024).into_iter().enumerate() {
        let mut b = blob.clone();
        b[byte] ^= 1 << (i % 8);
        cases.push((format!("bit {} of byte {byte} flipped", i % 8), b, &[]));
    }

    let mut target = good.0;
    for (what, bytes, needles) in &cases {
        refuse_blob(&s, what, needles, bytes, &mut target);
    }
    // Into a NULL pointer: a refused blob creates no state.
    let mut fresh: FmuState = null_mut();
    let truncated = &blob[..blob.len() - 1];
    refuse_blob(
        &s,
        "a refused blob into a NULL state",
        &[],
        truncated,
        &mut fresh,
    );

    // The states before initialization are valid.
    for (what, bytes) in [
        ("a state serialized in Instantiated", &unset_blob),
        (
            "a state serialized in Terminated right after instantiation",
            &never_initialized_blob,
        ),
    ] {
        let mut state: FmuState = null_mut();
        ok(&s, what, || deserialize_into(&s, bytes, &mut state));
        ok(&s, "fmi2FreeFMUstate", || free_state(&s, &mut state));
    }

    ok(&s, "fmi2SetFMUstate after the hostile blobs", || {
        s.set_state(good)
    });
    assert_eq!(fmu_time(&s).to_bits(), good_time.to_bits());
    let again = run(&s, &iface, 0, 25, 20, h);
    assert_same(
        &iface,
        "the continuation after the hostile blobs",
        &continuation,
        &again,
    );
    ok(&s, "fmi2FreeFMUstate", || s.free_state(good));
    ok(&other, "fmi2FreeFMUstate", || {
        other.free_state(other_handle)
    });
}

/// FMU states taken before `fmi2ExitInitializationMode` (after initial
/// outputs were computed and a parameter changed since) and in Terminated
/// right after `fmi2Reset` survive serialization: restored through a blob
/// they initialize exactly like an instance that was never snapshotted.
/// The parameter changed is the first fixed Integer parameter with at most
/// four values (it may change the layout of the model's internal state).
pub fn fmu_state_before_initialization<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 100;
    let parameter = M::VARIABLES.iter().find(|v| {
        v.causality == Causality::Parameter
            && v.variability == Variability::Fixed
            && v.var_type() == VarType::Integer
            && matches!((v.min, v.max), (Some(lo), Some(hi)) if hi > lo && hi - lo <= 3.0)
    });
    let changed = |s: &Slave| {
        if let Some(p) = parameter {
            let x = get_integer1(s, p.value_reference);
            let y = if (x as f64) < p.max.unwrap() {
                x + 1
            } else {
                x - 1
            };
            ok(s, &format!("{} = {y}", p.name), || {
                s.set_integer(&[p.value_reference], &[y])
            });
        }
    };
    let reference = {
        let s = instance::<M>(&lib, "reference");
        changed(&s);
        initialize(&s);
        run(&s, &iface, 0, 0, n, h)
    };
    assert_nontrivial(&iface, &reference);

    let s = instance::<M>(&lib, "before-initialization");
    let through_blob = |what: &str| {
        let handle = take_state(&s);
        let blob = serialize(&s, handle);
        let mut restored: FmuState = null_mut();
        ok(&s, &format!("fmi2DeSerializeFMUstate of {what}"), || {
            deserialize_into(&s, &blob, &mut restored)
        });
        ok(&s, &format!("fmi2SetFMUstate({what})"), || {
            s.set_state(StateHandle(restored))
        });
        assert_same_bytes::<M>(
            &format!("{what}: serialize(deserialize(blob))"),
            &blob,
            &serialize(&s, StateHandle(restored)),
        );
        ok(&s, "fmi2FreeFMUstate", || s.free_state(handle));
        ok(&s, "fmi2FreeFMUstate", || free_state(&s, &mut restored));
    };
    // Terminated right after fmi2Reset: nothing was initialized.
    ok(&s, "fmi2Terminate right after instantiation", || {
        terminate(&s)
    });
    through_blob("a Terminated state that was never initialized");
    ok(&s, "fmi2Reset", || s.reset());
    // Initial outputs computed with the start values, then a parameter changed.
    let _ = observe(&s, &iface);
    changed(&s);
    through_blob("a state in Instantiated");
    ok(&s, "fmi2SetupExperiment", || setup(&s, 0.0, None));
    ok(&s, "fmi2EnterInitializationMode", || enter_init(&s));
    let _ = observe(&s, &iface);
    through_blob("a state in InitializationMode");
    ok(&s, "fmi2ExitInitializationMode", || exit_init(&s));
    let rows = run(&s, &iface, 0, 0, n, h);
    assert_same(
        &iface,
        "a run initialized from states restored through blobs",
        &reference,
        &rows,
    );
}

/// A locked instance and the outputs it produced so far.
type SlotGuard<'a, 'l> = std::sync::MutexGuard<'a, (Slave<'l>, Vec<Row>)>;

/// `instances` instances of one library stepped from `threads` threads,
/// 2000 steps each with different inputs, the instances migrating between
/// threads every 100 steps (as a master's thread pool may move them), give
/// outputs bit-identical to the same runs done one after the other.
pub fn parallel_instances_migrating<M: Model>(library: &Path, instances: u32, threads: u32) {
    use std::sync::Barrier;
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let (n, chunk) = (2000u64, 100u64);
    let sequential: Vec<Vec<Row>> = (0..instances)
        .map(|variant| {
            let s = instance::<M>(&lib, &format!("sequential-{variant}"));
            initialize(&s);
            run(&s, &iface, variant, 0, n, h)
        })
        .collect();
    for rows in &sequential {
        assert_nontrivial(&iface, rows);
    }
    assert_ne!(
        sequential[0],
        sequential[instances as usize - 1],
        "different inputs must give different runs"
    );
    let slots: Vec<Mutex<(Slave, Vec<Row>)>> = (0..instances)
        .map(|variant| {
            let s = instance::<M>(&lib, &format!("parallel-{variant}"));
            initialize(&s);
            Mutex::new((s, Vec::with_capacity(n as usize)))
        })
        .collect();
    let barrier = Barrier::new(threads as usize);
    std::thread::scope(|scope| {
        for t in 0..threads {
            let (slots, iface, barrier) = (&slots, &iface, &barrier);
            scope.spawn(move || {
                for c in 0..n / chunk {
                    barrier.wait();
                    // This chunk's instances of thread t; every thread takes
                    // other ones in the next chunk.
                    let mut mine: Vec<(u32, SlotGuard)> = (0..instances)
                        .filter(|i| (*i as u64 + c) % threads as u64 == t as u64)
                        .map(|i| (i, slots[i as usize].lock().expect("not poisoned")))
                        .collect();
                    for k in c * chunk..(c + 1) * chunk {
                        for (variant, slot) in mine.iter_mut() {
                            let (s, rows) = &mut **slot;
                            rows.extend(run(s, iface, *variant, k, 1, h));
                        }
                    }
                }
            });
        }
    });
    for (variant, (seq, slot)) in sequential.iter().zip(slots).enumerate() {
        let (_, par) = slot.into_inner().expect("not poisoned");
        assert_same(
            &iface,
            &format!("instance {variant}: {threads} migrating threads vs sequential"),
            seq,
            &par,
        );
    }
}

/// Resident memory of this process (`VmRSS` of /proc/self/status), KiB;
/// `None` where there is no procfs.
#[cfg(not(windows))]
pub fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resident memory of this process (the working set), KiB.
#[cfg(windows)]
pub fn resident_kib() -> Option<u64> {
    /// PROCESS_MEMORY_COUNTERS of psapi.h.
    #[repr(C)]
    #[derive(Default)]
    struct Counters {
        cb: u32,
        page_fault_count: u32,
        peak_working_set_size: usize,
        working_set_size: usize,
        quota_peak_paged_pool_usage: usize,
        quota_paged_pool_usage: usize,
        quota_peak_non_paged_pool_usage: usize,
        quota_non_paged_pool_usage: usize,
        pagefile_usage: usize,
        peak_pagefile_usage: usize,
    }
    #[link(name = "kernel32")]
    extern "system" {
        fn GetCurrentProcess() -> *mut std::ffi::c_void;
        fn K32GetProcessMemoryInfo(
            process: *mut std::ffi::c_void,
            counters: *mut Counters,
            cb: u32,
        ) -> i32;
    }
    let mut counters = Counters {
        cb: std::mem::size_of::<Counters>() as u32,
        ..Counters::default()
    };
    // SAFETY: the pseudo-handle of this process and a correctly sized struct.
    let ok = unsafe { K32GetProcessMemoryInfo(GetCurrentProcess(), &mut counters, counters.cb) };
    (ok != 0).then_some(counters.working_set_size as u64 / 1024)
}

/// Resident memory around [`memory_cycles`].
#[derive(Clone, Copy, Debug)]
pub struct MemoryReport {
    pub warm_up_cycles: u64,
    pub cycles: u64,
    /// VmRSS after the warm-up cycles, KiB.
    pub after_warm_up_kib: Option<u64>,
    /// VmRSS after all cycles, KiB.
    pub after_kib: Option<u64>,
}

impl MemoryReport {
    pub fn growth_kib(&self) -> Option<i64> {
        Some(self.after_kib? as i64 - self.after_warm_up_kib? as i64)
    }
}

/// One life of an instance: instantiate, set up, initialize, step with a
/// driven input, take, serialize, deserialize, restore and free FMU states,
/// a refused call, reset, initialize again, step, terminate, free.
fn memory_cycle<M: Model>(lib: &Library, iface: &Interface<M>, cycle: u64) {
    let h = nominal_step::<M>();
    let s = instance::<M>(lib, "memory");
    initialize(&s);
    run(&s, iface, (cycle % 4) as u32, 0, 20, h);
    let state = take_state(&s);
    let blob = serialize(&s, state);
    let (status, copy) = s.deserialize(&blob);
    assert_eq!(status, Status::Ok, "{}", show(&s.take_log()));
    ok(&s, "fmi2SetFMUstate", || s.set_state(copy));
    ok(&s, "fmi2FreeFMUstate", || s.free_state(copy));
    ok(&s, "fmi2FreeFMUstate", || s.free_state(state));
    assert_eq!(s.do_step(-1.0, h), Status::Error, "a refused step");
    let _ = s.take_log();
    ok(&s, "fmi2Reset", || s.reset());
    initialize(&s);
    run(&s, iface, 0, 0, 5, h);
    ok(&s, "fmi2Terminate", || terminate(&s));
}

/// `warm_up + cycles` instance lives (see `memory_cycle`), measuring
/// resident memory after the warm-up and at the end. Run it with no other
/// thread allocating meanwhile.
pub fn memory_cycles<M: Model>(library: &Path, warm_up: u64, cycles: u64) -> MemoryReport {
    let lib = load(library);
    let iface = Interface::<M>::new();
    for k in 0..warm_up {
        memory_cycle(&lib, &iface, k);
    }
    let after_warm_up_kib = resident_kib();
    for k in warm_up..warm_up + cycles {
        memory_cycle(&lib, &iface, k);
    }
    MemoryReport {
        warm_up_cycles: warm_up,
        cycles,
        after_warm_up_kib,
        after_kib: resident_kib(),
    }
}

/// What [`long_run`] measured.
#[derive(Clone, Debug)]
pub struct LongRunReport {
    pub steps: u64,
    pub step_size: f64,
    /// `fmi2LastSuccessfulTime` after the last step.
    pub final_time: f64,
    /// Steps after which `fmi2LastSuccessfulTime` differed from
    /// `(n * h_ns) as f64 / 1e9` in any bit.
    pub time_mismatches: u64,
    /// Output reads (every tenth step) with a non-finite Real output.
    pub non_finite_reads: u64,
    /// Cost per step (set input, fmi2DoStep, time query, output reads): the
    /// fastest window of `window` steps in the first and in the last
    /// `span` steps, ns.
    pub first_ns_per_step: f64,
    pub last_ns_per_step: f64,
    pub window: u64,
    pub span: u64,
}

impl LongRunReport {
    /// Cost per step at the end over cost per step at the start.
    pub fn cost_ratio(&self) -> f64 {
        self.last_ns_per_step / self.first_ns_per_step
    }
}

/// `steps` communication steps of the nominal size through the C ABI, the
/// master's time computed from integers (`n * h_ns / 1e9`), the drive input
/// varying slowly: checks after every step that the FMU's own time
/// (`fmi2LastSuccessfulTime`) equals `n * h` exactly as the core keeps it
/// (whole nanoseconds), reads every Real output every tenth step, and times
/// windows of `window` steps to compare the cost per step of the first and
/// the last `span` steps (the fastest window of each, robust to a busy
/// machine). `configure` runs before initialization.
pub fn long_run<M: Model>(
    library: &Path,
    steps: u64,
    window: u64,
    span: u64,
    configure: impl FnOnce(&Slave),
) -> LongRunReport {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let h_ns = (h * 1e9).round() as u64;
    let s = instance::<M>(&lib, "long-run");
    configure(&s);
    initialize(&s);
    let drive = [iface.drive.value_reference];
    let mut outputs = vec![0.0f64; iface.real_outputs.len()];
    let (mut mismatches, mut non_finite) = (0u64, 0u64);
    let (mut first, mut last) = (f64::INFINITY, f64::INFINITY);
    let mut window_start = std::time::Instant::now();
    let mut final_time = 0.0;
    for n in 0..steps {
        let value = [iface.drive_value(0, n)];
        let t = (n * h_ns) as f64 / 1e9;
        let expected = ((n + 1) * h_ns) as f64 / 1e9;
        let mut now = f64::NAN;
        // SAFETY: live component, arrays of the stated lengths, writable time.
        let (set, step, time) = unsafe {
            (
                (s.api.set_real)(s.component, drive.as_ptr(), 1, value.as_ptr()),
                (s.api.do_step)(s.component, t, h, 1),
                (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut now),
            )
        };
        if set != 0 || step != 0 || time != 0 {
            panic!(
                "step {n} at t = {t}: fmi2SetReal {set}, fmi2DoStep {step}, fmi2GetRealStatus \
                 {time}: {}",
                show(&s.take_log())
            );
        }
        if now.to_bits() != expected.to_bits() {
            mismatches += 1;
        }
        final_time = now;
        if n % 10 == 9 {
            // SAFETY: arrays of the stated lengths.
            let status = unsafe {
                (s.api.get_real)(
                    s.component,
                    iface.real_outputs.as_ptr(),
                    outputs.len(),
                    outputs.as_mut_ptr(),
                )
            };
            assert_eq!(status, 0, "fmi2GetReal: {}", show(&s.take_log()));
            if outputs.iter().any(|x| !x.is_finite()) {
                non_finite += 1;
            }
        }
        if (n + 1) % window == 0 {
            let ns = window_start.elapsed().as_nanos() as f64 / window as f64;
            if n < span {
                first = first.min(ns);
            }
            if n >= steps - span {
                last = last.min(ns);
            }
            window_start = std::time::Instant::now();
        }
    }
    let _ = s.take_log();
    LongRunReport {
        steps,
        step_size: h,
        final_time,
        time_mismatches: mismatches,
        non_finite_reads: non_finite,
        first_ns_per_step: first,
        last_ns_per_step: last,
        window,
        span,
    }
}
