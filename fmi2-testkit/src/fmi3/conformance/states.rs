//! FMU states through FMI 3.0: get/set/free, serialization, hostile blobs,
//! and the blob format shared with the FMI 2.0 interface.

use super::*;
use crate::blob::{recrc, with_header};
use crate::conformance::sample_positions;
use crate::loader::Slave;
use crate::rng::Rng;

#[track_caller]
fn take(s: &Instance3) -> Handle3 {
    let (status, h) = s.get_state();
    assert_eq!(
        status,
        Status::Ok,
        "fmi3GetFMUState: {}",
        show(&s.take_log())
    );
    assert!(!h.0.is_null(), "fmi3GetFMUState returned NULL");
    h
}

#[track_caller]
fn blob_of(s: &Instance3, h: Handle3) -> Vec<u8> {
    s.serialize(h).unwrap_or_else(|e| {
        panic!(
            "fmi3SerializeFMUState: {}: {}",
            name3(e),
            show(&s.take_log())
        )
    })
}

/// A blob is refused by fmi3DeserializeFMUState with a line, and the
/// caller's state pointer is left as it was.
#[track_caller]
fn refuse_blob(s: &Instance3, what: &str, bytes: &[u8]) {
    let (api, c) = raw(s);
    let mut target: super::super::loader::State3 = 0x5A5A_0000usize as _;
    expect(
        s,
        what,
        Status::Error,
        "fmi3DeserializeFMUState",
        &[],
        || {
            // SAFETY: a buffer of bytes.len() bytes and a writable pointer.
            st(unsafe { (api.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut target) })
        },
    );
    assert_eq!(
        target as usize, 0x5A5A_0000,
        "{what}: a refused fmi3DeserializeFMUState changed the state pointer"
    );
}

/// State at t = 1 s, run to 2 s, restore, run again: bit-identical; the
/// same after serializing and deserializing into a fresh instance;
/// serialization is deterministic and round-trips byte for byte; freeing
/// sets the handle to NULL; another instance's handle, a freed and an
/// invented handle are refused; a blob serialized through the FMI 2.0
/// interface of the same binary is accepted by fmi3DeserializeFMUState and
/// continues identically, and a blob from fmi3SerializeFMUState is accepted
/// by fmi2DeSerializeFMUstate.
pub fn fmu_state_round_trip3<M: Model>(library: &Path) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let n = (1.0 / h).round() as u64;
    let s = initialized::<M>(&lib, "state");
    run(&s, &iface, 0, 0, n, h);
    let t1 = fmu_time(&s);
    let at_1 = take(&s);
    let first = run(&s, &iface, 0, n, n, h);
    assert_nontrivial(&iface, &first);
    ok(&s, "fmi3SetFMUState(t = 1)", || s.set_state(at_1));
    assert_eq!(
        fmu_time(&s).to_bits(),
        t1.to_bits(),
        "the time after fmi3SetFMUState"
    );
    let second = run(&s, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation after fmi3SetFMUState",
        &first,
        &second,
    );

    let blob = blob_of(&s, at_1);
    assert_eq!(
        blob_of(&s, at_1),
        blob,
        "serializing one state twice gave different bytes"
    );
    let fresh = initialized::<M>(&lib, "fresh");
    let (status, copy) = fresh.deserialize(&blob);
    assert_eq!(
        status,
        Status::Ok,
        "fmi3DeserializeFMUState of its own blob: {}",
        show(&fresh.take_log())
    );
    assert_eq!(
        blob_of(&fresh, copy),
        blob,
        "a deserialized state serializes to other bytes"
    );
    ok(&fresh, "fmi3SetFMUState(deserialized)", || {
        fresh.set_state(copy)
    });
    let third = run(&fresh, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "continuation in another instance after deserialization",
        &first,
        &third,
    );

    // Handles: another instance's, freed, invented.
    expect(
        &fresh,
        "fmi3SetFMUState with another instance's state",
        Status::Error,
        "fmi3SetFMUState",
        &[],
        || fresh.set_state(at_1),
    );
    let mut handle = copy.0;
    ok(&fresh, "fmi3FreeFMUState", || {
        // SAFETY: a writable pointer.
        st(unsafe { (fresh.api.free_fmu_state)(fresh.instance, &mut handle) })
    });
    assert!(
        handle.is_null(),
        "fmi3FreeFMUState did not set the handle to NULL"
    );
    expect(
        &fresh,
        "fmi3SetFMUState with a freed state",
        Status::Error,
        "fmi3SetFMUState",
        &[],
        || fresh.set_state(copy),
    );
    expect(
        &fresh,
        "fmi3SetFMUState with an invented handle",
        Status::Error,
        "fmi3SetFMUState",
        &[],
        || fresh.set_state(Handle3(0x1000usize as _)),
    );
    ok(&fresh, "fmi3FreeFMUState(NULL)", || {
        let mut none: super::super::loader::State3 = null_mut();
        // SAFETY: a writable pointer to NULL.
        st(unsafe { (fresh.api.free_fmu_state)(fresh.instance, &mut none) })
    });

    // The blob format is shared by both interfaces of the binary.
    let lib2 = crate::binary::load(library);
    let two = Slave::instantiate(&lib2, "fmi2", M::GUID, true)
        .unwrap_or_else(|log| panic!("fmi2Instantiate: {}", show(&log)));
    assert_eq!(two.initialize(), Status::Ok);
    run(&two, &iface, 0, 0, n, h);
    let (status, handle2) = two.get_state();
    assert_eq!(status, Status::Ok);
    let blob2 = two.serialize(handle2).expect("fmi2SerializeFMUstate");
    assert_eq!(
        blob2, blob,
        "the same state serialized through fmi2 and fmi3 differs"
    );
    let via2 = run(&two, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "the FMI 2.0 run vs the FMI 3.0 run of the same binary",
        &first,
        &via2,
    );
    let (status, from2) = fresh.deserialize(&blob2);
    assert_eq!(
        status,
        Status::Ok,
        "fmi3DeserializeFMUState of an fmi2 blob: {}",
        show(&fresh.take_log())
    );
    ok(&fresh, "fmi3SetFMUState(from the fmi2 blob)", || {
        fresh.set_state(from2)
    });
    let fourth = run(&fresh, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "FMI 3.0 continuation of an fmi2 blob",
        &first,
        &fourth,
    );
    let (status, from3) = two.deserialize(&blob);
    assert_eq!(
        status,
        Status::Ok,
        "fmi2DeSerializeFMUstate of an fmi3 blob: {}",
        show(&two.take_log())
    );
    assert_eq!(
        two.set_state(from3),
        Status::Ok,
        "{}",
        show(&two.take_log())
    );
    let fifth = run(&two, &iface, 0, n, n, h);
    assert_same(
        &iface,
        "FMI 2.0 continuation of an fmi3 blob",
        &first,
        &fifth,
    );
    assert_eq!(two.free_state(from3), Status::Ok);
    assert_eq!(two.free_state(handle2), Status::Ok);
    ok(&s, "fmi3FreeFMUState", || s.free_state(at_1));
}

/// Hostile blobs are refused by fmi3DeserializeFMUState with a line and
/// leave the caller's pointer untouched: every truncation and a bit flip in
/// every byte (sampled beyond 1 KiB, as the FMI 2.0 suite does), every
/// other frame format and model state version and a wrong magic with a
/// valid checksum, a wrong GUID length, the other FMU's blob, random junk.
/// Afterwards the instance restores its own state and continues
/// bit-identically to a run that never saw them.
pub fn hostile_state_blobs3<M: Model, O: Model>(library: &Path, other_library: &Path) {
    let lib = load3(library);
    let iface = Interface::<M>::new();
    let h = nominal::<M>();
    let s = initialized::<M>(&lib, "hostile");
    run(&s, &iface, 0, 0, 25, h);
    let good = take(&s);
    let blob = blob_of(&s, good);
    let continuation = run(&s, &iface, 0, 25, 20, h);

    for len in sample_positions(blob.len(), 1024) {
        refuse_blob(
            &s,
            &format!("blob truncated to {len} of {} bytes", blob.len()),
            &blob[..len],
        );
    }
    for byte in sample_positions(blob.len(), 1024) {
        let mut bad = blob.clone();
        bad[byte] ^= 1 << (byte % 8);
        refuse_blob(
            &s,
            &format!("bit {} of byte {byte} flipped", byte % 8),
            &bad,
        );
    }
    for version in [0u16, 2, 3, u16::MAX] {
        refuse_blob(
            &s,
            &format!("frame format version {version}"),
            &with_header(&blob, 8, &version.to_le_bytes()),
        );
    }
    for version in [
        M::STATE_VERSION.wrapping_sub(1),
        M::STATE_VERSION + 1,
        0,
        u16::MAX,
    ] {
        if version != M::STATE_VERSION {
            refuse_blob(
                &s,
                &format!("model state version {version}"),
                &with_header(&blob, 10, &version.to_le_bytes()),
            );
        }
    }
    refuse_blob(&s, "wrong magic", &with_header(&blob, 0, b"FMI3STAT"));
    refuse_blob(
        &s,
        "GUID length + 1",
        &with_header(&blob, 12, &((M::GUID.len() + 1) as u16).to_le_bytes()),
    );
    let mut longer = blob.clone();
    longer.splice(blob.len() - 4..blob.len() - 4, [0u8; 8]);
    refuse_blob(&s, "8 bytes appended to the payload", &recrc(longer));
    let mut rng = Rng::new(0x3B10_B000);
    for k in 0..32 {
        let len = (rng.next_u64() % (2 * blob.len() as u64)) as usize;
        let junk: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        refuse_blob(&s, &format!("random junk {k} ({len} bytes)"), &junk);
    }
    refuse_blob(&s, "an empty blob", &[]);
    // The other FMU's blob, from its own FMI 3.0 interface.
    let other_lib = load3(other_library);
    let other = initialized::<O>(&other_lib, "other");
    run(&other, &Interface::<O>::new(), 0, 0, 10, nominal::<O>());
    let other_handle = take(&other);
    let other_blob = blob_of(&other, other_handle);
    refuse_blob(&s, &format!("a {} blob", O::MODEL_IDENTIFIER), &other_blob);
    expect(
        &s,
        &format!("fmi3SetFMUState with a {} state", O::MODEL_IDENTIFIER),
        Status::Error,
        "fmi3SetFMUState",
        &[],
        || s.set_state(Handle3(other_handle.0)),
    );
    ok(&other, "fmi3FreeFMUState", || {
        other.free_state(other_handle)
    });

    ok(&s, "fmi3SetFMUState(own)", || s.set_state(good));
    let again = run(&s, &iface, 0, 25, 20, h);
    assert_same(
        &iface,
        "the continuation after the hostile blobs",
        &continuation,
        &again,
    );
    ok(&s, "fmi3FreeFMUState", || s.free_state(good));
}
