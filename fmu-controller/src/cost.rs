//! The switching objective J_i (paper Eq. 25-26, after Hespanha et al. 2003):
//!
//! J(t) = alpha e(t)^2 + beta sum_{j=t-l+1}^{t-1} exp(-tau (t-j)) e(j)^2,
//!
//! with t, j sample indices. Kept in O(1) per sample with a ring buffer of
//! the last l squared errors:
//! S(t) = e^-tau (S(t-1) + e(t-1)^2) - e^(-tau l) e(t-l)^2.
//! The recursion's rounding drift is removed by recomputing S directly once
//! every l samples (amortised O(1)).

use fmi2::fmu_state::{Persist, StateError, StateReader, StateWriter};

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
    /// exp(-tau a) at index a (ages 0..l-1), for the direct sum.
    age_decays: Vec<f64>,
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
            age_decays: (0..length)
                .map(|age| libm::exp(-weights.tau * age as f64))
                .collect(),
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
        self.next = if self.next + 1 == l { 0 } else { self.next + 1 };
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
                let slot = if age <= self.next {
                    self.next - age
                } else {
                    self.next + l - age
                };
                self.age_decays[age] * self.squares[slot]
            })
            .sum()
    }
}

/// The ring of squares (its length is the configured window), its
/// position, the last square, the running sum and the refresh counter; the
/// weights and decays are parameters. A window of another length is
/// refused; squares and sums are never negative.
impl Persist for CostWindow {
    fn save(&self, w: &mut StateWriter) {
        w.f64_slice(&self.squares);
        w.u64(self.next as u64);
        w.f64(self.last_square);
        w.f64(self.sum);
        w.u64(self.since_refresh as u64);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let l = self.squares.len();
        r.f64_slice_into("cost window squares", &mut self.squares)?;
        let next = r.u64("cost window position")?;
        let last_square = r.finite_f64("cost window last square")?;
        let sum = r.finite_f64("cost window sum")?;
        let since_refresh = r.u64("cost window refresh counter")?;
        if self.squares.iter().any(|&x| x < 0.0) || last_square < 0.0 || sum < 0.0 {
            return Err(StateError::new(
                "cost window holds a negative square or sum",
            ));
        }
        if next >= l as u64 || since_refresh >= l as u64 {
            return Err(StateError(format!(
                "cost window position {next} or refresh counter {since_refresh} is outside a \
                 window of {l} samples"
            )));
        }
        self.next = next as usize;
        self.last_square = last_square;
        self.sum = sum;
        self.since_refresh = since_refresh as usize;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng_for_tests::Lcg;
    use fmi2_testkit::persist::{every_truncation_is_refused, load, saved, with_nan_at};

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
    fn save_load_round_trip_continues_bit_identically() {
        let weights = CostWeights {
            alpha: 1.0,
            beta: 1.0,
            tau: 0.1,
        };
        let mut a = CostWindow::new(weights, 5);
        for e in [1.0, -2.0, 0.5, 3.0, 1.0, 2.0, -1.0] {
            a.update(e);
        }
        let bytes = saved(&a);
        let mut b = CostWindow::new(weights, 5);
        load(&mut b, &bytes).unwrap();
        assert_eq!(a, b);
        for e in [0.3, -0.7, 2.0, 5.0, 1.0, 1.0] {
            assert_eq!(a.update(e).to_bits(), b.update(e).to_bits());
        }
    }

    #[test]
    fn another_length_truncated_negative_or_non_finite_states_are_refused() {
        let weights = CostWeights {
            alpha: 1.0,
            beta: 1.0,
            tau: 0.1,
        };
        let mut a = CostWindow::new(weights, 5);
        for e in [1.0, -2.0, 0.5] {
            a.update(e);
        }
        let bytes = saved(&a);
        every_truncation_is_refused(&a, &bytes);
        let mut longer = CostWindow::new(weights, 6);
        let error = load(&mut longer, &bytes).unwrap_err();
        assert_eq!(
            error.0,
            "field 'cost window squares' has 5 elements, expected 6"
        );
        // Squares start after the 8-byte length; then position, last square, sum.
        assert!(load(&mut a.clone(), &with_nan_at(&bytes, 8)).is_err());
        let mut negative = bytes.clone();
        negative[8 + 40 + 8..8 + 40 + 16].copy_from_slice(&(-1.0f64).to_bits().to_le_bytes());
        assert!(load(&mut a.clone(), &negative).is_err());
        let mut position = bytes.clone();
        position[8 + 40..8 + 40 + 8].copy_from_slice(&5u64.to_le_bytes());
        assert!(load(&mut a.clone(), &position).is_err());
    }
}
