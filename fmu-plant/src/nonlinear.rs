//! Nonlinear horizontal-plane (surge-sway-yaw) model of the AUV.
//!
//! The paper's horizontal-plane equations are Eq. 11, the rigid-body part of
//! the Newton-Euler equations (Eq. 2-3) restricted to surge, sway and yaw, with
//! the external forces X, Y, N of the surge, sway and yaw equations (Eq. 4, 5
//! and 9) and the inertia matrix separated as in Eq. 10:
//!
//! ```text
//! m (u_dot - v r) = X        (Eq. 11, X from Eq. 4)
//! m (v_dot + u r) = Y        (Eq. 11, Y from Eq. 5)
//! I_z r_dot       = N        (Eq. 11, N from Eq. 9)
//! ```
//!
//! The paper drops the surge equation and linearises to Eq. 12
//! ([`crate::hull`]). This module keeps the terms of Eq. 4, 5 and 9 that matter
//! in the horizontal plane of a port-starboard and fore-aft symmetric hull:
//!
//! * surge: quadratic axial drag `X_uu u_r|u_r|` and propeller thrust (the
//!   `X'_uu u^2` and `X_prop` terms of Eq. 4), or a constant speed through the
//!   water ([`SurgeMode`]);
//! * the ideal-fluid (added-mass) Coriolis-centripetal terms `-C_A(nu_r) nu_r`
//!   (Fossen 2011 and 2021, ch. 6, added-mass Coriolis matrix `C_A`):
//!   `-Y_vdot v_r r` in surge (Prestero's `X_vr`), `X_udot u_r r` in sway
//!   (Prestero's `Y_ura`), and the **Munk moment** `(Y_vdot - X_udot) u_r v_r`
//!   in yaw (Prestero 2001, the added-mass part `N_uva` of `N_uv`),
//!   which is destabilising: a sideslip to starboard (v > 0) gives a negative
//!   moment that turns the bow further away from the velocity vector;
//! * speed-dependent lift: the lift parts of the linear coefficients of Eq. 12
//!   (`Y'_v uv`, `Y'_r ur`, `N'_v uv`, `N'_r ur` in Eq. 5 and 9) scale with
//!   `q = u_r / U`, the rudder force and moment with `q |q|` (fin lift is
//!   proportional to the dynamic pressure: Prestero's `Y_uudr u^2 delta`);
//! * cross-flow drag (the `Y'_v|v|`, `N'_r|r|` terms of Eq. 5 and 9) by strip
//!   theory, the "cross-flow drag principle" of Fossen (2011 and 2021, ch. 6)
//!   and Prestero (2001): each strip dx of the hull at station x feels the local
//!   cross-flow `w = v_r + x r` ([`cross_flow_drag`]);
//! * current through the relative velocity `u_r = u - u_c`, `v_r = v - v_c`
//!   (Fossen 2011 ch. 8, 2021 ch. 10): hydrodynamic forces act on the relative velocity,
//!   rigid-body inertia on the absolute one.
//!
//! # Current and the relative-velocity form
//!
//! For an irrotational current that is constant in the earth frame, the body
//! components `(u_c, v_c)` change only because the body turns:
//! `u_c_dot = r v_c`, `v_c_dot = -r u_c`. Then Eq. 11 in the absolute
//! velocities equals the same equations in the relative velocities (Fossen's
//! property for an irrotational constant current): `m (u_dot - v r) = m (u_r_dot - v_r r)` and
//! `m (v_dot + u r) = m (v_r_dot + u_r r)`. [`derivatives`] evaluates the
//! dynamics in relative velocities and returns the absolute accelerations
//! `u_dot = u_r_dot + r v_c`, `v_dot = v_r_dot - r u_c`.
//!
//! # Linear limit: what Eq. 12's coefficients already contain
//!
//! The defaults of [`HullCoefficients`] are REMUS 100 coefficients at
//! U = 1.5 m/s (Prestero 2001, with Fodrea's revised `Y_r`, `N_v`, as in the
//! coefficient set of Hall & Anstee 2011) scaled to the Sailfish, and they are *total*
//! coefficients: `Y_v = Y_vc + Y_vl + Y_vf` (-267.0 = 4.07 x (-15.7 - 33.8 - 16.0)),
//! `N_r = N_rc + N_ra + N_rf`, and the revised totals `N_v`, `Y_r`. So they
//! already contain, at `u = U`:
//!
//! * the Munk moment, `N_v,Munk = (Y_vdot - X_udot) U = -358 N s` of the
//!   total `N_v = -43.7 N s`; the remaining `N_v,lift = +315 N s` is the
//!   stabilising fin and body lift;
//! * the added-mass sway coupling `X_udot U` of `Y_r`;
//! * Prestero's *linearised* cross-flow drag `Y_vc` (-15.7 kg/s for REMUS,
//!   -64.0 N s/m scaled) and `N_rc`.
//!
//! To avoid double counting, the model takes those parts out of the Eq. 12
//! coefficients and supplies them itself: the Munk and added-mass terms
//! exactly (they scale with `u_r`), and the cross-flow drag through the strip
//! model, which is linear with exactly Prestero's slope for small local
//! cross-flow and turns quadratic above an onset speed
//! ([`NonlinearCoefficients::cross_flow_onset_speed`]). Consequently at
//! `u_r = U` and small `v`, `r`, `delta` [`derivatives`] equals Eq. 12 of
//! [`crate::hull::LinearHull`] *exactly* (not only to first order), which is
//! tested, and the quadratic drag acts only where the linearisation is no
//! longer valid. (Adding the full quadratic strip drag on top of the total
//! Eq. 12 coefficients instead would count the cross-flow drag twice; with
//! C_dc = 0.6 it would cut the steady yaw rate of a 2 deg rudder step by 17 %.)

use crate::hull::HullCoefficients;

/// What drives the surge speed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SurgeMode {
    /// Speed through the water held at `HullCoefficients::speed` (the
    /// paper's assumption below Eq. 11): `u_r = U`, so the absolute surge
    /// velocity is `u = U + u_c`.
    #[default]
    ConstantSpeed,
    /// Constant propeller thrust against quadratic axial drag (Eq. 4): the
    /// vehicle slows down in a turn.
    ConstantThrust,
}

impl SurgeMode {
    /// The integer parameter value of the mode: 0 constant speed, 1 constant thrust.
    pub fn parameter(self) -> i32 {
        match self {
            SurgeMode::ConstantSpeed => 0,
            SurgeMode::ConstantThrust => 1,
        }
    }

    /// The mode for an integer parameter value (see [`SurgeMode::parameter`]).
    pub fn from_parameter(value: i32) -> Option<SurgeMode> {
        match value {
            0 => Some(SurgeMode::ConstantSpeed),
            1 => Some(SurgeMode::ConstantThrust),
            _ => None,
        }
    }
}

/// Coefficients that the nonlinear model needs beyond Eq. 12 (SI units).
///
/// Defaults *(derived)*, with the REMUS 100 to Sailfish scaling of
/// [`HullCoefficients`] (whose added masses scale with the displaced mass:
/// `Y_vdot` -35.5 kg -> -245.3 kg, a factor 6.91 ~ the (L D^2) ratio; sway
/// force coefficients such as `Y_v` by 4.07 ~ the (L D) ratio):
///
/// * `x_udot = -0.93 kg x 6.91 = -6.43 kg`: Prestero's REMUS 100 surge added
///   mass, scaled like `Y_vdot` for consistency with it (3 % of the mass;
///   Lamb's k1 of a prolate spheroid with the Sailfish's L/D = 9.9 is about
///   0.02, which would give -4.3 kg).
/// * `x_uu = -1/2 rho c_d A_f = -8.45 kg/m` with REMUS 100's axial drag
///   coefficient c_d = 0.2 (Prestero 2001; Hall & Anstee 2011) on the Sailfish frontal area
///   `A_f = pi D^2 / 4 = 0.0824 m^2`, i.e. REMUS's `-1/2 1030 0.2 0.0285`
///   scaled by the frontal-area ratio (2.88). At 1.5 m/s the drag, and so the
///   default thrust, is 19.0 N; the surge time constant
///   `(m - X_udot) / (2 |X_uu| U)` is 8.5 s.
/// * `cross_flow_drag_coefficient = 0.6`: effective cross-flow drag
///   coefficient of the whole hull. The 2-D value of a circular cylinder in
///   sub-critical flow is 1.1-1.2 (Hoerner 1965); the strip integral here uses
///   the full diameter over the full length, so the value is reduced for the
///   rounded nose, the tapered tail and 3-D end effects. Large-amplitude
///   equivalents: `Y_v|v| = -319 kg/m`, `N_r|r| = -327 kg m^2`
///   ([`NonlinearCoefficients::quadratic_drag_coefficients`]).
/// * `y_v_cross_flow = -64.0 N s/m`: Prestero's linearised cross-flow term
///   `Y_vc = Z_wc = -15.7 kg/s` of REMUS 100, scaled like `Y_v` (x 4.07);
///   it is part of `HullCoefficients::y_v`. With C_dc = 0.6 it puts the onset
///   of quadratic drag at a local cross-flow of 0.100 m/s (3.8 deg of local
///   incidence at 1.5 m/s). The implied yaw part `Y_vc L^2 / 12 = -54.6 N m s`
///   agrees within 8 % with REMUS's `N_rc = M_qc = -2.16` scaled like `N_r`
///   (-50.7 N m s).
/// * `density = 1025 kg/m^3` (sea water), `diameter = 0.324 m`.
/// * `thrust = None`: the thrust that balances the axial drag at `U`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonlinearCoefficients {
    /// Constant speed through the water or constant thrust.
    pub surge_mode: SurgeMode,
    /// X_udot, kg (surge added mass; negative).
    pub x_udot: f64,
    /// X_u|u|, N s^2/m^2 = kg/m (quadratic axial drag; negative).
    pub x_uu: f64,
    /// Propeller thrust in constant-thrust mode, N; `None`: the thrust that
    /// balances the drag at `HullCoefficients::speed`, `-X_uu U |U|`.
    pub thrust: Option<f64>,
    /// Hull diameter D used in the cross-flow strip integral, m.
    pub diameter: f64,
    /// Cross-flow drag coefficient C_dc (dimensionless).
    pub cross_flow_drag_coefficient: f64,
    /// Y_vc, N s/m (non-positive): the linearised cross-flow drag contained
    /// in `HullCoefficients::y_v` (and, as `Y_vc L^2 / 12`, in `n_r`). Zero
    /// means Eq. 12 contains none and the strip drag is quadratic from zero.
    pub y_v_cross_flow: f64,
    /// Water density rho, kg/m^3.
    pub density: f64,
}

impl Default for NonlinearCoefficients {
    fn default() -> Self {
        let density = 1025.0;
        let diameter = 0.324;
        let axial_drag_coefficient = 0.2;
        let frontal_area = std::f64::consts::PI * diameter * diameter / 4.0;
        NonlinearCoefficients {
            surge_mode: SurgeMode::ConstantSpeed,
            x_udot: -6.43,
            x_uu: -0.5 * density * axial_drag_coefficient * frontal_area,
            thrust: None,
            diameter,
            cross_flow_drag_coefficient: 0.6,
            y_v_cross_flow: -64.0,
            density,
        }
    }
}

/// The parts of Eq. 12's linear coefficients that the model scales with the
/// speed ratio `q = u_r / U` (fin and body lift), at `u = U`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiftCoefficients {
    /// Y_v - Y_vc, N s/m.
    pub y_v: f64,
    /// Y_r - X_udot U, N s.
    pub y_r: f64,
    /// N_v - (Y_vdot - X_udot) U, N s.
    pub n_v: f64,
    /// N_r - Y_vc L^2 / 12, N m s.
    pub n_r: f64,
}

impl NonlinearCoefficients {
    /// m - X_udot, the surge inertia including added mass, kg.
    pub fn surge_inertia(&self, hull: &HullCoefficients) -> f64 {
        hull.mass - self.x_udot
    }

    /// The propeller thrust in force, N (resolves `thrust: None`).
    pub fn thrust(&self, hull: &HullCoefficients) -> f64 {
        self.thrust
            .unwrap_or(-self.x_uu * hull.speed * hull.speed.abs())
    }

    /// Munk-moment coefficient Y_vdot - X_udot, kg: the yaw moment is
    /// `(Y_vdot - X_udot) u_r v_r` (negative, destabilising, for a slender hull).
    pub fn munk_coefficient(&self, hull: &HullCoefficients) -> f64 {
        hull.y_vdot - self.x_udot
    }

    /// Strip drag per unit length and unit squared cross-flow,
    /// `-1/2 rho C_dc D`, kg/m^2.
    pub fn cross_flow_drag_density(&self) -> f64 {
        -0.5 * self.density * self.cross_flow_drag_coefficient * self.diameter
    }

    /// Local cross-flow speed above which the strip drag turns quadratic,
    /// `w_t = Y_vc / (2 L (-1/2 rho C_dc D))`, m/s (0 if `y_v_cross_flow` is 0,
    /// infinite if C_dc is 0). See [`cross_flow_drag`].
    pub fn cross_flow_onset_speed(&self, hull: &HullCoefficients) -> f64 {
        let k = self.cross_flow_drag_density();
        if k == 0.0 {
            f64::INFINITY
        } else {
            onset_speed(self.y_v_cross_flow, hull.length, k)
        }
    }

    /// The linearised cross-flow part of Eq. 12's `N_r`, `Y_vc L^2 / 12`, N m s.
    pub fn n_r_cross_flow(&self, hull: &HullCoefficients) -> f64 {
        self.y_v_cross_flow * hull.length * hull.length / 12.0
    }

    /// The lift parts of Eq. 12's coefficients (see [`LiftCoefficients`]).
    pub fn lift_coefficients(&self, hull: &HullCoefficients) -> LiftCoefficients {
        LiftCoefficients {
            y_v: hull.y_v - self.y_v_cross_flow,
            y_r: hull.y_r - self.x_udot * hull.speed,
            n_v: hull.n_v - self.munk_coefficient(hull) * hull.speed,
            n_r: hull.n_r - self.n_r_cross_flow(hull),
        }
    }

    /// Large-amplitude pure-sway and pure-yaw equivalents of the strip drag,
    /// (Y_v|v|, N_r|r|) in kg/m and kg m^2: `Y_v|v| = -1/2 rho C_dc D L`,
    /// `N_r|r| = -1/2 rho C_dc D L^4 / 32`. (The strip integral also contains
    /// the cross terms; see [`cross_flow_drag`].)
    pub fn quadratic_drag_coefficients(&self, hull: &HullCoefficients) -> (f64, f64) {
        let k = self.cross_flow_drag_density();
        (k * hull.length, k * hull.length.powi(4) / 32.0)
    }

    /// Check that the model is well posed together with `hull`; the error
    /// names the parameter.
    pub fn validate(&self, hull: &HullCoefficients) -> Result<(), String> {
        hull.validate()?;
        if !(hull.speed > 0.0 && hull.speed.is_finite()) {
            return Err(format!(
                "speed = {} must be positive (the lift terms scale with u / speed)",
                hull.speed
            ));
        }
        if !(hull.length > 0.0 && hull.length.is_finite()) {
            return Err(format!("length = {} must be positive", hull.length));
        }
        if self.surge_inertia(hull).is_nan() || self.surge_inertia(hull) <= 0.0 {
            return Err(format!(
                "mass - X_udot = {} must be positive",
                self.surge_inertia(hull)
            ));
        }
        for (name, value) in [("X_uu", self.x_uu), ("Y_vc", self.y_v_cross_flow)] {
            if !(value <= 0.0 && value.is_finite()) {
                return Err(format!("{name} = {value} must be finite and non-positive"));
            }
        }
        for (name, value) in [
            ("diameter", self.diameter),
            (
                "cross_flow_drag_coefficient",
                self.cross_flow_drag_coefficient,
            ),
            ("density", self.density),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(format!("{name} = {value} must be finite and non-negative"));
            }
        }
        if let Some(t) = self.thrust {
            if !t.is_finite() {
                return Err(format!("thrust = {t} must be finite"));
            }
        }
        Ok(())
    }
}

/// Body-fixed **absolute** (over-ground) velocities of the horizontal plane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HorizontalState {
    /// Surge velocity u, m/s.
    pub u: f64,
    /// Sway velocity v, m/s.
    pub v: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
}

impl HorizontalState {
    /// Straight running at the speed `hull.speed` through the water, drifting
    /// with the current `current_body` = (u_c, v_c): `u = U + u_c, v = v_c, r = 0`.
    pub fn straight_running(hull: &HullCoefficients, current_body: (f64, f64)) -> Self {
        HorizontalState {
            u: hull.speed + current_body.0,
            v: current_body.1,
            r: 0.0,
        }
    }
}

/// External (wave) loads in the horizontal plane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Forces {
    /// Sway force, N.
    pub sway: f64,
    /// Yaw moment, N m.
    pub yaw: f64,
}

/// Sway force and yaw moment (N, N m) of cross-flow drag on a hull of
/// constant diameter D and length `length`, centred on the origin, by strip
/// theory (Fossen 2011 and 2021, ch. 6; Prestero 2001):
/// `Y = int_{-L/2}^{L/2} f(w) dx`, `N = int x f(w) dx`, local cross-flow
/// `w(x) = v_r + x r`.
///
/// With `k = -1/2 rho C_dc D`, the strip law is Prestero's linearisation
/// below the onset speed `w_t` ([`NonlinearCoefficients::cross_flow_onset_speed`])
/// and the quadratic cross-flow drag above it, joined with a continuous slope:
///
/// ```text
/// f(w) = (Y_vc / L) w                      |w| <= w_t     (= 2 k w_t w)
/// f(w) = k (w|w| + w_t^2 sign w)           |w| >  w_t
/// ```
///
/// The linear part integrates to `Y_vc v_r` and `Y_vc L^2 / 12 r`, the terms
/// contained in Eq. 12's `Y_v` and `N_r`. The excess
/// `k sign(w) (|w| - w_t)^2` is zero below the onset and piecewise quadratic
/// in x, so the hull is split where `|w| = w_t` and each piece integrated by
/// two-point Gauss-Legendre, exact for cubics: the result is exact for all
/// `(v_r, r)`, cross terms included, with at most six evaluations. With
/// `y_v_cross_flow = 0` this is the plain quadratic strip drag `k w|w|`.
pub fn cross_flow_drag(nl: &NonlinearCoefficients, length: f64, v_r: f64, r: f64) -> (f64, f64) {
    let y_lin = nl.y_v_cross_flow * v_r;
    let n_lin = nl.y_v_cross_flow * length * length / 12.0 * r;
    let k = nl.cross_flow_drag_density();
    if k == 0.0 {
        return (y_lin, n_lin);
    }
    let w_t = onset_speed(nl.y_v_cross_flow, length, k);
    let half = 0.5 * length;
    // Stations where |w| = w_t split the hull into pieces with a polynomial excess.
    let mut cuts = [-half, half, half, half];
    let mut count = 1;
    if r != 0.0 {
        for target in [-w_t, w_t] {
            let x = (target - v_r) / r;
            if x > -half && x < half {
                cuts[count] = x;
                count += 1;
            }
        }
    }
    if count == 3 && cuts[1] > cuts[2] {
        cuts.swap(1, 2);
    }
    let (mut y, mut n) = (0.0, 0.0);
    for i in 0..count {
        let (yp, np) = gauss_legendre_2(cuts[i], cuts[i + 1], v_r, r, w_t);
        y += yp;
        n += np;
    }
    (y_lin + k * y, n_lin + k * n)
}

/// `w_t = Y_vc / (2 L k)` for `k != 0`; both are non-positive.
#[inline]
fn onset_speed(y_v_cross_flow: f64, length: f64, k: f64) -> f64 {
    (y_v_cross_flow / (2.0 * length * k)).abs()
}

/// Two-point Gauss-Legendre over [lo, hi] of (int e dx, int x e dx) with the
/// excess `e = sign(w) (|w| - w_t)^2` for `|w| > w_t`, else 0, `w = v + x r`.
#[inline]
fn gauss_legendre_2(lo: f64, hi: f64, v: f64, r: f64, w_t: f64) -> (f64, f64) {
    // Nodes +-1/sqrt(3), weights 1.
    const NODE: f64 = 0.577_350_269_189_625_8;
    let mid = 0.5 * (lo + hi);
    let half_width = 0.5 * (hi - lo);
    let (mut y, mut n) = (0.0, 0.0);
    for xi in [-NODE, NODE] {
        let x = mid + half_width * xi;
        let w = v + x * r;
        let over = w.abs() - w_t;
        if over > 0.0 {
            let e = over * over * w.signum();
            y += e;
            n += x * e;
        }
    }
    (half_width * y, half_width * n)
}

/// The speed through the water u_r used by the dynamics: `U` in
/// constant-speed mode (whatever `s.u` is), `s.u - u_c` otherwise.
#[inline]
pub fn relative_surge(
    hull: &HullCoefficients,
    nl: &NonlinearCoefficients,
    s: &HorizontalState,
    current_body: (f64, f64),
) -> f64 {
    match nl.surge_mode {
        SurgeMode::ConstantSpeed => hull.speed,
        SurgeMode::ConstantThrust => s.u - current_body.0,
    }
}

/// Time derivatives `(u_dot, v_dot, r_dot)` of the body-fixed absolute
/// velocities `s` for rudder angle `delta` (rad, positive gives a starboard
/// turn), body-frame current velocity `current_body = (u_c, v_c)` (m/s) and
/// external loads `external`.
///
/// Hydrodynamic forces act on the relative velocity `u_r = u - u_c`,
/// `v_r = v - v_c`; with `q = u_r / U`, the lift parts `Y_v,l`, ...
/// ([`LiftCoefficients`]) and the strip cross-flow drag `Y_cf`, `N_cf`
/// ([`cross_flow_drag`]):
///
/// ```text
/// (m - X_udot) u_r_dot = (m - Y_vdot) v_r r + X_uu u_r|u_r| + T                (Eq. 4, 11)
/// (m - Y_vdot) v_r_dot = -(m - X_udot) u_r r + q (Y_v,l v_r + Y_r,l r)
///                        + Y_cf + Y_delta q|q| delta + Y_ext                   (Eq. 5, 11)
/// (I_z - N_rdot) r_dot = (Y_vdot - X_udot) u_r v_r + q (N_v,l v_r + N_r,l r)
///                        + N_cf + N_delta q|q| delta + N_ext                   (Eq. 9, 11)
/// u_dot = u_r_dot + r v_c,   v_dot = v_r_dot - r u_c
/// ```
///
/// In [`SurgeMode::ConstantSpeed`] `u_r = U` and `u_r_dot = 0`, so
/// `u_dot = r v_c` (the rate at which `U + u_c` changes for an earth-fixed
/// current; zero without current), and `s.u` is not used. The current is
/// taken as fixed in the earth frame over the evaluation; if it varies, apply
/// [`constrain_surge`] after each step to keep `u = U + u_c`.
///
/// At `u_r = U` and small `v`, `r`, `delta` this is exactly Eq. 12 (see the
/// module docs). No allocation; for any explicit integrator.
pub fn derivatives(
    hull: &HullCoefficients,
    nl: &NonlinearCoefficients,
    s: &HorizontalState,
    delta: f64,
    current_body: (f64, f64),
    external: &Forces,
) -> HorizontalState {
    let (u_c, v_c) = current_body;
    let m = hull.mass;
    let u_r = relative_surge(hull, nl, s, current_body);
    let v_r = s.v - v_c;
    let r = s.r;
    let q = u_r / hull.speed;
    let rudder = q * q.abs() * delta;
    let lift = nl.lift_coefficients(hull);
    let (y_cf, n_cf) = cross_flow_drag(nl, hull.length, v_r, r);

    let u_r_dot = match nl.surge_mode {
        SurgeMode::ConstantSpeed => 0.0,
        SurgeMode::ConstantThrust => {
            // Rigid-body m v_r r plus added-mass Coriolis -Y_vdot v_r r (X_vr).
            let x = (m - hull.y_vdot) * v_r * r + nl.x_uu * u_r * u_r.abs() + nl.thrust(hull);
            x / nl.surge_inertia(hull)
        }
    };

    // Rigid-body -m u_r r plus added-mass Coriolis X_udot u_r r (Y_ura).
    let y = -(m - nl.x_udot) * u_r * r
        + q * (lift.y_v * v_r + lift.y_r * r)
        + y_cf
        + hull.y_delta * rudder
        + external.sway;
    // Munk moment (ideal fluid) plus lift, cross-flow drag and rudder.
    let n = nl.munk_coefficient(hull) * u_r * v_r
        + q * (lift.n_v * v_r + lift.n_r * r)
        + n_cf
        + hull.n_delta * rudder
        + external.yaw;

    HorizontalState {
        u: u_r_dot + r * v_c,
        v: y / hull.sway_inertia() - r * u_c,
        r: n / hull.total_yaw_inertia(),
    }
}

/// In [`SurgeMode::ConstantSpeed`], `s` with `u = U + u_c` (the constraint
/// `u_r = U`); otherwise `s` unchanged.
pub fn constrain_surge(
    hull: &HullCoefficients,
    nl: &NonlinearCoefficients,
    s: &HorizontalState,
    current_body: (f64, f64),
) -> HorizontalState {
    match nl.surge_mode {
        SurgeMode::ConstantSpeed => HorizontalState {
            u: hull.speed + current_body.0,
            ..*s
        },
        SurgeMode::ConstantThrust => *s,
    }
}

/// Earth-frame position rates (north_dot, east_dot), m/s, for heading `psi`
/// (rad, from north, clockwise) and body-fixed absolute velocities `s`
/// (Eq. 1 with theta = phi = 0).
#[inline]
pub fn position_rates(psi: f64, s: &HorizontalState) -> (f64, f64) {
    let (sin_psi, cos_psi) = libm::sincos(psi);
    position_rates_trig(sin_psi, cos_psi, s)
}

/// [`position_rates`] from `sin psi` and `cos psi`.
#[inline]
pub fn position_rates_trig(sin_psi: f64, cos_psi: f64, s: &HorizontalState) -> (f64, f64) {
    (s.u * cos_psi - s.v * sin_psi, s.u * sin_psi + s.v * cos_psi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hull::LinearHull;

    /// Test state: velocities, heading and earth-frame position.
    #[derive(Clone, Copy, Debug)]
    struct Full {
        s: HorizontalState,
        psi: f64,
        north: f64,
        east: f64,
    }

    impl Full {
        fn add(&self, k: &Full, f: f64) -> Full {
            Full {
                s: HorizontalState {
                    u: self.s.u + f * k.s.u,
                    v: self.s.v + f * k.s.v,
                    r: self.s.r + f * k.s.r,
                },
                psi: self.psi + f * k.psi,
                north: self.north + f * k.north,
                east: self.east + f * k.east,
            }
        }
    }

    /// Earth-frame current (north, east) in the body frame at heading psi.
    fn body_current(current_ned: (f64, f64), psi: f64) -> (f64, f64) {
        let (sin_psi, cos_psi) = libm::sincos(psi);
        (
            current_ned.0 * cos_psi + current_ned.1 * sin_psi,
            -current_ned.0 * sin_psi + current_ned.1 * cos_psi,
        )
    }

    fn full_derivative(
        hull: &HullCoefficients,
        nl: &NonlinearCoefficients,
        x: &Full,
        delta: f64,
        current_ned: (f64, f64),
    ) -> Full {
        let current = body_current(current_ned, x.psi);
        let d = derivatives(hull, nl, &x.s, delta, current, &Forces::default());
        let (north, east) = position_rates(x.psi, &x.s);
        Full {
            s: d,
            psi: x.s.r,
            north,
            east,
        }
    }

    fn rk4(
        hull: &HullCoefficients,
        nl: &NonlinearCoefficients,
        x: Full,
        delta: f64,
        current_ned: (f64, f64),
        dt: f64,
    ) -> Full {
        let f = |y: &Full| full_derivative(hull, nl, y, delta, current_ned);
        let k1 = f(&x);
        let k2 = f(&x.add(&k1, dt / 2.0));
        let k3 = f(&x.add(&k2, dt / 2.0));
        let k4 = f(&x.add(&k3, dt));
        x.add(&k1, dt / 6.0)
            .add(&k2, dt / 3.0)
            .add(&k3, dt / 3.0)
            .add(&k4, dt / 6.0)
    }

    /// Linear Eq. 12 (v, r) with RK4.
    fn linear_rk4(h: &LinearHull, v: f64, r: f64, delta: f64, dt: f64) -> (f64, f64) {
        let k1 = h.derivatives(v, r, delta);
        let k2 = h.derivatives(v + 0.5 * dt * k1.0, r + 0.5 * dt * k1.1, delta);
        let k3 = h.derivatives(v + 0.5 * dt * k2.0, r + 0.5 * dt * k2.1, delta);
        let k4 = h.derivatives(v + dt * k3.0, r + dt * k3.1, delta);
        (
            v + dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            r + dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }

    fn modes() -> [NonlinearCoefficients; 2] {
        let cs = NonlinearCoefficients::default();
        let ct = NonlinearCoefficients {
            surge_mode: SurgeMode::ConstantThrust,
            ..cs
        };
        [cs, ct]
    }

    fn start(hull: &HullCoefficients) -> Full {
        Full {
            s: HorizontalState::straight_running(hull, (0.0, 0.0)),
            psi: 0.0,
            north: 0.0,
            east: 0.0,
        }
    }

    #[test]
    fn defaults_are_valid_and_documented() {
        let hull = HullCoefficients::default();
        for nl in modes() {
            nl.validate(&hull).unwrap();
        }
        let nl = NonlinearCoefficients::default();
        assert!((nl.x_uu + 8.451).abs() < 1e-3, "{}", nl.x_uu);
        assert!(
            (nl.thrust(&hull) - 19.01).abs() < 1e-2,
            "{}",
            nl.thrust(&hull)
        );
        let (yvv, nrr) = nl.quadratic_drag_coefficients(&hull);
        assert!(
            (yvv + 318.8).abs() < 0.1 && (nrr + 326.5).abs() < 0.1,
            "{yvv} {nrr}"
        );
        let w_t = nl.cross_flow_onset_speed(&hull);
        assert!((w_t - 0.1004).abs() < 1e-4, "{w_t}");
        assert!((nl.n_r_cross_flow(&hull) + 54.61).abs() < 1e-2);
        assert_eq!(
            SurgeMode::from_parameter(1),
            Some(SurgeMode::ConstantThrust)
        );
        assert_eq!(
            SurgeMode::from_parameter(SurgeMode::ConstantSpeed.parameter()),
            Some(SurgeMode::ConstantSpeed)
        );
        assert_eq!(SurgeMode::from_parameter(2), None);
        let bad = NonlinearCoefficients { x_uu: 1.0, ..nl };
        assert!(bad.validate(&hull).unwrap_err().contains("X_uu"));
        let bad = NonlinearCoefficients {
            y_v_cross_flow: 1.0,
            ..nl
        };
        assert!(bad.validate(&hull).unwrap_err().contains("Y_vc"));
    }

    #[test]
    fn munk_moment_is_destabilising_and_inside_n_v() {
        let hull = HullCoefficients::default();
        let nl = NonlinearCoefficients::default();
        // (Y_vdot - X_udot) u v < 0 for v > 0: a sideslip to starboard turns
        // the bow to port, away from the velocity vector, increasing the sideslip.
        assert!(nl.munk_coefficient(&hull) < 0.0);
        let s = HorizontalState {
            v: 0.1,
            ..HorizontalState::straight_running(&hull, (0.0, 0.0))
        };
        let pure_munk = NonlinearCoefficients {
            cross_flow_drag_coefficient: 0.0,
            y_v_cross_flow: 0.0,
            ..nl
        };
        let ideal_hull = HullCoefficients {
            // Only the Munk moment left in yaw.
            n_v: pure_munk.munk_coefficient(&hull) * hull.speed,
            n_r: 0.0,
            n_delta: 0.0,
            ..hull
        };
        let d = derivatives(
            &ideal_hull,
            &pure_munk,
            &s,
            0.0,
            (0.0, 0.0),
            &Forces::default(),
        );
        assert!(d.r < 0.0, "{}", d.r);
        // Munk and lift parts add up to Eq. 12's totals: no double counting.
        let lift = nl.lift_coefficients(&hull);
        assert!((nl.munk_coefficient(&hull) * hull.speed + lift.n_v - hull.n_v).abs() < 1e-12);
        assert!((nl.x_udot * hull.speed + lift.y_r - hull.y_r).abs() < 1e-12);
        assert!((nl.y_v_cross_flow + lift.y_v - hull.y_v).abs() < 1e-12);
        assert!((nl.n_r_cross_flow(&hull) + lift.n_r - hull.n_r).abs() < 1e-12);
        // The fin and body lift moment is stabilising but smaller than the
        // Munk moment: statically unstable in yaw (N_v < 0), dynamically stable.
        assert!(lift.n_v > 0.0 && hull.n_v < 0.0);
        assert!((nl.munk_coefficient(&hull) * hull.speed + 358.3).abs() < 0.1);
    }

    /// The strip law of `cross_flow_drag`, for the brute-force reference.
    fn strip_law(nl: &NonlinearCoefficients, length: f64, w: f64) -> f64 {
        let k = nl.cross_flow_drag_density();
        let w_t = nl.y_v_cross_flow / (2.0 * length * k);
        if w.abs() <= w_t {
            nl.y_v_cross_flow / length * w
        } else {
            k * (w * w.abs() + w_t * w_t * w.signum())
        }
    }

    #[test]
    fn cross_flow_quadrature_is_exact() {
        let hull = HullCoefficients::default();
        let l = hull.length;
        for nl in [
            NonlinearCoefficients::default(),
            NonlinearCoefficients {
                y_v_cross_flow: 0.0,
                ..NonlinearCoefficients::default()
            },
        ] {
            let k = nl.cross_flow_drag_density();
            let w_t = nl.cross_flow_onset_speed(&hull);
            // Pure sway in closed form, below and above the onset.
            let (y, n) = cross_flow_drag(&nl, l, 0.05, 0.0);
            let expected = if 0.05 <= w_t {
                nl.y_v_cross_flow * 0.05
            } else {
                k * l * 0.0025
            };
            assert!(
                (y - expected).abs() < 1e-12 && n.abs() < 1e-12,
                "{y} {expected}"
            );
            let (y, n) = cross_flow_drag(&nl, l, -0.3, 0.0);
            assert!((y + k * l * (0.09 + w_t * w_t)).abs() < 1e-12 && n.abs() < 1e-12);
            if nl.y_v_cross_flow == 0.0 {
                // Plain quadratic drag: pure yaw in closed form.
                let (y, n) = cross_flow_drag(&nl, l, 0.0, -0.2);
                assert!(y.abs() < 1e-12 && (n - k * (-0.04) * l.powi(4) / 32.0).abs() < 1e-12);
            }
            // General case, cross terms included, against a fine midpoint sum.
            for (v, r) in [
                (-0.0425, 0.032),
                (0.5, 0.4),
                (-0.3, 0.2),
                (0.1, -0.01),
                (1e-3, 2.0),
                (0.0, 0.1),
                (0.09, 0.0),
            ] {
                let (y, n) = cross_flow_drag(&nl, l, v, r);
                let strips = 200_000;
                let dx = l / strips as f64;
                let (mut ys, mut ns) = (0.0, 0.0);
                for i in 0..strips {
                    let x = -l / 2.0 + (i as f64 + 0.5) * dx;
                    let f = strip_law(&nl, l, v + x * r);
                    ys += f * dx;
                    ns += x * f * dx;
                }
                let scale = k.abs() * l * (v.abs() + r.abs() * l).powi(2) + 1e-3;
                assert!((y - ys).abs() < 1e-8 * scale, "{v} {r}: {y} {ys}");
                assert!((n - ns).abs() < 1e-8 * scale * l, "{v} {r}: {n} {ns}");
            }
        }
    }

    #[test]
    fn small_motions_reduce_to_eq_12() {
        let hull = HullCoefficients::default();
        let lin = LinearHull::new(&hull);
        let plain_quadratic = NonlinearCoefficients {
            y_v_cross_flow: 0.0,
            ..NonlinearCoefficients::default()
        };
        let cases = [
            (1e-4, 0.0, 0.0),
            (0.0, 1e-4, 0.0),
            (0.0, 0.0, 1e-4),
            (1e-4, -7e-5, 2e-4),
            // Below the cross-flow onset everywhere on the hull (|v| + |r| L/2 < w_t).
            (-0.04, 0.03, 0.0349),
        ];
        for nl in modes() {
            let s0 = HorizontalState::straight_running(&hull, (0.0, 0.0));
            for (v, r, delta) in cases {
                let s = HorizontalState { v, r, ..s0 };
                let (v_dot, r_dot) = lin.derivatives(v, r, delta);
                // Default model: exactly Eq. 12 below the onset.
                let d = derivatives(&hull, &nl, &s, delta, (0.0, 0.0), &Forces::default());
                let tol = 1e-12 * (v_dot.abs() + r_dot.abs());
                assert!(
                    (d.v - v_dot).abs() <= tol,
                    "{v} {r} {delta}: {} {v_dot}",
                    d.v
                );
                assert!(
                    (d.r - r_dot).abs() <= tol,
                    "{v} {r} {delta}: {} {r_dot}",
                    d.r
                );
                // Second-order surge change only.
                assert!(d.u.abs() <= 2.0 * (v * v + r * r), "{}", d.u);
                // Plain quadratic strip drag: Eq. 12 up to the quadratic terms.
                if v.abs() + r.abs() + delta.abs() < 1e-3 {
                    let nq = NonlinearCoefficients {
                        surge_mode: nl.surge_mode,
                        ..plain_quadratic
                    };
                    let d = derivatives(&hull, &nq, &s, delta, (0.0, 0.0), &Forces::default());
                    assert!((d.v - v_dot).abs() <= 1e-3 * v_dot.abs(), "{} {v_dot}", d.v);
                    assert!((d.r - r_dot).abs() <= 1e-3 * r_dot.abs(), "{} {r_dot}", d.r);
                }
            }
            // Jacobian at straight running by central differences equals Eq. 12.
            let h = 1e-7;
            for (dv, dr, dd) in [(h, 0.0, 0.0), (0.0, h, 0.0), (0.0, 0.0, h)] {
                let plus = HorizontalState { v: dv, r: dr, ..s0 };
                let minus = HorizontalState {
                    v: -dv,
                    r: -dr,
                    ..s0
                };
                let dp = derivatives(&hull, &nl, &plus, dd, (0.0, 0.0), &Forces::default());
                let dm = derivatives(&hull, &nl, &minus, -dd, (0.0, 0.0), &Forces::default());
                let col = ((dp.v - dm.v) / (2.0 * h), (dp.r - dm.r) / (2.0 * h));
                let lin_col = lin.derivatives(dv / h, dr / h, dd / h);
                assert!(
                    (col.0 - lin_col.0).abs() < 1e-7 && (col.1 - lin_col.1).abs() < 1e-7,
                    "{col:?} {lin_col:?}"
                );
            }
            // Above the onset the excess drag appears, exactly k L (|v| - w_t)^2 in pure sway.
            let v = 0.3;
            let s = HorizontalState { v, ..s0 };
            let d = derivatives(&hull, &nl, &s, 0.0, (0.0, 0.0), &Forces::default());
            let w_t = nl.cross_flow_onset_speed(&hull);
            let excess = nl.cross_flow_drag_density() * hull.length * (v - w_t).powi(2);
            let (v_dot, _) = lin.derivatives(v, 0.0, 0.0);
            assert!((d.v - v_dot - excess / hull.sway_inertia()).abs() < 1e-12);
        }
    }

    #[test]
    fn external_loads_enter_like_the_linear_plant() {
        let hull = HullCoefficients::default();
        let nl = NonlinearCoefficients::default();
        let s = HorizontalState::straight_running(&hull, (0.0, 0.0));
        let f = Forces {
            sway: 10.0,
            yaw: -5.0,
        };
        let d = derivatives(&hull, &nl, &s, 0.0, (0.0, 0.0), &f);
        assert!((d.v - 10.0 / hull.sway_inertia()).abs() < 1e-15);
        assert!((d.r + 5.0 / hull.total_yaw_inertia()).abs() < 1e-15);
    }

    #[test]
    fn two_degree_step_tracks_the_linear_yaw_rate() {
        let hull = HullCoefficients::default();
        let lin = LinearHull::new(&hull);
        let delta = 2f64.to_radians();
        let r_steady = hull.nomoto().gain * delta;
        let dt = 0.01;
        for nl in modes() {
            let mut x = start(&hull);
            let (mut v_l, mut r_l) = (0.0, 0.0);
            let mut max_dev: f64 = 0.0;
            for i in 1..=6000 {
                x = rk4(&hull, &nl, x, delta, (0.0, 0.0), dt);
                (v_l, r_l) = linear_rk4(&lin, v_l, r_l, delta, dt);
                if i as f64 * dt >= 1.0 {
                    max_dev = max_dev.max((x.s.r - r_l).abs() / r_steady);
                }
            }
            let steady_dev = (x.s.r - r_steady) / r_steady;
            eprintln!(
                "{:?}: 2 deg step: r_nl(60 s) = {:.5} rad/s, r_lin = {:.5}, steady dev {:.2} %, max dev {:.2} %, u = {:.4}",
                nl.surge_mode,
                x.s.r,
                r_l,
                100.0 * steady_dev,
                100.0 * max_dev,
                x.s.u
            );
            assert!(steady_dev.abs() < 0.05, "{steady_dev}");
            assert!(max_dev < 0.05, "{max_dev}");
            assert!(x.s.r > 0.0, "positive rudder turns to starboard");
        }
    }

    #[test]
    fn full_rudder_turns_steadily() {
        let hull = HullCoefficients::default();
        let delta = 25f64.to_radians();
        let dt = 0.01;
        for nl in modes() {
            let mut x = start(&hull);
            let mut r_at_250 = 0.0;
            let mut u_min = f64::INFINITY;
            for i in 1..=30_000 {
                x = rk4(&hull, &nl, x, delta, (0.0, 0.0), dt);
                let s = x.s;
                assert!(
                    s.u.is_finite()
                        && s.v.is_finite()
                        && s.r.is_finite()
                        && x.north.is_finite()
                        && x.east.is_finite()
                );
                assert!(
                    s.u > 0.0
                        && s.u < 2.0 * hull.speed
                        && s.v.abs() < hull.speed
                        && s.r.abs() < 1.0,
                    "{i}: {s:?}"
                );
                u_min = u_min.min(s.u);
                if i == 25_000 {
                    r_at_250 = s.r;
                }
            }
            let s = x.s;
            let d = derivatives(&hull, &nl, &s, delta, (0.0, 0.0), &Forces::default());
            let radius = libm::hypot(s.u, s.v) / s.r;
            eprintln!(
                "{:?}: 25 deg: r = {:.4} rad/s ({:.2} deg/s), linear K delta = {:.4}, u = {:.3}, v = {:.3}, drift {:.1} deg, radius {:.2} m, u_min {:.3}",
                nl.surge_mode,
                s.r,
                s.r.to_degrees(),
                hull.nomoto().gain * delta,
                s.u,
                s.v,
                libm::atan2(-s.v, s.u).to_degrees(),
                radius,
                u_min
            );
            assert!(s.r > 0.0);
            assert!((s.r - r_at_250).abs() < 1e-6, "{} {r_at_250}", s.r);
            assert!(
                d.u.abs() < 1e-6 && d.v.abs() < 1e-6 && d.r.abs() < 1e-6,
                "{d:?}"
            );
            // A steady circle: the position stays within the turning circle around its centre.
            assert!(
                libm::hypot(x.north, x.east) < 2.5 * radius,
                "{} {}",
                x.north,
                x.east
            );
        }
    }

    #[test]
    fn straight_running_in_a_current_drifts_with_the_water() {
        let hull = HullCoefficients::default();
        let current_ned = (0.25, 0.433); // 0.5 m/s towards 60 deg
        let dt = 0.01;
        for nl in modes() {
            // Start heading north, not yet drifting sideways (v = 0); at the
            // speed U through the water in constant-speed mode, U over the
            // ground in constant-thrust mode.
            let mut x = start(&hull);
            x.s = constrain_surge(&hull, &nl, &x.s, body_current(current_ned, 0.0));
            for _ in 0..30_000 {
                x = rk4(&hull, &nl, x, 0.0, current_ned, dt);
            }
            let (u_c, v_c) = body_current(current_ned, x.psi);
            let u_r = relative_surge(&hull, &nl, &x.s, (u_c, v_c));
            eprintln!(
                "{:?}: current: v_r = {:.2e}, r = {:.2e}, u_r - U = {:.2e}, heading change {:.2} deg",
                nl.surge_mode,
                x.s.v - v_c,
                x.s.r,
                u_r - hull.speed,
                x.psi.to_degrees()
            );
            assert!((x.s.v - v_c).abs() < 1e-6, "v_r = {}", x.s.v - v_c);
            assert!(x.s.r.abs() < 1e-6, "r = {}", x.s.r);
            assert!((u_r - hull.speed).abs() < 1e-6, "u_r = {u_r}");
            // Over the ground: the speed U along the heading plus the current.
            let (n_dot, e_dot) = position_rates(x.psi, &x.s);
            let (sin_psi, cos_psi) = libm::sincos(x.psi);
            assert!((n_dot - hull.speed * cos_psi - current_ned.0).abs() < 1e-6);
            assert!((e_dot - hull.speed * sin_psi - current_ned.1).abs() < 1e-6);
            // u_dot = r v_c kept u = U + u_c while the body turned in the current.
            assert!((x.s.u - hull.speed - u_c).abs() < 1e-6, "{} {u_c}", x.s.u);
        }
    }

    #[test]
    fn rudder_response_is_symmetric() {
        let hull = HullCoefficients::default();
        for nl in modes() {
            let s = HorizontalState {
                u: 1.3,
                v: 0.2,
                r: -0.1,
            };
            let m = HorizontalState {
                u: 1.3,
                v: -0.2,
                r: 0.1,
            };
            let a = derivatives(&hull, &nl, &s, 0.3, (0.0, 0.0), &Forces::default());
            let b = derivatives(&hull, &nl, &m, -0.3, (0.0, 0.0), &Forces::default());
            assert!(
                (a.u - b.u).abs() < 1e-15 && (a.v + b.v).abs() < 1e-15 && (a.r + b.r).abs() < 1e-15
            );
        }
    }

    #[test]
    fn constant_thrust_settles_at_the_balancing_speed() {
        let hull = HullCoefficients::default();
        let nl = NonlinearCoefficients {
            surge_mode: SurgeMode::ConstantThrust,
            thrust: Some(40.0),
            ..NonlinearCoefficients::default()
        };
        let mut x = start(&hull);
        for _ in 0..20_000 {
            x = rk4(&hull, &nl, x, 0.0, (0.0, 0.0), 0.01);
        }
        let expected = (40.0 / -nl.x_uu).sqrt();
        assert!((x.s.u - expected).abs() < 1e-6, "{} {expected}", x.s.u);
    }
}
