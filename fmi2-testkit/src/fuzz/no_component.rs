//! Calls without a (valid) component, and `fmi2Instantiate` variants.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    pub(super) fn null_component(&mut self) -> bool {
        let f = self.rng.pick(&COMPONENT_FUNCTIONS);
        let c: Component = null_mut();
        let api = self.api();
        let mut vrs = [self.some_vr(VarType::Real, false)];
        let mut reals = [0.5f64];
        let mut ints = [1 as c_int];
        let mut state: FmuState = null_mut();
        let mut size = 0usize;
        let mut bytes = [0u8; 64];
        let mut strings = [null::<c_char>()];
        let names = [c"logAll".as_ptr()];
        let vp = vrs.as_mut_ptr() as *const u32;
        let bp = bytes.as_mut_ptr() as *mut c_char;
        // SAFETY: a NULL component and valid one-element arrays and buffers.
        let code = unsafe {
            match f {
                F::SetDebugLogging => (api.set_debug_logging)(c, 1, 1, names.as_ptr()),
                F::FreeInstance => {
                    (api.free_instance)(c);
                    Status::Ok as c_int
                }
                F::SetupExperiment => (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
                F::EnterInitializationMode => (api.enter_initialization_mode)(c),
                F::ExitInitializationMode => (api.exit_initialization_mode)(c),
                F::Terminate => (api.terminate)(c),
                F::Reset => (api.reset)(c),
                F::GetReal => (api.get_real)(c, vp, 1, reals.as_mut_ptr()),
                F::GetInteger => (api.get_integer)(c, vp, 1, ints.as_mut_ptr()),
                F::GetBoolean => (api.get_boolean)(c, vp, 1, ints.as_mut_ptr()),
                F::GetString => (api.get_string)(c, vp, 1, strings.as_mut_ptr()),
                F::SetReal => (api.set_real)(c, vp, 1, reals.as_ptr()),
                F::SetInteger => (api.set_integer)(c, vp, 1, ints.as_ptr()),
                F::SetBoolean => (api.set_boolean)(c, vp, 1, ints.as_ptr()),
                F::SetString => (api.set_string)(c, vp, 1, strings.as_ptr()),
                F::GetFMUstate => (api.get_fmu_state)(c, &mut state),
                F::SetFMUstate => (api.set_fmu_state)(c, state),
                F::FreeFMUstate => (api.free_fmu_state)(c, &mut state),
                F::SerializedFMUstateSize => (api.serialized_fmu_state_size)(c, state, &mut size),
                F::SerializeFMUstate => (api.serialize_fmu_state)(c, state, bp, bytes.len()),
                F::DeSerializeFMUstate => {
                    (api.deserialize_fmu_state)(c, bp, bytes.len(), &mut state)
                }
                F::GetDirectionalDerivative => (api.get_directional_derivative)(
                    c,
                    vp,
                    1,
                    vp,
                    1,
                    reals.as_ptr(),
                    reals.as_mut_ptr(),
                ),
                F::SetRealInputDerivatives => {
                    (api.set_real_input_derivatives)(c, vp, 1, ints.as_ptr(), reals.as_ptr())
                }
                F::GetRealOutputDerivatives => {
                    (api.get_real_output_derivatives)(c, vp, 1, ints.as_ptr(), reals.as_mut_ptr())
                }
                F::DoStep => (api.do_step)(c, 0.0, 0.01, 1),
                F::CancelStep => (api.cancel_step)(c),
                F::GetStatus => (api.get_status)(c, 0, ints.as_mut_ptr()),
                F::GetRealStatus => (api.get_real_status)(c, 2, reals.as_mut_ptr()),
                F::GetIntegerStatus => (api.get_integer_status)(c, 0, ints.as_mut_ptr()),
                F::GetBooleanStatus => (api.get_boolean_status)(c, 3, ints.as_mut_ptr()),
                _ => (api.get_string_status)(c, 0, strings.as_mut_ptr()),
            }
        };
        let exp = Expect::silent(if f == F::FreeInstance {
            Status::Ok
        } else {
            Status::Error
        });
        let describe = || format!("{}(NULL component, ...)", f.name());
        if self.finish(f, &exp, code, &describe).is_some()
            && (reals[0] != 0.5
                || ints[0] != 1
                || !state.is_null()
                || size != 0
                || bytes != [0; 64])
        {
            self.effect_violation(
                f,
                "wrote an output with a NULL component".into(),
                describe(),
            );
        }
        true
    }

    /// fmi2Instantiate with bad arguments (NULL instance), and with the
    /// tolerated ones (NULL resource location, NULL callbacks, no logger).
    pub(super) fn instantiate_variants(&mut self) -> bool {
        let records: Box<Mutex<Vec<LogRecord>>> = Box::default();
        let callbacks = loader::recording_callbacks(&records);
        let no_logger = CallbackFunctions {
            logger: None,
            ..callbacks
        };
        let guid = CString::new(self.guid.clone()).unwrap();
        let wrong_guid = match self.rng.below(3) {
            0 => c"".to_owned(),
            1 => c"{00000000-0000-0000-0000-000000000000}".to_owned(),
            _ => {
                let mut g = self.guid.clone().into_bytes();
                g[1] = if g[1] == b'0' { b'1' } else { b'0' };
                CString::new(g).unwrap()
            }
        };
        let name = c"variant %d";
        let resources = c"file:///nonexistent";
        let variant = self.rng.below(8);
        let fmu_type = if variant == 2 {
            self.rng.pick(&[0, 2, -1, c_int::MIN, c_int::MAX])
        } else {
            fmi2::types::FMI2_CO_SIMULATION
        };
        let (n, g, r, cb): (
            *const c_char,
            *const c_char,
            *const c_char,
            *const CallbackFunctions,
        ) = match variant {
            0 => (
                name.as_ptr(),
                wrong_guid.as_ptr(),
                resources.as_ptr(),
                &callbacks,
            ),
            1 => (name.as_ptr(), null(), resources.as_ptr(), &callbacks),
            2 => (name.as_ptr(), guid.as_ptr(), resources.as_ptr(), &callbacks),
            3 => (null(), guid.as_ptr(), resources.as_ptr(), &callbacks),
            4 => (name.as_ptr(), wrong_guid.as_ptr(), null(), null()),
            5 => (name.as_ptr(), null(), resources.as_ptr(), &no_logger),
            6 => (name.as_ptr(), guid.as_ptr(), null(), &callbacks),
            _ => (name.as_ptr(), guid.as_ptr(), resources.as_ptr(), null()),
        };
        let (needle, ok): (&str, bool) = match variant {
            0 | 1 => ("fmuGUID", false),
            2 => ("fmuType", false),
            3 => ("instanceName is NULL", false),
            4 | 5 => ("", false),
            _ => ("", true),
        };
        let visible = self.rng.pick(&[0, 1, -1]);
        let logging_on = self.rng.pick(&[0, 1, 2]);
        let api = self.api();
        // SAFETY: NUL-terminated strings or NULL; callbacks NULL or valid for the call.
        let component = unsafe { (api.instantiate)(n, fmu_type, g, r, cb, visible, logging_on) };
        self.report.calls += 1;
        self.report.status_counts[F::Instantiate as usize].1[if ok { 0 } else { 3 }] += 1;
        let log = records.lock().unwrap().clone();
        let describe = format!(
            "fmi2Instantiate variant {variant} (fmuType {fmu_type}, visible {visible}, loggingOn {logging_on})"
        );
        if component.is_null() == ok {
            self.violation(
                F::Instantiate,
                &format!("returned {}", if ok { "NULL" } else { "an instance" }),
                describe.clone(),
                &log,
            );
            self.broken = false; // the fuzzed instance is unaffected
        } else if !ok && std::ptr::eq(cb, &callbacks) {
            let line = log.iter().any(|l| {
                l.status == Status::Error as c_int
                    && l.category == "logStatusError"
                    && l.message.starts_with("fmi2Instantiate:")
                    && l.message.contains(needle)
            });
            if !line {
                self.violation(
                    F::Instantiate,
                    "no matching log line",
                    describe.clone(),
                    &log,
                );
                self.broken = false;
            }
        }
        if !component.is_null() {
            // SAFETY: a live instance from fmi2Instantiate; freed once.
            unsafe {
                let step = (api.do_step)(component, 0.0, 0.01, 1);
                let reset = (api.reset)(component);
                (api.free_instance)(component);
                self.report.calls += 3;
                self.report.status_counts[F::DoStep as usize].1[3] += (step == 3) as u64;
                self.report.status_counts[F::Reset as usize].1[0] += (reset == 0) as u64;
                self.report.status_counts[F::FreeInstance as usize].1[0] += 1;
                if step != Status::Error as c_int || reset != Status::Ok as c_int {
                    self.violation(
                        F::Instantiate,
                        &format!(
                            "the tolerated instance answered fmi2DoStep {step}, fmi2Reset {reset}"
                        ),
                        describe,
                        &log,
                    );
                    self.broken = false;
                }
            }
        }
        true
    }

    pub(super) fn version(&mut self) -> bool {
        let api = self.api();
        // SAFETY: both return static NUL-terminated strings.
        let (v, p) = unsafe {
            (
                CStr::from_ptr((api.get_version)()).to_owned(),
                CStr::from_ptr((api.get_types_platform)()).to_owned(),
            )
        };
        self.report.calls += 2;
        self.report.status_counts[F::GetVersion as usize].1[0] += 1;
        self.report.status_counts[F::GetTypesPlatform as usize].1[0] += 1;
        if v.as_c_str() != c"2.0" || p.as_c_str() != c"default" {
            self.violation(
                F::GetVersion,
                &format!("version {v:?}, platform {p:?}"),
                String::new(),
                &[],
            );
            self.broken = false;
        }
        true
    }
}
