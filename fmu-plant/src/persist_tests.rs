//! Helpers for the components' save/load round-trip tests.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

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
