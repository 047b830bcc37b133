//! `AuvHeadingPlant`: the AUV heading subsystem as an FMI 2.0 co-simulation FMU.
//!
//! Model code ([`hull`], [`servo`], [`sea_state`], [`waves`], [`spectral`],
//! [`current`], [`rng`], [`environment`], [`trig`], [`plant`]) is plain Rust,
//! tested without FFI; each stateful component implements
//! [`fmi2::Persist`] beside itself for the FMU state. [`fmi`] is the thin
//! adapter that declares the variable table.

pub mod current;
pub mod environment;
pub mod fmi;
pub mod hull;
pub mod nonlinear;
pub mod plant;
pub mod rng;
pub mod sea_state;
pub mod servo;
pub mod spectral;
pub mod trig;
pub mod waves;

pub use plant::Plant;

fmi2::export_fmi2!(Plant);
fmi2::export_fmi3!(Plant);
