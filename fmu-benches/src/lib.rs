//! Criterion benchmarks of both FMUs through the C ABI: `fmi2DoStep`
//! (`benches/plant_step.rs`, `benches/controller_step.rs`) and
//! `fmi2Instantiate` + `fmi2FreeInstance` against a minimal C FMU
//! (`benches/instantiate.rs`, `c/baseline_vanderpol.c`): `cargo bench -p
//! fmu-benches`. (`fmu-conformance`'s `tests/dependency_tree.rs` checks that
//! the FMU crates link no description, loader or bench crate.)
