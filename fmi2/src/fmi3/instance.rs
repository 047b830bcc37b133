//! An FMI 3.0 instance: the version-neutral [`Instance`] plus the FMI 3.0
//! view of the variable table (arrays, enumerations, one value-reference
//! space for all types). Safe Rust; [`super::ffi`] turns C arguments into slices.

use crate::ffi::Handle;
use crate::instance::{read_boolean, read_integer, read_real, Api, Instance, Pending, Span};
use crate::model::{Model, StepOutcome};
use crate::state_machine::allowed;
use crate::types::Status;
use crate::variables::{Access, Variable, FMI3_TIME_VALUE_REFERENCE as TIME};

/// The FMI 3.0 names.
pub static FMI3: Api = Api {
    set_debug_logging: "fmi3SetDebugLogging",
    setup_experiment: "fmi3EnterInitializationMode",
    enter_initialization_mode: "fmi3EnterInitializationMode",
    exit_initialization_mode: "fmi3ExitInitializationMode",
    terminate: "fmi3Terminate",
    reset: "fmi3Reset",
    get_fmu_state: "fmi3GetFMUState",
    set_fmu_state: "fmi3SetFMUState",
    free_fmu_state: "fmi3FreeFMUState",
    serialized_size: "fmi3SerializedFMUStateSize",
    serialize: "fmi3SerializeFMUState",
    deserialize: "fmi3DeserializeFMUState",
    do_step: "fmi3DoStep",
    step_mode: "StepMode",
    step_terminating: "StepMode (termination requested)",
};

/// The FMI 3.0 type of a table row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type3 {
    Float64,
    Int32,
    /// An Integer row with named codes, accessed as Int64 in FMI 3.0.
    Enumeration,
    Boolean,
}

impl Type3 {
    pub fn of<M>(variable: &Variable<M>) -> Type3 {
        match variable.access {
            Access::Real { .. } => Type3::Float64,
            Access::Integer { .. } if variable.enumeration.is_some() => Type3::Enumeration,
            Access::Integer { .. } => Type3::Int32,
            Access::Boolean { .. } => Type3::Boolean,
        }
    }

    /// The name in "no ... variable has it" log lines.
    fn name(self) -> &'static str {
        match self {
            Type3::Float64 => "Float64",
            Type3::Int32 => "Int32",
            Type3::Enumeration => "Int64 (Enumeration)",
            Type3::Boolean => "Boolean",
        }
    }
}

/// FMI 3.0 value reference -> its type and rows, dense by reference.
struct Index3 {
    entries: Vec<Option<(Type3, Span)>>,
}

impl Index3 {
    fn new<M: Model>() -> Index3 {
        let table = M::VARIABLES;
        let len = table
            .iter()
            .map(|v| v.value_reference as usize + 1)
            .max()
            .unwrap_or(0);
        let mut entries = vec![None; len];
        for (row, v) in table.iter().enumerate() {
            let vr = v.value_reference;
            let array = M::ARRAYS.iter().find(|a| {
                (a.first_value_reference..a.first_value_reference + a.len as u32).contains(&vr)
            });
            let span = match array {
                // The array's first element stands for the whole array.
                Some(a) if a.first_value_reference == vr => Span {
                    first_row: row,
                    len: a.len,
                    array: Some(a),
                },
                // The other elements have no FMI 3.0 reference of their own.
                Some(_) => continue,
                None => Span::scalar(row),
            };
            entries[vr as usize] = Some((Type3::of(v), span));
        }
        Index3 { entries }
    }

    fn lookup(&self, ty: Type3, vr: u32) -> Option<Span> {
        match self.entries.get(vr as usize) {
            Some(Some((t, span))) if *t == ty => Some(*span),
            _ => None,
        }
    }
}

/// One FMI 3.0 co-simulation instance.
pub struct Instance3<M: Model> {
    core: Instance<M>,
    index: Index3,
}

impl<M: Model> Handle for Instance3<M> {
    type Model = M;
    fn core(&mut self) -> &mut Instance<M> {
        &mut self.core
    }
}

impl<M: Model> Instance3<M> {
    pub fn new(core: Instance<M>) -> Instance3<M> {
        Instance3 {
            core,
            index: Index3::new::<M>(),
        }
    }

    /// `fmi3EnterInitializationMode`: the FMI 2.0 `fmi2SetupExperiment` and
    /// `fmi2EnterInitializationMode` in one call; nothing changes if refused.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        match self.core.setup_experiment(tolerance, start_time, stop_time) {
            Status::Ok => self.core.enter_initialization_mode(),
            refused => refused,
        }
    }

    fn get<T>(
        &mut self,
        function: &str,
        ty: Type3,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Variable<M>, &M) -> T,
    ) -> Status {
        let index = &self.index;
        let resolve = move |_: &Instance<M>, vr| index.lookup(ty, vr);
        self.core
            .get_elements(function, ty.name(), vrs, resolve, out, read)
    }

    fn set(
        &mut self,
        function: &str,
        ty: Type3,
        vrs: &[u32],
        n_values: usize,
        value_at: impl Fn(usize) -> Pending,
    ) -> Status {
        let index = &self.index;
        let resolve = move |_: &Instance<M>, vr| index.lookup(ty, vr);
        self.core
            .set_elements(function, ty.name(), vrs, resolve, n_values, value_at)
    }

    /// The table's Float64 variables and the independent variable `time`
    /// (the FMU time), which is no table row.
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        const F: &str = "fmi3GetFloat64";
        if !vrs.contains(&TIME) {
            return self.get(F, Type3::Float64, vrs, out, read_real);
        }
        if !self.core.allowed(F, allowed::GET) {
            return Status::Error;
        }
        // Count first (nothing is written on a refused call), then read each
        // reference in turn; only `time` is not a table read.
        let mut total = 0;
        for &vr in vrs {
            total += match vr {
                TIME => 1,
                _ => match self.index.lookup(Type3::Float64, vr) {
                    Some(span) => span.len,
                    None => {
                        return self.core.fail(format_args!(
                            "{F}: unknown value reference {vr} (no Float64 variable has it)"
                        ))
                    }
                },
            };
        }
        if total != out.len() {
            return self.core.fail(format_args!(
                "{F}: nValues = {} but the {} value references hold {total} values",
                out.len(),
                vrs.len()
            ));
        }
        let mut position = 0;
        for &vr in vrs {
            if vr == TIME {
                out[position] = self.core.time();
                position += 1;
                continue;
            }
            let len = self.index.lookup(Type3::Float64, vr).map_or(0, |s| s.len);
            let status = self.get(
                F,
                Type3::Float64,
                &[vr],
                &mut out[position..position + len],
                read_real,
            );
            if status != Status::Ok {
                return status;
            }
            position += len;
        }
        Status::Ok
    }

    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get("fmi3GetInt32", Type3::Int32, vrs, out, read_integer)
    }

    /// Enumerations are the only Int64 variables.
    pub fn get_int64(&mut self, vrs: &[u32], out: &mut [i64]) -> Status {
        self.get("fmi3GetInt64", Type3::Enumeration, vrs, out, |v, m| {
            i64::from(read_integer(v, m))
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [u8]) -> Status {
        self.get("fmi3GetBoolean", Type3::Boolean, vrs, out, |v, m| {
            u8::from(read_boolean(v, m))
        })
    }

    /// The independent variable `time` cannot be set (the FMU keeps its own clock).
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        const F: &str = "fmi3SetFloat64";
        if vrs.contains(&TIME) {
            if !self.core.allowed(F, allowed::SET) {
                return Status::Error;
            }
            return self.core.fail(format_args!(
                "{F}: variable time (vr {TIME}) is the independent variable and cannot be set"
            ));
        }
        self.set(F, Type3::Float64, vrs, values.len(), |i| {
            Pending::Real(values[i])
        })
    }

    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set("fmi3SetInt32", Type3::Int32, vrs, values.len(), |i| {
            Pending::Integer(values[i])
        })
    }

    /// An Int64 outside the model's 32-bit range is refused like any other
    /// out-of-range value.
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> Status {
        self.set("fmi3SetInt64", Type3::Enumeration, vrs, values.len(), |i| {
            Pending::Integer64(values[i])
        })
    }

    /// Any non-zero byte counts as true.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[u8]) -> Status {
        self.set("fmi3SetBoolean", Type3::Boolean, vrs, values.len(), |i| {
            Pending::Boolean(values[i] != 0)
        })
    }

    /// A getter or setter of a type that no variable has: only an empty
    /// reference list succeeds.
    pub fn no_variables_of_type(&mut self, function: &str, vrs: &[u32], mask: u8) -> Status {
        if !self.core.allowed(function, mask) {
            return Status::Error;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.core.fail(format_args!(
                "{function}: unknown value reference {vr} (this FMU has no variables of this type)"
            )),
        }
    }

    /// `fmi3DoStep`: the status and whether the model asked to stop
    /// (`terminateSimulation`). A step that ends the simulation completed, so
    /// its status is `fmi3OK`.
    pub fn do_step(&mut self, current: f64, size: f64) -> (Status, bool) {
        match self.core.step(current, size) {
            Ok(StepOutcome::Continue) => (Status::Ok, false),
            Ok(StepOutcome::Terminate) => (Status::Ok, true),
            Err(status) => (status, false),
        }
    }

    /// The FMU's own time (`lastSuccessfulTime`).
    pub fn time(&self) -> f64 {
        self.core.time()
    }

    /// Log and refuse an optional capability that the description declares absent.
    pub fn unsupported(&mut self, function: &str, mask: u8, capability: &str) -> Status {
        self.core.unsupported(function, mask, capability)
    }
}
