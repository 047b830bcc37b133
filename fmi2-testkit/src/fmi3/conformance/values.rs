//! Value access through the FMI 3.0 typed getters and setters: the four
//! types the table has, arrays, unknown and wrongly typed references,
//! ranges, non-finite values, fixed parameters, clamping.

use super::*;
use crate::fmi3::{snapshot, variables3};
use fmi2::variables::{OutOfRange, FMI3_TIME_VALUE_REFERENCE};

/// A typed function without variables, called with `(vrs, n)`.
type Typed<'a> = Box<dyn Fn(*const u32, usize) -> Status + 'a>;

/// `call` is refused with `fmi3Error` and a line from `function` with every
/// needle, and no value of any variable changes (all values are read before
/// and after through every getter).
#[track_caller]
fn refused<M: Model>(
    s: &Instance3,
    what: &str,
    function: &str,
    needles: &[&str],
    call: impl FnOnce() -> Status,
) {
    let before = snapshot::<M>(s).expect("all values readable");
    expect(s, what, Status::Error, function, needles, call);
    let after = snapshot::<M>(s).expect("all values readable");
    if let Some(i) = (0..before.len()).find(|&i| before[i] != after[i]) {
        panic!(
            "{what}: refused, but value {i} of the snapshot changed ({:#x} -> {:#x})",
            before[i], after[i]
        );
    }
}

/// Every FMI 3.0 variable reads through its own getter (with `nValues` the
/// element total, arrays counted whole); unknown references, references of
/// another type and the element references of an array (which do not exist
/// in FMI 3.0) are refused with a line naming the reference, a getter
/// writes nothing (not even the valid entries of the same call) and a
/// setter changes nothing; `nValues` that is not the element total is
/// refused unread; the other typed functions (Float32 ... Binary, Clock)
/// accept an empty call and refuse any reference.
pub fn value_references3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Iface3::<M>::new();
    let s = instance::<M>(&lib, "references");
    let (array_vr, len) = iface.array;
    let unknown = iface.base.unknown_vr;
    let float_vr = iface.base.drive.value_reference;
    let enum_vr = iface.enumeration.value_reference;
    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            ok(&s, "initialize", || s.initialize());
        }
        let snap = snapshot::<M>(&s).unwrap_or_else(|| {
            panic!(
                "{phase}: reading every variable failed: {}",
                show(&s.take_log())
            )
        });
        assert_eq!(
            snap.len(),
            variables3::<M>().iter().map(|v| v.len).sum::<usize>() + 1,
            "{phase}: one value per element and the time"
        );
        let time_text = FMI3_TIME_VALUE_REFERENCE.to_string();
        refused::<M>(
            &s,
            &format!("fmi3SetFloat64 of the independent variable time {phase}"),
            "fmi3SetFloat64",
            &["time", &time_text],
            || s.set_float64(&[FMI3_TIME_VALUE_REFERENCE], &[1.0]),
        );
        // Getters: a bad reference anywhere in the call writes nothing.
        let mut f = [-7.5f64; 12];
        let mut i32s = [i32::MIN + 1; 2];
        let mut i64s = [i64::MIN + 1; 12];
        let mut b = [true; 2];
        let (fp, ip, lp, bp) = (
            f.as_mut_ptr(),
            i32s.as_mut_ptr(),
            i64s.as_mut_ptr(),
            b.as_mut_ptr(),
        );
        let (api, c) = raw(&s);
        let unknown_text = unknown.to_string();
        let float_text = float_vr.to_string();
        let element_text = (array_vr + 1).to_string();
        let out_unknown = [iface.base.output.value_reference, unknown];
        // SAFETY (these closures): arrays of at least nValues elements.
        let rows: Vec<(&str, &str, &str, Boxed)> = unsafe {
            vec![
                (
                    "fmi3GetFloat64",
                    "[output, unknown]",
                    &unknown_text,
                    Box::new(|| st((api.get_float64)(c, out_unknown.as_ptr(), 2, fp, 2))),
                ),
                (
                    "fmi3GetFloat64",
                    "array element",
                    &element_text,
                    Box::new(|| st((api.get_float64)(c, &(array_vr + 1), 1, fp, 1))),
                ),
                (
                    "fmi3GetInt32",
                    "Float64 vr",
                    &float_text,
                    Box::new(|| st((api.get_int32)(c, &float_vr, 1, ip, 1))),
                ),
                (
                    "fmi3GetInt64",
                    "Float64 vr",
                    &float_text,
                    Box::new(|| st((api.get_int64)(c, &float_vr, 1, lp, 1))),
                ),
                (
                    "fmi3GetBoolean",
                    "Float64 vr",
                    &float_text,
                    Box::new(|| st((api.get_boolean)(c, &float_vr, 1, bp, 1))),
                ),
                (
                    "fmi3GetInt64",
                    "unknown",
                    &unknown_text,
                    Box::new(|| st((api.get_int64)(c, &unknown, 1, lp, 1))),
                ),
            ]
        };
        for (function, case, vr_text, call) in &rows {
            let what = format!("{function} {case} {phase}");
            refused::<M>(&s, &what, function, &[vr_text], call);
        }
        // Enumerations are Int64 in FMI 3.0, never Int32.
        let enum_text = enum_vr.to_string();
        refused::<M>(
            &s,
            &format!(
                "fmi3GetInt32 of enumeration {} {phase}",
                iface.enumeration.name
            ),
            "fmi3GetInt32",
            &[&enum_text],
            || {
                // SAFETY: one-element arrays.
                st(unsafe { (api.get_int32)(c, &enum_vr, 1, ip, 1) })
            },
        );
        refused::<M>(
            &s,
            &format!("fmi3SetFloat64 [drive, unknown] {phase}"),
            "fmi3SetFloat64",
            &[&unknown_text],
            || s.set_float64(&[float_vr, unknown], &[0.5, 1.0]),
        );
        refused::<M>(
            &s,
            &format!("fmi3SetInt64 on a Float64 {phase}"),
            "fmi3SetInt64",
            &[&float_text],
            || s.set_int64(&[float_vr], &[1]),
        );
        refused::<M>(
            &s,
            &format!("fmi3SetBoolean on a Float64 {phase}"),
            "fmi3SetBoolean",
            &[&float_text],
            || s.set_boolean(&[float_vr], &[true]),
        );
        refused::<M>(
            &s,
            &format!(
                "fmi3SetInt32 on enumeration {} {phase}",
                iface.enumeration.name
            ),
            "fmi3SetInt32",
            &[&enum_text],
            || s.set_int32(&[enum_vr], &[0]),
        );
        assert!(
            f.iter().all(|x| *x == -7.5),
            "{phase}: a refused fmi3GetFloat64 wrote {f:?}"
        );
        assert!(
            i32s.iter().all(|x| *x == i32::MIN + 1),
            "{phase}: a refused fmi3GetInt32 wrote"
        );
        assert!(
            i64s.iter().all(|x| *x == i64::MIN + 1),
            "{phase}: a refused fmi3GetInt64 wrote"
        );
        assert!(
            b.iter().all(|x| *x),
            "{phase}: a refused fmi3GetBoolean wrote"
        );

        // nValues must be the element total: the array counts len.
        let nvalues = |n: usize| -> Status {
            // SAFETY: buffers of 12 >= n elements.
            st(unsafe {
                match iface.array_type {
                    VarType::Real => (api.get_float64)(c, &array_vr, 1, fp, n),
                    _ => (api.get_int64)(c, &array_vr, 1, lp, n),
                }
            })
        };
        let getter = match iface.array_type {
            VarType::Real => "fmi3GetFloat64",
            _ => "fmi3GetInt64",
        };
        for n in [1, len - 1, len + 1] {
            expect(
                &s,
                &format!("{getter} of the array with nValues {n} {phase}"),
                Status::Error,
                getter,
                &[],
                || nvalues(n),
            );
        }
        assert!(
            f.iter().all(|x| *x == -7.5) && i64s.iter().all(|x| *x == i64::MIN + 1),
            "{phase}: a refused array read wrote"
        );
        ok(&s, &format!("{getter} of the whole array {phase}"), || {
            nvalues(len)
        });
        let read: Vec<u64> = match iface.array_type {
            VarType::Real => f[..len].iter().map(|x| x.to_bits()).collect(),
            _ => i64s[..len].iter().map(|&x| x as u64).collect(),
        };
        assert!(
            f[len..].iter().all(|x| *x == -7.5) && i64s[len..].iter().all(|x| *x == i64::MIN + 1),
            "{phase}: the array read wrote past its {len} elements"
        );
        // A scalar and the array in one call: nValues = 1 + len.
        let (status, both) = match iface.array_type {
            VarType::Real => {
                let (st, v) = s.get_float64(&[float_vr, array_vr], 1 + len);
                (st, v[1..].iter().map(|x| x.to_bits()).collect::<Vec<u64>>())
            }
            _ => {
                let (st, v) = s.get_int64(&[enum_vr, array_vr], 1 + len);
                (st, v[1..].iter().map(|&x| x as u64).collect())
            }
        };
        assert_eq!(
            status,
            Status::Ok,
            "{phase}: a scalar and the array in one call: {}",
            show(&s.take_log())
        );
        assert_eq!(
            both, read,
            "{phase}: the array read alone and after a scalar differ"
        );

        // The typed functions without variables.
        let vr1 = [float_vr];
        let (v1, n0) = (vr1.as_ptr(), null::<u32>());
        let mut f32s = [0f32; 1];
        let mut bytes = [0u8; 8];
        let mut strings = [null::<std::ffi::c_char>(); 1];
        let mut sizes = [0usize; 1];
        let mut binaries = [null::<u8>(); 1];
        let (f32p, bytep, strp, szp, binp) = (
            f32s.as_mut_ptr(),
            bytes.as_mut_ptr(),
            strings.as_mut_ptr(),
            sizes.as_mut_ptr(),
            binaries.as_mut_ptr(),
        );
        // SAFETY (these closures): buffers of at least one element of the
        // function's type (8 bytes covers every integer width).
        let empty: Vec<(&str, Typed)> = unsafe {
            vec![
                (
                    "fmi3GetFloat32",
                    Box::new(move |v, n| st((api.get_float32)(c, v, n, f32p, n))),
                ),
                (
                    "fmi3GetInt8",
                    Box::new(move |v, n| st((api.get_int8)(c, v, n, bytep as *mut i8, n))),
                ),
                (
                    "fmi3GetUInt8",
                    Box::new(move |v, n| st((api.get_uint8)(c, v, n, bytep, n))),
                ),
                (
                    "fmi3GetInt16",
                    Box::new(move |v, n| st((api.get_int16)(c, v, n, bytep as *mut i16, n))),
                ),
                (
                    "fmi3GetUInt16",
                    Box::new(move |v, n| st((api.get_uint16)(c, v, n, bytep as *mut u16, n))),
                ),
                (
                    "fmi3GetUInt32",
                    Box::new(move |v, n| st((api.get_uint32)(c, v, n, bytep as *mut u32, n))),
                ),
                (
                    "fmi3GetUInt64",
                    Box::new(move |v, n| st((api.get_uint64)(c, v, n, bytep as *mut u64, n))),
                ),
                (
                    "fmi3GetString",
                    Box::new(move |v, n| st((api.get_string)(c, v, n, strp, n))),
                ),
                (
                    "fmi3GetBinary",
                    Box::new(move |v, n| st((api.get_binary)(c, v, n, szp, binp, n))),
                ),
                (
                    "fmi3GetClock",
                    Box::new(move |v, n| st((api.get_clock)(c, v, n, bytep as *mut bool))),
                ),
                (
                    "fmi3SetFloat32",
                    Box::new(move |v, n| st((api.set_float32)(c, v, n, f32p, n))),
                ),
                (
                    "fmi3SetInt8",
                    Box::new(move |v, n| st((api.set_int8)(c, v, n, bytep as *const i8, n))),
                ),
                (
                    "fmi3SetUInt8",
                    Box::new(move |v, n| st((api.set_uint8)(c, v, n, bytep, n))),
                ),
                (
                    "fmi3SetInt16",
                    Box::new(move |v, n| st((api.set_int16)(c, v, n, bytep as *const i16, n))),
                ),
                (
                    "fmi3SetUInt16",
                    Box::new(move |v, n| st((api.set_uint16)(c, v, n, bytep as *const u16, n))),
                ),
                (
                    "fmi3SetUInt32",
                    Box::new(move |v, n| st((api.set_uint32)(c, v, n, bytep as *const u32, n))),
                ),
                (
                    "fmi3SetUInt64",
                    Box::new(move |v, n| st((api.set_uint64)(c, v, n, bytep as *const u64, n))),
                ),
                (
                    "fmi3SetString",
                    Box::new(move |v, n| {
                        st((api.set_string)(
                            c,
                            v,
                            n,
                            strp as *const *const std::ffi::c_char,
                            n,
                        ))
                    }),
                ),
                (
                    "fmi3SetBinary",
                    Box::new(move |v, n| {
                        st((api.set_binary)(c, v, n, szp, binp as *const *const u8, n))
                    }),
                ),
            ]
        };
        for (function, call) in &empty {
            ok(
                &s,
                &format!("{function} with no references {phase}"),
                || call(n0, 0),
            );
            refused::<M>(
                &s,
                &format!("{function}(vr {float_vr}) {phase}"),
                function,
                &["unknown value reference"],
                || call(v1, 1),
            );
        }
        assert!(
            f32s[0] == 0.0
                && bytes == [0; 8]
                && strings[0].is_null()
                && sizes[0] == 0
                && binaries[0].is_null(),
            "{phase}: a typed getter without variables wrote"
        );
    }
}

/// The setters validate like FMI 2.0: Float64 set/get round trips; NaN and
/// infinities refused naming the variable; out-of-range values refused
/// (`fmi3Error`, "outside", the line names function, variable and value) or
/// clamped (`fmi3Warning`, "clamped"); the enumeration through Int64 (codes
/// outside i32 and unknown codes refused); Int32 and Boolean round trips;
/// the whole array set and read back; outputs not settable; a fixed
/// parameter settable before initialization and refused after it.
pub fn input_validation3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Iface3::<M>::new();
    let s = instance::<M>(&lib, "validation");
    let drive = iface.base.drive;
    let vr = drive.value_reference;

    // Range-checked scalars: refused with a line naming the value.
    for v in M::VARIABLES.iter().filter(|v| {
        v.is_settable()
            && v.var_type() == VarType::Real
            && v.out_of_range == OutOfRange::Reject
            && (v.min.is_some() || v.max.is_some())
            && super::fmi3_reference_of::<M>(v.value_reference)
            && !M::ARRAYS
                .iter()
                .any(|a| a.first_value_reference == v.value_reference)
    }) {
        let bad = v.max.map_or_else(|| v.min.unwrap() - 1.0, |max| max + 1.0);
        let bad_text = fmi2::variables::format_real(bad);
        refused::<M>(
            &s,
            &format!("{} = {bad} (out of range)", v.name),
            "fmi3SetFloat64",
            &[v.name, &bad_text, "outside"],
            || s.set_float64(&[v.value_reference], &[bad]),
        );
    }
    let e = iface.enumeration;
    let codes: Vec<i64> = e
        .enumeration
        .expect("an enumeration")
        .items
        .iter()
        .map(|i| i.value as i64)
        .collect();
    let bad_code = codes.iter().max().unwrap() + 1;
    for bad in [bad_code, i64::from(i32::MAX) + 1, i64::MIN] {
        refused::<M>(
            &s,
            &format!("{} = {bad}", e.name),
            "fmi3SetInt64",
            &[e.name],
            || s.set_int64(&[e.value_reference], &[bad]),
        );
    }
    for &code in &codes {
        ok(&s, &format!("{} = {code}", e.name), || {
            s.set_int64(&[e.value_reference], &[code])
        });
        assert_eq!(
            get_i64(&s, e.value_reference),
            code,
            "{} reads back",
            e.name
        );
    }
    if let Some(v) = iface.int32 {
        let (_, x) = s.get_int32(&[v.value_reference], 1);
        ok(&s, &format!("{} = its start value", v.name), || {
            s.set_int32(&[v.value_reference], &x)
        });
        assert_eq!(s.get_int32(&[v.value_reference], 1).1, x);
    }
    if let Some(v) = iface.boolean {
        for x in [true, false] {
            ok(&s, &format!("{} = {x}", v.name), || {
                s.set_boolean(&[v.value_reference], &[x])
            });
            assert_eq!(
                s.get_boolean(&[v.value_reference], 1).1,
                [x],
                "{} reads back",
                v.name
            );
        }
    }
    // The whole array, set to what it holds, in reverse, and back.
    let (array_vr, len) = iface.array;
    match iface.array_type {
        VarType::Real => {
            let (_, start) = s.get_float64(&[array_vr], len);
            let rev: Vec<f64> = start.iter().rev().copied().collect();
            ok(&s, "the array reversed", || {
                s.set_float64(&[array_vr], &rev)
            });
            assert_eq!(s.get_float64(&[array_vr], len).1, rev);
            refused::<M>(
                &s,
                "the array with one value",
                "fmi3SetFloat64",
                &[],
                || s.set_float64(&[array_vr], &rev[..1]),
            );
            let mut nan = start.clone();
            nan[len - 1] = f64::NAN;
            refused::<M>(
                &s,
                "the array with a NaN last element",
                "fmi3SetFloat64",
                &["not finite"],
                || s.set_float64(&[array_vr], &nan),
            );
            ok(&s, "the array back", || s.set_float64(&[array_vr], &start));
        }
        _ => {
            let (_, start) = s.get_int64(&[array_vr], len);
            let rev: Vec<i64> = start.iter().rev().copied().collect();
            ok(&s, "the array reversed", || s.set_int64(&[array_vr], &rev));
            assert_eq!(s.get_int64(&[array_vr], len).1, rev);
            refused::<M>(&s, "the array with one value", "fmi3SetInt64", &[], || {
                s.set_int64(&[array_vr], &rev[..1])
            });
            let mut bad = start.clone();
            bad[len - 1] = bad_code;
            refused::<M>(
                &s,
                "the array with an unknown code last",
                "fmi3SetInt64",
                &[],
                || s.set_int64(&[array_vr], &bad),
            );
            ok(&s, "the array back", || s.set_int64(&[array_vr], &start));
        }
    }

    let fixed = iface.fixed_float64();
    let fixed_value = fixed.map(|p| get_f64(&s, p.value_reference));
    if let (Some(p), Some(x)) = (fixed, fixed_value) {
        ok(
            &s,
            &format!("fixed parameter {} before initialization", p.name),
            || s.set_float64(&[p.value_reference], &[x]),
        );
    }
    for phase in ["before initialization", "after initialization"] {
        if phase.starts_with("after") {
            ok(&s, "initialize", || s.initialize());
        }
        let good = if phase.starts_with("before") {
            0.25
        } else {
            -0.125
        };
        ok(&s, &format!("{} = {good} {phase}", drive.name), || {
            s.set_float64(&[vr], &[good])
        });
        assert_eq!(get_f64(&s, vr), good);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            refused::<M>(
                &s,
                &format!("{} = {bad} {phase}", drive.name),
                "fmi3SetFloat64",
                &[drive.name, "not finite"],
                || s.set_float64(&[vr], &[bad]),
            );
        }
        refused::<M>(
            &s,
            &format!("[{0}, {0}] = [1.5, NaN] {phase}", drive.name),
            "fmi3SetFloat64",
            &[drive.name],
            || s.set_float64(&[vr, vr], &[1.5, f64::NAN]),
        );
        let out = iface.base.output;
        refused::<M>(
            &s,
            &format!("setting output {} {phase}", out.name),
            "fmi3SetFloat64",
            &[out.name],
            || s.set_float64(&[out.value_reference], &[1.0]),
        );
        // Clamping variables warn and clamp.
        for v in M::VARIABLES.iter().filter(|v| {
            v.is_settable()
                && v.out_of_range == OutOfRange::Clamp
                && v.max.is_some()
                && (phase.starts_with("before") || v.settable_while_stepping())
        }) {
            let hi = v.max.unwrap();
            let (bad, status) = match (v.var_type(), v.enumeration) {
                (VarType::Real, _) => (hi + 3.0, s.set_float64(&[v.value_reference], &[hi + 3.0])),
                (VarType::Integer, None) => (
                    hi + 3.0,
                    s.set_int32(&[v.value_reference], &[hi as i32 + 3]),
                ),
                _ => continue,
            };
            let log = s.take_log();
            crate::conformance::check_logged(
                &log,
                &format!("{} = {bad} {phase} (clamping)", v.name),
                status,
                Status::Warning,
                &format!(
                    "fmi3Set{}",
                    if v.var_type() == VarType::Real {
                        "Float64"
                    } else {
                        "Int32"
                    }
                ),
                &[v.name, "clamped"],
            );
        }
    }
    if let (Some(p), Some(x)) = (fixed, fixed_value) {
        refused::<M>(
            &s,
            &format!("fixed parameter {} after initialization", p.name),
            "fmi3SetFloat64",
            &[p.name, "fixed"],
            || s.set_float64(&[p.value_reference], &[x]),
        );
    }
    ok(&s, "fmi3DoStep after the refused calls", || {
        step(&s, 0.0, nominal::<M>())
    });
}
