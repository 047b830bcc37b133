//! The FMI 3.0 co-simulation layer: the same [`crate::Instance`] and
//! [`crate::Model`] as the FMI 2.0 layer, behind the FMI 3.0 C API
//! ([`crate::export_fmi3!`]). What differs from 2.0 lives here: the names in
//! log lines, the variable view (arrays, enumerations, one value-reference
//! space), `fmi3DoStep`'s outputs and the refusal of capabilities the FMU
//! does not have.

mod export;
pub mod ffi;
pub mod instance;
pub mod types;

pub use export::EXPORTED_FUNCTIONS;
pub use instance::{Instance3, Type3, FMI3};
