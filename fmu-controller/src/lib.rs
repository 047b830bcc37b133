//! `AuvHeadingController`: the multi-strategy AUV heading controller as an
//! FMI 2.0 co-simulation FMU.
//!
//! Model code ([`angles`], [`rate_filter`], [`pid`], [`params`], [`controller`], ...) is
//! plain Rust, tested without FFI; each stateful component implements
//! [`fmi2::Persist`] beside itself for the FMU state. [`fmi`] is the thin
//! adapter with the variable table.

pub mod actuator;
pub mod adrc;
pub mod angles;
pub mod controller;
pub mod cost;
pub mod eso;
pub mod fmi;
pub mod foadrc;
pub mod fractional;
pub mod manoeuvre;
pub mod nlsef;
pub mod params;
pub mod pid;
pub mod prepared;
pub mod rate_filter;
#[cfg(test)]
mod rng_for_tests;
pub mod sea_state_estimator;
pub mod shadow;
pub mod supervisor;
pub mod td;

pub use controller::Controller;

fmi2::export_fmi2!(Controller);
fmi2::export_fmi3!(Controller);
