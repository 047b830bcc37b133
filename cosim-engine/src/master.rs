//! The fixed-step Gauss-Seidel master of a plant and a heading controller:
//! the coupling of the Python master (`scripts/auvsim/cosim.py`, which stays
//! the reference), call for call and value for value, so that the two give
//! bit-identical results.
//!
//! A run: `fmi2Reset` of both instances (from the second run on); the
//! parameter groups in order (one setter call per type and group, types in
//! the order they first appear); `fmi2SetupExperiment` and
//! `fmi2EnterInitializationMode` of the plant, then of the controller; one
//! initialization exchange; `fmi2ExitInitializationMode` of the plant, then
//! of the controller; then at each communication point `t_k = t0 + k h`,
//! `k = 0 ..= n`:
//!
//! 1. read the plant outputs (Real, Integer, Boolean);
//! 2. set the controller's `heading_reference` and `heading_measured` (the
//!    plant's measured heading, converted to canonical radians in [0, 2 pi)
//!    if the connection map says so), then its `sea_state` if the code
//!    changed (or was not set since the reset);
//! 3. read the controller outputs;
//! 4. set the plant's rudder input (converted to the vendor's units) and its
//!    sea state under the same rule;
//! 5. record row `k / record_stride` of every block when `record_stride`
//!    divides `k`;
//! 6. if `k < n`: `fmi2DoStep(t_k, h, fmi2True)` of the controller, then of
//!    the plant.
//!
//! Both instances are terminated at the end, also after a failure. A call
//! returning a status above `fmi2Warning`, or a non-finite coupled value,
//! stops the run with a [`RunFailure`] that names the phase, the step, the
//! time, the function and the FMUs' log lines.

use crate::description::VarType;
use crate::fmu::{log_suffix, status_name, Fmu, WARNING};
use fmi2::types::Component;
use fmi2_loader::Api;
use std::ffi::c_int;
use std::time::Instant;

/// One turn, in radians (the Python master's `TWO_PI`).
pub const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// `fmi2True`, the `noSetFMUStatePriorToCurrentPoint` argument of every step.
const FMI2_TRUE: c_int = 1;

/// Where a run failed (the Python master's phase names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    SettingParameters,
    SettingUpExperiment,
    InitializationExchange,
    ExitInitializationMode,
    ReadingPlantOutputs,
    SettingControllerInputs,
    ReadingControllerOutputs,
    SettingPlantInputs,
    ControllerDoStep,
    PlantDoStep,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::SettingParameters => "setting the parameters",
            Phase::SettingUpExperiment => "setting up the experiment",
            Phase::InitializationExchange => "the initialization exchange",
            Phase::ExitInitializationMode => "fmi2ExitInitializationMode",
            Phase::ReadingPlantOutputs => "reading the plant outputs",
            Phase::SettingControllerInputs => "setting the controller inputs",
            Phase::ReadingControllerOutputs => "reading the controller outputs",
            Phase::SettingPlantInputs => "setting the plant inputs",
            Phase::ControllerDoStep => "controller fmi2DoStep",
            Phase::PlantDoStep => "plant fmi2DoStep",
        }
    }

    /// The code of the C API (`RunOutcome.phase`), 1-based.
    pub fn code(self) -> c_int {
        self as c_int + 1
    }
}

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct RunFailure {
    pub phase: Phase,
    /// Communication step `k` (0 during initialization).
    pub step: usize,
    /// `t_k` (the start time during initialization).
    pub time: f64,
    /// The FMI function that failed ("" for a check of the master's own).
    pub function: &'static str,
    /// Its status (-1 for a check of the master's own).
    pub status: c_int,
    /// What went wrong, with the FMUs' log lines.
    pub message: String,
}

/// The value of a parameter as the caller gave it; converted to the
/// variable's declared type as the Python master's `FmuSlave.set_values` does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
}

/// Which FMU a parameter group goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    Plant,
    Controller,
}

/// Parameters set together (one setter call per type).
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterGroup {
    pub target: Target,
    pub values: Vec<(String, Value)>,
}

impl ParameterGroup {
    /// The values as the Python master shows them: `{'name': value, ...}`.
    pub fn display(&self) -> String {
        let items: Vec<String> = self
            .values
            .iter()
            .map(|(name, value)| match value {
                Value::Real(x) => format!("'{name}': {x:?}"),
                Value::Integer(i) => format!("'{name}': {i}"),
                Value::Boolean(b) => format!("'{name}': {}", if *b { "True" } else { "False" }),
            })
            .collect();
        format!("{{{}}}", items.join(", "))
    }
}

/// One run's inputs; the series hold one value per communication point.
pub struct Run<'a> {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    /// `n`: the run makes `n` steps and `n + 1` exchanges.
    pub steps: usize,
    /// Record the exchange of step `k` when `record_stride` divides `k`
    /// (1: every one); it divides `steps`, so the last one is recorded.
    pub record_stride: usize,
    pub reference: &'a [f64],
    pub sea_state: &'a [i32],
    pub controller_sea_state: &'a [i32],
    pub parameters: &'a [ParameterGroup],
}

/// The unit and heading conversions of a swapped plant's coupled signals
/// (`vendor = scale * canonical + offset`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conversion {
    pub heading_scale: f64,
    pub heading_offset: f64,
    pub rudder_scale: f64,
    pub rudder_offset: f64,
}

/// How the plant's variables play the master's roles (resolved connection map).
#[derive(Clone, Debug, PartialEq)]
pub struct Roles {
    pub rudder_command: String,
    pub sea_state: Option<String>,
    pub heading_measured: String,
    /// None: the identity map with a [0, 2 pi) heading (values are copied).
    pub conversion: Option<Conversion>,
}

/// Value references and values of variables of one type, exchanged in one call.
#[derive(Clone, Debug)]
pub struct Block<T> {
    pub names: Vec<String>,
    pub value_references: Vec<u32>,
    pub values: Vec<T>,
}

impl<T: Copy + Default> Block<T> {
    fn resolve(fmu: &Fmu, names: Vec<String>, var_type: VarType) -> Result<Block<T>, String> {
        let mut value_references = Vec::with_capacity(names.len());
        for name in &names {
            let v = fmu
                .description
                .variable(name)
                .ok_or_else(|| format!("{} has no variable {name:?}", fmu.model_identifier()))?;
            if v.var_type != var_type {
                return Err(format!(
                    "{}.{name} is a {}, not a {}",
                    fmu.model_identifier(),
                    v.var_type.name(),
                    var_type.name()
                ));
            }
            value_references.push(v.value_reference);
        }
        let values = vec![T::default(); names.len()];
        Ok(Block {
            names,
            value_references,
            values,
        })
    }

    fn index(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .expect("resolved above")
    }
}

/// The recorded blocks, in the order of [`Master::layout`] and of `records`.
pub const BLOCKS: [&str; 10] = [
    "plant_in_real",
    "plant_in_integer",
    "plant_out_real",
    "plant_out_integer",
    "plant_out_boolean",
    "controller_in_real",
    "controller_in_integer",
    "controller_out_real",
    "controller_out_integer",
    "controller_out_boolean",
];

/// Where a run writes its samples: for each of [`BLOCKS`], `(n + 1) x len`
/// values, row-major (Booleans as `fmi2Boolean` integers).
pub struct Records<'a> {
    pub real: [&'a mut [f64]; 4],
    pub integer: [&'a mut [i32]; 6],
}

/// What a completed run measured.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Nanoseconds inside FMI calls (0 unless measuring).
    pub fmu_ns: u64,
    /// FMI calls made.
    pub calls: u64,
}

/// The plant and the controller, loaded, instantiated and wired.
pub struct Master {
    pub plant: Fmu,
    pub controller: Fmu,
    p_out_real: Block<f64>,
    p_out_int: Block<i32>,
    p_out_bool: Block<i32>,
    c_out_real: Block<f64>,
    c_out_int: Block<i32>,
    c_out_bool: Block<i32>,
    p_in_real: Block<f64>,
    p_in_int: Block<i32>,
    c_in_real: Block<f64>,
    c_in_int: Block<i32>,
    i_measured: usize,
    i_rudder: usize,
    conversion: Option<Conversion>,
    int_inputs_set: bool,
    runs: u64,
    /// Measure the time inside FMI calls.
    pub measure: bool,
    stats: RunStats,
    /// The communication time reached, for reports after a crash (see the C API).
    progress: Option<*mut f64>,
}

/// The controller's interface (canonical names).
const CONTROLLER_REFERENCE_INPUT: &str = "heading_reference";
const CONTROLLER_HEADING_INPUT: &str = "heading_measured";
const CONTROLLER_SEA_STATE_INPUT: &str = "sea_state";
const CONTROLLER_RUDDER_OUTPUT: &str = "rudder_command";

impl Master {
    /// Wire `plant` and `controller` by `roles`; every name is checked.
    pub fn new(plant: Fmu, controller: Fmu, roles: &Roles) -> Result<Master, String> {
        let outputs = |fmu: &Fmu, t| fmu.description.names("output", t);
        let p_out_real = Block::resolve(&plant, outputs(&plant, VarType::Real), VarType::Real)?;
        let p_out_int =
            Block::resolve(&plant, outputs(&plant, VarType::Integer), VarType::Integer)?;
        let p_out_bool =
            Block::resolve(&plant, outputs(&plant, VarType::Boolean), VarType::Boolean)?;
        let c_out_real = Block::resolve(
            &controller,
            outputs(&controller, VarType::Real),
            VarType::Real,
        )?;
        let c_out_int = Block::resolve(
            &controller,
            outputs(&controller, VarType::Integer),
            VarType::Integer,
        )?;
        let c_out_bool = Block::resolve(
            &controller,
            outputs(&controller, VarType::Boolean),
            VarType::Boolean,
        )?;
        let p_in_real = Block::resolve(&plant, vec![roles.rudder_command.clone()], VarType::Real)?;
        let p_in_int = Block::resolve(
            &plant,
            roles.sea_state.iter().cloned().collect(),
            VarType::Integer,
        )?;
        let c_in_real = Block::resolve(
            &controller,
            vec![
                CONTROLLER_REFERENCE_INPUT.into(),
                CONTROLLER_HEADING_INPUT.into(),
            ],
            VarType::Real,
        )?;
        let c_in_int = Block::resolve(
            &controller,
            vec![CONTROLLER_SEA_STATE_INPUT.into()],
            VarType::Integer,
        )?;
        for (fmu, block, name) in [
            (&plant, &p_out_real, &roles.heading_measured),
            (
                &controller,
                &c_out_real,
                &CONTROLLER_RUDDER_OUTPUT.to_string(),
            ),
        ] {
            if !block.names.contains(name) {
                return Err(format!(
                    "{}.{name} is not a Real output",
                    fmu.model_identifier()
                ));
            }
        }
        let i_measured = p_out_real.index(&roles.heading_measured);
        let i_rudder = c_out_real.index(CONTROLLER_RUDDER_OUTPUT);
        Ok(Master {
            plant,
            controller,
            p_out_real,
            p_out_int,
            p_out_bool,
            c_out_real,
            c_out_int,
            c_out_bool,
            p_in_real,
            p_in_int,
            c_in_real,
            c_in_int,
            i_measured,
            i_rudder,
            conversion: roles.conversion,
            int_inputs_set: false,
            runs: 0,
            measure: false,
            stats: RunStats::default(),
            progress: None,
        })
    }

    /// The names of each of [`BLOCKS`], in record order.
    pub fn layout(&self) -> [&[String]; 10] {
        [
            &self.p_in_real.names,
            &self.p_in_int.names,
            &self.p_out_real.names,
            &self.p_out_int.names,
            &self.p_out_bool.names,
            &self.c_in_real.names,
            &self.c_in_int.names,
            &self.c_out_real.names,
            &self.c_out_int.names,
            &self.c_out_bool.names,
        ]
    }

    /// Report the communication time reached through `progress` (written
    /// before every step); None: do not.
    pub fn set_progress(&mut self, progress: Option<*mut f64>) {
        self.progress = progress;
    }

    /// Co-simulate `run`, writing its samples into `records`.
    pub fn run(
        &mut self,
        run: &Run<'_>,
        records: &mut Records<'_>,
    ) -> Result<RunStats, RunFailure> {
        self.check_run(run, records)?;
        self.stats = RunStats::default();
        let result = self.run_checked(run, records);
        // Terminate both, also after a failure (controller first, as the Python master).
        for fmu in [&mut self.controller, &mut self.plant] {
            if fmu.is_initialized() {
                // SAFETY: a live component of this FMU's library.
                unsafe { (fmu.api().terminate)(fmu.component()) };
                fmu.set_initialized(false);
            }
        }
        result.map(|()| self.stats)
    }

    fn check_run(&self, run: &Run<'_>, records: &Records<'_>) -> Result<(), RunFailure> {
        let rows = run.steps + 1;
        let invalid = |message: String| RunFailure {
            phase: Phase::SettingUpExperiment,
            step: 0,
            time: run.start_time,
            function: "",
            status: -1,
            message,
        };
        if run.record_stride == 0 || !run.steps.is_multiple_of(run.record_stride) {
            return Err(invalid(format!(
                "record_stride {} does not divide the {} steps",
                run.record_stride, run.steps
            )));
        }
        let recorded_rows = run.steps / run.record_stride + 1;
        for (name, len) in [
            ("reference", run.reference.len()),
            ("sea_state", run.sea_state.len()),
            ("controller_sea_state", run.controller_sea_state.len()),
        ] {
            if len != rows {
                return Err(invalid(format!(
                    "the {name} series has {len} values, not {rows}"
                )));
            }
        }
        let layout = self.layout();
        let real_blocks = [0usize, 2, 5, 7];
        let int_blocks = [1usize, 3, 4, 6, 8, 9];
        let lens = real_blocks
            .iter()
            .zip(records.real.iter().map(|r| r.len()))
            .chain(
                int_blocks
                    .iter()
                    .zip(records.integer.iter().map(|r| r.len())),
            );
        for (&block, len) in lens {
            let wanted = recorded_rows * layout[block].len();
            if len != wanted {
                return Err(invalid(format!(
                    "the {} record has {len} values, not {wanted}",
                    BLOCKS[block]
                )));
            }
        }
        if run.step_size.is_nan() || run.step_size <= 0.0 || !run.start_time.is_finite() {
            return Err(invalid(format!(
                "step size {} and start time {} must be positive and finite",
                run.step_size, run.start_time
            )));
        }
        Ok(())
    }

    fn run_checked(&mut self, run: &Run<'_>, records: &mut Records<'_>) -> Result<(), RunFailure> {
        let t0 = run.start_time;
        let h = run.step_size;
        let n = run.steps;
        if self.runs > 0 {
            for fmu in [Target::Plant, Target::Controller] {
                let status = self.timed(|m| {
                    let f = m.fmu(fmu);
                    // SAFETY: a live component of this FMU's library.
                    unsafe { (f.api().reset)(f.component()) }
                });
                if status > WARNING {
                    return Err(self.failure(
                        Phase::SettingUpExperiment,
                        0,
                        t0,
                        "fmi2Reset",
                        status,
                    ));
                }
            }
        }
        self.runs += 1;
        self.set_parameters(run)?;
        for target in [Target::Plant, Target::Controller] {
            let status = self.timed(|m| {
                let f = m.fmu(target);
                // SAFETY: a live component of this FMU's library.
                unsafe { (f.api().setup_experiment)(f.component(), 0, 0.0, t0, 1, run.stop_time) }
            });
            if status > WARNING {
                return Err(self.failure(
                    Phase::SettingUpExperiment,
                    0,
                    t0,
                    "fmi2SetupExperiment",
                    status,
                ));
            }
            let status = self.timed(|m| {
                let f = m.fmu(target);
                // SAFETY: as above.
                unsafe { (f.api().enter_initialization_mode)(f.component()) }
            });
            if status > WARNING {
                return Err(self.failure(
                    Phase::SettingUpExperiment,
                    0,
                    t0,
                    "fmi2EnterInitializationMode",
                    status,
                ));
            }
            self.fmu_mut(target).set_initialized(true);
        }
        // After fmi2Reset the Integer inputs hold their start values again.
        self.int_inputs_set = false;
        if let Err((phase, function, status)) = self.exchange(
            run.reference[0],
            run.sea_state[0],
            run.controller_sea_state[0],
        ) {
            let mut failure = self.failure(Phase::InitializationExchange, 0, t0, function, status);
            failure.message = format!("{}: {}", phase.name(), failure.message);
            return Err(failure);
        }
        for target in [Target::Plant, Target::Controller] {
            let status = self.timed(|m| {
                let f = m.fmu(target);
                // SAFETY: a live component of this FMU's library.
                unsafe { (f.api().exit_initialization_mode)(f.component()) }
            });
            if status > WARNING {
                return Err(self.failure(
                    Phase::ExitInitializationMode,
                    0,
                    t0,
                    "fmi2ExitInitializationMode",
                    status,
                ));
            }
        }
        for k in 0..=n {
            let t = t0 + k as f64 * h;
            if let Err((phase, function, status)) = self.exchange(
                run.reference[k],
                run.sea_state[k],
                run.controller_sea_state[k],
            ) {
                return Err(self.failure(phase, k, t, function, status));
            }
            if k.is_multiple_of(run.record_stride) {
                self.record(k / run.record_stride, records);
            }
            if k < n {
                if let Some(progress) = self.progress {
                    // SAFETY: the C API's caller owns this f64 for the run.
                    unsafe { progress.write_volatile(t) };
                }
                for (target, phase) in [
                    (Target::Controller, Phase::ControllerDoStep),
                    (Target::Plant, Phase::PlantDoStep),
                ] {
                    let status = self.timed(|m| {
                        let f = m.fmu(target);
                        // SAFETY: a live, initialized component.
                        unsafe { (f.api().do_step)(f.component(), t, h, FMI2_TRUE) }
                    });
                    if status > WARNING {
                        return Err(self.failure(phase, k, t, "fmi2DoStep", status));
                    }
                }
            }
        }
        Ok(())
    }

    fn fmu(&self, target: Target) -> &Fmu {
        match target {
            Target::Plant => &self.plant,
            Target::Controller => &self.controller,
        }
    }

    fn fmu_mut(&mut self, target: Target) -> &mut Fmu {
        match target {
            Target::Plant => &mut self.plant,
            Target::Controller => &mut self.controller,
        }
    }

    /// Run one FMI call, counting it and, when measuring, its time.
    #[inline(always)]
    fn timed<R>(&mut self, call: impl FnOnce(&Self) -> R) -> R {
        let (measure, this) = (self.measure, &*self);
        let mut stats = self.stats;
        let result = counted(&mut stats, measure, || call(this));
        self.stats = stats;
        result
    }

    /// Write one input block of `target` with its setter.
    #[inline(always)]
    fn set_inputs<T>(
        &mut self,
        target: Target,
        block: impl Fn(&Self) -> &Block<T>,
        setter: impl Fn(&Api) -> SetFn<T>,
    ) -> c_int {
        self.timed(|m| {
            let (f, b) = (m.fmu(target), block(m));
            // SAFETY: arrays of equal length owned by the master.
            unsafe {
                setter(f.api())(
                    f.component(),
                    b.value_references.as_ptr(),
                    b.values.len(),
                    b.values.as_ptr(),
                )
            }
        })
    }

    fn failure(
        &self,
        phase: Phase,
        step: usize,
        time: f64,
        function: &'static str,
        status: c_int,
    ) -> RunFailure {
        let mut log = self.plant.take_log();
        log.extend(self.controller.take_log());
        let what = if status >= 0 {
            format!("{function} returned {}", status_name(status))
        } else {
            String::from(function)
        };
        RunFailure {
            phase,
            step,
            time,
            function: if status >= 0 { function } else { "" },
            status,
            message: format!(
                "{} failed at step {step} (t = {time} s): {what}{}",
                phase.name(),
                log_suffix(&log)
            ),
        }
    }

    fn set_parameters(&mut self, run: &Run<'_>) -> Result<(), RunFailure> {
        let t0 = run.start_time;
        for group in run.parameters {
            let values = self.typed_values(group, t0)?;
            for (var_type, vrs) in &values.order {
                let (function, status) = self.timed(|m| {
                    let f = m.fmu(group.target);
                    let (api, c) = (f.api(), f.component());
                    // SAFETY: arrays of equal length that outlive the call.
                    unsafe {
                        match var_type {
                            VarType::Real => {
                                let v = &values.reals;
                                (
                                    "fmi2SetReal",
                                    (api.set_real)(c, vrs.as_ptr(), vrs.len(), v.as_ptr()),
                                )
                            }
                            VarType::Integer => {
                                let v = &values.integers;
                                (
                                    "fmi2SetInteger",
                                    (api.set_integer)(c, vrs.as_ptr(), vrs.len(), v.as_ptr()),
                                )
                            }
                            _ => {
                                let v = &values.booleans;
                                (
                                    "fmi2SetBoolean",
                                    (api.set_boolean)(c, vrs.as_ptr(), vrs.len(), v.as_ptr()),
                                )
                            }
                        }
                    }
                });
                if status > WARNING {
                    let mut failure =
                        self.failure(Phase::SettingParameters, 0, t0, function, status);
                    // "setting the parameters failed at step 0 (t = 0 s): " says nothing here.
                    let reason = failure.message.split_once("): ").map_or("", |(_, r)| r);
                    failure.message = format!(
                        "setting the {} parameters {} failed: {reason}",
                        self.fmu(group.target).model_identifier(),
                        group.display()
                    );
                    return Err(failure);
                }
            }
        }
        Ok(())
    }

    /// A group's values converted to the declared types of its variables, as
    /// the Python master's `FmuSlave.set_values` converts them.
    fn typed_values(&self, group: &ParameterGroup, t0: f64) -> Result<TypedValues, RunFailure> {
        let fmu = self.fmu(group.target);
        let invalid = |message: String| RunFailure {
            phase: Phase::SettingParameters,
            step: 0,
            time: t0,
            function: "",
            status: -1,
            message: format!(
                "setting the {} parameters {} failed: {message}",
                fmu.model_identifier(),
                group.display()
            ),
        };
        let mut out = TypedValues::default();
        for (name, value) in &group.values {
            let v = fmu.description.variable(name).ok_or_else(|| {
                invalid(format!(
                    "{} has no variable {name:?}",
                    fmu.model_identifier()
                ))
            })?;
            match v.var_type {
                VarType::Real => out.reals.push(match *value {
                    Value::Real(x) => x,
                    Value::Integer(i) => i as f64,
                    Value::Boolean(b) => f64::from(u8::from(b)),
                }),
                VarType::Integer | VarType::Enumeration => {
                    let i = match *value {
                        Value::Real(x) if x.fract() != 0.0 || !x.is_finite() => {
                            return Err(invalid(format!("{name} is an Integer, got {x}")))
                        }
                        Value::Real(x) => x as i64,
                        Value::Integer(i) => i,
                        Value::Boolean(b) => i64::from(b),
                    };
                    out.integers
                        .push(i32::try_from(i).map_err(|_| {
                            invalid(format!("{name} is a 32-bit Integer, got {i}"))
                        })?);
                }
                VarType::Boolean => out.booleans.push(c_int::from(match *value {
                    Value::Real(x) => x != 0.0,
                    Value::Integer(i) => i != 0,
                    Value::Boolean(b) => b,
                })),
                VarType::String => {
                    return Err(invalid(format!(
                        "{name} is a String; the engine sets Real, Integer and Boolean variables"
                    )))
                }
            }
            // Enumerations go with the Integers (one fmi2SetInteger call).
            let kind = match v.var_type {
                VarType::Enumeration => VarType::Integer,
                other => other,
            };
            match out.order.iter_mut().find(|(t, _)| *t == kind) {
                Some((_, vrs)) => vrs.push(v.value_reference),
                None => out.order.push((kind, vec![v.value_reference])),
            }
        }
        Ok(out)
    }

    /// One Gauss-Seidel exchange (steps 1-4); on failure the phase, the
    /// function and its status.
    #[inline]
    fn exchange(
        &mut self,
        reference: f64,
        sea_state: i32,
        controller_sea_state: i32,
    ) -> Result<(), (Phase, &'static str, c_int)> {
        let fail = |phase, function, status| Err((phase, function, status));
        // 1. the plant outputs
        let status = self.get_outputs(Target::Plant);
        if let Err((function, status)) = status {
            return fail(Phase::ReadingPlantOutputs, function, status);
        }
        // 2. the controller inputs
        let measured = self.p_out_real.values[self.i_measured];
        let heading = match self.conversion {
            None => measured,
            Some(c) => {
                // The Python master's ((vendor - offset) / scale) % TWO_PI, then
                // never 2 pi itself.
                let wrapped = python_mod((measured - c.heading_offset) / c.heading_scale, TWO_PI);
                if wrapped < TWO_PI {
                    wrapped
                } else {
                    0.0
                }
            }
        };
        if !heading.is_finite() {
            return fail(
                Phase::SettingControllerInputs,
                "the plant's measured heading is not finite",
                -1,
            );
        }
        self.c_in_real.values[0] = reference;
        self.c_in_real.values[1] = heading;
        let status = self.set_inputs(Target::Controller, |m| &m.c_in_real, |api| api.set_real);
        if status > WARNING {
            return fail(Phase::SettingControllerInputs, "fmi2SetReal", status);
        }
        // An Integer input keeps its value until set again: set the code only
        // when it changes.
        if controller_sea_state != self.c_in_int.values[0] || !self.int_inputs_set {
            self.c_in_int.values[0] = controller_sea_state;
            let status =
                self.set_inputs(Target::Controller, |m| &m.c_in_int, |api| api.set_integer);
            if status > WARNING {
                return fail(Phase::SettingControllerInputs, "fmi2SetInteger", status);
            }
        }
        // 3. the controller outputs
        if let Err((function, status)) = self.get_outputs(Target::Controller) {
            return fail(Phase::ReadingControllerOutputs, function, status);
        }
        // 4. the plant inputs
        let command = self.c_out_real.values[self.i_rudder];
        let rudder = match self.conversion {
            None => command,
            Some(c) => command * c.rudder_scale + c.rudder_offset,
        };
        if !rudder.is_finite() {
            return fail(
                Phase::SettingPlantInputs,
                "the controller's rudder command is not finite",
                -1,
            );
        }
        self.p_in_real.values[0] = rudder;
        let status = self.set_inputs(Target::Plant, |m| &m.p_in_real, |api| api.set_real);
        if status > WARNING {
            return fail(Phase::SettingPlantInputs, "fmi2SetReal", status);
        }
        if !self.p_in_int.values.is_empty()
            && (sea_state != self.p_in_int.values[0] || !self.int_inputs_set)
        {
            self.p_in_int.values[0] = sea_state;
            let status = self.set_inputs(Target::Plant, |m| &m.p_in_int, |api| api.set_integer);
            if status > WARNING {
                return fail(Phase::SettingPlantInputs, "fmi2SetInteger", status);
            }
        }
        self.int_inputs_set = true;
        Ok(())
    }

    /// Read one FMU's Real, Integer and Boolean outputs (empty blocks are skipped).
    #[inline]
    fn get_outputs(&mut self, target: Target) -> Result<(), (&'static str, c_int)> {
        let (fmu, real, int, boolean) = match target {
            Target::Plant => (
                &self.plant,
                &mut self.p_out_real,
                &mut self.p_out_int,
                &mut self.p_out_bool,
            ),
            Target::Controller => (
                &self.controller,
                &mut self.c_out_real,
                &mut self.c_out_int,
                &mut self.c_out_bool,
            ),
        };
        let (api, c) = (fmu.api(), fmu.component());
        let (stats, measure) = (&mut self.stats, self.measure);
        for (function, status) in [
            (
                "fmi2GetReal",
                get_block(stats, measure, api.get_real, c, real),
            ),
            (
                "fmi2GetInteger",
                get_block(stats, measure, api.get_integer, c, int),
            ),
            (
                "fmi2GetBoolean",
                get_block(stats, measure, api.get_boolean, c, boolean),
            ),
        ] {
            if status > WARNING {
                return Err((function, status));
            }
        }
        Ok(())
    }

    /// Row `k` of every block into its record.
    #[inline]
    fn record(&self, k: usize, records: &mut Records<'_>) {
        fn put<T: Copy>(record: &mut [T], k: usize, values: &[T]) {
            let n = values.len();
            record[k * n..(k + 1) * n].copy_from_slice(values);
        }
        let [r0, r1, r2, r3] = &mut records.real;
        put(r0, k, &self.p_in_real.values);
        put(r1, k, &self.p_out_real.values);
        put(r2, k, &self.c_in_real.values);
        put(r3, k, &self.c_out_real.values);
        let [i0, i1, i2, i3, i4, i5] = &mut records.integer;
        put(i0, k, &self.p_in_int.values);
        put(i1, k, &self.p_out_int.values);
        put(i2, k, &self.p_out_bool.values);
        put(i3, k, &self.c_in_int.values);
        put(i4, k, &self.c_out_int.values);
        put(i5, k, &self.c_out_bool.values);
    }
}

/// An `fmi2Get*` / `fmi2Set*` function of one value type.
type GetFn<T> = unsafe extern "C" fn(Component, *const u32, usize, *mut T) -> c_int;
type SetFn<T> = unsafe extern "C" fn(Component, *const u32, usize, *const T) -> c_int;

/// Make one FMI call, counting it and, when `measure`, adding its time.
#[inline(always)]
fn counted<R>(stats: &mut RunStats, measure: bool, call: impl FnOnce() -> R) -> R {
    stats.calls += 1;
    if measure {
        let start = Instant::now();
        let result = call();
        stats.fmu_ns += start.elapsed().as_nanos() as u64;
        result
    } else {
        call()
    }
}

/// Read `block` with `get` (nothing for an empty block).
#[inline(always)]
fn get_block<T>(
    stats: &mut RunStats,
    measure: bool,
    get: GetFn<T>,
    c: Component,
    block: &mut Block<T>,
) -> c_int {
    if block.values.is_empty() {
        return 0;
    }
    counted(stats, measure, || {
        // SAFETY: arrays of equal length owned by the master, a live component.
        unsafe {
            get(
                c,
                block.value_references.as_ptr(),
                block.values.len(),
                block.values.as_mut_ptr(),
            )
        }
    })
}

/// A parameter group's values by declared type; `order` holds each type's
/// value references in the order the types first appear.
#[derive(Default)]
struct TypedValues {
    order: Vec<(VarType, Vec<u32>)>,
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<c_int>,
}

/// Python's float `%` for a positive divisor: the result has the divisor's
/// sign, and a zero result is +0.0 (`fmod` is exact, so this is bit for bit).
pub fn python_mod(x: f64, y: f64) -> f64 {
    let r = x % y;
    if r == 0.0 {
        0.0f64.copysign(y)
    } else if (r < 0.0) != (y < 0.0) {
        r + y
    } else {
        r
    }
}
