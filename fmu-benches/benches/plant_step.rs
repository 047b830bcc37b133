//! Cost of one `fmi2DoStep(t, 0.01)` of `AuvHeadingPlant` through the C ABI,
//! and beside each case one `fmi3DoStep` of the same binary (id
//! `<case>/fmi3`, the ratio in the table), in paper mode, spectral mode (100
//! components), nonlinear hull and calm water, plus memory per instance, allocations per step and cost after a
//! long run. `cargo bench -p fmu-benches --bench plant_step` (add `-- paper` to filter).
//!
//! The binary under test is the cdylib that `cargo bench` built for this
//! bench (`target/release/deps/libfmu_plant.so`, next to the bench binary;
//! see `fmi2_testkit::binary::cdylib_path`), loaded with `fmi2_testkit::loader` and
//! driven only through its C symbols. Parameters are set with
//! `fmi2SetInteger` by value references looked up in `Plant::VARIABLES`.
//!
//! Memory per instance is measured in-process (the rlib path that
//! `tests/no_allocation.rs` uses): a byte-counting global allocator reports
//! the bytes allocated and not freed by `fmi2Instantiate` plus
//! initialization, the boxed `Instance` included.
//!
//! After criterion's own output the bench prints one table: the median of
//! criterion's samples in ns per step against the budget (docs/performance.md),
//! the cost over the first simulated minute and after one simulated hour, the
//! bytes per instance, and the allocations made by 10 000 steps.

use fmi2_testkit::bench::Case;
use fmi2_testkit::counting_allocator::CountingAllocator;
use fmu_plant::Plant;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// ---- the cases ----------------------------------------------------------------

/// Memory budget per plant instance, bytes.
const MEMORY_BUDGET: usize = 64 * 1024;

/// The model under test.
type Fmu = Plant;
/// Its crate, as the cdylib is named.
const CRATE: &str = "fmu_plant";

/// Held during the run: a small starboard rudder command (a steady turn of
/// about 1 deg/s, so the heading sweeps every value), from a generic initial
/// heading of 2 rad (not near 0, where libm's sin/cos take a shortcut).
const RUDDER: &[(&str, f64)] = &[("rudder_command", 0.02), ("initial_heading", 2.0)];

const CASES: &[Case] = &[
    Case {
        id: "plant/paper",
        integers: &[("wave_model", 1), ("sea_state", 4)],
        reals: RUDDER,
        budget_ns: Some(200.0),
    },
    Case {
        id: "plant/spectral_100",
        integers: &[
            ("wave_model", 2),
            ("wave_components", 100),
            ("sea_state", 4),
        ],
        reals: RUDDER,
        budget_ns: Some(1000.0),
    },
    Case {
        id: "plant/nonlinear",
        integers: &[("wave_model", 1), ("hull_model", 1), ("sea_state", 4)],
        reals: RUDDER,
        budget_ns: None,
    },
    Case {
        id: "plant/calm",
        integers: &[("wave_model", 0), ("current_model", 0), ("sea_state", 0)],
        reals: RUDDER,
        budget_ns: None,
    },
];

fn main() {
    fmi2_testkit::bench::main::<Fmu>(CRATE, CASES, MEMORY_BUDGET);
}
