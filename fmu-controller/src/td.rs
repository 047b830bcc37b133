//! Tracking differentiator (paper Eq. 17-18): arranges the transient towards
//! the desired heading. v1 follows the reference, v2 is its derivative, and
//! the acceleration never exceeds r (time-optimal, Han 2009).
//!
//! The paper's `fst` (Eq. 18) and Han's `fhan` are the same function: fhan is
//! fst with `a` scaled by h (d = r h^2 in fhan, delta = r h in fst). The first
//! argument is `v1 - v` (not `v - v1`).

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// sign(x) with sign(0) = 0, as in Han's formulas.
#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The paper's fst(e, x2, r, h) (Eq. 18).
pub fn fst(e: f64, x2: f64, r: f64, h: f64) -> f64 {
    let d = r * h;
    let d0 = h * d;
    let y = e + h * x2;
    let a0 = (d * d + 8.0 * r * y.abs()).sqrt();
    let a = if y.abs() > d0 {
        x2 + 0.5 * (a0 - d) * sign(y)
    } else {
        x2 + y / h
    };
    if a.abs() > d {
        -r * sign(a)
    } else {
        -r * a / d
    }
}

/// Han's fhan(x1, x2, r, h0) (Han 2009, Eq. 20), branch-free form.
pub fn fhan(x1: f64, x2: f64, r: f64, h0: f64) -> f64 {
    let d = r * h0 * h0;
    let a0 = h0 * x2;
    let y = x1 + a0;
    let a1 = (d * (d + 8.0 * y.abs())).sqrt();
    let a2 = a0 + sign(y) * (a1 - d) / 2.0;
    let sy = (sign(y + d) - sign(y - d)) / 2.0;
    let a = (a0 + y - a2) * sy + a2;
    let sa = (sign(a + d) - sign(a - d)) / 2.0;
    -r * (a / d - sign(a)) * sa - r * sign(a)
}

/// The discrete tracking differentiator (Eq. 17, TD part).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingDifferentiator {
    /// v1: the arranged reference.
    pub v1: f64,
    /// v2: its derivative.
    pub v2: f64,
    /// dv2/dt of the last sample (feed-forward acceleration).
    pub acceleration: f64,
}

impl TrackingDifferentiator {
    /// Start at rest on `value`.
    pub fn new(value: f64) -> TrackingDifferentiator {
        TrackingDifferentiator {
            v1: value,
            v2: 0.0,
            acceleration: 0.0,
        }
    }

    /// Restart at rest on the observed heading z1 (tracking mode of a law
    /// that does not drive the vehicle). Not on its rate z2: a TD limited to
    /// r = 0.27 deg/s^2 and started at the 10-20 deg/s of a PID turn plans a
    /// stop hundreds of degrees later; at rest the law's rate feedback
    /// (e2 = -z2) stops the vehicle instead.
    #[inline]
    pub fn follow(&mut self, eso: &crate::eso::Eso) {
        self.v1 = eso.z1;
        self.v2 = 0.0;
        self.acceleration = 0.0;
    }

    /// One sample towards `target` with acceleration limit `r` and period `h`.
    #[inline]
    pub fn update(&mut self, target: f64, r: f64, h: f64) {
        let acceleration = fhan(self.v1 - target, self.v2, r, h);
        self.v1 += h * self.v2;
        self.v2 += h * acceleration;
        self.acceleration = acceleration;
    }
}

/// v1, v2 and the last acceleration.
impl Persist for TrackingDifferentiator {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.v1);
        w.f64(self.v2);
        w.f64(self.acceleration);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.v1 = r.finite_f64("TD v1")?;
        self.v2 = r.finite_f64("TD v2")?;
        self.acceleration = r.finite_f64("TD acceleration")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        let td = TrackingDifferentiator {
            v1: 1.5,
            v2: -0.3,
            acceleration: 0.2,
        };
        round_trips_and_refuses(&td, &TrackingDifferentiator::new(0.0), 3);
    }
    use crate::rng_for_tests::Lcg;

    #[test]
    fn fst_and_fhan_agree_on_random_inputs() {
        let mut rng = Lcg(12345);
        for _ in 0..100_000 {
            let e = rng.range(-50.0, 50.0);
            let x2 = rng.range(-10.0, 10.0);
            let r = rng.range(0.01, 20.0);
            let h = rng.range(0.001, 0.1);
            let (a, b) = (fst(e, x2, r, h), fhan(e, x2, r, h));
            assert!(
                (a - b).abs() <= 1e-12 * r.max(1.0),
                "{e} {x2} {r} {h}: {a} vs {b}"
            );
        }
    }

    fn settle_time(step: f64, r: f64) -> (f64, f64) {
        let h = 0.01;
        let mut td = TrackingDifferentiator::new(0.0);
        let mut t95 = f64::NAN;
        let mut peak: f64 = 0.0;
        for k in 1..=6000 {
            td.update(step, r, h);
            peak = peak.max(td.v1 / step);
            if t95.is_nan() && (td.v1 / step) >= 0.95 {
                t95 = k as f64 * h;
            }
        }
        assert!(
            (td.v1 - step).abs() < 1e-9 * step.abs() && td.v2.abs() < 1e-9,
            "{td:?}"
        );
        (t95, peak)
    }

    #[test]
    fn converges_for_positive_and_negative_steps() {
        for step in [30.0, -30.0, 8.0, -8.0, 300.0, -0.001] {
            let (_, peak) = settle_time(step, 5.0);
            // Discrete fhan may pass the target by a rounding-level sliver.
            assert!(peak <= 1.0 + 1e-5, "overshoot {peak} for {step}");
        }
    }

    #[test]
    fn thirty_degree_step_with_r_5_settles_in_4_to_5_s() {
        // Time-optimal: 2 sqrt(30 / 5) = 4.9 s to arrive; 95 % a little earlier.
        let (t95, _) = settle_time(30.0, 5.0);
        assert!((4.0..=5.0).contains(&t95), "{t95}");
    }
}
