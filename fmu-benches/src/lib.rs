//! Criterion benchmarks of both FMUs (`benches/plant_step.rs`,
//! `benches/controller_step.rs`): `cargo bench -p fmu-benches`.
