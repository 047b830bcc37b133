//! Property-based fuzzing of a built FMU binary through its C symbols
//! (feature `loader`).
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

use crate::fmu_state;
use crate::loader::{self, Api, Library, LogRecord, Slave};
use crate::model::Model;
use crate::state_machine::MachineState;
use crate::types::{status_kind, CallbackFunctions, Component, FmuState, Status};
use crate::variables::{Access, Causality, OutOfRange, VarType};
use std::collections::BTreeMap;
use std::ffi::{c_char, c_int, CStr, CString};
use std::fmt;
use std::path::Path;
use std::ptr::{null, null_mut};
use std::rc::Rc;
use std::sync::Mutex;
use std::time::{Duration, Instant};

// ---- configuration and report ------------------------------------------------

/// What to fuzz and how long.
#[derive(Clone, Debug)]
pub struct FuzzConfig {
    /// Seed of the call stream: the same seed gives the same calls.
    pub seed: u64,
    /// FMI calls to make (every call counts, legal or not).
    pub calls: u64,
    /// Steps of each reference episode.
    pub reference_steps: u64,
    /// Random calls between reference episodes.
    pub episode_interval: u64,
    /// Whether the model accepts a communication step of this many
    /// nanoseconds with its default parameters (beyond the core's checks).
    pub accepts_step: fn(u64) -> bool,
    /// A Real parameter and a value that make stepping fail into the Error
    /// state (so that state is fuzzed too); while it is set, an accepted
    /// step may instead return `fmi2Error` and enter the Error state.
    pub diverging: Option<(&'static str, f64)>,
    /// Largest magnitude of a Real input value that a legal call applies
    /// (larger finite values are only used where they are refused).
    pub input_limit: f64,
    /// Longest step, in seconds, that may be accepted.
    pub max_accepted_step: f64,
    /// Serialized states of another FMU (must be refused).
    pub foreign_blobs: Vec<Vec<u8>>,
    /// Violations kept as text in the report (all are counted).
    pub max_reported: usize,
    /// Record every call on the fuzzed instance (slow) and append the calls
    /// on the instance to each violation; `FUZZ_TRACE=1` sets it.
    pub trace: bool,
}

impl FuzzConfig {
    pub fn new(seed: u64, calls: u64) -> FuzzConfig {
        FuzzConfig {
            seed,
            calls,
            reference_steps: 30,
            episode_interval: 2_000,
            accepts_step: |_| true,
            diverging: None,
            input_limit: f64::MAX,
            max_accepted_step: 1.0,
            foreign_blobs: Vec::new(),
            max_reported: 20,
            trace: std::env::var_os("FUZZ_TRACE").is_some_and(|v| v != "0"),
        }
    }
}

/// The result of a run.
#[derive(Clone, Debug)]
pub struct FuzzReport {
    pub model: &'static str,
    pub seed: u64,
    /// FMI calls made.
    pub calls: u64,
    /// Calls whose status, log or effect contradicted the oracle, plus
    /// reference episodes that did not reproduce the reference.
    pub violations: u64,
    /// The first violations, with the call and its log.
    pub messages: Vec<String>,
    pub reference_episodes: u64,
    /// Calls per function and returned status (`fmi2OK` .. `fmi2Pending`).
    pub status_counts: Vec<(&'static str, [u64; 6])>,
    /// Calls made on the fuzzed instance in each state (Instantiated ..
    /// Error, in [`MachineState`] order).
    pub state_counts: [u64; 6],
    /// Instances created (the fuzzed one is replaced now and then).
    pub instances: u64,
    pub duration: Duration,
}

const STATES: [MachineState; 6] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::StepFailed,
    MachineState::Terminated,
    MachineState::Error,
];

const STATUS_NAMES: [&str; 6] = [
    "fmi2OK",
    "fmi2Warning",
    "fmi2Discard",
    "fmi2Error",
    "fmi2Fatal",
    "fmi2Pending",
];

impl FuzzReport {
    /// Functions that were never called.
    pub fn functions_not_called(&self) -> Vec<&'static str> {
        self.status_counts
            .iter()
            .filter(|(_, c)| c.iter().sum::<u64>() == 0)
            .map(|(f, _)| *f)
            .collect()
    }

    /// States in which no call was made.
    pub fn states_not_visited(&self) -> Vec<&'static str> {
        STATES
            .iter()
            .zip(self.state_counts)
            .filter(|(_, n)| *n == 0)
            .map(|(s, _)| s.name())
            .collect()
    }

    /// Calls per returned status, over all functions.
    pub fn status_totals(&self) -> [u64; 6] {
        let mut total = [0; 6];
        for (_, c) in &self.status_counts {
            for (t, n) in total.iter_mut().zip(c) {
                *t += n;
            }
        }
        total
    }
}

impl fmt::Display for FuzzReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: seed {:#x}, {} calls, {} violations, {} reference episodes, {} instances, {:.1} s ({:.2} us/call)",
            self.model,
            self.seed,
            self.calls,
            self.violations,
            self.reference_episodes,
            self.instances,
            self.duration.as_secs_f64(),
            self.duration.as_secs_f64() * 1e6 / self.calls.max(1) as f64
        )?;
        let totals = self.status_totals();
        let statuses: Vec<String> = STATUS_NAMES
            .iter()
            .zip(totals)
            .filter(|(_, n)| *n > 0)
            .map(|(s, n)| format!("{s} {n}"))
            .collect();
        writeln!(f, "  statuses: {}", statuses.join(", "))?;
        let states: Vec<String> = STATES
            .iter()
            .zip(self.state_counts)
            .map(|(s, n)| format!("{} {n}", s.name()))
            .collect();
        writeln!(f, "  calls per state: {}", states.join(", "))?;
        for (name, c) in &self.status_counts {
            let parts: Vec<String> = STATUS_NAMES
                .iter()
                .zip(c)
                .filter(|(_, n)| **n > 0)
                .map(|(s, n)| format!("{} {n}", &s[4..]))
                .collect();
            writeln!(f, "  {name:<30} {}", parts.join(", "))?;
        }
        for m in &self.messages {
            writeln!(f, "VIOLATION: {m}")?;
        }
        Ok(())
    }
}

/// `FUZZ_CALLS` from the environment (a plain or `1e7`-style number), else `default`.
pub fn calls_from_env(default: u64) -> u64 {
    match std::env::var("FUZZ_CALLS") {
        Ok(text) => text
            .trim()
            .parse::<u64>()
            .ok()
            .or_else(|| text.trim().parse::<f64>().ok().map(|x| x as u64))
            .unwrap_or_else(|| panic!("FUZZ_CALLS = {text:?} is not a number")),
        Err(_) => default,
    }
}

/// `FUZZ_SEED` from the environment (decimal or 0x-hex), else `default`.
pub fn seed_from_env(default: u64) -> u64 {
    match std::env::var("FUZZ_SEED") {
        Ok(text) => {
            let t = text.trim();
            t.strip_prefix("0x")
                .map_or_else(|| t.parse::<u64>(), |h| u64::from_str_radix(h, 16))
                .unwrap_or_else(|_| panic!("FUZZ_SEED = {text:?} is not a number"))
        }
        Err(_) => default,
    }
}

/// `n` serialized states of the FMU `O` in `library` (after 0, 5, 10, ...
/// steps), e.g. as [`FuzzConfig::foreign_blobs`] of another FMU.
pub fn state_blobs<O: Model>(library: &Path, n: usize) -> Vec<Vec<u8>> {
    let lib = Library::load(library).unwrap_or_else(|e| panic!("{e}"));
    let s = Slave::instantiate(&lib, "blob-source", O::GUID, false)
        .unwrap_or_else(|log| panic!("fmi2Instantiate of {}: {log:?}", O::MODEL_IDENTIFIER));
    assert_eq!(s.initialize(), Status::Ok, "{:?}", s.take_log());
    let h = O::DEFAULT_EXPERIMENT.step_size;
    let mut blobs = Vec::new();
    let mut k = 0u64;
    for _ in 0..n {
        let (status, handle) = s.get_state();
        assert_eq!(status, Status::Ok, "{:?}", s.take_log());
        blobs.push(s.serialize(handle).expect("serialize"));
        assert_eq!(s.free_state(handle), Status::Ok);
        for _ in 0..5 {
            assert_eq!(s.do_step(k as f64 * h, h), Status::Ok, "{:?}", s.take_log());
            k += 1;
        }
    }
    blobs
}

// ---- a small deterministic PRNG -------------------------------------------------

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast and plenty for picking
/// test cases. Deterministic for a given seed.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() as u128 * n as u128) >> 64) as u64
    }

    pub fn index(&mut self, len: usize) -> usize {
        self.below(len as u64) as usize
    }

    /// True with probability `percent` / 100.
    pub fn chance(&mut self, percent: u64) -> bool {
        self.below(100) < percent
    }

    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.index(items.len())]
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

// ---- the functions and where they are allowed -------------------------------------

/// The 34 functions, in [`crate::EXPORTED_FUNCTIONS`] order.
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
        crate::EXPORTED_FUNCTIONS[self as usize]
    }
}

/// Where each call is legal: the FMI 2.0 co-simulation state table with the
/// leniencies toward importers of docs/design.md, FMI contract (getters in
/// every state, `fmi2Terminate` right after `fmi2Reset`, `fmi2Reset` from
/// every state). Written out here,
/// independently of [`crate::state_machine::allowed`], so that the fuzzer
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

/// Payload offsets of the core fields (see `Instance::serialize_snapshot`).
const CORE_MACHINE: usize = 0;
const CORE_START: usize = 1;
const CORE_HAS_STOP: usize = 9;
const CORE_STOP: usize = 10;
const CORE_ELAPSED: usize = 18;
const CORE_TERMINATED: usize = 26;
const CORE_FIRST_VARIABLE: usize = 27;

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

/// Recompute the CRC of an edited frame.
fn recrc(mut blob: Vec<u8>) -> Vec<u8> {
    let n = blob.len() - 4;
    let crc = crc32fast::hash(&blob[..n]);
    blob[n..].copy_from_slice(&crc.to_le_bytes());
    blob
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
            status_counts: crate::EXPORTED_FUNCTIONS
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

    // ---- checking ------------------------------------------------------------

    /// Count the call, check its status and log against `exp`. Returns the
    /// status if it is what the oracle allows, else records a violation.
    fn finish(
        &mut self,
        f: F,
        exp: &Expect,
        code: c_int,
        describe: &dyn Fn() -> String,
    ) -> Option<Status> {
        let log = self.slave.take_log();
        if exp.silent {
            self.report.calls += 1; // not a call on the fuzzed instance
        } else {
            self.count_state();
        }
        let got = match code {
            0..=5 => loader::status(code),
            other => {
                self.violation(
                    f,
                    &format!("returned {other}, not an fmi2Status"),
                    describe(),
                    &log,
                );
                return None;
            }
        };
        self.report.status_counts[f as usize].1[got as usize] += 1;
        if self.cfg.trace && !exp.silent && self.history.len() < 100_000 {
            self.history.push(format!(
                "#{} {} -> {}",
                self.report.calls,
                describe(),
                got.name()
            ));
        }
        match self.judge(f, exp, got, &log) {
            Ok(()) => Some(got),
            Err(problem) => {
                let want = if exp.silent {
                    format!("{} and no log line", exp.status.name())
                } else {
                    format!(
                        "{} with a line containing {:?}{}",
                        exp.status.name(),
                        exp.needle,
                        exp.state
                            .map_or(String::new(), |s| format!(" and \"(state {})\"", s.name()))
                    )
                };
                self.violation(
                    f,
                    &format!("{problem} (expected {want}, got {})", got.name()),
                    describe(),
                    &log,
                );
                None
            }
        }
    }

    fn count_state(&mut self) {
        self.report.calls += 1;
        let i = STATES.iter().position(|s| *s == self.sh.machine).unwrap();
        self.report.state_counts[i] += 1;
    }

    fn judge(&self, f: F, exp: &Expect, got: Status, log: &[LogRecord]) -> Result<(), String> {
        for r in log {
            if r.message.contains("internal error") {
                return Err("the FMU caught a panic".into());
            }
            if r.instance != self.name {
                return Err(format!(
                    "a line carries instance name {:?}, not {:?}",
                    r.instance, self.name
                ));
            }
            if r.raw_message.replace("%%", "").contains('%') {
                return Err("a line has an unescaped %".into());
            }
        }
        if exp.silent {
            if got != exp.status {
                return Err("wrong status".into());
            }
            if !log.is_empty() {
                return Err("logged although it cannot know a logger".into());
            }
            return Ok(());
        }
        let prefix = format!("{}:", f.name());
        let has_line = |status: Status, category: &str, needle: &str| {
            log.iter().any(|r| {
                r.status == status as c_int
                    && r.category == category
                    && r.message.starts_with(&prefix)
                    && r.message.contains(needle)
            })
        };
        let mut want = exp.status;
        if exp.or_error_state
            && got == Status::Error
            && has_line(Status::Error, "logStatusError", "Error state")
        {
            want = Status::Error;
        }
        if got != want {
            return Err("wrong status".into());
        }
        let worst = log.iter().map(|r| r.status).max().unwrap_or(0);
        match want {
            Status::Ok => {
                if worst >= Status::Warning as c_int {
                    return Err("fmi2OK but a warning or error was logged".into());
                }
            }
            Status::Warning | Status::Discard => {
                if worst >= Status::Error as c_int {
                    return Err("an error was logged".into());
                }
                if self.warnings_delivered() {
                    if !has_line(Status::Warning, "logStatusWarning", exp.needle) {
                        return Err("no matching logStatusWarning line".into());
                    }
                } else if worst >= Status::Warning as c_int {
                    return Err(
                        "a warning was delivered with logStatusWarning and logAll off".into(),
                    );
                }
            }
            _ => {
                let state = exp.state.map(|s| format!("(state {})", s.name()));
                let found = log.iter().any(|r| {
                    r.status == Status::Error as c_int
                        && r.category == "logStatusError"
                        && r.message.starts_with(&prefix)
                        && r.message.contains(exp.needle)
                        && state
                            .as_ref()
                            .is_none_or(|s| r.message.contains(s.as_str()))
                });
                if !found {
                    return Err("no matching logStatusError line".into());
                }
            }
        }
        Ok(())
    }

    fn violation(&mut self, f: F, problem: &str, call: String, log: &[LogRecord]) {
        self.report.violations += 1;
        self.broken = true;
        if self.report.messages.len() < self.cfg.max_reported {
            let lines: String = log
                .iter()
                .map(|r| {
                    format!(
                        "\n    [{} status {} {}] {}",
                        r.instance, r.status, r.category, r.message
                    )
                })
                .collect();
            let history = if self.cfg.trace {
                format!(
                    "\n  calls on this instance:\n    {}",
                    self.history.join("\n    ")
                )
            } else {
                String::new()
            };
            self.report.messages.push(format!(
                "{} call #{} (seed {:#x}): {}: {problem}\n  call: {call}\n  log:{}{history}",
                M::MODEL_IDENTIFIER,
                self.report.calls,
                self.cfg.seed,
                f.name(),
                if lines.is_empty() {
                    " <none>".to_string()
                } else {
                    lines
                },
            ));
        }
    }

    /// A violation found after the call returned (values, buffers).
    fn effect_violation(&mut self, f: F, problem: String, call: String) {
        self.violation(f, &problem, call, &[]);
    }

    /// Replace the fuzzed instance (also after a violation: the shadow may
    /// be out of step).
    fn new_instance(&mut self) {
        let name = self.rng.pick(&NAMES).to_string();
        let logging_on = self.rng.chance(70);
        let slave = Slave::instantiate(self.lib, &name, &self.guid, logging_on)
            .unwrap_or_else(|log| panic!("fmi2Instantiate: {log:?}"));
        self.slave = slave; // the old one is freed
        self.report.status_counts[F::FreeInstance as usize].1[0] += 1;
        self.report.status_counts[F::Instantiate as usize].1[0] += 1;
        self.report.calls += 2;
        self.report.instances += 1;
        self.name = name;
        self.sh = Self::fresh_snap(&self.t);
        self.log_enabled = [logging_on, true, true, logging_on];
        self.history.clear();
        let dead: Vec<usize> = self.live.drain(..).map(|(h, _)| h).collect();
        for h in dead {
            self.bury(h);
        }
        self.broken = false;
    }

    fn bury(&mut self, handle: usize) {
        if self.dead.len() >= 32 {
            self.dead[self.buried % 32] = handle;
        } else {
            self.dead.push(handle);
        }
        self.buried += 1;
    }

    fn is_live(&self, handle: usize) -> Option<usize> {
        self.live.iter().position(|(h, _)| *h == handle)
    }

    fn gen_ptr(&mut self) -> Ptr {
        match self.rng.below(100) {
            0..=3 => Ptr::Null,
            4..=5 => Ptr::Misaligned,
            _ => Ptr::Valid,
        }
    }

    // ---- the call mix ---------------------------------------------------------

    /// One random call; in quiet mode only calls predicted to be rejected or
    /// read-only. Returns whether a call was made.
    fn random_call(&mut self) -> bool {
        if !self.quiet {
            // Steer towards the interesting states: out of the dead ends,
            // through initialization, and (if configured) into the Error state.
            let r = self.rng.below(100);
            match self.sh.machine {
                MachineState::Instantiated if r < 2 && self.t.diverging.is_some() => {
                    return self.provoke();
                }
                MachineState::Instantiated if r < 6 => {
                    return if r < 4 {
                        self.setup_experiment()
                    } else {
                        self.simple(F::EnterInitializationMode)
                    };
                }
                MachineState::InitializationMode if r < 6 => {
                    return self.simple(F::ExitInitializationMode);
                }
                MachineState::Terminated | MachineState::StepFailed | MachineState::Error
                    if r < 6 =>
                {
                    return self.simple(F::Reset);
                }
                _ => {}
            }
        }
        let r = self.rng.below(1000);
        match r {
            0..=139 => self.do_step(),
            140..=209 => self.set_values(VarType::Real),
            210..=249 => self.set_values(VarType::Integer),
            250..=269 => self.set_values(VarType::Boolean),
            270..=344 => self.get_values(VarType::Real),
            345..=374 => self.get_values(VarType::Integer),
            375..=389 => self.get_values(VarType::Boolean),
            390..=404 => self.strings(),
            405..=434 => self.setup_experiment(),
            435..=464 => self.simple(F::EnterInitializationMode),
            465..=499 => self.simple(F::ExitInitializationMode),
            500..=517 => self.simple(F::Terminate),
            518..=535 => self.simple(F::Reset),
            536..=574 => self.get_fmu_state(),
            575..=604 => self.set_fmu_state(),
            605..=629 => self.free_fmu_state(),
            630..=649 => self.serialized_size(),
            650..=679 => self.serialize(),
            680..=749 => self.deserialize(),
            750..=764 => self.checkpoint_restore(),
            765..=809 => self.status_query(),
            810..=829 => self.set_debug_logging(),
            830..=869 => self.unsupported(),
            870..=939 => self.null_component(),
            940..=969 => self.instantiate_variants(),
            970..=989 => self.version(),
            _ => {
                if self.quiet || !self.rng.chance(20) {
                    return false;
                }
                self.new_instance();
                true
            }
        }
    }

    // ---- value access --------------------------------------------------------

    fn some_vr(&mut self, ty: VarType, for_set: bool) -> u32 {
        let t = type_index(ty);
        if for_set && !self.t.settable[t].is_empty() && self.rng.chance(80) {
            return self.rng.pick(&self.t.settable[t]);
        }
        if self.t.typed[t].is_empty() {
            return self.rng.pick(&self.t.unknown);
        }
        self.rng.pick(&self.t.typed[t])
    }

    /// (nvr, vr array, how the vr array is passed).
    fn gen_vrs(&mut self, ty: VarType, for_set: bool) -> (usize, Vec<u32>, Ptr) {
        let ptr = self.gen_ptr();
        let roll = self.rng.below(100);
        if roll < 2 {
            let n = self.rng.pick(&ABSURD_COUNTS);
            let vr = self.some_vr(ty, for_set);
            return (n, vec![vr], self.rng.pick(&[Ptr::Valid, Ptr::Null]));
        }
        let n = match roll {
            2..=9 => 0,
            10..=59 => 1,
            60..=89 => 2 + self.rng.index(3),
            _ => 5 + self.rng.index(4),
        };
        let mut vrs = Vec::with_capacity(n);
        for _ in 0..n {
            let vr = match self.rng.below(100) {
                0..=69 => self.some_vr(ty, for_set),
                70..=79 => {
                    let other = TYPES[(type_index(ty) + 1 + self.rng.index(2)) % 3];
                    self.some_vr(other, false)
                }
                80..=89 => self.rng.pick(&self.t.unknown),
                90..=94 => self.rng.next_u64() as u32,
                _ => match vrs.last() {
                    Some(&vr) => vr,
                    None => self.some_vr(ty, for_set),
                },
            };
            vrs.push(vr);
        }
        (n, vrs, ptr)
    }

    fn any_f64(&mut self) -> f64 {
        match self.rng.below(10) {
            0..=5 => self.rng.pick(&SPECIAL_F64),
            6..=7 => f64::from_bits(self.rng.next_u64()),
            _ => self.rng.uniform(-1e3, 1e3),
        }
    }

    fn raw_real(&mut self, row: Option<usize>) -> f64 {
        let Some(row) = row else {
            return self.any_f64();
        };
        let v = &M::VARIABLES[row];
        let (lo, hi) = (v.min, v.max);
        if v.causality == Causality::Input && self.rng.chance(10) {
            return self.rng.pick(&EXTREME_F64);
        }
        match self.rng.below(100) {
            0..=14 => f64::from_bits(self.t.start[row]),
            15..=24 => f64::from_bits(self.sh.values[row]),
            25..=49 => {
                let a = lo.unwrap_or(-100.0).max(-100.0);
                let b = hi.unwrap_or(100.0).min(100.0);
                if a <= b {
                    self.rng.uniform(a, b)
                } else {
                    lo.or(hi).unwrap_or(0.0)
                }
            }
            50..=59 => {
                let candidates = [
                    lo,
                    hi,
                    lo.map(f64::next_down),
                    hi.map(f64::next_up),
                    lo.map(|x| x - 1.0),
                    hi.map(|x| x + 1.0),
                ];
                self.rng.pick(&candidates).unwrap_or(0.0)
            }
            60..=64 => match self.t.diverging {
                Some((r, bits)) if r == row => f64::from_bits(bits),
                _ => self.rng.uniform(-10.0, 10.0),
            },
            _ => self.any_f64(),
        }
    }

    fn raw_int(&mut self, row: Option<usize>) -> i32 {
        let Some(row) = row else {
            return self.rng.pick(&SPECIAL_I32);
        };
        let v = &M::VARIABLES[row];
        let lo = v.min.map(|x| x as i32);
        let hi = v.max.map(|x| x as i32);
        match self.rng.below(100) {
            0..=14 => self.t.start[row] as u32 as i32,
            15..=24 => self.sh.values[row] as u32 as i32,
            25..=49 => {
                let a = lo.unwrap_or(-100) as i64;
                let b = hi.unwrap_or(100) as i64;
                (a + self.rng.below((b - a + 1).max(1) as u64) as i64) as i32
            }
            50..=69 => {
                let candidates = [
                    lo,
                    hi,
                    lo.map(|x| x.saturating_sub(1)),
                    hi.map(|x| x.saturating_add(1)),
                ];
                self.rng.pick(&candidates).unwrap_or(0)
            }
            70..=89 => self.rng.pick(&SPECIAL_I32),
            _ => self.rng.next_u64() as i32,
        }
    }

    /// A value for `vr` of type `ty`, as bits. A value that a legal call
    /// would apply is kept only if it is [`Self::safe`].
    fn gen_value(&mut self, ty: VarType, vr: u32) -> u64 {
        let row = self.t.row(ty, vr);
        for _ in 0..8 {
            let x = match ty {
                VarType::Real => self.raw_real(row).to_bits(),
                VarType::Integer => self.raw_int(row) as u32 as u64,
                VarType::Boolean => self.rng.pick(&SPECIAL_I32[..7]) as u32 as u64,
            };
            let Some(row) = row else { return x };
            match self.check_value(row, x) {
                Err(_) => return x,
                Ok((stored, _)) if self.safe(row, stored) => return x,
                Ok(_) => {}
            }
        }
        row.map_or(0, |row| self.t.start[row])
    }

    /// Whether storing `stored` in `row` keeps the oracle exact.
    fn safe(&self, row: usize, stored: u64) -> bool {
        let v = &M::VARIABLES[row];
        if stored == self.t.start[row] {
            return true;
        }
        match (v.causality, v.var_type()) {
            (Causality::Input, VarType::Real) => {
                f64::from_bits(stored).abs() <= self.cfg.input_limit
            }
            (Causality::Input, _) => true,
            (Causality::Parameter, VarType::Boolean) => true,
            (Causality::Parameter, VarType::Integer) => matches!(
                (v.min, v.max),
                (Some(lo), Some(hi)) if hi - lo <= 3.0
            ),
            (Causality::Parameter, VarType::Real) => self.t.diverging == Some((row, stored)),
            _ => true,
        }
    }

    /// What `fmi2Set*` does with value `x` (bits) for `row` in the current
    /// state: the stored bits and whether they were clamped, or the needle of
    /// the refusal.
    fn check_value(&self, row: usize, x: u64) -> Result<(u64, bool), &'static str> {
        let v = &M::VARIABLES[row];
        if !v.is_settable() {
            return Err("cannot be set");
        }
        if self.sh.machine == MachineState::StepComplete && !v.settable_while_stepping() {
            return Err("cannot be changed after initialization");
        }
        let numeric = match v.var_type() {
            VarType::Real => {
                let r = f64::from_bits(x);
                if !r.is_finite() {
                    return Err("is not finite");
                }
                r
            }
            VarType::Integer => x as u32 as i32 as f64,
            VarType::Boolean => return Ok(((x as u32 != 0) as u64, false)),
        };
        let lo = v.min.unwrap_or(f64::NEG_INFINITY);
        let hi = v.max.unwrap_or(f64::INFINITY);
        if (lo..=hi).contains(&numeric) {
            return Ok((x, false));
        }
        match v.out_of_range {
            OutOfRange::Reject => Err("is outside"),
            OutOfRange::Clamp => {
                let clamped = numeric.clamp(lo, hi);
                let stored = match v.var_type() {
                    VarType::Integer => clamped as i32 as u32 as u64,
                    _ => clamped.to_bits(),
                };
                Ok((stored, true))
            }
        }
    }

    fn get_values(&mut self, ty: VarType) -> bool {
        let f = match ty {
            VarType::Real => F::GetReal,
            VarType::Integer => F::GetInteger,
            VarType::Boolean => F::GetBoolean,
        };
        let (n, vrs, vr_ptr) = self.gen_vrs(ty, false);
        let out_ptr = self.gen_ptr();
        self.get_values_with(ty, f, n, vrs, vr_ptr, out_ptr)
    }

    fn get_values_with(
        &mut self,
        ty: VarType,
        f: F,
        n: usize,
        mut vrs: Vec<u32>,
        vr_ptr: Ptr,
        out_ptr: Ptr,
    ) -> bool {
        let m = self.sh.machine;
        let value_size = if ty == VarType::Real { 8 } else { 4 };
        let exp = if arrays_refused(n, &[vr_ptr, out_ptr], &[4, value_size]) {
            Expect::error("vr or value array is NULL or invalid")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else if vrs.iter().any(|&vr| self.t.row(ty, vr).is_none()) {
            Expect::error("unknown value reference")
        } else {
            Expect::OK
        };
        let mut reals = vec![f64::from_bits(SENTINEL_F64); vrs.len()];
        let mut ints = vec![SENTINEL_I32; vrs.len()];
        let code = self.value_call(f, n, (&mut vrs, vr_ptr), (&mut reals, &mut ints, out_ptr));
        let describe = || {
            format!(
                "{}(vr = {vrs:?} ({vr_ptr:?}), nvr = {n}, value ({out_ptr:?})) in state {}",
                f.name(),
                m.name()
            )
        };
        let Some(got) = self.finish(f, &exp, code, &describe) else {
            return true;
        };
        let bits: Vec<u64> = match ty {
            VarType::Real => reals.iter().map(|x| x.to_bits()).collect(),
            _ => ints.iter().map(|&i| i as u32 as u64).collect(),
        };
        let sentinel = match ty {
            VarType::Real => SENTINEL_F64,
            _ => SENTINEL_I32 as u32 as u64,
        };
        if got != Status::Ok || out_ptr != Ptr::Valid {
            if bits.iter().any(|&b| b != sentinel) {
                self.effect_violation(f, "a refused call wrote values".into(), describe());
            }
            return true;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let row = self.t.row(ty, vr).expect("predicted");
            let v = &M::VARIABLES[row];
            if v.is_settable() {
                if bits[i] != self.sh.values[row] {
                    let problem = format!(
                        "{} (vr {vr}) reads {:#x}, but the value last set is {:#x}{}",
                        v.name,
                        bits[i],
                        self.sh.values[row],
                        if ty == VarType::Real {
                            format!(
                                " ({:e} vs {:e})",
                                f64::from_bits(bits[i]),
                                f64::from_bits(self.sh.values[row])
                            )
                        } else {
                            String::new()
                        }
                    );
                    self.effect_violation(f, problem, describe());
                    return true;
                }
            } else if ty == VarType::Real
                && v.causality == Causality::Output
                && m != MachineState::Error
                && !f64::from_bits(bits[i]).is_finite()
            {
                let problem = format!(
                    "output {} (vr {vr}) = {} outside the Error state",
                    v.name,
                    f64::from_bits(bits[i])
                );
                self.effect_violation(f, problem, describe());
                return true;
            }
        }
        true
    }

    /// `f` (fmi2Get/Set Real, Integer or Boolean) with `nvr = n`, the vr
    /// array and the Real (`reals`) or Integer/Boolean (`ints`) value array,
    /// each passed as its `Ptr` says. Both arrays are as long as `vrs`; `n`
    /// is their length or an absurd count (`gen_vrs`).
    fn value_call(
        &self,
        f: F,
        n: usize,
        (vrs, vr_ptr): (&mut [u32], Ptr),
        (reals, ints, value_ptr): (&mut [f64], &mut [i32], Ptr),
    ) -> c_int {
        debug_assert!(n <= vrs.len() || too_long(n, 4));
        debug_assert!(reals.len() == vrs.len() && ints.len() == vrs.len());
        let mut scratch = [0u64; 8];
        let mis = scratch.as_mut_ptr() as *mut u8;
        let (api, c) = (self.api(), self.c());
        let vp = arg(vr_ptr, vrs.as_mut_ptr(), mis) as *const u32;
        let rp = arg(value_ptr, reals.as_mut_ptr(), mis);
        let ip = arg(value_ptr, ints.as_mut_ptr(), mis);
        // SAFETY: every pointer is NULL, misaligned (refused unread), or an
        // array of nvr elements; absurd nvr values are refused unread.
        unsafe {
            match f {
                F::GetReal => (api.get_real)(c, vp, n, rp),
                F::GetInteger => (api.get_integer)(c, vp, n, ip),
                F::GetBoolean => (api.get_boolean)(c, vp, n, ip),
                F::SetReal => (api.set_real)(c, vp, n, rp),
                F::SetInteger => (api.set_integer)(c, vp, n, ip),
                F::SetBoolean => (api.set_boolean)(c, vp, n, ip),
                _ => unreachable!("{} is not a value getter or setter", f.name()),
            }
        }
    }

    /// Set the diverging parameter and excite the model through the drive
    /// input: the next accepted step is expected to fail into the Error state.
    fn provoke(&mut self) -> bool {
        let Some((row, bits)) = self.t.diverging else {
            return false;
        };
        let vrs = vec![
            M::VARIABLES[row].value_reference,
            M::VARIABLES[self.t.drive].value_reference,
        ];
        let values = vec![bits, 0.1f64.to_bits()];
        self.set_values_with(
            VarType::Real,
            F::SetReal,
            2,
            vrs,
            values,
            Ptr::Valid,
            Ptr::Valid,
        )
    }

    fn set_values(&mut self, ty: VarType) -> bool {
        let f = match ty {
            VarType::Real => F::SetReal,
            VarType::Integer => F::SetInteger,
            VarType::Boolean => F::SetBoolean,
        };
        let (n, vrs, vr_ptr) = self.gen_vrs(ty, true);
        let value_ptr = self.gen_ptr();
        let values: Vec<u64> = vrs.iter().map(|&vr| self.gen_value(ty, vr)).collect();
        self.set_values_with(ty, f, n, vrs, values, vr_ptr, value_ptr)
    }

    #[allow(clippy::too_many_arguments)]
    fn set_values_with(
        &mut self,
        ty: VarType,
        f: F,
        n: usize,
        mut vrs: Vec<u32>,
        values: Vec<u64>,
        vr_ptr: Ptr,
        value_ptr: Ptr,
    ) -> bool {
        let m = self.sh.machine;
        let value_size = if ty == VarType::Real { 8 } else { 4 };
        let mut applied = Vec::new();
        let exp = if arrays_refused(n, &[vr_ptr, value_ptr], &[4, value_size]) {
            Expect::error("vr or value array is NULL or invalid")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else {
            let mut e = Expect::OK;
            for (&vr, &x) in vrs.iter().zip(&values) {
                let Some(row) = self.t.row(ty, vr) else {
                    e = Expect::error("unknown value reference");
                    break;
                };
                match self.check_value(row, x) {
                    Err(needle) => {
                        e = Expect::error(needle);
                        break;
                    }
                    Ok((stored, clamped)) => {
                        applied.push((row, stored));
                        if clamped {
                            e = Expect::warning("clamped to");
                        }
                    }
                }
            }
            e
        };
        if self.quiet && exp.accepted() && n > 0 {
            return false;
        }
        let mut reals: Vec<f64> = values.iter().map(|&b| f64::from_bits(b)).collect();
        let mut ints: Vec<i32> = values.iter().map(|&b| b as u32 as i32).collect();
        let code = self.value_call(f, n, (&mut vrs, vr_ptr), (&mut reals, &mut ints, value_ptr));
        let describe = || {
            let shown: Vec<String> = values
                .iter()
                .map(|&b| match ty {
                    VarType::Real => format!("{:e}", f64::from_bits(b)),
                    _ => (b as u32 as i32).to_string(),
                })
                .collect();
            format!(
                "{}(vr = {vrs:?} ({vr_ptr:?}), nvr = {n}, value = [{}] ({value_ptr:?})) in state {}",
                f.name(),
                shown.join(", "),
                m.name()
            )
        };
        if let Some(got) = self.finish(f, &exp, code, &describe) {
            if matches!(got, Status::Ok | Status::Warning) {
                for (row, stored) in applied {
                    self.sh.values[row] = stored;
                }
            }
        }
        true
    }

    fn strings(&mut self) -> bool {
        let set = self.rng.chance(50);
        let f = if set { F::SetString } else { F::GetString };
        let ty = self.rng.pick(&TYPES);
        let (n, mut vrs, vr_ptr) = self.gen_vrs(ty, false);
        let value_ptr = self.gen_ptr();
        let m = self.sh.machine;
        let exp = if arrays_refused(n, &[vr_ptr, value_ptr], &[4, 8]) {
            Expect::error("vr or value array is NULL or invalid")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else if n == 0 {
            Expect::OK
        } else {
            Expect::error("unknown value reference")
        };
        let text = c"fuzz";
        let mut strings: Vec<*const c_char> = vec![text.as_ptr(); vrs.len()];
        let mut scratch = [0u64; 8];
        let mis = scratch.as_mut_ptr() as *mut u8;
        let api = self.api();
        let c = self.c();
        let vp = arg(vr_ptr, vrs.as_mut_ptr(), mis) as *const u32;
        let sp = arg(value_ptr, strings.as_mut_ptr(), mis);
        // SAFETY: NULL, misaligned (refused unread) or arrays of nvr elements.
        let code = unsafe {
            if set {
                (api.set_string)(c, vp, n, sp as *const *const c_char)
            } else {
                (api.get_string)(c, vp, n, sp)
            }
        };
        let describe = || {
            format!(
                "{}(vr = {vrs:?} ({vr_ptr:?}), nvr = {n}, value ({value_ptr:?})) in state {}",
                f.name(),
                m.name()
            )
        };
        if self.finish(f, &exp, code, &describe).is_some()
            && strings.iter().any(|&p| p != text.as_ptr())
        {
            self.effect_violation(f, "the string array was written".into(), describe());
        }
        true
    }

    // ---- state machine -------------------------------------------------------

    fn setup_experiment(&mut self) -> bool {
        let tolerance_defined = self.rng.pick(&[0, 1, -1]);
        let tolerance = self.any_f64();
        let start = match self.rng.below(100) {
            0..=59 => 0.0,
            60..=79 => self.rng.pick(&[1.5, -3.0, 100.0, 1e6, -1e6, 1e300]),
            _ => self.any_f64(),
        };
        let stop_defined = self.rng.pick(&[0, 0, 1, 1, 2, -1]);
        let stop = match self.rng.below(100) {
            0..=49 => start + self.rng.pick(&[0.0, 0.05, 1.0, 10.0, 1000.0]),
            50..=59 => start - 1.0,
            _ => self.any_f64(),
        };
        let m = self.sh.machine;
        let stop_time = (stop_defined != 0).then_some(stop);
        let exp = if !allowed(F::SetupExperiment, m) {
            Expect::illegal(m)
        } else if !start.is_finite() {
            Expect::error("startTime")
        } else if stop_time.is_some_and(|s| !s.is_finite() || s < start) {
            Expect::error("stopTime")
        } else {
            Expect::OK
        };
        if self.quiet && exp.accepted() {
            return false;
        }
        let c = self.c();
        // SAFETY: live component, plain values.
        let code = unsafe {
            (self.api().setup_experiment)(
                c,
                tolerance_defined,
                tolerance,
                start,
                stop_defined,
                stop,
            )
        };
        let describe = || {
            format!(
                "fmi2SetupExperiment(toleranceDefined = {tolerance_defined}, tolerance = {tolerance:e}, \
                 startTime = {start:e}, stopTimeDefined = {stop_defined}, stopTime = {stop:e}) in state {}",
                m.name()
            )
        };
        if self.finish(F::SetupExperiment, &exp, code, &describe) == Some(Status::Ok) {
            self.sh.start = start;
            self.sh.stop = stop_time;
            self.sh.elapsed_ns = 0;
        }
        true
    }

    /// fmi2EnterInitializationMode, fmi2ExitInitializationMode,
    /// fmi2Terminate, fmi2Reset.
    fn simple(&mut self, f: F) -> bool {
        let m = self.sh.machine;
        let exp = if allowed(f, m) {
            Expect::OK
        } else {
            Expect::illegal(m)
        };
        if self.quiet && exp.accepted() {
            return false;
        }
        let api = self.api();
        let c = self.c();
        // SAFETY: live component.
        let code = unsafe {
            match f {
                F::EnterInitializationMode => (api.enter_initialization_mode)(c),
                F::ExitInitializationMode => (api.exit_initialization_mode)(c),
                F::Terminate => (api.terminate)(c),
                F::Reset => (api.reset)(c),
                _ => unreachable!(),
            }
        };
        let describe = || format!("{}() in state {}", f.name(), m.name());
        if self.finish(f, &exp, code, &describe) == Some(Status::Ok) {
            match f {
                F::EnterInitializationMode => self.sh.machine = MachineState::InitializationMode,
                F::ExitInitializationMode => {
                    self.sh.machine = MachineState::StepComplete;
                    self.sh.initialized = true;
                }
                F::Terminate => self.sh.machine = MachineState::Terminated,
                _ => self.sh = Self::fresh_snap(&self.t),
            }
        }
        true
    }

    fn gen_step_args(&mut self) -> (f64, f64) {
        let t = self.sh.time();
        let nominal = M::DEFAULT_EXPERIMENT.step_size;
        let h = match self.rng.below(100) {
            0..=59 => nominal * (1 + self.rng.below(4)) as f64,
            60..=69 => self.rng.uniform(1e-6, 0.05),
            70..=74 => self
                .rng
                .pick(&[1e-10, 4e-10, 5e-10, 6e-10, 1e-9, 1.5e-9, 1e-6]),
            75..=84 => self.rng.pick(&[
                0.0,
                -0.0,
                -nominal,
                -1.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::MAX,
                f64::MIN_POSITIVE,
                5e-324,
                1.0000001e9,
                2e9,
                1e300,
            ]),
            85..=89 => self.rng.pick(&[10.0, 1e3, 1e6, 1e9]),
            _ => self.any_f64(),
        };
        let current = match self.rng.below(100) {
            0..=74 => t,
            75..=79 => t + self.rng.uniform(-0.9, 0.9) * TIME_TOLERANCE * t.abs().max(1.0),
            80..=84 => t + self.rng.pick(&[1e-3, -1e-3, nominal, -nominal, 1.0]),
            85..=89 => {
                // a master's accumulated time: k steps of the nominal size
                let k = (self.sh.elapsed_ns as f64 / (nominal * NS_PER_S)).round();
                self.sh.start + k * nominal
            }
            _ => self.any_f64(),
        };
        (current, h)
    }

    /// The expected outcome of fmi2DoStep(current, h) and the new elapsed time.
    fn predict_step(&self, current: f64, h: f64) -> (Expect, Option<u64>) {
        let m = self.sh.machine;
        if !allowed(F::DoStep, m) {
            return (Expect::illegal(m), None);
        }
        if !current.is_finite() || !h.is_finite() {
            return (Expect::error("non-finite argument"), None);
        }
        if h <= 0.0 {
            return (Expect::error("must be positive"), None);
        }
        let time = self.sh.time();
        if (current - time).abs() > TIME_TOLERANCE * time.abs().max(1.0) {
            return (Expect::error("does not match the FMU time"), None);
        }
        let size_ns = (h * NS_PER_S).round();
        if !(1.0..=1e18).contains(&size_ns) {
            return (Expect::error("is outside [1e-9, 1e9] s"), None);
        }
        let size_ns = size_ns as u64;
        let Some(end_ns) = self
            .sh
            .elapsed_ns
            .checked_add(size_ns)
            .filter(|&e| e <= MAX_ELAPSED_NS)
        else {
            return (Expect::error("overflow"), None);
        };
        if let Some(stop) = self.sh.stop {
            let end = self.sh.start + end_ns as f64 / NS_PER_S;
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return (Expect::error("would pass stopTime"), None);
            }
        }
        if !(self.cfg.accepts_step)(size_ns) {
            return (Expect::error(""), None);
        }
        let exp = Expect {
            or_error_state: self.doomed(),
            ..Expect::OK
        };
        (exp, Some(end_ns))
    }

    fn do_step(&mut self) -> bool {
        for _ in 0..8 {
            let (current, h) = self.gen_step_args();
            let (exp, end) = self.predict_step(current, h);
            // Steps too long to compute only where the argument checks refuse
            // them: a wrong state table then shows as a violation, not a hang.
            if h > self.cfg.max_accepted_step
                && (exp.accepted() || self.sh.machine != MachineState::StepComplete)
            {
                continue;
            }
            if self.quiet && exp.accepted() {
                return false;
            }
            let no_prior = self.rng.pick(&[0, 1, -1, 7]);
            self.do_step_with(current, h, no_prior, exp, end);
            return true;
        }
        false
    }

    fn do_step_with(
        &mut self,
        current: f64,
        h: f64,
        no_prior: c_int,
        exp: Expect,
        end: Option<u64>,
    ) {
        let m = self.sh.machine;
        let time = self.sh.time();
        let c = self.c();
        // SAFETY: live component, plain values.
        let code = unsafe { (self.api().do_step)(c, current, h, no_prior) };
        let describe = || {
            format!(
                "fmi2DoStep(currentCommunicationPoint = {current:e}, communicationStepSize = {h:e}, \
                 noSetFMUStatePriorToCurrentPoint = {no_prior}) in state {} at FMU time {time:e}",
                m.name()
            )
        };
        match self.finish(F::DoStep, &exp, code, &describe) {
            Some(Status::Ok) => self.sh.elapsed_ns = end.expect("accepted"),
            Some(Status::Error) if exp.or_error_state => self.sh.machine = MachineState::Error,
            _ => {}
        }
    }

    // ---- FMU state -------------------------------------------------------------

    fn gen_handle(&mut self) -> usize {
        let r = self.rng.below(100);
        if r < 55 && !self.live.is_empty() {
            return self.live[self.rng.index(self.live.len())].0;
        }
        if r < 65 {
            return 0;
        }
        if r < 80 && !self.dead.is_empty() {
            // A freed handle, unless the allocator has handed its address out
            // again (then NULL, which every call treats alike): keeps the call
            // stream independent of heap addresses, hence reproducible.
            let stale = self.rng.pick(&self.dead);
            return if self.is_live(stale).is_some() {
                0
            } else {
                stale
            };
        }
        if r < 90 {
            return self.rng.pick(&self.peer_handles);
        }
        let random = self.rng.next_u64() as usize;
        self.rng.pick(&[
            1,
            8,
            0xdead_beef,
            usize::MAX,
            usize::MAX & !7,
            random,
            random & !15,
        ])
    }

    fn get_fmu_state(&mut self) -> bool {
        if self.live.len() >= 24 {
            let (h, _) = self.live[self.rng.index(self.live.len())];
            self.free_fmu_state_with(Ptr::Valid, h);
            return true;
        }
        let ptr = self.gen_ptr();
        let existing = if self.rng.chance(50) {
            0
        } else {
            self.gen_handle()
        };
        self.get_fmu_state_with(ptr, existing);
        true
    }

    /// fmi2GetFMUstate; the handle it returned, if any.
    fn get_fmu_state_with(&mut self, ptr: Ptr, existing: usize) -> Option<usize> {
        let m = self.sh.machine;
        let exp = if ptr != Ptr::Valid {
            Expect::error("FMUstate pointer is NULL")
        } else if !allowed(F::GetFMUstate, m) {
            Expect::illegal(m)
        } else {
            Expect::OK
        };
        let mut slot: [FmuState; 2] = [existing as FmuState; 2];
        let mis = slot.as_mut_ptr() as *mut u8;
        let p = arg(ptr, slot.as_mut_ptr(), mis);
        let c = self.c();
        // SAFETY: NULL, misaligned (refused) or a writable fmi2FMUstate.
        let code = unsafe { (self.api().get_fmu_state)(c, p) };
        let describe = || {
            format!(
                "fmi2GetFMUstate(state = {ptr:?} -> {existing:#x}) in state {}",
                m.name()
            )
        };
        let got = self.finish(F::GetFMUstate, &exp, code, &describe)?;
        self.adopt_handle(
            F::GetFMUstate,
            got,
            existing,
            slot[0] as usize,
            &describe,
            |this| Snap {
                blob: None,
                ..this.sh.clone()
            },
        )
    }

    /// Checks the handle that fmi2GetFMUstate or fmi2DeSerializeFMUstate
    /// (`f`) wrote over `existing`, and records the state `snap` builds under
    /// it: a refused call must leave the handle alone, an accepted one must
    /// reuse a live `existing` state or return a new non-NULL handle.
    fn adopt_handle(
        &mut self,
        f: F,
        got: Status,
        existing: usize,
        handle: usize,
        describe: &dyn Fn() -> String,
        snap: impl FnOnce(&Self) -> Snap,
    ) -> Option<usize> {
        if got != Status::Ok {
            if handle != existing {
                self.effect_violation(
                    f,
                    "a refused call wrote the state pointer".into(),
                    describe(),
                );
            }
            return None;
        }
        let snap = snap(self);
        match self.is_live(existing) {
            Some(i) => {
                if handle != existing {
                    let verb = if f == F::GetFMUstate {
                        "update"
                    } else {
                        "reuse"
                    };
                    self.effect_violation(
                        f,
                        format!(
                            "did not {verb} the given state {existing:#x} but returned {handle:#x}"
                        ),
                        describe(),
                    );
                    return None;
                }
                self.live[i].1 = snap;
            }
            None => {
                if handle == 0 || self.is_live(handle).is_some() {
                    self.effect_violation(
                        f,
                        format!("returned {handle:#x}, which is NULL or already in use"),
                        describe(),
                    );
                    return None;
                }
                self.live.push((handle, snap));
            }
        }
        Some(handle)
    }

    fn set_fmu_state(&mut self) -> bool {
        let handle = self.gen_handle();
        let m = self.sh.machine;
        let exp = if !allowed(F::SetFMUstate, m) {
            Expect::illegal(m)
        } else if self.is_live(handle).is_none() {
            Expect::error("was not created by this instance")
        } else {
            Expect::OK
        };
        if self.quiet && exp.accepted() {
            return false;
        }
        self.set_fmu_state_with(handle, exp);
        true
    }

    fn set_fmu_state_with(&mut self, handle: usize, exp: Expect) -> bool {
        let m = self.sh.machine;
        let c = self.c();
        // SAFETY: the FMU only compares the handle.
        let code = unsafe { (self.api().set_fmu_state)(c, handle as FmuState) };
        let describe = || format!("fmi2SetFMUstate({handle:#x}) in state {}", m.name());
        if self.finish(F::SetFMUstate, &exp, code, &describe) == Some(Status::Ok) {
            let i = self.is_live(handle).expect("predicted");
            self.sh = Snap {
                blob: None,
                ..self.live[i].1.clone()
            };
            return true;
        }
        false
    }

    fn free_fmu_state(&mut self) -> bool {
        let ptr = match self.rng.below(100) {
            0..=4 => Ptr::Null,
            5..=7 => Ptr::Misaligned,
            _ => Ptr::Valid,
        };
        let handle = self.gen_handle();
        self.free_fmu_state_with(ptr, handle);
        true
    }

    fn free_fmu_state_with(&mut self, ptr: Ptr, handle: usize) {
        let live = self.is_live(handle);
        let exp = if ptr != Ptr::Valid || handle == 0 || live.is_some() {
            Expect::OK
        } else {
            Expect::error("was not created by this instance")
        };
        let m = self.sh.machine;
        let mut slot: [FmuState; 2] = [handle as FmuState; 2];
        let mis = slot.as_mut_ptr() as *mut u8;
        let p = arg(ptr, slot.as_mut_ptr(), mis);
        let c = self.c();
        // SAFETY: NULL, misaligned (a no-op) or a writable fmi2FMUstate.
        let code = unsafe { (self.api().free_fmu_state)(c, p) };
        let describe = || {
            format!(
                "fmi2FreeFMUstate(state = {ptr:?} -> {handle:#x}) in state {}",
                m.name()
            )
        };
        let Some(got) = self.finish(F::FreeFMUstate, &exp, code, &describe) else {
            return;
        };
        let after = slot[0] as usize;
        match (got, live, ptr) {
            (Status::Ok, Some(i), Ptr::Valid) => {
                if after != 0 {
                    self.effect_violation(
                        F::FreeFMUstate,
                        "did not set the freed state pointer to NULL".into(),
                        describe(),
                    );
                }
                self.live.swap_remove(i);
                self.bury(handle);
            }
            _ => {
                if after != handle {
                    self.effect_violation(
                        F::FreeFMUstate,
                        "changed a state pointer it did not free".into(),
                        describe(),
                    );
                }
            }
        }
    }

    fn serialized_size(&mut self) -> bool {
        let ptr = self.gen_ptr();
        let handle = self.gen_handle();
        self.serialized_size_with(ptr, handle);
        true
    }

    fn serialized_size_with(&mut self, ptr: Ptr, handle: usize) -> Option<usize> {
        let m = self.sh.machine;
        let live = self.is_live(handle);
        let exp = if ptr != Ptr::Valid {
            Expect::error("size pointer is NULL")
        } else if !allowed(F::SerializedFMUstateSize, m) {
            Expect::illegal(m)
        } else if live.is_none() {
            Expect::error("was not created by this instance")
        } else {
            Expect::OK
        };
        let mut size = [usize::MAX - 3; 2];
        let mis = size.as_mut_ptr() as *mut u8;
        let p = arg(ptr, size.as_mut_ptr(), mis);
        let c = self.c();
        // SAFETY: NULL, misaligned (refused) or a writable size_t.
        let code = unsafe { (self.api().serialized_fmu_state_size)(c, handle as FmuState, p) };
        let describe = || {
            format!(
                "fmi2SerializedFMUstateSize({handle:#x}, size = {ptr:?}) in state {}",
                m.name()
            )
        };
        let got = self.finish(F::SerializedFMUstateSize, &exp, code, &describe)?;
        if got != Status::Ok {
            if size[0] != usize::MAX - 3 {
                self.effect_violation(
                    F::SerializedFMUstateSize,
                    "a refused call wrote the size".into(),
                    describe(),
                );
            }
            return None;
        }
        let n = size[0];
        let known = live.and_then(|i| self.live[i].1.blob.as_ref().map(|b| b.len()));
        if n < 26 || known.is_some_and(|k| k != n) {
            self.effect_violation(
                F::SerializedFMUstateSize,
                format!("size {n}, but the state's blob has {known:?} bytes"),
                describe(),
            );
            return None;
        }
        Some(n)
    }

    fn serialize(&mut self) -> bool {
        let handle = self.gen_handle();
        let known =
            if allowed(F::SerializeFMUstate, self.sh.machine) && self.is_live(handle).is_some() {
                match self.serialized_size_with(Ptr::Valid, handle) {
                    Some(n) => Some(n),
                    None => return true, // a violation
                }
            } else {
                None
            };
        let (size, null) = match known {
            Some(n) => match self.rng.below(100) {
                0..=59 => (n, false),
                60..=74 => (n + 1 + self.rng.index(64), false),
                75..=89 => (self.rng.pick(&[0, 1, 26, n / 2, n - 1]), false),
                90..=94 => (self.rng.pick(&ABSURD_SIZES), false),
                _ => (self.rng.pick(&[0, n]), true),
            },
            None => match self.rng.below(100) {
                0..=79 => (self.rng.index(4096), false),
                80..=89 => (self.rng.pick(&ABSURD_SIZES), false),
                _ => (self.rng.pick(&[0, 64]), true),
            },
        };
        self.serialize_with(handle, size, null, known);
        true
    }

    fn serialize_with(
        &mut self,
        handle: usize,
        size: usize,
        null: bool,
        known: Option<usize>,
    ) -> Option<Rc<Vec<u8>>> {
        let m = self.sh.machine;
        let live = self.is_live(handle);
        let absurd = too_long(size, 1);
        let exp = if null || absurd {
            Expect::error("serializedState is NULL")
        } else if !allowed(F::SerializeFMUstate, m) {
            Expect::illegal(m)
        } else if live.is_none() {
            Expect::error("was not created by this instance")
        } else if known.is_some_and(|n| size < n) {
            Expect::error("is smaller than")
        } else {
            Expect::OK
        };
        let mut buffer = vec![SENTINEL_BYTE; if absurd || null { 16 } else { size }];
        let p = if null {
            null_mut()
        } else {
            buffer.as_mut_ptr() as *mut c_char
        };
        let c = self.c();
        // SAFETY: NULL, a buffer of `size` bytes, or an absurd size (refused unread).
        let code = unsafe { (self.api().serialize_fmu_state)(c, handle as FmuState, p, size) };
        let describe = || {
            format!(
                "fmi2SerializeFMUstate({handle:#x}, {}, size = {size}) in state {} (blob size {known:?})",
                if null { "NULL" } else { "buffer" },
                m.name()
            )
        };
        let got = self.finish(F::SerializeFMUstate, &exp, code, &describe)?;
        if got != Status::Ok {
            if buffer.iter().any(|&b| b != SENTINEL_BYTE) {
                self.effect_violation(
                    F::SerializeFMUstate,
                    "a refused call wrote into the buffer".into(),
                    describe(),
                );
            }
            return None;
        }
        let n = known.expect("predicted only with a known size");
        if buffer[n..].iter().any(|&b| b != SENTINEL_BYTE) {
            self.effect_violation(
                F::SerializeFMUstate,
                "wrote past the blob size".into(),
                describe(),
            );
            return None;
        }
        buffer.truncate(n);
        if let Err(e) = fmu_state::unframe(&self.guid, M::STATE_VERSION, &buffer) {
            self.effect_violation(
                F::SerializeFMUstate,
                format!("the blob is not a valid frame: {e}"),
                describe(),
            );
            return None;
        }
        let i = live.expect("predicted");
        if let Some(known) = &self.live[i].1.blob {
            if **known != buffer {
                self.effect_violation(
                    F::SerializeFMUstate,
                    "serializing the same state again gave different bytes".into(),
                    describe(),
                );
                return None;
            }
        }
        let blob = Rc::new(buffer);
        self.live[i].1.blob = Some(Rc::clone(&blob));
        let entry = (Rc::clone(&blob), self.live[i].1.clone());
        if self.pool.len() >= 12 {
            let j = self.rng.index(self.pool.len());
            self.pool[j] = entry;
        } else {
            self.pool.push(entry);
        }
        Some(blob)
    }

    fn gen_blob(&mut self) -> BlobArg {
        let (base, snap) = {
            let (b, s) = &self.pool[self.rng.index(self.pool.len())];
            (Rc::clone(b), s.clone())
        };
        let guid = self.guid.clone();
        let payload = fmu_state::unframe(&guid, M::STATE_VERSION, &base)
            .expect("pool blobs are valid")
            .to_vec();
        let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
        let bad = |bytes: Vec<u8>, what: String| BlobArg {
            size: bytes.len(),
            bytes,
            null: false,
            valid: None,
            what,
        };
        let len = base.len();
        match self.rng.below(100) {
            0..=29 => BlobArg {
                bytes: base.to_vec(),
                size: len,
                null: false,
                valid: Some(snap),
                what: "a valid blob".into(),
            },
            30..=37 => {
                // Core-field edits: another machine state and terminated
                // flag. Reachable combinations must be accepted (this
                // reaches StepFailed, which no call can), the others refused:
                // a blob with a model state (initialized) can be in
                // StepComplete (not terminated), StepFailed (terminated) or
                // Terminated; one without (never initialized, clock at 0) in
                // Instantiated, InitializationMode or Terminated, not
                // terminated.
                let code = self.rng.pick(&[1u8, 2, 4, 8, 16]);
                let terminated = self.rng.chance(50);
                let machine = MachineState::from_code(code).expect("valid code");
                let reachable = match machine {
                    MachineState::Instantiated | MachineState::InitializationMode => {
                        !snap.initialized && !terminated
                    }
                    MachineState::StepComplete => snap.initialized && !terminated,
                    MachineState::StepFailed => snap.initialized && terminated,
                    _ => snap.initialized || !terminated,
                };
                let mut p = payload;
                p[CORE_MACHINE] = code;
                p[CORE_TERMINATED] = terminated as u8;
                let bytes = frame(&p);
                let valid = reachable.then(|| Snap {
                    machine,
                    terminated,
                    blob: Some(Rc::new(bytes.clone())),
                    ..snap
                });
                BlobArg {
                    size: bytes.len(),
                    bytes,
                    null: false,
                    valid,
                    what: format!(
                        "a {} blob ({}) edited to machine state {}, terminated {terminated} ({})",
                        snap.machine.name(),
                        if snap.initialized {
                            "initialized"
                        } else {
                            "never initialized"
                        },
                        machine.name(),
                        if reachable {
                            "reachable"
                        } else {
                            "unreachable"
                        }
                    ),
                }
            }
            38..=47 => {
                let random = self.rng.index(len);
                let cut = self
                    .rng
                    .pick(&[0, 1, 8, 25, 26, len / 2, len - 1, len - 4, random]);
                bad(
                    base[..cut].to_vec(),
                    format!("truncated to {cut} of {len} bytes"),
                )
            }
            48..=57 => {
                let at = self.rng.index(len);
                let bit = self.rng.below(8);
                let mut b = base.to_vec();
                b[at] ^= 1 << bit;
                bad(b, format!("bit {bit} of byte {at} of {len} flipped"))
            }
            58..=62 => {
                // a burst of at most 32 bits: CRC-32 detects every one
                let width = 1 + self.rng.index(4);
                let at = self.rng.index(len - width + 1);
                let mut b = base.to_vec();
                b[at] ^= 0x80 | self.rng.next_u64() as u8;
                for x in &mut b[at + 1..at + width] {
                    *x ^= self.rng.next_u64() as u8;
                }
                bad(b, format!("{width}-byte burst at {at} of {len}"))
            }
            63..=67 => {
                let extra = 1 + self.rng.index(16);
                let mut b = base.to_vec();
                b.extend((0..extra).map(|_| self.rng.next_u64() as u8));
                bad(b, format!("{extra} bytes appended"))
            }
            68..=72 if !self.cfg.foreign_blobs.is_empty() => {
                let i = self.rng.index(self.cfg.foreign_blobs.len());
                let foreign = self.cfg.foreign_blobs[i].clone();
                if self.rng.chance(50) {
                    bad(foreign, "another FMU's blob".into())
                } else {
                    // the other FMU's payload in a frame with this FMU's GUID
                    let their = payload_of(&foreign).unwrap_or(&foreign).to_vec();
                    bad(
                        frame(&their),
                        "another FMU's payload in this FMU's frame".into(),
                    )
                }
            }
            68..=87 => self.forged(&base, &payload),
            88..=92 => {
                let n = self.rng.index(2 * payload.len() + 1);
                let random: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
                bad(
                    frame(&random),
                    format!("random payload of {n} bytes, valid CRC"),
                )
            }
            93..=96 => {
                let n = self.rng.index(256);
                let mut junk: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
                if self.rng.chance(50) {
                    let mut b = fmu_state::MAGIC.to_vec();
                    b.append(&mut junk);
                    junk = b;
                }
                bad(junk, format!("{n} junk bytes"))
            }
            _ => {
                let (size, null) = match self.rng.below(3) {
                    0 => (0, true),
                    1 => (len, true),
                    _ => (self.rng.pick(&ABSURD_SIZES), false),
                };
                BlobArg {
                    bytes: base[..16].to_vec(),
                    size,
                    null,
                    valid: None,
                    what: format!(
                        "{} with size {size}",
                        if null { "NULL" } else { "a 16-byte buffer" }
                    ),
                }
            }
        }
    }

    /// Frames with a valid checksum but a field that must be refused.
    fn forged(&mut self, base: &[u8], payload: &[u8]) -> BlobArg {
        let guid = self.guid.clone();
        let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
        let length_at = 14 + guid.len();
        let edit_header = |at: usize, bytes: &[u8]| {
            let mut b = base.to_vec();
            b[at..at + bytes.len()].copy_from_slice(bytes);
            recrc(b)
        };
        let edit_payload = |at: usize, bytes: &[u8]| {
            let mut p = payload.to_vec();
            p[at..at + bytes.len()].copy_from_slice(bytes);
            frame(&p)
        };
        let (bytes, what): (Vec<u8>, String) = match self.rng.below(16) {
            0 => {
                let v = self.rng.pick(&[0u16, 2, 0x100, u16::MAX]);
                (
                    edit_header(8, &v.to_le_bytes()),
                    format!("frame format version {v}"),
                )
            }
            1 => {
                let v = self.rng.pick(&[
                    0u16,
                    M::STATE_VERSION.wrapping_sub(1),
                    M::STATE_VERSION.wrapping_add(1),
                    u16::MAX,
                ]);
                (
                    fmu_state::frame(&guid, v, payload),
                    format!("model state version {v} (this FMU: {})", M::STATE_VERSION),
                )
            }
            2 => {
                let real = payload.len() as u64;
                let v = self.rng.pick(&[
                    u64::MAX,
                    u64::MAX / 2,
                    1 << 63,
                    fmu_state::MAX_PAYLOAD + 1,
                    real + 1,
                    real.wrapping_sub(1),
                    0,
                ]);
                (
                    edit_header(length_at, &v.to_le_bytes()),
                    format!("payload length field {v}"),
                )
            }
            3 => {
                let v = self.rng.pick(&[0u16, 1, u16::MAX, guid.len() as u16 + 1]);
                (
                    edit_header(12, &v.to_le_bytes()),
                    format!("GUID length field {v}"),
                )
            }
            4 => (edit_header(0, b"FMI2STAX"), "wrong magic".into()),
            5 => {
                let cut = 1 + self.rng.index(8.min(payload.len()));
                (
                    frame(&payload[..payload.len() - cut]),
                    format!("payload {cut} bytes short"),
                )
            }
            6 => {
                let mut p = payload.to_vec();
                let extra = 1 + self.rng.index(8);
                p.extend((0..extra).map(|_| self.rng.next_u64() as u8));
                (frame(&p), format!("payload {extra} bytes long"))
            }
            7 => {
                let code = self.rng.pick(&[0u8, 3, 5, 32, 64, 128, 255]);
                (
                    edit_payload(CORE_MACHINE, &[code]),
                    format!("machine state code {code}"),
                )
            }
            8 => {
                let x = self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
                (
                    edit_payload(CORE_START, &x.to_le_bytes()),
                    format!("start time {x}"),
                )
            }
            9 => (edit_payload(CORE_HAS_STOP, &[2]), "stop-time flag 2".into()),
            10 => (
                edit_payload(CORE_TERMINATED, &[2 + self.rng.below(254) as u8]),
                "terminated flag > 1".into(),
            ),
            11 => {
                let mut p = payload.to_vec();
                p[CORE_HAS_STOP] = 1;
                let start = f64::from_le_bytes(p[CORE_START..CORE_START + 8].try_into().unwrap());
                let stop = if self.rng.chance(50) {
                    f64::NAN
                } else {
                    start - start.abs().max(1.0)
                };
                p[CORE_STOP..CORE_STOP + 8].copy_from_slice(&stop.to_le_bytes());
                (
                    frame(&p),
                    format!("stop time {stop} with start time {start}"),
                )
            }
            12 => (
                edit_payload(
                    CORE_ELAPSED,
                    &self.rng.pick(&[u64::MAX, MAX_ELAPSED_NS + 1]).to_le_bytes(),
                ),
                "elapsed time beyond the largest FMU time".into(),
            ),
            13 => {
                let mut other = guid.clone().into_bytes();
                other[1] = if other[1] == b'0' { b'1' } else { b'0' };
                (
                    fmu_state::frame(
                        std::str::from_utf8(&other).unwrap(),
                        M::STATE_VERSION,
                        payload,
                    ),
                    "another GUID of the same length".into(),
                )
            }
            14 => match M::VARIABLES.iter().find(|v| v.is_settable()) {
                Some(v) if v.var_type() == VarType::Real => (
                    edit_payload(CORE_FIRST_VARIABLE, &f64::NAN.to_le_bytes()),
                    format!("{} = NaN", v.name),
                ),
                _ => (
                    edit_payload(CORE_MACHINE, &[0]),
                    "machine state code 0".into(),
                ),
            },
            _ => {
                let n = payload.len();
                let random: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
                (
                    frame(&random),
                    format!("random payload of the right length ({n} bytes)"),
                )
            }
        };
        BlobArg {
            size: bytes.len(),
            bytes,
            null: false,
            valid: None,
            what: format!("{what} (valid CRC)"),
        }
    }

    fn deserialize(&mut self) -> bool {
        let ptr = self.gen_ptr();
        let existing = if self.rng.chance(50) {
            0
        } else {
            self.gen_handle()
        };
        if self.live.len() >= 24 {
            let (h, _) = self.live[self.rng.index(self.live.len())];
            self.free_fmu_state_with(Ptr::Valid, h);
        }
        let blob = self.gen_blob();
        let edited = blob.what.contains("edited");
        let restored = self.deserialize_with(ptr, existing, blob);
        // Restore an accepted edited state at once now and then: the only
        // way into StepFailed, and into Terminated through a blob.
        if let Some(handle) = restored {
            if edited
                && !self.quiet
                && self.rng.chance(50)
                && allowed(F::SetFMUstate, self.sh.machine)
            {
                self.set_fmu_state_with(handle, Expect::OK);
            }
        }
        true
    }

    fn deserialize_with(&mut self, ptr: Ptr, existing: usize, blob: BlobArg) -> Option<usize> {
        let m = self.sh.machine;
        let exp = if ptr != Ptr::Valid {
            Expect::error("FMUstate pointer is NULL")
        } else if (blob.null && blob.size > 0) || too_long(blob.size, 1) {
            Expect::error("serializedState is NULL")
        } else if !allowed(F::DeSerializeFMUstate, m) {
            Expect::illegal(m)
        } else if blob.valid.is_none() {
            Expect::error("rejected a")
        } else {
            Expect::OK
        };
        let mut slot: [FmuState; 2] = [existing as FmuState; 2];
        let mis = slot.as_mut_ptr() as *mut u8;
        let p = arg(ptr, slot.as_mut_ptr(), mis);
        let bytes = if blob.null {
            null()
        } else {
            blob.bytes.as_ptr() as *const c_char
        };
        let c = self.c();
        // SAFETY: NULL, or `bytes.len()` readable bytes with size <= len, or an
        // absurd size (refused unread); the state pointer is NULL, misaligned
        // (refused) or writable.
        let code = unsafe { (self.api().deserialize_fmu_state)(c, bytes, blob.size, p) };
        let what = &blob.what;
        let describe = || {
            format!(
                "fmi2DeSerializeFMUstate({what}, size = {}, state = {ptr:?} -> {existing:#x}) in state {}",
                blob.size,
                m.name()
            )
        };
        let got = self.finish(F::DeSerializeFMUstate, &exp, code, &describe)?;
        self.adopt_handle(
            F::DeSerializeFMUstate,
            got,
            existing,
            slot[0] as usize,
            &describe,
            |_| {
                let mut snap = blob.valid.clone().expect("predicted");
                if snap.blob.is_none() {
                    snap.blob = Some(Rc::new(blob.bytes.clone()));
                }
                snap
            },
        )
    }

    /// Take a state (sometimes through serialize + deserialize) and restore
    /// it at once: a no-op for the trajectory, allowed in quiet mode.
    fn checkpoint_restore(&mut self) -> bool {
        if !allowed(F::GetFMUstate, self.sh.machine) {
            return false;
        }
        let Some(first) = self.get_fmu_state_with(Ptr::Valid, 0) else {
            return true;
        };
        let mut target = first;
        let mut second = None;
        if self.rng.chance(50) {
            let Some(n) = self.serialized_size_with(Ptr::Valid, first) else {
                return true;
            };
            let Some(blob) = self.serialize_with(first, n, false, Some(n)) else {
                return true;
            };
            let i = self.is_live(first).expect("just taken");
            let arg = BlobArg {
                bytes: blob.to_vec(),
                size: blob.len(),
                null: false,
                valid: Some(self.live[i].1.clone()),
                what: "the blob just serialized".into(),
            };
            match self.deserialize_with(Ptr::Valid, 0, arg) {
                Some(h) => {
                    second = Some(h);
                    target = h;
                }
                None => return true,
            }
        }
        if !self.set_fmu_state_with(target, Expect::OK) {
            return true;
        }
        self.free_fmu_state_with(Ptr::Valid, first);
        if let Some(h) = second {
            if !self.broken {
                self.free_fmu_state_with(Ptr::Valid, h);
            }
        }
        true
    }

    // ---- status queries, logging, unsupported functions ----------------------------

    fn status_query(&mut self) -> bool {
        let kind = if self.rng.chance(80) {
            self.rng.pick(&STATUS_KINDS)
        } else {
            self.rng.next_u64() as c_int
        };
        let ptr = self.gen_ptr();
        let m = self.sh.machine;
        let f = self.rng.pick(&[
            F::GetStatus,
            F::GetRealStatus,
            F::GetIntegerStatus,
            F::GetBooleanStatus,
            F::GetStringStatus,
        ]);
        let writes = matches!(f, F::GetRealStatus | F::GetBooleanStatus);
        let exp = if writes && ptr != Ptr::Valid {
            Expect::error("value pointer is NULL")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else if (f == F::GetRealStatus && kind == status_kind::LAST_SUCCESSFUL_TIME)
            || (f == F::GetBooleanStatus && kind == status_kind::TERMINATED)
        {
            Expect::OK
        } else {
            Expect::discard("not available")
        };
        let mut buffer = [SENTINEL_F64; 2];
        let mis = buffer.as_mut_ptr() as *mut u8;
        let api = self.api();
        let c = self.c();
        let p = arg(ptr, buffer.as_mut_ptr(), mis);
        // SAFETY: NULL, misaligned (refused, or never written by the
        // functions that ignore it) or a writable 16-byte buffer.
        let code = unsafe {
            match f {
                F::GetStatus => (api.get_status)(c, kind, p as *mut c_int),
                F::GetRealStatus => (api.get_real_status)(c, kind, p as *mut f64),
                F::GetIntegerStatus => (api.get_integer_status)(c, kind, p as *mut c_int),
                F::GetBooleanStatus => (api.get_boolean_status)(c, kind, p as *mut c_int),
                _ => (api.get_string_status)(c, kind, p as *mut *const c_char),
            }
        };
        let describe = || {
            format!(
                "{}(kind = {kind}, value = {ptr:?}) in state {}",
                f.name(),
                m.name()
            )
        };
        let Some(got) = self.finish(f, &exp, code, &describe) else {
            return true;
        };
        let problem = match (got, f) {
            (Status::Ok, F::GetRealStatus) if buffer[0] != self.sh.time().to_bits() => {
                Some(format!(
                    "fmi2LastSuccessfulTime = {:e}, but the FMU time is {:e}",
                    f64::from_bits(buffer[0]),
                    self.sh.time()
                ))
            }
            (Status::Ok, F::GetBooleanStatus) => {
                let flag = buffer[0] as u32 as c_int;
                let rest = buffer[0] >> 32;
                (flag != self.sh.terminated as c_int || rest != SENTINEL_F64 >> 32).then(|| {
                    format!(
                        "fmi2Terminated = {flag}, expected {}",
                        self.sh.terminated as c_int
                    )
                })
            }
            (Status::Ok, _) => None,
            _ => (buffer[0] != SENTINEL_F64).then(|| "a refused call wrote its value".to_string()),
        };
        if let Some(problem) = problem {
            self.effect_violation(f, problem, describe());
        }
        true
    }

    fn set_debug_logging(&mut self) -> bool {
        const KNOWN: [&CStr; 4] = [
            c"logEvents",
            c"logStatusWarning",
            c"logStatusError",
            c"logAll",
        ];
        const UNKNOWN: [&CStr; 5] = [c"logNope", c"", c"LOGALL", c"logAll ", c"logEvents%s"];
        const NOT_UTF8: &CStr = c"log\xff\xfe";
        let on = self.rng.pick(&[0, 1, 1, -1, 2]);
        let roll = self.rng.below(100);
        let (n, count) = match roll {
            0..=29 => (0, 0),
            30..=94 => {
                let n = 1 + self.rng.index(3);
                (n, n)
            }
            _ => (self.rng.pick(&ABSURD_COUNTS), 1),
        };
        let ptr = self.gen_ptr();
        let mut names: Vec<*const c_char> = Vec::with_capacity(count);
        let mut known: Vec<usize> = Vec::new();
        let mut bad_element = false;
        let mut unknown = false;
        for _ in 0..count {
            match self.rng.below(100) {
                0..=69 => {
                    let i = self.rng.index(4);
                    known.push(i);
                    names.push(KNOWN[i].as_ptr());
                }
                70..=84 => {
                    unknown = true;
                    names.push(self.rng.pick(&UNKNOWN).as_ptr());
                }
                85..=91 => {
                    bad_element = true;
                    names.push(null());
                }
                _ => {
                    bad_element = true;
                    names.push(NOT_UTF8.as_ptr());
                }
            }
        }
        let m = self.sh.machine;
        let exp = if arrays_refused(n, &[ptr], &[8]) {
            Expect::error("categories array is NULL or invalid")
        } else if n > 0 && bad_element {
            Expect::error("a category name is NULL or not UTF-8")
        } else if n > 0 && unknown {
            Expect::error("unknown log category")
        } else {
            Expect::OK
        };
        let mut scratch = [0u64; 8];
        let mis = scratch.as_mut_ptr() as *mut u8;
        let p = arg(ptr, names.as_mut_ptr(), mis) as *const *const c_char;
        let c = self.c();
        // SAFETY: NULL, misaligned (refused) or an array of n string pointers
        // (NULL or NUL-terminated); absurd n is refused unread.
        let code = unsafe { (self.api().set_debug_logging)(c, on, n, p) };
        let shown: Vec<String> = names
            .iter()
            .map(|&p| {
                if p.is_null() {
                    "NULL".to_string()
                } else {
                    // SAFETY: our own NUL-terminated literals.
                    format!("{:?}", unsafe { CStr::from_ptr(p) })
                }
            })
            .collect();
        let describe = || {
            format!(
                "fmi2SetDebugLogging(loggingOn = {on}, n = {n}, {shown:?} ({ptr:?})) in state {}",
                m.name()
            )
        };
        if self.finish(F::SetDebugLogging, &exp, code, &describe) == Some(Status::Ok) {
            if n == 0 {
                self.log_enabled = [on != 0; 4];
            } else {
                for i in known {
                    self.log_enabled[i] = on != 0;
                }
            }
        }
        true
    }

    fn unsupported(&mut self) -> bool {
        let f = self.rng.pick(&[
            F::GetDirectionalDerivative,
            F::SetRealInputDerivatives,
            F::GetRealOutputDerivatives,
            F::CancelStep,
        ]);
        let m = self.sh.machine;
        let exp = if allowed(f, m) {
            Expect::error("not supported")
        } else {
            Expect::illegal(m)
        };
        let n = self.rng.index(4);
        let nulls = self.rng.chance(20);
        let mut vrs: Vec<u32> = (0..n).map(|_| self.some_vr(VarType::Real, false)).collect();
        let orders: Vec<c_int> = (0..n).map(|_| self.rng.pick(&SPECIAL_I32)).collect();
        let inputs: Vec<f64> = (0..n).map(|_| self.any_f64()).collect();
        let mut out = vec![f64::from_bits(SENTINEL_F64); n];
        let (vp, op, ip, outp) = if nulls {
            (null(), null(), null(), null_mut())
        } else {
            (
                vrs.as_mut_ptr() as *const u32,
                orders.as_ptr(),
                inputs.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        let api = self.api();
        let c = self.c();
        // SAFETY: NULL or arrays of n elements (the FMU reads none of them).
        let code = unsafe {
            match f {
                F::GetDirectionalDerivative => {
                    (api.get_directional_derivative)(c, vp, n, vp, n, ip, outp)
                }
                F::SetRealInputDerivatives => (api.set_real_input_derivatives)(c, vp, n, op, ip),
                F::GetRealOutputDerivatives => {
                    (api.get_real_output_derivatives)(c, vp, n, op, outp)
                }
                _ => (api.cancel_step)(c),
            }
        };
        let describe = || {
            format!(
                "{}(n = {n}, NULL arrays: {nulls}) in state {}",
                f.name(),
                m.name()
            )
        };
        if self.finish(f, &exp, code, &describe).is_some()
            && out.iter().any(|x| x.to_bits() != SENTINEL_F64)
        {
            self.effect_violation(
                f,
                "an unsupported function wrote its output".into(),
                describe(),
            );
        }
        true
    }

    // ---- calls without a (valid) component ---------------------------------------

    fn null_component(&mut self) -> bool {
        let f = self.rng.pick(&COMPONENT_FUNCTIONS);
        let c: Component = null_mut();
        let api = self.api();
        let mut vrs = [self.some_vr(VarType::Real, false)];
        let mut reals = [0.5f64];
        let mut ints = [1 as c_int];
        let mut state: FmuState = null_mut();
        let mut size = 0usize;
        let mut bytes = [0u8; 64];
        let mut strings = [null::<c_char>()];
        let names = [c"logAll".as_ptr()];
        let vp = vrs.as_mut_ptr() as *const u32;
        let bp = bytes.as_mut_ptr() as *mut c_char;
        // SAFETY: a NULL component and valid one-element arrays and buffers.
        let code = unsafe {
            match f {
                F::SetDebugLogging => (api.set_debug_logging)(c, 1, 1, names.as_ptr()),
                F::FreeInstance => {
                    (api.free_instance)(c);
                    Status::Ok as c_int
                }
                F::SetupExperiment => (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
                F::EnterInitializationMode => (api.enter_initialization_mode)(c),
                F::ExitInitializationMode => (api.exit_initialization_mode)(c),
                F::Terminate => (api.terminate)(c),
                F::Reset => (api.reset)(c),
                F::GetReal => (api.get_real)(c, vp, 1, reals.as_mut_ptr()),
                F::GetInteger => (api.get_integer)(c, vp, 1, ints.as_mut_ptr()),
                F::GetBoolean => (api.get_boolean)(c, vp, 1, ints.as_mut_ptr()),
                F::GetString => (api.get_string)(c, vp, 1, strings.as_mut_ptr()),
                F::SetReal => (api.set_real)(c, vp, 1, reals.as_ptr()),
                F::SetInteger => (api.set_integer)(c, vp, 1, ints.as_ptr()),
                F::SetBoolean => (api.set_boolean)(c, vp, 1, ints.as_ptr()),
                F::SetString => (api.set_string)(c, vp, 1, strings.as_ptr()),
                F::GetFMUstate => (api.get_fmu_state)(c, &mut state),
                F::SetFMUstate => (api.set_fmu_state)(c, state),
                F::FreeFMUstate => (api.free_fmu_state)(c, &mut state),
                F::SerializedFMUstateSize => (api.serialized_fmu_state_size)(c, state, &mut size),
                F::SerializeFMUstate => (api.serialize_fmu_state)(c, state, bp, bytes.len()),
                F::DeSerializeFMUstate => {
                    (api.deserialize_fmu_state)(c, bp, bytes.len(), &mut state)
                }
                F::GetDirectionalDerivative => (api.get_directional_derivative)(
                    c,
                    vp,
                    1,
                    vp,
                    1,
                    reals.as_ptr(),
                    reals.as_mut_ptr(),
                ),
                F::SetRealInputDerivatives => {
                    (api.set_real_input_derivatives)(c, vp, 1, ints.as_ptr(), reals.as_ptr())
                }
                F::GetRealOutputDerivatives => {
                    (api.get_real_output_derivatives)(c, vp, 1, ints.as_ptr(), reals.as_mut_ptr())
                }
                F::DoStep => (api.do_step)(c, 0.0, 0.01, 1),
                F::CancelStep => (api.cancel_step)(c),
                F::GetStatus => (api.get_status)(c, 0, ints.as_mut_ptr()),
                F::GetRealStatus => (api.get_real_status)(c, 2, reals.as_mut_ptr()),
                F::GetIntegerStatus => (api.get_integer_status)(c, 0, ints.as_mut_ptr()),
                F::GetBooleanStatus => (api.get_boolean_status)(c, 3, ints.as_mut_ptr()),
                _ => (api.get_string_status)(c, 0, strings.as_mut_ptr()),
            }
        };
        let exp = Expect::silent(if f == F::FreeInstance {
            Status::Ok
        } else {
            Status::Error
        });
        let describe = || format!("{}(NULL component, ...)", f.name());
        if self.finish(f, &exp, code, &describe).is_some()
            && (reals[0] != 0.5
                || ints[0] != 1
                || !state.is_null()
                || size != 0
                || bytes != [0; 64])
        {
            self.effect_violation(
                f,
                "wrote an output with a NULL component".into(),
                describe(),
            );
        }
        true
    }

    /// fmi2Instantiate with bad arguments (NULL instance), and with the
    /// tolerated ones (NULL resource location, NULL callbacks, no logger).
    fn instantiate_variants(&mut self) -> bool {
        let records: Box<Mutex<Vec<LogRecord>>> = Box::default();
        let callbacks = loader::recording_callbacks(&records);
        let no_logger = CallbackFunctions {
            logger: None,
            ..callbacks
        };
        let guid = CString::new(self.guid.clone()).unwrap();
        let wrong_guid = match self.rng.below(3) {
            0 => c"".to_owned(),
            1 => c"{00000000-0000-0000-0000-000000000000}".to_owned(),
            _ => {
                let mut g = self.guid.clone().into_bytes();
                g[1] = if g[1] == b'0' { b'1' } else { b'0' };
                CString::new(g).unwrap()
            }
        };
        let name = c"variant %d";
        let resources = c"file:///nonexistent";
        let variant = self.rng.below(8);
        let fmu_type = if variant == 2 {
            self.rng.pick(&[0, 2, -1, c_int::MIN, c_int::MAX])
        } else {
            crate::types::FMI2_CO_SIMULATION
        };
        let (n, g, r, cb): (
            *const c_char,
            *const c_char,
            *const c_char,
            *const CallbackFunctions,
        ) = match variant {
            0 => (
                name.as_ptr(),
                wrong_guid.as_ptr(),
                resources.as_ptr(),
                &callbacks,
            ),
            1 => (name.as_ptr(), null(), resources.as_ptr(), &callbacks),
            2 => (name.as_ptr(), guid.as_ptr(), resources.as_ptr(), &callbacks),
            3 => (null(), guid.as_ptr(), resources.as_ptr(), &callbacks),
            4 => (name.as_ptr(), wrong_guid.as_ptr(), null(), null()),
            5 => (name.as_ptr(), null(), resources.as_ptr(), &no_logger),
            6 => (name.as_ptr(), guid.as_ptr(), null(), &callbacks),
            _ => (name.as_ptr(), guid.as_ptr(), resources.as_ptr(), null()),
        };
        let (needle, ok): (&str, bool) = match variant {
            0 | 1 => ("fmuGUID", false),
            2 => ("fmuType", false),
            3 => ("instanceName is NULL", false),
            4 | 5 => ("", false),
            _ => ("", true),
        };
        let visible = self.rng.pick(&[0, 1, -1]);
        let logging_on = self.rng.pick(&[0, 1, 2]);
        let api = self.api();
        // SAFETY: NUL-terminated strings or NULL; callbacks NULL or valid for the call.
        let component = unsafe { (api.instantiate)(n, fmu_type, g, r, cb, visible, logging_on) };
        self.report.calls += 1;
        self.report.status_counts[F::Instantiate as usize].1[if ok { 0 } else { 3 }] += 1;
        let log = records.lock().unwrap().clone();
        let describe = format!(
            "fmi2Instantiate variant {variant} (fmuType {fmu_type}, visible {visible}, loggingOn {logging_on})"
        );
        if component.is_null() == ok {
            self.violation(
                F::Instantiate,
                &format!("returned {}", if ok { "NULL" } else { "an instance" }),
                describe.clone(),
                &log,
            );
            self.broken = false; // the fuzzed instance is unaffected
        } else if !ok && std::ptr::eq(cb, &callbacks) {
            let line = log.iter().any(|l| {
                l.status == Status::Error as c_int
                    && l.category == "logStatusError"
                    && l.message.starts_with("fmi2Instantiate:")
                    && l.message.contains(needle)
            });
            if !line {
                self.violation(
                    F::Instantiate,
                    "no matching log line",
                    describe.clone(),
                    &log,
                );
                self.broken = false;
            }
        }
        if !component.is_null() {
            // SAFETY: a live instance from fmi2Instantiate; freed once.
            unsafe {
                let step = (api.do_step)(component, 0.0, 0.01, 1);
                let reset = (api.reset)(component);
                (api.free_instance)(component);
                self.report.calls += 3;
                self.report.status_counts[F::DoStep as usize].1[3] += (step == 3) as u64;
                self.report.status_counts[F::Reset as usize].1[0] += (reset == 0) as u64;
                self.report.status_counts[F::FreeInstance as usize].1[0] += 1;
                if step != Status::Error as c_int || reset != Status::Ok as c_int {
                    self.violation(
                        F::Instantiate,
                        &format!(
                            "the tolerated instance answered fmi2DoStep {step}, fmi2Reset {reset}"
                        ),
                        describe,
                        &log,
                    );
                    self.broken = false;
                }
            }
        }
        true
    }

    fn version(&mut self) -> bool {
        let api = self.api();
        // SAFETY: both return static NUL-terminated strings.
        let (v, p) = unsafe {
            (
                CStr::from_ptr((api.get_version)()).to_owned(),
                CStr::from_ptr((api.get_types_platform)()).to_owned(),
            )
        };
        self.report.calls += 2;
        self.report.status_counts[F::GetVersion as usize].1[0] += 1;
        self.report.status_counts[F::GetTypesPlatform as usize].1[0] += 1;
        if v.as_c_str() != c"2.0" || p.as_c_str() != c"default" {
            self.violation(
                F::GetVersion,
                &format!("version {v:?}, platform {p:?}"),
                String::new(),
                &[],
            );
            self.broken = false;
        }
        true
    }

    // ---- reference episodes ----------------------------------------------------

    /// Between two legal calls: up to three calls predicted to be rejected or
    /// read-only (or a checkpoint/restore round trip).
    fn inject(&mut self) {
        let n = self.rng.below(4);
        self.quiet = true;
        for _ in 0..n {
            for _ in 0..20 {
                if self.broken || self.random_call() {
                    break;
                }
            }
        }
        self.quiet = false;
    }

    /// A legal call that must return fmi2OK.
    fn legal(&mut self, f: F, what: &str, call: impl FnOnce(&Api, Component) -> c_int) -> bool {
        let code = call(self.api(), self.c());
        let m = self.sh.machine;
        let describe = || format!("{what} (legal reference sequence) in state {}", m.name());
        self.finish(f, &Expect::OK, code, &describe) == Some(Status::Ok)
    }

    /// The next call of the reference sequence, `legal`, after [`inject`]ed
    /// ones: whether the episode goes on.
    ///
    /// [`inject`]: Self::inject
    fn injected_then_legal(
        &mut self,
        f: F,
        what: &str,
        call: impl FnOnce(&Api, Component) -> c_int,
    ) -> bool {
        self.inject();
        !self.broken && self.legal(f, what, call)
    }

    /// The outputs now, as bits (legal getters).
    fn observe(&mut self) -> Option<Vec<u64>> {
        let reals = self.t.real_outputs.clone();
        let ints = self.t.integer_outputs.clone();
        let mut r = vec![0.0f64; reals.len()];
        let mut i = vec![0 as c_int; ints.len()];
        let ok = self.legal(F::GetReal, "fmi2GetReal(outputs)", |api, c| unsafe {
            // SAFETY: arrays of nvr elements.
            (api.get_real)(c, reals.as_ptr(), reals.len(), r.as_mut_ptr())
        }) && self.legal(F::GetInteger, "fmi2GetInteger(outputs)", |api, c| unsafe {
            // SAFETY: arrays of nvr elements.
            (api.get_integer)(c, ints.as_ptr(), ints.len(), i.as_mut_ptr())
        });
        ok.then(|| {
            r.iter()
                .map(|x| x.to_bits())
                .chain(i.iter().map(|&x| x as u32 as u64))
                .collect()
        })
    }

    /// Reset, set up, initialize and step with fixed inputs, with rejected and
    /// read-only calls in between: the outputs must equal `reference`.
    fn episode(&mut self, reference: &[Vec<u64>]) {
        self.report.reference_episodes += 1;
        let episode = self.report.reference_episodes;
        let h = M::DEFAULT_EXPERIMENT.step_size;
        let drive = M::VARIABLES[self.t.drive].value_reference;
        if !self.injected_then_legal(F::Reset, "fmi2Reset", |api, c| unsafe { (api.reset)(c) }) {
            return;
        }
        self.sh = Self::fresh_snap(&self.t);
        if !self.injected_then_legal(
            F::SetupExperiment,
            "fmi2SetupExperiment(0, no stop time)",
            |api, c| unsafe { (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0) },
        ) {
            return;
        }
        if !self.injected_then_legal(
            F::EnterInitializationMode,
            "fmi2EnterInitializationMode",
            |api, c| unsafe { (api.enter_initialization_mode)(c) },
        ) {
            return;
        }
        self.sh.machine = MachineState::InitializationMode;
        if !self.injected_then_legal(
            F::ExitInitializationMode,
            "fmi2ExitInitializationMode",
            |api, c| unsafe { (api.exit_initialization_mode)(c) },
        ) {
            return;
        }
        self.sh.machine = MachineState::StepComplete;
        self.sh.initialized = true;
        for (k, expected) in reference.iter().enumerate() {
            let k = k as u64;
            let value = drive_value(k);
            if !self.injected_then_legal(F::SetReal, "fmi2SetReal(drive input)", |api, c| unsafe {
                (api.set_real)(c, &drive, 1, &value)
            }) {
                return;
            }
            self.sh.values[self.t.drive] = value.to_bits();
            if !self.injected_then_legal(F::DoStep, "fmi2DoStep", |api, c| unsafe {
                (api.do_step)(c, k as f64 * h, h, 1)
            }) {
                return;
            }
            self.sh.elapsed_ns += (h * NS_PER_S).round() as u64;
            self.inject();
            if self.broken {
                return;
            }
            let Some(row) = self.observe() else { return };
            if let Some(col) = (0..row.len()).find(|&i| row[i] != expected[i]) {
                let vr = self
                    .t
                    .real_outputs
                    .iter()
                    .chain(&self.t.integer_outputs)
                    .nth(col)
                    .copied();
                self.violation(
                    F::DoStep,
                    &format!(
                        "reference episode {episode}: after step {k}, output vr {vr:?} is {:#x}, the \
                         clean run has {:#x}: a rejected or read-only call changed the trajectory",
                        row[col], expected[col]
                    ),
                    "reference sequence with interleaved rejected calls".into(),
                    &[],
                );
                return;
            }
        }
    }
}

/// The drive input of the reference sequence at step `k` (compared only
/// within one process: the platform sin is fine here).
#[allow(clippy::disallowed_methods)]
fn drive_value(k: u64) -> f64 {
    0.1 + 0.08 * (0.05 * k as f64).sin()
}

/// The payload of a frame, located through its own GUID length field.
fn payload_of(blob: &[u8]) -> Option<&[u8]> {
    if blob.len() < 26 {
        return None;
    }
    let start = 22 + u16::from_le_bytes([blob[12], blob[13]]) as usize;
    (start <= blob.len() - 4).then(|| &blob[start..blob.len() - 4])
}

/// The reference: a clean instance running the legal sequence.
fn clean_run<M: Model>(lib: &Library, t: &Table, steps: u64) -> Vec<Vec<u64>> {
    let s = Slave::instantiate(lib, "clean", M::GUID, false)
        .unwrap_or_else(|log| panic!("fmi2Instantiate: {log:?}"));
    assert_eq!(s.initialize(), Status::Ok, "{:?}", s.take_log());
    let h = M::DEFAULT_EXPERIMENT.step_size;
    let drive = M::VARIABLES[t.drive].value_reference;
    let mut rows = Vec::new();
    for k in 0..steps {
        let value = drive_value(k);
        assert_eq!(s.set_real(&[drive], &[value]), Status::Ok);
        assert_eq!(s.do_step(k as f64 * h, h), Status::Ok, "{:?}", s.take_log());
        let (a, r) = s.get_real(&t.real_outputs);
        let (b, i) = s.get_integer(&t.integer_outputs);
        assert!(a == Status::Ok && b == Status::Ok);
        rows.push(
            r.iter()
                .map(|x| x.to_bits())
                .chain(i.iter().map(|&x| x as u32 as u64))
                .collect(),
        );
    }
    let moving = rows.iter().any(|r| r != &rows[0]);
    assert!(
        moving,
        "the reference trajectory of {} is trivial",
        M::MODEL_IDENTIFIER
    );
    rows
}

/// Fuzz the FMU binary at `library` (a build of model `M`): see the module
/// documentation. Panics only if the binary cannot be loaded or the clean
/// reference run fails; everything else is reported.
pub fn fuzz<M: Model>(library: &Path, cfg: &FuzzConfig) -> FuzzReport {
    let began = Instant::now();
    let lib = Library::load(library).unwrap_or_else(|e| panic!("cannot load the FMU binary: {e}"));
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
