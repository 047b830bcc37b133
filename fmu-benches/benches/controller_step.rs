//! Cost of one `fmi2DoStep(t, 0.01)` of `AuvHeadingController` through the C
//! ABI, and beside each case one `fmi3DoStep` of the same binary (id
//! `<case>/fmi3`, the ratio in the table), for each strategy (PID, ADRC,
//! FOADRC, fusion), with the Grünwald-Letnikov operators at L = 100, 1000
//! and 10 000 and with Oustaloup's approximation,
//! plus memory per instance, allocations per step and cost after a long run.
//! `cargo bench -p fmu-benches --bench controller_step` (add `-- fusion` to filter).
//!
//! The binary under test is the cdylib that `cargo bench` built for this
//! bench (`target/release/deps/libfmu_controller.so`, next to the bench
//! binary; see `fmi2_testkit::binary::cdylib_path`), loaded with `fmi2_testkit::loader`
//! and driven only through its C symbols. Parameters are set with
//! `fmi2SetInteger`/`fmi2SetReal` by value references looked up in
//! `Controller::VARIABLES`. The inputs are held (reference 8 deg, heading
//! 0.02 deg short of it); every law runs its full computation every sample
//! whatever the inputs, so the cost does not depend on them.
//!
//! Memory per instance is measured in-process (the rlib path that
//! `tests/no_allocation.rs` uses): a byte-counting global allocator reports
//! the bytes allocated and not freed by `fmi2Instantiate` plus
//! initialization, the boxed `Instance` included.
//!
//! After criterion's own output the bench prints one table: the median of
//! criterion's samples in ns per step against the budget (docs/performance.md),
//! the cost over the first simulated minute and after one simulated hour, the
//! bytes per instance, and the allocations made by 10 000 steps. A second
//! table closes the loop with the plant's cdylib in calm water without sensor
//! noise, where every signal settles to an exact equilibrium (the case in
//! which decaying states could turn subnormal and slow the arithmetic down),
//! and compares the loop step over the first minute with the step after one
//! simulated hour.

use fmi2::{Model, Status};
use fmi2_testkit::bench::{median, Case, Stepper, H, HOUR};
use fmi2_testkit::binary::{cdylib_path, value_reference};
use fmi2_testkit::counting_allocator::CountingAllocator;
use fmi2_testkit::loader::{Library, Slave};
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::time::{Duration, Instant};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// ---- the cases ----------------------------------------------------------------

/// Memory budget per controller instance (L = 1000), bytes.
const MEMORY_BUDGET: usize = 512 * 1024;

/// The model under test.
type Fmu = Controller;
/// Its crate, as the cdylib is named.
const CRATE: &str = "fmu_controller";

/// Inputs held during the run: reference 8 deg, heading 7.98 deg.
const INPUTS: &[(&str, f64)] = &[
    ("heading_reference", 0.139_626_340_159_546_37),
    ("heading_measured", 0.139_277_274_309_147_5),
];

const CASES: &[Case] = &[
    Case {
        id: "controller/pid",
        integers: &[("strategy", 1), ("sea_state", 4)],
        reals: INPUTS,
        budget_ns: Some(100.0),
    },
    Case {
        id: "controller/adrc",
        integers: &[("strategy", 2), ("sea_state", 4)],
        reals: INPUTS,
        budget_ns: Some(200.0),
    },
    Case {
        id: "controller/foadrc_gl_L100",
        integers: &[
            ("strategy", 3),
            ("foadrc_memory", 100),
            ("fractional_method", 0),
            ("sea_state", 4),
        ],
        reals: INPUTS,
        budget_ns: None,
    },
    Case {
        id: "controller/foadrc_gl_L1000",
        integers: &[
            ("strategy", 3),
            ("foadrc_memory", 1000),
            ("fractional_method", 0),
            ("sea_state", 4),
        ],
        reals: INPUTS,
        budget_ns: Some(800.0),
    },
    Case {
        id: "controller/foadrc_gl_L10000",
        integers: &[
            ("strategy", 3),
            ("foadrc_memory", 10000),
            ("fractional_method", 0),
            ("sea_state", 4),
        ],
        reals: INPUTS,
        budget_ns: None,
    },
    Case {
        id: "controller/foadrc_oustaloup",
        integers: &[("strategy", 3), ("fractional_method", 1), ("sea_state", 4)],
        reals: INPUTS,
        budget_ns: None,
    },
    Case {
        id: "controller/fusion_gl_L1000",
        integers: &[
            ("strategy", 0),
            ("foadrc_memory", 1000),
            ("fractional_method", 0),
            ("sea_state", 4),
        ],
        reals: INPUTS,
        budget_ns: Some(2000.0),
    },
    Case {
        id: "controller/fusion_oustaloup",
        integers: &[("strategy", 0), ("fractional_method", 1), ("sea_state", 4)],
        reals: INPUTS,
        budget_ns: None,
    },
];

// ---- closed loop with the plant in calm water -----------------------------------

/// The controller and the plant's cdylib in a Gauss-Seidel loop (the order
/// of scripts/auvsim/cosim.py), calm water and no sensor noise.
struct ClosedLoop<'l> {
    controller: Slave<'l>,
    plant: Slave<'l>,
    k: u64,
    vr_measured: [u32; 1],
    vr_heading: [u32; 1],
    vr_command: [u32; 1],
    vr_rudder: [u32; 1],
}

impl<'l> ClosedLoop<'l> {
    fn new(controller_library: &'l Library, plant_library: &'l Library, case: &Case) -> Self {
        let controller = Stepper::<Fmu>::new(controller_library, case).slave;
        let guid = Plant::GUID;
        let plant = Slave::instantiate(plant_library, "plant", guid, false)
            .unwrap_or_else(|log| panic!("plant fmi2Instantiate failed: {log:?}"));
        let integers = [("wave_model", 0), ("current_model", 0), ("sea_state", 0)];
        for (name, value) in integers {
            let vr = value_reference::<Plant>(name);
            assert_eq!(plant.set_integer(&[vr], &[value]), Status::Ok, "{name}");
        }
        let reals = [("heading_noise_std", 0.0), ("initial_heading", 0.0)];
        for (name, value) in reals {
            let vr = value_reference::<Plant>(name);
            assert_eq!(plant.set_real(&[vr], &[value]), Status::Ok, "{name}");
        }
        assert_eq!(plant.initialize(), Status::Ok);
        ClosedLoop {
            controller,
            plant,
            k: 0,
            vr_measured: [value_reference::<Plant>("heading_measured")],
            vr_heading: [value_reference::<Controller>("heading_measured")],
            vr_command: [value_reference::<Controller>("rudder_command")],
            vr_rudder: [value_reference::<Plant>("rudder_command")],
        }
    }

    /// `n` loop steps (exchange, controller step, plant step); the wall time.
    #[inline(never)]
    fn steps(&mut self, n: u64) -> Duration {
        let (c, p) = (self.controller.component, self.plant.component);
        let (ca, pa) = (self.controller.api, self.plant.api);
        let mut value = [0.0f64];
        let mut worst = 0;
        let start = Instant::now();
        for _ in 0..n {
            let t = self.k as f64 * H;
            // SAFETY: live, initialized components; arrays of one element.
            unsafe {
                worst |= (pa.get_real)(p, self.vr_measured.as_ptr(), 1, value.as_mut_ptr());
                worst |= (ca.set_real)(c, self.vr_heading.as_ptr(), 1, value.as_ptr());
                worst |= (ca.get_real)(c, self.vr_command.as_ptr(), 1, value.as_mut_ptr());
                worst |= (pa.set_real)(p, self.vr_rudder.as_ptr(), 1, value.as_ptr());
                worst |= (ca.do_step)(c, t, H, 1);
                worst |= (pa.do_step)(p, t, H, 1);
            }
            self.k += 1;
        }
        let elapsed = start.elapsed();
        assert_eq!(
            worst,
            0,
            "closed loop failed: {:?} {:?}",
            self.controller.take_log(),
            self.plant.take_log()
        );
        elapsed
    }

    fn median_ns(&mut self, blocks: usize, size: u64) -> f64 {
        let mut ns: Vec<f64> = (0..blocks)
            .map(|_| self.steps(size).as_nanos() as f64 / size as f64)
            .collect();
        median(&mut ns)
    }
}

/// First simulated minute vs after one simulated hour of the calm closed loop.
fn calm_closed_loop(controller: &Library, plant: &Library) {
    println!(
        "Closed loop with {} in calm water, no sensor noise: one loop step",
        Plant::MODEL_IDENTIFIER
    );
    println!("(exchange + controller fmi2DoStep + plant fmi2DoStep), median ns per step");
    println!(
        "{:<30} {:>12} {:>12} {:>8}",
        "controller case", "first 60 s", "after 1 h", "ratio"
    );
    for case in CASES {
        let mut run = ClosedLoop::new(controller, plant, case);
        let early = run.median_ns(12, 500);
        run.steps(HOUR - run.k);
        let late = run.median_ns(12, 500);
        println!(
            "{:<30} {:>12.1} {:>12.1} {:>8.2}",
            case.id,
            early,
            late,
            late / early
        );
    }
    println!();
}

fn main() {
    if let Some(library) = fmi2_testkit::bench::main::<Fmu>(CRATE, CASES, MEMORY_BUDGET) {
        let plant = Library::load(&cdylib_path("fmu_plant")).expect("load the plant cdylib");
        calm_closed_loop(&library, &plant);
    }
}
