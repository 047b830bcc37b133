//! Nonlinear state error feedback (paper Eq. 17):
//! `u0 = k1 fal(e1, alpha1, eps) + k2 fal(e2, alpha2, eps)` with
//! `e1 = v1 - z1`, `e2 = v2 - z2` and `0 < alpha1 < 1 < alpha2`. The paper
//! writes fal(e, ...) twice; it means e1 and e2.

use crate::eso::{fal_prepared, linear_zone_divisor};
use crate::prepared::Prepared;

/// NLSEF gains (heading loop in degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nlsef {
    pub k1: f64,
    pub k2: f64,
    pub alpha1: f64,
    pub alpha2: f64,
    pub epsilon: f64,
    /// fal's linear-zone divisors for (alpha1, eps) and (alpha2, eps).
    pub linear_zone: [Prepared<2>; 2],
}

impl Nlsef {
    pub fn new(k1: f64, k2: f64, alpha1: f64, alpha2: f64, epsilon: f64) -> Nlsef {
        let mut nlsef = Nlsef {
            k1,
            k2,
            alpha1,
            alpha2,
            epsilon,
            linear_zone: [Prepared::default(); 2],
        };
        nlsef.prepare();
        nlsef
    }

    /// Compute the linear-zone divisors for the current exponents and eps.
    pub fn prepare(&mut self) {
        self.linear_zone = [self.alpha1, self.alpha2]
            .map(|alpha| Prepared::new([self.epsilon, alpha], linear_zone_divisor));
    }

    /// u0 for the tracking errors e1 (deg) and e2 (deg/s).
    #[inline]
    pub fn feedback(&self, e1: f64, e2: f64) -> f64 {
        let [zone1, zone2] = &self.linear_zone;
        self.k1 * fal_prepared(e1, self.alpha1, self.epsilon, zone1)
            + self.k2 * fal_prepared(e2, self.alpha2, self.epsilon, zone2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feedback_uses_e1_and_e2_with_their_own_exponents() {
        let n = Nlsef::new(2.0, 3.0, 0.75, 1.5, 0.1);
        let expected = 2.0 * libm::pow(4f64, 0.75) - 3.0 * libm::pow(9f64, 1.5);
        assert!((n.feedback(4.0, -9.0) - expected).abs() < 1e-12);
        assert_eq!(n.feedback(0.0, 0.0), 0.0);
    }
}
