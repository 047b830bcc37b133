//! Heading arithmetic: the error is always the smallest signed
//! angle, and laws run on an unwrapped heading so that a 300 deg reference and
//! the 0/360 deg crossing need no special cases.

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

use std::f64::consts::{PI, TAU};

/// Smallest signed angle equivalent to `angle`, in (-pi, pi].
pub fn ssa(angle: f64) -> f64 {
    let wrapped = (angle + PI).rem_euclid(TAU) - PI; // [-pi, pi)
    if wrapped <= -PI {
        PI
    } else {
        wrapped
    }
}

/// Follows a wrapped heading measurement and keeps a continuous (unwrapped) copy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadingUnwrapper {
    pub unwrapped: f64,
}

impl HeadingUnwrapper {
    /// Start at the measurement `heading`.
    pub fn new(heading: f64) -> HeadingUnwrapper {
        HeadingUnwrapper { unwrapped: heading }
    }

    /// Take a new wrapped measurement; returns the unwrapped heading.
    pub fn update(&mut self, heading: f64) -> f64 {
        self.unwrapped += ssa(heading - self.unwrapped);
        self.unwrapped
    }

    pub fn value(&self) -> f64 {
        self.unwrapped
    }

    /// The unwrapped target that a law should track: the current heading plus
    /// the smallest signed error, so every law turns the short way round.
    pub fn target(&self, reference: f64) -> f64 {
        self.unwrapped + ssa(reference - self.unwrapped)
    }
}

impl Persist for HeadingUnwrapper {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.unwrapped);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.unwrapped = r.finite_f64("unwrapped heading")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn unwrapper_save_load_round_trip_and_refusals() {
        let mut a = HeadingUnwrapper::new(6.0);
        a.update(0.2);
        round_trips_and_refuses(&a, &HeadingUnwrapper::default(), 1);
    }

    #[test]
    fn ssa_is_smallest_signed() {
        let deg = f64::to_radians;
        assert!((ssa(deg(350.0)) - deg(-10.0)).abs() < 1e-12);
        assert!((ssa(deg(-350.0)) - deg(10.0)).abs() < 1e-12);
        assert!((ssa(deg(10.0) - deg(350.0)) - deg(20.0)).abs() < 1e-12);
        assert_eq!(ssa(PI), PI);
        assert_eq!(ssa(-PI), PI);
        for k in -5..5 {
            let a = 0.3 + k as f64 * TAU;
            assert!((ssa(a) - 0.3).abs() < 1e-12);
        }
    }

    #[test]
    fn unwrapper_crosses_zero_continuously() {
        let mut u = HeadingUnwrapper::new(6.2);
        let next = u.update(0.05);
        assert!((next - (TAU + 0.05)).abs() < 1e-12);
        // A 300 deg reference from 0 deg is reached by turning 60 deg to port.
        let u = HeadingUnwrapper::new(0.0);
        assert!((u.target(300f64.to_radians()) - (-60f64).to_radians()).abs() < 1e-12);
    }
}
