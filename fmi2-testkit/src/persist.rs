//! Round trips of a model's FMU state, in process: a component's
//! [`Persist`] save and load (each component's unit tests), and a whole
//! model's serialized frame (an old state version is refused).

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};
use fmi2::{Instance, Logger, Model, Status};

/// What `component` saves.
pub fn saved(component: &impl Persist) -> Vec<u8> {
    let mut w = StateWriter::new();
    component.save(&mut w);
    w.into_bytes()
}

/// Load `bytes` into `component`, requiring every byte to be read.
pub fn load(component: &mut impl Persist, bytes: &[u8]) -> Result<(), StateError> {
    let mut r = StateReader::new(bytes);
    component.load(&mut r)?;
    r.finish()
}

/// Every strict prefix of `bytes` is refused by a copy of `fresh`.
pub fn every_truncation_is_refused<T: Persist + Clone>(fresh: &T, bytes: &[u8]) {
    for len in 0..bytes.len() {
        assert!(
            load(&mut fresh.clone(), &bytes[..len]).is_err(),
            "truncated to {len} of {} bytes",
            bytes.len()
        );
    }
}

/// `bytes` with the f64 at byte `offset` replaced by NaN.
pub fn with_nan_at(bytes: &[u8], offset: usize) -> Vec<u8> {
    let mut bad = bytes.to_vec();
    bad[offset..offset + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    bad
}

/// `component` saves and loads into `fresh` as an equal value; every
/// truncation is refused, and so is a NaN in each of its `floats` leading
/// f64 fields.
pub fn round_trips_and_refuses<T>(component: &T, fresh: &T, floats: usize)
where
    T: Persist + Clone + PartialEq + std::fmt::Debug,
{
    let bytes = saved(component);
    let mut restored = fresh.clone();
    load(&mut restored, &bytes).unwrap();
    assert_eq!(&restored, component);
    every_truncation_is_refused(fresh, &bytes);
    for field in 0..floats {
        let bad = with_nan_at(&bytes, 8 * field);
        assert!(
            load(&mut fresh.clone(), &bad).is_err(),
            "NaN in field {field}"
        );
    }
}

/// A blob of `M` after one step, framed again with the previous model state
/// version, is refused by the frame with `message` and by
/// `fmi2DeSerializeFMUstate` with `fmi2Error`; the current blob is accepted.
pub fn previous_state_version_is_refused<M: Model>(message: &str) {
    let mut instance = Instance::<M>::instantiate(Some(M::GUID), 1, None, Logger::silent())
        .expect("instantiate with the model's own GUID");
    assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    assert_eq!(instance.exit_initialization_mode(), Status::Ok);
    assert_eq!(instance.do_step(0.0, 0.01), Status::Ok);
    let handle = instance.get_fmu_state(0).unwrap();
    let size = instance.serialized_size(handle).unwrap();
    let mut blob = vec![0; size];
    assert_eq!(instance.serialize(handle, &mut blob), Status::Ok);
    assert!(instance.deserialize(&blob, 0).is_ok());
    let version = M::STATE_VERSION;
    let payload = fmi2::fmu_state::unframe(M::GUID, version, &blob).unwrap();
    let old = fmi2::fmu_state::frame(M::GUID, version - 1, payload);
    let error = fmi2::fmu_state::unframe(M::GUID, version, &old).unwrap_err();
    assert_eq!(error.0, message);
    assert_eq!(instance.deserialize(&old, 0), Err(Status::Error));
}
