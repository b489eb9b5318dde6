//! The first iterate of the trapezoidal step (docs/ALGORITHMS.md, "Dynamics";
//! docs/PERFORMANCE.md): the trapezoidal equations solved for the dynamics
//! linearized at the step's start leave out the second-order terms of the
//! motion, a "miss" of about 1e-4 of the accelerations at dt = 5 ms. The
//! miss changes smoothly from step to step, so it is extrapolated from the
//! last steps' misses and added; Newton then needs about 2 evaluations of
//! the dynamics per step instead of 3. The iterate only sets where Newton
//! starts: the step's solution is the same to round-off.

/// The misses `zdd1 - linearized first iterate` of the last steps.
#[derive(Debug, Clone)]
pub(super) struct MissHistory {
    /// The last three misses, newest first; the first `len` are valid.
    misses: [Vec<f64>; 3],
    len: usize,
    /// The extrapolation order (0: constant, 1: linear, 2: quadratic) that
    /// predicted the newest miss best: the observer's corrected states make
    /// the misses noisy, where the higher orders amplify the noise, while a
    /// simulation's are smooth, where they pay.
    order: usize,
}

impl MissHistory {
    pub(super) fn new(g: usize) -> Self {
        Self {
            misses: [vec![0.0; g], vec![0.0; g], vec![0.0; g]],
            len: 0,
            order: 0,
        }
    }

    /// Forgets the history (the step did not start from the last one's end
    /// of a linearized predictor, or failed).
    pub(super) fn clear(&mut self) {
        self.len = 0;
    }

    /// The extrapolation of order `order` of component `k` (needs `order <
    /// len`).
    fn extrapolated(&self, order: usize, k: usize) -> f64 {
        let m = |i: usize| self.misses[i][k];
        match order {
            0 => m(0),
            1 => 2.0 * m(0) - m(1),
            _ => 3.0 * m(0) - 3.0 * m(1) + m(2),
        }
    }

    /// Adds the extrapolated miss to the linearized first iterate `zdd`.
    pub(super) fn correct(&self, zdd: &mut [f64]) {
        if self.len == 0 {
            return;
        }
        let order = self.order.min(self.len - 1);
        for (k, z) in zdd.iter_mut().enumerate() {
            *z += self.extrapolated(order, k);
        }
    }

    /// Records the miss `solution - first` of the step just solved, after
    /// choosing the order that would have predicted it best.
    pub(super) fn record(&mut self, solution: &[f64], first: &[f64]) {
        let miss = |k: usize| solution[k] - first[k];
        if self.len > 0 {
            let error = |order: usize| {
                (0..first.len())
                    .map(|k| (miss(k) - self.extrapolated(order, k)).abs())
                    .fold(0.0_f64, f64::max)
            };
            self.order = (0..self.len.min(3))
                .min_by(|a, b| error(*a).total_cmp(&error(*b)))
                .unwrap_or(0);
        }
        self.misses.rotate_right(1);
        for (k, m) in self.misses[0].iter_mut().enumerate() {
            *m = miss(k);
        }
        self.len = (self.len + 1).min(3);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolates_a_quadratic_exactly_and_keeps_a_constant() {
        let mut h = MissHistory::new(1);
        let miss = |t: f64| 1.0 + 2.0 * t - 0.5 * t * t;
        let mut z = [0.0];
        h.correct(&mut z);
        assert_eq!(z, [0.0], "no history: no correction");
        for t in 0..4 {
            h.record(&[miss(t as f64)], &[0.0]);
        }
        let mut z = [10.0];
        h.correct(&mut z);
        assert!((z[0] - 10.0 - miss(4.0)).abs() < 1e-12, "{}", z[0]);
        // Alternating noise: the constant predicts it best.
        let mut h = MissHistory::new(1);
        for t in 0..6 {
            h.record(&[if t % 2 == 0 { 1.0 } else { -1.0 }], &[0.0]);
        }
        assert_eq!(h.order, 0);
        h.clear();
        let mut z = [3.0];
        h.correct(&mut z);
        assert_eq!(z, [3.0]);
    }
}
