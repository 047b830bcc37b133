//! The call mix, and value access: getters and setters of every type.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    /// One random call; in quiet mode only calls predicted to be rejected or
    /// read-only. Returns whether a call was made.
    pub(super) fn random_call(&mut self) -> bool {
        if !self.quiet {
            // Steer towards the interesting states: out of the dead ends,
            // through initialization, and (if configured) into the Error state.
            let r = self.rng.below(100);
            match self.sh.machine {
                MachineState::Instantiated if r < 2 && self.t.diverging.is_some() => {
                    return self.provoke();
                }
                MachineState::Instantiated if r < 6 => {
                    return if r < 4 {
                        self.setup_experiment()
                    } else {
                        self.simple(F::EnterInitializationMode)
                    };
                }
                MachineState::InitializationMode if r < 6 => {
                    return self.simple(F::ExitInitializationMode);
                }
                MachineState::Terminated | MachineState::StepFailed | MachineState::Error
                    if r < 6 =>
                {
                    return self.simple(F::Reset);
                }
                _ => {}
            }
        }
        let r = self.rng.below(1000);
        match r {
            0..=139 => self.do_step(),
            140..=209 => self.set_values(VarType::Real),
            210..=249 => self.set_values(VarType::Integer),
            250..=269 => self.set_values(VarType::Boolean),
            270..=344 => self.get_values(VarType::Real),
            345..=374 => self.get_values(VarType::Integer),
            375..=389 => self.get_values(VarType::Boolean),
            390..=404 => self.strings(),
            405..=434 => self.setup_experiment(),
            435..=464 => self.simple(F::EnterInitializationMode),
            465..=499 => self.simple(F::ExitInitializationMode),
            500..=517 => self.simple(F::Terminate),
            518..=535 => self.simple(F::Reset),
            536..=574 => self.get_fmu_state(),
            575..=604 => self.set_fmu_state(),
            605..=629 => self.free_fmu_state(),
            630..=649 => self.serialized_size(),
            650..=679 => self.serialize(),
            680..=749 => self.deserialize(),
            750..=764 => self.checkpoint_restore(),
            765..=809 => self.status_query(),
            810..=829 => self.set_debug_logging(),
            830..=869 => self.unsupported(),
            870..=939 => self.null_component(),
            940..=969 => self.instantiate_variants(),
            970..=989 => self.version(),
            _ => {
                if self.quiet || !self.rng.chance(20) {
                    return false;
                }
                self.new_instance();
                true
            }
        }
    }

    pub(super) fn some_vr(&mut self, ty: VarType, for_set: bool) -> u32 {
        let t = type_index(ty);
        if for_set && !self.t.settable[t].is_empty() && self.rng.chance(80) {
            return self.rng.pick(&self.t.settable[t]);
        }
        if self.t.typed[t].is_empty() {
            return self.rng.pick(&self.t.unknown);
        }
        self.rng.pick(&self.t.typed[t])
    }

    /// (nvr, vr array, how the vr array is passed).
    pub(super) fn gen_vrs(&mut self, ty: VarType, for_set: bool) -> (usize, Vec<u32>, Ptr) {
        let ptr = self.gen_ptr();
        let roll = self.rng.below(100);
        if roll < 2 {
            let n = self.rng.pick(&ABSURD_COUNTS);
            let vr = self.some_vr(ty, for_set);
            return (n, vec![vr], self.rng.pick(&[Ptr::Valid, Ptr::Null]));
        }
        let n = match roll {
            2..=9 => 0,
            10..=59 => 1,
            60..=89 => 2 + self.rng.index(3),
            _ => 5 + self.rng.index(4),
        };
        let mut vrs = Vec::with_capacity(n);
        for _ in 0..n {
            let vr = match self.rng.below(100) {
                0..=69 => self.some_vr(ty, for_set),
                70..=79 => {
                    let other = TYPES[(type_index(ty) + 1 + self.rng.index(2)) % 3];
                    self.some_vr(other, false)
                }
                80..=89 => self.rng.pick(&self.t.unknown),
                90..=94 => self.rng.next_u64() as u32,
                _ => match vrs.last() {
                    Some(&vr) => vr,
                    None => self.some_vr(ty, for_set),
                },
            };
            vrs.push(vr);
        }
        (n, vrs, ptr)
    }

    pub(super) fn any_f64(&mut self) -> f64 {
        match self.rng.below(10) {
            0..=5 => self.rng.pick(&SPECIAL_F64),
            6..=7 => f64::from_bits(self.rng.next_u64()),
            _ => self.rng.uniform(-1e3, 1e3),
        }
    }

    pub(super) fn raw_real(&mut self, row: Option<usize>) -> f64 {
        let Some(row) = row else {
            return self.any_f64();
        };
        let v = &M::VARIABLES[row];
        let (lo, hi) = (v.min, v.max);
        if v.causality == Causality::Input && self.rng.chance(10) {
            return self.rng.pick(&EXTREME_F64);
        }
        match self.rng.below(100) {
            0..=14 => f64::from_bits(self.t.start[row]),
            15..=24 => f64::from_bits(self.sh.values[row]),
            25..=49 => {
                let a = lo.unwrap_or(-100.0).max(-100.0);
                let b = hi.unwrap_or(100.0).min(100.0);
                if a <= b {
                    self.rng.uniform(a, b)
                } else {
                    lo.or(hi).unwrap_or(0.0)
                }
            }
            50..=59 => {
                let candidates = [
                    lo,
                    hi,
                    lo.map(f64::next_down),
                    hi.map(f64::next_up),
                    lo.map(|x| x - 1.0),
                    hi.map(|x| x + 1.0),
                ];
                self.rng.pick(&candidates).unwrap_or(0.0)
            }
            60..=64 => match self.t.diverging {
                Some((r, bits)) if r == row => f64::from_bits(bits),
                _ => self.rng.uniform(-10.0, 10.0),
            },
            _ => self.any_f64(),
        }
    }

    pub(super) fn raw_int(&mut self, row: Option<usize>) -> i32 {
        let Some(row) = row else {
            return self.rng.pick(&SPECIAL_I32);
        };
        let v = &M::VARIABLES[row];
        let lo = v.min.map(|x| x as i32);
        let hi = v.max.map(|x| x as i32);
        match self.rng.below(100) {
            0..=14 => self.t.start[row] as u32 as i32,
            15..=24 => self.sh.values[row] as u32 as i32,
            25..=49 => {
                let a = lo.unwrap_or(-100) as i64;
                let b = hi.unwrap_or(100) as i64;
                (a + self.rng.below((b - a + 1).max(1) as u64) as i64) as i32
            }
            50..=69 => {
                let candidates = [
                    lo,
                    hi,
                    lo.map(|x| x.saturating_sub(1)),
                    hi.map(|x| x.saturating_add(1)),
                ];
                self.rng.pick(&candidates).unwrap_or(0)
            }
            70..=89 => self.rng.pick(&SPECIAL_I32),
            _ => self.rng.next_u64() as i32,
        }
    }

    /// A value for `vr` of type `ty`, as bits. A value that a legal call
    /// would apply is kept only if it is [`Self::safe`].
    pub(super) fn gen_value(&mut self, ty: VarType, vr: u32) -> u64 {
        let row = self.t.row(ty, vr);
        for _ in 0..8 {
            let x = match ty {
                VarType::Real => self.raw_real(row).to_bits(),
                VarType::Integer => self.raw_int(row) as u32 as u64,
                VarType::Boolean => self.rng.pick(&SPECIAL_I32[..7]) as u32 as u64,
            };
            let Some(row) = row else { return x };
            match self.check_value(row, x) {
                Err(_) => return x,
                Ok((stored, _)) if self.safe(row, stored) => return x,
                Ok(_) => {}
            }
        }
        row.map_or(0, |row| self.t.start[row])
    }

    /// Whether storing `stored` in `row` keeps the oracle exact.
    pub(super) fn safe(&self, row: usize, stored: u64) -> bool {
        let v = &M::VARIABLES[row];
        if stored == self.t.start[row] {
            return true;
        }
        match (v.causality, v.var_type()) {
            (Causality::Input, VarType::Real) => {
                f64::from_bits(stored).abs() <= self.cfg.input_limit
            }
            (Causality::Input, _) => true,
            (Causality::Parameter, VarType::Boolean) => true,
            (Causality::Parameter, VarType::Integer) => matches!(
                (v.min, v.max),
                (Some(lo), Some(hi)) if hi - lo <= 3.0
            ),
            (Causality::Parameter, VarType::Real) => self.t.diverging == Some((row, stored)),
            _ => true,
        }
    }

    /// What `fmi2Set*` does with value `x` (bits) for `row` in the current
    /// state: the stored bits and whether they were clamped, or the needle of
    /// the refusal.
    pub(super) fn check_value(&self, row: usize, x: u64) -> Result<(u64, bool), &'static str> {
        let v = &M::VARIABLES[row];
        if !v.is_settable() {
            return Err("cannot be set");
        }
        if self.sh.machine == MachineState::StepComplete && !v.settable_while_stepping() {
            return Err("cannot be changed after initialization");
        }
        let numeric = match v.var_type() {
            VarType::Real => {
                let r = f64::from_bits(x);
                if !r.is_finite() {
                    return Err("is not finite");
                }
                r
            }
            VarType::Integer => x as u32 as i32 as f64,
            VarType::Boolean => return Ok(((x as u32 != 0) as u64, false)),
        };
        let lo = v.min.unwrap_or(f64::NEG_INFINITY);
        let hi = v.max.unwrap_or(f64::INFINITY);
        if (lo..=hi).contains(&numeric) {
            return Ok((x, false));
        }
        match v.out_of_range {
            OutOfRange::Reject => Err("is outside"),
            OutOfRange::Clamp => {
                let clamped = numeric.clamp(lo, hi);
                let stored = match v.var_type() {
                    VarType::Integer => clamped as i32 as u32 as u64,
                    _ => clamped.to_bits(),
                };
                Ok((stored, true))
            }
        }
    }

    pub(super) fn get_values(&mut self, ty: VarType) -> bool {
        let f = match ty {
            VarType::Real => F::GetReal,
            VarType::Integer => F::GetInteger,
            VarType::Boolean => F::GetBoolean,
        };
        let (n, vrs, vr_ptr) = self.gen_vrs(ty, false);
        let out_ptr = self.gen_ptr();
        self.get_values_with(ty, f, n, vrs, vr_ptr, out_ptr)
    }

    pub(super) fn get_values_with(
        &mut self,
        ty: VarType,
        f: F,
        n: usize,
        mut vrs: Vec<u32>,
        vr_ptr: Ptr,
        out_ptr: Ptr,
    ) -> bool {
        let m = self.sh.machine;
        let value_size = if ty == VarType::Real { 8 } else { 4 };
        let exp = if arrays_refused(n, &[vr_ptr, out_ptr], &[4, value_size]) {
            Expect::error("vr or value array is NULL or invalid")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else if vrs.iter().any(|&vr| self.t.row(ty, vr).is_none()) {
            Expect::error("unknown value reference")
        } else {
            Expect::OK
        };
        let mut reals = vec![f64::from_bits(SENTINEL_F64); vrs.len()];
        let mut ints = vec![SENTINEL_I32; vrs.len()];
        let code = self.value_call(f, n, (&mut vrs, vr_ptr), (&mut reals, &mut ints, out_ptr));
        let describe = || {
            format!(
                "{}(vr = {vrs:?} ({vr_ptr:?}), nvr = {n}, value ({out_ptr:?})) in state {}",
                f.name(),
                m.name()
            )
        };
        let Some(got) = self.finish(f, &exp, code, &describe) else {
            return true;
        };
        let bits: Vec<u64> = match ty {
            VarType::Real => reals.iter().map(|x| x.to_bits()).collect(),
            _ => ints.iter().map(|&i| i as u32 as u64).collect(),
        };
        let sentinel = match ty {
            VarType::Real => SENTINEL_F64,
            _ => SENTINEL_I32 as u32 as u64,
        };
        if got != Status::Ok || out_ptr != Ptr::Valid {
            if bits.iter().any(|&b| b != sentinel) {
                self.effect_violation(f, "a refused call wrote values".into(), describe());
            }
            return true;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let row = self.t.row(ty, vr).expect("predicted");
            let v = &M::VARIABLES[row];
            if v.is_settable() {
                if bits[i] != self.sh.values[row] {
                    let problem = format!(
                        "{} (vr {vr}) reads {:#x}, but the value last set is {:#x}{}",
                        v.name,
                        bits[i],
                        self.sh.values[row],
                        if ty == VarType::Real {
                            format!(
                                " ({:e} vs {:e})",
                                f64::from_bits(bits[i]),
                                f64::from_bits(self.sh.values[row])
                            )
                        } else {
                            String::new()
                        }
                    );
                    self.effect_violation(f, problem, describe());
                    return true;
                }
            } else if ty == VarType::Real
                && v.causality == Causality::Output
                && m != MachineState::Error
                && !f64::from_bits(bits[i]).is_finite()
            {
                let problem = format!(
                    "output {} (vr {vr}) = {} outside the Error state",
                    v.name,
                    f64::from_bits(bits[i])
                );
                self.effect_violation(f, problem, describe());
                return true;
            }
        }
        true
    }

    /// `f` (fmi2Get/Set Real, Integer or Boolean) with `nvr = n`, the vr
    /// array and the Real (`reals`) or Integer/Boolean (`ints`) value array,
    /// each passed as its `Ptr` says. Both arrays are as long as `vrs`; `n`
    /// is their length or an absurd count (`gen_vrs`).
    pub(super) fn value_call(
        &self,
        f: F,
        n: usize,
        (vrs, vr_ptr): (&mut [u32], Ptr),
        (reals, ints, value_ptr): (&mut [f64], &mut [i32], Ptr),
    ) -> c_int {
        debug_assert!(n <= vrs.len() || too_long(n, 4));
        debug_assert!(reals.len() == vrs.len() && ints.len() == vrs.len());
        let mut scratch = [0u64; 8];
        let mis = scratch.as_mut_ptr() as *mut u8;
        let (api, c) = (self.api(), self.c());
        let vp = arg(vr_ptr, vrs.as_mut_ptr(), mis) as *const u32;
        let rp = arg(value_ptr, reals.as_mut_ptr(), mis);
        let ip = arg(value_ptr, ints.as_mut_ptr(), mis);
        // SAFETY: every pointer is NULL, misaligned (refused unread), or an
        // array of nvr elements; absurd nvr values are refused unread.
        unsafe {
            match f {
                F::GetReal => (api.get_real)(c, vp, n, rp),
                F::GetInteger => (api.get_integer)(c, vp, n, ip),
                F::GetBoolean => (api.get_boolean)(c, vp, n, ip),
                F::SetReal => (api.set_real)(c, vp, n, rp),
                F::SetInteger => (api.set_integer)(c, vp, n, ip),
                F::SetBoolean => (api.set_boolean)(c, vp, n, ip),
                _ => unreachable!("{} is not a value getter or setter", f.name()),
            }
        }
    }

    /// Set the diverging parameter and excite the model through the drive
    /// input: the next accepted step is expected to fail into the Error state.
    pub(super) fn provoke(&mut self) -> bool {
        let Some((row, bits)) = self.t.diverging else {
            return false;
        };
        let vrs = vec![
            M::VARIABLES[row].value_reference,
            M::VARIABLES[self.t.drive].value_reference,
        ];
        let values = vec![bits, 0.1f64.to_bits()];
        self.set_values_with(
            VarType::Real,
            F::SetReal,
            2,
            vrs,
            values,
            Ptr::Valid,
            Ptr::Valid,
        )
    }

    pub(super) fn set_values(&mut self, ty: VarType) -> bool {
        let f = match ty {
            VarType::Real => F::SetReal,
            VarType::Integer => F::SetInteger,
            VarType::Boolean => F::SetBoolean,
        };
        let (n, vrs, vr_ptr) = self.gen_vrs(ty, true);
        let value_ptr = self.gen_ptr();
        let values: Vec<u64> = vrs.iter().map(|&vr| self.gen_value(ty, vr)).collect();
        self.set_values_with(ty, f, n, vrs, values, vr_ptr, value_ptr)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn set_values_with(
        &mut self,
        ty: VarType,
        f: F,
        n: usize,
        mut vrs: Vec<u32>,
        values: Vec<u64>,
        vr_ptr: Ptr,
        value_ptr: Ptr,
    ) -> bool {
        let m = self.sh.machine;
        let value_size = if ty == VarType::Real { 8 } else { 4 };
        let mut applied = Vec::new();
        let exp = if arrays_refused(n, &[vr_ptr, value_ptr], &[4, value_size]) {
            Expect::error("vr or value array is NULL or invalid")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else {
            let mut e = Expect::OK;
            for (&vr, &x) in vrs.iter().zip(&values) {
                let Some(row) = self.t.row(ty, vr) else {
                    e = Expect::error("unknown value reference");
                    break;
                };
                match self.check_value(row, x) {
                    Err(needle) => {
                        e = Expect::error(needle);
                        break;
                    }
                    Ok((stored, clamped)) => {
                        applied.push((row, stored));
                        if clamped {
                            e = Expect::warning("clamped to");
                        }
                    }
                }
            }
            e
        };
        if self.quiet && exp.accepted() && n > 0 {
            return false;
        }
        let mut reals: Vec<f64> = values.iter().map(|&b| f64::from_bits(b)).collect();
        let mut ints: Vec<i32> = values.iter().map(|&b| b as u32 as i32).collect();
        let code = self.value_call(f, n, (&mut vrs, vr_ptr), (&mut reals, &mut ints, value_ptr));
        let describe = || {
            let shown: Vec<String> = values
                .iter()
                .map(|&b| match ty {
                    VarType::Real => format!("{:e}", f64::from_bits(b)),
                    _ => (b as u32 as i32).to_string(),
                })
                .collect();
            format!(
                "{}(vr = {vrs:?} ({vr_ptr:?}), nvr = {n}, value = [{}] ({value_ptr:?})) in state {}",
                f.name(),
                shown.join(", "),
                m.name()
            )
        };
        if let Some(got) = self.finish(f, &exp, code, &describe) {
            if matches!(got, Status::Ok | Status::Warning) {
                for (row, stored) in applied {
                    self.sh.values[row] = stored;
                }
            }
        }
        true
    }

    pub(super) fn strings(&mut self) -> bool {
        let set = self.rng.chance(50);
        let f = if set { F::SetString } else { F::GetString };
        let ty = self.rng.pick(&TYPES);
        let (n, mut vrs, vr_ptr) = self.gen_vrs(ty, false);
        let value_ptr = self.gen_ptr();
        let m = self.sh.machine;
        let exp = if arrays_refused(n, &[vr_ptr, value_ptr], &[4, 8]) {
            Expect::error("vr or value array is NULL or invalid")
        } else if !allowed(f, m) {
            Expect::illegal(m)
        } else if n == 0 {
            Expect::OK
        } else {
            Expect::error("unknown value reference")
        };
        let text = c"fuzz";
        let mut strings: Vec<*const c_char> = vec![text.as_ptr(); vrs.len()];
        let mut scratch = [0u64; 8];
        let mis = scratch.as_mut_ptr() as *mut u8;
        let api = self.api();
        let c = self.c();
        let vp = arg(vr_ptr, vrs.as_mut_ptr(), mis) as *const u32;
        let sp = arg(value_ptr, strings.as_mut_ptr(), mis);
        // SAFETY: NULL, misaligned (refused unread) or arrays of nvr elements.
        let code = unsafe {
            if set {
                (api.set_string)(c, vp, n, sp as *const *const c_char)
            } else {
                (api.get_string)(c, vp, n, sp)
            }
        };
        let describe = || {
            format!(
                "{}(vr = {vrs:?} ({vr_ptr:?}), nvr = {n}, value ({value_ptr:?})) in state {}",
                f.name(),
                m.name()
            )
        };
        if self.finish(f, &exp, code, &describe).is_some()
            && strings.iter().any(|&p| p != text.as_ptr())
        {
            self.effect_violation(f, "the string array was written".into(), describe());
        }
        true
    }
}
