//! Linear sway-yaw dynamics of the heading subsystem (paper Eq. 12-15).
//!
//! State (v, r, psi) with rudder angle delta as input, at constant surge speed U.
//! Positive rudder gives a starboard turn (positive r), as in Fossen's remus100.

/// Hull and hydrodynamic coefficients of Eq. 12 (SI units).
///
/// Defaults (*derived*: the paper does not publish them): REMUS 100 linear
/// steering coefficients (Prestero 2001, Fodrea's revised linear terms) scaled
/// to Sailfish size (210 kg, L 3.2 m, D 0.324 m) by slender-body similarity,
/// U = 1.5 m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullCoefficients {
    /// m, kg.
    pub mass: f64,
    /// I_z, kg m^2.
    pub yaw_inertia: f64,
    /// Y_vdot, kg (added mass in sway; negative).
    pub y_vdot: f64,
    /// N_rdot, kg m^2 (added inertia in yaw; negative).
    pub n_rdot: f64,
    /// Y_v, N s/m.
    pub y_v: f64,
    /// Y_r, N s.
    pub y_r: f64,
    /// N_v, N s.
    pub n_v: f64,
    /// N_r, N m s.
    pub n_r: f64,
    /// Y_delta, N/rad.
    pub y_delta: f64,
    /// N_delta, N m/rad.
    pub n_delta: f64,
    /// Forward speed U (u in Eq. 12, V in Eq. 15), m/s.
    pub speed: f64,
    /// Hull length L, m.
    pub length: f64,
}

impl Default for HullCoefficients {
    fn default() -> Self {
        HullCoefficients {
            mass: 210.0,
            yaw_inertia: 137.4,
            y_vdot: -245.3,
            n_rdot: -194.4,
            y_v: -267.0,
            y_r: 21.5,
            n_v: -43.7,
            n_r: -158.2,
            y_delta: -56.0,
            n_delta: 91.7,
            speed: 1.5,
            length: 3.2,
        }
    }
}

/// Coefficients of G_psi(s) = (A1 s + A0) / (B2 s^3 + B1 s^2 + B0 s) (Eq. 13-15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransferFunction {
    pub a1: f64,
    pub a0: f64,
    pub b2: f64,
    pub b1: f64,
    pub b0: f64,
}

/// First-order Nomoto approximation psi/delta = K / (s (T s + 1)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nomoto {
    /// K = A0 / B0, 1/s.
    pub gain: f64,
    /// T = T1 + T2 - T3 from the poles and the zero of Eq. 13, s.
    pub time_constant: f64,
}

impl HullCoefficients {
    /// m - Y_vdot, the sway inertia including added mass.
    pub fn sway_inertia(&self) -> f64 {
        self.mass - self.y_vdot
    }

    /// I_z - N_rdot, the yaw inertia including added inertia.
    pub fn total_yaw_inertia(&self) -> f64 {
        self.yaw_inertia - self.n_rdot
    }

    /// Eq. 14-15.
    pub fn transfer_function(&self) -> TransferFunction {
        let mv = self.sway_inertia();
        let iz = self.total_yaw_inertia();
        TransferFunction {
            a1: mv * self.n_delta,
            a0: self.y_delta * self.n_v - self.n_delta * self.y_v,
            b2: iz * mv,
            b1: -self.y_v * iz - self.n_r * mv,
            b0: self.n_v * (self.mass * self.speed - self.y_r) + self.y_v * self.n_r,
        }
    }

    /// Nomoto K and T of Eq. 13 (T = T1 + T2 - T3 with poles -1/T1, -1/T2, zero -1/T3).
    pub fn nomoto(&self) -> Nomoto {
        let tf = self.transfer_function();
        // Sum of pole time constants: T1 + T2 = B1 / B0 (roots of B2 s^2 + B1 s + B0).
        let t3 = tf.a1 / tf.a0;
        Nomoto {
            gain: tf.a0 / tf.b0,
            time_constant: tf.b1 / tf.b0 - t3,
        }
    }

    /// Check that Eq. 12 is well posed; the error names the parameter.
    pub fn validate(&self) -> Result<(), String> {
        if self.sway_inertia() <= 0.0 {
            return Err(format!(
                "mass - Y_vdot = {} must be positive",
                self.sway_inertia()
            ));
        }
        if self.total_yaw_inertia() <= 0.0 {
            return Err(format!(
                "yaw_inertia - N_rdot = {} must be positive",
                self.total_yaw_inertia()
            ));
        }
        Ok(())
    }
}

/// Eq. 12 in state-space form, precomputed from the coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearHull {
    a11: f64,
    a12: f64,
    a21: f64,
    a22: f64,
    b1: f64,
    b2: f64,
    /// 1 / (m - Y_vdot).
    pub inverse_sway_inertia: f64,
    /// 1 / (I_z - N_rdot).
    pub inverse_yaw_inertia: f64,
}

impl LinearHull {
    pub fn new(c: &HullCoefficients) -> LinearHull {
        let mv = c.sway_inertia();
        let iz = c.total_yaw_inertia();
        LinearHull {
            a11: c.y_v / mv,
            a12: (c.y_r - c.mass * c.speed) / mv,
            a21: c.n_v / iz,
            a22: c.n_r / iz,
            b1: c.y_delta / mv,
            b2: c.n_delta / iz,
            inverse_sway_inertia: 1.0 / mv,
            inverse_yaw_inertia: 1.0 / iz,
        }
    }

    /// (v_dot, r_dot) of Eq. 12 for sway velocity v, yaw rate r, rudder delta.
    #[inline]
    pub fn derivatives(&self, v: f64, r: f64, delta: f64) -> (f64, f64) {
        (
            self.a11 * v + self.a12 * r + self.b1 * delta,
            self.a21 * v + self.a22 * r + self.b2 * delta,
        )
    }

    /// High-frequency yaw gain N_delta / (I_z - N_rdot), rad/s^2 per rad.
    pub fn rudder_yaw_gain(&self) -> f64 {
        self.b2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(actual: f64, expected: f64, relative: f64) -> bool {
        ((actual - expected) / expected).abs() <= relative
    }

    #[test]
    fn defaults_match_design_check_values() {
        let c = HullCoefficients::default();
        let tf = c.transfer_function();
        for (name, actual, expected) in [
            ("A1", tf.a1, 4.176e4),
            ("A0", tf.a0, 2.694e4),
            ("B2", tf.b2, 1.511e5),
            ("B1", tf.b1, 1.606e5),
            ("B0", tf.b0, 2.940e4),
        ] {
            assert!(
                close(actual, expected, 1e-3),
                "{name} = {actual}, expected {expected}"
            );
        }
        let n = c.nomoto();
        assert!(close(n.gain, 0.916, 1e-3), "K = {}", n.gain);
        assert!(
            close(n.time_constant, 3.91, 1e-3),
            "T = {}",
            n.time_constant
        );
    }

    #[test]
    fn poles_and_zero_match_design() {
        let tf = HullCoefficients::default().transfer_function();
        let disc = (tf.b1 * tf.b1 - 4.0 * tf.b2 * tf.b0).sqrt();
        let p1 = (-tf.b1 + disc) / (2.0 * tf.b2);
        let p2 = (-tf.b1 - disc) / (2.0 * tf.b2);
        assert!(close(p1, -0.235, 2e-3), "{p1}");
        assert!(close(p2, -0.828, 2e-3), "{p2}");
        assert!(close(-tf.a0 / tf.a1, -0.645, 2e-3));
    }

    #[test]
    fn positive_rudder_turns_to_starboard() {
        let hull = LinearHull::new(&HullCoefficients::default());
        let (_, r_dot) = hull.derivatives(0.0, 0.0, 0.1);
        assert!(r_dot > 0.0);
    }

    #[test]
    fn steady_turn_rate_is_nomoto_gain() {
        // Steady state of Eq. 12: A [v r]^T = -B delta.
        let c = HullCoefficients::default();
        let h = LinearHull::new(&c);
        let det = h.a11 * h.a22 - h.a12 * h.a21;
        let r = -(h.a11 * h.b2 - h.a21 * h.b1) / det;
        assert!(close(r, c.nomoto().gain, 1e-12));
    }
}
