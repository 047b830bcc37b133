//! ADRC heading law (paper §3.2, Eq. 17-19): TD + (shared) ESO + NLSEF,
//! u = u0 + (v2_dot - z3) / b0.
//!
//! Units: heading in degrees, rudder in degrees, so b0 is (deg/s^2) per deg
//! (the paper states its parameters for degrees). The TD-acceleration
//! feed-forward v2_dot / b0 cancels the loop zero that otherwise gives 5-17 %
//! overshoot; it can be switched off to run the paper's plain
//! u = u0 - z3 / b0.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

use crate::eso::Eso;
use crate::nlsef::Nlsef;
use crate::td::TrackingDifferentiator;

/// ADRC tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdrcParams {
    /// TD acceleration limit r, deg/s^2.
    pub td_acceleration: f64,
    pub nlsef: Nlsef,
    /// Add the TD acceleration v2_dot / b0.
    pub feed_forward: bool,
}

/// Closed-loop bandwidth w_c of the default NLSEF, rad/s: a quarter of the
/// ESO's 4 rad/s, so the observer stays the faster loop.
pub const NLSEF_BANDWIDTH: f64 = 1.0;

impl AdrcParams {
    /// Measured defaults for b0 = `b0`: TD r = 0.27 deg/s^2 (the paper's
    /// 10 s response to 8 deg), the paper's exponents alpha 0.75 / 1.5 with
    /// eps = 3 deg, and bandwidth-parameterised gains (Gao 2003): in the
    /// linear zone of fal (Eq. 19) the tracking error obeys
    /// e'' + b0 k2' e' + b0 k1' e = 0 with k1' = k1 / eps^(1 - alpha1) and
    /// k2' = k2 eps^(alpha2 - 1); both poles at -w_c give
    /// k1 = w_c^2 eps^(1 - alpha1) / b0 and k2 = 2 w_c eps^(1 - alpha2) / b0.
    ///
    /// The earlier k1 = 0.02/b0, k2 = 1.2/b0 put one pole at -0.0073 rad/s:
    /// a residual error decayed with a 136 s time constant, and a law that
    /// took over a loop its TD had already finished left the offset for
    /// minutes (see the controller documentation, "Fusion outside Fig. 9").
    pub fn defaults(b0: f64) -> AdrcParams {
        let (alpha1, alpha2, epsilon) = (0.75, 1.5, 3.0_f64);
        let wc = NLSEF_BANDWIDTH;
        AdrcParams {
            td_acceleration: 0.27,
            nlsef: Nlsef::new(
                wc * wc * libm::pow(epsilon, 1.0 - alpha1) / b0,
                2.0 * wc * libm::pow(epsilon, 1.0 - alpha2) / b0,
                alpha1,
                alpha2,
                epsilon,
            ),
            feed_forward: true,
        }
    }
}

/// ADRC state: its own TD (the ESO is shared with FOADRC).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Adrc {
    pub td: TrackingDifferentiator,
}

impl Adrc {
    pub fn new(heading_deg: f64) -> Adrc {
        Adrc {
            td: TrackingDifferentiator::new(heading_deg),
        }
    }

    /// One sample: rudder command (deg) towards `target_deg` given the ESO.
    #[inline]
    pub fn command(&mut self, p: &AdrcParams, target_deg: f64, eso: &Eso, b0: f64, h: f64) -> f64 {
        self.td.update(target_deg, p.td_acceleration, h);
        let e1 = self.td.v1 - eso.z1;
        let e2 = self.td.v2 - eso.z2;
        let u0 = p.nlsef.feedback(e1, e2);
        let feed_forward = if p.feed_forward {
            self.td.acceleration
        } else {
            0.0
        };
        u0 + (feed_forward - eso.z3 - eso.known) / b0
    }
}

/// The TD (the NLSEF has no state).
impl Persist for Adrc {
    fn save(&self, w: &mut StateWriter) {
        self.td.save(w);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.td.load(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        round_trips_and_refuses(&Adrc::new(2.0), &Adrc::new(0.0), 3);
    }
}
