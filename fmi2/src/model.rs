//! What a model crate implements: a plain struct, its variable table, and
//! init/step/state logic. The [`crate::Instance`] wraps it with everything FMI.

use crate::fmu_state::{StateError, StateReader, StateWriter};
use crate::logger::Logger;
use crate::variables::{ArrayVariable, Unit, Variable};

/// `DefaultExperiment` of the modelDescription.xml.
#[derive(Clone, Copy, Debug)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// One communication step as the core hands it to the model.
#[derive(Clone, Copy, Debug)]
pub struct Step {
    /// Time at the start of the step, s.
    pub time: f64,
    /// Step size, s (the importer's value, rounded to whole nanoseconds).
    pub size: f64,
    /// Time elapsed since the start time, in nanoseconds.
    pub elapsed_ns: u64,
    /// Step size in nanoseconds (exact integer bookkeeping, no drift).
    pub size_ns: u64,
}

/// How a successful step ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepOutcome {
    Continue,
    /// The model asks the master to stop: `fmi2Discard` with `fmi2Terminated = true`.
    Terminate,
}

/// Why a step did not complete.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The step was refused before anything changed; the instance stays usable
    /// (e.g. a step size that is not a whole number of internal samples).
    Rejected(String),
    /// The model state is no longer valid (e.g. it went non-finite); the
    /// instance goes to the Error state and needs `fmi2Reset`.
    Failed(String),
}

/// A model behind an FMI 2.0 co-simulation interface.
pub trait Model: Clone + Send + 'static {
    /// `modelIdentifier`: the binary name and the `.fmu` name.
    const MODEL_IDENTIFIER: &'static str;
    /// Human-readable description for the XML.
    const DESCRIPTION: &'static str;
    /// Model version (the `version` attribute).
    const VERSION: &'static str;
    /// The GUID of the checked-in `modelDescription/<id>.xml`, embedded at
    /// build time (`build_support::embed_guid` in the model crate's build.rs):
    /// `fmi2Instantiate` compares with it, so the binary needs neither the
    /// XML generator nor the hash. The description test checks it equals the
    /// generator's hash of the current table.
    const GUID: &'static str;
    /// Version of the model part of the serialized FMU state; bump it when
    /// [`Model::save_state`] changes.
    const STATE_VERSION: u16;
    /// The variable table, the single source of truth of the interface.
    const VARIABLES: &'static [Variable<Self>];
    /// Units referenced by the table.
    const UNITS: &'static [Unit];
    /// Runs of table rows that FMI 3.0 publishes as one array variable each.
    const ARRAYS: &'static [ArrayVariable] = &[];
    /// The `instantiationToken` of the checked-in FMI 3.0
    /// `modelDescription/fmi3/<id>.xml`, embedded at build time like [`Model::GUID`].
    const INSTANTIATION_TOKEN: &'static str;
    /// `DefaultExperiment`.
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment {
        start_time: 0.0,
        stop_time: 36.0,
        step_size: 0.01,
    };
    /// HTML fragment for `documentation/index.html`: what the model is and its
    /// equations; the core appends the variable table.
    const DOCUMENTATION_HTML: &'static str;

    /// The model with every parameter and input at its default (start) value.
    fn new() -> Self;

    /// `fmi2ExitInitializationMode`: check parameters and compute the initial
    /// state and outputs. An `Err` names the offending parameter.
    fn initialize(&mut self, start_time: f64, log: &mut Logger) -> Result<(), String>;

    /// Advance from `step.time` to `step.time + step.size`.
    fn do_step(&mut self, step: &Step, log: &mut Logger) -> Result<StepOutcome, StepError>;

    /// Write the internal state that the future trajectory depends on. The core
    /// already saves every settable table variable (parameters and inputs)
    /// before this, and restores them through the setters before
    /// [`Model::load_state`], so setters must be plain stores.
    fn save_state(&self, out: &mut StateWriter);

    /// Read what [`Model::save_state`] wrote, validating each field, and
    /// recompute anything derived from the (already restored) parameters.
    fn load_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError>;
}
