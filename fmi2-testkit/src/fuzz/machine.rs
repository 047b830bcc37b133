//! The call-state machine: setup, initialization, termination, reset, steps.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    pub(super) fn setup_experiment(&mut self) -> bool {
        let tolerance_defined = self.rng.pick(&[0, 1, -1]);
        let tolerance = self.any_f64();
        let start = match self.rng.below(100) {
            0..=59 => 0.0,
            60..=79 => self.rng.pick(&[1.5, -3.0, 100.0, 1e6, -1e6, 1e300]),
            _ => self.any_f64(),
        };
        let stop_defined = self.rng.pick(&[0, 0, 1, 1, 2, -1]);
        let stop = match self.rng.below(100) {
            0..=49 => start + self.rng.pick(&[0.0, 0.05, 1.0, 10.0, 1000.0]),
            50..=59 => start - 1.0,
            _ => self.any_f64(),
        };
        let m = self.sh.machine;
        let stop_time = (stop_defined != 0).then_some(stop);
        let exp = if !allowed(F::SetupExperiment, m) {
            Expect::illegal(m)
        } else if !start.is_finite() {
            Expect::error("startTime")
        } else if stop_time.is_some_and(|s| !s.is_finite() || s < start) {
            Expect::error("stopTime")
        } else {
            Expect::OK
        };
        if self.quiet && exp.accepted() {
            return false;
        }
        let c = self.c();
        // SAFETY: live component, plain values.
        let code = unsafe {
            (self.api().setup_experiment)(
                c,
                tolerance_defined,
                tolerance,
                start,
                stop_defined,
                stop,
            )
        };
        let describe = || {
            format!(
                "fmi2SetupExperiment(toleranceDefined = {tolerance_defined}, tolerance = {tolerance:e}, \
                 startTime = {start:e}, stopTimeDefined = {stop_defined}, stopTime = {stop:e}) in state {}",
                m.name()
            )
        };
        if self.finish(F::SetupExperiment, &exp, code, &describe) == Some(Status::Ok) {
            self.sh.start = start;
            self.sh.stop = stop_time;
            self.sh.elapsed_ns = 0;
        }
        true
    }

    /// fmi2EnterInitializationMode, fmi2ExitInitializationMode,
    /// fmi2Terminate, fmi2Reset.
    pub(super) fn simple(&mut self, f: F) -> bool {
        let m = self.sh.machine;
        let exp = if allowed(f, m) {
            Expect::OK
        } else {
            Expect::illegal(m)
        };
        if self.quiet && exp.accepted() {
            return false;
        }
        let api = self.api();
        let c = self.c();
        // SAFETY: live component.
        let code = unsafe {
            match f {
                F::EnterInitializationMode => (api.enter_initialization_mode)(c),
                F::ExitInitializationMode => (api.exit_initialization_mode)(c),
                F::Terminate => (api.terminate)(c),
                F::Reset => (api.reset)(c),
                _ => unreachable!(),
            }
        };
        let describe = || format!("{}() in state {}", f.name(), m.name());
        if self.finish(f, &exp, code, &describe) == Some(Status::Ok) {
            match f {
                F::EnterInitializationMode => self.sh.machine = MachineState::InitializationMode,
                F::ExitInitializationMode => {
                    self.sh.machine = MachineState::StepComplete;
                    self.sh.initialized = true;
                }
                F::Terminate => self.sh.machine = MachineState::Terminated,
                _ => self.sh = Self::fresh_snap(&self.t),
            }
        }
        true
    }

    pub(super) fn gen_step_args(&mut self) -> (f64, f64) {
        let t = self.sh.time();
        let nominal = M::DEFAULT_EXPERIMENT.step_size;
        let h = match self.rng.below(100) {
            0..=59 => nominal * (1 + self.rng.below(4)) as f64,
            60..=69 => self.rng.uniform(1e-6, 0.05),
            70..=74 => self
                .rng
                .pick(&[1e-10, 4e-10, 5e-10, 6e-10, 1e-9, 1.5e-9, 1e-6]),
            75..=84 => self.rng.pick(&[
                0.0,
                -0.0,
                -nominal,
                -1.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::MAX,
                f64::MIN_POSITIVE,
                5e-324,
                1.0000001e9,
                2e9,
                1e300,
            ]),
            85..=89 => self.rng.pick(&[10.0, 1e3, 1e6, 1e9]),
            _ => self.any_f64(),
        };
        let current = match self.rng.below(100) {
            0..=74 => t,
            75..=79 => t + self.rng.uniform(-0.9, 0.9) * TIME_TOLERANCE * t.abs().max(1.0),
            80..=84 => t + self.rng.pick(&[1e-3, -1e-3, nominal, -nominal, 1.0]),
            85..=89 => {
                // a master's accumulated time: k steps of the nominal size
                let k = (self.sh.elapsed_ns as f64 / (nominal * NS_PER_S)).round();
                self.sh.start + k * nominal
            }
            _ => self.any_f64(),
        };
        (current, h)
    }

    /// The expected outcome of fmi2DoStep(current, h) and the new elapsed time.
    pub(super) fn predict_step(&self, current: f64, h: f64) -> (Expect, Option<u64>) {
        let m = self.sh.machine;
        if !allowed(F::DoStep, m) {
            return (Expect::illegal(m), None);
        }
        if !current.is_finite() || !h.is_finite() {
            return (Expect::error("non-finite argument"), None);
        }
        if h <= 0.0 {
            return (Expect::error("must be positive"), None);
        }
        let time = self.sh.time();
        if (current - time).abs() > TIME_TOLERANCE * time.abs().max(1.0) {
            return (Expect::error("does not match the FMU time"), None);
        }
        let size_ns = (h * NS_PER_S).round();
        if !(1.0..=1e18).contains(&size_ns) {
            return (Expect::error("is outside [1e-9, 1e9] s"), None);
        }
        let size_ns = size_ns as u64;
        let Some(end_ns) = self
            .sh
            .elapsed_ns
            .checked_add(size_ns)
            .filter(|&e| e <= MAX_ELAPSED_NS)
        else {
            return (Expect::error("overflow"), None);
        };
        if let Some(stop) = self.sh.stop {
            let end = self.sh.start + end_ns as f64 / NS_PER_S;
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return (Expect::error("would pass stopTime"), None);
            }
        }
        if !(self.cfg.accepts_step)(size_ns) {
            return (Expect::error(""), None);
        }
        let exp = Expect {
            or_error_state: self.doomed(),
            ..Expect::OK
        };
        (exp, Some(end_ns))
    }

    pub(super) fn do_step(&mut self) -> bool {
        for _ in 0..8 {
            let (current, h) = self.gen_step_args();
            let (exp, end) = self.predict_step(current, h);
            // Steps too long to compute only where the argument checks refuse
            // them: a wrong state table then shows as a violation, not a hang.
            if h > self.cfg.max_accepted_step
                && (exp.accepted() || self.sh.machine != MachineState::StepComplete)
            {
                continue;
            }
            if self.quiet && exp.accepted() {
                return false;
            }
            let no_prior = self.rng.pick(&[0, 1, -1, 7]);
            self.do_step_with(current, h, no_prior, exp, end);
            return true;
        }
        false
    }

    pub(super) fn do_step_with(
        &mut self,
        current: f64,
        h: f64,
        no_prior: c_int,
        exp: Expect,
        end: Option<u64>,
    ) {
        let m = self.sh.machine;
        let time = self.sh.time();
        let c = self.c();
        // SAFETY: live component, plain values.
        let code = unsafe { (self.api().do_step)(c, current, h, no_prior) };
        let describe = || {
            format!(
                "fmi2DoStep(currentCommunicationPoint = {current:e}, communicationStepSize = {h:e}, \
                 noSetFMUStatePriorToCurrentPoint = {no_prior}) in state {} at FMU time {time:e}",
                m.name()
            )
        };
        match self.finish(F::DoStep, &exp, code, &describe) {
            Some(Status::Ok) => self.sh.elapsed_ns = end.expect("accepted"),
            Some(Status::Error) if exp.or_error_state => self.sh.machine = MachineState::Error,
            _ => {}
        }
    }
}
