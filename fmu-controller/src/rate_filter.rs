//! Second-order state-variable filter that turns the (noisy) measured heading
//! into a smooth heading and heading rate for the PID's derivative term.
//!
//! x1' = x2, x2' = wn^2 (u - x1) - 2 zeta wn x2, discretized exactly (zero-order
//! hold), so the filter is stable and step-size independent at any sample period.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Exact ZOH discretization of the filter for one sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateFilter {
    phi: [[f64; 2]; 2],
    gamma: [f64; 2],
    x: [f64; 2],
}

/// Most squarings [`expm3`] makes (a norm of 2^1000 is far beyond any filter).
const MAX_SQUARINGS: f64 = 1000.0;

/// Largest `wn h` and `2 zeta wn h` the filter accepts: beyond, the
/// discretization means nothing (the filter settles within a sample anyway).
pub const MAX_SAMPLED_RATE: f64 = 1e6;

/// e^(M t) for a 3x3 matrix by scaling and squaring with a Taylor series.
fn expm3(m: [[f64; 3]; 3], t: f64) -> [[f64; 3]; 3] {
    let norm = m.iter().flatten().map(|x| x.abs()).sum::<f64>() * t.abs();
    // Bounded, so that no norm (even an infinite one) overflows the count;
    // the controller refuses such parameters at initialization.
    let squarings = libm::log2(norm.max(1.0)).ceil().min(MAX_SQUARINGS) as i32 + 4;
    let scale = t / 2f64.powi(squarings);
    let a = m.map(|row| row.map(|x| x * scale));
    let mul = |x: &[[f64; 3]; 3], y: &[[f64; 3]; 3]| {
        let mut out = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                out[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        out
    };
    let mut result = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut term = result;
    for k in 1..=18 {
        term = mul(&term, &a).map(|row| row.map(|x| x / k as f64));
        for i in 0..3 {
            for j in 0..3 {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        result = mul(&result, &result);
    }
    result
}

impl RateFilter {
    /// Filter with natural frequency `wn` (rad/s) and damping `zeta`, sampled every `h` s.
    pub fn new(wn: f64, zeta: f64, h: f64) -> RateFilter {
        let m = [
            [0.0, 1.0, 0.0],
            [-wn * wn, -2.0 * zeta * wn, wn * wn],
            [0.0, 0.0, 0.0],
        ];
        let e = expm3(m, h);
        RateFilter {
            phi: [[e[0][0], e[0][1]], [e[1][0], e[1][1]]],
            gamma: [e[0][2], e[1][2]],
            x: [0.0, 0.0],
        }
    }

    /// Start at rest on `value`.
    pub fn reset(&mut self, value: f64) {
        self.x = [value, 0.0];
    }

    /// Feed one sample; returns (filtered value, filtered rate).
    #[inline]
    pub fn update(&mut self, u: f64) -> (f64, f64) {
        let [x1, x2] = self.x;
        self.x = [
            self.phi[0][0] * x1 + self.phi[0][1] * x2 + self.gamma[0] * u,
            self.phi[1][0] * x1 + self.phi[1][1] * x2 + self.gamma[1] * u,
        ];
        (self.x[0], self.x[1])
    }
}

/// The filter state; the discretisation follows from the parameters.
impl Persist for RateFilter {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.x[0]);
        w.f64(self.x[1]);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.x = [
            r.finite_f64("rate filter x1")?,
            r.finite_f64("rate filter x2")?,
        ];
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_continues_and_refusals() {
        let mut a = RateFilter::new(15.0, 0.7, 0.01);
        for k in 0..50 {
            a.update(0.01 * k as f64);
        }
        let fresh = RateFilter::new(15.0, 0.7, 0.01);
        round_trips_and_refuses(&a, &fresh, 2);
        let mut b = fresh;
        fmi2_testkit::persist::load(&mut b, &fmi2_testkit::persist::saved(&a)).unwrap();
        for k in 0..50 {
            assert_eq!(a.update(k as f64), b.update(k as f64));
        }
    }

    #[test]
    fn tracks_a_ramp_with_its_slope() {
        let h = 0.01;
        let mut f = RateFilter::new(15.0, 0.7, h);
        f.reset(0.0);
        let mut out = (0.0, 0.0);
        for k in 0..2000 {
            out = f.update(0.3 * k as f64 * h);
        }
        // A sampled ramp is a staircase: its sawtooth part leaves a small
        // periodic offset at the sample instants (0.2 % here).
        assert!((out.1 - 0.3).abs() < 0.003, "rate {}", out.1);
    }

    #[test]
    fn unit_step_settles_on_the_step_for_any_sample_period() {
        for h in [0.001, 0.01, 0.05] {
            let mut f = RateFilter::new(15.0, 0.7, h);
            f.reset(0.0);
            let mut out = (0.0, 0.0);
            for _ in 0..(5.0 / h) as usize {
                out = f.update(1.0);
            }
            assert!(
                (out.0 - 1.0).abs() < 1e-9 && out.1.abs() < 1e-9,
                "h {h}: {out:?}"
            );
        }
    }
}
