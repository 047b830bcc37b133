//! The switching objective J_i (paper Eq. 25-26, after Hespanha et al. 2003):
//!
//! J(t) = alpha e(t)^2 + beta sum_{j=t-l+1}^{t-1} exp(-tau (t-j)) e(j)^2,
//!
//! with t, j sample indices. Kept in O(1) per sample with a ring buffer of
//! the last l squared errors:
//! S(t) = e^-tau (S(t-1) + e(t-1)^2) - e^(-tau l) e(t-l)^2.
//! The recursion's rounding drift is removed by recomputing S directly once
//! every l samples (amortised O(1)).

/// Weights of Eq. 26.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostWeights {
    /// alpha >= 0, weight of the current squared error.
    pub alpha: f64,
    /// beta >= 0, weight of the discounted window.
    pub beta: f64,
    /// tau >= 0, forgetting factor per sample.
    pub tau: f64,
}

/// Running J for one candidate; the buffer is allocated once.
#[derive(Clone, Debug, PartialEq)]
pub struct CostWindow {
    /// e(j)^2 of ages 1..l (ring-ordered); `next` holds the oldest, age l.
    squares: Vec<f64>,
    next: usize,
    sum: f64,
    decay: f64,
    decay_window: f64,
    weights: CostWeights,
    last_square: f64,
    since_refresh: usize,
}

impl CostWindow {
    /// A window of `length` (l >= 1) samples.
    pub fn new(weights: CostWeights, length: usize) -> CostWindow {
        let length = length.max(1);
        CostWindow {
            squares: vec![0.0; length],
            next: 0,
            sum: 0.0,
            decay: libm::exp(-weights.tau),
            decay_window: libm::exp(-weights.tau * length as f64),
            weights,
            last_square: 0.0,
            since_refresh: 0,
        }
    }

    pub fn length(&self) -> usize {
        self.squares.len()
    }

    /// Take e(t) and return J(t).
    #[inline]
    pub fn update(&mut self, error: f64) -> f64 {
        let l = self.squares.len();
        // e(t-1)^2 enters the window; e(t-l)^2 (age l, zero while the
        // window fills) leaves it.
        let previous = self.last_square;
        self.squares[self.next] = previous;
        self.next = (self.next + 1) % l;
        let leaving = self.squares[self.next];
        self.sum = self.decay * (self.sum + previous) - self.decay_window * leaving;
        self.last_square = error * error;
        self.since_refresh += 1;
        if self.since_refresh >= l {
            self.sum = self.direct_sum();
            self.since_refresh = 0;
        }
        self.cost()
    }

    /// J at the last update.
    pub fn cost(&self) -> f64 {
        self.weights.alpha * self.last_square + self.weights.beta * self.sum
    }

    /// sum_{j=t-l+1}^{t-1} exp(-tau (t-j)) e(j)^2 evaluated directly.
    pub fn direct_sum(&self) -> f64 {
        let l = self.squares.len();
        // Age a sits at slot next - a; the slot at `next` (age l) is outside.
        (1..l)
            .map(|age| {
                let slot = (self.next + l - age) % l;
                libm::exp(-self.weights.tau * age as f64) * self.squares[slot]
            })
            .sum()
    }

    /// Ring buffer oldest-first, last square, running sum and refresh counter, for serialization.
    pub fn export(&self, out: &mut Vec<f64>) {
        let l = self.squares.len();
        out.extend((0..l).map(|i| self.squares[(self.next + i) % l]));
        out.push(self.last_square);
        out.push(self.sum);
        out.push(self.since_refresh as f64);
    }

    /// Restore what [`CostWindow::export`] wrote; `values.len()` must be l + 3.
    pub fn import(&mut self, values: &[f64]) -> Result<(), String> {
        let l = self.squares.len();
        if values.len() != l + 3 || values.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err("cost window state has the wrong size or invalid values".into());
        }
        self.squares.copy_from_slice(&values[..l]);
        self.next = 0;
        self.last_square = values[l];
        self.sum = values[l + 1];
        self.since_refresh = (values[l + 2] as usize).min(l);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng_for_tests::Lcg;

    /// Eq. 26 term by term from the full error history.
    fn eq_26(errors: &[f64], w: &CostWeights, l: usize) -> f64 {
        let t = errors.len() - 1;
        let mut window = 0.0;
        let start = (t + 1).saturating_sub(l);
        for (j, e) in errors.iter().enumerate().take(t).skip(start) {
            window += libm::exp(-w.tau * (t - j) as f64) * e * e;
        }
        w.alpha * errors[t] * errors[t] + w.beta * window
    }

    #[test]
    fn recursion_equals_the_direct_sum_of_eq_26() {
        let weights = CostWeights {
            alpha: 0.7,
            beta: 1.3,
            tau: 0.02,
        };
        for l in [1, 2, 7, 100] {
            let mut rng = Lcg(99);
            let mut window = CostWindow::new(weights, l);
            let mut errors = Vec::new();
            for _ in 0..2000 {
                let e = rng.range(-3.0, 3.0);
                errors.push(e);
                let j = window.update(e);
                let direct = eq_26(&errors, &weights, l);
                assert!(
                    (j - direct).abs() <= 1e-12 * direct.max(1.0),
                    "l {l}: {j} vs {direct}"
                );
            }
        }
    }

    #[test]
    fn export_import_round_trip() {
        let weights = CostWeights {
            alpha: 1.0,
            beta: 1.0,
            tau: 0.1,
        };
        let mut a = CostWindow::new(weights, 5);
        for e in [1.0, -2.0, 0.5, 3.0, 1.0, 2.0, -1.0] {
            a.update(e);
        }
        let mut saved = Vec::new();
        a.export(&mut saved);
        let mut b = CostWindow::new(weights, 5);
        b.import(&saved).unwrap();
        for e in [0.3, -0.7, 2.0, 5.0, 1.0, 1.0] {
            assert_eq!(a.update(e), b.update(e));
        }
    }
}
