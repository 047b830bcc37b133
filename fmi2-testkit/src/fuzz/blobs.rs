//! Blobs for `fmi2DeSerializeFMUstate`: real, truncated, flipped, forged and foreign.

use super::*;

impl<'l, M: Model> Fuzzer<'l, M> {
    pub(super) fn gen_blob(&mut self) -> BlobArg {
        let (base, snap) = {
            let (b, s) = &self.pool[self.rng.index(self.pool.len())];
            (Rc::clone(b), s.clone())
        };
        let guid = self.guid.clone();
        let payload = fmu_state::unframe(&guid, M::STATE_VERSION, &base)
            .expect("pool blobs are valid")
            .to_vec();
        let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
        let bad = |bytes: Vec<u8>, what: String| BlobArg {
            size: bytes.len(),
            bytes,
            null: false,
            valid: None,
            what,
        };
        let len = base.len();
        match self.rng.below(100) {
            0..=29 => BlobArg {
                bytes: base.to_vec(),
                size: len,
                null: false,
                valid: Some(snap),
                what: "a valid blob".into(),
            },
            30..=37 => {
                // Core-field edits: another machine state and terminated
                // flag. Reachable combinations must be accepted (this
                // reaches StepFailed, which no call can), the others refused:
                // a blob with a model state (initialized) can be in
                // StepComplete (not terminated), StepFailed (terminated) or
                // Terminated; one without (never initialized, clock at 0) in
                // Instantiated, InitializationMode or Terminated, not
                // terminated.
                let code = self.rng.pick(&[1u8, 2, 4, 8, 16]);
                let terminated = self.rng.chance(50);
                let machine = MachineState::from_code(code).expect("valid code");
                let reachable = match machine {
                    MachineState::Instantiated | MachineState::InitializationMode => {
                        !snap.initialized && !terminated
                    }
                    MachineState::StepComplete => snap.initialized && !terminated,
                    MachineState::StepFailed => snap.initialized && terminated,
                    _ => snap.initialized || !terminated,
                };
                let mut p = payload;
                p[core_field::MACHINE] = code;
                p[core_field::TERMINATED] = terminated as u8;
                let bytes = frame(&p);
                let valid = reachable.then(|| Snap {
                    machine,
                    terminated,
                    blob: Some(Rc::new(bytes.clone())),
                    ..snap
                });
                BlobArg {
                    size: bytes.len(),
                    bytes,
                    null: false,
                    valid,
                    what: format!(
                        "a {} blob ({}) edited to machine state {}, terminated {terminated} ({})",
                        snap.machine.name(),
                        if snap.initialized {
                            "initialized"
                        } else {
                            "never initialized"
                        },
                        machine.name(),
                        if reachable {
                            "reachable"
                        } else {
                            "unreachable"
                        }
                    ),
                }
            }
            38..=47 => {
                let random = self.rng.index(len);
                let cut = self
                    .rng
                    .pick(&[0, 1, 8, 25, 26, len / 2, len - 1, len - 4, random]);
                bad(
                    base[..cut].to_vec(),
                    format!("truncated to {cut} of {len} bytes"),
                )
            }
            48..=57 => {
                let at = self.rng.index(len);
                let bit = self.rng.below(8);
                let mut b = base.to_vec();
                b[at] ^= 1 << bit;
                bad(b, format!("bit {bit} of byte {at} of {len} flipped"))
            }
            58..=62 => {
                // a burst of at most 32 bits: CRC-32 detects every one
                let width = 1 + self.rng.index(4);
                let at = self.rng.index(len - width + 1);
                let mut b = base.to_vec();
                b[at] ^= 0x80 | self.rng.next_u64() as u8;
                for x in &mut b[at + 1..at + width] {
                    *x ^= self.rng.next_u64() as u8;
                }
                bad(b, format!("{width}-byte burst at {at} of {len}"))
            }
            63..=67 => {
                let extra = 1 + self.rng.index(16);
                let mut b = base.to_vec();
                b.extend((0..extra).map(|_| self.rng.next_u64() as u8));
                bad(b, format!("{extra} bytes appended"))
            }
            68..=72 if !self.cfg.foreign_blobs.is_empty() => {
                let i = self.rng.index(self.cfg.foreign_blobs.len());
                let foreign = self.cfg.foreign_blobs[i].clone();
                if self.rng.chance(50) {
                    bad(foreign, "another FMU's blob".into())
                } else {
                    // the other FMU's payload in a frame with this FMU's GUID
                    let their = payload_of(&foreign).unwrap_or(&foreign).to_vec();
                    bad(
                        frame(&their),
                        "another FMU's payload in this FMU's frame".into(),
                    )
                }
            }
            68..=87 => self.forged(&base, &payload),
            88..=92 => {
                let n = self.rng.index(2 * payload.len() + 1);
                let random: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
                bad(
                    frame(&random),
                    format!("random payload of {n} bytes, valid CRC"),
                )
            }
            93..=96 => {
                let n = self.rng.index(256);
                let mut junk: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
                if self.rng.chance(50) {
                    let mut b = fmu_state::MAGIC.to_vec();
                    b.append(&mut junk);
                    junk = b;
                }
                bad(junk, format!("{n} junk bytes"))
            }
            _ => {
                let (size, null) = match self.rng.below(3) {
                    0 => (0, true),
                    1 => (len, true),
                    _ => (self.rng.pick(&ABSURD_SIZES), false),
                };
                BlobArg {
                    bytes: base[..16].to_vec(),
                    size,
                    null,
                    valid: None,
                    what: format!(
                        "{} with size {size}",
                        if null { "NULL" } else { "a 16-byte buffer" }
                    ),
                }
            }
        }
    }

    /// Frames with a valid checksum but a field that must be refused.
    pub(super) fn forged(&mut self, base: &[u8], payload: &[u8]) -> BlobArg {
        let guid = self.guid.clone();
        let frame = |p: &[u8]| fmu_state::frame(&guid, M::STATE_VERSION, p);
        let length_at = 14 + guid.len();
        let edit_header = |at: usize, bytes: &[u8]| {
            let mut b = base.to_vec();
            b[at..at + bytes.len()].copy_from_slice(bytes);
            recrc(b)
        };
        let edit_payload = |at: usize, bytes: &[u8]| {
            let mut p = payload.to_vec();
            p[at..at + bytes.len()].copy_from_slice(bytes);
            frame(&p)
        };
        let (bytes, what): (Vec<u8>, String) = match self.rng.below(16) {
            0 => {
                let v = self.rng.pick(&[0u16, 2, 0x100, u16::MAX]);
                (
                    edit_header(8, &v.to_le_bytes()),
                    format!("frame format version {v}"),
                )
            }
            1 => {
                let v = self.rng.pick(&[
                    0u16,
                    M::STATE_VERSION.wrapping_sub(1),
                    M::STATE_VERSION.wrapping_add(1),
                    u16::MAX,
                ]);
                (
                    fmu_state::frame(&guid, v, payload),
                    format!("model state version {v} (this FMU: {})", M::STATE_VERSION),
                )
            }
            2 => {
                let real = payload.len() as u64;
                let v = self.rng.pick(&[
                    u64::MAX,
                    u64::MAX / 2,
                    1 << 63,
                    fmu_state::MAX_PAYLOAD + 1,
                    real + 1,
                    real.wrapping_sub(1),
                    0,
                ]);
                (
                    edit_header(length_at, &v.to_le_bytes()),
                    format!("payload length field {v}"),
                )
            }
            3 => {
                let v = self.rng.pick(&[0u16, 1, u16::MAX, guid.len() as u16 + 1]);
                (
                    edit_header(12, &v.to_le_bytes()),
                    format!("GUID length field {v}"),
                )
            }
            4 => (edit_header(0, b"FMI2STAX"), "wrong magic".into()),
            5 => {
                let cut = 1 + self.rng.index(8.min(payload.len()));
                (
                    frame(&payload[..payload.len() - cut]),
                    format!("payload {cut} bytes short"),
                )
            }
            6 => {
                let mut p = payload.to_vec();
                let extra = 1 + self.rng.index(8);
                p.extend((0..extra).map(|_| self.rng.next_u64() as u8));
                (frame(&p), format!("payload {extra} bytes long"))
            }
            7 => {
                let code = self.rng.pick(&[0u8, 3, 5, 32, 64, 128, 255]);
                (
                    edit_payload(core_field::MACHINE, &[code]),
                    format!("machine state code {code}"),
                )
            }
            8 => {
                let x = self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
                (
                    edit_payload(core_field::START, &x.to_le_bytes()),
                    format!("start time {x}"),
                )
            }
            9 => (
                edit_payload(core_field::HAS_STOP, &[2]),
                "stop-time flag 2".into(),
            ),
            10 => (
                edit_payload(core_field::TERMINATED, &[2 + self.rng.below(254) as u8]),
                "terminated flag > 1".into(),
            ),
            11 => {
                let mut p = payload.to_vec();
                p[core_field::HAS_STOP] = 1;
                let start = f64::from_le_bytes(
                    p[core_field::START..core_field::START + 8]
                        .try_into()
                        .unwrap(),
                );
                let stop = if self.rng.chance(50) {
                    f64::NAN
                } else {
                    start - start.abs().max(1.0)
                };
                p[core_field::STOP..core_field::STOP + 8].copy_from_slice(&stop.to_le_bytes());
                (
                    frame(&p),
                    format!("stop time {stop} with start time {start}"),
                )
            }
            12 => (
                edit_payload(
                    core_field::ELAPSED,
                    &self.rng.pick(&[u64::MAX, MAX_ELAPSED_NS + 1]).to_le_bytes(),
                ),
                "elapsed time beyond the largest FMU time".into(),
            ),
            13 => {
                let mut other = guid.clone().into_bytes();
                other[1] = if other[1] == b'0' { b'1' } else { b'0' };
                (
                    fmu_state::frame(
                        std::str::from_utf8(&other).unwrap(),
                        M::STATE_VERSION,
                        payload,
                    ),
                    "another GUID of the same length".into(),
                )
            }
            14 => match M::VARIABLES.iter().find(|v| v.is_settable()) {
                Some(v) if v.var_type() == VarType::Real => (
                    edit_payload(core_field::FIRST_VARIABLE, &f64::NAN.to_le_bytes()),
                    format!("{} = NaN", v.name),
                ),
                _ => (
                    edit_payload(core_field::MACHINE, &[0]),
                    "machine state code 0".into(),
                ),
            },
            _ => {
                let n = payload.len();
                let random: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
                (
                    frame(&random),
                    format!("random payload of the right length ({n} bytes)"),
                )
            }
        };
        BlobArg {
            size: bytes.len(),
            bytes,
            null: false,
            valid: None,
            what: format!("{what} (valid CRC)"),
        }
    }
}
