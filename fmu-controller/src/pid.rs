//! PID heading law (paper Eq. 16) with rudder saturation, conditional
//! integration (anti-windup) and the derivative taken on the filtered
//! measured heading rate, so a reference step gives no derivative kick.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// PID gains and limits (radians; defaults and their reasons: docs/design.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    /// K_p, rad of rudder per rad of heading error.
    pub kp: f64,
    /// K_i, rad of rudder per rad s of integrated error.
    pub ki: f64,
    /// K_d, s: rudder per heading rate.
    pub kd: f64,
    /// Integrate only while |e| is below this gate, rad.
    pub integral_gate: f64,
    /// Largest rudder command, rad.
    pub rudder_limit: f64,
}

impl Default for PidGains {
    fn default() -> Self {
        PidGains {
            kp: 0.6,
            ki: 0.2,
            kd: 1.8,
            integral_gate: 3f64.to_radians(),
            rudder_limit: 25f64.to_radians(),
        }
    }
}

/// PID state: the integral of the error.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pid {
    pub integral: f64,
}

impl Pid {
    /// One sample of Eq. 16: error `e` (rad, smallest signed), measured heading
    /// rate `rate` (rad/s), sample period `h`, whether the vehicle is
    /// `holding` its heading. Returns the saturated command.
    ///
    /// u = Kp e + Ki \int e - Kd psi_dot; e' = -psi_dot for a constant reference.
    /// The integral runs only while the vehicle holds its heading (it is there
    /// for standing offsets, which only a hold has; charged during a turn's
    /// approach it makes the step overshoot), and is frozen while the command
    /// saturates in the direction of the error or while |e| exceeds the gate.
    #[inline]
    pub fn update(&mut self, gains: &PidGains, e: f64, rate: f64, h: f64, holding: bool) -> f64 {
        let unsaturated = gains.kp * e + gains.ki * self.integral - gains.kd * rate;
        let command = unsaturated.clamp(-gains.rudder_limit, gains.rudder_limit);
        let saturating = unsaturated != command && unsaturated.signum() == e.signum();
        // The heading already closing on the reference (e and psi_dot of one
        // sign) needs no integral: charging it on the approach is what makes
        // a gated integrator overshoot. Holding a heading under waves the
        // error closes and opens alike, so a standing offset is still
        // integrated away, at half the rate.
        let closing = e * rate > 0.0;
        if gains.ki != 0.0 && holding && e.abs() < gains.integral_gate && !saturating && !closing {
            self.integral += e * h;
        }
        command
    }
}

/// Time constant with which an inactive PID's integral follows the rudder
/// another law sends, s: slower than the waves (8 s period), faster than the
/// minute a hold lasts before the fusion may switch.
pub const TRACKING_TIME: f64 = 10.0;

impl Pid {
    /// Tracking mode for bumpless transfer (an inactive PID): move the
    /// integral so that the command approaches the one sent, short by
    /// `difference` (rad), with [`TRACKING_TIME`]. No-op without an integral.
    #[inline]
    pub fn track(&mut self, gains: &PidGains, difference: f64, h: f64) {
        if gains.ki != 0.0 {
            self.integral += difference * h / (gains.ki * TRACKING_TIME);
        }
    }
}

/// The integral; the gains are parameters.
impl Persist for Pid {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.integral);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.integral = r.finite_f64("PID integral")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        round_trips_and_refuses(&Pid { integral: 0.7 }, &Pid::default(), 1);
    }

    #[test]
    fn proportional_and_derivative_signs() {
        let g = PidGains::default();
        let mut pid = Pid::default();
        assert!(pid.update(&g, 0.1, 0.0, 0.01, true) > 0.0);
        assert!(pid.update(&g, 0.0, 0.1, 0.01, true) < 0.0);
        assert_eq!(pid.update(&g, 10.0, 0.0, 0.01, true), g.rudder_limit);
    }

    #[test]
    fn integral_is_gated_and_does_not_wind_up() {
        let g = PidGains {
            ki: 0.1,
            ..PidGains::default()
        };
        let mut pid = Pid::default();
        for _ in 0..1000 {
            pid.update(&g, 1.0, 0.0, 0.01, true); // outside the gate, saturated
        }
        assert_eq!(pid.integral, 0.0);
        for _ in 0..100 {
            pid.update(&g, 0.01, 0.0, 0.01, false); // manoeuvring
        }
        assert_eq!(pid.integral, 0.0);
        for _ in 0..100 {
            pid.update(&g, 0.01, 0.0, 0.01, true);
        }
        assert!((pid.integral - 0.01).abs() < 1e-12);
    }

    #[test]
    fn tracking_charges_the_integral_to_the_rudder_sent() {
        let g = PidGains::default();
        let mut pid = Pid::default();
        let sent = 0.05;
        for _ in 0..10_000 {
            let own = pid.update(&g, 0.0, 0.0, 0.01, false);
            pid.track(&g, sent - own, 0.01);
        }
        assert!((pid.update(&g, 0.0, 0.0, 0.01, false) - sent).abs() < 1e-4);
    }
}
