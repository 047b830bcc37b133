//! The controller's model of the rudder servo (lag, rate limit, saturation),
//! in degrees. It supplies the rudder actually applied to the ESO (ADRC's
//! anti-windup) when the plant's rudder angle is not fed back.

use crate::prepared::Prepared;

/// Servo model parameters (defaults equal the plant's servo).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorModel {
    /// Lag time constant, s.
    pub time_constant: f64,
    /// Rate limit, deg/s.
    pub rate_limit: f64,
    /// Saturation, deg.
    pub limit: f64,
    /// The lag's `exp(-h / time_constant)` over one sample, of `[h, time_constant]`.
    pub lag_decay: Prepared<2>,
}

fn lag_decay([h, time_constant]: [f64; 2]) -> f64 {
    libm::exp(-h / time_constant)
}

impl Default for ActuatorModel {
    fn default() -> Self {
        ActuatorModel {
            time_constant: 0.1,
            rate_limit: 30.0,
            limit: 25.0,
            lag_decay: Prepared::default(),
        }
    }
}

impl ActuatorModel {
    /// Compute the lag's decay for samples of period `h`.
    pub fn prepare(&mut self, h: f64) {
        self.lag_decay = Prepared::new([h, self.time_constant], lag_decay);
    }

    /// The applied rudder after one sample of period `h` with `command` (deg).
    /// The lag is integrated exactly over the sample, then rate-limited.
    #[inline]
    pub fn advance(&self, applied: f64, command: f64, h: f64) -> f64 {
        let target = command.clamp(-self.limit, self.limit);
        let decay = self.lag_decay.get([h, self.time_constant], lag_decay);
        let lagged = target + (applied - target) * decay;
        let max_change = self.rate_limit * h;
        applied + (lagged - applied).clamp(-max_change, max_change)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturates_and_limits_the_rate() {
        let a = ActuatorModel::default();
        let mut d = 0.0;
        for _ in 0..10 {
            d = a.advance(d, 100.0, 0.01);
        }
        assert!((d - 3.0).abs() < 1e-12, "{d}"); // 30 deg/s for 0.1 s
        for _ in 0..1000 {
            d = a.advance(d, 100.0, 0.01);
        }
        assert!((d - 25.0).abs() < 1e-9);
    }
}
