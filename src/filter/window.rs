//! Sliding-window statistics over vector sequences, O(1) per push.
//!
//! The adaptive observers (docs/ALGORITHMS.md, "AerrorEKF" and "AerrorEKF_SH") need, at every
//! step with a reading,
//!
//! * the mean of the last `N` plant-noise samples (`AerrorEKF`, Eq. 18):
//!   [`SlidingMean`];
//! * the lag-1 autocorrelation of each innovation component over the last
//!   `n` innovations (`AerrorEKF_SH`, Eq. 21): [`Lag1Autocorrelation`].
//!
//! Both keep a preallocated ring buffer of the window and running sums, so a
//! push costs O(`dim`) and allocates nothing. Running sums that are only ever
//! updated (`S += new - old`) drift: every subtraction leaves a rounding error
//! behind, and after a burst of large values the residue can dwarf later
//! small values. Both structures therefore re-sum exactly from the ring buffer
//! once every `capacity` pushes, which costs O(`dim * capacity`) once per
//! `capacity` pushes, i.e. amortized O(`dim`) per push, and bounds the
//! accumulated error to that of at most `2 * capacity` additions.

/// A ring buffer of `capacity` slots of `dim` values each, oldest first.
#[derive(Debug, Clone)]
struct Ring {
    dim: usize,
    capacity: usize,
    /// Slot-major storage: slot `s` occupies `data[s * dim..(s + 1) * dim]`.
    data: Vec<f64>,
    /// Slot of the oldest sample.
    head: usize,
    /// Number of samples held (`<= capacity`).
    len: usize,
}

impl Ring {
    fn new(dim: usize, capacity: usize) -> Self {
        Self {
            dim,
            capacity,
            data: vec![0.0; dim * capacity],
            head: 0,
            len: 0,
        }
    }

    fn is_full(&self) -> bool {
        self.len == self.capacity
    }

    /// Slot index of the `i`-th sample, `i = 0` being the oldest.
    fn slot(&self, i: usize) -> usize {
        (self.head + i) % self.capacity
    }

    /// Component `k` of the `i`-th sample (`i = 0` is the oldest).
    fn get(&self, i: usize, k: usize) -> f64 {
        self.data[self.slot(i) * self.dim + k]
    }

    /// Stores `sample` as the newest sample, dropping the oldest when full.
    fn push(&mut self, sample: &[f64]) {
        let slot = if self.is_full() {
            let slot = self.head;
            self.head = (self.head + 1) % self.capacity;
            slot
        } else {
            self.len += 1;
            self.slot(self.len - 1)
        };
        self.data[slot * self.dim..(slot + 1) * self.dim].copy_from_slice(sample);
    }

    fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }
}

/// Mean of the last `capacity` vectors of dimension `dim` (of all of them
/// while fewer have been pushed):
///
/// ```text
/// mean_k = (1/n) sum_{i=1..n} y_{i,k},   n = min(pushes, capacity).
/// ```
///
/// A push updates the running sums `S_k += y_new,k - y_old,k` in O(`dim`).
/// To stop floating-point drift, the sums are recomputed exactly from the ring
/// buffer once every `capacity` pushes (amortized O(`dim`) per push). Nothing
/// is allocated after [`SlidingMean::new`].
#[derive(Debug, Clone)]
pub struct SlidingMean {
    ring: Ring,
    /// Running sums `S_k` over the window.
    sums: Vec<f64>,
    /// Pushes since the last exact re-sum.
    since_resum: usize,
}

impl SlidingMean {
    /// A window of `capacity` vectors of dimension `dim`; a `capacity` of 0 is
    /// treated as 1. Preallocates the `dim * capacity` ring buffer.
    #[must_use]
    pub fn new(dim: usize, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            ring: Ring::new(dim, capacity),
            sums: vec![0.0; dim],
            since_resum: 0,
        }
    }

    /// Dimension of the vectors.
    pub fn dim(&self) -> usize {
        self.ring.dim
    }

    /// Number of vectors currently in the window (`<= capacity`).
    pub fn len(&self) -> usize {
        self.ring.len
    }

    /// `true` if nothing has been pushed since construction or [`clear`](Self::clear).
    pub fn is_empty(&self) -> bool {
        self.ring.len == 0
    }

    /// Maximum number of vectors in the window.
    pub fn capacity(&self) -> usize {
        self.ring.capacity
    }

    /// Adds `sample` to the window, dropping the oldest vector when full.
    /// O(`dim`), amortized (see the type's documentation).
    ///
    /// # Panics
    ///
    /// If `sample.len() != dim`.
    pub fn push(&mut self, sample: &[f64]) {
        assert_eq!(sample.len(), self.ring.dim, "sample dimension mismatch");
        if self.ring.is_full() {
            for (k, sum) in self.sums.iter_mut().enumerate() {
                *sum -= self.ring.get(0, k);
            }
        }
        for (sum, &y) in self.sums.iter_mut().zip(sample) {
            *sum += y;
        }
        self.ring.push(sample);
        self.since_resum += 1;
        if self.since_resum >= self.ring.capacity {
            self.resum();
        }
    }

    /// Writes the window mean into `out` (zeros when the window is empty).
    ///
    /// # Panics
    ///
    /// If `out.len() != dim`.
    pub fn mean(&self, out: &mut [f64]) {
        assert_eq!(out.len(), self.ring.dim, "output dimension mismatch");
        if self.is_empty() {
            out.fill(0.0);
            return;
        }
        let n = self.ring.len as f64;
        for (o, &sum) in out.iter_mut().zip(&self.sums) {
            *o = sum / n;
        }
    }

    /// Empties the window (keeps the allocation).
    pub fn clear(&mut self) {
        self.ring.clear();
        self.sums.fill(0.0);
        self.since_resum = 0;
    }

    /// Recomputes the sums exactly from the ring buffer.
    fn resum(&mut self) {
        for (k, sum) in self.sums.iter_mut().enumerate() {
            *sum = (0..self.ring.len).map(|i| self.ring.get(i, k)).sum();
        }
        self.since_resum = 0;
    }
}

/// Per-component lag-1 autocorrelation of a vector sequence over the last
/// `capacity` samples (docs/ALGORITHMS.md, "AerrorEKF_SH"; paper Eq. 21).
///
/// For one component with window values `y_1..y_n` (oldest first,
/// `n = min(pushes, capacity)`) and mean `ybar`,
///
/// ```text
/// rho = sum_{i=2..n} (y_i - ybar)(y_{i-1} - ybar) / sum_{i=1..n} (y_i - ybar)^2,
/// ```
///
/// and `rho = 0` when `n < 3` or the window has zero variance.
///
/// # Running sums
///
/// With values shifted by a per-component reference `c`, `z_i = y_i - c`
/// (`rho` does not depend on `c`), the structure keeps
///
/// ```text
/// S1 = sum_{i=1..n} z_i,   S2 = sum_{i=1..n} z_i^2,   L = sum_{i=2..n} z_i z_{i-1},
/// ```
///
/// and reads `z_1` and `z_n` from the ring buffer. With `zbar = S1 / n`,
///
/// ```text
/// D = sum (z_i - zbar)^2                   = S2 - S1 zbar,
/// N = sum (z_i - zbar)(z_{i-1} - zbar)     = L - zbar (2 S1 - z_1 - z_n) + (n - 1) zbar^2,
/// rho = N / D.
/// ```
///
/// A push removes the oldest value (`S1 -= z_1`, `S2 -= z_1^2`,
/// `L -= z_1 z_2`) when the window is full and appends the new one
/// (`L += z_n z_new`, `S1 += z_new`, `S2 += z_new^2`): O(`dim`).
///
/// # Numerical safety
///
/// `S2 - S1 zbar` cancels catastrophically when the values sit far from zero
/// compared with their spread (e.g. `1000 + noise`). The shift keeps the `z_i`
/// of the order of the spread: `c` is the first sample after construction or
/// [`clear`](Self::clear), and at every exact re-sum, which happens once every
/// `capacity` pushes (amortized O(`dim`)), `c` becomes the newest sample and
/// `S1`, `S2`, `L` are recomputed from the ring buffer. The re-sum also removes
/// the drift of the updated sums. A component whose `D` is at the rounding
/// level of `S2` (`D <= n eps S2`) counts as having zero variance.
///
/// Nothing is allocated after [`Lag1Autocorrelation::new`].
#[derive(Debug, Clone)]
pub struct Lag1Autocorrelation {
    ring: Ring,
    /// Per-component shift `c`.
    reference: Vec<f64>,
    /// `S1` per component.
    sum: Vec<f64>,
    /// `S2` per component.
    sum_sq: Vec<f64>,
    /// `L` per component.
    sum_lag: Vec<f64>,
    /// Pushes since the last exact re-sum.
    since_resum: usize,
}

impl Lag1Autocorrelation {
    /// A window of `capacity` samples of dimension `dim`; a `capacity` below 2
    /// is treated as 2. Preallocates the `dim * capacity` ring buffer.
    #[must_use]
    pub fn new(dim: usize, capacity: usize) -> Self {
        let capacity = capacity.max(2);
        Self {
            ring: Ring::new(dim, capacity),
            reference: vec![0.0; dim],
            sum: vec![0.0; dim],
            sum_sq: vec![0.0; dim],
            sum_lag: vec![0.0; dim],
            since_resum: 0,
        }
    }

    /// Dimension of the samples.
    pub fn dim(&self) -> usize {
        self.ring.dim
    }

    /// Number of samples currently in the window (`<= capacity`).
    pub fn len(&self) -> usize {
        self.ring.len
    }

    /// `true` if nothing has been pushed since construction or [`clear`](Self::clear).
    pub fn is_empty(&self) -> bool {
        self.ring.len == 0
    }

    /// Maximum number of samples in the window.
    pub fn capacity(&self) -> usize {
        self.ring.capacity
    }

    /// Adds `sample` to the window, dropping the oldest sample when full.
    /// O(`dim`), amortized (see the type's documentation).
    ///
    /// # Panics
    ///
    /// If `sample.len() != dim`.
    pub fn push(&mut self, sample: &[f64]) {
        assert_eq!(sample.len(), self.ring.dim, "sample dimension mismatch");
        if self.is_empty() {
            self.reference.copy_from_slice(sample);
        }
        let full = self.ring.is_full();
        let len = self.ring.len;
        for (k, &y) in sample.iter().enumerate() {
            let c = self.reference[k];
            let z_new = y - c;
            if full {
                let z_first = self.ring.get(0, k) - c;
                let z_second = self.ring.get(1, k) - c;
                self.sum[k] -= z_first;
                self.sum_sq[k] -= z_first * z_first;
                self.sum_lag[k] -= z_first * z_second;
            }
            if len > 0 {
                self.sum_lag[k] += (self.ring.get(len - 1, k) - c) * z_new;
            }
            self.sum[k] += z_new;
            self.sum_sq[k] += z_new * z_new;
        }
        self.ring.push(sample);
        self.since_resum += 1;
        if self.since_resum >= self.ring.capacity {
            self.resum();
        }
    }

    /// Writes the lag-1 autocorrelation of each component into `out`
    /// (0 for components with fewer than 3 values or zero variance). O(`dim`).
    ///
    /// # Panics
    ///
    /// If `out.len() != dim`.
    pub fn rho(&self, out: &mut [f64]) {
        assert_eq!(out.len(), self.ring.dim, "output dimension mismatch");
        let len = self.ring.len;
        if len < 3 {
            out.fill(0.0);
            return;
        }
        let n = len as f64;
        for (k, o) in out.iter_mut().enumerate() {
            let c = self.reference[k];
            let (s1, s2, lag) = (self.sum[k], self.sum_sq[k], self.sum_lag[k]);
            let zbar = s1 / n;
            let var = s2 - s1 * zbar;
            *o = if var <= n * f64::EPSILON * s2 {
                0.0
            } else {
                let z_first = self.ring.get(0, k) - c;
                let z_last = self.ring.get(len - 1, k) - c;
                let cov = lag - zbar * (2.0 * s1 - z_first - z_last) + (n - 1.0) * zbar * zbar;
                cov / var
            };
        }
    }

    /// Empties the window (keeps the allocation).
    pub fn clear(&mut self) {
        self.ring.clear();
        self.reference.fill(0.0);
        self.sum.fill(0.0);
        self.sum_sq.fill(0.0);
        self.sum_lag.fill(0.0);
        self.since_resum = 0;
    }

    /// Moves each reference to the newest value and recomputes `S1`, `S2` and
    /// `L` exactly from the ring buffer.
    fn resum(&mut self) {
        let len = self.ring.len;
        for k in 0..self.ring.dim {
            let c = self.ring.get(len - 1, k);
            let (mut s1, mut s2, mut lag) = (0.0, 0.0, 0.0);
            let mut prev = 0.0;
            for i in 0..len {
                let z = self.ring.get(i, k) - c;
                s1 += z;
                s2 += z * z;
                if i > 0 {
                    lag += z * prev;
                }
                prev = z;
            }
            self.reference[k] = c;
            self.sum[k] = s1;
            self.sum_sq[k] = s2;
            self.sum_lag[k] = lag;
        }
        self.since_resum = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const PUSHES: usize = 20_000;
    const WINDOWS: [usize; 4] = [2, 3, 50, 500];

    /// Standard normal by Box–Muller.
    fn gauss(rng: &mut ChaCha8Rng) -> f64 {
        let u1 = 1.0 - rng.gen::<f64>();
        let u2 = rng.gen::<f64>();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
    }

    /// A test sequence of 4 components: small white innovations, a small
    /// AR(1) sequence, `1000 + noise` and a random walk.
    struct Source {
        rng: ChaCha8Rng,
        ar: f64,
        walk: f64,
    }

    impl Source {
        fn new(seed: u64) -> Self {
            Self {
                rng: ChaCha8Rng::seed_from_u64(seed),
                ar: 0.0,
                walk: 0.0,
            }
        }

        fn next(&mut self) -> [f64; 4] {
            let white = 1e-2 * gauss(&mut self.rng);
            self.ar = 0.9 * self.ar + 1e-3 * gauss(&mut self.rng);
            let offset = 1000.0 + 0.1 * gauss(&mut self.rng);
            self.walk += self.rng.gen_range(-1.0..1.0);
            [white, self.ar, offset, self.walk]
        }
    }

    /// The last `capacity` samples (all of them while fewer).
    fn window(history: &[[f64; 4]], capacity: usize) -> &[[f64; 4]] {
        &history[history.len().saturating_sub(capacity)..]
    }

    fn brute_mean(win: &[[f64; 4]], k: usize) -> f64 {
        win.iter().map(|s| s[k]).sum::<f64>() / win.len() as f64
    }

    fn brute_rho(win: &[[f64; 4]], k: usize) -> f64 {
        let n = win.len();
        if n < 3 {
            return 0.0;
        }
        let mean = brute_mean(win, k);
        let d: Vec<f64> = win.iter().map(|s| s[k] - mean).collect();
        let var: f64 = d.iter().map(|x| x * x).sum();
        if var == 0.0 {
            return 0.0;
        }
        d.windows(2).map(|w| w[1] * w[0]).sum::<f64>() / var
    }

    #[test]
    fn sliding_mean_matches_brute_force() {
        for &capacity in WINDOWS.iter().chain(&[1]) {
            let mut source = Source::new(capacity as u64);
            let mut mean = SlidingMean::new(4, capacity);
            let mut history = Vec::with_capacity(PUSHES);
            let mut out = [0.0; 4];
            for _ in 0..PUSHES {
                let sample = source.next();
                history.push(sample);
                mean.push(&sample);
                let win = window(&history, capacity);
                assert_eq!(mean.len(), win.len());
                mean.mean(&mut out);
                for (k, &got) in out.iter().enumerate() {
                    let want = brute_mean(win, k);
                    let tol = 1e-9 * want.abs().max(1.0);
                    assert!(
                        (got - want).abs() <= tol,
                        "capacity {capacity}, component {k}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn sliding_mean_while_filling() {
        let mut mean = SlidingMean::new(2, 4);
        let mut out = [1.0; 2];
        assert!(mean.is_empty());
        mean.mean(&mut out);
        assert_eq!(out, [0.0, 0.0]);
        mean.push(&[1.0, -2.0]);
        mean.mean(&mut out);
        assert_eq!(out, [1.0, -2.0]);
        mean.push(&[3.0, 2.0]);
        mean.mean(&mut out);
        assert_eq!((mean.len(), out), (2, [2.0, 0.0]));
        for _ in 0..10 {
            mean.push(&[5.0, 5.0]);
        }
        mean.mean(&mut out);
        assert_eq!((mean.len(), mean.capacity(), out), (4, 4, [5.0, 5.0]));
        mean.clear();
        assert!(mean.is_empty());
        mean.mean(&mut out);
        assert_eq!(out, [0.0, 0.0]);
    }

    #[test]
    fn sliding_mean_capacity_one() {
        let mut mean = SlidingMean::new(1, 1);
        let mut out = [0.0];
        for x in [1e10, 0.1, -3.0, 1e-12] {
            mean.push(&[x]);
            mean.mean(&mut out);
            assert_eq!((mean.len(), out[0]), (1, x));
        }
        assert_eq!(SlidingMean::new(1, 0).capacity(), 1);
    }

    #[test]
    fn sliding_mean_recovers_after_huge_values() {
        let capacity = 50;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut mean = SlidingMean::new(1, capacity);
        for _ in 0..1000 {
            mean.push(&[1e12 * (1.0 + rng.gen::<f64>())]);
        }
        let small: Vec<f64> = (0..2 * capacity).map(|_| 1e-3 * gauss(&mut rng)).collect();
        for &x in &small {
            mean.push(&[x]);
        }
        let want = small[capacity..].iter().sum::<f64>() / capacity as f64;
        let mut out = [0.0];
        mean.mean(&mut out);
        assert!((out[0] - want).abs() <= 1e-15, "{} vs {want}", out[0]);
    }

    #[test]
    fn lag1_matches_brute_force() {
        for &capacity in &WINDOWS {
            let mut source = Source::new(100 + capacity as u64);
            let mut acf = Lag1Autocorrelation::new(4, capacity);
            let mut history = Vec::with_capacity(PUSHES);
            let mut out = [0.0; 4];
            for _ in 0..PUSHES {
                let sample = source.next();
                history.push(sample);
                acf.push(&sample);
                let win = window(&history, capacity);
                assert_eq!(acf.len(), win.len());
                acf.rho(&mut out);
                for (k, &got) in out.iter().enumerate() {
                    let want = brute_rho(win, k);
                    assert!(
                        (got - want).abs() <= 1e-9,
                        "capacity {capacity}, component {k}, n {}: {got} vs {want}",
                        win.len()
                    );
                }
            }
        }
    }

    #[test]
    fn lag1_while_filling_and_degenerate() {
        let mut acf = Lag1Autocorrelation::new(2, 10);
        let mut out = [9.0; 2];
        acf.rho(&mut out);
        assert_eq!(out, [0.0, 0.0]);
        acf.push(&[1.0, 0.1]);
        acf.push(&[3.0, 0.1]);
        acf.rho(&mut out);
        assert_eq!(out, [0.0, 0.0], "fewer than 3 values");
        acf.push(&[2.0, 0.1]);
        acf.rho(&mut out);
        // Deviations -1, 1, 0: rho = (1 * -1 + 0 * 1) / 2; constant -> 0.
        assert!((out[0] + 0.5).abs() < 1e-15);
        assert_eq!(out[1], 0.0);
        for _ in 0..25 {
            acf.push(&[4.0, 0.1]);
        }
        acf.rho(&mut out);
        assert_eq!((acf.len(), out), (10, [0.0, 0.0]), "constant window");
        acf.clear();
        assert!(acf.is_empty());
        assert_eq!(Lag1Autocorrelation::new(1, 0).capacity(), 2);
    }

    #[test]
    fn lag1_recovers_after_huge_values() {
        let capacity = 50;
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut acf = Lag1Autocorrelation::new(1, capacity);
        for _ in 0..1000 {
            acf.push(&[1e9 * (1.0 + rng.gen::<f64>())]);
        }
        let mut history = Vec::new();
        let mut ar = 0.0;
        for _ in 0..2 * capacity {
            ar = 0.5 * ar + 1e-3 * gauss(&mut rng);
            history.push([ar, 0.0, 0.0, 0.0]);
            acf.push(&[ar]);
        }
        let want = brute_rho(window(&history, capacity), 0);
        let mut out = [0.0];
        acf.rho(&mut out);
        assert!((out[0] - want).abs() <= 1e-12, "{} vs {want}", out[0]);
    }
}
