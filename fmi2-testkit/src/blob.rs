//! Editing serialized FMU states: the conformance checks and the fuzzer forge
//! hostile blobs from real ones with these.

/// Offsets in the core part of the payload (see `Instance::serialize_snapshot`).
pub mod core_field {
    pub const MACHINE: usize = 0;
    pub const START: usize = 1;
    pub const HAS_STOP: usize = 9;
    pub const STOP: usize = 10;
    pub const ELAPSED: usize = 18;
    pub const TERMINATED: usize = 26;
    pub const FIRST_VARIABLE: usize = 27;
}

/// Recompute the CRC of a blob after editing its header.
pub fn recrc(mut blob: Vec<u8>) -> Vec<u8> {
    let n = blob.len() - 4;
    let crc = crc32fast::hash(&blob[..n]);
    blob[n..].copy_from_slice(&crc.to_le_bytes());
    blob
}

/// A copy of `base` with `bytes` written at `at`.
pub fn edited(base: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
    let mut b = base.to_vec();
    b[at..at + bytes.len()].copy_from_slice(bytes);
    b
}

/// A copy of the framed `blob` with `bytes` written at `at` of its header
/// and a valid CRC.
pub fn with_header(blob: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
    recrc(edited(blob, at, bytes))
}

/// The payload of a frame, located through its own GUID length field.
pub fn payload_of(blob: &[u8]) -> Option<&[u8]> {
    if blob.len() < 26 {
        return None;
    }
    let start = 22 + u16::from_le_bytes([blob[12], blob[13]]) as usize;
    (start <= blob.len() - 4).then(|| &blob[start..blob.len() - 4])
}
