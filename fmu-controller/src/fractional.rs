//! Fractional-order operators for the FOADRC feedback law (paper §3.3)
//!
//! ```text
//! delta_r0 = K_fp e1 + K_fi D^-lambda e1 + K_fd D^mu e2
//! ```
//!
//! sampled every `h` seconds. There are two interchangeable discretisations
//! of `D^alpha` (`alpha > 0` is a derivative, `alpha < 0` an integral):
//!
//! * [`GrunwaldLetnikov`]: the short-memory Grünwald–Letnikov sum (Eq. 20-23)
//!
//!   ```text
//!   D^alpha x(t_k) ~ h^-alpha sum_{i=0}^{L-1} w_i x_{k-i},
//!   w_i = (-1)^i binom(alpha, i)                      (Eq. 22)
//!   w_0 = 1,  w_i = (1 - (alpha + 1) / i) w_{i-1}     (Eq. 23)
//!   ```
//!
//!   Eq. 21 with the sum cut to the `L` newest samples (Podlubny's
//!   "short-memory principle"). The weights are computed once and the samples
//!   sit in a ring buffer allocated once, so an update costs `L`
//!   multiply-adds and never allocates. Because the memory is finite, a
//!   fractional *integral* of a constant saturates at
//!   `T_L^lambda / Gamma(1 + lambda)` with `T_L = L h`: it has no true
//!   integral action (in the FOADRC the ESO supplies that).
//! * [`Oustaloup`]: Oustaloup's recursive approximation (Oustaloup et al.,
//!   "Frequency-band complex noninteger differentiator: characterization and
//!   synthesis", IEEE TCAS-I 47(1), 2000; Oustaloup, *La commande CRONE*,
//!   1991), a cascade of first-order sections whose corner frequencies are
//!   spread geometrically over a band `[w_low, w_high]`, each discretised by
//!   the bilinear (Tustin) map. It costs about 5 flops per section and has a
//!   fixed, small state.
//!
//! [`FractionalOperator`] wraps either kind behind one type, selected by
//! [`FractionalMethod`].
//!
//! Measured accuracy at `h = 0.01` s (max error over `t` in 100-200 s, input
//! `sin t` from `t = 0`; reference the exact Riemann–Liouville value from 0,
//! which is what the Grünwald–Letnikov sum with full memory converges to, and
//! in brackets the steady state `sin(t + alpha pi / 2)`; see the tests):
//!
//! | operator                      | `D^0.5 sin`      | `D^-0.5 sin`   |
//! |-------------------------------|------------------|----------------|
//! | GL, `L = 100`                 | 0.172 (0.172)    | 0.533 (0.478)  |
//! | GL, `L = 1000`                | 0.0085 (0.0082)  | 0.231 (0.175)  |
//! | GL, `L = 10000`               | 0.0031 (0.0028)  | 0.113 (0.057)  |
//! | Oustaloup, `N = 9`, default   | 0.0039 (0.0041)  | 0.0048 (0.058) |
//!
//! The steady state differs from the exact value by the memory tail of the
//! fractional integral, `~ t^-0.5 / Gamma(0.5)` (0.056 at 100 s).

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

/// Number of first-order sections of the default Oustaloup approximation.
pub const OUSTALOUP_DEFAULT_N: usize = 9;
/// Lower edge of the default Oustaloup band, rad/s (time scales up to
/// `1 / w_low`, about 3 h, are represented).
pub const OUSTALOUP_DEFAULT_W_LOW: f64 = 1e-4;

/// Default Oustaloup band `[w_low, w_high]` for sample period `h`:
/// `[1e-4, pi / h]` rad/s, i.e. up to the Nyquist frequency
/// (`[1e-4, 314.16]` at `h = 0.01`).
///
/// Why not the symmetric `[1e-3, 1e3]` (best frequency-domain fit around
/// 1 rad/s)? Started from rest, `D^-0.5 sin` keeps a memory tail
/// `~ t^-0.5 / Gamma(0.5)` (0.056 at 100 s) that a rational approximation
/// reproduces only for `t << 1 / w_low`; with `w_low = 1e-3` the D^-0.5 error
/// at 100-200 s is 0.0089, with `1e-4` it is 0.0048. Above `pi / h` there is
/// no signal to approximate, so `w_high = pi / h` spends the sections where
/// they matter.
pub fn oustaloup_default_band(h: f64) -> (f64, f64) {
    (OUSTALOUP_DEFAULT_W_LOW, std::f64::consts::PI / h)
}

/// Default Grünwald–Letnikov memory in samples (10 s at h = 0.01 s).
pub const GL_DEFAULT_MEMORY: usize = 1000;

/// Grünwald–Letnikov weights `w_i = (-1)^i binom(order, i)`, `i < len`, by
/// the recursion of Eq. 23: `w_0 = 1`, `w_i = (1 - (order + 1) / i) w_{i-1}`.
pub fn gl_weights(order: f64, len: usize) -> Vec<f64> {
    let mut w = Vec::with_capacity(len);
    let mut wi = 1.0;
    for i in 0..len {
        if i > 0 {
            wi *= 1.0 - (order + 1.0) / i as f64;
        }
        w.push(wi);
    }
    w
}

/// Dot product written for auto-vectorisation: sixteen independent
/// accumulators (floating-point addition is not associative, so a plain
/// `zip().sum()` is a serial dependency chain; sixteen keep eight SSE2 or
/// four AVX registers busy through the add latency), combined pairwise at
/// the end. Every accumulator is one lane whatever the vector width, and the
/// summation order depends only on the slice contents, so equal inputs give
/// bit-identical results on every x86-64 CPU.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    const LANES: usize = 16;
    let ca = a.chunks_exact(LANES);
    let cb = b.chunks_exact(LANES);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut acc = [0.0f64; LANES];
    for (x, y) in ca.zip(cb) {
        // Fixed-size chunks: LLVM then keeps accumulator pair `j, j + 1` in
        // one register (on slices it shuffled lanes across registers).
        let x: &[f64; LANES] = x.try_into().expect("chunks_exact gives LANES values");
        let y: &[f64; LANES] = y.try_into().expect("chunks_exact gives LANES values");
        for j in 0..LANES {
            acc[j] += x[j] * y[j];
        }
    }
    for (slot, (x, y)) in acc.iter_mut().zip(ra.iter().zip(rb)) {
        *slot += x * y;
    }
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for j in 0..width {
            acc[j] += acc[j + width];
        }
    }
    acc[0]
}

/// Short-memory Grünwald–Letnikov operator `D^alpha` (Eq. 21-23):
/// `alpha > 0` a derivative, `alpha < 0` an integral, `alpha = 0` the
/// identity, with `L` samples of memory (`T_L = L h` seconds).
///
/// `update(x_k)` returns `h^-alpha sum_{i<L} w_i x_{k-i}`, the samples
/// before the first update (and before the last [`reset`](Self::reset))
/// being zero, i.e. the operator starts from rest at its first sample.
///
/// Storage: the weights reversed (`w_{L-1}, ..., w_0`) and the history as a
/// doubled ring buffer of length `2L` (every sample written twice, at `p`
/// and `p + L`), so the `L` newest samples are always one contiguous
/// oldest-first slice and the update is one vectorisable dot product.
#[derive(Clone, Debug, PartialEq)]
pub struct GrunwaldLetnikov {
    order: f64,
    /// `w_{L-1}, ..., w_1, w_0` (oldest sample's weight first).
    weights_rev: Vec<f64>,
    /// Doubled history, `2L` samples.
    buf: Vec<f64>,
    /// Slot of the newest sample, in `0..L`; the window is
    /// `buf[head + 1..=head + L]`, oldest first.
    head: usize,
    /// `h^-alpha`.
    scale: f64,
}

impl GrunwaldLetnikov {
    /// Operator of order `order` with `memory` samples (at least one) at
    /// sample period `h` seconds. Allocates the weights and history here,
    /// once.
    ///
    /// # Panics
    /// If `h` is not finite and positive or `order` is not finite.
    pub fn new(order: f64, memory: usize, h: f64) -> Self {
        assert!(h.is_finite() && h > 0.0, "sample period must be > 0");
        assert!(order.is_finite(), "fractional order must be finite");
        let l = memory.max(1);
        let mut weights_rev = gl_weights(order, l);
        weights_rev.reverse();
        GrunwaldLetnikov {
            order,
            weights_rev,
            buf: vec![0.0; 2 * l],
            head: l - 1,
            scale: libm::pow(h, -order),
        }
    }

    /// Forget the history (all past samples zero).
    pub fn reset(&mut self) {
        self.buf.fill(0.0);
        self.head = self.memory() - 1;
    }

    /// Push the newest sample `x` and return `h^-alpha sum_{i<L} w_i x_{k-i}`.
    /// Allocation-free; `L` multiply-adds.
    #[inline]
    pub fn update(&mut self, x: f64) -> f64 {
        let l = self.weights_rev.len();
        self.head = if self.head + 1 == l { 0 } else { self.head + 1 };
        self.buf[self.head] = x;
        self.buf[self.head + l] = x;
        let window = &self.buf[self.head + 1..=self.head + l];
        self.scale * dot(&self.weights_rev, window)
    }

    /// Memory length `L` in samples.
    pub fn memory(&self) -> usize {
        self.weights_rev.len()
    }

    /// Order `alpha`.
    pub fn order(&self) -> f64 {
        self.order
    }

    /// The weights `w_0, w_1, ..., w_{L-1}` (Eq. 23), newest sample's first.
    pub fn weights(&self) -> impl Iterator<Item = f64> + '_ {
        self.weights_rev.iter().rev().copied()
    }

    /// The last output, recomputed from the history without pushing a sample
    /// (0 after construction or reset).
    pub fn output(&self) -> f64 {
        let l = self.memory();
        self.scale * dot(&self.weights_rev, &self.buf[self.head + 1..=self.head + l])
    }

    /// The stored samples, newest first (`x_k, x_{k-1}, ...`).
    pub fn history(&self) -> impl Iterator<Item = f64> + '_ {
        let l = self.memory();
        self.buf[self.head + 1..=self.head + l]
            .iter()
            .rev()
            .copied()
    }
}

/// Oustaloup's recursive approximation of `s^alpha` over `[w_low, w_high]`
/// rad/s with `N` first-order sections (Oustaloup et al. 2000, there for
/// `N = 2n + 1` and generalised to any `N`):
///
/// ```text
/// s^alpha ~ K prod_{k=1}^{N} (s + z_k) / (s + p_k),   K = w_high^alpha,
/// z_k = w_low (w_high / w_low)^((2k - 1 - alpha) / (2N)),
/// p_k = w_low (w_high / w_low)^((2k - 1 + alpha) / (2N)),
/// ```
///
/// so the gain is `w_low^alpha` at DC and `w_high^alpha` at high frequency.
/// Each section is discretised by the bilinear (Tustin) map
/// `s = (2/h)(1 - z^-1)/(1 + z^-1)` without prewarping (at the signal
/// frequencies of interest, far below the Nyquist frequency `pi/h`, the
/// frequency warping is negligible: `tan(w h/2) / (w h/2) - 1 = 8e-6` at
/// 1 rad/s and `h = 0.01`; corners above `2/h` are allowed and stay stable)
/// and run in transposed direct form II, one state per section:
/// `y = b0 x + v`, `v <- b1 x - a1 y`. Cost: `3N + 1` multiplies and `2N`
/// adds per update (28 + 18 = 46 flops for `N = 9`).
#[derive(Clone, Debug, PartialEq)]
pub struct Oustaloup {
    order: f64,
    gain: f64,
    /// Per section `[b0, b1, a1]`.
    coeffs: Vec<[f64; 3]>,
    state: Vec<f64>,
}

impl Oustaloup {
    /// Approximation of `D^order` with `n` sections (clamped to at least 1)
    /// over `[w_low, w_high]` rad/s at sample period `h` s.
    ///
    /// # Panics
    /// If `h` is not finite and positive, `order` is not finite, or the band
    /// is not `0 < w_low < w_high < inf`.
    pub fn new(order: f64, n: usize, w_low: f64, w_high: f64, h: f64) -> Self {
        assert!(h.is_finite() && h > 0.0, "sample period must be > 0");
        assert!(order.is_finite(), "fractional order must be finite");
        assert!(
            w_low > 0.0 && w_high > w_low && w_high.is_finite(),
            "Oustaloup band must satisfy 0 < w_low < w_high"
        );
        let n = n.max(1);
        let ratio = w_high / w_low;
        let c = 2.0 / h;
        let coeffs = (1..=n)
            .map(|k| {
                let k = k as f64;
                let nn = 2.0 * n as f64;
                let z = w_low * libm::pow(ratio, (2.0 * k - 1.0 - order) / nn);
                let p = w_low * libm::pow(ratio, (2.0 * k - 1.0 + order) / nn);
                // (s + z)/(s + p), s = c (1 - q)/(1 + q), q = z^-1:
                // ((c + z) + (z - c) q) / ((c + p) + (p - c) q).
                let d = c + p;
                [(c + z) / d, (z - c) / d, (p - c) / d]
            })
            .collect();
        Oustaloup {
            order,
            gain: libm::pow(w_high, order),
            coeffs,
            state: vec![0.0; n],
        }
    }

    /// [`new`](Self::new) with `N = 9` over [`oustaloup_default_band`]
    /// (`[1e-4, pi / h]` rad/s).
    pub fn with_default_band(order: f64, h: f64) -> Self {
        let (w_low, w_high) = oustaloup_default_band(h);
        Self::new(order, OUSTALOUP_DEFAULT_N, w_low, w_high, h)
    }

    /// Zero the section states (start from rest).
    pub fn reset(&mut self) {
        self.state.fill(0.0);
    }

    /// Push the newest sample `x` and return the filter output.
    /// Allocation-free.
    #[inline]
    pub fn update(&mut self, x: f64) -> f64 {
        let mut u = x;
        for ([b0, b1, a1], v) in self.coeffs.iter().zip(self.state.iter_mut()) {
            let y = b0 * u + *v;
            *v = b1 * u - a1 * y;
            u = y;
        }
        self.gain * u
    }

    /// Order `alpha`.
    pub fn order(&self) -> f64 {
        self.order
    }

    /// Number of sections `N` (also the state length).
    pub fn sections(&self) -> usize {
        self.coeffs.len()
    }
}

/// Which discretisation of `D^alpha` the controller uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FractionalMethod {
    /// Short-memory Grünwald–Letnikov sum (Eq. 21-23), the paper's method.
    #[default]
    GrunwaldLetnikov,
    /// Oustaloup recursive approximation.
    Oustaloup,
}

impl FractionalMethod {
    /// Integer code for a model parameter: 0 = Grünwald–Letnikov,
    /// 1 = Oustaloup.
    pub fn code(self) -> i32 {
        match self {
            FractionalMethod::GrunwaldLetnikov => 0,
            FractionalMethod::Oustaloup => 1,
        }
    }

    /// Inverse of [`code`](Self::code); `None` for unknown codes.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(FractionalMethod::GrunwaldLetnikov),
            1 => Some(FractionalMethod::Oustaloup),
            _ => None,
        }
    }
}

/// One fractional operator of either kind behind one type.
#[derive(Clone, Debug, PartialEq)]
pub enum FractionalOperator {
    GrunwaldLetnikov(GrunwaldLetnikov),
    Oustaloup(Oustaloup),
}

impl FractionalOperator {
    /// `D^order` at sample period `h`: a Grünwald–Letnikov operator with
    /// `memory` samples, or the default Oustaloup approximation (`N = 9`
    /// over `[1e-4, pi / h]` rad/s; `memory` unused).
    pub fn new(method: FractionalMethod, order: f64, memory: usize, h: f64) -> Self {
        match method {
            FractionalMethod::GrunwaldLetnikov => {
                FractionalOperator::GrunwaldLetnikov(GrunwaldLetnikov::new(order, memory, h))
            }
            FractionalMethod::Oustaloup => {
                FractionalOperator::Oustaloup(Oustaloup::with_default_band(order, h))
            }
        }
    }

    /// The method of this operator.
    pub fn method(&self) -> FractionalMethod {
        match self {
            FractionalOperator::GrunwaldLetnikov(_) => FractionalMethod::GrunwaldLetnikov,
            FractionalOperator::Oustaloup(_) => FractionalMethod::Oustaloup,
        }
    }

    /// Order `alpha`.
    pub fn order(&self) -> f64 {
        match self {
            FractionalOperator::GrunwaldLetnikov(op) => op.order(),
            FractionalOperator::Oustaloup(op) => op.order(),
        }
    }

    /// Start from rest.
    pub fn reset(&mut self) {
        match self {
            FractionalOperator::GrunwaldLetnikov(op) => op.reset(),
            FractionalOperator::Oustaloup(op) => op.reset(),
        }
    }

    /// Push the newest sample and return the output. Allocation-free.
    #[inline]
    pub fn update(&mut self, x: f64) -> f64 {
        match self {
            FractionalOperator::GrunwaldLetnikov(op) => op.update(x),
            FractionalOperator::Oustaloup(op) => op.update(x),
        }
    }
}

/// The ring position and one copy of the history (the buffer holds it
/// twice); the weights follow from the parameters. A history of another
/// length (another `foadrc_memory`) is refused.
impl Persist for GrunwaldLetnikov {
    fn save(&self, w: &mut StateWriter) {
        w.u64(self.head as u64);
        w.f64_slice(&self.buf[..self.memory()]);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let l = self.memory();
        let head = r.u64("GL ring position")?;
        if head >= l as u64 {
            return Err(StateError(format!(
                "GL ring position {head} is outside a memory of {l} samples"
            )));
        }
        let (first, second) = self.buf.split_at_mut(l);
        r.f64_slice_into("GL history", first)?;
        second.copy_from_slice(first);
        self.head = head as usize;
        Ok(())
    }
}

/// The section states; the coefficients follow from the parameters. A state
/// with another number of sections is refused.
impl Persist for Oustaloup {
    fn save(&self, w: &mut StateWriter) {
        w.f64_slice(&self.state);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        r.f64_slice_into("Oustaloup section states", &mut self.state)
    }
}

impl Persist for FractionalOperator {
    fn save(&self, w: &mut StateWriter) {
        match self {
            FractionalOperator::GrunwaldLetnikov(op) => op.save(w),
            FractionalOperator::Oustaloup(op) => op.save(w),
        }
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        match self {
            FractionalOperator::GrunwaldLetnikov(op) => op.load(r),
            FractionalOperator::Oustaloup(op) => op.load(r),
        }
    }
}

impl From<GrunwaldLetnikov> for FractionalOperator {
    fn from(op: GrunwaldLetnikov) -> Self {
        FractionalOperator::GrunwaldLetnikov(op)
    }
}

impl From<Oustaloup> for FractionalOperator {
    fn from(op: Oustaloup) -> Self {
        FractionalOperator::Oustaloup(op)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved, with_nan_at};
    use std::f64::consts::{FRAC_PI_2, PI};

    const H: f64 = 0.01;
    /// Samples 0..=N_END cover t in [0, 200] s; errors are taken for t >= 100 s.
    const N_END: usize = 20_000;
    const N_START: usize = 10_000;

    /// Exact Riemann–Liouville (= Grünwald–Letnikov-from-0) values of
    /// `D^0.5 sin` and `D^-0.5 sin` at `t_k = k h`, `k = 0..=n`.
    ///
    /// With `F_c(x) = int_0^x cos s^2 ds`, `F_s(x) = int_0^x sin s^2 ds` and
    /// `tau = s^2` in the RL integral:
    /// `I^0.5 sin t = (2/sqrt(pi)) (sin t F_c(sqrt t) - cos t F_s(sqrt t))`,
    /// `D^0.5 sin t = I^0.5 cos t = (2/sqrt(pi)) (cos t F_c + sin t F_s)`
    /// (sin 0 = 0, so RL and Caputo agree). Both tend to `sin(t +- pi/4)`;
    /// `I^0.5 sin` keeps a tail `~ t^-0.5 / Gamma(0.5)` (0.056 at 100 s).
    /// The Fresnel integrals are accumulated step by step with Simpson's rule.
    fn exact_half_order(n: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut fc, mut fs) = (0.0, 0.0);
        let mut s_prev = 0.0f64;
        let k2 = 2.0 / PI.sqrt();
        let mut d = Vec::with_capacity(n + 1);
        let mut i = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let t = k as f64 * H;
            let s = t.sqrt();
            if k > 0 {
                // Composite Simpson, 4 subintervals of [s_prev, s].
                let m = 4;
                let ds = (s - s_prev) / m as f64;
                let (mut ac, mut as_) = (0.0, 0.0);
                for j in 0..=m {
                    let u = s_prev + j as f64 * ds;
                    let wgt = if j == 0 || j == m {
                        1.0
                    } else if j % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    ac += wgt * libm::cos(u * u);
                    as_ += wgt * libm::sin(u * u);
                }
                fc += ac * ds / 3.0;
                fs += as_ * ds / 3.0;
            }
            s_prev = s;
            d.push(k2 * (libm::cos(t) * fc + libm::sin(t) * fs));
            i.push(k2 * (libm::sin(t) * fc - libm::cos(t) * fs));
        }
        (d, i)
    }

    /// Max |op(sin) - reference| over t in [100, 200] s, with the reference
    /// both the exact RL-from-0 value and the steady state sin(t + a pi/2).
    /// The operator is updated every step; the error is sampled every
    /// `stride`-th step.
    fn max_errors(
        mut update: impl FnMut(f64) -> f64,
        a: f64,
        exact: &[f64],
        stride: usize,
    ) -> (f64, f64) {
        let (mut e_exact, mut e_ss) = (0.0f64, 0.0f64);
        let mut next_check = N_START;
        for (k, &ex) in exact.iter().enumerate().take(N_END + 1) {
            let t = k as f64 * H;
            let y = update(libm::sin(t));
            if k == next_check {
                next_check += stride;
                e_exact = e_exact.max((y - ex).abs());
                e_ss = e_ss.max((y - libm::sin(t + a * FRAC_PI_2)).abs());
            }
        }
        (e_exact, e_ss)
    }

    fn binom_signed(a: f64, i: usize) -> f64 {
        // (-1)^i a (a-1) ... (a-i+1) / i!
        let mut b = 1.0;
        for j in 0..i {
            b *= (a - j as f64) / (j as f64 + 1.0);
        }
        if i % 2 == 1 {
            -b
        } else {
            b
        }
    }

    #[test]
    fn fractional_weights_match_binomials() {
        for &a in &[0.5, -0.5, 0.3, -0.7, 1.0, -1.0, 1.5, 2.0, 0.0] {
            let op = GrunwaldLetnikov::new(a, 30, H);
            for (i, w) in op.weights().enumerate() {
                let b = binom_signed(a, i);
                assert!(
                    (w - b).abs() <= 1e-13 * b.abs().max(1.0),
                    "a={a} i={i}: {w} vs {b}"
                );
            }
        }
        // w_1 = -alpha, w_2 = alpha (alpha - 1) / 2.
        let w: Vec<f64> = GrunwaldLetnikov::new(0.5, 3, H).weights().collect();
        assert_eq!(w, vec![1.0, -0.5, -0.125]);
    }

    #[test]
    fn fractional_order_one_is_backward_difference() {
        let mut op = GrunwaldLetnikov::new(1.0, 17, H);
        let mut prev = 0.0;
        for k in 0..200 {
            let x = libm::sin(0.37 * k as f64) + 0.01 * k as f64;
            let y = op.update(x);
            let expect = (x - prev) / H;
            assert!(
                (y - expect).abs() <= 1e-12 * expect.abs().max(1.0),
                "k={k}: {y} vs {expect}"
            );
            prev = x;
        }
    }

    #[test]
    fn fractional_order_minus_one_is_rectangle_integral() {
        let n = 500;
        let mut op = GrunwaldLetnikov::new(-1.0, n, H);
        let mut sum = 0.0;
        for k in 0..n {
            let x = libm::cos(0.37 * k as f64) + 0.5;
            sum += x;
            let y = op.update(x);
            assert!(
                (y - H * sum).abs() <= 1e-12 * (H * sum).abs().max(1.0),
                "k={k}"
            );
        }
        // Beyond the memory it becomes a moving sum over the last L samples.
        let mut op = GrunwaldLetnikov::new(-1.0, 4, H);
        let ys: Vec<f64> = (1..=6).map(|k| op.update(k as f64)).collect();
        let expect = [1.0, 3.0, 6.0, 10.0, 14.0, 18.0].map(|v| v * H);
        for (y, e) in ys.iter().zip(expect) {
            assert!((y - e).abs() < 1e-12);
        }
    }

    #[test]
    fn fractional_order_zero_is_identity() {
        let mut gl = GrunwaldLetnikov::new(0.0, 8, H);
        let mut ou = Oustaloup::with_default_band(0.0, H);
        for k in 0..50 {
            let x = libm::sin(k as f64);
            assert_eq!(gl.update(x), x);
            assert!((ou.update(x) - x).abs() < 1e-12);
        }
    }

    #[test]
    fn fractional_truncated_integral_of_constant_saturates() {
        // T_L^lambda / Gamma(1 + lambda), lambda = 0.5: Gamma(1.5) = sqrt(pi)/2.
        for &l in &[100usize, 1000] {
            let t_l = l as f64 * H;
            let limit = t_l.sqrt() / (PI.sqrt() / 2.0);
            let mut op = GrunwaldLetnikov::new(-0.5, l, H);
            let mut y = 0.0;
            for _ in 0..l {
                y = op.update(1.0);
            }
            // Exact: h^lambda sum_{i<L} w_i = h^lambda Gamma(L+lambda)/(Gamma(1+lambda) Gamma(L)).
            assert!(
                (y / limit - 1.0).abs() < 1.0 / l as f64,
                "L={l}: {y} vs {limit}"
            );
            // No further growth: the short memory forgets the older samples.
            for _ in 0..3 * l {
                let y2 = op.update(1.0);
                assert!((y2 - y).abs() <= 1e-12 * y, "L={l}: {y2} vs {y}");
            }
        }
    }

    /// Expected accuracy (max error, t in 100-200 s, unit sine, h = 0.01),
    /// met within 10 %.
    const TABLE: [(usize, f64, f64); 3] = [
        (100, 0.17, 0.53),
        (1000, 0.0085, 0.23),
        (10_000, 0.0030, 0.11),
    ];

    #[test]
    fn fractional_gl_accuracy_table() {
        let (d_half, i_half) = exact_half_order(N_END);
        for &(l, tol_d, tol_i) in &TABLE {
            // The L = 10000 case is 2e8 multiply-adds per operator; sample
            // the error on every 10th step (still updating every step).
            let stride = if l >= 10_000 { 10 } else { 1 };
            let mut op = GrunwaldLetnikov::new(0.5, l, H);
            let (ed, ed_ss) = max_errors(|x| op.update(x), 0.5, &d_half, stride);
            let mut op = GrunwaldLetnikov::new(-0.5, l, H);
            let (ei, ei_ss) = max_errors(|x| op.update(x), -0.5, &i_half, stride);
            println!(
                "GL L={l:5}: D^0.5 err {ed:.5} (vs steady state {ed_ss:.5}), \
                 D^-0.5 err {ei:.5} (vs steady state {ei_ss:.5})"
            );
            for (e, tol, what) in [
                (ed, tol_d, "D^0.5"),
                (ed_ss, tol_d, "D^0.5 vs steady state"),
                (ei, tol_i, "D^-0.5"),
                (ei_ss, tol_i, "D^-0.5 vs steady state"),
            ] {
                assert!(e <= 1.1 * tol, "GL L={l} {what}: {e} > 1.1 * {tol}");
            }
        }
    }

    #[test]
    fn fractional_oustaloup_accuracy() {
        let (d_half, i_half) = exact_half_order(N_END);
        let mut op = Oustaloup::with_default_band(0.5, H);
        let (ed, ed_ss) = max_errors(|x| op.update(x), 0.5, &d_half, 1);
        let mut op = Oustaloup::with_default_band(-0.5, H);
        let (ei, ei_ss) = max_errors(|x| op.update(x), -0.5, &i_half, 1);
        println!(
            "Oustaloup N=9 [1e-4, pi/h]: D^0.5 err {ed:.5} (vs steady state {ed_ss:.5}), \
             D^-0.5 err {ei:.5} (vs steady state {ei_ss:.5})"
        );
        // Oustaloup with N = 9 reaches 0.005 on both.
        assert!(ed <= 0.005, "Oustaloup D^0.5: {ed}");
        assert!(ei <= 0.005, "Oustaloup D^-0.5: {ei}");
    }

    #[test]
    fn fractional_oustaloup_frequency_response_endpoints() {
        // DC gain w_low^alpha: a constant input settles to it.
        let mut op = Oustaloup::new(0.5, 5, 1.0, 10.0, H);
        let mut y = 0.0;
        for _ in 0..20_000 {
            y = op.update(1.0);
        }
        assert!((y - 1.0).abs() < 1e-9, "{y}");
        // High-frequency (Nyquist) gain w_high^alpha under Tustin.
        let mut op = Oustaloup::new(0.5, 5, 1.0, 10.0, H);
        let mut y = 0.0;
        for k in 0..20_000 {
            y = op.update(if k % 2 == 0 { 1.0 } else { -1.0 });
        }
        assert!((y.abs() - 10f64.sqrt()).abs() < 1e-9, "{y}");
    }

    #[test]
    fn fractional_state_round_trip_is_bit_identical() {
        let input = |k: usize| libm::sin(0.013 * k as f64) + 0.3 * libm::cos(0.71 * k as f64);
        for method in [
            FractionalMethod::GrunwaldLetnikov,
            FractionalMethod::Oustaloup,
        ] {
            for &(order, memory) in &[(0.5, 100usize), (-0.5, 37), (0.3, 1)] {
                let mut a = FractionalOperator::new(method, order, memory, H);
                for k in 0..250 {
                    a.update(input(k));
                }
                let bytes = saved(&a);
                // A fresh operator (different internal ring position) restored
                // from the saved state continues exactly like the original.
                let mut b = FractionalOperator::new(method, order, memory, H);
                b.update(123.0);
                load(&mut b, &bytes).unwrap();
                assert_eq!(a, b);
                for k in 250..600 {
                    let (ya, yb) = (a.update(input(k)), b.update(input(k)));
                    assert_eq!(
                        ya.to_bits(),
                        yb.to_bits(),
                        "{method:?} order {order} L {memory} k {k}"
                    );
                }
                // Reset returns to rest: same as a fresh operator.
                a.reset();
                let mut c = FractionalOperator::new(method, order, memory, H);
                for k in 0..50 {
                    assert_eq!(a.update(input(k)).to_bits(), c.update(input(k)).to_bits());
                }
            }
        }
    }

    #[test]
    fn fractional_history_is_newest_first() {
        let mut op = GrunwaldLetnikov::new(0.5, 4, H);
        for k in 1..=6 {
            op.update(k as f64);
        }
        assert_eq!(op.history().collect::<Vec<_>>(), vec![6.0, 5.0, 4.0, 3.0]);
    }

    #[test]
    fn another_memory_length_truncated_or_non_finite_states_are_refused() {
        for method in [
            FractionalMethod::GrunwaldLetnikov,
            FractionalMethod::Oustaloup,
        ] {
            let mut a = FractionalOperator::new(method, 0.5, 40, H);
            for k in 0..50 {
                a.update(k as f64);
            }
            let bytes = saved(&a);
            every_truncation_is_refused(&a, &bytes);
            // The last value of the run.
            let bad = with_nan_at(&bytes, bytes.len() - 8);
            assert!(load(&mut a.clone(), &bad).is_err(), "{method:?}");
        }
        let a = GrunwaldLetnikov::new(0.5, 40, H);
        let mut longer = GrunwaldLetnikov::new(0.5, 41, H);
        let error = load(&mut longer, &saved(&a)).unwrap_err();
        assert_eq!(error.0, "field 'GL history' has 40 elements, expected 41");
        assert_eq!(longer, GrunwaldLetnikov::new(0.5, 41, H));
        let mut other = saved(&a);
        other[..8].copy_from_slice(&40u64.to_le_bytes());
        let error = load(&mut a.clone(), &other).unwrap_err();
        assert!(error.0.contains("ring position"), "{error}");
        let fewer = Oustaloup::new(0.5, 5, 1e-3, 100.0, H);
        let error = load(&mut Oustaloup::with_default_band(0.5, H), &saved(&fewer)).unwrap_err();
        assert!(error.0.contains("has 5 elements, expected 9"), "{error}");
    }

    #[test]
    fn method_codes_round_trip() {
        assert_eq!(
            FractionalMethod::from_code(1),
            Some(FractionalMethod::Oustaloup)
        );
        assert_eq!(
            FractionalMethod::from_code(FractionalMethod::GrunwaldLetnikov.code()),
            Some(FractionalMethod::GrunwaldLetnikov)
        );
        assert_eq!(FractionalMethod::from_code(2), None);
    }
}
