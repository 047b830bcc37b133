//! A co-simulation engine for FMI 2.0 co-simulation FMUs: a plant and a
//! heading controller, loaded through their C symbols ([`fmi2_loader`]),
//! coupled by the Python master's Gauss-Seidel scheme ([`master`]) through
//! a plant connection map in the Python master's file format
//! ([`connection_map`]) and driven from Python through a small C API
//! ([`capi`], used with ctypes by `scripts/auvsim/engine.py`).
//!
//! It runs whole experiments natively (reset, parameters, initialization,
//! the stepping loop, termination), so a campaign's runs cost about what the
//! FMUs' own calls cost; the Python master stays the reference, and the
//! engine's results are bit-identical to it.

pub mod capi;
pub mod connection_map;
pub mod description;
pub mod fmu;
pub mod master;

pub use fmu::Fmu;
pub use master::{Master, RunFailure, RunStats};
