//! The step benchmarks' harness (feature `bench`): one `fmi2DoStep(t, h)` of
//! a built FMU through its C symbols, timed by criterion, and beside it one
//! `fmi3DoStep(t, h)` of the same binary in the same scenario (criterion id
//! `<case>/fmi3`), plus the cost after a simulated hour, the bytes per
//! in-process instance and the allocations per 10 000 steps, printed as one
//! table with the fmi3/fmi2 ratio per case. Each FMU's `benches/*_step.rs`
//! lists its cases and calls [`run_case`] and [`print_table`]; the bench
//! binary installs [`crate::counting_allocator::CountingAllocator`].

use crate::binary::{cdylib_path, load, value_reference};
use crate::counting_allocator::{allocations, live_bytes};
use crate::driver::is_enumeration;
use crate::fmi3::instantiation_token;
use crate::fmi3::loader::{load3, Instance3, Library3};
use crate::loader::{Library, Slave};
use criterion::Criterion;
use fmi2::{Instance, Logger, Model, Status};
use std::cell::RefCell;
use std::time::{Duration, Instant};

/// Communication step, s.
pub const H: f64 = 0.01;
/// Largest ratio of fmi3DoStep to fmi2DoStep the table calls ok: the FMI
/// 3.0 layer adds four output writes and must otherwise cost what FMI 2.0
/// does.
pub const FMI3_SLACK: f64 = 1.05;
/// Steps in one simulated hour.
pub const HOUR: u64 = 360_000;

/// One benchmark case: parameters and held inputs, set before initialization.
pub struct Case {
    /// Criterion id.
    pub id: &'static str,
    /// Integer parameters and inputs set before initialization.
    pub integers: &'static [(&'static str, i32)],
    /// Real parameters and inputs set before initialization and held.
    pub reals: &'static [(&'static str, f64)],
    /// Budget in ns per step, where the performance docs set one.
    pub budget_ns: Option<f64>,
}

/// One instance of the FMU under test, loaded through its C symbols.
pub struct Stepper<'l, M> {
    pub slave: Slave<'l>,
    pub k: u64,
    model: std::marker::PhantomData<M>,
}

impl<'l, M: Model> Stepper<'l, M> {
    pub fn new(library: &'l Library, case: &Case) -> Stepper<'l, M> {
        let guid = M::GUID;
        let slave = Slave::instantiate(library, case.id, guid, false)
            .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {log:?}"));
        for &(name, value) in case.integers {
            let vr = value_reference::<M>(name);
            assert_eq!(slave.set_integer(&[vr], &[value]), Status::Ok, "{name}");
        }
        for &(name, value) in case.reals {
            let vr = value_reference::<M>(name);
            assert_eq!(slave.set_real(&[vr], &[value]), Status::Ok, "{name}");
        }
        assert_eq!(slave.initialize(), Status::Ok, "{}", case.id);
        Stepper {
            slave,
            k: 0,
            model: std::marker::PhantomData,
        }
    }

    /// `n` calls of `fmi2DoStep(k h, h)`; returns the wall time.
    #[inline(never)]
    pub fn steps(&mut self, n: u64) -> Duration {
        let api = self.slave.api;
        let component = self.slave.component;
        let mut worst = 0;
        let start = Instant::now();
        for _ in 0..n {
            // SAFETY: a live, initialized component.
            worst |= unsafe { (api.do_step)(component, self.k as f64 * H, H, 1) };
            self.k += 1;
        }
        let elapsed = start.elapsed();
        assert_eq!(worst, 0, "fmi2DoStep failed: {:?}", self.slave.take_log());
        elapsed
    }

    /// Median ns per step over `blocks` blocks of `size` steps.
    pub fn median_ns(&mut self, blocks: usize, size: u64) -> f64 {
        let mut ns: Vec<f64> = (0..blocks)
            .map(|_| self.steps(size).as_nanos() as f64 / size as f64)
            .collect();
        median(&mut ns)
    }
}

/// One instance of the FMU under test, loaded through its FMI 3.0 symbols,
/// with the parameters of a [`Case`] (enumerations set as Int64).
pub struct Stepper3<'l> {
    pub instance: Instance3<'l>,
    pub k: u64,
}

impl<'l> Stepper3<'l> {
    pub fn new<M: Model>(library: &'l Library3, case: &Case) -> Stepper3<'l> {
        let instance = Instance3::instantiate(library, case.id, &instantiation_token::<M>(), false)
            .unwrap_or_else(|log| panic!("fmi3InstantiateCoSimulation failed: {log:?}"));
        for &(name, value) in case.integers {
            let vr = value_reference::<M>(name);
            let status = if is_enumeration::<M>(vr) {
                instance.set_int64(&[vr], &[value.into()])
            } else {
                instance.set_int32(&[vr], &[value])
            };
            assert_eq!(status, Status::Ok, "{name}: {:?}", instance.take_log());
        }
        for &(name, value) in case.reals {
            let vr = value_reference::<M>(name);
            assert_eq!(instance.set_float64(&[vr], &[value]), Status::Ok, "{name}");
        }
        assert_eq!(instance.initialize(), Status::Ok, "{}", case.id);
        Stepper3 { instance, k: 0 }
    }

    /// `n` calls of `fmi3DoStep(k h, h)`, reading the four outputs as a
    /// master does; returns the wall time.
    #[inline(never)]
    pub fn steps(&mut self, n: u64) -> Duration {
        let api = self.instance.api;
        let instance = self.instance.instance;
        let mut worst = 0;
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        let start = Instant::now();
        for _ in 0..n {
            // SAFETY: a live, initialized instance and four writable outputs.
            worst |= unsafe {
                (api.do_step)(
                    instance,
                    self.k as f64 * H,
                    H,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            };
            worst |= (terminate as i32) << 4;
            self.k += 1;
        }
        let elapsed = start.elapsed();
        assert_eq!(
            worst,
            0,
            "fmi3DoStep failed: {:?}",
            self.instance.take_log()
        );
        elapsed
    }
}

pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// What the table reports for one case.
pub struct Row {
    id: &'static str,
    budget_ns: Option<f64>,
    ns: f64,
    /// The same case through fmi3DoStep.
    ns3: f64,
    /// fmi3DoStep / fmi2DoStep from [`paired_ratio`].
    paired: f64,
    first_minute_ns: f64,
    after_hour_ns: f64,
    bytes: usize,
    allocations: usize,
}

/// Bytes allocated and not freed by instantiation and initialization of an
/// in-process instance (boxed, as `fmi2Instantiate` does), and the
/// allocations made by 10 000 steps afterwards.
fn memory_and_allocations<M: Model>(case: &Case) -> (usize, usize) {
    let guid = M::GUID;
    let before = live_bytes();
    let mut instance = Box::new(
        Instance::<M>::instantiate(Some(guid), 1, None, Logger::silent()).expect("instantiate"),
    );
    for &(name, value) in case.integers {
        let vr = value_reference::<M>(name);
        assert_eq!(instance.set_integer(&[vr], &[value]), Status::Ok, "{name}");
    }
    for &(name, value) in case.reals {
        let vr = value_reference::<M>(name);
        assert_eq!(instance.set_real(&[vr], &[value]), Status::Ok, "{name}");
    }
    assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    assert_eq!(instance.exit_initialization_mode(), Status::Ok);
    let bytes = (live_bytes() - before) as usize;
    let events = allocations();
    for k in 0..10_000u64 {
        assert_eq!(instance.do_step(k as f64 * H, H), Status::Ok);
    }
    let allocations = allocations() - events;
    drop(instance);
    (bytes, allocations)
}

/// The median ns per step of criterion's measured samples (it calls the
/// routine during warm-up too; its measurement is the last `sample_size`,
/// 100, calls); `None` when nothing was measured.
fn measured_median(samples: Vec<(u64, Duration)>) -> Option<f64> {
    if samples.is_empty() {
        return None;
    }
    let measured = &samples[samples.len().saturating_sub(100)..];
    let mut per_step: Vec<f64> = measured
        .iter()
        .map(|(n, d)| d.as_nanos() as f64 / *n as f64)
        .collect();
    Some(median(&mut per_step))
}

/// The ratio fmi3DoStep / fmi2DoStep measured in alternating blocks of
/// 1000 steps of two fresh instances (101 pairs, the median of the pairs'
/// ratios): criterion measures the two benches one after the other, so a
/// change of machine load between them shows up as a difference; pairing
/// adjacent blocks cancels it.
fn paired_ratio<M: Model>(library: &Library, library3: &Library3, case: &Case) -> f64 {
    let mut two = Stepper::<M>::new(library, case);
    let mut three = Stepper3::new::<M>(library3, case);
    two.steps(1000);
    three.steps(1000);
    let mut ratios: Vec<f64> = (0..101)
        .map(|_| {
            let t2 = two.steps(1000).as_nanos() as f64;
            let t3 = three.steps(1000).as_nanos() as f64;
            t3 / t2
        })
        .collect();
    median(&mut ratios)
}

/// Criterion id of the fmi3DoStep bench of a case.
pub fn fmi3_id(case: &Case) -> String {
    format!("{}/fmi3", case.id)
}

pub fn run_case<M: Model>(
    criterion: &mut Criterion,
    library: &Library,
    library3: &Library3,
    case: &Case,
    extras: bool,
) -> Option<Row> {
    let samples: RefCell<Vec<(u64, Duration)>> = RefCell::new(Vec::new());
    {
        let mut stepper = Stepper::<M>::new(library, case);
        stepper.steps(1000);
        criterion.bench_function(case.id, |b| {
            b.iter_custom(|iters| {
                let elapsed = stepper.steps(iters);
                samples.borrow_mut().push((iters, elapsed));
                elapsed
            })
        });
    }
    let samples3: RefCell<Vec<(u64, Duration)>> = RefCell::new(Vec::new());
    {
        let mut stepper = Stepper3::new::<M>(library3, case);
        stepper.steps(1000);
        criterion.bench_function(&fmi3_id(case), |b| {
            b.iter_custom(|iters| {
                let elapsed = stepper.steps(iters);
                samples3.borrow_mut().push((iters, elapsed));
                elapsed
            })
        });
    }
    if !extras {
        return None;
    }
    let ns = measured_median(samples.into_inner())?;
    let ns3 = measured_median(samples3.into_inner())?;
    let paired = paired_ratio::<M>(library, library3, case);

    // Cost over the first simulated minute, then after one simulated hour.
    let mut fresh = Stepper::<M>::new(library, case);
    let first_minute_ns = fresh.median_ns(12, 500);
    fresh.steps(HOUR - fresh.k);
    let after_hour_ns = fresh.median_ns(12, 500);
    drop(fresh);

    let (bytes, allocations) = memory_and_allocations::<M>(case);
    Some(Row {
        id: case.id,
        budget_ns: case.budget_ns,
        ns,
        ns3,
        paired,
        first_minute_ns,
        after_hour_ns,
        bytes,
        allocations,
    })
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "ok"
    } else {
        "OVER BUDGET"
    }
}

pub fn print_table<M: Model>(rows: &[Row], memory_budget: usize) {
    println!();
    println!(
        "{} fmi2DoStep(t, 0.01) through the C ABI, ns per step (median of criterion's samples); \
         fmi3: fmi3DoStep of the same binary, same case (id <case>/fmi3); paired: \
         fmi3/fmi2 in alternating blocks (the verdict's FMI 3.0 criterion, <= 1.05); the \
         budget is fmi2DoStep's",
        M::MODEL_IDENTIFIER
    );
    println!(
        "{:<28} {:>9} {:>9} {:>9} {:>7} {:>8} {:>12} {:>12} {:>11} {:>9} {:>12}  verdict",
        "case",
        "ns/step",
        "fmi3",
        "fmi3/fmi2",
        "paired",
        "budget",
        "first 60 s",
        "after 1 h",
        "bytes/inst",
        "budget",
        "allocs/10k"
    );
    for r in rows {
        let time_ok = r.budget_ns.is_none_or(|b| r.ns <= b);
        let memory_ok = r.bytes <= memory_budget;
        println!(
            "{:<28} {:>9.1} {:>9.1} {:>9.3} {:>7.3} {:>8} {:>12.1} {:>12.1} {:>11} {:>9} {:>12}  {}",
            r.id,
            r.ns,
            r.ns3,
            r.ns3 / r.ns,
            r.paired,
            r.budget_ns.map_or("-".into(), |b| format!("{b:.0}")),
            r.first_minute_ns,
            r.after_hour_ns,
            r.bytes,
            memory_budget,
            r.allocations,
            if r.paired > FMI3_SLACK {
                "FMI3 OVER 5 %"
            } else {
                verdict(time_ok && memory_ok && r.allocations == 0)
            },
        );
    }
    println!();
}

/// The whole bench binary: load the cdylib of `crate_name`, run every case
/// under criterion and print the budget table. Returns the loaded library
/// when cases were measured (not under `cargo test`'s `--test`/`--list`), for
/// a caller's extra measurements.
pub fn main<M: Model>(crate_name: &str, cases: &[Case], memory_budget: usize) -> Option<Library> {
    let test_mode = std::env::args().any(|a| a == "--test" || a == "--list");
    let path = cdylib_path(crate_name);
    let library = load(&path);
    let library3 = load3(&path);
    if !test_mode {
        println!("binary under test: {}", path.display());
    }
    let mut criterion = Criterion::default().configure_from_args();
    let rows: Vec<Row> = cases
        .iter()
        .filter_map(|case| run_case::<M>(&mut criterion, &library, &library3, case, !test_mode))
        .collect();
    criterion.final_summary();
    if rows.is_empty() {
        return None;
    }
    print_table::<M>(&rows, memory_budget);
    Some(library)
}
