//! Wave yaw moment, "paper" mode (*derived*: the paper does not give its
//! disturbance): Fossen's linear wave-response model
//! h(s) = K_w s / (s^2 + 2 lambda w0 s + w0^2) driven by white noise, scaled so
//! that RMS(N_w) = G_N * Hs.
//!
//! The filter runs in normalised form,
//! `x1' = x2, x2' = -w0^2 x1 - 2 lambda w0 x2 + sqrt(4 lambda w0) w(t)`,
//! whose stationary covariance is `P = diag(1/w0^2, 1)`; the moment is
//! `N_w = g x2` with `g = G_N Hs`. It is discretised exactly
//! (`x <- Phi x + L n` with `L L^T = P - Phi P Phi^T`), so its statistics do
//! not depend on the step size. A sea-state change moves only the gain g, smoothly
//! (first order, `transition_time`), never the filter state: no jump in N_w.

use crate::rng::Pcg64;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Parameters of the paper-mode wave model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperWaveSettings {
    /// w0, rad/s (dominant wave frequency).
    pub natural_frequency: f64,
    /// lambda, relative damping of the wave-response filter.
    pub damping: f64,
    /// G_N, N m of RMS yaw moment per metre of Hs (3.7 reproduces the paper's
    /// heading errors with the default hull).
    pub gain: f64,
    /// Time constant with which the intensity follows a sea-state change, s.
    pub transition_time: f64,
}

impl Default for PaperWaveSettings {
    fn default() -> Self {
        PaperWaveSettings {
            natural_frequency: 0.8,
            damping: 0.1,
            gain: 3.7,
            transition_time: 1.0,
        }
    }
}

/// Exact discretisation for one step size.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Discretisation {
    dt: f64,
    /// State transition matrix exp(A dt), row-major.
    phi: [[f64; 2]; 2],
    /// Lower Cholesky factor of the process-noise covariance, row-major.
    noise: [[f64; 2]; 2],
    /// 1 - exp(-dt / transition_time).
    gain_blend: f64,
}

/// The running wave-response filter.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperWave {
    settings: PaperWaveSettings,
    /// Normalised state (x1, x2); x2 has unit stationary variance.
    x: [f64; 2],
    /// Current gain g = G_N * Hs (smoothed), N m.
    gain: f64,
    disc: Discretisation,
}

impl PaperWave {
    /// Start in the stationary distribution at full intensity for `hs`, so
    /// the record is statistically stationary from the first step.
    pub fn new(settings: PaperWaveSettings, hs: f64, rng: &mut Pcg64) -> PaperWave {
        let w0 = settings.natural_frequency;
        let x = [rng.normal() / w0, rng.normal()];
        let mut wave = PaperWave {
            settings,
            x,
            gain: settings.gain * hs,
            disc: Discretisation {
                dt: f64::NAN,
                phi: [[1.0, 0.0], [0.0, 1.0]],
                noise: [[0.0; 2]; 2],
                gain_blend: 0.0,
            },
        };
        wave.discretise(0.01);
        wave
    }

    fn discretise(&mut self, dt: f64) {
        let w0 = self.settings.natural_frequency;
        let phi = transition_matrix(w0, self.settings.damping, dt);
        // Q = P - Phi P Phi^T with P = diag(1/w0^2, 1).
        let p11 = 1.0 / (w0 * w0);
        let q11 = p11 - (phi[0][0] * phi[0][0] * p11 + phi[0][1] * phi[0][1]);
        let q21 = -(phi[1][0] * phi[0][0] * p11 + phi[1][1] * phi[0][1]);
        let q22 = 1.0 - (phi[1][0] * phi[1][0] * p11 + phi[1][1] * phi[1][1]);
        // 2x2 Cholesky, guarded against rounding to a tiny negative pivot.
        let l11 = q11.max(0.0).sqrt();
        let l21 = if l11 > 0.0 { q21 / l11 } else { 0.0 };
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        self.disc = Discretisation {
            dt,
            phi,
            noise: [[l11, 0.0], [l21, l22]],
            gain_blend: 1.0 - libm::exp(-dt / self.settings.transition_time),
        };
    }

    /// Advance by `dt` towards the intensity of `hs`; returns the yaw moment, N m.
    /// Draws two normal samples.
    #[inline]
    pub fn advance(&mut self, dt: f64, hs: f64, rng: &mut Pcg64) -> f64 {
        if dt.to_bits() != self.disc.dt.to_bits() {
            self.discretise(dt);
        }
        let (n1, n2) = (rng.normal(), rng.normal());
        let d = &self.disc;
        let [x1, x2] = self.x;
        self.x = [
            d.phi[0][0] * x1 + d.phi[0][1] * x2 + d.noise[0][0] * n1,
            d.phi[1][0] * x1 + d.phi[1][1] * x2 + d.noise[1][0] * n1 + d.noise[1][1] * n2,
        ];
        let target = self.settings.gain * hs;
        self.gain += (target - self.gain) * d.gain_blend;
        self.yaw_moment()
    }

    /// N_w = g x2, N m.
    #[inline]
    pub fn yaw_moment(&self) -> f64 {
        self.gain * self.x[1]
    }

    /// A wave elevation consistent with the moment: (Hs/4) w0 x1, whose RMS
    /// is Hs/4 (so 4 sqrt(m0) = Hs), m.
    pub fn elevation(&self) -> f64 {
        let hs = self.gain / self.settings.gain.max(f64::MIN_POSITIVE);
        0.25 * hs * self.settings.natural_frequency * self.x[0]
    }
}

/// The filter state (x1, x2) and the smoothed gain; the settings are
/// parameters and the discretisation is derived (recomputed at the next step).
impl Persist for PaperWave {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.x[0]);
        w.f64(self.x[1]);
        w.f64(self.gain);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.x = [r.finite_f64("wave x1")?, r.finite_f64("wave x2")?];
        self.gain = r.finite_f64("wave gain")?;
        Ok(())
    }
}

/// exp(A h) for the wave filter's A = [[0, 1], [-w0^2, -2 lambda w0]], in
/// closed form: with sigma = -lambda w0 and S = A - sigma I, S^2 = delta I
/// (delta = w0^2 (lambda^2 - 1)), so exp(A h) = e^(sigma h) (c I + s S) with
/// (c, s) = (cos, sin / omega), (cosh, sinh / mu) or (1, h) as the filter is
/// under-, over- or critically damped.
fn transition_matrix(w0: f64, damping: f64, h: f64) -> [[f64; 2]; 2] {
    let sigma = -damping * w0;
    let delta = w0 * w0 * (damping * damping - 1.0);
    let (c, s) = if delta < 0.0 {
        let omega = (-delta).sqrt();
        let (sin, cos) = libm::sincos(omega * h);
        (cos, sin / omega)
    } else if delta > 0.0 {
        let mu = delta.sqrt();
        (libm::cosh(mu * h), libm::sinh(mu * h) / mu)
    } else {
        (1.0, h)
    };
    let scale = libm::exp(sigma * h);
    let lw = damping * w0;
    [
        [scale * (c + s * lw), scale * s],
        [-scale * s * w0 * w0, scale * (c - s * lw)],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved, with_nan_at};

    fn rms_moment(dt: f64, seconds: f64, seed: i32) -> f64 {
        let mut rng = Pcg64::from_seed(seed);
        let mut wave = PaperWave::new(PaperWaveSettings::default(), 1.0, &mut rng);
        let n = (seconds / dt) as usize;
        let sum: f64 = (0..n)
            .map(|_| wave.advance(dt, 1.0, &mut rng).powi(2))
            .sum();
        (sum / n as f64).sqrt()
    }

    #[test]
    fn save_load_round_trip_continues_bit_identically() {
        let settings = PaperWaveSettings::default();
        let mut rng = Pcg64::from_seed(2);
        let mut a = PaperWave::new(settings, 1.0, &mut rng);
        for _ in 0..100 {
            a.advance(0.01, 2.0, &mut rng);
        }
        let bytes = saved(&a);
        let mut b = PaperWave::new(settings, 0.0, &mut Pcg64::from_seed(0));
        load(&mut b, &bytes).unwrap();
        let mut rng_b = rng;
        for _ in 0..100 {
            let (ma, mb) = (
                a.advance(0.01, 2.0, &mut rng),
                b.advance(0.01, 2.0, &mut rng_b),
            );
            assert_eq!(ma.to_bits(), mb.to_bits());
        }
        assert_eq!(a, b);
        every_truncation_is_refused(&b, &bytes);
        for field in 0..3 {
            assert!(load(&mut b.clone(), &with_nan_at(&bytes, 8 * field)).is_err());
        }
    }

    #[test]
    fn rms_is_gain_times_hs_for_any_step() {
        for dt in [0.001, 0.01, 0.05] {
            // Many correlation times (1 / (lambda w0) = 12.5 s) over several seeds.
            let mean: f64 = (0..4).map(|s| rms_moment(dt, 4000.0, s)).sum::<f64>() / 4.0;
            assert!((mean - 3.7).abs() < 0.1, "dt {dt}: {mean}");
        }
    }

    #[test]
    fn intensity_change_moves_the_gain_not_the_state() {
        let mut rng = Pcg64::from_seed(1);
        let mut wave = PaperWave::new(PaperWaveSettings::default(), 0.1, &mut rng);
        for _ in 0..1000 {
            wave.advance(0.01, 0.1, &mut rng);
        }
        let before = wave.gain;
        wave.advance(0.01, 2.0, &mut rng);
        // The gain moves by one blend step only (1 % at dt = 0.01 s, 1 s).
        let blend = 1.0 - libm::exp(-0.01f64);
        assert!((wave.gain - (before + (3.7 * 2.0 - before) * blend)).abs() < 1e-12);
    }

    fn product(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
        let cell = |i: usize, j: usize| a[i][0] * b[0][j] + a[i][1] * b[1][j];
        [[cell(0, 0), cell(0, 1)], [cell(1, 0), cell(1, 1)]]
    }

    /// exp(A h) by scaling and squaring a Taylor series, for the closed form
    /// to be checked against.
    fn series_exponential(w0: f64, damping: f64, h: f64) -> [[f64; 2]; 2] {
        const SQUARINGS: i32 = 10;
        let scale = h / f64::from(1 << SQUARINGS);
        let a = [
            [0.0, scale],
            [-w0 * w0 * scale, -2.0 * damping * w0 * scale],
        ];
        let mut term = [[1.0, 0.0], [0.0, 1.0]];
        let mut sum = term;
        for k in 1..20 {
            term = product(term, a);
            for row in term.iter_mut() {
                for cell in row.iter_mut() {
                    *cell /= k as f64;
                }
            }
            for i in 0..2 {
                for j in 0..2 {
                    sum[i][j] += term[i][j];
                }
            }
        }
        for _ in 0..SQUARINGS {
            sum = product(sum, sum);
        }
        sum
    }

    #[test]
    fn closed_form_transition_matches_the_series_at_every_damping() {
        for damping in [0.0, 0.1, 0.7, 1.0, 1.5, 4.0] {
            for h in [0.001, 0.01, 0.5, 2.0] {
                let closed = transition_matrix(0.8, damping, h);
                let series = series_exponential(0.8, damping, h);
                for i in 0..2 {
                    for j in 0..2 {
                        let err = (closed[i][j] - series[i][j]).abs();
                        assert!(err < 1e-12, "lambda {damping}, h {h}, [{i}][{j}]: {err:e}");
                    }
                }
            }
        }
    }
}
