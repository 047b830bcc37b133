//! Cost of `fmi2Instantiate` immediately followed by `fmi2FreeInstance`
//! through the C ABI, for `AuvHeadingPlant`, `AuvHeadingController` and a
//! minimal hand-coded C FMU (`c/baseline_vanderpol.c`, a two-state Van der
//! Pol oscillator doing what a C FMU like the Reference FMUs' VanDerPol does
//! at instantiation), all three measured in the same run.
//! `cargo bench -p fmu-benches --bench instantiate`.
//!
//! Budget: each FMU's pair within 50 x the baseline's (docs/performance.md).
//! The FMUs compare the importer's GUID with a constant embedded at build
//! time; an FMU that rendered and hashed its description at instantiation
//! would be thousands of times the baseline.
//!
//! The FMU binaries are the cdylibs that `cargo bench` built for this bench
//! (`target/release/deps/lib*.so`, next to the bench binary); the baseline is
//! the shared library that `build.rs` compiled into `OUT_DIR`. All three are
//! loaded with `libloading` and called only through their C symbols, with
//! the arguments an importer passes: `fmi2Instantiate(name, fmi2CoSimulation,
//! guid, "", &callbacks, visible = false, loggingOn = false)`, the FMUs with
//! their own GUID (`Model::GUID`, the constant they compare with), and
//! callbacks with a logger and the C library's `calloc` / `free`. Every pair
//! is checked to have returned an instance, and the logger to have stayed
//! silent, so a refused instantiation can not pass for a fast one.
//!
//! After criterion's own output the bench prints one table: the median of
//! criterion's samples in ns per pair for each binary, the ratio to the
//! baseline, the budget and the verdict.

use criterion::Criterion;
use fmi2::Model;
use fmu_controller::Controller;
use fmu_plant::Plant;
use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// An FMU's pair may cost at most this many times the baseline's.
const RATIO_BUDGET: f64 = 50.0;

/// The GUID that `c/baseline_vanderpol.c` accepts.
const BASELINE_GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

/// The baseline library built by `build.rs`.
const BASELINE_LIBRARY: &str = env!("BASELINE_VANDERPOL_LIB");

const INSTANCE_NAME: &CStr = c"instantiate-bench";
/// `fmi2CoSimulation`.
const CO_SIMULATION: c_int = 1;
/// `fmi2False`.
const FALSE: c_int = 0;

// ---- loading the three binaries -------------------------------------------------

/// `fmi2CallbackFunctions`. FMI declares the logger variadic; a non-variadic
/// function with the same leading parameters is what C and Python importers
/// pass in practice (it reads no variadic argument).
#[repr(C)]
struct CallbackFunctions {
    logger: Option<
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    >,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

extern "C" {
    // The C library's allocator (std links it): the host allocator handed to
    // the FMUs, as an importer written in C would.
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// Lines the binaries logged; any line means a refused or failing call.
static LOG_LINES: AtomicUsize = AtomicUsize::new(0);

unsafe extern "C" fn count_log_line(
    _environment: *mut c_void,
    _instance: *const c_char,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
    LOG_LINES.fetch_add(1, Ordering::Relaxed);
}

fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(count_log_line),
        allocate_memory: Some(calloc),
        free_memory: Some(free),
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> *mut c_void;
type FreeInstance = unsafe extern "C" fn(*mut c_void);
type DoStep = unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int;
type GetReal = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64) -> c_int;

/// One loaded binary and the GUID it accepts.
struct Binary {
    label: &'static str,
    path: PathBuf,
    guid: CString,
    library: libloading::Library,
    instantiate: Instantiate,
    free_instance: FreeInstance,
}

impl Binary {
    fn load(label: &'static str, path: &Path, guid: &str) -> Binary {
        // SAFETY: the three libraries are this workspace's own builds; their
        // initialisers only register the code (no global constructors with
        // side effects), and they are never unloaded while a symbol is used
        // (`Binary` owns the library and the copied symbols together).
        let library = unsafe { libloading::Library::new(path) }
            .unwrap_or_else(|e| panic!("load {}: {e}", path.display()));
        // SAFETY: both symbols have the FMI 2.0 signatures declared by
        // `Instantiate` and `FreeInstance` (fmi2Functions.h).
        let (instantiate, free_instance) = unsafe {
            (
                *library
                    .get::<Instantiate>(b"fmi2Instantiate\0")
                    .unwrap_or_else(|e| panic!("{}: fmi2Instantiate: {e}", path.display())),
                *library
                    .get::<FreeInstance>(b"fmi2FreeInstance\0")
                    .unwrap_or_else(|e| panic!("{}: fmi2FreeInstance: {e}", path.display())),
            )
        };
        Binary {
            label,
            path: path.to_path_buf(),
            guid: CString::new(guid).expect("a GUID has no NUL"),
            library,
            instantiate,
            free_instance,
        }
    }

    /// `n` pairs of `fmi2Instantiate` + `fmi2FreeInstance`; the wall time.
    /// Panics (here, never inside a C call) if any instantiation was refused.
    #[inline(never)]
    fn pairs(&self, callbacks: &CallbackFunctions, n: u64) -> Duration {
        let mut refused = 0u64;
        let start = Instant::now();
        for _ in 0..n {
            // SAFETY: NUL-terminated strings and a callback struct that
            // outlive the call; the returned instance, if any, is freed
            // exactly once and not used afterwards.
            unsafe {
                let component = (self.instantiate)(
                    INSTANCE_NAME.as_ptr(),
                    CO_SIMULATION,
                    self.guid.as_ptr(),
                    c"".as_ptr(),
                    callbacks,
                    FALSE,
                    FALSE,
                );
                if component.is_null() {
                    refused += 1;
                } else {
                    (self.free_instance)(component);
                }
            }
        }
        let elapsed = start.elapsed();
        assert_eq!(
            refused,
            0,
            "{}: fmi2Instantiate returned NULL ({} log lines)",
            self.label,
            LOG_LINES.load(Ordering::Relaxed)
        );
        elapsed
    }

    /// The baseline's (x0, x1) after one `fmi2DoStep(0, 0.01)`: proof that it
    /// is a working FMU, not an empty allocation.
    fn baseline_state_after_one_step(&self, callbacks: &CallbackFunctions) -> [f64; 2] {
        let mut x = [f64::NAN; 2];
        // SAFETY: the baseline exports both symbols with the FMI 2.0
        // signatures of `DoStep` and `GetReal`; the instance is live from
        // instantiation to the free, `vr` and `x` hold two elements.
        let (step, get) = unsafe {
            let do_step = *self
                .library
                .get::<DoStep>(b"fmi2DoStep\0")
                .expect("fmi2DoStep");
            let get_real = *self
                .library
                .get::<GetReal>(b"fmi2GetReal\0")
                .expect("fmi2GetReal");
            let component = (self.instantiate)(
                INSTANCE_NAME.as_ptr(),
                CO_SIMULATION,
                self.guid.as_ptr(),
                c"".as_ptr(),
                callbacks,
                FALSE,
                FALSE,
            );
            assert!(!component.is_null(), "the baseline refused its own GUID");
            let step = do_step(component, 0.0, 0.01, 1);
            let get = get_real(component, [0u32, 1].as_ptr(), 2, x.as_mut_ptr());
            (self.free_instance)(component);
            (step, get)
        };
        assert_eq!((step, get), (0, 0), "baseline fmi2DoStep / fmi2GetReal");
        x
    }
}

/// The cdylib of `crate_name` that cargo built next to this bench binary
/// (`target/<profile>/deps/`; `cargo bench` does not refresh the copies one
/// level up, so they are never used).
fn cdylib_next_to_bench(crate_name: &str) -> PathBuf {
    let file = format!(
        "{}{crate_name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    let exe = std::env::current_exe().expect("current_exe");
    let path = exe.parent().expect("the bench has a folder").join(file);
    assert!(
        path.is_file(),
        "{} not found next to {}: cargo builds it there for a bench that depends on the crate",
        path.display(),
        exe.display()
    );
    path
}

/// The Van der Pol state after one 0.01 s step of ten forward Euler
/// sub-steps from (2, 0), mu = 1: what the baseline must report.
fn expected_euler_step() -> [f64; 2] {
    let (mut x0, mut x1, mu) = (2.0f64, 0.0f64, 1.0f64);
    let h = 0.01 / 10.0;
    for _ in 0..10 {
        let dx0 = x1;
        let dx1 = mu * (1.0 - x0 * x0) * x1 - x0;
        x0 += h * dx0;
        x1 += h * dx1;
    }
    [x0, x1]
}

// ---- measurement and table ------------------------------------------------------

/// Median ns per pair of criterion's measured samples (the last 100 calls of
/// the routine; the earlier ones are its warm-up).
fn measure(criterion: &mut Criterion, binary: &Binary, callbacks: &CallbackFunctions) -> f64 {
    let samples: RefCell<Vec<(u64, Duration)>> = RefCell::new(Vec::new());
    binary.pairs(callbacks, 10_000);
    criterion.bench_function(&format!("instantiate/{}", binary.label), |b| {
        b.iter_custom(|iters| {
            let elapsed = binary.pairs(callbacks, iters);
            samples.borrow_mut().push((iters, elapsed));
            elapsed
        })
    });
    let samples = samples.into_inner();
    let measured = &samples[samples.len().saturating_sub(100)..];
    let mut per_pair: Vec<f64> = measured
        .iter()
        .map(|(n, d)| d.as_nanos() as f64 / *n as f64)
        .collect();
    median(&mut per_pair)
}

/// The median, NaN for no values (criterion filtered the case out).
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

fn main() {
    let test_mode = std::env::args().any(|a| a == "--test" || a == "--list");
    let binaries = [
        Binary::load(
            "plant",
            &cdylib_next_to_bench("fmu_plant"),
            <Plant as Model>::GUID,
        ),
        Binary::load(
            "controller",
            &cdylib_next_to_bench("fmu_controller"),
            <Controller as Model>::GUID,
        ),
        Binary::load(
            "baseline_vanderpol",
            Path::new(BASELINE_LIBRARY),
            BASELINE_GUID,
        ),
    ];
    let callbacks = callbacks();
    let baseline = &binaries[2];

    let x = baseline.baseline_state_after_one_step(&callbacks);
    let expected = expected_euler_step();
    assert!(
        (x[0] - expected[0]).abs() <= 1e-12 && (x[1] - expected[1]).abs() <= 1e-12,
        "baseline state after one step {x:?}, expected {expected:?}"
    );

    if !test_mode {
        for binary in &binaries {
            println!("binary under test: {}", binary.path.display());
        }
    }
    let mut criterion = Criterion::default().configure_from_args();
    let ns: Vec<f64> = binaries
        .iter()
        .map(|binary| measure(&mut criterion, binary, &callbacks))
        .collect();
    criterion.final_summary();
    let log_lines = LOG_LINES.load(Ordering::Relaxed);
    assert_eq!(log_lines, 0, "the binaries logged {log_lines} lines");
    if test_mode || ns.iter().any(|v| v.is_nan()) {
        return;
    }

    let baseline_ns = ns[2];
    let budget_ns = RATIO_BUDGET * baseline_ns;
    println!();
    println!(
        "fmi2Instantiate + fmi2FreeInstance through the C ABI, ns per pair \
         (median of criterion's samples)"
    );
    println!(
        "{:<28} {:>9} {:>11} {:>18}  verdict",
        "binary", "ns/pair", "x baseline", "budget (50 x) ns"
    );
    let models = [Plant::MODEL_IDENTIFIER, Controller::MODEL_IDENTIFIER];
    for (model, &value) in models.iter().zip(&ns) {
        println!(
            "{:<28} {:>9.1} {:>11.2} {:>18.1}  {}",
            model,
            value,
            value / baseline_ns,
            budget_ns,
            if value <= budget_ns {
                "met"
            } else {
                "OVER BUDGET"
            }
        );
    }
    println!(
        "{:<28} {:>9.1} {:>11.2} {:>18}  -",
        "baseline_vanderpol (C)", baseline_ns, 1.0, "-"
    );
    println!();
}
