//! Is the vehicle manoeuvring or holding its heading? The fusion switches
//! only while it holds (paper §3.5 switches among closed loops that are each
//! at rest; a switch in the middle of a turn hands a law a state far from
//! its own equilibrium).
//!
//! Seen through the wave band: the heading error ssa(psi_d - z1) and the
//! ESO's yaw rate z2, each through two cascaded first-order low-passes with
//! time constant `filter_time`, must both lie inside their bands. At the
//! wave frequency (0.8 rad/s) two 4 s stages pass 9 % of the wave motion, so
//! a 5 deg wave error at a high sea state reads 0.4 deg (and PID's standing
//! offset of up to 1.2 deg at sea state 5 stays inside the 3 deg band), while a turn's rate
//! and a step's error stand far outside. The filters start on the error of
//! the first sample, so a run that begins on its reference holds at once.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Detector settings (degrees, as the laws).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManoeuvreParams {
    /// Time constant of each low-pass stage, s.
    pub filter_time: f64,
    /// Largest low-frequency heading error of a hold, deg.
    pub error_band: f64,
    /// Largest low-frequency yaw rate of a hold, deg/s.
    pub rate_band: f64,
}

impl Default for ManoeuvreParams {
    fn default() -> Self {
        ManoeuvreParams {
            filter_time: 4.0,
            error_band: 3.0,
            rate_band: 0.5,
        }
    }
}

/// Two cascaded first-order low-passes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LowPass2 {
    pub stages: [f64; 2],
}

impl LowPass2 {
    #[inline]
    fn update(&mut self, x: f64, blend: f64) -> f64 {
        self.stages[0] += (x - self.stages[0]) * blend;
        self.stages[1] += (self.stages[0] - self.stages[1]) * blend;
        self.stages[1]
    }
}

/// Detector state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ManoeuvreDetector {
    blend: f64,
    pub error: LowPass2,
    pub rate: LowPass2,
}

impl ManoeuvreDetector {
    /// At rest with heading error `error_deg` (deg), sample period `h`.
    pub fn new(p: &ManoeuvreParams, error_deg: f64, h: f64) -> ManoeuvreDetector {
        ManoeuvreDetector {
            blend: 1.0 - libm::exp(-h / p.filter_time),
            error: LowPass2 {
                stages: [error_deg; 2],
            },
            rate: LowPass2::default(),
        }
    }

    /// One sample with heading error `error_deg` (deg) and yaw rate
    /// `rate_deg` (deg/s); true while the vehicle holds its heading.
    #[inline]
    pub fn holding(&mut self, p: &ManoeuvreParams, error_deg: f64, rate_deg: f64) -> bool {
        let error = self.error.update(error_deg, self.blend);
        let rate = self.rate.update(rate_deg, self.blend);
        error.abs() <= p.error_band && rate.abs() <= p.rate_band
    }
}

/// Both filters' stages; the blend follows from the parameters.
impl Persist for ManoeuvreDetector {
    fn save(&self, w: &mut StateWriter) {
        for x in self.error.stages.iter().chain(&self.rate.stages) {
            w.f64(*x);
        }
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        for x in self.error.stages.iter_mut() {
            *x = r.finite_f64("manoeuvre error filter")?;
        }
        for x in self.rate.stages.iter_mut() {
            *x = r.finite_f64("manoeuvre rate filter")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        let p = ManoeuvreParams::default();
        let mut a = ManoeuvreDetector::new(&p, 3.0, 0.01);
        for _ in 0..20 {
            a.holding(&p, 1.0, 0.5);
        }
        round_trips_and_refuses(&a, &ManoeuvreDetector::new(&p, 0.0, 0.01), 4);
    }

    #[test]
    fn a_wave_motion_holds_and_a_turn_does_not() {
        let p = ManoeuvreParams::default();
        let h = 0.01;
        // 5 deg of wave error at 0.8 rad/s, with its yaw rate: holding, once
        // the filters (started at rest under a running wave) have settled.
        let mut d = ManoeuvreDetector::new(&p, 0.0, h);
        let mut held = true;
        for k in 0..60_000 {
            let t = k as f64 * h;
            let holding = d.holding(&p, 5.0 * libm::sin(0.8 * t), 4.0 * libm::cos(0.8 * t));
            held &= holding || t < 30.0;
        }
        assert!(held);
        // A 20 deg/s turn towards a target 30 deg away: manoeuvring until it
        // has arrived and the filters have settled (about 8 filter times).
        let mut d = ManoeuvreDetector::new(&p, 30.0, h);
        let mut first_hold = None;
        for k in 0..10_000 {
            let t = k as f64 * h;
            let (error, rate) = if t < 1.5 {
                (30.0 - 20.0 * t, 20.0)
            } else {
                (0.0, 0.0)
            };
            if d.holding(&p, error, rate) && first_hold.is_none() {
                first_hold = Some(t);
            }
        }
        let t = first_hold.unwrap();
        assert!((10.0..40.0).contains(&t), "{t}");
    }

    #[test]
    fn a_run_that_starts_on_its_reference_holds_at_once() {
        let p = ManoeuvreParams::default();
        let mut d = ManoeuvreDetector::new(&p, 0.2, 0.01);
        assert!(d.holding(&p, 0.2, 0.0));
        let mut d = ManoeuvreDetector::new(&p, 8.0, 0.01);
        assert!(!d.holding(&p, 8.0, 0.0));
    }
}
