//! The instance's one seeded random-number generator.
//!
//! PCG64 (XSL-RR 128/64, O'Neill 2014): 128-bit state, explicit so that the
//! FMU state can serialize it field by field and a restored instance
//! reproduces its future exactly. Distributions come from `rand_distr`
//! (Ziggurat normal), which keeps no state of its own.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};
use rand_core::RngCore;
use rand_distr::{Distribution, StandardNormal};

const MULTIPLIER: u128 = 0x2360_ed05_1fc6_5da4_4385_df64_9fcc_f645;
const DEFAULT_STREAM: u128 = 0x5851_f42d_4c95_7f2d_1405_7b7e_f767_814f;

/// PCG64 with a fixed stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg64 {
    state: u128,
    increment: u128,
}

impl Pcg64 {
    /// The generator for an FMU `seed` parameter. Different seeds give
    /// unrelated sequences (the seed is mixed through one PCG step).
    pub fn from_seed(seed: i32) -> Pcg64 {
        Pcg64::stream(seed, 0)
    }

    /// Independent stream `stream` of the generator for `seed`: each
    /// disturbance draws from its own stream, so changing how often one of
    /// them is sampled (e.g. the sensor, once per communication step) never
    /// changes the others' realisations.
    pub fn stream(seed: i32, stream: u32) -> Pcg64 {
        let increment = ((DEFAULT_STREAM ^ ((stream as u128) << 64)) << 1) | 1;
        let mut rng = Pcg64 {
            state: 0,
            increment,
        };
        rng.step();
        rng.state = rng
            .state
            .wrapping_add(seed as u32 as u128 ^ 0x9e37_79b9_7f4a_7c15);
        rng.step();
        rng
    }

    #[inline]
    fn step(&mut self) {
        self.state = self
            .state
            .wrapping_mul(MULTIPLIER)
            .wrapping_add(self.increment);
    }

    /// A standard normal sample.
    #[inline]
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(self)
    }

    /// A uniform sample in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The raw 128-bit state and increment; a restored stream continues the sequence.
impl Persist for Pcg64 {
    fn save(&self, w: &mut StateWriter) {
        w.u128(self.state);
        w.u128(self.increment);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let state = r.u128("rng state")?;
        let increment = r.u128("rng increment")?;
        if increment & 1 != 1 {
            return Err(StateError::new("rng increment must be odd"));
        }
        *self = Pcg64 { state, increment };
        Ok(())
    }
}

impl RngCore for Pcg64 {
    #[inline]
    fn next_u32(&mut self) -> u32 {
        self.next_u64() as u32
    }

    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.step();
        let rotation = (self.state >> 122) as u32;
        let folded = ((self.state >> 64) as u64) ^ (self.state as u64);
        folded.rotate_right(rotation)
    }

    fn fill_bytes(&mut self, dest: &mut [u8]) {
        for chunk in dest.chunks_mut(8) {
            let bytes = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved};

    #[test]
    fn same_seed_same_sequence_different_seed_different() {
        let mut a = Pcg64::from_seed(7);
        let mut b = Pcg64::from_seed(7);
        let mut c = Pcg64::from_seed(8);
        let xs: Vec<u64> = (0..100).map(|_| a.next_u64()).collect();
        let ys: Vec<u64> = (0..100).map(|_| b.next_u64()).collect();
        let zs: Vec<u64> = (0..100).map(|_| c.next_u64()).collect();
        assert_eq!(xs, ys);
        assert_ne!(xs, zs);
        let mut d = Pcg64::stream(7, 1);
        let ws: Vec<u64> = (0..100).map(|_| d.next_u64()).collect();
        assert_ne!(xs, ws);
    }

    #[test]
    fn save_load_round_trip_continues_the_sequence() {
        let mut a = Pcg64::stream(1, 2);
        a.next_u64();
        let bytes = saved(&a);
        let mut b = Pcg64::from_seed(9);
        load(&mut b, &bytes).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.next_u64(), b.next_u64());
        every_truncation_is_refused(&b, &bytes);
        let mut even = bytes.clone();
        even[16] &= !1; // the increment's lowest bit
        let error = load(&mut b, &even).unwrap_err();
        assert!(error.0.contains("odd"), "{error}");
    }

    #[test]
    fn normal_samples_have_unit_variance() {
        let mut rng = Pcg64::from_seed(3);
        let n = 200_000;
        let samples: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
        let u = (0..n).map(|_| rng.uniform()).fold(0.0f64, f64::max);
        assert!(u < 1.0);
    }
}
