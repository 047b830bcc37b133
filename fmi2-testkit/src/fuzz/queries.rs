//! Status queries, debug logging and the unsupported functions.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    pub(super) fn status_query(&mut self) -> bool {
        let kind = if self.rng.chance(80) {
            self.rng.pick(&STATUS_KINDS)
        } else {
            self.rng.next_u64() as c_int
        };
        let ptr = self.gen_ptr();
        let m = self.sh.machine;
        let f = self.rng.pick(&[
            F::GetStatus,
            F::GetRealStatus,
            F::GetIntegerStatus,
            F::GetBooleanStatus,
            F::GetStringStatus,
        ]);
        let writes = matches!(f, F::GetRealStatus | F::GetBooleanStatus);
        let exp = if writes && ptr != Ptr::Valid {
            Expect::error("value pointer is NULL")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else if (f == F::GetRealStatus && kind == status_kind::LAST_SUCCESSFUL_TIME)
            || (f == F::GetBooleanStatus && kind == status_kind::TERMINATED)
        {
            Expect::OK
        } else {
            Expect::discard("not available")
        };
        let mut buffer = [SENTINEL_F64; 2];
        let mis = buffer.as_mut_ptr() as *mut u8;
        let api = self.api();
        let c = self.c();
        let p = arg(ptr, buffer.as_mut_ptr(), mis);
        // SAFETY: NULL, misaligned (refused, or never written by the
        // functions that ignore it) or a writable 16-byte buffer.
        let code = unsafe {
            match f {
                F::GetStatus => (api.get_status)(c, kind, p as *mut c_int),
                F::GetRealStatus => (api.get_real_status)(c, kind, p as *mut f64),
                F::GetIntegerStatus => (api.get_integer_status)(c, kind, p as *mut c_int),
                F::GetBooleanStatus => (api.get_boolean_status)(c, kind, p as *mut c_int),
                _ => (api.get_string_status)(c, kind, p as *mut *const c_char),
            }
        };
        let describe = || {
            format!(
                "{}(kind = {kind}, value = {ptr:?}) in state {}",
                f.name(),
                m.name()
            )
        };
        let Some(got) = self.finish(f, &exp, code, &describe) else {
            return true;
        };
        let problem = match (got, f) {
            (Status::Ok, F::GetRealStatus) if buffer[0] != self.sh.time().to_bits() => {
                Some(format!(
                    "fmi2LastSuccessfulTime = {:e}, but the FMU time is {:e}",
                    f64::from_bits(buffer[0]),
                    self.sh.time()
                ))
            }
            (Status::Ok, F::GetBooleanStatus) => {
                let flag = buffer[0] as u32 as c_int;
                let rest = buffer[0] >> 32;
                (flag != self.sh.terminated as c_int || rest != SENTINEL_F64 >> 32).then(|| {
                    format!(
                        "fmi2Terminated = {flag}, expected {}",
                        self.sh.terminated as c_int
                    )
                })
            }
            (Status::Ok, _) => None,
            _ => (buffer[0] != SENTINEL_F64).then(|| "a refused call wrote its value".to_string()),
        };
        if let Some(problem) = problem {
            self.effect_violation(f, problem, describe());
        }
        true
    }

    pub(super) fn set_debug_logging(&mut self) -> bool {
        const KNOWN: [&CStr; 4] = [
            c"logEvents",
            c"logStatusWarning",
            c"logStatusError",
            c"logAll",
        ];
        const UNKNOWN: [&CStr; 5] = [c"logNope", c"", c"LOGALL", c"logAll ", c"logEvents%s"];
        const NOT_UTF8: &CStr = c"log\xff\xfe";
        let on = self.rng.pick(&[0, 1, 1, -1, 2]);
        let roll = self.rng.below(100);
        let (n, count) = match roll {
            0..=29 => (0, 0),
            30..=94 => {
                let n = 1 + self.rng.index(3);
                (n, n)
            }
            _ => (self.rng.pick(&ABSURD_COUNTS), 1),
        };
        let ptr = self.gen_ptr();
        let mut names: Vec<*const c_char> = Vec::with_capacity(count);
        let mut known: Vec<usize> = Vec::new();
        let mut bad_element = false;
        let mut unknown = false;
        for _ in 0..count {
            match self.rng.below(100) {
                0..=69 => {
                    let i = self.rng.index(4);
                    known.push(i);
                    names.push(KNOWN[i].as_ptr());
                }
                70..=84 => {
                    unknown = true;
                    names.push(self.rng.pick(&UNKNOWN).as_ptr());
                }
                85..=91 => {
                    bad_element = true;
                    names.push(null());
                }
                _ => {
                    bad_element = true;
                    names.push(NOT_UTF8.as_ptr());
                }
            }
        }
        let m = self.sh.machine;
        let exp = if arrays_refused(n, &[ptr], &[8]) {
            Expect::error("categories array is NULL or invalid")
        } else if n > 0 && bad_element {
            Expect::error("a category name is NULL or not UTF-8")
        } else if n > 0 && unknown {
            Expect::error("unknown log category")
        } else {
            Expect::OK
        };
        let mut scratch = [0u64; 8];
        let mis = scratch.as_mut_ptr() as *mut u8;
        let p = arg(ptr, names.as_mut_ptr(), mis) as *const *const c_char;
        let c = self.c();
        // SAFETY: NULL, misaligned (refused) or an array of n string pointers
        // (NULL or NUL-terminated); absurd n is refused unread.
        let code = unsafe { (self.api().set_debug_logging)(c, on, n, p) };
        let shown: Vec<String> = names
            .iter()
            .map(|&p| {
                if p.is_null() {
                    "NULL".to_string()
                } else {
                    // SAFETY: our own NUL-terminated literals.
                    format!("{:?}", unsafe { CStr::from_ptr(p) })
                }
            })
            .collect();
        let describe = || {
            format!(
                "fmi2SetDebugLogging(loggingOn = {on}, n = {n}, {shown:?} ({ptr:?})) in state {}",
                m.name()
            )
        };
        if self.finish(F::SetDebugLogging, &exp, code, &describe) == Some(Status::Ok) {
            if n == 0 {
                self.log_enabled = [on != 0; 4];
            } else {
                for i in known {
                    self.log_enabled[i] = on != 0;
                }
            }
        }
        true
    }

    pub(super) fn unsupported(&mut self) -> bool {
        let f = self.rng.pick(&[
            F::GetDirectionalDerivative,
            F::SetRealInputDerivatives,
            F::GetRealOutputDerivatives,
            F::CancelStep,
        ]);
        let m = self.sh.machine;
        let exp = if allowed(f, m) {
            Expect::error("not supported")
        } else {
            Expect::illegal(m)
        };
        let n = self.rng.index(4);
        let nulls = self.rng.chance(20);
        let mut vrs: Vec<u32> = (0..n).map(|_| self.some_vr(VarType::Real, false)).collect();
        let orders: Vec<c_int> = (0..n).map(|_| self.rng.pick(&SPECIAL_I32)).collect();
        let inputs: Vec<f64> = (0..n).map(|_| self.any_f64()).collect();
        let mut out = vec![f64::from_bits(SENTINEL_F64); n];
        let (vp, op, ip, outp) = if nulls {
            (null(), null(), null(), null_mut())
        } else {
            (
                vrs.as_mut_ptr() as *const u32,
                orders.as_ptr(),
                inputs.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        let api = self.api();
        let c = self.c();
        // SAFETY: NULL or arrays of n elements (the FMU reads none of them).
        let code = unsafe {
            match f {
                F::GetDirectionalDerivative => {
                    (api.get_directional_derivative)(c, vp, n, vp, n, ip, outp)
                }
                F::SetRealInputDerivatives => (api.set_real_input_derivatives)(c, vp, n, op, ip),
                F::GetRealOutputDerivatives => {
                    (api.get_real_output_derivatives)(c, vp, n, op, outp)
                }
                _ => (api.cancel_step)(c),
            }
        };
        let describe = || {
            format!(
                "{}(n = {n}, NULL arrays: {nulls}) in state {}",
                f.name(),
                m.name()
            )
        };
        if self.finish(f, &exp, code, &describe).is_some()
            && out.iter().any(|x| x.to_bits() != SENTINEL_F64)
        {
            self.effect_violation(
                f,
                "an unsupported function wrote its output".into(),
                describe(),
            );
        }
        true
    }
}
