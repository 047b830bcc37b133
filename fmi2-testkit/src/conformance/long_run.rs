//! Long runs: the FMU time does not drift and the cost per step does not grow.

use super::*;

/// What [`long_run`] measured.
#[derive(Clone, Debug)]
pub struct LongRunReport {
    pub steps: u64,
    pub step_size: f64,
    /// `fmi2LastSuccessfulTime` after the last step.
    pub final_time: f64,
    /// Steps after which `fmi2LastSuccessfulTime` differed from
    /// `(n * h_ns) as f64 / 1e9` in any bit.
    pub time_mismatches: u64,
    /// Output reads (every tenth step) with a non-finite Real output.
    pub non_finite_reads: u64,
    /// Cost per step (set input, fmi2DoStep, time query, output reads): the
    /// fastest window of `window` steps in the first and in the last
    /// `span` steps, ns.
    pub first_ns_per_step: f64,
    pub last_ns_per_step: f64,
    pub window: u64,
    pub span: u64,
}

impl LongRunReport {
    /// Cost per step at the end over cost per step at the start.
    pub fn cost_ratio(&self) -> f64 {
        self.last_ns_per_step / self.first_ns_per_step
    }
}

/// `steps` communication steps of the nominal size through the C ABI, the
/// master's time computed from integers (`n * h_ns / 1e9`), the drive input
/// varying slowly: checks after every step that the FMU's own time
/// (`fmi2LastSuccessfulTime`) equals `n * h` exactly as the core keeps it
/// (whole nanoseconds), reads every Real output every tenth step, and times
/// windows of `window` steps to compare the cost per step of the first and
/// the last `span` steps (the fastest window of each, robust to a busy
/// machine). `configure` runs before initialization.
pub fn long_run<M: Model>(
    library: &Path,
    steps: u64,
    window: u64,
    span: u64,
    configure: impl FnOnce(&Slave),
) -> LongRunReport {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let h_ns = (h * 1e9).round() as u64;
    let s = instance::<M>(&lib, "long-run");
    configure(&s);
    initialize(&s);
    let drive = [iface.drive.value_reference];
    let mut outputs = vec![0.0f64; iface.real_outputs.len()];
    let (mut mismatches, mut non_finite) = (0u64, 0u64);
    let (mut first, mut last) = (f64::INFINITY, f64::INFINITY);
    let mut window_start = std::time::Instant::now();
    let mut final_time = 0.0;
    for n in 0..steps {
        let value = [iface.drive_value(0, n)];
        let t = (n * h_ns) as f64 / 1e9;
        let expected = ((n + 1) * h_ns) as f64 / 1e9;
        let mut now = f64::NAN;
        // SAFETY: live component, arrays of the stated lengths, writable time.
        let (set, step, time) = unsafe {
            (
                (s.api.set_real)(s.component, drive.as_ptr(), 1, value.as_ptr()),
                (s.api.do_step)(s.component, t, h, 1),
                (s.api.get_real_status)(s.component, status_kind::LAST_SUCCESSFUL_TIME, &mut now),
            )
        };
        if set != 0 || step != 0 || time != 0 {
            panic!(
                "step {n} at t = {t}: fmi2SetReal {set}, fmi2DoStep {step}, fmi2GetRealStatus \
                 {time}: {}",
                show(&s.take_log())
            );
        }
        if now.to_bits() != expected.to_bits() {
            mismatches += 1;
        }
        final_time = now;
        if n % 10 == 9 {
            // SAFETY: arrays of the stated lengths.
            let status = unsafe {
                (s.api.get_real)(
                    s.component,
                    iface.real_outputs.as_ptr(),
                    outputs.len(),
                    outputs.as_mut_ptr(),
                )
            };
            assert_eq!(status, 0, "fmi2GetReal: {}", show(&s.take_log()));
            if outputs.iter().any(|x| !x.is_finite()) {
                non_finite += 1;
            }
        }
        if (n + 1) % window == 0 {
            let ns = window_start.elapsed().as_nanos() as f64 / window as f64;
            if n < span {
                first = first.min(ns);
            }
            if n >= steps - span {
                last = last.min(ns);
            }
            window_start = std::time::Instant::now();
        }
    }
    let _ = s.take_log();
    LongRunReport {
        steps,
        step_size: h,
        final_time,
        time_mismatches: mismatches,
        non_finite_reads: non_finite,
        first_ns_per_step: first,
        last_ns_per_step: last,
        window,
        span,
    }
}
