//! Value access: unknown value references are refused, inputs are validated.

use super::*;

/// Unknown references (an unused number, a Real reference used as Integer,
/// any Boolean or String reference) give `fmi2Error` with a log line that
/// names the reference; a getter writes nothing (not even the valid entries
/// of the same call) and a setter changes nothing.
pub fn unknown_value_references<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "unknown-vr");
    let c = s.component;
    let api = &lib.api;
    let unknown = iface.unknown_vr;
    let unknown_text = unknown.to_string();
    let real_vr = iface.real_vr_not_integer();
    let real_text = real_vr.to_string();
    let int_vr = iface.integer_vr_not_real();
    let int_text = int_vr.map(|vr| vr.to_string());
    let int_vr = int_vr.unwrap_or(unknown);
    let max_text = u32::MAX.to_string();
    let drive = iface.drive.value_reference;
    const SENTINEL: f64 = -12345.678;
    const INT_SENTINEL: i32 = i32::MIN + 1;

    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            initialize(&s);
        }
        let before = get_real1(&s, drive);
        // What the getters write into; raw pointers, so that the closures
        // below only read their captures.
        let mut real = [SENTINEL; 2];
        let mut int = [INT_SENTINEL; 2];
        let mut string: *const c_char = null();
        let (real_out, int_out) = (real.as_mut_ptr(), int.as_mut_ptr());
        let string_out = &raw mut string;
        let output_unknown = [iface.output.value_reference, unknown];
        let input_unknown = [drive, unknown];
        let values = [before + 0.5, 1.0];
        let text = c"x".as_ptr();
        let (unknown_t, real_t, max_t) =
            (Some(&*unknown_text), Some(&*real_text), Some(&*max_text));
        // (function, the references, the one the log line names, call); a
        // row whose reference the model does not have (None) is skipped.
        type Row<'a> = (&'a str, &'a str, Option<&'a str>, &'a dyn Fn() -> Status);
        // SAFETY (these closures): arrays of at least nvr elements.
        let rows: [Row; 12] = unsafe {
            [
                ("fmi2GetReal", "[output, unknown]", unknown_t, &|| {
                    st((api.get_real)(c, output_unknown.as_ptr(), 2, real_out))
                }),
                ("fmi2GetInteger", "Real vr", real_t, &|| {
                    st((api.get_integer)(c, &real_vr, 1, int_out))
                }),
                ("fmi2GetInteger", "unknown", unknown_t, &|| {
                    st((api.get_integer)(c, &unknown, 1, int_out))
                }),
                ("fmi2GetBoolean", "Real vr", real_t, &|| {
                    st((api.get_boolean)(c, &real_vr, 1, int_out))
                }),
                ("fmi2GetString", "Real vr", real_t, &|| {
                    st((api.get_string)(c, &real_vr, 1, string_out))
                }),
                ("fmi2SetString", "Real vr", real_t, &|| {
                    st((api.set_string)(c, &real_vr, 1, &text))
                }),
                ("fmi2SetReal", "[input, unknown]", unknown_t, &|| {
                    s.set_real(&input_unknown, &values)
                }),
                ("fmi2SetInteger", "Real vr", real_t, &|| {
                    s.set_integer(&[real_vr], &[1])
                }),
                ("fmi2SetBoolean", "Real vr", real_t, &|| {
                    st((api.set_boolean)(c, &real_vr, 1, &1))
                }),
                ("fmi2SetReal", "Integer vr", int_text.as_deref(), &|| {
                    s.set_real(&[int_vr], &[1.0])
                }),
                ("fmi2GetReal", "Integer vr", int_text.as_deref(), &|| {
                    st((api.get_real)(c, &int_vr, 1, real_out))
                }),
                ("fmi2SetReal", "u32::MAX", max_t, &|| {
                    s.set_real(&[u32::MAX], &[0.0])
                }),
            ]
        };
        for (function, vrs, needle, call) in rows {
            let Some(needle) = needle else { continue };
            let what = format!("{function}({vrs}) {phase}");
            expect(&s, &what, Status::Error, function, &[needle], call);
            // Checked after every call, whichever output it could write.
            assert!(
                real.iter().all(|x| x.to_bits() == SENTINEL.to_bits())
                    && int == [INT_SENTINEL; 2]
                    && string.is_null(),
                "{what}: a refused call wrote an output: Real {real:?}, Integer/Boolean \
                 {int:?}, String {string:?}"
            );
            assert_eq!(
                get_real1(&s, drive).to_bits(),
                before.to_bits(),
                "{what}: a refused call changed {} (a valid entry of the same call or not)",
                iface.drive.name
            );
        }
    }
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}

/// Non-finite Reals are refused with `fmi2Error` and a log line naming the
/// variable, and the previous value stays (also in a multi-value call);
/// outputs cannot be set; fixed parameters cannot be set after
/// initialization; a value outside a rejecting range is refused; an
/// out-of-range value of a clamping Integer input gives `fmi2Warning` and
/// reads back clamped.
pub fn input_validation<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let s = instance::<M>(&lib, "validation");
    let drive = iface.drive;
    let vr = drive.value_reference;

    // The core restores FMU states by writing each settable variable's value
    // back through its setter, so whatever a getter returns must be a fixed
    // point: set(get()) leaves get() bit-identical. Checked for the start
    // value and after a few other writes (on a scratch instance; writes the
    // setter refuses are skipped; a setter may normalise, e.g. "negative =
    // automatic", as long as the normalised value is stable).
    let scratch = instance::<M>(&lib, "round-trip");
    let mut broken = Vec::new();
    for v in M::VARIABLES.iter().filter(|v| v.is_settable()) {
        let vr = v.value_reference;
        match v.var_type() {
            VarType::Real => {
                let start = get_real1(&scratch, vr);
                for x in [start, 0.3, 1.7, 12.5, 0.0123, 3.3e-4, -0.77, start * 1.1] {
                    let _ = scratch.take_log();
                    if scratch.set_real(&[vr], &[x]) != Status::Ok {
                        continue;
                    }
                    let g = get_real1(&scratch, vr);
                    let status = scratch.set_real(&[vr], &[g]);
                    let g2 = get_real1(&scratch, vr);
                    if status != Status::Ok || g2.to_bits() != g.to_bits() {
                        broken.push(format!(
                            "{} (vr {vr}): after writing {x:e} it reads {g:e}; writing that back \
                             gives {} and reads {g2:e}",
                            v.name,
                            status.name()
                        ));
                    }
                }
                let _ = scratch.set_real(&[vr], &[start]);
            }
            VarType::Integer => {
                let x = get_integer1(&scratch, vr);
                ok(
                    &scratch,
                    &format!("{} = its start value {x}", v.name),
                    || scratch.set_integer(&[vr], &[x]),
                );
                if get_integer1(&scratch, vr) != x {
                    broken.push(format!("{} (vr {vr}): set {x}", v.name));
                }
            }
            VarType::Boolean => {}
        }
    }
    let _ = scratch.take_log();
    assert!(
        broken.is_empty(),
        "getter values are not stable under set(get()) (getter and setter are not exact \
         inverses, e.g. a unit conversion), so FMU states restored through the setters \
         differ:\n    {}",
        broken.join("\n    ")
    );
    drop(scratch);

    // A parameter with a rejecting range: refused before initialization.
    for v in M::VARIABLES.iter().filter(|v| {
        v.is_settable()
            && v.var_type() != VarType::Boolean
            && v.out_of_range == OutOfRange::Reject
            && (v.min.is_some() || v.max.is_some())
    }) {
        let bad = v.max.map_or_else(|| v.min.unwrap() - 1.0, |max| max + 1.0);
        let what = format!("{} = {bad} (out of range)", v.name);
        refuse_set(&s, v, bad, &what, &[v.name, "outside"]);
    }

    let fixed_value = iface
        .fixed_parameter
        .map(|p| get_real1(&s, p.value_reference));
    if let (Some(p), Some(x)) = (iface.fixed_parameter, fixed_value) {
        ok(
            &s,
            &format!("setting fixed parameter {} before initialization", p.name),
            || s.set_real(&[p.value_reference], &[x]),
        );
        let what = format!("{} = NaN", p.name);
        refuse_set(&s, p, f64::NAN, &what, &[p.name, "not finite"]);
    }

    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            initialize(&s);
        }
        let good = if phase.starts_with("before") {
            0.25
        } else {
            -0.125
        };
        ok(&s, &format!("{} = {good} {phase}", drive.name), || {
            s.set_real(&[vr], &[good])
        });
        assert_eq!(get_real1(&s, vr), good);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let what = format!("{} = {bad} {phase}", drive.name);
            refuse_set(&s, drive, bad, &what, &[drive.name, "not finite"]);
        }
        // All or nothing: a NaN later in the call keeps the earlier entry.
        expect(
            &s,
            &format!("[{0}, {0}] = [1.5, NaN] {phase}", drive.name),
            Status::Error,
            "fmi2SetReal",
            &[drive.name],
            || s.set_real(&[vr, vr], &[1.5, f64::NAN]),
        );
        assert_eq!(
            get_real1(&s, vr).to_bits(),
            good.to_bits(),
            "a refused multi-value fmi2SetReal changed its first entry"
        );

        let out = iface.output;
        let what = format!("setting output {} {phase}", out.name);
        refuse_set(&s, out, 1.0, &what, &[out.name]);

        if let Some(v) = iface.integer_input {
            let (lo, hi) = (v.min.map(|x| x as i32), v.max.map(|x| x as i32));
            if let (Some(lo), Some(hi), OutOfRange::Clamp) = (lo, hi, v.out_of_range) {
                ok(&s, &format!("{} = {lo} {phase}", v.name), || {
                    s.set_integer(&[v.value_reference], &[lo])
                });
                for (bad, clamped) in [(hi + 3, hi), (lo - 4, lo)] {
                    let bad_text = bad.to_string();
                    expect(
                        &s,
                        &format!("{} = {bad} {phase}", v.name),
                        Status::Warning,
                        "fmi2SetInteger",
                        &[v.name, &bad_text, "clamped"],
                        || s.set_integer(&[v.value_reference], &[bad]),
                    );
                    assert_eq!(
                        get_integer1(&s, v.value_reference),
                        clamped,
                        "{} = {bad} {phase} reads back",
                        v.name
                    );
                }
                ok(&s, &format!("{} = {hi} {phase}", v.name), || {
                    s.set_integer(&[v.value_reference], &[hi])
                });
                assert_eq!(get_integer1(&s, v.value_reference), hi);
            }
        }
    }

    if let (Some(p), Some(x)) = (iface.fixed_parameter, fixed_value) {
        let what = format!("fixed parameter {} after initialization", p.name);
        refuse_set(&s, p, x, &what, &[p.name, "fixed"]);
        assert_eq!(get_real1(&s, p.value_reference).to_bits(), x.to_bits());
    }
    for p in M::VARIABLES.iter().filter(|v| {
        v.causality == Causality::Parameter
            && v.variability == Variability::Tunable
            && v.var_type() == VarType::Real
    }) {
        let x = get_real1(&s, p.value_reference);
        ok(
            &s,
            &format!("tunable parameter {} after initialization", p.name),
            || s.set_real(&[p.value_reference], &[x]),
        );
    }
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}
