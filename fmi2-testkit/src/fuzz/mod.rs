//! Property-based fuzzing of a built FMU binary through its C symbols.
//!
//! [`fuzz`] `dlopen`s the shared library and makes a seeded, deterministic
//! stream of random calls to every `fmi2*` function, in every state, with
//! arguments drawn from the classes an importer can get wrong and the FMU
//! can defend against: NULL pointers (with `nvr > 0` and `nvr = 0`),
//! misaligned pointers and absurd lengths (refused before any access),
//! arrays of the right length with bad contents, unknown and wrongly typed
//! value references, every class of double (NaN with payloads, infinities,
//! signed zeros, subnormals, extremes) and of int32, negative, tiny and huge
//! step sizes, bad FMU-state handles (values only: the FMU compares handles,
//! never dereferences them), truncated, bit-flipped, forged and foreign
//! state blobs, bad `fmi2Instantiate` arguments and NULL components.
//!
//! It never generates what the FMI contract makes the caller's undefined
//! behaviour: a non-NULL pointer to an array shorter than `nvr`, a component
//! that `fmi2Instantiate` did not return, or a freed one.
//!
//! # The oracle
//!
//! A shadow of the instance (call-state machine, start and stop time, the
//! FMU time in whole nanoseconds, the terminated flag, the value of every
//! settable variable, the live FMU-state handles and what each holds, the
//! enabled log categories) predicts for every call the status and log line
//! that the README table "Behaviour at the C boundary" documents:
//!
//! | input | predicted |
//! |---|---|
//! | call not allowed in the state ([`allowed`]) | `fmi2Error`, "F: illegal call sequence (state S)" |
//! | NULL component | `fmi2Error` (free: no-op), nothing logged |
//! | NULL or misaligned array with `nvr > 0`, or an absurd `nvr` | `fmi2Error`, "NULL or invalid" |
//! | unknown value reference (also: another type's) | `fmi2Error`, "unknown value reference" |
//! | NaN or infinite Real | `fmi2Error`, "not finite" |
//! | value outside `[min, max]` | `fmi2Error`, "is outside"; clamping variables: `fmi2Warning`, "clamped to" |
//! | setting an output / a fixed parameter after initialization | `fmi2Error` |
//! | bad `fmi2DoStep` arguments | `fmi2Error`; the FMU time is unchanged |
//! | FMU-state handle this instance does not hold | `fmi2Error`, "was not created by this instance" |
//! | bad blob (truncated, flipped, forged, other FMU, other version) | `fmi2Error`, "rejected a" |
//! | unsupported function | `fmi2Error`, "not supported" |
//! | status kind that is not available | `fmi2Discard`, "not available" |
//!
//! and checks: the status; that every non-OK status comes with a line that
//! starts with the function's name (errors always, warnings when
//! `logStatusWarning` or `logAll` is on) in the right category; that an OK
//! call logs no warning or error; that no line reports a caught panic
//! ("internal error"), every line carries the instance name and every `%`
//! is escaped; that getters return the last value set (clamped where
//! documented) and finite outputs (outside the Error state), write nothing
//! when they fail, `fmi2LastSuccessfulTime` equals the shadow's time bit for
//! bit, a serialized state is a valid frame and the same bytes every time.
//!
//! # Rejected calls lose nothing
//!
//! Every [`FuzzConfig::episode_interval`] calls, and at the end, a reference
//! episode runs on the fuzzed instance: `fmi2Reset` from whatever state the
//! random calls left, then setup, initialization and
//! [`FuzzConfig::reference_steps`] steps with fixed inputs, with random
//! calls that the oracle predicts to be rejected or read-only (plus
//! checkpoint/restore round trips) interleaved between the legal ones. Its
//! outputs must be bit-identical to a clean instance running the same legal
//! sequence.
//!
//! Legal calls that change parameters are restricted to values that keep
//! the oracle exact: start values, any value of a Boolean parameter or of
//! an Integer parameter with at most four values, and (optionally) one
//! value that makes stepping diverge into the Error state
//! ([`FuzzConfig::diverging`]). Accepted steps are at most
//! [`FuzzConfig::max_accepted_step`] long (a legal step of 1e9 s would take
//! hours of computation, by design).

use crate::binary::load;
use crate::blob::{core_field, payload_of, recrc};
use crate::loader::{self, Api, Library, LogRecord, Slave};
use crate::rng::Rng;
use fmi2::fmu_state;
use fmi2::model::Model;
use fmi2::state_machine::MachineState;
use fmi2::types::{status_kind, CallbackFunctions, Component, FmuState, Status};
use fmi2::variables::{Access, Causality, OutOfRange, VarType};
use std::collections::BTreeMap;
use std::ffi::{c_char, c_int, CStr, CString};
use std::fmt;
use std::path::Path;
use std::ptr::{null, null_mut};
use std::rc::Rc;
use std::sync::Mutex;
use std::time::{Duration, Instant};

mod blobs;
mod check;
mod config;
mod episodes;
mod machine;
mod no_component;
mod queries;
mod state;
mod values;

pub use config::*;
use episodes::clean_run;

// ---- the functions and where they are allowed -------------------------------------

/// The 34 functions, in [`fmi2::EXPORTED_FUNCTIONS`] order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum F {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

/// The functions that take a component, for NULL-component calls.
const COMPONENT_FUNCTIONS: [F; 31] = [
    F::SetDebugLogging,
    F::FreeInstance,
    F::SetupExperiment,
    F::EnterInitializationMode,
    F::ExitInitializationMode,
    F::Terminate,
    F::Reset,
    F::GetReal,
    F::GetInteger,
    F::GetBoolean,
    F::GetString,
    F::SetReal,
    F::SetInteger,
    F::SetBoolean,
    F::SetString,
    F::GetFMUstate,
    F::SetFMUstate,
    F::FreeFMUstate,
    F::SerializedFMUstateSize,
    F::SerializeFMUstate,
    F::DeSerializeFMUstate,
    F::GetDirectionalDerivative,
    F::SetRealInputDerivatives,
    F::GetRealOutputDerivatives,
    F::DoStep,
    F::CancelStep,
    F::GetStatus,
    F::GetRealStatus,
    F::GetIntegerStatus,
    F::GetBooleanStatus,
    F::GetStringStatus,
];

impl F {
    fn name(self) -> &'static str {
        fmi2::EXPORTED_FUNCTIONS[self as usize]
    }
}

/// Where each call is legal: the FMI 2.0 co-simulation state table with the
/// leniencies toward importers of docs/design.md, FMI contract (getters in
/// every state, `fmi2Terminate` right after `fmi2Reset`, `fmi2Reset` from
/// every state). Written out here,
/// independently of [`fmi2::state_machine::allowed`], so that the fuzzer
/// checks the implementation against the documented table.
fn allowed(f: F, m: MachineState) -> bool {
    use MachineState::*;
    match f {
        F::SetupExperiment | F::EnterInitializationMode => m == Instantiated,
        F::ExitInitializationMode => m == InitializationMode,
        F::Terminate => matches!(m, Instantiated | StepComplete | StepFailed),
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => {
            matches!(m, Instantiated | InitializationMode | StepComplete)
        }
        F::GetFMUstate
        | F::SetFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => m != Error,
        F::GetDirectionalDerivative => {
            matches!(
                m,
                InitializationMode | StepComplete | StepFailed | Terminated
            )
        }
        F::SetRealInputDerivatives => matches!(m, Instantiated | InitializationMode | StepComplete),
        F::GetRealOutputDerivatives => matches!(m, StepComplete | StepFailed | Terminated | Error),
        F::DoStep => m == StepComplete,
        F::CancelStep => false,
        F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => matches!(m, StepComplete | StepFailed | Terminated),
        // fmi2SetDebugLogging, fmi2Reset, the getters, fmi2FreeFMUstate and
        // the functions without an instance.
        _ => true,
    }
}

// ---- the oracle's expectations ---------------------------------------------------

#[derive(Clone, Copy, Debug)]
struct Expect {
    status: Status,
    /// The log line must contain this (after "fmi2X:").
    needle: &'static str,
    /// ... and "(state S)".
    state: Option<MachineState>,
    /// Nothing may be logged (NULL component).
    silent: bool,
    /// An accepted step may instead fail into the Error state.
    or_error_state: bool,
}

impl Expect {
    const OK: Expect = Expect {
        status: Status::Ok,
        needle: "",
        state: None,
        silent: false,
        or_error_state: false,
    };

    fn error(needle: &'static str) -> Expect {
        Expect {
            status: Status::Error,
            needle,
            ..Expect::OK
        }
    }

    fn warning(needle: &'static str) -> Expect {
        Expect {
            status: Status::Warning,
            needle,
            ..Expect::OK
        }
    }

    fn discard(needle: &'static str) -> Expect {
        Expect {
            status: Status::Discard,
            needle,
            ..Expect::OK
        }
    }

    fn illegal(m: MachineState) -> Expect {
        Expect {
            state: Some(m),
            ..Expect::error("illegal call sequence")
        }
    }

    fn silent(status: Status) -> Expect {
        Expect {
            status,
            silent: true,
            ..Expect::OK
        }
    }

    fn accepted(&self) -> bool {
        matches!(self.status, Status::Ok | Status::Warning)
    }
}

// ---- the shadow ------------------------------------------------------------------

/// What an instance (or a snapshot of one) holds, as far as the oracle needs.
#[derive(Clone, Debug)]
struct Snap {
    machine: MachineState,
    start: f64,
    stop: Option<f64>,
    elapsed_ns: u64,
    terminated: bool,
    /// fmi2ExitInitializationMode succeeded (since the last reset): the
    /// serialized form then carries the model's internal state.
    initialized: bool,
    /// Per table row: the value of a settable variable (f64 bits, i32 as
    /// u32, or 0/1); unused for the others.
    values: Vec<u64>,
    /// The serialized form, once known: it must never change.
    blob: Option<Rc<Vec<u8>>>,
}

impl Snap {
    /// The FMU time exactly as the core computes it.
    fn time(&self) -> f64 {
        self.start + self.elapsed_ns as f64 / NS_PER_S
    }
}

const NS_PER_S: f64 = 1e9;
/// README: a time that differs from the FMU's by more than 1e-5 (absolute or relative).
const TIME_TOLERANCE: f64 = 1e-5;
/// The largest FMU time the core keeps (about 146 years).
const MAX_ELAPSED_NS: u64 = 1 << 62;

fn type_index(t: VarType) -> usize {
    match t {
        VarType::Real => 0,
        VarType::Integer => 1,
        VarType::Boolean => 2,
    }
}

const TYPES: [VarType; 3] = [VarType::Real, VarType::Integer, VarType::Boolean];

/// The variable table, indexed for the generator.
struct Table {
    rows: [BTreeMap<u32, usize>; 3],
    typed: [Vec<u32>; 3],
    settable: [Vec<u32>; 3],
    real_outputs: Vec<u32>,
    integer_outputs: Vec<u32>,
    /// References that no variable of any type has.
    unknown: Vec<u32>,
    start: Vec<u64>,
    /// Row of the first Real input: the reference episodes drive it.
    drive: usize,
    diverging: Option<(usize, u64)>,
}

fn value_bits<M: Model>(row: usize, m: &M) -> u64 {
    match M::VARIABLES[row].access {
        Access::Real { get, .. } => get(m).to_bits(),
        Access::Integer { get, .. } => get(m) as u32 as u64,
        Access::Boolean { get, .. } => get(m) as u64,
    }
}

impl Table {
    fn new<M: Model>(cfg: &FuzzConfig) -> Table {
        let vars = M::VARIABLES;
        let mut rows: [BTreeMap<u32, usize>; 3] = Default::default();
        let mut typed: [Vec<u32>; 3] = Default::default();
        let mut settable: [Vec<u32>; 3] = Default::default();
        for (row, v) in vars.iter().enumerate() {
            let t = type_index(v.var_type());
            rows[t].insert(v.value_reference, row);
            typed[t].push(v.value_reference);
            if v.is_settable() {
                settable[t].push(v.value_reference);
            }
        }
        let outputs = |ty: VarType| -> Vec<u32> {
            vars.iter()
                .filter(|v| v.causality == Causality::Output && v.var_type() == ty)
                .map(|v| v.value_reference)
                .collect()
        };
        let max_vr = vars.iter().map(|v| v.value_reference).max().unwrap_or(0);
        let mut unknown: Vec<u32> = vec![
            u32::MAX,
            u32::MAX - 1,
            1 << 31,
            99_999,
            max_vr.wrapping_add(1),
            max_vr.wrapping_add(1000),
        ];
        unknown.retain(|vr| !vars.iter().any(|v| v.value_reference == *vr));
        let model = M::new();
        let start = (0..vars.len()).map(|row| value_bits(row, &model)).collect();
        let drive = vars
            .iter()
            .position(|v| v.causality == Causality::Input && v.var_type() == VarType::Real)
            .unwrap_or_else(|| panic!("{} has no Real input to drive", M::MODEL_IDENTIFIER));
        let diverging = cfg.diverging.map(|(name, value)| {
            let row = vars
                .iter()
                .position(|v| v.name == name && v.var_type() == VarType::Real && v.is_settable())
                .unwrap_or_else(|| {
                    panic!(
                        "{} has no settable Real variable {name}",
                        M::MODEL_IDENTIFIER
                    )
                });
            (row, value.to_bits())
        });
        Table {
            rows,
            typed,
            settable,
            real_outputs: outputs(VarType::Real),
            integer_outputs: outputs(VarType::Integer),
            unknown,
            start,
            drive,
            diverging,
        }
    }

    fn row(&self, ty: VarType, vr: u32) -> Option<usize> {
        self.rows[type_index(ty)].get(&vr).copied()
    }
}

// ---- argument classes -------------------------------------------------------------

/// How a pointer argument is passed. A misaligned pointer points into valid
/// memory; the FMU must refuse it without reading (like NULL).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ptr {
    Valid,
    Null,
    Misaligned,
}

fn arg<T>(kind: Ptr, valid: *mut T, misaligned_base: *mut u8) -> *mut T {
    match kind {
        Ptr::Valid => valid,
        Ptr::Null => null_mut(),
        Ptr::Misaligned => misaligned_base.wrapping_add(1) as *mut T,
    }
}

/// Lengths no allocation can have: the FMU refuses them without reading.
const ABSURD_COUNTS: [usize; 3] = [usize::MAX, (isize::MAX as usize) / 4 + 1, 1 << 62];
/// The same for byte buffers (`fmi2Byte`).
const ABSURD_SIZES: [usize; 2] = [usize::MAX, isize::MAX as usize + 1];

fn too_long(n: usize, element_size: usize) -> bool {
    n > isize::MAX as usize / element_size
}

/// Whether `(vr[], nvr, value[])` is refused as "NULL or invalid".
fn arrays_refused(n: usize, pointers: &[Ptr], element_sizes: &[usize]) -> bool {
    n > 0
        && (pointers.iter().any(|p| *p != Ptr::Valid)
            || element_sizes.iter().any(|&s| too_long(n, s)))
}

const SPECIAL_F64: [f64; 28] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    1e-9,
    f64::EPSILON,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::MAX,
    f64::MIN,
    1e300,
    -1e300,
    1e30,
    -1e30,
    1e18,
    1e9,
    -1e6,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    -f64::NAN,
    // a signalling NaN, a NaN with a payload, a negative one
    f64::from_bits(0x7FF0_0000_0000_0001),
    f64::from_bits(0x7FF8_DEAD_BEEF_0001),
    f64::from_bits(0xFFF4_0000_0000_0000),
    std::f64::consts::PI,
];

/// Finite extremes, tried on inputs more often (they are legal values).
const EXTREME_F64: [f64; 10] = [
    f64::MAX,
    f64::MIN,
    1e308,
    -1e308,
    3.2e306,
    1e300,
    -1e300,
    5e-324,
    -0.0,
    f64::MIN_POSITIVE,
];

const SPECIAL_I32: [i32; 12] = [
    0,
    1,
    -1,
    2,
    -2,
    i32::MIN,
    i32::MAX,
    i32::MIN + 1,
    i32::MAX - 1,
    1000,
    1 << 20,
    -(1 << 24),
];

const STATUS_KINDS: [c_int; 8] = [0, 1, 2, 3, 4, -1, c_int::MIN, c_int::MAX];

/// Sentinels that a refused call must leave in its output arrays.
const SENTINEL_F64: u64 = 0x7FF8_5E57_1E57_0001;
const SENTINEL_I32: i32 = -0x5E57_1E57;
const SENTINEL_BYTE: u8 = 0xA5;

const NAMES: [&str; 6] = [
    "fuzz",
    "fuzz %s %d 100%",
    "fuzz-\u{00e9}\u{2713}",
    "a",
    "",
    "fuzz instance with a rather long name that goes on and on and on and on and on and on",
];

/// One way of passing a serialized state to `fmi2DeSerializeFMUstate`.
struct BlobArg {
    bytes: Vec<u8>,
    /// The size passed (may exceed `bytes.len()` only with a NULL or absurd pointer case).
    size: usize,
    null: bool,
    /// What the FMU must create if it accepts the blob.
    valid: Option<Snap>,
    what: String,
}

// ---- the fuzzer ----------------------------------------------------------------

struct Fuzzer<'l, M: Model> {
    lib: &'l Library,
    cfg: &'l FuzzConfig,
    rng: Rng,
    guid: String,
    t: Table,
    name: String,
    slave: Slave<'l>,
    /// Another instance of the same FMU: its handles are bad handles here.
    _peer: Slave<'l>,
    peer_handles: Vec<usize>,
    sh: Snap,
    /// logEvents, logStatusWarning, logStatusError, logAll.
    log_enabled: [bool; 4],
    live: Vec<(usize, Snap)>,
    /// Freed handles (at most 32, replaced in turn).
    dead: Vec<usize>,
    buried: usize,
    pool: Vec<(Rc<Vec<u8>>, Snap)>,
    report: FuzzReport,
    /// Reference-episode mode: only rejected or read-only calls.
    quiet: bool,
    /// A violation desynchronised the shadow: start over with a new instance.
    broken: bool,
    /// With [`FuzzConfig::trace`]: the calls on the fuzzed instance.
    history: Vec<String>,
    _model: std::marker::PhantomData<M>,
}

impl<'l, M: Model> Fuzzer<'l, M> {
    fn new(lib: &'l Library, cfg: &'l FuzzConfig) -> Fuzzer<'l, M> {
        let guid = M::GUID.to_string();
        let t = Table::new::<M>(cfg);
        let fresh = Self::fresh_snap(&t);
        let slave = Slave::instantiate(lib, NAMES[0], &guid, true)
            .unwrap_or_else(|log| panic!("fmi2Instantiate: {log:?}"));
        let peer = Slave::instantiate(lib, "peer", &guid, false)
            .unwrap_or_else(|log| panic!("fmi2Instantiate: {log:?}"));
        assert_eq!(peer.initialize(), Status::Ok, "peer: {:?}", peer.take_log());
        let h = M::DEFAULT_EXPERIMENT.step_size;
        for k in 0..3 {
            assert_eq!(peer.do_step(k as f64 * h, h), Status::Ok, "peer step");
        }
        let (s1, a) = peer.get_state();
        let (s2, b) = peer.get_state();
        assert!(s1 == Status::Ok && s2 == Status::Ok, "peer fmi2GetFMUstate");
        let peer_blob = peer.serialize(a).expect("peer blob");
        let peer_snap = Snap {
            machine: MachineState::StepComplete,
            initialized: true,
            elapsed_ns: 3 * (h * NS_PER_S).round() as u64,
            blob: Some(Rc::new(peer_blob.clone())),
            ..fresh.clone()
        };
        let report = FuzzReport {
            model: M::MODEL_IDENTIFIER,
            seed: cfg.seed,
            calls: 0,
            violations: 0,
            messages: Vec::new(),
            reference_episodes: 0,
            status_counts: fmi2::EXPORTED_FUNCTIONS
                .iter()
                .map(|f| (*f, [0; 6]))
                .collect(),
            state_counts: [0; 6],
            instances: 2,
            duration: Duration::ZERO,
        };
        Fuzzer {
            lib,
            cfg,
            rng: Rng::new(cfg.seed),
            guid,
            t,
            name: NAMES[0].to_string(),
            slave,
            _peer: peer,
            peer_handles: vec![a.0 as usize, b.0 as usize],
            sh: fresh,
            log_enabled: [true; 4],
            live: Vec::new(),
            dead: Vec::new(),
            buried: 0,
            pool: vec![(Rc::new(peer_blob), peer_snap)],
            report,
            quiet: false,
            broken: false,
            history: Vec::new(),
            _model: std::marker::PhantomData,
        }
    }

    fn fresh_snap(t: &Table) -> Snap {
        Snap {
            machine: MachineState::Instantiated,
            start: 0.0,
            stop: None,
            elapsed_ns: 0,
            terminated: false,
            initialized: false,
            values: t.start.clone(),
            blob: None,
        }
    }

    fn c(&self) -> Component {
        self.slave.component
    }

    fn api(&self) -> &'l Api {
        &self.lib.api
    }

    fn doomed(&self) -> bool {
        self.t
            .diverging
            .is_some_and(|(row, bits)| self.sh.values[row] == bits)
    }

    fn warnings_delivered(&self) -> bool {
        self.log_enabled[1] || self.log_enabled[3]
    }
}

/// Fuzz the FMU binary at `library` (a build of model `M`): see the module
/// documentation. Panics only if the binary cannot be loaded or the clean
/// reference run fails; everything else is reported.
pub fn fuzz<M: Model>(library: &Path, cfg: &FuzzConfig) -> FuzzReport {
    let began = Instant::now();
    let lib = load(library);
    let table = Table::new::<M>(cfg);
    let reference = clean_run::<M>(&lib, &table, cfg.reference_steps);
    let mut fuzzer = Fuzzer::<M>::new(&lib, cfg);
    let mut next_episode = cfg.episode_interval;
    while fuzzer.report.calls < cfg.calls {
        fuzzer.random_call();
        if fuzzer.broken {
            fuzzer.new_instance();
        }
        if fuzzer.report.calls >= next_episode {
            fuzzer.episode(&reference);
            if fuzzer.broken {
                fuzzer.new_instance();
            }
            next_episode = fuzzer.report.calls + cfg.episode_interval;
        }
    }
    fuzzer.episode(&reference);
    let mut report = fuzzer.report.clone();
    drop(fuzzer);
    report.duration = began.elapsed();
    report
}
