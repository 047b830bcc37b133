//! Hostile FMU-state blobs, and states taken before initialization.

use super::*;

/// Hostile FMU-state blobs are refused with `fmi2Error` and a line from
/// fmi2DeSerializeFMUstate (naming the reason where it is a header field),
/// leave the caller's state pointer untouched, and change nothing: after
/// them the instance restores its own state and continues bit-identically.
/// Cases (adding to [`corrupt_state_blobs`]): an older (and every other)
/// frame format version and model state version with a valid checksum;
/// absurd payload and GUID length fields with a valid checksum, and a real
/// payload of [`fmu_state::MAX_PAYLOAD`] + 1 bytes; the other FMU's blob,
/// its payload in this FMU's frame and this FMU's payload under the other's
/// GUID; random payloads with a valid checksum (random lengths and exactly
/// the real length); unframed random bytes; core fields that no call
/// sequence can produce (Instantiated with the clock running, StepComplete
/// with fmi2Terminated, StepFailed without, a state without model data
/// claiming StepComplete); every truncation and a bit flip in every byte
/// (sampled beyond 1 KiB). The states serialized before initialization and
/// in Terminated right after instantiation are valid and accepted.
pub fn hostile_state_blobs<M: Model, O: Model>(library: &Path, other_library: &Path) {
    let lib = load(library);
    let other_lib = load(other_library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let guid = description::guid::<M>();
    let s = instance::<M>(&lib, "hostile");
    let unset = take_state(&s);
    let unset_blob = serialize(&s, unset);
    ok(&s, "fmi2FreeFMUstate", || s.free_state(unset));
    ok(&s, "fmi2Terminate right after instantiation", || {
        terminate(&s)
    });
    let never_initialized = take_state(&s);
    let never_initialized_blob = serialize(&s, never_initialized);
    ok(&s, "fmi2FreeFMUstate", || s.free_state(never_initialized));
    ok(&s, "fmi2Reset", || s.reset());
    initialize(&s);
    run(&s, &iface, 0, 0, 25, h);
    let good = take_state(&s);
    let blob = serialize(&s, good);
    let good_time = fmu_time(&s);
    let continuation = run(&s, &iface, 0, 25, 20, h);

    let other_iface = Interface::<O>::new();
    let other = instance::<O>(&other_lib, "other");
    initialize(&other);
    run(&other, &other_iface, 0, 0, 10, nominal_step::<O>());
    let other_handle = take_state(&other);
    let other_blob = serialize(&other, other_handle);
    let other_guid = description::guid::<O>();

    let payload = fmu_state::unframe(&guid, M::STATE_VERSION, &blob)
        .expect("own blob")
        .to_vec();
    let unset_payload = fmu_state::unframe(&guid, M::STATE_VERSION, &unset_blob)
        .expect("own blob before initialization")
        .to_vec();
    let other_payload = fmu_state::unframe(&other_guid, O::STATE_VERSION, &other_blob)
        .expect("the other FMU's own blob")
        .to_vec();
    let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
    let length_at = 14 + guid.len();
    let header = |at: usize, bytes: &[u8]| with_header(&blob, at, bytes);
    type Case = (String, Vec<u8>, &'static [&'static str]);
    let mut cases: Vec<Case> = Vec::new();
    for v in [0u16, 2, 3, 0x100, u16::MAX] {
        if v != fmu_state::FORMAT_VERSION {
            cases.push((
                format!("frame format version {v} (valid CRC)"),
                header(8, &v.to_le_bytes()),
                &["format version"],
            ));
        }
    }
    for v in [
        0u16,
        M::STATE_VERSION.wrapping_sub(1),
        M::STATE_VERSION.wrapping_add(1),
        u16::MAX,
    ] {
        if v != M::STATE_VERSION {
            cases.push((
                format!(
                    "model state version {v} (this FMU: {}, valid CRC)",
                    M::STATE_VERSION
                ),
                fmu_state::frame(&guid, v, &payload),
                &["model state version"],
            ));
        }
    }
    let real = payload.len() as u64;
    for v in [
        u64::MAX,
        i64::MAX as u64,
        1 << 63,
        1 << 32,
        fmu_state::MAX_PAYLOAD,
        fmu_state::MAX_PAYLOAD + 1,
        real + 1,
        real - 1,
        0,
    ] {
        cases.push((
            format!("payload length field {v} (valid CRC)"),
            header(length_at, &v.to_le_bytes()),
            &["payload length"],
        ));
    }
    for v in [
        0u16,
        1,
        guid.len() as u16 - 1,
        guid.len() as u16 + 1,
        u16::MAX,
    ] {
        cases.push((
            format!("GUID length field {v} (valid CRC)"),
            header(12, &v.to_le_bytes()),
            &[],
        ));
    }
    cases.push((
        format!(
            "a payload of MAX_PAYLOAD + 1 = {} bytes (valid CRC)",
            fmu_state::MAX_PAYLOAD + 1
        ),
        frame(&vec![0u8; fmu_state::MAX_PAYLOAD as usize + 1]),
        &["payload length"],
    ));
    cases.push((
        format!("a {} state blob", O::MODEL_IDENTIFIER),
        other_blob.clone(),
        &["GUID"],
    ));
    cases.push((
        format!("a {} payload in this FMU's frame", O::MODEL_IDENTIFIER),
        frame(&other_payload),
        &[],
    ));
    cases.push((
        format!(
            "this FMU's payload under the GUID of {}",
            O::MODEL_IDENTIFIER
        ),
        fmu_state::frame(&other_guid, M::STATE_VERSION, &payload),
        &["GUID"],
    ));
    use core_field::*;
    let edit = |base: &[u8], edits: &[(usize, u8)]| {
        let mut p = base.to_vec();
        for &(at, v) in edits {
            p[at] = v;
        }
        frame(&p)
    };
    let code = |m: fmi2::state_machine::MachineState| m.code();
    use fmi2::state_machine::MachineState as MS;
    for (what, bytes) in [
        (
            "Instantiated with the clock running",
            edit(&payload, &[(MACHINE, code(MS::Instantiated))]),
        ),
        (
            "InitializationMode with the clock running",
            edit(&payload, &[(MACHINE, code(MS::InitializationMode))]),
        ),
        (
            "StepComplete with fmi2Terminated = true",
            edit(&payload, &[(TERMINATED, 1)]),
        ),
        (
            "StepFailed with fmi2Terminated = false",
            edit(&payload, &[(MACHINE, code(MS::StepFailed))]),
        ),
        (
            "the Error state",
            edit(&payload, &[(MACHINE, code(MS::Error))]),
        ),
        (
            "StepComplete without model data",
            edit(&unset_payload, &[(MACHINE, code(MS::StepComplete))]),
        ),
        (
            "Instantiated with fmi2Terminated = true",
            edit(&unset_payload, &[(TERMINATED, 1)]),
        ),
        (
            "Terminated without model data, with fmi2Terminated = true",
            edit(
                &unset_payload,
                &[(MACHINE, code(MS::Terminated)), (TERMINATED, 1)],
            ),
        ),
    ] {
        cases.push((format!("{what} (valid CRC)"), bytes, &[]));
    }
    let mut rng = Rng::new(0x2545_F491_4F6C_DD1D);
    for i in 0..300 {
        let len = match i % 3 {
            0 => payload.len(),
            1 => (rng.next_u64() % (2 * payload.len() as u64 + 1)) as usize,
            _ => (rng.next_u64() % 64) as usize,
        };
        let random: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        cases.push((
            format!("random payload {i} of {len} bytes (valid CRC)"),
            frame(&random),
            &[],
        ));
    }
    for i in 0..50 {
        let len = (rng.next_u64() % 512) as usize;
        let mut random: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        if i % 2 == 0 {
            let mut b = fmu_state::MAGIC.to_vec();
            b.append(&mut random);
            random = b;
        }
        cases.push((
            format!("{} unframed random bytes", random.len()),
            random,
            &[],
        ));
    }
    for len in sample_positions(blob.len(), 1024) {
        cases.push((
            format!("truncated to {len} of {} bytes", blob.len()),
            blob[..len].to_vec(),
            &[],
        ));
    }
    for (i, byte) in sample_positions(blob.len(), 1024).into_iter().enumerate() {
        let mut b = blob.clone();
        b[byte] ^= 1 << (i % 8);
        cases.push((format!("bit {} of byte {byte} flipped", i % 8), b, &[]));
    }

    let mut target = good.0;
    for (what, bytes, needles) in &cases {
        refuse_blob(&s, what, needles, bytes, &mut target);
    }
    // Into a NULL pointer: a refused blob creates no state.
    let mut fresh: FmuState = null_mut();
    let truncated = &blob[..blob.len() - 1];
    refuse_blob(
        &s,
        "a refused blob into a NULL state",
        &[],
        truncated,
        &mut fresh,
    );

    // The states before initialization are valid.
    for (what, bytes) in [
        ("a state serialized in Instantiated", &unset_blob),
        (
            "a state serialized in Terminated right after instantiation",
            &never_initialized_blob,
        ),
    ] {
        let mut state: FmuState = null_mut();
        ok(&s, what, || deserialize_into(&s, bytes, &mut state));
        ok(&s, "fmi2FreeFMUstate", || free_state(&s, &mut state));
    }

    ok(&s, "fmi2SetFMUstate after the hostile blobs", || {
        s.set_state(good)
    });
    assert_eq!(fmu_time(&s).to_bits(), good_time.to_bits());
    let again = run(&s, &iface, 0, 25, 20, h);
    assert_same(
        &iface,
        "the continuation after the hostile blobs",
        &continuation,
        &again,
    );
    ok(&s, "fmi2FreeFMUstate", || s.free_state(good));
    ok(&other, "fmi2FreeFMUstate", || {
        other.free_state(other_handle)
    });
}

/// FMU states taken before `fmi2ExitInitializationMode` (after initial
/// outputs were computed and a parameter changed since) and in Terminated
/// right after `fmi2Reset` survive serialization: restored through a blob
/// they initialize exactly like an instance that was never snapshotted.
/// The parameter changed is the first fixed Integer parameter with at most
/// four values (it may change the layout of the model's internal state).
pub fn fmu_state_before_initialization<M: Model>(library: &Path) {
    let lib = load(library);
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 100;
    let parameter = M::VARIABLES.iter().find(|v| {
        v.causality == Causality::Parameter
            && v.variability == Variability::Fixed
            && v.var_type() == VarType::Integer
            && matches!((v.min, v.max), (Some(lo), Some(hi)) if hi > lo && hi - lo <= 3.0)
    });
    let changed = |s: &Slave| {
        if let Some(p) = parameter {
            let x = get_integer1(s, p.value_reference);
            let y = if (x as f64) < p.max.unwrap() {
                x + 1
            } else {
                x - 1
            };
            ok(s, &format!("{} = {y}", p.name), || {
                s.set_integer(&[p.value_reference], &[y])
            });
        }
    };
    let reference = {
        let s = instance::<M>(&lib, "reference");
        changed(&s);
        initialize(&s);
        run(&s, &iface, 0, 0, n, h)
    };
    assert_nontrivial(&iface, &reference);

    let s = instance::<M>(&lib, "before-initialization");
    let through_blob = |what: &str| {
        let handle = take_state(&s);
        let blob = serialize(&s, handle);
        let mut restored: FmuState = null_mut();
        ok(&s, &format!("fmi2DeSerializeFMUstate of {what}"), || {
            deserialize_into(&s, &blob, &mut restored)
        });
        ok(&s, &format!("fmi2SetFMUstate({what})"), || {
            s.set_state(StateHandle(restored))
        });
        assert_same_bytes::<M>(
            &format!("{what}: serialize(deserialize(blob))"),
            &blob,
            &serialize(&s, StateHandle(restored)),
        );
        ok(&s, "fmi2FreeFMUstate", || s.free_state(handle));
        ok(&s, "fmi2FreeFMUstate", || free_state(&s, &mut restored));
    };
    // Terminated right after fmi2Reset: nothing was initialized.
    ok(&s, "fmi2Terminate right after instantiation", || {
        terminate(&s)
    });
    through_blob("a Terminated state that was never initialized");
    ok(&s, "fmi2Reset", || s.reset());
    // Initial outputs computed with the start values, then a parameter changed.
    let _ = observe(&s, &iface);
    changed(&s);
    through_blob("a state in Instantiated");
    ok(&s, "fmi2SetupExperiment", || setup(&s, 0.0, None));
    ok(&s, "fmi2EnterInitializationMode", || enter_init(&s));
    let _ = observe(&s, &iface);
    through_blob("a state in InitializationMode");
    ok(&s, "fmi2ExitInitializationMode", || exit_init(&s));
    let rows = run(&s, &iface, 0, 0, n, h);
    assert_same(
        &iface,
        "a run initialized from states restored through blobs",
        &reference,
        &rows,
    );
}
