//! Rudder servo: first-order lag with rate limit and saturation.

/// Servo parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RudderServo {
    /// Lag time constant, s (default 0.1 s).
    pub time_constant: f64,
    /// Largest rudder rate, rad/s (default 30 deg/s).
    pub rate_limit: f64,
    /// Largest rudder deflection, rad (default 25 deg).
    pub limit: f64,
}

impl Default for RudderServo {
    fn default() -> Self {
        RudderServo {
            time_constant: 0.1,
            rate_limit: 30f64.to_radians(),
            limit: 25f64.to_radians(),
        }
    }
}

impl RudderServo {
    /// [`RudderServo::rate`] with `1 / time_constant` given.
    #[inline]
    pub fn rate_towards(&self, delta: f64, command: f64, inverse_time_constant: f64) -> f64 {
        let target = command.clamp(-self.limit, self.limit);
        ((target - delta) * inverse_time_constant).clamp(-self.rate_limit, self.rate_limit)
    }

    /// d(delta)/dt for the applied angle `delta` and the commanded angle.
    /// The command is saturated first; the lag's rate is then limited.
    #[inline]
    pub fn rate(&self, delta: f64, command: f64) -> f64 {
        let target = command.clamp(-self.limit, self.limit);
        ((target - delta) / self.time_constant).clamp(-self.rate_limit, self.rate_limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_is_saturated_and_rate_limited() {
        let s = RudderServo::default();
        // A huge command asks for the rate limit, towards the saturated target.
        assert_eq!(s.rate(0.0, 10.0), s.rate_limit);
        assert_eq!(s.rate(0.0, -10.0), -s.rate_limit);
        // At the limit, a larger command no longer moves the rudder.
        assert_eq!(s.rate(s.limit, 10.0), 0.0);
        // Small errors follow the lag.
        let d = s.rate(0.0, 0.001);
        assert!((d - 0.01).abs() < 1e-15);
    }
}
