//! Extended state observer (paper Eq. 17, ESO part): z1 ~ psi, z2 ~ r,
//! z3 ~ the total disturbance f in psi'' = f + b0 u.
//!
//! It is fed with the rudder actually applied (after saturation and rate
//! limit), which is ADRC's anti-windup: z3 never integrates a command the
//! actuator did not deliver. Two gain laws: the paper's nonlinear
//! fal(e, 0.5, eps) / fal(e, 0.25, eps) form, and the linear bandwidth form
//! beta = (3 w0, 3 w0^2, w0^3) (Gao 2003), the default (the
//! nonlinear ESO is unusable with 0.05 deg sensor noise).

use crate::prepared::Prepared;
use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// fal(e, alpha, delta) (Eq. 19): |e|^alpha sign(e) outside |e| <= delta,
/// linear e / delta^(1 - alpha) inside.
#[inline]
pub fn fal(e: f64, alpha: f64, delta: f64) -> f64 {
    fal_prepared(e, alpha, delta, &Prepared::default())
}

/// The divisor `delta^(1 - alpha)` of fal's linear zone, of `[delta, alpha]`.
pub fn linear_zone_divisor([delta, alpha]: [f64; 2]) -> f64 {
    libm::pow(delta, 1.0 - alpha)
}

/// [`fal`] with its linear-zone divisor prepared for `[delta, alpha]`
/// ([`linear_zone_divisor`]): the same bits without a `pow` per sample.
#[inline]
pub fn fal_prepared(e: f64, alpha: f64, delta: f64, divisor: &Prepared<2>) -> f64 {
    if e.abs() <= delta {
        e / divisor.get([delta, alpha], linear_zone_divisor)
    } else {
        libm::pow(e.abs(), alpha) * e.signum()
    }
}

/// The observer's gain law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EsoGains {
    /// beta1..3 = 3 w0, 3 w0^2, w0^3 on the plain error.
    Linear { bandwidth: f64 },
    /// The paper's beta1 e, beta2 fal(e, 0.5, eps), beta3 fal(e, 0.25, eps).
    Nonlinear {
        beta1: f64,
        beta2: f64,
        beta3: f64,
        epsilon: f64,
    },
}

/// ESO state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Eso {
    pub z1: f64,
    pub z2: f64,
    pub z3: f64,
    /// The known part f0 of the yaw acceleration used at the last update
    /// (deg/s^2; 0 for the plain ESO): with a model-assisted ESO z3
    /// estimates only what the nominal model does not explain, and the laws
    /// cancel z3 + f0.
    pub known: f64,
}

impl Eso {
    /// Start on the measurement `y` at rest.
    pub fn new(y: f64) -> Eso {
        Eso {
            z1: y,
            z2: 0.0,
            z3: 0.0,
            known: 0.0,
        }
    }

    /// One explicit-Euler sample with measurement `y`, applied input `u`,
    /// input gain `b0`, the known part `known` of the acceleration (the
    /// nominal model's f0(z), 0 for the plain ESO) and period `h`:
    /// z2' = z3 + f0 + b0 u - beta2(e).
    #[inline]
    pub fn update(&mut self, gains: &EsoGains, y: f64, u: f64, b0: f64, known: f64, h: f64) {
        let e = self.z1 - y;
        let (c1, c2, c3) = match *gains {
            EsoGains::Linear { bandwidth: w } => (3.0 * w * e, 3.0 * w * w * e, w * w * w * e),
            EsoGains::Nonlinear {
                beta1,
                beta2,
                beta3,
                epsilon,
            } => (
                beta1 * e,
                beta2 * fal(e, 0.5, epsilon),
                beta3 * fal(e, 0.25, epsilon),
            ),
        };
        let (z1, z2, z3) = (self.z1, self.z2, self.z3);
        self.z1 = z1 + h * (z2 - c1);
        self.z2 = z2 + h * (z3 + known - c2 + b0 * u);
        self.known = known;
        self.z3 = z3 - h * c3;
    }
}

/// z1, z2, z3 and the known part of the last update.
impl Persist for Eso {
    fn save(&self, w: &mut StateWriter) {
        for x in [self.z1, self.z2, self.z3, self.known] {
            w.f64(x);
        }
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.z1 = r.finite_f64("ESO z1")?;
        self.z2 = r.finite_f64("ESO z2")?;
        self.z3 = r.finite_f64("ESO z3")?;
        self.known = r.finite_f64("ESO known part")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::round_trips_and_refuses;

    #[test]
    fn save_load_round_trip_and_refusals() {
        let eso = Eso {
            z1: 10.0,
            z2: -0.5,
            z3: 0.25,
            known: 0.125,
        };
        round_trips_and_refuses(&eso, &Eso::new(0.0), 4);
    }

    #[test]
    fn fal_is_continuous_at_delta_and_odd() {
        for alpha in [0.25, 0.5, 0.75, 1.5] {
            let inside = fal(2.0 - 1e-12, alpha, 2.0);
            let outside = fal(2.0 + 1e-12, alpha, 2.0);
            assert!((inside - outside).abs() < 1e-9);
            assert_eq!(fal(-1.3, alpha, 0.5), -fal(1.3, alpha, 0.5));
        }
    }

    /// Double integrator y'' = d + b u with a constant disturbance, explicit
    /// truth integration at the same period.
    fn converge(gains: EsoGains, u_of: impl Fn(f64) -> f64) -> (Eso, f64, f64, f64) {
        let (b0, h, d) = (0.276, 0.01, 0.7);
        let (mut y, mut ydot) = (0.0, 0.0);
        let mut eso = Eso::new(0.0);
        for k in 0..3000 {
            let u = u_of(k as f64 * h);
            eso.update(&gains, y, u, b0, 0.0, h);
            ydot += h * (d + b0 * u);
            y += h * ydot;
        }
        (eso, y, ydot, d)
    }

    #[test]
    fn linear_eso_converges_on_a_double_integrator_with_constant_disturbance() {
        let (eso, y, ydot, d) =
            converge(EsoGains::Linear { bandwidth: 4.0 }, |t| libm::sin(0.5 * t));
        assert!((eso.z3 - d).abs() < 1e-3, "{eso:?}");
        assert!((eso.z2 - ydot).abs() < 1e-3 * ydot.abs().max(1.0));
        assert!((eso.z1 - y).abs() < 1e-3 * y.abs().max(1.0));
    }

    #[test]
    fn nonlinear_eso_converges_too() {
        let gains = EsoGains::Nonlinear {
            beta1: 100.0,
            beta2: 300.0,
            beta3: 500.0,
            epsilon: 0.0025,
        };
        let (eso, _, _, d) = converge(gains, |_| 0.0);
        assert!((eso.z3 - d).abs() < 1e-2, "{eso:?}");
    }

    #[test]
    fn z3_does_not_wind_up_while_the_rudder_saturates() {
        // The controller asks for far more than the actuator gives; the ESO is
        // fed the applied (saturated) input, so z3 still converges to d.
        let limit: f64 = 25.0;
        let wanted = |_t: f64| -> f64 { 1000.0 };
        let (eso, _, _, d) = converge(EsoGains::Linear { bandwidth: 4.0 }, |t| {
            wanted(t).clamp(-limit, limit)
        });
        assert!((eso.z3 - d).abs() < 1e-3, "{eso:?}");
    }
}
