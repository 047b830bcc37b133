//! FMI 3.0 ABI conformance checks of a built FMU binary, one module per
//! topic, mirroring the FMI 2.0 suite ([`crate::conformance`]) through the
//! `fmi3*` symbols of the same binary.
//!
//! Every check `dlopen`s the library, instantiates with the token of the
//! checked-in `modelDescription/fmi3/<id>.xml` ([`super::instantiation_token`])
//! and drives it only through its C symbols. `M` supplies metadata only
//! (variable table, arrays, enumerations). Each check panics naming the call,
//! the expected and actual status and the log. What both interfaces share
//! (trajectories, log checks, thread checks) is the FMI 2.0 suite's code
//! over [`crate::driver::Driver`].

use super::instantiation_token;
use super::loader::{load3, name3, status3, Handle3, Inst, Instance3, Library3};
use crate::conformance::{
    assert_nontrivial, assert_same, expect, expect_each, ok, run, show, Interface, Row,
};
use crate::loader::LogRecord;
use fmi2::model::Model;
use fmi2::types::Status;
use fmi2::variables::{Causality, VarType, Variability, Variable, FMI3_TIME_VALUE_REFERENCE};
use std::path::Path;
use std::ptr::{null, null_mut};

mod exports;
mod instantiate;
mod lifecycle;
mod logging;
mod null_pointers;
mod states;
mod step;
mod unsupported;
mod values;

pub use exports::*;
pub use instantiate::*;
pub use lifecycle::*;
pub use logging::*;
pub use null_pointers::*;
pub use states::*;
pub use step::*;
pub use unsupported::*;
pub use values::*;

/// A call of a table of calls, boxed so that rows of different closures fit
/// one table.
type Boxed<'a> = Box<dyn Fn() -> Status + 'a>;
/// A row of a table of calls: the function (which must log the line) and the call.
type Named<'a> = (&'a str, Boxed<'a>);
/// ... with the case.
type Case<'a> = (&'a str, &'a str, Boxed<'a>);

/// "illegal call sequence": the line of every call refused for its state.
const ILLEGAL: &str = "illegal call sequence";

/// An instance of `M` through FMI 3.0, logging on (panics with the log if
/// the binary refuses the checked-in token).
fn instance<'l, M: Model>(library: &'l Library3, name: &str) -> Instance3<'l> {
    Instance3::instantiate(library, name, &instantiation_token::<M>(), true).unwrap_or_else(|log| {
        panic!(
            "fmi3InstantiateCoSimulation of {} returned NULL (is the binary from another \
             build than modelDescription/fmi3?): {}",
            M::MODEL_IDENTIFIER,
            show(&log)
        )
    })
}

/// An instance of `M` after initialization (start 0, no stop time).
fn initialized<'l, M: Model>(library: &'l Library3, name: &str) -> Instance3<'l> {
    let s = instance::<M>(library, name);
    ok(
        &s,
        "fmi3EnterInitializationMode + fmi3ExitInitializationMode",
        || s.initialize(),
    );
    s
}

/// What the FMI 3.0 checks drive beyond the shared [`Interface`]: the
/// variables of each FMI 3.0 type and an array, with their FMI 3.0 references
/// (an array's elements after the first have none).
struct Iface3<M: 'static> {
    base: Interface<M>,
    /// A settable enumeration (FMI 3.0 `Enumeration`, accessed as Int64).
    enumeration: &'static Variable<M>,
    /// A settable Int32 that is no enumeration, if the model has one.
    int32: Option<&'static Variable<M>>,
    /// A settable Boolean, if the model has one.
    boolean: Option<&'static Variable<M>>,
    /// The first array variable: its reference and length.
    array: (u32, usize),
    /// The type of the array's elements.
    array_type: VarType,
}

impl<M: Model> Iface3<M> {
    fn new() -> Iface3<M> {
        let vars = M::VARIABLES;
        let exists = |v: &&Variable<M>| fmi3_reference_of::<M>(v.value_reference);
        let find =
            |pred: &dyn Fn(&Variable<M>) -> bool| vars.iter().filter(exists).find(|v| pred(v));
        let settable = |v: &Variable<M>| v.is_settable() && v.causality != Causality::Output;
        let enumeration = find(&|v| settable(v) && v.enumeration.is_some())
            .unwrap_or_else(|| panic!("{} has no settable enumeration", M::MODEL_IDENTIFIER));
        let array = M::ARRAYS
            .first()
            .unwrap_or_else(|| panic!("{} has no array variable", M::MODEL_IDENTIFIER));
        let array_type = vars
            .iter()
            .find(|v| v.value_reference == array.first_value_reference)
            .expect("the array's first element is in the table")
            .var_type();
        Iface3 {
            base: Interface::new(),
            enumeration,
            int32: find(&|v| {
                settable(v) && v.var_type() == VarType::Integer && v.enumeration.is_none()
            }),
            boolean: find(&|v| settable(v) && v.var_type() == VarType::Boolean),
            array: (array.first_value_reference, array.len),
            array_type,
        }
        .checked()
    }

    /// Panics if the table gives the checks nothing to bite on.
    fn checked(self) -> Self {
        assert!(self.array.1 > 1, "the first array has a single element");
        self
    }

    /// A Float64 fixed parameter (not an array element), if any.
    fn fixed_float64(&self) -> Option<&'static Variable<M>> {
        M::VARIABLES.iter().find(|v| {
            v.causality == Causality::Parameter
                && v.variability == Variability::Fixed
                && v.var_type() == VarType::Real
                && fmi3_reference_of::<M>(v.value_reference)
        })
    }
}

/// Whether `vr` is a value reference of `M`'s FMI 3.0 view: not an array
/// element after the first.
fn fmi3_reference_of<M: Model>(vr: u32) -> bool {
    !M::ARRAYS
        .iter()
        .any(|a| vr > a.first_value_reference && vr < a.first_value_reference + a.len as u32)
}

/// `fmi3GetFloat64` of one scalar (panics if refused).
#[track_caller]
fn get_f64(s: &Instance3, vr: u32) -> f64 {
    let (status, v) = s.get_float64(&[vr], 1);
    assert_eq!(
        status,
        Status::Ok,
        "fmi3GetFloat64(vr {vr}): {}",
        show(&s.take_log())
    );
    v[0]
}

/// `fmi3GetInt64` of one enumeration (panics if refused).
#[track_caller]
fn get_i64(s: &Instance3, vr: u32) -> i64 {
    let (status, v) = s.get_int64(&[vr], 1);
    assert_eq!(
        status,
        Status::Ok,
        "fmi3GetInt64(vr {vr}): {}",
        show(&s.take_log())
    );
    v[0]
}

/// `fmi3DoStep` status only.
fn step(s: &Instance3, t: f64, h: f64) -> Status {
    s.do_step(t, h).0
}

/// The FMU time: FMI 3.0's independent variable `time`, read with
/// fmi3GetFloat64 (panics if refused).
#[track_caller]
fn fmu_time(s: &Instance3) -> f64 {
    get_f64(s, FMI3_TIME_VALUE_REFERENCE)
}

/// The raw instance pointer and API of `s`, for calls the wrapper does not
/// cover.
fn raw<'a>(s: &'a Instance3) -> (&'a super::loader::Api3, Inst) {
    (s.api, s.instance)
}

/// A fresh instance's run of `n` steps: the reference of checks that
/// interleave refused calls.
fn reference_run<M: Model>(lib: &Library3, iface: &Interface<M>, n: u64, h: f64) -> Vec<Row> {
    let s = initialized::<M>(lib, "reference");
    let rows = run(&s, iface, 0, 0, n, h);
    assert_nontrivial(iface, &rows);
    rows
}

/// The nominal communication step of `M`.
fn nominal<M: Model>() -> f64 {
    M::DEFAULT_EXPERIMENT.step_size
}

/// A log line names the function, the variable and the value.
#[track_caller]
fn assert_line(log: &[LogRecord], what: &str, needles: &[&str]) {
    assert!(
        log.iter()
            .any(|r| needles.iter().all(|n| r.message.contains(n))),
        "{what}: no log line contains {needles:?}:{}",
        show(log)
    );
}

/// Status of a raw return code, with the FMI 3.0 name in panics.
fn st(code: i32) -> Status {
    status3(code)
}
