//! Fractional-order ADRC (paper §3.3, Eq. 20-24): the NLSEF of ADRC replaced
//! by K_fp e1 + K_fi D^-lambda e1 + K_fd D^mu e2, on the same ESO, with the
//! same TD-acceleration feed-forward as ADRC. Units as in [`crate::adrc`].
//!
//! Its advantage over ADRC comes from the stiffer feedback on the
//! same ESO; the fractional orders change little.
//!
//! The rate error is shaped before D^mu: linear up to `rate_band`, growing
//! as `rate_band (|e2| / rate_band)^rate_exponent` beyond (the superlinear
//! rate term of ADRC's NLSEF, Eq. 17, 1 < alpha2). Small signals see the
//! paper's linear law exactly; large rate errors get more damping. Without
//! it, a wave group at sea state 5 that drives the rudder into its +-25 deg
//! limit turns the stiff linear law into a relay behind the 30 deg/s rate
//! limit, and the loop locks into a +-20 deg oscillation at the wave period.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

use crate::eso::Eso;
use crate::fractional::{FractionalMethod, FractionalOperator};
use crate::td::TrackingDifferentiator;

/// FOADRC tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoadrcParams {
    /// TD acceleration limit r, deg/s^2.
    pub td_acceleration: f64,
    pub kfp: f64,
    pub kfi: f64,
    pub kfd: f64,
    /// Order of the fractional integral D^-lambda.
    pub lambda: f64,
    /// Order of the fractional derivative D^mu.
    pub mu: f64,
    /// Grunwald-Letnikov memory L, samples.
    pub memory: usize,
    pub method: FractionalMethod,
    pub feed_forward: bool,
    /// Rate error up to which the D^mu term is linear, deg/s.
    pub rate_band: f64,
    /// Exponent of the rate error beyond `rate_band` (1: linear throughout).
    pub rate_exponent: f64,
}

impl FoadrcParams {
    /// Measured defaults: r = 0.6 deg/s^2, Kfp = 6/b0,
    /// Kfi = 0.5/b0 (lambda 0.5), Kfd = 2.5/b0 (mu 0.3), L = 1000; the rate
    /// error linear up to 1 deg/s (at sea state 4 it stays inside), squared
    /// beyond.
    pub fn defaults(b0: f64) -> FoadrcParams {
        FoadrcParams {
            td_acceleration: 0.6,
            kfp: 6.0 / b0,
            kfi: 0.5 / b0,
            kfd: 2.5 / b0,
            lambda: 0.5,
            mu: 0.3,
            memory: 1000,
            method: FractionalMethod::GrunwaldLetnikov,
            feed_forward: true,
            rate_band: 1.0,
            rate_exponent: 2.0,
        }
    }
}

/// `e` inside `band`, `band (|e| / band)^exponent` (sign kept) beyond:
/// continuous at the band, the identity inside it bit for bit.
#[inline]
pub fn shape_rate_error(e: f64, band: f64, exponent: f64) -> f64 {
    if e.abs() <= band {
        e
    } else {
        band * libm::pow(e.abs() / band, exponent) * e.signum()
    }
}

/// FOADRC state: TD and the two fractional operators (memory allocated here).
#[derive(Clone, Debug, PartialEq)]
pub struct Foadrc {
    pub td: TrackingDifferentiator,
    pub integral: FractionalOperator,
    pub derivative: FractionalOperator,
}

impl Foadrc {
    pub fn new(p: &FoadrcParams, heading_deg: f64, h: f64) -> Foadrc {
        Foadrc {
            td: TrackingDifferentiator::new(heading_deg),
            integral: FractionalOperator::new(p.method, -p.lambda, p.memory, h),
            derivative: FractionalOperator::new(p.method, p.mu, p.memory, h),
        }
    }

    /// One sample: rudder command (deg) towards `target_deg` given the ESO.
    #[inline]
    pub fn command(
        &mut self,
        p: &FoadrcParams,
        target_deg: f64,
        eso: &Eso,
        b0: f64,
        h: f64,
    ) -> f64 {
        self.td.update(target_deg, p.td_acceleration, h);
        let e1 = self.td.v1 - eso.z1;
        let e2 = self.td.v2 - eso.z2;
        let e2 = shape_rate_error(e2, p.rate_band, p.rate_exponent);
        let u0 = p.kfp * e1 + p.kfi * self.integral.update(e1) + p.kfd * self.derivative.update(e2);
        let feed_forward = if p.feed_forward {
            self.td.acceleration
        } else {
            0.0
        };
        u0 + (feed_forward - eso.z3 - eso.known) / b0
    }
}

/// The TD, then the fractional integral's and derivative's memories.
impl Persist for Foadrc {
    fn save(&self, w: &mut StateWriter) {
        self.td.save(w);
        self.integral.save(w);
        self.derivative.save(w);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.td.load(r)?;
        self.integral.load(r)?;
        self.derivative.load(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        let p = FoadrcParams {
            memory: 20,
            ..FoadrcParams::defaults(0.3)
        };
        let mut a = Foadrc::new(&p, 5.0, 0.01);
        for k in 0..30 {
            a.integral.update(k as f64);
            a.derivative.update(-(k as f64));
        }
        round_trips_and_refuses(&a, &Foadrc::new(&p, 0.0, 0.01), 3);
    }

    #[test]
    fn the_rate_shaping_is_linear_inside_the_band_and_superlinear_beyond() {
        for e in [-1.0, -0.3, 0.0, 0.7, 1.0] {
            assert_eq!(shape_rate_error(e, 1.0, 2.0), e);
        }
        assert_eq!(shape_rate_error(3.0, 1.0, 2.0), 9.0);
        assert_eq!(shape_rate_error(-2.0, 0.5, 2.0), -8.0);
        assert_eq!(shape_rate_error(5.0, 1.0, 1.0), 5.0);
        // Continuous at the band edge.
        let (inside, outside) = (
            shape_rate_error(1.0, 1.0, 2.5),
            shape_rate_error(1.0 + 1e-9, 1.0, 2.5),
        );
        assert!((outside - inside).abs() < 1e-8);
    }
}
