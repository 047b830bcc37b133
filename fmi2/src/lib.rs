//! FMI 2.0 co-simulation export core.
//!
//! A model crate supplies a plain struct implementing [`Model`] (its variable
//! table plus init/step/state logic) and calls [`export_fmi2!`]; this crate
//! provides the whole FMI 2.0 C ABI around it: the call-state machine, the
//! logger, panic containment, value access by value reference, exact time
//! bookkeeping, FMU state snapshots and their serialized form, and the
//! build-time embedding of the checked-in GUID (`build_support`). It is all
//! an FMU binary ships: the modelDescription.xml generator lives in
//! `fmi2-description`, the test kit in `fmi2-testkit`.
//!
//! It knows nothing about any particular model.

pub mod build_support;
mod export;
pub mod ffi;
pub mod fmi3;
pub mod fmu_state;
pub mod instance;
pub mod logger;
pub mod model;
pub mod state_machine;
pub mod types;
pub mod variables;

pub use export::EXPORTED_FUNCTIONS;
pub use fmu_state::{Persist, StateError, StateReader, StateWriter};
pub use instance::Instance;
pub use logger::{Category, Logger};
pub use model::{DefaultExperiment, Model, Step, StepError, StepOutcome};
pub use types::Status;
pub use variables::{si, ArrayVariable, EnumerationItem, EnumerationType, Unit, Variable};
