//! FMI 2.0 co-simulation export core.
//!
//! A model crate supplies a plain struct implementing [`Model`] (its variable
//! table plus init/step/state logic) and calls [`export_fmi2!`]; this crate
//! provides the whole FMI 2.0 C ABI around it: the call-state machine, the
//! logger, panic containment, value access by value reference, exact time
//! bookkeeping, FMU state snapshots and their serialized form, the generated
//! modelDescription.xml and documentation (feature `description`), and the
//! build-time embedding of the checked-in GUID (`build_support`).
//!
//! It knows nothing about any particular model.

pub mod build_support;
pub mod counting_allocator;
#[cfg(feature = "description")]
pub mod description;
mod export;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod logger;
pub mod model;
pub mod state_machine;
pub mod types;
pub mod variables;

#[cfg(feature = "bench")]
pub mod bench;
#[cfg(feature = "loader")]
pub mod conformance;
#[cfg(feature = "loader")]
pub mod cross_check;
#[cfg(feature = "loader")]
pub mod fuzz;
#[cfg(feature = "loader")]
pub mod loader;
#[cfg(feature = "loader")]
pub mod reliability;

pub use export::EXPORTED_FUNCTIONS;
pub use fmu_state::{Persist, StateError, StateReader, StateWriter};
pub use instance::Instance;
pub use logger::{Category, Logger};
pub use model::{DefaultExperiment, Model, Step, StepError, StepOutcome};
pub use types::Status;
pub use variables::{si, Unit, Variable};
