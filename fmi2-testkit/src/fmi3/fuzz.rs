//! Property-based fuzzing of the FMI 3.0 interface of a built FMU binary.
//!
//! [`fuzz3`] makes a seeded, deterministic stream of random calls to all 75
//! `fmi3*` functions, in every state, with the classes of bad input of the
//! FMI 2.0 fuzzer ([`crate::fuzz`]): NULL instances and arrays (with
//! `n > 0` and `n = 0`), random reference lists (unknown, of another type,
//! array element references that FMI 3.0 does not have, repeated) with
//! `nValues` right and wrong, every class of double (NaN, infinities,
//! signed zeros, subnormals, `MAX`, 1e300) and of integer (Int64 outside
//! Int32, unknown enumeration codes), bad step sizes and communication
//! points, `stopTime`, bad FMU-state handles (values only: the FMU compares
//! handles, never dereferences them), truncated, bit-flipped, random and
//! foreign state blobs, serialization buffers too small, bad instantiation
//! arguments, and the functions of capabilities the FMUs do not have.
//!
//! # The oracle
//!
//! A shadow of the instance (state, FMU time in whole nanoseconds from the
//! start time, stop time, live FMU-state handles with the shadow each
//! holds) predicts the status of each call where the contract fixes it
//! exactly (illegal state, NULL instance or arrays, `nValues` that is not
//! the element total, unknown or wrongly typed reference, non-finite
//! Float64, Int64 outside Int32, bad step arguments, unsupported function,
//! foreign handles and blobs) and a set of documented statuses elsewhere.
//! For every call it checks: the status is predicted or documented; an
//! `fmi3Error` comes with a line that starts with the function's name (and
//! says "illegal call sequence" when the state was wrong); no line reports
//! a caught panic; a refused call changes no value of any variable (every
//! variable is read before and after through the four getters); an
//! accepted step reports `eventHandlingNeeded = earlyReturn =
//! terminateSimulation = false` and the shadow's new time bit for bit, a
//! refused one the unchanged time; a Float64 scalar set without warning
//! reads back bit for bit.
//!
//! # Refused calls lose nothing
//!
//! Every [`FuzzConfig::episode_interval`] calls a reference episode resets
//! the fuzzed instance, initializes it and runs
//! [`FuzzConfig::reference_steps`] driven steps with random refused calls
//! between them; its outputs must equal a clean instance's bit for bit.

use super::loader::{
    load3, record_log3, status3, Api3, Inst, Instance3, Records, State3, FMI3_FUNCTIONS,
};
use super::{instantiation_token, snapshot, variables3, Type3, Var3};
use crate::blob::recrc;
use crate::conformance::{observe, run, Interface, Row};
use crate::fuzz::FuzzConfig;
use crate::loader::LogRecord;
use crate::rng::Rng;
use fmi2::variables::Causality;
use fmi2::{Model, Status};
use std::collections::BTreeMap;
use std::ffi::{c_char, c_void, CString};
use std::fmt;
use std::path::Path;
use std::ptr::{null, null_mut};
use std::time::{Duration, Instant};

/// The states of the FMI 3.0 co-simulation machine without event mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
    Error,
}

const STATES: [State; 5] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepMode,
    State::Terminated,
    State::Error,
];

/// The shadow of an instance (or of an FMU state it took).
#[derive(Clone, Copy, Debug)]
struct Shadow {
    state: State,
    start: f64,
    stop: Option<f64>,
    elapsed_ns: u64,
}

impl Shadow {
    const NEW: Shadow = Shadow {
        state: State::Instantiated,
        start: 0.0,
        stop: None,
        elapsed_ns: 0,
    };

    /// The FMU time exactly as the core computes it.
    fn time(&self) -> f64 {
        self.start + self.elapsed_ns as f64 / 1e9
    }
}

/// Where each call is legal: the contract's table (getters and
/// fmi3FreeFMUState everywhere, setters up to Step Mode, fmi3Terminate in
/// Instantiated and Step Mode, FMU-state calls outside the Error state),
/// written out independently of the runtime's table.
fn legal(function: &str, s: State) -> bool {
    use State::*;
    match function {
        "fmi3EnterInitializationMode" => s == Instantiated,
        "fmi3ExitInitializationMode" => s == InitializationMode,
        "fmi3Terminate" => matches!(s, Instantiated | StepMode),
        "fmi3DoStep" => s == StepMode,
        "fmi3SetFloat64" | "fmi3SetInt32" | "fmi3SetInt64" | "fmi3SetBoolean" => {
            matches!(s, Instantiated | InitializationMode | StepMode)
        }
        "fmi3GetFMUState"
        | "fmi3SetFMUState"
        | "fmi3SerializedFMUStateSize"
        | "fmi3SerializeFMUState"
        | "fmi3DeserializeFMUState" => s != Error,
        _ => true,
    }
}

/// The functions of capabilities the FMUs do not have: always `fmi3Error`.
const UNSUPPORTED: &[&str] = &[
    "fmi3EnterEventMode",
    "fmi3EnterStepMode",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3GetClock",
    "fmi3SetClock",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3GetOutputDerivatives",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3ActivateModelPartition",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
];

/// The typed functions for which the FMUs have no variables.
const NO_VARIABLES: &[&str] = &[
    "fmi3GetFloat32",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3SetFloat32",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetString",
    "fmi3SetBinary",
];

/// What the oracle expects of one call.
#[derive(Clone, Copy, Debug)]
enum Expect {
    /// Exactly this status; for `fmi3Error`, a line that contains the needle.
    Exactly(Status, &'static str),
    /// Any documented outcome of an accepted-looking call.
    OkOrRefused,
}

const ILLEGAL: &str = "illegal call sequence";

/// The result of a run.
#[derive(Clone, Debug)]
pub struct Fuzz3Report {
    pub model: &'static str,
    pub seed: u64,
    /// FMI calls made (the oracle's own reads not counted).
    pub calls: u64,
    pub violations: u64,
    /// The first violations, with the call and its log.
    pub messages: Vec<String>,
    pub reference_episodes: u64,
    /// Calls per function and status (`fmi3OK` .. `fmi3Fatal`).
    pub status_counts: BTreeMap<&'static str, [u64; 5]>,
    /// Calls on the fuzzed instance per shadow state.
    pub state_counts: BTreeMap<State, u64>,
    /// Refused calls whose "nothing changed" was checked.
    pub refusals_checked: u64,
    pub instances: u64,
    pub duration: Duration,
}

impl Fuzz3Report {
    /// Functions of the 75 that were never called.
    pub fn functions_not_called(&self) -> Vec<&'static str> {
        FMI3_FUNCTIONS
            .iter()
            .copied()
            .filter(|f| !self.status_counts.contains_key(f))
            .collect()
    }

    /// States in which no call was made.
    pub fn states_not_visited(&self) -> Vec<State> {
        STATES
            .iter()
            .copied()
            .filter(|s| !self.state_counts.contains_key(s))
            .collect()
    }

    /// Calls per status over all functions.
    pub fn status_totals(&self) -> [u64; 5] {
        let mut t = [0; 5];
        for c in self.status_counts.values() {
            for (a, b) in t.iter_mut().zip(c) {
                *a += b;
            }
        }
        t
    }
}

impl fmt::Display for Fuzz3Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} (FMI 3.0): seed {:#x}, {} calls, {} violations, {} reference episodes, {} \
             refusals checked unchanged, {} instances, {:.1} s ({:.2} us/call)",
            self.model,
            self.seed,
            self.calls,
            self.violations,
            self.reference_episodes,
            self.refusals_checked,
            self.instances,
            self.duration.as_secs_f64(),
            self.duration.as_secs_f64() * 1e6 / self.calls.max(1) as f64
        )?;
        writeln!(
            f,
            "  statuses (OK, Warning, Discard, Error, Fatal): {:?}",
            self.status_totals()
        )?;
        writeln!(f, "  calls per state: {:?}", self.state_counts)?;
        for m in &self.messages {
            writeln!(f, "VIOLATION: {m}")?;
        }
        Ok(())
    }
}

/// A double from the classes the FMU must survive.
fn hostile_f64(rng: &mut Rng) -> f64 {
    match rng.below(14) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => -0.0,
        4 => f64::MAX,
        5 => -f64::MAX,
        6 => 1e300,
        7 => f64::MIN_POSITIVE / 4.0,
        8 => f64::from_bits(rng.next_u64()),
        9 => f64::from_bits(0x7FF0_0000_0000_0001), // signalling NaN
        10 => -1.0,
        11 => 0.0,
        12 => 1.0,
        _ => rng.uniform(-1e6, 1e6),
    }
}

/// An integer from the classes the FMU must survive.
fn hostile_i64(rng: &mut Rng) -> i64 {
    match rng.below(8) {
        0 => i64::MIN,
        1 => i64::MAX,
        2 => i64::from(i32::MAX) + 1,
        3 => i64::from(i32::MIN) - 1,
        4 => -1,
        5 => 1 << 40,
        6 => rng.next_u64() as i64,
        _ => rng.below(12) as i64,
    }
}

struct Fuzzer<'l, M: Model> {
    lib: &'l super::loader::Library3,
    cfg: &'l FuzzConfig,
    token: CString,
    rng: Rng,
    vars: Vec<Var3>,
    iface: Interface<M>,
    s: Instance3<'l>,
    shadow: Shadow,
    /// Live handles of the fuzzed instance and the shadow each holds.
    handles: Vec<(State3, Shadow)>,
    /// Handles freed (or of replaced instances): must be refused.
    stale: Vec<State3>,
    /// Own serialized states and the shadow they hold.
    blobs: Vec<(Vec<u8>, Shadow)>,
    /// The diverging parameter is set: an accepted-looking step may fail.
    diverging: bool,
    report: Fuzz3Report,
}

impl<'l, M: Model> Fuzzer<'l, M> {
    fn api(&self) -> &'l Api3 {
        &self.lib.api
    }

    fn violation(&mut self, text: String) {
        self.report.violations += 1;
        if self.report.messages.len() < self.cfg.max_reported {
            self.report.messages.push(text);
        }
    }

    fn count(&mut self, function: &'static str, status: Status) {
        self.report.calls += 1;
        self.report.status_counts.entry(function).or_default()[status as usize] += 1;
    }

    /// Check one call on the fuzzed instance against `expect`; `before` is
    /// the snapshot taken before it (`None`: the call may change values).
    fn check(
        &mut self,
        function: &'static str,
        case: &str,
        expect: Expect,
        status: Status,
        log: &[LogRecord],
        before: Option<Vec<u64>>,
    ) {
        self.count(function, status);
        let describe = |log: &[LogRecord]| crate::conformance::show(log);
        // FMI 3.0 co-simulation without event mode documents OK, Warning and
        // Error only (no status query returns Discard any more).
        if matches!(status, Status::Discard | Status::Fatal) {
            self.violation(format!(
                "{function} {case}: undocumented status {status:?}{}",
                describe(log)
            ));
        }
        if let Some(line) = log
            .iter()
            .find(|r| r.message.contains("internal error") || r.message.contains("panicked"))
        {
            self.violation(format!(
                "{function} {case}: a caught panic: {}",
                line.message
            ));
        }
        match expect {
            Expect::Exactly(want, _) if want != status => {
                self.violation(format!(
                    "{function} {case} in {:?}: expected {want:?}, got {status:?}{}",
                    self.shadow.state,
                    describe(log)
                ));
            }
            Expect::Exactly(Status::Error, needle) => {
                let prefix = format!("{function}:");
                if !log.iter().any(|r| {
                    r.message.starts_with(&prefix)
                        && r.message.contains(needle)
                        && r.category == "logStatusError"
                }) {
                    self.violation(format!(
                        "{function} {case} in {:?}: fmi3Error without a logStatusError line starting \
                         with {prefix:?} containing {needle:?}{}",
                        self.shadow.state,
                        describe(log)
                    ));
                }
            }
            _ => {}
        }
        if status == Status::Error && !log.iter().any(|r| r.message.starts_with(function)) {
            self.violation(format!(
                "{function} {case}: fmi3Error not logged by the function{}",
                describe(log)
            ));
        }
        if status == Status::Error {
            if let Some(before) = before {
                self.report.refusals_checked += 1;
                let after = snapshot::<M>(&self.s);
                self.oracle_log("the read after a refused call");
                if after.as_ref() != Some(&before) {
                    self.violation(format!("{function} {case}: refused, but a value changed"));
                }
            }
        }
    }

    /// The values now, for a call that may be refused (the oracle's read is
    /// not counted as a call).
    fn before(&mut self) -> Option<Vec<u64>> {
        let v = snapshot::<M>(&self.s);
        self.oracle_log("a read before the call");
        v
    }

    /// The log of the oracle's own reads: discarded, except that a caught
    /// panic there is a violation too.
    fn oracle_log(&mut self, what: &str) {
        let log = self.s.take_log();
        if let Some(line) = log.iter().find(|r| r.message.contains("internal error")) {
            let text = format!(
                "{what} in {:?}: a caught panic: {}",
                self.shadow.state, line.message
            );
            self.violation(text);
        }
    }

    fn record_state(&mut self) {
        *self
            .report
            .state_counts
            .entry(self.shadow.state)
            .or_default() += 1;
    }

    /// A random reference list for a `ty` call, the element total it needs,
    /// and whether every reference is of that type.
    fn references(&mut self, ty: Type3) -> (Vec<u32>, usize, bool) {
        let of: Vec<Var3> = self.vars.iter().copied().filter(|v| v.ty == ty).collect();
        let mut vrs = Vec::new();
        for _ in 0..self.rng.below(5) {
            vrs.push(match self.rng.below(10) {
                0..=6 if !of.is_empty() => of[self.rng.index(of.len())].vr,
                7 => self.vars[self.rng.index(self.vars.len())].vr,
                8 => M::ARRAYS
                    .first()
                    .map_or(u32::MAX, |a| a.first_value_reference + 1),
                _ => self.rng.pick(&[u32::MAX, 1 << 31, self.iface.unknown_vr]),
            });
        }
        let found: Vec<Option<&Var3>> = vrs
            .iter()
            .map(|vr| of.iter().find(|v| v.vr == *vr))
            .collect();
        let total = found.iter().map(|v| v.map_or(1, |v| v.len)).sum();
        (vrs, total, found.iter().all(Option::is_some))
    }

    /// One random getter call.
    fn getter(&mut self) {
        let ty = self
            .rng
            .pick(&[Type3::Float64, Type3::Int32, Type3::Int64, Type3::Boolean]);
        let (vrs, total, valid) = self.references(ty);
        let mut n_values = total;
        if self.rng.chance(10) {
            n_values = total + 1 - 2 * (total > 0 && self.rng.chance(50)) as usize;
        }
        let null_vr = self.rng.chance(5) && !vrs.is_empty();
        let null_values = self.rng.chance(5) && n_values > 0;
        let expect = if null_vr || null_values {
            Expect::Exactly(Status::Error, "NULL")
        } else if !valid || n_values != total {
            Expect::Exactly(Status::Error, "")
        } else {
            Expect::Exactly(Status::Ok, "")
        };
        const SENTINEL: u64 = 0xA5A5_A5A5_A5A5_A5A5;
        let mut buf = vec![SENTINEL; n_values.max(1)];
        let vp = if null_vr { null() } else { vrs.as_ptr() };
        let bp = if null_values {
            null_mut()
        } else {
            buf.as_mut_ptr()
        };
        let (api, c) = (self.api(), self.s.instance);
        // SAFETY: the buffer has room for n_values of any of the four types
        // (8 bytes each); NULL only where the FMU must refuse before reading.
        let (function, code) = unsafe {
            match ty {
                Type3::Float64 => (
                    "fmi3GetFloat64",
                    (api.get_float64)(c, vp, vrs.len(), bp as *mut f64, n_values),
                ),
                Type3::Int32 => (
                    "fmi3GetInt32",
                    (api.get_int32)(c, vp, vrs.len(), bp as *mut i32, n_values),
                ),
                Type3::Int64 => (
                    "fmi3GetInt64",
                    (api.get_int64)(c, vp, vrs.len(), bp as *mut i64, n_values),
                ),
                Type3::Boolean => (
                    "fmi3GetBoolean",
                    (api.get_boolean)(c, vp, vrs.len(), bp as *mut bool, n_values),
                ),
            }
        };
        let status = status3(code);
        let log = self.s.take_log();
        self.check(
            function,
            &format!("{vrs:?} nValues {n_values}"),
            expect,
            status,
            &log,
            None,
        );
        if status == Status::Error && !null_values && buf.iter().any(|&b| b != SENTINEL) {
            self.violation(format!(
                "{function} {vrs:?}: refused, but wrote into the values"
            ));
        }
    }

    /// A value for a legal-looking write of variable row `row`: its current
    /// value, a random input value, or (for the diverging parameter) the
    /// value that makes the model fail.
    fn setter(&mut self) {
        let ty = self.rng.pick(&[
            Type3::Float64,
            Type3::Float64,
            Type3::Int32,
            Type3::Int64,
            Type3::Boolean,
        ]);
        let (vrs, total, valid) = self.references(ty);
        let mut n_values = total;
        if self.rng.chance(8) {
            n_values = total + 1 - 2 * (total > 0 && self.rng.chance(50)) as usize;
        }
        let null_vr = self.rng.chance(4) && !vrs.is_empty();
        let null_values = self.rng.chance(4) && n_values > 0;
        let hostile = self.rng.chance(30);
        // Start from the current values, so that a legal write keeps the
        // model where the oracle is exact.
        let current = if valid && n_values == total {
            self.current(ty, &vrs, total)
        } else {
            None
        };
        let current_copy = current.clone();
        let mut bits: Vec<u64> = current.unwrap_or_else(|| vec![0; n_values.max(1)]);
        bits.resize(n_values.max(1), 0);
        let mut refused_value = false;
        let mut diverging = false;
        let mut float_writes = Vec::new();
        let mut at = 0;
        for &vr in &vrs {
            let Some(v) = self.vars.iter().find(|v| v.vr == vr && v.ty == ty).copied() else {
                at += 1;
                continue;
            };
            let var = &M::VARIABLES[v.row];
            for e in 0..v.len {
                if at + e >= bits.len() {
                    break;
                }
                if hostile && self.rng.chance(40) {
                    match ty {
                        Type3::Float64 => {
                            let x = hostile_f64(&mut self.rng);
                            refused_value |= !x.is_finite();
                            bits[at + e] = x.to_bits();
                        }
                        Type3::Int32 | Type3::Int64 => {
                            let x = hostile_i64(&mut self.rng);
                            refused_value |= ty == Type3::Int64 && i32::try_from(x).is_err();
                            bits[at + e] = x as u64;
                        }
                        Type3::Boolean => bits[at + e] = self.rng.below(2),
                    }
                } else if ty == Type3::Float64 && var.causality == Causality::Input && v.len == 1 {
                    let lo = var.min.unwrap_or(-1.0).max(-self.cfg.input_limit.min(10.0));
                    let hi = var.max.unwrap_or(1.0).min(self.cfg.input_limit.min(10.0));
                    let x = self.rng.uniform(lo, hi);
                    bits[at + e] = x.to_bits();
                    float_writes.push((vr, x));
                } else if let Some((name, value)) = self.cfg.diverging {
                    if ty == Type3::Float64 && var.name == name && self.rng.chance(3) {
                        bits[at + e] = value.to_bits();
                        diverging = true;
                    }
                }
            }
            at += v.len;
        }
        // NULL arrays are refused before the state is looked at (as in FMI 2.0).
        let expect = if null_vr || null_values {
            Expect::Exactly(Status::Error, "NULL")
        } else if !legal(setter_name(ty), self.shadow.state) {
            Expect::Exactly(Status::Error, ILLEGAL)
        } else if !valid || n_values != total || refused_value {
            Expect::Exactly(Status::Error, "")
        } else {
            Expect::OkOrRefused
        };
        let before = self.before();
        let vp = if null_vr { null() } else { vrs.as_ptr() };
        let (api, c) = (self.api(), self.s.instance);
        let booleans: Vec<bool> = bits.iter().map(|&b| b & 1 == 1).collect();
        let int32s: Vec<i32> = bits.iter().map(|&b| b as i64 as i32).collect();
        let function = setter_name(ty);
        // SAFETY: value arrays of n_values elements; NULL only where the FMU
        // must refuse before reading.
        let code = unsafe {
            match ty {
                Type3::Float64 => (api.set_float64)(
                    c,
                    vp,
                    vrs.len(),
                    if null_values {
                        null()
                    } else {
                        bits.as_ptr() as *const f64
                    },
                    n_values,
                ),
                Type3::Int32 => (api.set_int32)(
                    c,
                    vp,
                    vrs.len(),
                    if null_values { null() } else { int32s.as_ptr() },
                    n_values,
                ),
                Type3::Int64 => (api.set_int64)(
                    c,
                    vp,
                    vrs.len(),
                    if null_values {
                        null()
                    } else {
                        bits.as_ptr() as *const i64
                    },
                    n_values,
                ),
                Type3::Boolean => (api.set_boolean)(
                    c,
                    vp,
                    vrs.len(),
                    if null_values {
                        null()
                    } else {
                        booleans.as_ptr()
                    },
                    n_values,
                ),
            }
        };
        let status = status3(code);
        let log = self.s.take_log();
        self.check(
            function,
            &format!("{vrs:?} nValues {n_values}"),
            expect,
            status,
            &log,
            before,
        );
        if hostile && status != Status::Error {
            // An accepted hostile value (finite, in range, but extreme: a
            // hull inertia of 1e300) is written back at once, so the oracle
            // stays exact, as the FMI 2.0 fuzzer restricts legal writes.
            if let Some(original) = current_copy {
                self.restore(ty, &vrs, &original);
            }
            return;
        }
        if status == Status::Ok {
            self.diverging |= diverging;
            for (vr, x) in float_writes {
                let got = self.s.get_float64(&[vr], 1).1[0];
                if got.to_bits() != x.to_bits() && vrs.iter().filter(|v| **v == vr).count() == 1 {
                    self.violation(format!(
                        "fmi3SetFloat64 vr {vr} = {x:e} accepted but reads {got:e}"
                    ));
                }
            }
        }
    }

    /// Write `bits` (as [`Self::current`] read them) back to `vrs`.
    fn restore(&mut self, ty: Type3, vrs: &[u32], bits: &[u64]) {
        let s = &self.s;
        let status = match ty {
            Type3::Float64 => s.set_float64(
                vrs,
                &bits.iter().map(|&b| f64::from_bits(b)).collect::<Vec<_>>(),
            ),
            Type3::Int32 => s.set_int32(
                vrs,
                &bits.iter().map(|&b| b as i64 as i32).collect::<Vec<_>>(),
            ),
            Type3::Int64 => s.set_int64(vrs, &bits.iter().map(|&b| b as i64).collect::<Vec<_>>()),
            Type3::Boolean => s.set_boolean(vrs, &bits.iter().map(|&b| b == 1).collect::<Vec<_>>()),
        };
        let log = self.s.take_log();
        self.check(
            setter_name(ty),
            "(writing the values back)",
            Expect::Exactly(Status::Ok, ""),
            status,
            &log,
            None,
        );
    }

    /// The current values of `vrs` as bits (u64 of f64/i64/i32/bool).
    fn current(&mut self, ty: Type3, vrs: &[u32], total: usize) -> Option<Vec<u64>> {
        let s = &self.s;
        let r = match ty {
            Type3::Float64 => {
                let (st, v) = s.get_float64(vrs, total);
                (st == Status::Ok).then(|| v.iter().map(|x| x.to_bits()).collect())
            }
            Type3::Int32 => {
                let (st, v) = s.get_int32(vrs, total);
                (st == Status::Ok).then(|| v.iter().map(|&x| x as i64 as u64).collect())
            }
            Type3::Int64 => {
                let (st, v) = s.get_int64(vrs, total);
                (st == Status::Ok).then(|| v.iter().map(|&x| x as u64).collect())
            }
            Type3::Boolean => {
                let (st, v) = s.get_boolean(vrs, total);
                (st == Status::Ok).then(|| v.iter().map(|&x| x as u64).collect())
            }
        };
        self.oracle_log("reading the current values");
        r
    }

    /// One random fmi3DoStep.
    fn do_step(&mut self) {
        let h0 = M::DEFAULT_EXPERIMENT.step_size;
        let now = self.shadow.time();
        let (h, exact_h) = match self.rng.below(12) {
            0..=5 => (h0, true),
            6 => ((1 + self.rng.below(3)) as f64 * h0, true),
            7 => (
                self.rng.pick(&[
                    0.0,
                    -0.0,
                    -h0,
                    f64::NAN,
                    f64::INFINITY,
                    1e-12,
                    f64::MAX,
                    1e300,
                ]),
                true,
            ),
            8 => (self.rng.uniform(1e-4, 0.05), false),
            _ => (h0, true),
        };
        let (t, exact_t) = match self.rng.below(12) {
            0 => (now + self.rng.pick(&[1e-3, -1e-3, 1.0]), true),
            1 => (self.rng.pick(&[f64::NAN, f64::INFINITY, -1.0]), true),
            2 => (now + 1e-9, false),
            _ => (now, true),
        };
        let ns = (h * 1e9).round();
        let h_ok = h.is_finite()
            && h > 0.0
            && ns >= 1.0
            && h <= self.cfg.max_accepted_step
            && (self.cfg.accepts_step)(ns as u64);
        let t_ok = t == now || (t - now).abs() <= 1e-5 * now.abs().max(1.0);
        let end = now + ns / 1e9;
        let stop_ok = self.shadow.stop.is_none_or(|stop| end <= stop);
        let near_stop = self
            .shadow
            .stop
            .is_some_and(|stop| (end - stop).abs() < 1e-6);
        let expect = if !legal("fmi3DoStep", self.shadow.state) {
            Expect::Exactly(Status::Error, ILLEGAL)
        } else if !h.is_finite()
            || h <= 0.0
            || t.is_nan()
            || !t.is_finite()
            || (exact_t && !t_ok)
            || (exact_h && !h_ok && h <= self.cfg.max_accepted_step)
        {
            Expect::Exactly(Status::Error, "")
        } else if h_ok && t_ok && stop_ok && !near_stop && exact_h && !self.diverging {
            Expect::Exactly(Status::Ok, "")
        } else {
            Expect::OkOrRefused
        };
        if !(h <= self.cfg.max_accepted_step || matches!(expect, Expect::Exactly(Status::Error, _)))
        {
            return; // a legal step of 1e300 s would run for ever, by design
        }
        let before = if matches!(expect, Expect::Exactly(Status::Error, _)) {
            self.before()
        } else {
            None
        };
        let null_out = self.rng.chance(3).then(|| self.rng.below(4) as usize);
        let mut flags = [true; 3];
        let mut last = f64::NAN;
        let f = flags.as_mut_ptr();
        let (api, c) = (self.api(), self.s.instance);
        // SAFETY: writable outputs, one of them NULL where the FMU must refuse.
        let code = unsafe {
            let p = |i: usize| {
                if null_out == Some(i) {
                    null_mut()
                } else {
                    f.add(i)
                }
            };
            (api.do_step)(
                c,
                t,
                h,
                self.rng.chance(50),
                p(0),
                p(1),
                p(2),
                if null_out == Some(3) {
                    null_mut()
                } else {
                    &mut last
                },
            )
        };
        let status = status3(code);
        // NULL outputs are refused before anything else is looked at.
        let expect = if null_out.is_some() {
            Expect::Exactly(Status::Error, "NULL")
        } else {
            expect
        };
        let log = self.s.take_log();
        let case = format!("(t = {t}, h = {h}) at FMU time {now}");
        let before = if null_out.is_some() {
            self.before()
        } else {
            before
        };
        self.check("fmi3DoStep", &case, expect, status, &log, before);
        match status {
            Status::Ok => {
                self.shadow.elapsed_ns += ns as u64;
                if flags != [false; 3] {
                    self.violation(format!(
                        "fmi3DoStep {case}: outputs {flags:?}, expected all false"
                    ));
                }
                if last.to_bits() != self.shadow.time().to_bits() {
                    self.violation(format!(
                        "fmi3DoStep {case}: lastSuccessfulTime {last}, shadow {}",
                        self.shadow.time()
                    ));
                }
            }
            Status::Error
                if self.diverging
                    && legal("fmi3DoStep", self.shadow.state)
                    && null_out.is_none()
                    && h_ok
                    && t_ok
                    && stop_ok =>
            {
                // A failed step of the diverging model: Error state.
                self.shadow.state = State::Error;
            }
            _ => {
                if null_out.is_none()
                    && legal("fmi3DoStep", self.shadow.state)
                    && last.to_bits() != now.to_bits()
                {
                    self.violation(format!("fmi3DoStep {case}: refused, lastSuccessfulTime {last}, expected the unchanged {now}"));
                }
            }
        }
    }

    /// A lifecycle call: enter/exit initialization, terminate, reset.
    fn lifecycle(&mut self) {
        let state = self.shadow.state;
        match self.rng.below(5) {
            0 | 1 => {
                let start = self.rng.pick(&[0.0, 0.0, 10.0, f64::NAN]);
                let stop = match self.rng.below(6) {
                    0 => Some(start + 0.05),
                    1 => Some(start - 1.0),
                    2 => Some(f64::INFINITY),
                    _ => None,
                };
                let bad = start.is_nan() || stop.is_some_and(|s| !s.is_finite() || s < start);
                let expect = if !legal("fmi3EnterInitializationMode", state) {
                    Expect::Exactly(Status::Error, ILLEGAL)
                } else if bad {
                    Expect::Exactly(Status::Error, "")
                } else {
                    Expect::Exactly(Status::Ok, "")
                };
                let before = self.before();
                let status = self.s.enter_initialization_mode(
                    self.rng.chance(50).then_some(1e-6),
                    start,
                    stop,
                );
                let log = self.s.take_log();
                self.check(
                    "fmi3EnterInitializationMode",
                    &format!("start {start} stop {stop:?}"),
                    expect,
                    status,
                    &log,
                    before,
                );
                if status == Status::Ok {
                    self.shadow = Shadow {
                        state: State::InitializationMode,
                        start,
                        stop,
                        elapsed_ns: 0,
                    };
                }
            }
            2 => {
                let expect = if legal("fmi3ExitInitializationMode", state) {
                    Expect::Exactly(Status::Ok, "")
                } else {
                    Expect::Exactly(Status::Error, ILLEGAL)
                };
                let before = self.before();
                let status = self.s.exit_initialization_mode();
                let log = self.s.take_log();
                self.check(
                    "fmi3ExitInitializationMode",
                    "",
                    expect,
                    status,
                    &log,
                    before,
                );
                if status == Status::Ok {
                    self.shadow.state = State::StepMode;
                }
            }
            3 => {
                let expect = if legal("fmi3Terminate", state) {
                    Expect::Exactly(Status::Ok, "")
                } else {
                    Expect::Exactly(Status::Error, ILLEGAL)
                };
                let before = self.before();
                let status = self.s.terminate();
                let log = self.s.take_log();
                self.check("fmi3Terminate", "", expect, status, &log, before);
                if status == Status::Ok {
                    self.shadow.state = State::Terminated;
                }
            }
            _ => {
                let status = self.s.reset();
                let log = self.s.take_log();
                self.check(
                    "fmi3Reset",
                    "",
                    Expect::Exactly(Status::Ok, ""),
                    status,
                    &log,
                    None,
                );
                self.shadow = Shadow::NEW;
                self.diverging = false;
            }
        }
    }

    /// An FMU-state call with a random handle or blob.
    fn fmu_state(&mut self) {
        let state = self.shadow.state;
        let (api, c) = (self.api(), self.s.instance);
        match self.rng.below(6) {
            0 => {
                let expect = if legal("fmi3GetFMUState", state) {
                    Expect::Exactly(Status::Ok, "")
                } else {
                    Expect::Exactly(Status::Error, ILLEGAL)
                };
                let (status, h) = self.s.get_state();
                let log = self.s.take_log();
                self.check("fmi3GetFMUState", "", expect, status, &log, None);
                if status == Status::Ok {
                    self.handles.push((h.0, self.shadow));
                }
            }
            1 => {
                let (handle, own) = self.pick_handle();
                let expect = if !legal("fmi3SetFMUState", state) {
                    Expect::Exactly(Status::Error, ILLEGAL)
                } else if let Some(shadow) = own {
                    let _ = shadow;
                    Expect::Exactly(Status::Ok, "")
                } else {
                    Expect::Exactly(Status::Error, "")
                };
                let before = self.before();
                let status = self.s.set_state(super::loader::Handle3(handle));
                let log = self.s.take_log();
                self.check("fmi3SetFMUState", "", expect, status, &log, before);
                if let (Status::Ok, Some(shadow)) = (status, own) {
                    self.shadow = shadow;
                    self.diverging = self.cfg.diverging.is_some();
                }
            }
            2 => {
                let (mut handle, own) = self.pick_handle();
                let was = handle;
                let expect = if handle.is_null() || own.is_some() {
                    Expect::Exactly(Status::Ok, "")
                } else {
                    Expect::Exactly(Status::Error, "")
                };
                // SAFETY: a writable pointer; the FMU only compares the value.
                let status = status3(unsafe { (api.free_fmu_state)(c, &mut handle) });
                let log = self.s.take_log();
                self.check("fmi3FreeFMUState", "", expect, status, &log, None);
                if status == Status::Ok && !was.is_null() {
                    if !handle.is_null() {
                        self.violation("fmi3FreeFMUState did not set the handle to NULL".into());
                    }
                    self.handles.retain(|(h, _)| *h != was);
                    self.stale.push(was);
                }
            }
            3 | 4 => {
                let (handle, own) = self.pick_handle();
                let legal_here = legal("fmi3SerializedFMUStateSize", state);
                let expect = if !legal_here {
                    Expect::Exactly(Status::Error, ILLEGAL)
                } else if own.is_some() {
                    Expect::Exactly(Status::Ok, "")
                } else {
                    Expect::Exactly(Status::Error, "")
                };
                let mut size = 0usize;
                // SAFETY: a writable size.
                let status =
                    status3(unsafe { (api.serialized_fmu_state_size)(c, handle, &mut size) });
                let log = self.s.take_log();
                self.check("fmi3SerializedFMUStateSize", "", expect, status, &log, None);
                if status != Status::Ok {
                    return;
                }
                let short = self.rng.chance(15);
                let len = if short { size / 2 } else { size };
                let mut buf = vec![0u8; len.max(1)];
                let expect = if short {
                    Expect::Exactly(Status::Error, "")
                } else {
                    Expect::Exactly(Status::Ok, "")
                };
                // SAFETY: a buffer of len bytes.
                let status =
                    status3(unsafe { (api.serialize_fmu_state)(c, handle, buf.as_mut_ptr(), len) });
                let log = self.s.take_log();
                self.check(
                    "fmi3SerializeFMUState",
                    if short { "short buffer" } else { "" },
                    expect,
                    status,
                    &log,
                    None,
                );
                if status == Status::Ok {
                    buf.truncate(len);
                    if let (Some(shadow), true) = (own, self.blobs.len() < 8) {
                        self.blobs.push((buf, shadow));
                    }
                }
            }
            _ => self.deserialize(),
        }
    }

    /// fmi3DeserializeFMUState of an own, mutated, foreign or random blob.
    fn deserialize(&mut self) {
        let legal_here = legal("fmi3DeserializeFMUState", self.shadow.state);
        let (bytes, own): (Vec<u8>, Option<Shadow>) = match self.rng.below(6) {
            0 | 1 if !self.blobs.is_empty() => {
                let (b, s) = self.blobs[self.rng.index(self.blobs.len())].clone();
                (b, Some(s))
            }
            2 if !self.blobs.is_empty() => {
                let mut b = self.blobs[self.rng.index(self.blobs.len())].0.clone();
                match self.rng.below(3) {
                    0 => b.truncate(self.rng.index(b.len())),
                    1 => {
                        let at = self.rng.index(b.len());
                        b[at] ^= 1 << self.rng.below(8);
                    }
                    _ => {
                        let at = self.rng.index(b.len().min(14));
                        b[at] = b[at].wrapping_add(1);
                        b = recrc(b);
                    }
                }
                (b, None)
            }
            3 if !self.cfg.foreign_blobs.is_empty() => (
                self.cfg.foreign_blobs[self.rng.index(self.cfg.foreign_blobs.len())].clone(),
                None,
            ),
            _ => (
                (0..self.rng.below(300))
                    .map(|_| self.rng.next_u64() as u8)
                    .collect(),
                None,
            ),
        };
        let expect = if !legal_here {
            Expect::Exactly(Status::Error, ILLEGAL)
        } else if own.is_some() {
            Expect::Exactly(Status::Ok, "")
        } else {
            Expect::Exactly(Status::Error, "")
        };
        let mut target: State3 = null_mut();
        let (api, c) = (self.api(), self.s.instance);
        // SAFETY: a buffer of bytes.len() bytes and a writable pointer.
        let status = status3(unsafe {
            (api.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut target)
        });
        let log = self.s.take_log();
        self.check(
            "fmi3DeserializeFMUState",
            &format!("{} bytes", bytes.len()),
            expect,
            status,
            &log,
            None,
        );
        match (status, own) {
            (Status::Ok, Some(shadow)) => self.handles.push((target, shadow)),
            (Status::Ok, None) => {
                self.violation("fmi3DeserializeFMUState accepted a corrupt blob".into())
            }
            _ if !target.is_null() => {
                self.violation("a refused fmi3DeserializeFMUState wrote the state pointer".into())
            }
            _ => {}
        }
    }

    /// A live handle (with its shadow), a stale or NULL one, or an invented one.
    fn pick_handle(&mut self) -> (State3, Option<Shadow>) {
        match self.rng.below(8) {
            0..=4 if !self.handles.is_empty() => {
                let (h, s) = self.handles[self.rng.index(self.handles.len())];
                (h, Some(s))
            }
            5 if !self.stale.is_empty() => {
                let h = self.stale[self.rng.index(self.stale.len())];
                // A freed handle whose address the allocator reused for a
                // live one is live again: the FMU cannot tell them apart.
                (
                    h,
                    self.handles.iter().find(|(l, _)| *l == h).map(|(_, s)| *s),
                )
            }
            6 => (null_mut(), None),
            _ => ((0x1000 + 8 * self.rng.below(1 << 20)) as State3, None),
        }
    }

    /// An unsupported function or a typed function without variables.
    fn unsupported(&mut self) {
        let (api, c) = (self.api(), self.s.instance);
        let vr = [self.vars[self.rng.index(self.vars.len())].vr];
        let v = vr.as_ptr();
        let mut f = [0.0f64; 4];
        let mut b = [false; 6];
        let mut u = [0u64; 4];
        let mut q = [0i32; 2];
        let mut z = [0usize; 4];
        let (fp, bp, up, qp, zp) = (
            f.as_mut_ptr(),
            b.as_mut_ptr(),
            u.as_mut_ptr(),
            q.as_mut_ptr(),
            z.as_mut_ptr(),
        );
        if self.rng.chance(40) {
            let function = self.rng.pick(NO_VARIABLES);
            let n = self.rng.below(2) as usize;
            let vp = if n == 0 && self.rng.chance(50) {
                null()
            } else {
                v
            };
            // SAFETY: buffers of at least one element of every type (8 bytes).
            let code = unsafe { call_no_variables(api, c, function, vp, n, up as *mut u8, zp) };
            let expect = if n == 0 {
                Expect::OkOrRefused
            } else {
                Expect::Exactly(Status::Error, "")
            };
            let status = status3(code);
            let log = self.s.take_log();
            let before = None;
            self.check(function, &format!("n = {n}"), expect, status, &log, before);
            return;
        }
        let function = self.rng.pick(UNSUPPORTED);
        let before = self.before();
        // SAFETY: buffers of at least the counts passed.
        let code = unsafe {
            match function {
                "fmi3EnterEventMode" => (api.enter_event_mode)(c),
                "fmi3EnterStepMode" => (api.enter_step_mode)(c),
                "fmi3EnterConfigurationMode" => (api.enter_configuration_mode)(c),
                "fmi3ExitConfigurationMode" => (api.exit_configuration_mode)(c),
                "fmi3EvaluateDiscreteStates" => (api.evaluate_discrete_states)(c),
                "fmi3UpdateDiscreteStates" => (api.update_discrete_states)(
                    c,
                    bp,
                    bp.add(1),
                    bp.add(2),
                    bp.add(3),
                    bp.add(4),
                    fp,
                ),
                "fmi3GetClock" => (api.get_clock)(c, v, 1, bp),
                "fmi3SetClock" => (api.set_clock)(c, v, 1, bp),
                "fmi3GetIntervalDecimal" => (api.get_interval_decimal)(c, v, 1, fp, qp),
                "fmi3GetIntervalFraction" => {
                    (api.get_interval_fraction)(c, v, 1, up, up.add(1), qp)
                }
                "fmi3GetShiftDecimal" => (api.get_shift_decimal)(c, v, 1, fp),
                "fmi3GetShiftFraction" => (api.get_shift_fraction)(c, v, 1, up, up.add(1)),
                "fmi3SetIntervalDecimal" => (api.set_interval_decimal)(c, v, 1, fp),
                "fmi3SetIntervalFraction" => (api.set_interval_fraction)(c, v, 1, up, up.add(1)),
                "fmi3SetShiftDecimal" => (api.set_shift_decimal)(c, v, 1, fp),
                "fmi3SetShiftFraction" => (api.set_shift_fraction)(c, v, 1, up, up.add(1)),
                "fmi3GetOutputDerivatives" => (api.get_output_derivatives)(c, v, 1, qp, fp, 1),
                "fmi3GetDirectionalDerivative" => {
                    (api.get_directional_derivative)(c, v, 1, v, 1, fp, 1, fp.add(1), 1)
                }
                "fmi3GetAdjointDerivative" => {
                    (api.get_adjoint_derivative)(c, v, 1, v, 1, fp, 1, fp.add(1), 1)
                }
                "fmi3GetNumberOfVariableDependencies" => {
                    (api.get_number_of_variable_dependencies)(c, vr[0], zp)
                }
                "fmi3GetVariableDependencies" => {
                    (api.get_variable_dependencies)(c, vr[0], zp, up as *mut u32, zp.add(1), qp, 1)
                }
                "fmi3ActivateModelPartition" => (api.activate_model_partition)(c, vr[0], 0.0),
                "fmi3EnterContinuousTimeMode" => (api.enter_continuous_time_mode)(c),
                "fmi3CompletedIntegratorStep" => {
                    (api.completed_integrator_step)(c, true, bp, bp.add(1))
                }
                "fmi3SetTime" => (api.set_time)(c, 1.0),
                "fmi3SetContinuousStates" => (api.set_continuous_states)(c, fp, 1),
                "fmi3GetContinuousStateDerivatives" => {
                    (api.get_continuous_state_derivatives)(c, fp, 1)
                }
                "fmi3GetEventIndicators" => (api.get_event_indicators)(c, fp, 1),
                "fmi3GetContinuousStates" => (api.get_continuous_states)(c, fp, 1),
                "fmi3GetNominalsOfContinuousStates" => {
                    (api.get_nominals_of_continuous_states)(c, fp, 1)
                }
                "fmi3GetNumberOfEventIndicators" => (api.get_number_of_event_indicators)(c, zp),
                _ => (api.get_number_of_continuous_states)(c, zp),
            }
        };
        let status = status3(code);
        let log = self.s.take_log();
        self.check(
            function,
            "",
            Expect::Exactly(Status::Error, ""),
            status,
            &log,
            before,
        );
    }

    /// Calls without an instance, debug logging, and instance replacement.
    fn other(&mut self) {
        let api = self.api();
        match self.rng.below(6) {
            0 => {
                let version = self.lib.version();
                self.count("fmi3GetVersion", Status::Ok);
                if version != "3.0" {
                    self.violation(format!("fmi3GetVersion returned {version:?}"));
                }
                // SAFETY: a NULL instance, which the FMU must check first.
                let code = unsafe {
                    (api.do_step)(
                        null_mut(),
                        0.0,
                        0.01,
                        true,
                        null_mut(),
                        null_mut(),
                        null_mut(),
                        null_mut(),
                    )
                };
                self.count("fmi3DoStep", status3(code));
                if status3(code) != Status::Error {
                    self.violation("fmi3DoStep(NULL instance) did not return fmi3Error".into());
                }
                // SAFETY: as above.
                let code = unsafe { (api.get_float64)(null_mut(), null(), 0, null_mut(), 0) };
                self.count("fmi3GetFloat64", status3(code));
                if status3(code) != Status::Error {
                    self.violation("fmi3GetFloat64(NULL instance) did not return fmi3Error".into());
                }
                // SAFETY: a NULL instance is a no-op.
                unsafe { (api.free_instance)(null_mut()) };
                self.count("fmi3FreeInstance", Status::Ok);
            }
            1 | 2 => {
                let categories: &[&str] = match self.rng.below(5) {
                    0 => &["logEvents", "logStatusWarning", "logStatusError", "logAll"],
                    1 => &[],
                    2 => &["logBogus%s"],
                    3 => &["logStatusError"],
                    _ => &["logAll", "nope"],
                };
                let bad = categories
                    .iter()
                    .any(|c| !c.starts_with("logStatus") && !["logEvents", "logAll"].contains(c));
                let expect = Expect::Exactly(if bad { Status::Error } else { Status::Ok }, "");
                let before = self.before();
                let status = self.s.set_debug_logging(self.rng.chance(80), categories);
                let log = self.s.take_log();
                self.check(
                    "fmi3SetDebugLogging",
                    &format!("{categories:?}"),
                    expect,
                    status,
                    &log,
                    before,
                );
            }
            3 => {
                // The other instantiation functions and bad arguments: NULL.
                let records = Records::default();
                let env = &records as *const Records as *mut c_void;
                let name: *const c_char = c"x".as_ptr();
                let t = self.token.as_ptr();
                let wrong = c"{bad}".as_ptr();
                // SAFETY: valid or NULL strings, a logger environment that
                // outlives the calls; any instance returned is freed.
                unsafe {
                    let me = (api.instantiate_model_exchange)(
                        name,
                        t,
                        null(),
                        false,
                        true,
                        env,
                        Some(record_log3),
                    );
                    let se = (api.instantiate_scheduled_execution)(
                        name,
                        t,
                        null(),
                        false,
                        true,
                        env,
                        Some(record_log3),
                        None,
                        null(),
                        null(),
                    );
                    let bad = match self.rng.below(3) {
                        0 => (api.instantiate_co_simulation)(
                            name,
                            wrong,
                            null(),
                            false,
                            true,
                            false,
                            false,
                            null(),
                            0,
                            env,
                            Some(record_log3),
                            null(),
                        ),
                        1 => (api.instantiate_co_simulation)(
                            null(),
                            t,
                            null(),
                            false,
                            true,
                            false,
                            false,
                            null(),
                            0,
                            env,
                            Some(record_log3),
                            null(),
                        ),
                        _ => (api.instantiate_co_simulation)(
                            name,
                            t,
                            null(),
                            false,
                            true,
                            true,
                            false,
                            null(),
                            0,
                            env,
                            Some(record_log3),
                            null(),
                        ),
                    };
                    for (function, i) in [
                        ("fmi3InstantiateModelExchange", me),
                        ("fmi3InstantiateScheduledExecution", se),
                        ("fmi3InstantiateCoSimulation", bad),
                    ] {
                        self.count(
                            function,
                            if i.is_null() {
                                Status::Error
                            } else {
                                Status::Ok
                            },
                        );
                        if !i.is_null() {
                            self.violation(format!(
                                "{function} with bad arguments returned an instance"
                            ));
                            (api.free_instance)(i);
                        }
                    }
                }
            }
            _ => self.replace(),
        }
    }

    /// Free the fuzzed instance and make a new one (a name with `%`,
    /// non-ASCII or empty).
    fn replace(&mut self) {
        let name = self.rng.pick(&["fuzz", "100% %s %n", "Ünïcødé", ""]);
        let fresh = Instance3::instantiate(
            self.lib,
            name,
            self.token.to_str().unwrap(),
            self.rng.chance(50),
        )
        .unwrap_or_else(|log| panic!("fmi3InstantiateCoSimulation: {log:?}"));
        self.count("fmi3InstantiateCoSimulation", Status::Ok);
        self.count("fmi3FreeInstance", Status::Ok);
        self.s = fresh;
        // Handles of the freed instance must not be used (the FMU freed
        // them); blobs stay valid.
        self.handles.clear();
        self.stale.clear();
        self.shadow = Shadow::NEW;
        self.diverging = false;
        self.report.instances += 1;
        let _ = self.s.set_debug_logging(true, &["logAll"]);
        let _ = self.s.take_log();
    }

    /// Set [`FuzzConfig::diverging`]'s parameter to its diverging value, so
    /// that the next steps fail into the Error state.
    fn diverge(&mut self) {
        let Some((name, value)) = self.cfg.diverging else {
            return self.getter();
        };
        let vr = crate::binary::value_reference::<M>(name);
        let expect = if legal("fmi3SetFloat64", self.shadow.state) {
            Expect::OkOrRefused
        } else {
            Expect::Exactly(Status::Error, ILLEGAL)
        };
        let before = self.before();
        let status = self.s.set_float64(&[vr], &[value]);
        let log = self.s.take_log();
        self.check(
            "fmi3SetFloat64",
            &format!("{name} = {value:e} (diverging)"),
            expect,
            status,
            &log,
            before,
        );
        self.diverging |= status == Status::Ok;
    }

    /// One random call on the fuzzed instance.
    fn random_call(&mut self) {
        self.record_state();
        match self.rng.below(100) {
            0..=19 => self.getter(),
            20..=44 => self.setter(),
            45..=69 => self.do_step(),
            70..=79 => self.lifecycle(),
            80..=89 => self.fmu_state(),
            90..=94 => self.unsupported(),
            95 => self.diverge(),
            _ => self.other(),
        }
    }

    /// A call that the contract refuses whatever the state: an unknown
    /// reference, a NaN, a NULL array, a bad step or an unsupported function.
    fn refused_call(&mut self) {
        self.record_state();
        let before = self.before();
        let unknown = [self.iface.unknown_vr];
        let drive = [self.iface.drive.value_reference];
        let (function, status) = match self.rng.below(5) {
            0 => ("fmi3SetFloat64", self.s.set_float64(&unknown, &[1.0])),
            1 => ("fmi3SetFloat64", self.s.set_float64(&drive, &[f64::NAN])),
            2 => ("fmi3DoStep", self.s.do_step(self.shadow.time(), -1.0).0),
            3 => ("fmi3SetFloat64", self.s.set_float64(&drive, &[])),
            _ => {
                // SAFETY: a live instance.
                (
                    "fmi3EnterEventMode",
                    status3(unsafe { (self.api().enter_event_mode)(self.s.instance) }),
                )
            }
        };
        let log = self.s.take_log();
        self.check(
            function,
            "(episode)",
            Expect::Exactly(Status::Error, ""),
            status,
            &log,
            before,
        );
    }

    /// Reset the fuzzed instance and run `reference` with refused calls
    /// between the steps: the outputs must be `reference` bit for bit.
    fn episode(&mut self, reference: &[Row]) {
        self.report.reference_episodes += 1;
        let status = self.s.reset();
        self.count("fmi3Reset", status);
        self.shadow = Shadow::NEW;
        self.diverging = false;
        let status = self.s.initialize();
        self.count("fmi3EnterInitializationMode", status);
        self.count("fmi3ExitInitializationMode", status);
        if status != Status::Ok {
            let log = self.s.take_log();
            self.violation(format!(
                "episode: initialization failed: {}",
                crate::conformance::show(&log)
            ));
            return;
        }
        self.shadow.state = State::StepMode;
        let h = M::DEFAULT_EXPERIMENT.step_size;
        let mut rows = Vec::new();
        for k in 0..reference.len() as u64 {
            for _ in 0..self.rng.below(3) {
                self.refused_call();
            }
            rows.extend(run(&self.s, &self.iface, 0, k, 1, h));
            self.shadow.elapsed_ns += (h * 1e9).round() as u64;
            self.report.calls += 2 + 2; // set, step, the two output reads
        }
        if rows != reference {
            self.violation(format!(
                "episode {}: the run with refused calls differs from a clean run",
                self.report.reference_episodes
            ));
        }
    }
}

/// The setter of an FMI 3.0 type.
fn setter_name(ty: Type3) -> &'static str {
    match ty {
        Type3::Float64 => "fmi3SetFloat64",
        Type3::Int32 => "fmi3SetInt32",
        Type3::Int64 => "fmi3SetInt64",
        Type3::Boolean => "fmi3SetBoolean",
    }
}

/// Call one of [`NO_VARIABLES`] with `n` references (`n` values).
///
/// # Safety
/// `c` is a live instance or NULL; `vrs` has `n` elements or is NULL with
/// `n = 0`; `buf` has room for `n` values of any type, `sizes` for `n`.
unsafe fn call_no_variables(
    api: &Api3,
    c: Inst,
    function: &str,
    vrs: *const u32,
    n: usize,
    buf: *mut u8,
    sizes: *mut usize,
) -> i32 {
    // SAFETY: the caller's contract.
    unsafe {
        match function {
            "fmi3GetFloat32" => (api.get_float32)(c, vrs, n, buf as *mut f32, n),
            "fmi3GetInt8" => (api.get_int8)(c, vrs, n, buf as *mut i8, n),
            "fmi3GetUInt8" => (api.get_uint8)(c, vrs, n, buf, n),
            "fmi3GetInt16" => (api.get_int16)(c, vrs, n, buf as *mut i16, n),
            "fmi3GetUInt16" => (api.get_uint16)(c, vrs, n, buf as *mut u16, n),
            "fmi3GetUInt32" => (api.get_uint32)(c, vrs, n, buf as *mut u32, n),
            "fmi3GetUInt64" => (api.get_uint64)(c, vrs, n, buf as *mut u64, n),
            "fmi3GetString" => (api.get_string)(c, vrs, n, buf as *mut *const c_char, n),
            "fmi3GetBinary" => (api.get_binary)(c, vrs, n, sizes, buf as *mut *const u8, n),
            "fmi3SetFloat32" => (api.set_float32)(c, vrs, n, buf as *const f32, n),
            "fmi3SetInt8" => (api.set_int8)(c, vrs, n, buf as *const i8, n),
            "fmi3SetUInt8" => (api.set_uint8)(c, vrs, n, buf, n),
            "fmi3SetInt16" => (api.set_int16)(c, vrs, n, buf as *const i16, n),
            "fmi3SetUInt16" => (api.set_uint16)(c, vrs, n, buf as *const u16, n),
            "fmi3SetUInt32" => (api.set_uint32)(c, vrs, n, buf as *const u32, n),
            "fmi3SetUInt64" => (api.set_uint64)(c, vrs, n, buf as *const u64, n),
            "fmi3SetString" => {
                let empty = [c"".as_ptr(); 1];
                (api.set_string)(c, vrs, n, empty.as_ptr(), n)
            }
            _ => (api.set_binary)(c, vrs, n, sizes, buf as *const *const u8, n),
        }
    }
}

/// Fuzz the FMI 3.0 interface of the binary of `M` at `library` with
/// `cfg.calls` calls (seeded by `cfg.seed`; `cfg.accepts_step`,
/// `cfg.diverging`, `cfg.foreign_blobs`, `cfg.max_accepted_step`,
/// `cfg.episode_interval` and `cfg.reference_steps` as for the FMI 2.0
/// fuzzer; the foreign blobs may come from either interface, the format is
/// shared).
pub fn fuzz3<M: Model>(library: &Path, cfg: &FuzzConfig) -> Fuzz3Report {
    let started = Instant::now();
    let lib = load3(library);
    let token = CString::new(instantiation_token::<M>()).expect("no NUL in the token");
    let iface = Interface::<M>::new();
    let h = M::DEFAULT_EXPERIMENT.step_size;
    // The clean run every reference episode must reproduce.
    let clean = Instance3::instantiate(&lib, "clean", token.to_str().unwrap(), false)
        .unwrap_or_else(|log| panic!("fmi3InstantiateCoSimulation: {log:?}"));
    assert_eq!(clean.initialize(), Status::Ok, "{:?}", clean.take_log());
    let reference = run(&clean, &iface, 0, 0, cfg.reference_steps, h);
    drop(clean);
    let s = Instance3::instantiate(&lib, "fuzz", token.to_str().unwrap(), true)
        .unwrap_or_else(|log| panic!("fmi3InstantiateCoSimulation: {log:?}"));
    let mut f = Fuzzer::<M> {
        lib: &lib,
        cfg,
        token,
        rng: Rng::new(cfg.seed),
        vars: variables3::<M>(),
        iface,
        s,
        shadow: Shadow::NEW,
        handles: Vec::new(),
        stale: Vec::new(),
        blobs: Vec::new(),
        diverging: false,
        report: Fuzz3Report {
            model: M::MODEL_IDENTIFIER,
            seed: cfg.seed,
            calls: 0,
            violations: 0,
            messages: Vec::new(),
            reference_episodes: 0,
            status_counts: BTreeMap::new(),
            state_counts: BTreeMap::new(),
            refusals_checked: 0,
            instances: 1,
            duration: Duration::ZERO,
        },
    };
    let mut next_episode = cfg.episode_interval;
    while f.report.calls < cfg.calls {
        f.random_call();
        if f.report.calls >= next_episode {
            f.episode(&reference);
            next_episode = f.report.calls + cfg.episode_interval;
        }
    }
    f.episode(&reference);
    // The last instance's outputs are still readable.
    let _ = observe(&f.s, &f.iface);
    f.report.duration = started.elapsed();
    f.report
}
