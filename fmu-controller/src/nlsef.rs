//! Nonlinear state error feedback (paper Eq. 17):
//! `u0 = k1 fal(e1, alpha1, eps) + k2 fal(e2, alpha2, eps)` with
//! `e1 = v1 - z1`, `e2 = v2 - z2` and `0 < alpha1 < 1 < alpha2`. The paper
//! writes fal(e, ...) twice; it means e1 and e2.

use crate::eso::fal;

/// NLSEF gains (heading loop in degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nlsef {
    pub k1: f64,
    pub k2: f64,
    pub alpha1: f64,
    pub alpha2: f64,
    pub epsilon: f64,
}

impl Nlsef {
    /// u0 for the tracking errors e1 (deg) and e2 (deg/s).
    #[inline]
    pub fn feedback(&self, e1: f64, e2: f64) -> f64 {
        self.k1 * fal(e1, self.alpha1, self.epsilon) + self.k2 * fal(e2, self.alpha2, self.epsilon)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feedback_uses_e1_and_e2_with_their_own_exponents() {
        let n = Nlsef {
            k1: 2.0,
            k2: 3.0,
            alpha1: 0.75,
            alpha2: 1.5,
            epsilon: 0.1,
        };
        let expected = 2.0 * libm::pow(4f64, 0.75) - 3.0 * libm::pow(9f64, 1.5);
        assert!((n.feedback(4.0, -9.0) - expected).abs() < 1e-12);
        assert_eq!(n.feedback(0.0, 0.0), 0.0);
    }
}
