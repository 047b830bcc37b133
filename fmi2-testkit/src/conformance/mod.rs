//! FMI 2.0 ABI conformance checks of a built FMU binary, one module per topic.
//!
//! Every check `dlopen`s the shared library and drives it only through its C
//! symbols, as an importer would. The model type `M` is used for metadata
//! only: the variable table picks the variables to exercise and
//! [`Model::GUID`] gives the GUID. Each check panics with a message that
//! names the failing call, the expected and actual status, and the log.
//!
//! A test crate runs each check as its own test (`fmu-conformance` runs them
//! over every FMU of the workspace):
//!
//! ```ignore
//! use fmi2_testkit::{binary::cdylib_path, conformance as abi};
//! #[test]
//! fn exports() { abi::exported_symbols::<fmu_plant::Plant>(&cdylib_path("fmu_plant")) }
//! ```
//!
//! Trajectories are compared bit for bit (`f64::to_bits`): a restored state,
//! a reset instance or a thread must reproduce the future exactly.

use crate::binary::{load, value_reference};
use crate::blob::{core_field, edited, with_header};
use crate::driver::Driver;
use crate::loader::{self, Library, LogRecord, Slave, StateHandle};
use crate::rng::Rng;
use fmi2::fmu_state;
use fmi2::model::Model;
use fmi2::types::{status_kind, CallbackFunctions, Component, FmuState, Status};
use fmi2::variables::{Causality, OutOfRange, VarType, Variability, Variable};
use fmi2::EXPORTED_FUNCTIONS;
use fmi2_description as description;
use std::collections::BTreeSet;
use std::ffi::{c_char, c_int, CStr, CString};
use std::path::Path;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

mod call_sequence;
mod exports;
mod fmu_states;
mod hostile_state;
mod instantiate;
mod lifecycle;
mod logging;
mod long_run;
mod memory;
mod null_pointers;
mod step;
mod threads;
mod unsupported;
mod values;

pub use call_sequence::*;
pub use exports::*;
pub use fmu_states::*;
pub use hostile_state::*;
pub use instantiate::*;
pub use lifecycle::*;
pub use logging::*;
pub use long_run::*;
pub use memory::*;
pub use null_pointers::*;
pub use step::*;
pub use threads::*;
pub use unsupported::*;
pub use values::*;

// ---- the interface under test ---------------------------------------------

/// The variables a check drives and observes, picked from the table.
pub(crate) struct Interface<M: 'static> {
    /// The first Real input: set before every step so the trajectory moves.
    pub(crate) drive: &'static Variable<M>,
    /// The first Real output.
    pub(crate) output: &'static Variable<M>,
    pub(crate) real_outputs: Vec<u32>,
    pub(crate) integer_outputs: Vec<u32>,
    pub(crate) integer_input: Option<&'static Variable<M>>,
    pub(crate) fixed_parameter: Option<&'static Variable<M>>,
    /// A reference that no variable of any type has.
    pub(crate) unknown_vr: u32,
}

impl<M: Model> Interface<M> {
    pub(crate) fn new() -> Interface<M> {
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
    pub(crate) fn drive_value(&self, variant: u32, k: u64) -> f64 {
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
pub(crate) type Row = Vec<u64>;

// ---- small wrappers over the raw API -----------------------------------------

fn instance<'l, M: Model>(library: &'l Library, name: &str) -> Slave<'l> {
    Slave::instantiate(library, name, M::GUID, true).unwrap_or_else(|log| {
        panic!(
            "fmi2Instantiate of {} returned NULL (is the binary from another build?): {}",
            M::MODEL_IDENTIFIER,
            show(&log)
        )
    })
}

pub(crate) fn show(log: &[LogRecord]) -> String {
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
pub(crate) fn expect(
    s: &impl Driver,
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
pub(crate) fn check_logged(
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
pub(crate) fn ok(s: &impl Driver, what: &str, call: impl FnOnce() -> Status) {
    expect(s, what, Status::Ok, "", &[], call);
}

/// One row of a table of calls: the FMI function it calls (which must log
/// the line), the case (may be empty) and the call.
pub(crate) type Call<'a> = (&'a str, &'a str, &'a dyn Fn() -> Status);

/// [`expect`] for every row of `calls`, in order: each returns `want` and,
/// unless that is `fmi2OK`, logs a line from its function with every needle.
/// A failure is named "function case context" (empty parts left out).
#[track_caller]
pub(crate) fn expect_each(
    s: &impl Driver,
    want: Status,
    needles: &[&str],
    context: &str,
    calls: &[Call],
) {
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
pub(crate) fn observe<M: Model, D: Driver>(s: &D, iface: &Interface<M>) -> Row {
    let (status, reals) = s.get_reals(&iface.real_outputs);
    assert_eq!(
        status,
        Status::Ok,
        "{}: get the Real outputs: {}",
        D::FMI,
        show(&s.take_log())
    );
    let (status, integers) = s.get_integers::<M>(&iface.integer_outputs);
    assert_eq!(
        status,
        Status::Ok,
        "{}: get the Integer outputs: {}",
        D::FMI,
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
pub(crate) fn run<M: Model, D: Driver>(
    s: &D,
    iface: &Interface<M>,
    variant: u32,
    k0: u64,
    n: u64,
    h: f64,
) -> Vec<Row> {
    let mut rows = Vec::with_capacity(n as usize);
    for k in k0..k0 + n {
        let value = iface.drive_value(variant, k);
        let status = s.set_reals(&[iface.drive.value_reference], &[value]);
        assert_eq!(
            status,
            Status::Ok,
            "{}: set {} = {value} before step {k}: {}",
            D::FMI,
            iface.drive.name,
            show(&s.take_log())
        );
        let status = s.step(k as f64 * h, h);
        assert_eq!(
            status,
            Status::Ok,
            "{}DoStep(t = {}, h = {h}) at step {k}: {}",
            D::FMI,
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
pub(crate) fn assert_same<M: Model>(
    iface: &Interface<M>,
    what: &str,
    expected: &[Row],
    actual: &[Row],
) {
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
pub(crate) fn blob_field<M: Model>(offset: usize) -> String {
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
pub(crate) fn assert_same_bytes<M: Model>(what: &str, expected: &[u8], actual: &[u8]) {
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
pub(crate) fn assert_nontrivial<M: Model>(iface: &Interface<M>, rows: &[Row]) {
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
pub(crate) fn ns_time(k: u64, h: f64) -> f64 {
    (k * (h * 1e9).round() as u64) as f64 / 1e9
}

pub(crate) fn nominal_step<M: Model>() -> f64 {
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
