//! FMU states: get, set, serialize, corrupt and foreign blobs.

use super::*;

/// Get the state at t = 1 s, run to 2 s, set the state, run again: the two
/// runs are bit-identical. The same after serializing and deserializing into a
/// fresh initialized instance; serialization is deterministic and round-trips
/// byte for byte. Updating a state in place, independent states, foreign,
/// stale, NULL and invented handles (refused), freeing (the handle becomes
/// NULL) and handles surviving `fmi2Reset`.
pub fn fmu_state_round_trip<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = (1.0 / h).round() as u64;
    let s = instance::<M>(&lib, "state");
    initialize(&s);
    run(&s, &iface, 0, 0, n, h);
    let t1 = fmu_time(&s);
    let input_at_1 = get_real1(&s, iface.drive.value_reference);
    let at_1 = take_state(&s);
    let first = run(&s, &iface, 0, n, n, h);
    assert_nontrivial(&iface, &first);
    let at_2 = take_state(&s);
    let t2 = fmu_time(&s);

    ok(&s, "fmi2SetFMUstate(t = 1)", || s.set_state(at_1));
    assert_eq!(
        fmu_time(&s).to_bits(),
        t1.to_bits(),
        "time after fmi2SetFMUstate"
    );
    assert_eq!(
        get_real1(&s, iface.drive.value_reference).to_bits(),
        input_at_1.to_bits(),
        "input after fmi2SetFMUstate"
    );
    let second = run(&s, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation after fmi2SetFMUstate",
        &first,
        &second,
    );
    ok(&s, "fmi2SetFMUstate(t = 2)", || s.set_state(at_2));
    assert_eq!(fmu_time(&s).to_bits(), t2.to_bits());
    ok(&s, "fmi2SetFMUstate(t = 1) again", || s.set_state(at_1));
    assert_eq!(
        fmu_time(&s).to_bits(),
        t1.to_bits(),
        "states are independent"
    );

    // Update in place: fmi2GetFMUstate with an existing handle.
    let mut reused = at_2.0;
    run(&s, &iface, 0, n, 10, h);
    let t_reused = fmu_time(&s);
    ok(&s, "fmi2GetFMUstate into an existing state", || {
        get_state_into(&s, &mut reused)
    });
    assert!(!reused.is_null());
    ok(&s, "fmi2SetFMUstate(t = 1)", || s.set_state(at_1));
    ok(&s, "fmi2SetFMUstate(updated)", || {
        s.set_state(StateHandle(reused))
    });
    assert_eq!(
        fmu_time(&s).to_bits(),
        t_reused.to_bits(),
        "the updated state holds the new time"
    );
    let at_2 = StateHandle(reused);

    // Serialization: deterministic, round trip, fresh instance.
    let blob = serialize(&s, at_1);
    assert_same_bytes::<M>("serializing one state twice", &blob, &serialize(&s, at_1));
    let mut size = 0usize;
    // SAFETY: writable size.
    ok(&s, "fmi2SerializedFMUstateSize", || {
        st(unsafe { (s.api.serialized_fmu_state_size)(s.component, at_1.0, &mut size) })
    });
    assert_eq!(size, blob.len());
    let mut short = vec![0u8; blob.len() - 1];
    // SAFETY: a buffer of short.len() bytes.
    expect(
        &s,
        "fmi2SerializeFMUstate into a short buffer",
        Status::Error,
        "fmi2SerializeFMUstate",
        &[],
        || {
            st(unsafe {
                (s.api.serialize_fmu_state)(
                    s.component,
                    at_1.0,
                    short.as_mut_ptr() as *mut c_char,
                    short.len(),
                )
            })
        },
    );

    let fresh = instance::<M>(&lib, "fresh");
    initialize(&fresh);
    let (status, restored) = fresh.deserialize(&blob);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2DeSerializeFMUstate of a valid blob: {}",
        show(&fresh.take_log())
    );
    ok(&fresh, "fmi2SetFMUstate(deserialized)", || {
        fresh.set_state(restored)
    });
    assert_eq!(fmu_time(&fresh).to_bits(), t1.to_bits());
    let third = run(&fresh, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation in a fresh instance after deserialization",
        &first,
        &third,
    );
    assert_same_bytes::<M>(
        "deserialize + serialize (round trip)",
        &blob,
        &serialize(&fresh, restored),
    );

    // Handles that are not this instance's.
    let foreign = take_state(&fresh);
    let mut local = 0u64;
    let invented = StateHandle(&mut local as *mut u64 as FmuState);
    for (what, handle) in [
        ("another instance's state", foreign),
        ("an invented pointer", invented),
        ("NULL", StateHandle(null_mut())),
    ] {
        expect(
            &s,
            &format!("fmi2SetFMUstate with {what}"),
            Status::Error,
            "fmi2SetFMUstate",
            &[],
            || s.set_state(handle),
        );
        expect(
            &s,
            &format!("fmi2SerializedFMUstateSize with {what}"),
            Status::Error,
            "fmi2SerializedFMUstateSize",
            &[],
            || st(unsafe { (s.api.serialized_fmu_state_size)(s.component, handle.0, &mut size) }),
        );
    }
    expect(
        &s,
        "fmi2FreeFMUstate of another instance's state",
        Status::Error,
        "fmi2FreeFMUstate",
        &[],
        || s.free_state(foreign),
    );
    ok(
        &fresh,
        "the foreign state is still valid in its owner",
        || fresh.set_state(foreign),
    );
    assert_eq!(local, 0, "an invented handle was written through");

    // Handles survive fmi2Reset.
    ok(&s, "fmi2Reset", || s.reset());
    ok(&s, "fmi2SetFMUstate after fmi2Reset", || s.set_state(at_1));
    let fourth = run(&s, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation of a state set after fmi2Reset",
        &first,
        &fourth,
    );

    // Free everything; freed handles are refused.
    for (slave, handle) in [
        (&s, at_1),
        (&s, at_2),
        (&fresh, restored),
        (&fresh, foreign),
    ] {
        let mut raw = handle.0;
        ok(slave, "fmi2FreeFMUstate", || free_state(slave, &mut raw));
        assert!(
            raw.is_null(),
            "fmi2FreeFMUstate must set the handle to NULL"
        );
    }
    expect(
        &s,
        "fmi2SetFMUstate with a freed state",
        Status::Error,
        "fmi2SetFMUstate",
        &[],
        || s.set_state(at_1),
    );
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(2.0 * t1, h)
    });
}

/// fmi2DeSerializeFMUstate refuses `bytes` with `fmi2Error` and a line that
/// contains every needle, and leaves `*target` (the caller's state pointer)
/// as it was.
#[track_caller]
pub(super) fn refuse_blob(
    s: &Slave,
    what: &str,
    needles: &[&str],
    bytes: &[u8],
    target: &mut FmuState,
) {
    let before = *target;
    expect(
        s,
        what,
        Status::Error,
        "fmi2DeSerializeFMUstate",
        needles,
        || deserialize_into(s, bytes, target),
    );
    assert_eq!(
        *target, before,
        "{what}: a refused fmi2DeSerializeFMUstate changed the state pointer"
    );
}

/// Positions `0..len` to corrupt: all of them up to `limit`; beyond that the
/// first 192 (frame header and core fields), the last 64 (end of the payload
/// and the checksum) and evenly spaced ones in between.
pub(crate) fn sample_positions(len: usize, limit: usize) -> Vec<usize> {
    if len <= limit {
        return (0..len).collect();
    }
    let mut positions: BTreeSet<usize> = (0..192).chain(len - 64..len).collect();
    let middle = limit.saturating_sub(positions.len()).max(1);
    let span = len - 256;
    positions.extend((0..middle).map(|i| 192 + i * span / middle));
    positions.into_iter().collect()
}

/// Run `body(library, progress)` on its own thread; panic with the last
/// `progress` text if it does not finish within `limit`, and pass its panic on.
fn watchdog(library: &Path, limit: std::time::Duration, body: fn(&Path, &Mutex<String>)) {
    use std::sync::{mpsc, Arc};
    let progress = Arc::new(Mutex::new(String::from("start")));
    let (done, finished) = mpsc::channel::<()>();
    let (path, shared) = (library.to_path_buf(), Arc::clone(&progress));
    let worker = std::thread::spawn(move || {
        let _disconnect_on_exit = done; // dropped on return and on panic
        body(&path, &shared);
    });
    if let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(limit) {
        panic!(
            "no answer within {limit:?}: the FMU hangs (last case: {})",
            progress.lock().unwrap_or_else(|e| e.into_inner())
        );
    }
    if let Err(payload) = worker.join() {
        std::panic::resume_unwind(payload);
    }
}

/// Deserializing a corrupt blob returns `fmi2Error` with a log line from
/// fmi2DeSerializeFMUstate, leaves the caller's state pointer and the target
/// state untouched, and never crashes: every truncation and every single-bit
/// flip (sampled for blobs over 1 KiB, see [`sample_positions`]), forged
/// frames with a valid checksum (wrong GUID, versions, lengths, absurd length
/// fields, short/long payloads, invalid core fields, a NaN in the first
/// settable variable) and random payloads. Byte-wise payload corruption with
/// a valid checksum is either refused or gives a state that can be set and
/// stepped without a panic inside the FMU. The check fails (naming the case)
/// if the FMU does not answer within 120 s.
pub fn corrupt_state_blobs<M: Model>(library: &Path) {
    watchdog(
        library,
        std::time::Duration::from_secs(120),
        corrupt_state_blobs_body::<M>,
    );
}

fn corrupt_state_blobs_body<M: Model>(library: &Path, progress: &Mutex<String>) {
    let note = |what: &str| {
        *progress.lock().unwrap_or_else(|e| e.into_inner()) = what.to_string();
    };
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let guid = description::guid::<M>();
    let s = instance::<M>(&lib, "corrupt");
    initialize(&s);
    run(&s, &iface, 0, 0, 25, h);
    let good = take_state(&s);
    let blob = serialize(&s, good);
    let good_time = fmu_time(&s);
    run(&s, &iface, 0, 25, 5, h);

    let mut target = good.0;
    let refused = |what: &str, bytes: &[u8], target: &mut FmuState| {
        note(what);
        refuse_blob(&s, what, &[], bytes, target);
    };
    for len in sample_positions(blob.len(), 1024) {
        refused(
            &format!("blob truncated to {len} of {} bytes", blob.len()),
            &blob[..len],
            &mut target,
        );
    }
    for byte in sample_positions(blob.len(), 1024) {
        for bit in 0..8 {
            let mut bad = blob.clone();
            bad[byte] ^= 1 << bit;
            refused(
                &format!("bit {bit} of byte {byte} of {} flipped", blob.len()),
                &bad,
                &mut target,
            );
        }
    }

    // Forged frames with a valid checksum.
    let payload = fmu_state::unframe(&guid, M::STATE_VERSION, &blob)
        .expect("own blob")
        .to_vec();
    let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
    let edit = |at: usize, bytes: &[u8]| frame(&edited(&payload, at, bytes));
    let length_at = 14 + guid.len();
    let mut forged: Vec<(String, Vec<u8>)> = Vec::new();
    for len in [
        u64::MAX,
        fmu_state::MAX_PAYLOAD + 1,
        payload.len() as u64 + 1,
        payload.len() as u64 - 1,
        0,
    ] {
        let bytes = with_header(&blob, length_at, &len.to_le_bytes());
        forged.push((format!("payload length field = {len}"), bytes));
    }
    let mut other_guid = guid.clone().into_bytes();
    other_guid[1] = if other_guid[1] == b'0' { b'1' } else { b'0' };
    let other_guid = String::from_utf8(other_guid).unwrap();
    let mut long = payload.clone();
    long.push(0);
    let version = (fmu_state::FORMAT_VERSION + 1).to_le_bytes();
    let frames = [
        (
            "GUID length field = 65535",
            with_header(&blob, 12, &u16::MAX.to_le_bytes()),
        ),
        ("frame format version + 1", with_header(&blob, 8, &version)),
        (
            "model state version + 1",
            fmu_state::frame(&guid, M::STATE_VERSION.wrapping_add(1), &payload),
        ),
        (
            "another GUID of the same length",
            fmu_state::frame(&other_guid, M::STATE_VERSION, &payload),
        ),
        (
            "payload one byte short",
            frame(&payload[..payload.len() - 1]),
        ),
        ("payload one byte long", frame(&long)),
        ("empty payload", frame(&[])),
    ];
    forged.extend(frames.map(|(what, bytes)| (what.to_string(), bytes)));
    use core_field::*;
    for code in [0u8, 32, 64, 255] {
        forged.push((format!("machine state code {code}"), edit(MACHINE, &[code])));
    }
    let has_stop = edited(&payload, HAS_STOP, &[1]);
    let core = [
        ("start time NaN", edit(START, &f64::NAN.to_le_bytes())),
        ("start time inf", edit(START, &f64::INFINITY.to_le_bytes())),
        ("stop-time flag 2", edit(HAS_STOP, &[2])),
        ("terminated flag 2", edit(TERMINATED, &[2])),
        (
            "elapsed time u64::MAX ns",
            edit(ELAPSED, &u64::MAX.to_le_bytes()),
        ),
        (
            "stop time NaN",
            frame(&edited(&has_stop, STOP, &f64::NAN.to_le_bytes())),
        ),
        (
            "stop time before start time",
            frame(&edited(&has_stop, STOP, &(-1.0f64).to_le_bytes())),
        ),
    ];
    forged.extend(core.map(|(what, bytes)| (what.to_string(), bytes)));
    if let Some(v) = M::VARIABLES.iter().find(|v| v.is_settable()) {
        if v.var_type() == VarType::Real {
            let nan = edit(FIRST_VARIABLE, &f64::NAN.to_le_bytes());
            forged.push((format!("{} = NaN", v.name), nan));
        }
    }
    let mut rng = Rng::new(0x9E37_79B9_7F4A_7C15);
    for i in 0..200 {
        let len = (rng.next_u64() % (2 * payload.len() as u64)) as usize;
        let random: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        forged.push((format!("random payload {i} of {len} bytes"), frame(&random)));
    }
    for (what, bytes) in &forged {
        refused(what, bytes, &mut target);
    }
    ok(&s, "fmi2SetFMUstate after the refused blobs", || {
        s.set_state(good)
    });
    assert_eq!(
        fmu_time(&s).to_bits(),
        good_time.to_bits(),
        "the target state changed"
    );

    // Byte-wise corruption with a valid checksum: refused, or a usable state.
    let panicked = |log: &[LogRecord]| log.iter().any(|r| r.message.contains("internal error"));
    let mut accepted = 0;
    for at in sample_positions(payload.len(), 512) {
        for value in [0x00u8, 0xFF, payload[at] ^ 0x80] {
            if payload[at] == value {
                continue;
            }
            let what = format!("payload byte {at} = {value:#04x} (valid checksum)");
            note(&what);
            let mut p = payload.clone();
            p[at] = value;
            let mut state: FmuState = null_mut();
            let _ = s.take_log();
            let status = deserialize_into(&s, &frame(&p), &mut state);
            let log = s.take_log();
            assert!(!panicked(&log), "{what}: the FMU panicked:{}", show(&log));
            match status {
                Status::Error => check_logged(
                    &log,
                    &what,
                    status,
                    Status::Error,
                    "fmi2DeSerializeFMUstate",
                    &[],
                ),
                Status::Ok => {
                    accepted += 1;
                    ok(&s, &what, || s.set_state(StateHandle(state)));
                    note(&format!("{what}: fmi2DoStep on the accepted state"));
                    // SAFETY: live component.
                    let _ = st(unsafe { (s.api.do_step)(s.component, fmu_time(&s), h, 1) });
                    let log = s.take_log();
                    assert!(
                        !panicked(&log),
                        "{what}: stepping the accepted state panicked:{}",
                        show(&log)
                    );
                    ok(&s, "fmi2FreeFMUstate", || free_state(&s, &mut state));
                    ok(&s, "fmi2Reset", || s.reset());
                    ok(&s, "fmi2SetFMUstate(good)", || s.set_state(good));
                }
                other => panic!("{what}: fmi2DeSerializeFMUstate returned {}", other.name()),
            }
        }
    }
    eprintln!(
        "{}: {accepted} byte-wise corrupted payloads of {} bytes were valid states",
        M::MODEL_IDENTIFIER,
        payload.len()
    );
    ok(&s, "fmi2FreeFMUstate", || s.free_state(good));
}

/// A state of another FMU (`O`, loaded from `other_library`) is refused:
/// its blob by fmi2DeSerializeFMUstate (naming the GUID), its handle by
/// fmi2SetFMUstate.
pub fn foreign_state_rejected<M: Model, O: Model>(library: &Path, other_library: &Path) {
    let lib = load(library);
    let other_lib = load(other_library);
    let iface = Interface::<O>::new();
    let other = instance::<O>(&other_lib, "other");
    initialize(&other);
    run(&other, &iface, 0, 0, 10, nominal_step::<O>());
    let handle = take_state(&other);
    let blob = serialize(&other, handle);

    let s = instance::<M>(&lib, "foreign");
    initialize(&s);
    let mut target: FmuState = null_mut();
    // With equal state versions the frame check reaches (and names) the GUID.
    let needles: &[&str] = if M::STATE_VERSION == O::STATE_VERSION {
        &["GUID"]
    } else {
        &[]
    };
    let what = format!("fmi2DeSerializeFMUstate of a {} blob", O::MODEL_IDENTIFIER);
    refuse_blob(&s, &what, needles, &blob, &mut target);
    expect(
        &s,
        &format!("fmi2SetFMUstate with a {} state", O::MODEL_IDENTIFIER),
        Status::Error,
        "fmi2SetFMUstate",
        &[],
        || s.set_state(handle),
    );
    ok(&other, "fmi2FreeFMUstate", || other.free_state(handle));
    ok(&s, "fmi2DoStep after the refused calls", || {
        s.do_step(0.0, nominal_step::<M>())
    });
}
