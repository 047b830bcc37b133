//! Serialized FMU state: explicit little-endian fields inside a checked frame.
//!
//! Frame layout (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `FMI2STAT` |
//! | 2 | frame format version ([`FORMAT_VERSION`]) |
//! | 2 | model state version (`Model::STATE_VERSION`) |
//! | 2 | GUID length n |
//! | n | GUID (UTF-8) |
//! | 8 | payload length p |
//! | p | payload: core fields, then model fields |
//! | 4 | CRC-32 (IEEE) of everything before it |
//!
//! A blob is accepted only if every field checks out and the payload is
//! consumed exactly; nothing is read outside the given slice.

use std::fmt;

/// Magic bytes at the start of every serialized state.
pub const MAGIC: &[u8; 8] = b"FMI2STAT";
/// Version of the frame layout above.
pub const FORMAT_VERSION: u16 = 1;
/// Largest accepted payload (a sanity bound against absurd length fields).
pub const MAX_PAYLOAD: u64 = 64 << 20;

/// Why a state blob was rejected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateError(pub String);

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl StateError {
    pub fn new(message: impl Into<String>) -> StateError {
        StateError(message.into())
    }
}

/// Appends typed fields to a payload.
#[derive(Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> StateWriter {
        StateWriter::default()
    }

    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn bool(&mut self, v: bool) {
        self.bytes.push(v as u8);
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u128(&mut self, v: u128) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Bit-exact: NaN payloads and signed zeros survive.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// A length-prefixed run of f64.
    pub fn f64_slice(&mut self, values: &[f64]) {
        self.u64(values.len() as u64);
        for &v in values {
            self.f64(v);
        }
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

/// Reads typed fields from a payload, never past its end.
pub struct StateReader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(bytes: &'a [u8]) -> StateReader<'a> {
        StateReader { bytes, position: 0 }
    }

    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], StateError> {
        let end = self
            .position
            .checked_add(N)
            .filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let mut out = [0u8; N];
                out.copy_from_slice(&self.bytes[self.position..end]);
                self.position = end;
                Ok(out)
            }
            None => Err(StateError(format!(
                "payload ends before field '{what}' (offset {}, length {})",
                self.position,
                self.bytes.len()
            ))),
        }
    }

    pub fn u8(&mut self, what: &str) -> Result<u8, StateError> {
        Ok(self.take::<1>(what)?[0])
    }
    pub fn bool(&mut self, what: &str) -> Result<bool, StateError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(StateError(format!(
                "field '{what}' = {other} is not a boolean"
            ))),
        }
    }
    pub fn u32(&mut self, what: &str) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take(what)?))
    }
    pub fn i32(&mut self, what: &str) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.take(what)?))
    }
    pub fn u64(&mut self, what: &str) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take(what)?))
    }
    pub fn u128(&mut self, what: &str) -> Result<u128, StateError> {
        Ok(u128::from_le_bytes(self.take(what)?))
    }
    pub fn f64(&mut self, what: &str) -> Result<f64, StateError> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    /// A finite f64 (model states must never be NaN or infinite).
    pub fn finite_f64(&mut self, what: &str) -> Result<f64, StateError> {
        let v = self.f64(what)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(StateError(format!("field '{what}' = {v} is not finite")))
        }
    }
    /// Fill `out` from a length-prefixed run written by [`StateWriter::f64_slice`].
    pub fn f64_slice_into(&mut self, what: &str, out: &mut [f64]) -> Result<(), StateError> {
        let n = self.u64(what)?;
        if n != out.len() as u64 {
            return Err(StateError(format!(
                "field '{what}' has {n} elements, expected {}",
                out.len()
            )));
        }
        for slot in out.iter_mut() {
            *slot = self.finite_f64(what)?;
        }
        Ok(())
    }

    /// Error unless every byte was read.
    pub fn finish(&self) -> Result<(), StateError> {
        if self.position == self.bytes.len() {
            Ok(())
        } else {
            Err(StateError(format!(
                "{} unread bytes after the last field",
                self.bytes.len() - self.position
            )))
        }
    }
}

/// A component's part of the serialized FMU state, written and read beside
/// the component itself. A model saves its components in a fixed order and
/// loads them in the same order.
///
/// `load` reads into a component already built for the instance's
/// parameters (sizes such as a memory length come from them, not from the
/// blob), checks every field, and recomputes what is derived. On an error
/// the component may be partly overwritten: the core loads into a fresh
/// model and discards it, so a refused blob never reaches the instance.
pub trait Persist {
    fn save(&self, w: &mut StateWriter);
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError>;
}

/// Wrap a payload in the frame.
pub fn frame(guid: &str, model_version: u16, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(26 + guid.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&model_version.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u16).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Check a frame and return its payload.
pub fn unframe<'a>(guid: &str, model_version: u16, blob: &'a [u8]) -> Result<&'a [u8], StateError> {
    let mut r = StateReader::new(blob);
    if blob.len() < 26 {
        return Err(StateError(format!(
            "blob of {} bytes is shorter than the 26-byte frame",
            blob.len()
        )));
    }
    let magic: [u8; 8] = r.take("magic")?;
    if &magic != MAGIC {
        return Err(StateError::new(
            "bad magic: not a serialized FMU state of this exporter",
        ));
    }
    let crc_stored = u32::from_le_bytes(blob[blob.len() - 4..].try_into().expect("4 bytes"));
    let crc_actual = crc32fast::hash(&blob[..blob.len() - 4]);
    let format = u16::from_le_bytes(r.take("format version")?);
    if format != FORMAT_VERSION {
        return Err(StateError(format!(
            "frame format version {format} is not supported (this FMU reads version {FORMAT_VERSION})"
        )));
    }
    if crc_stored != crc_actual {
        return Err(StateError(format!(
            "checksum mismatch (stored {crc_stored:08x}, computed {crc_actual:08x}): blob is corrupted or truncated"
        )));
    }
    let version = u16::from_le_bytes(r.take("model state version")?);
    let guid_len = u16::from_le_bytes(r.take("GUID length")?) as usize;
    let guid_end = r
        .position
        .checked_add(guid_len)
        .filter(|&e| e <= blob.len() - 4);
    let Some(guid_end) = guid_end else {
        return Err(StateError::new("GUID length runs past the end of the blob"));
    };
    let blob_guid = &blob[r.position..guid_end];
    if blob_guid != guid.as_bytes() {
        return Err(StateError(format!(
            "state belongs to GUID {} but this FMU is {guid}",
            String::from_utf8_lossy(blob_guid)
        )));
    }
    if version != model_version {
        return Err(StateError(format!(
            "model state version {version} does not match this FMU's version {model_version}"
        )));
    }
    r.position = guid_end;
    let payload_len = r.u64("payload length")?;
    let remaining = (blob.len() - 4 - r.position) as u64;
    if payload_len > MAX_PAYLOAD || payload_len != remaining {
        return Err(StateError(format!(
            "payload length field {payload_len} does not match the {remaining} bytes present"
        )));
    }
    Ok(&blob[r.position..blob.len() - 4])
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: &str = "{00000000-0000-0000-0000-000000000001}";

    fn sample() -> Vec<u8> {
        let mut w = StateWriter::new();
        w.f64(1.5);
        w.u64(7);
        w.bool(true);
        frame(GUID, 3, &w.into_bytes())
    }

    #[test]
    fn round_trip() {
        let blob = sample();
        let payload = unframe(GUID, 3, &blob).unwrap();
        let mut r = StateReader::new(payload);
        assert_eq!(r.f64("a").unwrap(), 1.5);
        assert_eq!(r.u64("b").unwrap(), 7);
        assert!(r.bool("c").unwrap());
        r.finish().unwrap();
    }

    #[test]
    fn every_truncation_and_bit_flip_is_rejected() {
        let blob = sample();
        for len in 0..blob.len() {
            assert!(
                unframe(GUID, 3, &blob[..len]).is_err(),
                "truncated to {len}"
            );
        }
        for byte in 0..blob.len() {
            for bit in 0..8 {
                let mut bad = blob.clone();
                bad[byte] ^= 1 << bit;
                assert!(unframe(GUID, 3, &bad).is_err(), "flip {byte}:{bit}");
            }
        }
    }

    #[test]
    fn foreign_guid_and_versions_are_rejected() {
        let blob = sample();
        assert!(unframe("{other}", 3, &blob).unwrap_err().0.contains("GUID"));
        assert!(unframe(GUID, 4, &blob).unwrap_err().0.contains("version"));
    }

    #[test]
    fn reader_never_reads_past_the_end() {
        let mut r = StateReader::new(&[1, 2, 3]);
        assert!(r.u64("x").is_err());
        assert_eq!(r.u8("y").unwrap(), 1);
        assert!(r.finish().is_err());
        assert!(r.bool("z").is_err()); // 2 is not a boolean
    }
}
