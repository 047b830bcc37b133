//! A model instance behind the FMI API: state machine, value access by value
//! reference, stepping with exact time bookkeeping, and FMU state snapshots.
//! Everything here is safe Rust; [`crate::ffi`] turns C arguments into slices.

use crate::fmu_state::{self, StateError, StateReader, StateWriter};
use crate::logger::Logger;
use crate::model::{Model, Step, StepError, StepOutcome};
use crate::state_machine::{allowed, MachineState};
use crate::types::Status;
use crate::variables::{Access, ArrayVariable, OutOfRange, VarType, Variable};

/// Tolerance between the importer's `currentCommunicationPoint` and the FMU's
/// own time: masters accumulate `t += h` in floating point (Reference FMUs
/// accept the same absolute or relative difference).
pub const TIME_TOLERANCE: f64 = 1e-5;

const NS_PER_S: f64 = 1e9;

/// Largest FMU time the core keeps, in nanoseconds since the start time
/// (about 146 years): `fmi2DoStep` refuses to go further, and
/// `fmi2DeSerializeFMUstate` refuses states beyond it.
const MAX_ELAPSED_NS: u64 = 1 << 62;

/// The C names an [`Instance`] uses in its log lines: each FMI version's
/// layer hands its own table to the instance it creates.
#[derive(Debug)]
pub struct Api {
    pub set_debug_logging: &'static str,
    /// FMI 2.0 `fmi2SetupExperiment`; FMI 3.0 passes the experiment to
    /// `fmi3EnterInitializationMode`.
    pub setup_experiment: &'static str,
    pub enter_initialization_mode: &'static str,
    pub exit_initialization_mode: &'static str,
    pub terminate: &'static str,
    pub reset: &'static str,
    pub get_fmu_state: &'static str,
    pub set_fmu_state: &'static str,
    pub free_fmu_state: &'static str,
    pub serialized_size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
    pub do_step: &'static str,
    /// The standard's name of [`MachineState::StepComplete`].
    pub step_mode: &'static str,
    /// ... and of [`MachineState::StepFailed`] (after the model asked to stop).
    pub step_terminating: &'static str,
}

impl Api {
    /// The standard's name of a state, for "illegal call sequence" lines.
    pub fn state_name(&self, state: MachineState) -> &'static str {
        match state {
            MachineState::StepComplete => self.step_mode,
            MachineState::StepFailed => self.step_terminating,
            other => other.name(),
        }
    }
}

/// The FMI 2.0 names.
pub static FMI2: Api = Api {
    set_debug_logging: "fmi2SetDebugLogging",
    setup_experiment: "fmi2SetupExperiment",
    enter_initialization_mode: "fmi2EnterInitializationMode",
    exit_initialization_mode: "fmi2ExitInitializationMode",
    terminate: "fmi2Terminate",
    reset: "fmi2Reset",
    get_fmu_state: "fmi2GetFMUstate",
    set_fmu_state: "fmi2SetFMUstate",
    free_fmu_state: "fmi2FreeFMUstate",
    serialized_size: "fmi2SerializedFMUstateSize",
    serialize: "fmi2SerializeFMUstate",
    deserialize: "fmi2DeSerializeFMUstate",
    do_step: "fmi2DoStep",
    step_mode: "StepComplete",
    step_terminating: "StepFailed",
};

/// Table rows that one value reference addresses: a scalar, or the
/// consecutive element rows of an FMI 3.0 array.
#[derive(Clone, Copy, Debug)]
pub struct Span {
    pub first_row: usize,
    pub len: usize,
    pub array: Option<&'static ArrayVariable>,
}

impl Span {
    pub fn scalar(row: usize) -> Span {
        Span {
            first_row: row,
            len: 1,
            array: None,
        }
    }
}

/// "name (vr N)" or "array[k] (vr N)" in a log line, formatted only when logged.
struct Label<'a, M> {
    variable: &'a Variable<M>,
    span: Span,
    element: usize,
}

impl<M> std::fmt::Display for Label<'_, M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.span.array {
            Some(a) => write!(
                f,
                "{}[{}] (vr {})",
                a.name, self.element, a.first_value_reference
            ),
            None => write!(
                f,
                "{} (vr {})",
                self.variable.name, self.variable.value_reference
            ),
        }
    }
}

/// Everything that a snapshot restores: the model and the core's bookkeeping.
#[derive(Clone)]
pub struct Snapshot<M> {
    model: M,
    machine: MachineState,
    start_time: f64,
    stop_time: Option<f64>,
    elapsed_ns: u64,
    terminated: bool,
    /// `fmi2ExitInitializationMode` succeeded since instantiation or the last
    /// reset: only then does the model hold an internal state worth saving.
    initialized: bool,
}

/// Value reference -> table row, one dense map per base type.
struct VariableIndex {
    real: Vec<u16>,
    integer: Vec<u16>,
    boolean: Vec<u16>,
}

const NONE: u16 = u16::MAX;

impl VariableIndex {
    fn new<M>(table: &[Variable<M>]) -> VariableIndex {
        // Sized in one pass, filled in a second: one allocation per type
        // (this runs in every fmi2Instantiate).
        let len = |ty: VarType| {
            table
                .iter()
                .filter(|v| v.var_type() == ty)
                .map(|v| v.value_reference as usize + 1)
                .max()
                .unwrap_or(0)
        };
        let mut index = VariableIndex {
            real: vec![NONE; len(VarType::Real)],
            integer: vec![NONE; len(VarType::Integer)],
            boolean: vec![NONE; len(VarType::Boolean)],
        };
        for (row, v) in table.iter().enumerate() {
            let map = match v.var_type() {
                VarType::Real => &mut index.real,
                VarType::Integer => &mut index.integer,
                VarType::Boolean => &mut index.boolean,
            };
            map[v.value_reference as usize] = row as u16;
        }
        index
    }

    fn row(&self, ty: VarType, vr: u32) -> Option<usize> {
        let map = match ty {
            VarType::Real => &self.real,
            VarType::Integer => &self.integer,
            VarType::Boolean => &self.boolean,
        };
        match map.get(vr as usize) {
            Some(&row) if row != NONE => Some(row as usize),
            _ => None,
        }
    }
}

/// One FMU instance.
pub struct Instance<M: Model> {
    model: M,
    machine: MachineState,
    pub(crate) logger: Logger,
    api: &'static Api,
    resource_location: Option<String>,
    start_time: f64,
    stop_time: Option<f64>,
    elapsed_ns: u64,
    terminated: bool,
    /// See [`Snapshot::initialized`].
    initialized: bool,
    index: VariableIndex,
    snapshots: Vec<Box<Snapshot<M>>>,
    /// Before initialization ends, outputs are computed on demand from the
    /// current parameters and inputs; this marks them out of date.
    initial_outputs_stale: bool,
}

/// A value that passed validation and waits to be applied.
#[derive(Clone, Copy)]
pub enum Pending {
    Real(f64),
    Integer(i32),
    /// An FMI 3.0 Int64 for an Integer row: stored as `Integer` if it fits.
    Integer64(i64),
    Boolean(bool),
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate` after the C strings were read. Checks GUID and type.
    pub fn instantiate(
        guid: Option<&str>,
        fmu_type: i32,
        resource_location: Option<String>,
        mut logger: Logger,
    ) -> Option<Instance<M>> {
        if fmu_type != crate::types::FMI2_CO_SIMULATION {
            logger.error(format_args!(
                "fmi2Instantiate: fmuType = {fmu_type} is not supported: {} is a co-simulation FMU \
                 (fmi2CoSimulation = 1)",
                M::MODEL_IDENTIFIER
            ));
            return None;
        }
        let expected = M::GUID;
        match guid {
            Some(g) if g == expected => {}
            other => {
                logger.error(format_args!(
                    "fmi2Instantiate: fmuGUID = {} does not match {}'s GUID {expected}; \
                     the modelDescription.xml and the binary are from different builds",
                    other.unwrap_or("NULL"),
                    M::MODEL_IDENTIFIER
                ));
                return None;
            }
        }
        Some(Instance::new(&FMI2, resource_location, logger))
    }

    /// An instance in the Instantiated state that logs with `api`'s names;
    /// the caller has checked the instantiation arguments.
    pub fn new(
        api: &'static Api,
        resource_location: Option<String>,
        logger: Logger,
    ) -> Instance<M> {
        Instance {
            model: M::new(),
            machine: MachineState::Instantiated,
            logger,
            api,
            resource_location,
            start_time: 0.0,
            stop_time: None,
            elapsed_ns: 0,
            terminated: false,
            initialized: false,
            index: VariableIndex::new(M::VARIABLES),
            snapshots: Vec::new(),
            initial_outputs_stale: true,
        }
    }

    pub fn api(&self) -> &'static Api {
        self.api
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn machine_state(&self) -> MachineState {
        self.machine
    }

    pub fn resource_location(&self) -> Option<&str> {
        self.resource_location.as_deref()
    }

    /// The FMU's own time: start time plus whole nanoseconds stepped.
    pub fn time(&self) -> f64 {
        self.start_time + self.elapsed_ns as f64 / NS_PER_S
    }

    pub fn elapsed_ns(&self) -> u64 {
        self.elapsed_ns
    }

    /// Mark the instance unusable after a caught panic.
    pub(crate) fn enter_error_state(&mut self) {
        self.machine = MachineState::Error;
    }

    /// Log "illegal call sequence" unless the current state is in `mask`.
    pub(crate) fn allowed(&mut self, function: &str, mask: u8) -> bool {
        if self.machine.is_in(mask) {
            return true;
        }
        self.logger.error(format_args!(
            "{function}: illegal call sequence (state {})",
            self.api.state_name(self.machine)
        ));
        false
    }

    pub(crate) fn fail(&mut self, args: std::fmt::Arguments<'_>) -> Status {
        self.logger.error(args);
        Status::Error
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let f = self.api.set_debug_logging;
        if !self.allowed(f, allowed::SET_DEBUG_LOGGING) {
            return Status::Error;
        }
        match self.logger.set_debug_logging(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(format_args!("{f}: {e}")),
        }
    }

    pub fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        let f = self.api.setup_experiment;
        if !self.allowed(f, allowed::SETUP_EXPERIMENT) {
            return Status::Error;
        }
        if !start_time.is_finite() {
            return self.fail(format_args!("{f}: startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.fail(format_args!(
                    "{f}: stopTime = {stop} must be finite and >= startTime = {start_time}"
                ));
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.elapsed_ns = 0;
        self.initial_outputs_stale = true;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if !self.allowed(
            self.api.enter_initialization_mode,
            allowed::ENTER_INITIALIZATION_MODE,
        ) {
            return Status::Error;
        }
        self.machine = MachineState::InitializationMode;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = self.api.exit_initialization_mode;
        if !self.allowed(f, allowed::EXIT_INITIALIZATION_MODE) {
            return Status::Error;
        }
        match self.model.initialize(self.start_time, &mut self.logger) {
            Ok(()) => {
                self.machine = MachineState::StepComplete;
                self.initialized = true;
                Status::Ok
            }
            // Stay in initialization mode: the importer may fix the parameter and retry.
            Err(e) => self.fail(format_args!("{f}: {e}")),
        }
    }

    pub fn terminate(&mut self) -> Status {
        if !self.allowed(self.api.terminate, allowed::TERMINATE) {
            return Status::Error;
        }
        self.machine = MachineState::Terminated;
        Status::Ok
    }

    /// `fmi2Reset`: rebuild the model from its defaults (RNG included) and
    /// return to Instantiated. Snapshots held by the importer stay valid.
    pub fn reset(&mut self) -> Status {
        if !self.allowed(self.api.reset, allowed::RESET) {
            return Status::Error;
        }
        self.model = M::new();
        self.machine = MachineState::Instantiated;
        self.start_time = 0.0;
        self.stop_time = None;
        self.elapsed_ns = 0;
        self.terminated = false;
        self.initialized = false;
        self.initial_outputs_stale = true;
        Status::Ok
    }

    /// Importers read initial outputs in Initialization Mode (libcosim,
    /// OMSimulator, FMPy's master): compute them from the values set so far.
    /// A parameter error is reported by `fmi2ExitInitializationMode`, not here.
    fn refresh_initial_outputs(&mut self) {
        let before_initialization = matches!(
            self.machine,
            MachineState::Instantiated | MachineState::InitializationMode
        );
        if before_initialization && self.initial_outputs_stale {
            let mut silent = Logger::silent();
            if self.model.initialize(self.start_time, &mut silent).is_ok() {
                self.initial_outputs_stale = false;
            }
        }
    }

    /// The rows behind each reference, or the first unknown reference.
    /// Also returns the number of values the references hold.
    fn resolve_all(
        &self,
        vrs: &[u32],
        resolve: &impl Fn(&Self, u32) -> Option<Span>,
    ) -> Result<usize, u32> {
        let mut total = 0;
        for &vr in vrs {
            total += resolve(self, vr).ok_or(vr)?.len;
        }
        Ok(total)
    }

    fn unknown_reference(&mut self, function: &str, type_name: &str, vr: u32) -> Status {
        self.fail(format_args!(
            "{function}: unknown value reference {vr} (no {type_name} variable has it)"
        ))
    }

    /// Check the call's state, its references and that `n_values` is what
    /// they hold; logs and returns `false` otherwise.
    fn check_references(
        &mut self,
        function: &str,
        type_name: &str,
        mask: u8,
        vrs: &[u32],
        n_values: usize,
        resolve: &impl Fn(&Self, u32) -> Option<Span>,
    ) -> bool {
        if !self.allowed(function, mask) {
            return false;
        }
        match self.resolve_all(vrs, resolve) {
            Err(vr) => {
                self.unknown_reference(function, type_name, vr);
                false
            }
            Ok(total) if total != n_values => {
                self.logger.error(format_args!(
                    "{function}: nValues = {n_values} but the {} value references hold \
                     {total} values",
                    vrs.len()
                ));
                false
            }
            Ok(_) => true,
        }
    }

    /// Read the values behind `vrs` (each reference resolved to its rows by
    /// `resolve`) into `out`; on a refused call nothing is written.
    pub fn get_elements<T>(
        &mut self,
        function: &str,
        type_name: &str,
        vrs: &[u32],
        resolve: impl Fn(&Self, u32) -> Option<Span>,
        out: &mut [T],
        read: impl Fn(&Variable<M>, &M) -> T,
    ) -> Status {
        if !self.check_references(function, type_name, allowed::GET, vrs, out.len(), &resolve) {
            return Status::Error;
        }
        self.refresh_initial_outputs();
        let mut slots = out.iter_mut();
        for &vr in vrs {
            let span = resolve(self, vr).expect("checked above");
            for v in &M::VARIABLES[span.first_row..span.first_row + span.len] {
                if let Some(slot) = slots.next() {
                    *slot = read(v, &self.model);
                }
            }
        }
        Status::Ok
    }

    /// Validate every value first, then apply them all: a refused call changes
    /// nothing. Clamped values (variables declared with `clamp`) give a warning.
    /// References and values are checked in call order, so the first problem
    /// in the list is the one reported.
    pub fn set_elements(
        &mut self,
        function: &str,
        type_name: &str,
        vrs: &[u32],
        resolve: impl Fn(&Self, u32) -> Option<Span>,
        n_values: usize,
        value_at: impl Fn(usize) -> Pending,
    ) -> Status {
        if !self.allowed(function, allowed::SET) {
            return Status::Error;
        }
        let count_mismatch = |instance: &mut Self, total: usize| {
            instance.fail(format_args!(
                "{function}: nValues = {n_values} but the {} value references hold {total} \
                 values",
                vrs.len()
            ))
        };
        let mut status = Status::Ok;
        let mut i = 0;
        for &vr in vrs {
            let Some(span) = resolve(self, vr) else {
                return self.unknown_reference(function, type_name, vr);
            };
            if i + span.len > n_values {
                return match self.resolve_all(vrs, &resolve) {
                    Ok(total) => count_mismatch(self, total),
                    Err(unknown) => self.unknown_reference(function, type_name, unknown),
                };
            }
            for element in 0..span.len {
                let variable = &M::VARIABLES[span.first_row + element];
                let label = Label {
                    variable,
                    span,
                    element,
                };
                match check_value(variable, self.machine, value_at(i), self.api.reset) {
                    Ok((_, None)) => {}
                    Ok((_, Some((value, lo, hi, clamped)))) => {
                        self.logger.warning(format_args!(
                            "{function}: variable {label} = {value} is outside [{lo}, {hi}]; \
                             clamped to {clamped}"
                        ));
                        status = Status::Warning;
                    }
                    Err(refusal) => {
                        return self.fail(format_args!("{function}: variable {label} {refusal}"))
                    }
                }
                i += 1;
            }
        }
        if i != n_values {
            return count_mismatch(self, i);
        }
        let mut i = 0;
        for &vr in vrs {
            let span = resolve(self, vr).expect("checked above");
            for v in &M::VARIABLES[span.first_row..span.first_row + span.len] {
                let Ok((value, _)) = check_value(v, self.machine, value_at(i), self.api.reset)
                else {
                    unreachable!("checked above")
                };
                apply(v, &mut self.model, value);
                i += 1;
            }
        }
        self.initial_outputs_stale |= !vrs.is_empty();
        status
    }

    /// FMI 2.0: one table row per value reference of base type `ty`.
    fn scalar(ty: VarType) -> impl Fn(&Self, u32) -> Option<Span> {
        move |instance, vr| instance.index.row(ty, vr).map(Span::scalar)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get_elements(
            "fmi2GetReal",
            "Real",
            vrs,
            Self::scalar(VarType::Real),
            out,
            read_real,
        )
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        let resolve = Self::scalar(VarType::Integer);
        self.get_elements("fmi2GetInteger", "Integer", vrs, resolve, out, read_integer)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        let resolve = Self::scalar(VarType::Boolean);
        self.get_elements("fmi2GetBoolean", "Boolean", vrs, resolve, out, |v, m| {
            read_boolean(v, m) as i32
        })
    }

    /// There are no String variables: any reference is unknown.
    pub fn get_or_set_string(&mut self, function: &str, vrs: &[u32], mask: u8) -> Status {
        if !self.allowed(function, mask) {
            return Status::Error;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.fail(format_args!(
                "{function}: unknown value reference {vr} (this FMU has no String variables)"
            )),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let resolve = Self::scalar(VarType::Real);
        self.set_elements("fmi2SetReal", "Real", vrs, resolve, values.len(), |i| {
            Pending::Real(values[i])
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        let resolve = Self::scalar(VarType::Integer);
        self.set_elements(
            "fmi2SetInteger",
            "Integer",
            vrs,
            resolve,
            values.len(),
            |i| Pending::Integer(values[i]),
        )
    }

    /// Any non-zero `fmi2Boolean` counts as true, as in C.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        let resolve = Self::scalar(VarType::Boolean);
        self.set_elements(
            "fmi2SetBoolean",
            "Boolean",
            vrs,
            resolve,
            values.len(),
            |i| Pending::Boolean(values[i] != 0),
        )
    }

    /// `fmi2DoStep`: a step that the model ends by asking to stop returns
    /// `fmi2Discard` (with `fmi2Terminated` from `fmi2GetBooleanStatus`).
    pub fn do_step(&mut self, current: f64, size: f64) -> Status {
        match self.step(current, size) {
            Ok(StepOutcome::Continue) => Status::Ok,
            Ok(StepOutcome::Terminate) => Status::Discard,
            Err(status) => status,
        }
    }

    /// Check the arguments against the FMU's own clock, then let the model
    /// advance. A refused step changes nothing; after
    /// [`StepOutcome::Terminate`] only termination, reset, getters and FMU
    /// state calls remain legal.
    pub fn step(&mut self, current: f64, size: f64) -> Result<StepOutcome, Status> {
        let f = self.api.do_step;
        if !self.allowed(f, allowed::DO_STEP) {
            return Err(Status::Error);
        }
        if !current.is_finite() || !size.is_finite() {
            return Err(self.fail(format_args!(
                "{f}: non-finite argument (currentCommunicationPoint = {current}, \
                 communicationStepSize = {size})"
            )));
        }
        if size <= 0.0 {
            return Err(self.fail(format_args!(
                "{f}: communicationStepSize = {size} must be positive"
            )));
        }
        let time = self.time();
        if (current - time).abs() > TIME_TOLERANCE * time.abs().max(1.0) {
            return Err(self.fail(format_args!(
                "{f}: currentCommunicationPoint = {current} does not match the FMU time {time}"
            )));
        }
        let size_ns = (size * NS_PER_S).round();
        if !(1.0..=1e18).contains(&size_ns) {
            return Err(self.fail(format_args!(
                "{f}: communicationStepSize = {size} is outside [1e-9, 1e9] s"
            )));
        }
        let size_ns = size_ns as u64;
        let Some(end_ns) = self
            .elapsed_ns
            .checked_add(size_ns)
            .filter(|&e| e <= MAX_ELAPSED_NS)
        else {
            return Err(self.fail(format_args!("{f}: the FMU time would overflow")));
        };
        if let Some(stop) = self.stop_time {
            let end = self.start_time + end_ns as f64 / NS_PER_S;
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(self.fail(format_args!(
                    "{f}: a step of {size} s from {time} would pass stopTime = {stop}"
                )));
            }
        }
        let step = Step {
            time,
            size: size_ns as f64 / NS_PER_S,
            elapsed_ns: self.elapsed_ns,
            size_ns,
        };
        match self.model.do_step(&step, &mut self.logger) {
            Ok(StepOutcome::Continue) => {
                self.elapsed_ns = end_ns;
                Ok(StepOutcome::Continue)
            }
            Ok(StepOutcome::Terminate) => {
                self.elapsed_ns = end_ns;
                self.terminated = true;
                self.machine = MachineState::StepFailed;
                self.logger.event(format_args!(
                    "{f}: the model requested termination at t = {}",
                    self.time()
                ));
                Ok(StepOutcome::Terminate)
            }
            Err(StepError::Rejected(reason)) => Err(self.fail(format_args!("{f}: {reason}"))),
            Err(StepError::Failed(reason)) => {
                self.machine = MachineState::Error;
                Err(self.fail(format_args!(
                    "{f}: {reason}; the instance is in the Error state ({} to recover)",
                    self.api.reset
                )))
            }
        }
    }

    /// `fmi2GetStatus` / `fmi2GetRealStatus` / ... share the state check.
    fn status_allowed(&mut self, function: &str) -> bool {
        self.allowed(function, allowed::GET_STATUS)
    }

    /// `fmi2GetStatus(fmi2DoStepStatus)`: only meaningful after `fmi2Pending`,
    /// which never happens, so the status is not available (`fmi2Discard`).
    pub fn get_status(&mut self, kind: i32) -> Status {
        const F: &str = "fmi2GetStatus";
        if !self.status_allowed(F) {
            return Status::Error;
        }
        self.logger.warning(format_args!(
            "{F}: status kind {kind} is not available: steps never return fmi2Pending"
        ));
        Status::Discard
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn get_real_status(&mut self, kind: i32) -> Result<f64, Status> {
        const F: &str = "fmi2GetRealStatus";
        if !self.status_allowed(F) {
            return Err(Status::Error);
        }
        if kind == crate::types::status_kind::LAST_SUCCESSFUL_TIME {
            return Ok(self.time());
        }
        self.logger.warning(format_args!(
            "{F}: status kind {kind} is not available (only fmi2LastSuccessfulTime = 2)"
        ));
        Err(Status::Discard)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`.
    pub fn get_boolean_status(&mut self, kind: i32) -> Result<bool, Status> {
        const F: &str = "fmi2GetBooleanStatus";
        if !self.status_allowed(F) {
            return Err(Status::Error);
        }
        if kind == crate::types::status_kind::TERMINATED {
            return Ok(self.terminated);
        }
        self.logger.warning(format_args!(
            "{F}: status kind {kind} is not available (only fmi2Terminated = 3)"
        ));
        Err(Status::Discard)
    }

    /// `fmi2GetIntegerStatus` / `fmi2GetStringStatus`: nothing is available.
    pub fn get_unavailable_status(&mut self, function: &str, kind: i32) -> Status {
        if !self.status_allowed(function) {
            return Status::Error;
        }
        self.logger.warning(format_args!(
            "{function}: status kind {kind} is not available"
        ));
        Status::Discard
    }

    /// Log and refuse an optional capability that the XML declares absent;
    /// `capability` says why (e.g. the attribute and where it is).
    pub fn unsupported(&mut self, function: &str, mask: u8, capability: &str) -> Status {
        if !self.allowed(function, mask) {
            return Status::Error;
        }
        self.fail(format_args!("{function}: not supported ({capability})"))
    }

    // ---- FMU state ------------------------------------------------------

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            machine: self.machine,
            start_time: self.start_time,
            stop_time: self.stop_time,
            elapsed_ns: self.elapsed_ns,
            terminated: self.terminated,
            initialized: self.initialized,
        }
    }

    /// Position of a snapshot that this instance handed out, by address only:
    /// a foreign or stale pointer is never dereferenced.
    fn find_snapshot(&self, handle: usize) -> Option<usize> {
        self.snapshots
            .iter()
            .position(|s| &**s as *const Snapshot<M> as usize == handle)
    }

    /// Store `snapshot` into the slot `handle` if it is ours, else in a new one.
    fn store_snapshot(&mut self, handle: usize, snapshot: Snapshot<M>) -> usize {
        match self.find_snapshot(handle) {
            Some(i) => {
                *self.snapshots[i] = snapshot;
                handle
            }
            None => {
                let boxed = Box::new(snapshot);
                let address = &*boxed as *const Snapshot<M> as usize;
                self.snapshots.push(boxed);
                address
            }
        }
    }

    fn known_snapshot(&mut self, function: &str, handle: usize) -> Option<usize> {
        let found = self.find_snapshot(handle);
        if found.is_none() {
            self.logger.error(format_args!(
                "{function}: FMUstate {handle:#x} was not created by this instance (or was freed)"
            ));
        }
        found
    }

    /// `fmi2GetFMUstate`: returns the handle; reuses `existing` if it is ours.
    pub fn get_fmu_state(&mut self, existing: usize) -> Result<usize, Status> {
        if !self.allowed(self.api.get_fmu_state, allowed::FMU_STATE) {
            return Err(Status::Error);
        }
        let snapshot = self.snapshot();
        Ok(self.store_snapshot(existing, snapshot))
    }

    pub fn set_fmu_state(&mut self, handle: usize) -> Status {
        let f = self.api.set_fmu_state;
        if !self.allowed(f, allowed::FMU_STATE) {
            return Status::Error;
        }
        let Some(i) = self.known_snapshot(f, handle) else {
            return Status::Error;
        };
        let s = (*self.snapshots[i]).clone();
        self.model = s.model;
        self.machine = s.machine;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.elapsed_ns = s.elapsed_ns;
        self.terminated = s.terminated;
        self.initialized = s.initialized;
        self.initial_outputs_stale = true;
        Status::Ok
    }

    /// `fmi2FreeFMUstate`; a NULL handle is a no-op.
    pub fn free_fmu_state(&mut self, handle: usize) -> Status {
        let f = self.api.free_fmu_state;
        if handle == 0 {
            return Status::Ok;
        }
        let Some(i) = self.known_snapshot(f, handle) else {
            return Status::Error;
        };
        self.snapshots.swap_remove(i);
        Status::Ok
    }

    fn serialize_snapshot(&self, s: &Snapshot<M>) -> Vec<u8> {
        let mut w = StateWriter::new();
        w.u8(s.machine.code());
        w.f64(s.start_time);
        w.bool(s.stop_time.is_some());
        w.f64(s.stop_time.unwrap_or(0.0));
        w.u64(s.elapsed_ns);
        w.bool(s.terminated);
        // Parameters and inputs through the table, then the model's internal
        // state if it has one: before fmi2ExitInitializationMode it is not
        // part of the FMU state (initialization recomputes it from the
        // parameters and inputs; it may not exist yet, or be left from
        // outputs computed with since-changed parameters).
        for v in M::VARIABLES.iter().filter(|v| v.is_settable()) {
            match v.access {
                Access::Real { get, .. } => w.f64(get(&s.model)),
                Access::Integer { get, .. } => w.i32(get(&s.model)),
                Access::Boolean { get, .. } => w.bool(get(&s.model)),
            }
        }
        if s.initialized {
            s.model.save_state(&mut w);
        }
        fmu_state::frame(M::GUID, M::STATE_VERSION, &w.into_bytes())
    }

    fn deserialize_snapshot(&self, blob: &[u8]) -> Result<Snapshot<M>, StateError> {
        let payload = fmu_state::unframe(M::GUID, M::STATE_VERSION, blob)?;
        let mut r = StateReader::new(payload);
        let code = r.u8("machine state")?;
        let machine = MachineState::from_code(code)
            .filter(|m| m.is_in(allowed::FMU_STATE))
            .ok_or_else(|| StateError(format!("machine state code {code} is not valid")))?;
        let start_time = r.finite_f64("start time")?;
        let has_stop = r.bool("stop time defined")?;
        let stop = r.f64("stop time")?;
        // The same rules as fmi2SetupExperiment and fmi2DoStep: a blob can
        // only hold a state that this FMU could have reached.
        let stop_time = if has_stop {
            if !stop.is_finite() || stop < start_time {
                return Err(StateError(format!(
                    "stop time {stop} is not finite or before the start time {start_time}"
                )));
            }
            Some(stop)
        } else {
            None
        };
        let elapsed_ns = r.u64("elapsed time")?;
        if elapsed_ns > MAX_ELAPSED_NS {
            return Err(StateError(format!(
                "elapsed time {elapsed_ns} ns exceeds the largest FMU time ({MAX_ELAPSED_NS} ns)"
            )));
        }
        let terminated = r.bool("terminated")?;
        // Only combinations this FMU can reach: the clock starts at
        // fmi2SetupExperiment, and fmi2Terminated comes with StepFailed.
        let reachable = match machine {
            MachineState::Instantiated | MachineState::InitializationMode => {
                elapsed_ns == 0 && !terminated
            }
            MachineState::StepComplete => !terminated,
            MachineState::StepFailed => terminated,
            _ => true,
        };
        if !reachable {
            return Err(StateError(format!(
                "machine state {} with elapsed time {elapsed_ns} ns and terminated = {terminated} \
                 is not a state this FMU can reach",
                machine.name()
            )));
        }
        let mut model = M::new();
        for v in M::VARIABLES.iter().filter(|v| v.is_settable()) {
            let value = match v.access {
                Access::Real { .. } => Pending::Real(r.f64(v.name)?),
                Access::Integer { .. } => Pending::Integer(r.i32(v.name)?),
                Access::Boolean { .. } => Pending::Boolean(r.bool(v.name)?),
            };
            // The same checks as the fmi2Set* functions before initialization, without clamping.
            match check_value(v, MachineState::Instantiated, value, self.api.reset) {
                Ok((value, None)) => apply(v, &mut model, value),
                Ok((_, Some(_))) | Err(_) => {
                    return Err(StateError(format!(
                        "variable {} has an invalid value in the blob",
                        v.name
                    )))
                }
            }
        }
        // The model state follows if the model was initialized: always in
        // StepComplete and StepFailed, never before initialization, and in
        // Terminated only if fmi2Terminate did not come right after
        // instantiation or fmi2Reset.
        let initialized = match machine {
            MachineState::Instantiated | MachineState::InitializationMode => false,
            MachineState::Terminated => r.finish().is_err(),
            _ => true,
        };
        if machine == MachineState::Terminated && !initialized && (elapsed_ns != 0 || terminated) {
            return Err(StateError::new(
                "a Terminated state without a model state must be one that was never initialized",
            ));
        }
        if initialized {
            model.load_state(&mut r)?;
        }
        r.finish()?;
        Ok(Snapshot {
            model,
            machine,
            start_time,
            stop_time,
            elapsed_ns,
            terminated,
            initialized,
        })
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_size(&mut self, handle: usize) -> Result<usize, Status> {
        let f = self.api.serialized_size;
        if !self.allowed(f, allowed::FMU_STATE) {
            return Err(Status::Error);
        }
        let i = self.known_snapshot(f, handle).ok_or(Status::Error)?;
        Ok(self.serialize_snapshot(&self.snapshots[i]).len())
    }

    /// `fmi2SerializeFMUstate` into `out`, which must hold the whole blob.
    pub fn serialize(&mut self, handle: usize, out: &mut [u8]) -> Status {
        let f = self.api.serialize;
        if !self.allowed(f, allowed::FMU_STATE) {
            return Status::Error;
        }
        let Some(i) = self.known_snapshot(f, handle) else {
            return Status::Error;
        };
        let blob = self.serialize_snapshot(&self.snapshots[i]);
        if out.len() < blob.len() {
            return self.fail(format_args!(
                "{f}: size = {} is smaller than the {} bytes of {}",
                out.len(),
                blob.len(),
                self.api.serialized_size
            ));
        }
        out[..blob.len()].copy_from_slice(&blob);
        Status::Ok
    }

    /// `fmi2DeSerializeFMUstate`: validate the whole blob, then store it as a
    /// snapshot (reusing `existing` if it is ours). A bad blob changes nothing.
    pub fn deserialize(&mut self, blob: &[u8], existing: usize) -> Result<usize, Status> {
        let f = self.api.deserialize;
        if !self.allowed(f, allowed::FMU_STATE) {
            return Err(Status::Error);
        }
        match self.deserialize_snapshot(blob) {
            Ok(snapshot) => Ok(self.store_snapshot(existing, snapshot)),
            Err(e) => {
                self.logger.error(format_args!(
                    "{f}: rejected a {}-byte blob: {e}",
                    blob.len()
                ));
                Err(Status::Error)
            }
        }
    }
}

/// The Real value of a Real row (the index maps Real references to Real rows only).
pub fn read_real<M>(v: &Variable<M>, m: &M) -> f64 {
    match v.access {
        Access::Real { get, .. } => get(m),
        _ => unreachable!("a Real row"),
    }
}

/// The value of an Integer row.
pub fn read_integer<M>(v: &Variable<M>, m: &M) -> i32 {
    match v.access {
        Access::Integer { get, .. } => get(m),
        _ => unreachable!("an Integer row"),
    }
}

/// The value of a Boolean row.
pub fn read_boolean<M>(v: &Variable<M>, m: &M) -> bool {
    match v.access {
        Access::Boolean { get, .. } => get(m),
        _ => unreachable!("a Boolean row"),
    }
}

/// Store a value that [`check_value`] accepted.
fn apply<M>(v: &Variable<M>, model: &mut M, value: Pending) {
    match (&v.access, value) {
        (Access::Real { set: Some(set), .. }, Pending::Real(x)) => set(model, x),
        (Access::Integer { set: Some(set), .. }, Pending::Integer(x)) => set(model, x),
        (Access::Boolean { set: Some(set), .. }, Pending::Boolean(x)) => set(model, x),
        _ => unreachable!("check_value accepts settable variables of the right type only"),
    }
}

/// Why a value cannot be stored; the text follows "variable NAME (vr N)".
enum Refusal {
    NotSettable(&'static str),
    /// (variability, causality, the reset function's name)
    FixedAfterInit(&'static str, &'static str, &'static str),
    NotFinite(f64),
    OutOfRange(f64, f64, f64),
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::NotSettable(causality) => {
                write!(f, "has causality {causality} and cannot be set")
            }
            Refusal::FixedAfterInit(variability, causality, reset) => write!(
                f,
                "is a {variability} {causality} and cannot be changed after initialization \
                 ({reset} first)"
            ),
            Refusal::NotFinite(x) => write!(f, "= {x} is not finite; value refused"),
            Refusal::OutOfRange(x, lo, hi) => {
                write!(f, "= {x} is outside [{lo}, {hi}]; value refused")
            }
        }
    }
}

/// (original, min, max, clamped) when a value was clamped.
type Clamped = Option<(f64, f64, f64, f64)>;

/// Decide what `value` becomes when set on `v` in state `machine`. Pure: the
/// caller logs, so validation and application can run the same check.
fn check_value<M>(
    v: &Variable<M>,
    machine: MachineState,
    value: Pending,
    reset: &'static str,
) -> Result<(Pending, Clamped), Refusal> {
    if !v.is_settable() {
        return Err(Refusal::NotSettable(v.causality.name()));
    }
    if machine == MachineState::StepComplete && !v.settable_while_stepping() {
        return Err(Refusal::FixedAfterInit(
            v.variability.name(),
            v.causality.name(),
            reset,
        ));
    }
    let (numeric, integer) = match value {
        Pending::Real(x) if !x.is_finite() => return Err(Refusal::NotFinite(x)),
        Pending::Real(x) => (x, false),
        Pending::Integer(i) => (i as f64, true),
        Pending::Integer64(i) => (i as f64, true),
        Pending::Boolean(_) => return Ok((value, None)),
    };
    let mut lo = v.min.unwrap_or(f64::NEG_INFINITY);
    let mut hi = v.max.unwrap_or(f64::INFINITY);
    if integer {
        // The model holds 32 bits, whatever the FMI type carried.
        lo = lo.max(i32::MIN as f64);
        hi = hi.min(i32::MAX as f64);
    }
    if (lo..=hi).contains(&numeric) {
        let stored = match value {
            Pending::Integer64(i) => Pending::Integer(i as i32),
            other => other,
        };
        return Ok((stored, None));
    }
    match v.out_of_range {
        OutOfRange::Reject => Err(Refusal::OutOfRange(numeric, lo, hi)),
        OutOfRange::Clamp => {
            let clamped = numeric.clamp(lo, hi);
            let stored = if integer {
                Pending::Integer(clamped as i32)
            } else {
                Pending::Real(clamped)
            };
            Ok((stored, Some((numeric, lo, hi, clamped))))
        }
    }
}
