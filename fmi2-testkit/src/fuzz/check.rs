//! The oracle's verdict on each call: status, log lines and effects.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    /// Count the call, check its status and log against `exp`. Returns the
    /// status if it is what the oracle allows, else records a violation.
    pub(super) fn finish(
        &mut self,
        f: F,
        exp: &Expect,
        code: c_int,
        describe: &dyn Fn() -> String,
    ) -> Option<Status> {
        let log = self.slave.take_log();
        if exp.silent {
            self.report.calls += 1; // not a call on the fuzzed instance
        } else {
            self.count_state();
        }
        let got = match code {
            0..=5 => loader::status(code),
            other => {
                self.violation(
                    f,
                    &format!("returned {other}, not an fmi2Status"),
                    describe(),
                    &log,
                );
                return None;
            }
        };
        self.report.status_counts[f as usize].1[got as usize] += 1;
        if self.cfg.trace && !exp.silent && self.history.len() < 100_000 {
            self.history.push(format!(
                "#{} {} -> {}",
                self.report.calls,
                describe(),
                got.name()
            ));
        }
        match self.judge(f, exp, got, &log) {
            Ok(()) => Some(got),
            Err(problem) => {
                let want = if exp.silent {
                    format!("{} and no log line", exp.status.name())
                } else {
                    format!(
                        "{} with a line containing {:?}{}",
                        exp.status.name(),
                        exp.needle,
                        exp.state
                            .map_or(String::new(), |s| format!(" and \"(state {})\"", s.name()))
                    )
                };
                self.violation(
                    f,
                    &format!("{problem} (expected {want}, got {})", got.name()),
                    describe(),
                    &log,
                );
                None
            }
        }
    }

    pub(super) fn count_state(&mut self) {
        self.report.calls += 1;
        let i = STATES.iter().position(|s| *s == self.sh.machine).unwrap();
        self.report.state_counts[i] += 1;
    }

    pub(super) fn judge(
        &self,
        f: F,
        exp: &Expect,
        got: Status,
        log: &[LogRecord],
    ) -> Result<(), String> {
        for r in log {
            if r.message.contains("internal error") {
                return Err("the FMU caught a panic".into());
            }
            if r.instance != self.name {
                return Err(format!(
                    "a line carries instance name {:?}, not {:?}",
                    r.instance, self.name
                ));
            }
            if r.raw_message.replace("%%", "").contains('%') {
                return Err("a line has an unescaped %".into());
            }
        }
        if exp.silent {
            if got != exp.status {
                return Err("wrong status".into());
            }
            if !log.is_empty() {
                return Err("logged although it cannot know a logger".into());
            }
            return Ok(());
        }
        let prefix = format!("{}:", f.name());
        let has_line = |status: Status, category: &str, needle: &str| {
            log.iter().any(|r| {
                r.status == status as c_int
                    && r.category == category
                    && r.message.starts_with(&prefix)
                    && r.message.contains(needle)
            })
        };
        let mut want = exp.status;
        if exp.or_error_state
            && got == Status::Error
            && has_line(Status::Error, "logStatusError", "Error state")
        {
            want = Status::Error;
        }
        if got != want {
            return Err("wrong status".into());
        }
        let worst = log.iter().map(|r| r.status).max().unwrap_or(0);
        match want {
            Status::Ok => {
                if worst >= Status::Warning as c_int {
                    return Err("fmi2OK but a warning or error was logged".into());
                }
            }
            Status::Warning | Status::Discard => {
                if worst >= Status::Error as c_int {
                    return Err("an error was logged".into());
                }
                if self.warnings_delivered() {
                    if !has_line(Status::Warning, "logStatusWarning", exp.needle) {
                        return Err("no matching logStatusWarning line".into());
                    }
                } else if worst >= Status::Warning as c_int {
                    return Err(
                        "a warning was delivered with logStatusWarning and logAll off".into(),
                    );
                }
            }
            _ => {
                let state = exp.state.map(|s| format!("(state {})", s.name()));
                let found = log.iter().any(|r| {
                    r.status == Status::Error as c_int
                        && r.category == "logStatusError"
                        && r.message.starts_with(&prefix)
                        && r.message.contains(exp.needle)
                        && state
                            .as_ref()
                            .is_none_or(|s| r.message.contains(s.as_str()))
                });
                if !found {
                    return Err("no matching logStatusError line".into());
                }
            }
        }
        Ok(())
    }

    pub(super) fn violation(&mut self, f: F, problem: &str, call: String, log: &[LogRecord]) {
        self.report.violations += 1;
        self.broken = true;
        if self.report.messages.len() < self.cfg.max_reported {
            let lines: String = log
                .iter()
                .map(|r| {
                    format!(
                        "\n    [{} status {} {}] {}",
                        r.instance, r.status, r.category, r.message
                    )
                })
                .collect();
            let history = if self.cfg.trace {
                format!(
                    "\n  calls on this instance:\n    {}",
                    self.history.join("\n    ")
                )
            } else {
                String::new()
            };
            self.report.messages.push(format!(
                "{} call #{} (seed {:#x}): {}: {problem}\n  call: {call}\n  log:{}{history}",
                M::MODEL_IDENTIFIER,
                self.report.calls,
                self.cfg.seed,
                f.name(),
                if lines.is_empty() {
                    " <none>".to_string()
                } else {
                    lines
                },
            ));
        }
    }

    /// A violation found after the call returned (values, buffers).
    pub(super) fn effect_violation(&mut self, f: F, problem: String, call: String) {
        self.violation(f, &problem, call, &[]);
    }

    /// Replace the fuzzed instance (also after a violation: the shadow may
    /// be out of step).
    pub(super) fn new_instance(&mut self) {
        let name = self.rng.pick(&NAMES).to_string();
        let logging_on = self.rng.chance(70);
        let slave = Slave::instantiate(self.lib, &name, &self.guid, logging_on)
            .unwrap_or_else(|log| panic!("fmi2Instantiate: {log:?}"));
        self.slave = slave; // the old one is freed
        self.report.status_counts[F::FreeInstance as usize].1[0] += 1;
        self.report.status_counts[F::Instantiate as usize].1[0] += 1;
        self.report.calls += 2;
        self.report.instances += 1;
        self.name = name;
        self.sh = Self::fresh_snap(&self.t);
        self.log_enabled = [logging_on, true, true, logging_on];
        self.history.clear();
        let dead: Vec<usize> = self.live.drain(..).map(|(h, _)| h).collect();
        for h in dead {
            self.bury(h);
        }
        self.broken = false;
    }

    pub(super) fn bury(&mut self, handle: usize) {
        if self.dead.len() >= 32 {
            self.dead[self.buried % 32] = handle;
        } else {
            self.dead.push(handle);
        }
        self.buried += 1;
    }

    pub(super) fn is_live(&self, handle: usize) -> Option<usize> {
        self.live.iter().position(|(h, _)| *h == handle)
    }

    pub(super) fn gen_ptr(&mut self) -> Ptr {
        match self.rng.below(100) {
            0..=3 => Ptr::Null,
            4..=5 => Ptr::Misaligned,
            _ => Ptr::Valid,
        }
    }
}
