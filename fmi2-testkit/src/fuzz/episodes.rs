//! Reference episodes: rejected calls interleaved with a legal run lose nothing.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    /// Between two legal calls: up to three calls predicted to be rejected or
    /// read-only (or a checkpoint/restore round trip).
    pub(super) fn inject(&mut self) {
        let n = self.rng.below(4);
        self.quiet = true;
        for _ in 0..n {
            for _ in 0..20 {
                if self.broken || self.random_call() {
                    break;
                }
            }
        }
        self.quiet = false;
    }

    /// A legal call that must return fmi2OK.
    pub(super) fn legal(
        &mut self,
        f: F,
        what: &str,
        call: impl FnOnce(&Api, Component) -> c_int,
    ) -> bool {
        let code = call(self.api(), self.c());
        let m = self.sh.machine;
        let describe = || format!("{what} (legal reference sequence) in state {}", m.name());
        self.finish(f, &Expect::OK, code, &describe) == Some(Status::Ok)
    }

    /// The next call of the reference sequence, `legal`, after [`inject`]ed
    /// ones: whether the episode goes on.
    ///
    /// [`inject`]: Self::inject
    pub(super) fn injected_then_legal(
        &mut self,
        f: F,
        what: &str,
        call: impl FnOnce(&Api, Component) -> c_int,
    ) -> bool {
        self.inject();
        !self.broken && self.legal(f, what, call)
    }

    /// The outputs now, as bits (legal getters).
    pub(super) fn observe(&mut self) -> Option<Vec<u64>> {
        let reals = self.t.real_outputs.clone();
        let ints = self.t.integer_outputs.clone();
        let mut r = vec![0.0f64; reals.len()];
        let mut i = vec![0 as c_int; ints.len()];
        let ok = self.legal(F::GetReal, "fmi2GetReal(outputs)", |api, c| unsafe {
            // SAFETY: arrays of nvr elements.
            (api.get_real)(c, reals.as_ptr(), reals.len(), r.as_mut_ptr())
        }) && self.legal(F::GetInteger, "fmi2GetInteger(outputs)", |api, c| unsafe {
            // SAFETY: arrays of nvr elements.
            (api.get_integer)(c, ints.as_ptr(), ints.len(), i.as_mut_ptr())
        });
        ok.then(|| {
            r.iter()
                .map(|x| x.to_bits())
                .chain(i.iter().map(|&x| x as u32 as u64))
                .collect()
        })
    }

    /// Reset, set up, initialize and step with fixed inputs, with rejected and
    /// read-only calls in between: the outputs must equal `reference`.
    pub(super) fn episode(&mut self, reference: &[Vec<u64>]) {
        self.report.reference_episodes += 1;
        let episode = self.report.reference_episodes;
        let h = M::DEFAULT_EXPERIMENT.step_size;
        let drive = M::VARIABLES[self.t.drive].value_reference;
        if !self.injected_then_legal(F::Reset, "fmi2Reset", |api, c| unsafe { (api.reset)(c) }) {
            return;
        }
        self.sh = Self::fresh_snap(&self.t);
        if !self.injected_then_legal(
            F::SetupExperiment,
            "fmi2SetupExperiment(0, no stop time)",
            |api, c| unsafe { (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0) },
        ) {
            return;
        }
        if !self.injected_then_legal(
            F::EnterInitializationMode,
            "fmi2EnterInitializationMode",
            |api, c| unsafe { (api.enter_initialization_mode)(c) },
        ) {
            return;
        }
        self.sh.machine = MachineState::InitializationMode;
        if !self.injected_then_legal(
            F::ExitInitializationMode,
            "fmi2ExitInitializationMode",
            |api, c| unsafe { (api.exit_initialization_mode)(c) },
        ) {
            return;
        }
        self.sh.machine = MachineState::StepComplete;
        self.sh.initialized = true;
        for (k, expected) in reference.iter().enumerate() {
            let k = k as u64;
            let value = drive_value(k);
            if !self.injected_then_legal(F::SetReal, "fmi2SetReal(drive input)", |api, c| unsafe {
                (api.set_real)(c, &drive, 1, &value)
            }) {
                return;
            }
            self.sh.values[self.t.drive] = value.to_bits();
            if !self.injected_then_legal(F::DoStep, "fmi2DoStep", |api, c| unsafe {
                (api.do_step)(c, k as f64 * h, h, 1)
            }) {
                return;
            }
            self.sh.elapsed_ns += (h * NS_PER_S).round() as u64;
            self.inject();
            if self.broken {
                return;
            }
            let Some(row) = self.observe() else { return };
            if let Some(col) = (0..row.len()).find(|&i| row[i] != expected[i]) {
                let vr = self
                    .t
                    .real_outputs
                    .iter()
                    .chain(&self.t.integer_outputs)
                    .nth(col)
                    .copied();
                self.violation(
                    F::DoStep,
                    &format!(
                        "reference episode {episode}: after step {k}, output vr {vr:?} is {:#x}, the \
                         clean run has {:#x}: a rejected or read-only call changed the trajectory",
                        row[col], expected[col]
                    ),
                    "reference sequence with interleaved rejected calls".into(),
                    &[],
                );
                return;
            }
        }
    }
}

/// The drive input of the reference sequence at step `k` (compared only
/// within one process: the platform sin is fine here).
#[allow(clippy::disallowed_methods)]
pub(super) fn drive_value(k: u64) -> f64 {
    0.1 + 0.08 * (0.05 * k as f64).sin()
}

/// The reference: a clean instance running the legal sequence.
pub(super) fn clean_run<M: Model>(lib: &Library, t: &Table, steps: u64) -> Vec<Vec<u64>> {
    let s = Slave::instantiate(lib, "clean", M::GUID, false)
        .unwrap_or_else(|log| panic!("fmi2Instantiate: {log:?}"));
    assert_eq!(s.initialize(), Status::Ok, "{:?}", s.take_log());
    let h = M::DEFAULT_EXPERIMENT.step_size;
    let drive = M::VARIABLES[t.drive].value_reference;
    let mut rows = Vec::new();
    for k in 0..steps {
        let value = drive_value(k);
        assert_eq!(s.set_real(&[drive], &[value]), Status::Ok);
        assert_eq!(s.do_step(k as f64 * h, h), Status::Ok, "{:?}", s.take_log());
        let (a, r) = s.get_real(&t.real_outputs);
        let (b, i) = s.get_integer(&t.integer_outputs);
        assert!(a == Status::Ok && b == Status::Ok);
        rows.push(
            r.iter()
                .map(|x| x.to_bits())
                .chain(i.iter().map(|&x| x as u32 as u64))
                .collect(),
        );
    }
    let moving = rows.iter().any(|r| r != &rows[0]);
    assert!(
        moving,
        "the reference trajectory of {} is trivial",
        M::MODEL_IDENTIFIER
    );
    rows
}
