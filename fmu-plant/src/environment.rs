//! The environment grid: waves and current advanced on a time grid of
//! their own and interpolated linearly in between, so a run's realisation
//! does not depend on the communication step.

use crate::current::{Current, CurrentSettings, CurrentStep};
use crate::plant::{current_model, wave_model};
use crate::rng::Pcg64;
use crate::spectral::SpectralSea;
use crate::waves::PaperWave;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// The disturbances at one instant of the environment grid.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvironmentSample {
    pub wave_sway_force: f64,
    pub wave_yaw_moment: f64,
    pub wave_elevation: f64,
    pub current_speed: f64,
    pub current_direction: f64,
}

impl EnvironmentSample {
    #[inline]
    pub(crate) fn lerp(&self, other: &EnvironmentSample, f: f64) -> EnvironmentSample {
        let mix = |a: f64, b: f64| a + (b - a) * f;
        EnvironmentSample {
            wave_sway_force: mix(self.wave_sway_force, other.wave_sway_force),
            wave_yaw_moment: mix(self.wave_yaw_moment, other.wave_yaw_moment),
            wave_elevation: mix(self.wave_elevation, other.wave_elevation),
            current_speed: mix(self.current_speed, other.current_speed),
            current_direction: mix(self.current_direction, other.current_direction),
        }
    }

    /// Current velocity in the body frame (u_c, v_c) for heading `psi`, m/s.
    #[inline]
    pub fn current_body_velocity(&self, psi: f64) -> (f64, f64) {
        let (s, c) = libm::sincos(self.current_direction - psi);
        (self.current_speed * c, self.current_speed * s)
    }

    /// [`Self::current_body_velocity`] from sin and cos of `current_direction - psi`.
    #[inline]
    pub(crate) fn current_body_velocity_trig(&self, (s, c): (f64, f64)) -> (f64, f64) {
        (self.current_speed * c, self.current_speed * s)
    }
}

/// RNG streams of one instance (see [`Pcg64::stream`]).
pub mod stream {
    pub const WAVES: u32 = 1;
    pub const CURRENT: u32 = 2;
    pub const SENSOR: u32 = 3;
}

/// Waves and current, advanced on a fixed time grid of their own (period
/// `environment_sample_period`) and interpolated linearly in between. The
/// grid, and each disturbance's own RNG stream, make the realisation the
/// same whatever the communication step: only where it is sampled changes.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub wave: PaperWave,
    /// The spectral sea (wave_model = 2 only; its components are allocated at initialization).
    pub spectral: Option<SpectralSea>,
    pub current: Current,
    pub wave_rng: Pcg64,
    pub current_rng: Pcg64,
    /// Grid period, ns.
    pub period_ns: u64,
    /// Grid index of `next`; `previous` is at index - 1.
    pub index: u64,
    pub previous: EnvironmentSample,
    pub next: EnvironmentSample,
    /// The current's coefficients for one grid period (derived from the settings).
    pub current_step: CurrentStep,
}

impl Environment {
    #[inline]
    pub(crate) fn time_of_next_ns(&self) -> u64 {
        self.index * self.period_ns
    }

    /// The disturbances at `time_ns` (inside [previous, next]).
    #[inline]
    pub(crate) fn at(&self, time_ns: f64) -> EnvironmentSample {
        let start = ((self.index - 1) * self.period_ns) as f64;
        let f = (time_ns - start) / self.period_ns as f64;
        self.previous.lerp(&self.next, f)
    }

    /// The disturbances from the present wave and current states, for the
    /// `wave_model` and `current_model` codes in force.
    pub(crate) fn sample(&self, wave_model: i32, current_model: i32) -> EnvironmentSample {
        let current = current_model == current_model::GAUSS_MARKOV;
        let (wave_sway_force, wave_yaw_moment, wave_elevation) = match (wave_model, &self.spectral)
        {
            (wave_model::PAPER, _) => (0.0, self.wave.yaw_moment(), self.wave.elevation()),
            (wave_model::SPECTRAL, Some(sea)) => {
                let load = sea.wave_load();
                (load.sway_force, load.yaw_moment, load.elevation)
            }
            _ => (0.0, 0.0, 0.0),
        };
        EnvironmentSample {
            wave_sway_force,
            wave_yaw_moment,
            wave_elevation,
            current_speed: if current { self.current.speed() } else { 0.0 },
            current_direction: self.current.direction,
        }
    }

    /// Move the grid one period on towards the code's `hs` and
    /// `mean_current`. Every disturbance always advances (and draws from its
    /// stream), so switching one off or changing the code never changes the
    /// others' realisations.
    pub(crate) fn advance(
        &mut self,
        hs: f64,
        mean_current: f64,
        current_settings: &CurrentSettings,
        wave_model: i32,
        current_model: i32,
    ) {
        let dt = self.period_ns as f64 * 1e-9;
        self.wave.advance(dt, hs, &mut self.wave_rng);
        if let Some(sea) = self.spectral.as_mut() {
            sea.set_significant_wave_height(hs);
            sea.sample((self.index * self.period_ns) as f64 * 1e-9, dt);
        }
        self.current.advance_by(
            current_settings,
            &self.current_step,
            mean_current,
            &mut self.current_rng,
        );
        self.previous = self.next;
        self.index += 1;
        self.next = self.sample(wave_model, current_model);
    }
}

impl Persist for EnvironmentSample {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.wave_sway_force);
        w.f64(self.wave_yaw_moment);
        w.f64(self.wave_elevation);
        w.f64(self.current_speed);
        w.f64(self.current_direction);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.wave_sway_force = r.finite_f64("environment wave sway force")?;
        self.wave_yaw_moment = r.finite_f64("environment wave yaw moment")?;
        self.wave_elevation = r.finite_f64("environment wave elevation")?;
        self.current_speed = r.finite_f64("environment current speed")?;
        self.current_direction = r.finite_f64("environment current direction")?;
        Ok(())
    }
}

/// Waves, current, their streams, the grid position and its two samples.
/// The grid period and whether a spectral sea exists follow from the
/// parameters: [`Persist::load`] refuses a state that disagrees with them.
impl Persist for Environment {
    fn save(&self, w: &mut StateWriter) {
        self.wave.save(w);
        self.current.save(w);
        self.wave_rng.save(w);
        self.current_rng.save(w);
        w.u64(self.period_ns);
        w.u64(self.index);
        self.previous.save(w);
        self.next.save(w);
        w.bool(self.spectral.is_some());
        if let Some(sea) = &self.spectral {
            sea.save(w);
        }
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.wave.load(r)?;
        self.current.load(r)?;
        self.wave_rng.load(r)?;
        self.current_rng.load(r)?;
        let period_ns = r.u64("environment period")?;
        if period_ns != self.period_ns {
            return Err(StateError(format!(
                "environment period {period_ns} ns in the state, {} ns configured",
                self.period_ns
            )));
        }
        let index = r.u64("environment index")?;
        if index == 0 || index > (1 << 62) / period_ns {
            return Err(StateError::new("environment grid is invalid"));
        }
        self.index = index;
        self.previous.load(r)?;
        self.next.load(r)?;
        let spectral = r.bool("spectral sea present")?;
        match (&mut self.spectral, spectral) {
            (Some(sea), true) => sea.load(r),
            (None, false) => Ok(()),
            (configured, _) => Err(StateError(format!(
                "the state {} a spectral sea, the parameters {}",
                if spectral { "holds" } else { "has no" },
                if configured.is_some() {
                    "ask for one"
                } else {
                    "do not"
                }
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved, with_nan_at};

    /// A plant `seconds` into a run with `wave_model`, and its environment.
    fn running(wave_model: i32, seconds: u64) -> Plant {
        let mut p = Plant::default();
        p.settings.wave_model = wave_model;
        p.settings.environment_sample_period = 0.02;
        p.inputs.sea_state = 4;
        p.initialize().unwrap();
        let step = 10_000_000;
        for k in 0..seconds * 100 {
            p.advance(k * step, step).unwrap();
        }
        p
    }

    #[test]
    fn save_load_round_trip_continues_bit_identically() {
        for model in [wave_model::PAPER, wave_model::SPECTRAL] {
            let a = running(model, 3);
            let bytes = saved(&a.environment);
            let mut b = a.environment.clone();
            for _ in 0..7 {
                b.advance(
                    1.0,
                    0.2,
                    &a.current_settings,
                    model,
                    current_model::GAUSS_MARKOV,
                );
            }
            assert_ne!(a.environment, b);
            load(&mut b, &bytes).unwrap();
            assert_eq!(a.environment, b);
            let mut a = a.environment;
            for _ in 0..100 {
                let settings = CurrentSettings::default();
                a.advance(1.2, 0.3, &settings, model, current_model::GAUSS_MARKOV);
                b.advance(1.2, 0.3, &settings, model, current_model::GAUSS_MARKOV);
                assert_eq!(a.next, b.next);
            }
        }
    }

    #[test]
    fn truncated_non_finite_and_differently_configured_states_are_refused() {
        let a = running(wave_model::PAPER, 1).environment;
        let bytes = saved(&a);
        every_truncation_is_refused(&a, &bytes);
        // The wave's x1 is the first field.
        assert!(load(&mut a.clone(), &with_nan_at(&bytes, 0)).is_err());
        let mut other_period = a.clone();
        other_period.period_ns = 10_000_000;
        let error = load(&mut other_period, &bytes).unwrap_err();
        assert!(error.0.contains("environment period"), "{error}");
        let mut spectral = running(wave_model::SPECTRAL, 1).environment;
        let error = load(&mut spectral, &bytes).unwrap_err();
        assert!(error.0.contains("spectral sea"), "{error}");
        let error = load(&mut a.clone(), &saved(&spectral)).unwrap_err();
        assert!(error.0.contains("spectral sea"), "{error}");
    }
}
