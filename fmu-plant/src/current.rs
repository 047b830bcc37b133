//! Ocean current (after Fossen 2011 §8.3): first-order Gauss-Markov
//! speed around a per-code mean, and a random-walk direction. It acts on the
//! hull through the relative velocity.

use crate::rng::Pcg64;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Parameters of the current model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurrentSettings {
    /// Initial direction the current flows towards, from north, clockwise, rad.
    pub direction: f64,
    /// Correlation time of the speed fluctuation (1/mu), s.
    pub time_constant: f64,
    /// Stationary standard deviation of the speed fluctuation, as a fraction of the mean.
    pub speed_variation: f64,
    /// Random-walk intensity of the direction, rad/sqrt(s).
    pub direction_diffusion: f64,
    /// Time constant with which the mean follows a sea-state change, s.
    pub transition_time: f64,
}

impl Default for CurrentSettings {
    fn default() -> Self {
        CurrentSettings {
            direction: 60f64.to_radians(),
            time_constant: 60.0,
            speed_variation: 0.2,
            direction_diffusion: 0.005,
            transition_time: 5.0,
        }
    }
}

/// The coefficients of one [`Current::advance`] of `dt` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurrentStep {
    /// 1 - exp(-dt / transition_time).
    pub blend: f64,
    /// exp(-dt / time_constant).
    pub decay: f64,
    /// sqrt(1 - decay^2).
    pub innovation: f64,
    /// sqrt(dt).
    pub sqrt_dt: f64,
}

impl CurrentStep {
    pub fn new(settings: &CurrentSettings, dt: f64) -> CurrentStep {
        let decay = libm::exp(-dt / settings.time_constant);
        CurrentStep {
            blend: 1.0 - libm::exp(-dt / settings.transition_time),
            decay,
            innovation: (1.0 - decay * decay).sqrt(),
            sqrt_dt: dt.sqrt(),
        }
    }
}

/// The running current.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Current {
    /// Mean speed currently in force (smoothed towards the code's), m/s.
    pub mean: f64,
    /// Gauss-Markov fluctuation around the mean, m/s.
    pub fluctuation: f64,
    /// Direction the current flows towards, rad.
    pub direction: f64,
}

impl Current {
    /// Start at the mean for `mean_speed` with a stationary fluctuation.
    pub fn new(settings: &CurrentSettings, mean_speed: f64, rng: &mut Pcg64) -> Current {
        Current {
            mean: mean_speed,
            fluctuation: settings.speed_variation * mean_speed * rng.normal(),
            direction: settings.direction,
        }
    }

    /// Current speed, never negative, m/s.
    #[inline]
    pub fn speed(&self) -> f64 {
        (self.mean + self.fluctuation).max(0.0)
    }

    /// Advance by `dt` (exact Ornstein-Uhlenbeck update); draws two normals.
    #[inline]
    pub fn advance(
        &mut self,
        settings: &CurrentSettings,
        mean_target: f64,
        dt: f64,
        rng: &mut Pcg64,
    ) {
        self.advance_by(settings, &CurrentStep::new(settings, dt), mean_target, rng)
    }

    /// [`Current::advance`] with the step's coefficients computed once
    /// ([`CurrentStep::new`]): no `exp` or `sqrt` per step. Bit-identical.
    #[inline]
    pub fn advance_by(
        &mut self,
        settings: &CurrentSettings,
        step: &CurrentStep,
        mean_target: f64,
        rng: &mut Pcg64,
    ) {
        let (n_speed, n_direction) = (rng.normal(), rng.normal());
        self.mean += (mean_target - self.mean) * step.blend;
        let decay = step.decay;
        let std = settings.speed_variation * self.mean;
        self.fluctuation = self.fluctuation * decay + std * step.innovation * n_speed;
        self.direction += settings.direction_diffusion * step.sqrt_dt * n_direction;
        if self.direction.abs() > 1e3 {
            self.direction = self.direction.rem_euclid(std::f64::consts::TAU);
        }
    }

    /// Current velocity in the body frame (u_c, v_c) for heading `psi`, m/s.
    #[inline]
    pub fn body_velocity(&self, psi: f64) -> (f64, f64) {
        let (s, c) = libm::sincos(self.direction - psi);
        let speed = self.speed();
        (speed * c, speed * s)
    }
}

/// Mean, fluctuation and direction; the settings are parameters.
impl Persist for Current {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.mean);
        w.f64(self.fluctuation);
        w.f64(self.direction);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.mean = r.finite_f64("current mean")?;
        self.fluctuation = r.finite_f64("current fluctuation")?;
        self.direction = r.finite_f64("current direction")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved, with_nan_at};

    #[test]
    fn save_load_round_trip_continues_bit_identically() {
        let settings = CurrentSettings::default();
        let mut rng = Pcg64::from_seed(4);
        let mut a = Current::new(&settings, 0.3, &mut rng);
        for _ in 0..100 {
            a.advance(&settings, 0.5, 0.01, &mut rng);
        }
        let bytes = saved(&a);
        let mut b = Current::new(&settings, 0.0, &mut Pcg64::from_seed(0));
        load(&mut b, &bytes).unwrap();
        assert_eq!(a, b);
        let mut rng_b = rng;
        for _ in 0..100 {
            a.advance(&settings, 0.5, 0.01, &mut rng);
            b.advance(&settings, 0.5, 0.01, &mut rng_b);
            assert_eq!(a.speed().to_bits(), b.speed().to_bits());
        }
        every_truncation_is_refused(&b, &bytes);
        for field in 0..3 {
            assert!(load(&mut b.clone(), &with_nan_at(&bytes, 8 * field)).is_err());
        }
    }

    #[test]
    fn speed_fluctuates_around_the_mean() {
        let settings = CurrentSettings::default();
        let mut rng = Pcg64::from_seed(5);
        let mut c = Current::new(&settings, 0.3, &mut rng);
        let n = 200_000;
        let mut sum = 0.0;
        let mut sum2 = 0.0;
        for _ in 0..n {
            c.advance(&settings, 0.3, 0.1, &mut rng);
            sum += c.fluctuation;
            sum2 += c.fluctuation * c.fluctuation;
        }
        let mean = sum / n as f64;
        let std = (sum2 / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 0.02, "{mean}");
        assert!((std - 0.06).abs() < 0.01, "{std}");
    }

    #[test]
    fn body_velocity_follows_the_heading() {
        let c = Current {
            mean: 1.0,
            fluctuation: 0.0,
            direction: std::f64::consts::FRAC_PI_2, // flowing east
        };
        let (u, v) = c.body_velocity(0.0); // heading north: current from port to starboard
        assert!(u.abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
    }
}
