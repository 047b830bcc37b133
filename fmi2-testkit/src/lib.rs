//! Test kit for built FMI 2.0 and FMI 3.0 FMU binaries, the importer's side
//! of the C ABI that `fmi2` exports: [`loader`] `dlopen`s a binary and
//! drives it through its FMI 2.0 C symbols, [`fmi3`] through its FMI 3.0
//! ones (with its own conformance suite and fuzzer); [`driver`] is what the
//! two share; [`conformance`], [`fuzz`] and [`reliability`] check it against
//! the FMI 2.0 standard and the README's boundary table; [`cross_check`]
//! replays the committed cross-check references; [`counting_allocator`]
//! proves that stepping does not allocate; `bench` (feature `bench`) is the
//! step benchmarks' harness.
//!
//! The model type `M` of every check is used for metadata only (variable
//! table, GUID, state version): the binary under test is the one loaded.

pub mod binary;
pub mod blob;
pub mod conformance;
pub mod counting_allocator;
pub mod cross_check;
pub mod driver;
pub mod fmi3;
pub mod fuzz;
/// The loader lives in its own crate (the packager and the engine use it too).
pub use fmi2_loader as loader;
pub mod persist;
pub mod reliability;
pub mod rng;

#[cfg(feature = "bench")]
pub mod bench;
