//! Values of fixed parameters computed once, when the parameters are
//! derived at initialization, instead of in every sample: `exp(-h / T)` of
//! a lag, `delta^(1 - alpha)` of fal's linear zone (Eq. 19). Each keeps the
//! bits of the inputs it was computed from and is used only while they are
//! unchanged, so a stale value can never be read and the result is the
//! same bit for bit as computing it in place.

/// `f(inputs)` computed once for `inputs`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prepared<const N: usize> {
    inputs: [u64; N],
    value: f64,
}

impl<const N: usize> Default for Prepared<N> {
    /// Nothing prepared: every [`get`](Self::get) computes (NaN bits match no input).
    fn default() -> Self {
        Prepared {
            inputs: [f64::NAN.to_bits() ^ 1; N],
            value: f64::NAN,
        }
    }
}

impl<const N: usize> Prepared<N> {
    /// `f(inputs)`, kept for `inputs`.
    pub fn new(inputs: [f64; N], f: impl Fn([f64; N]) -> f64) -> Self {
        Prepared {
            inputs: inputs.map(f64::to_bits),
            value: f(inputs),
        }
    }

    /// `f(inputs)`: the kept value when `inputs` are those it was computed
    /// from (bit for bit), else computed now.
    #[inline]
    pub fn get(&self, inputs: [f64; N], f: impl Fn([f64; N]) -> f64) -> f64 {
        if inputs.map(f64::to_bits) == self.inputs {
            self.value
        } else {
            f(inputs)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decay([h, t]: [f64; 2]) -> f64 {
        libm::exp(-h / t)
    }

    #[test]
    fn gives_the_computed_bits_and_recomputes_for_other_inputs() {
        let kept = Prepared::new([0.01, 0.1], decay);
        assert_eq!(
            kept.get([0.01, 0.1], decay).to_bits(),
            decay([0.01, 0.1]).to_bits()
        );
        assert_eq!(kept.get([0.02, 0.1], decay), decay([0.02, 0.1]));
        // -0.0 == 0.0 numerically, but the bits differ: recomputed.
        let signed = Prepared::new([1.0, 0.0], decay);
        assert_eq!(signed.get([1.0, -0.0], decay), decay([1.0, -0.0]));
        let nothing = Prepared::<2>::default();
        assert_eq!(nothing.get([0.01, 0.1], decay), decay([0.01, 0.1]));
        assert!(nothing.get([f64::NAN, 1.0], decay).is_nan());
    }
}
