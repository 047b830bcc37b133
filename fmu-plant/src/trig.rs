//! sin and cos of the heading and of the current's direction inside the RK4
//! sub-steps: one `sin_cos` per angle and grid point, the nearby angles of
//! the four stages by a rotation polynomial.

/// (sin, cos) of `angle - psi` from the trig of `angle` and the heading's.
#[inline]
pub(crate) fn relative(direction: &Trig, angle: f64, sin_psi: f64, cos_psi: f64) -> (f64, f64) {
    let (sin_d, cos_d) = direction.at(angle);
    (
        sin_d * cos_psi - cos_d * sin_psi,
        cos_d * cos_psi + sin_d * sin_psi,
    )
}

/// Offsets below this use the rotation polynomial of [`Trig::at`], rad.
const SMALL_ANGLE: f64 = 0.02;

/// sin and cos of one angle, from which those of nearby angles follow by a
/// rotation: inside an RK4 sub-step the heading and the current's direction
/// move by `|r| dt`, well under [`SMALL_ANGLE`], so one `sin_cos` per angle
/// and sub-step serves all four stages (instead of eight calls).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trig {
    angle: f64,
    sin: f64,
    cos: f64,
}

/// Bases of the cached [`Trig`]s lie on this grid (rad, exact in binary):
/// the base is a function of the angle only, so a restored instance computes
/// bit-identical values whatever its cache held.
const TRIG_GRID: f64 = 128.0;

/// sin and cos at the grid point nearest `angle`, recomputed only when the
/// grid point changes (every 1/128 rad of travel: about every 0.45 s in a
/// 1 deg/s turn, and practically never for the current's direction).
#[derive(Clone, Copy, Debug)]
pub struct TrigCache(Trig);

impl Default for TrigCache {
    fn default() -> Self {
        TrigCache(Trig {
            angle: f64::NAN,
            sin: f64::NAN,
            cos: f64::NAN,
        })
    }
}

/// A cache is derived data: equal plants may hold different caches.
impl PartialEq for TrigCache {
    fn eq(&self, _: &TrigCache) -> bool {
        true
    }
}

impl TrigCache {
    #[inline]
    pub(crate) fn near(&mut self, angle: f64) -> Trig {
        let base = (angle * TRIG_GRID).round() / TRIG_GRID;
        if base.to_bits() != self.0.angle.to_bits() {
            self.0 = Trig::new(base);
        }
        self.0
    }
}

impl Trig {
    #[inline]
    fn new(angle: f64) -> Trig {
        let (sin, cos) = libm::sincos(angle);
        Trig { angle, sin, cos }
    }

    /// (sin, cos) of `angle`: the rotation by `d = angle - self.angle` with
    /// Taylor polynomials whose truncation error (`d^9/9!`, `d^10/10!`) is far
    /// below an ulp for `|d| < SMALL_ANGLE`; `sin_cos` beyond.
    #[inline]
    pub(crate) fn at(&self, angle: f64) -> (f64, f64) {
        let d = angle - self.angle;
        if d.abs() >= SMALL_ANGLE {
            return libm::sincos(angle);
        }
        // Horner in d^2 with the reciprocal factorials (multiplications only).
        const S: [f64; 4] = [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0];
        const C: [f64; 5] = [1.0, -0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0];
        let d2 = d * d;
        let sin_d = d * (S[0] + d2 * (S[1] + d2 * (S[2] + d2 * S[3])));
        let cos_d = C[0] + d2 * (C[1] + d2 * (C[2] + d2 * (C[3] + d2 * C[4])));
        (
            self.sin * cos_d + self.cos * sin_d,
            self.cos * cos_d - self.sin * sin_d,
        )
    }
}
