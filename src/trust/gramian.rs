//! The discrete observability Gramian of a linear(ized) system and what it
//! says of each state (docs/ALGORITHMS.md, "Observability").
//!
//! ```text
//! Phi_k = F_k Phi_{k-1},  Phi_0 = I
//! W     = sum_k Phi_k^T H_k^T R^-1 H_k Phi_k       (readings at step k)
//! Wn    = D W D,  D = diag(sqrt(prior))           (information / prior's)
//! rank  = #{eigenvalues of Wn > RANK_TOLERANCE * largest}
//! ratio_i = [(I + Wn)^-1]_ii   (posterior over prior variance of state i)
//! ```

use nalgebra::DMatrix;

/// Relative tolerance of the numerical rank.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// The Gramian accumulated over a window, with each sensor's own share of
/// its diagonal.
#[derive(Debug, Clone)]
pub struct Gramian {
    phi: DMatrix<f64>,
    next: DMatrix<f64>,
    hphi: DMatrix<f64>,
    w: DMatrix<f64>,
    /// Per sensor (m rows), per state: `sum_k (h_j Phi_k)_i^2 / sigma_j^2`.
    sensor_diagonal: DMatrix<f64>,
}

/// What a Gramian says, normalized by the prior.
#[derive(Debug, Clone, PartialEq)]
pub struct GramianSummary {
    pub rank: usize,
    /// Largest over smallest eigenvalue of `Wn` (infinite when singular).
    pub condition: f64,
    /// Eigenvalues of `Wn`, ascending.
    pub eigenvalues: Vec<f64>,
    /// Per state: posterior over prior variance after the window.
    pub variance_ratio: Vec<f64>,
    /// Per sensor, per state: the sensor's information on the state alone,
    /// times the prior variance.
    pub sensor_information: DMatrix<f64>,
}

impl Gramian {
    /// For `n` states and `m` sensors.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            phi: DMatrix::identity(n, n),
            next: DMatrix::zeros(n, n),
            hphi: DMatrix::zeros(m, n),
            w: DMatrix::zeros(n, n),
            sensor_diagonal: DMatrix::zeros(m, n),
        }
    }

    /// One step of the transition: `Phi <- F Phi`.
    pub fn propagate(&mut self, f: &DMatrix<f64>) {
        self.next.gemm(1.0, f, &self.phi, 0.0);
        std::mem::swap(&mut self.phi, &mut self.next);
    }

    /// The readings of one step: `H` (m x n) with the sensors' noise `std`.
    pub fn observe(&mut self, h: &DMatrix<f64>, std: &[f64]) {
        self.hphi.gemm(1.0, h, &self.phi, 0.0);
        for (j, s) in std.iter().enumerate() {
            let mut row = self.hphi.row_mut(j);
            row /= *s;
        }
        self.w.gemm_tr(1.0, &self.hphi, &self.hphi, 1.0);
        self.hphi.apply(|v| *v *= *v);
        self.sensor_diagonal += &self.hphi;
    }

    /// The Gramian `W`.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.w
    }

    /// Rank, conditioning and per-state ratios against `prior` (one
    /// variance per state).
    pub fn summary(&self, prior: &[f64]) -> GramianSummary {
        let n = self.w.nrows();
        let d: Vec<f64> = prior.iter().map(|v| libm::sqrt(*v)).collect();
        let wn = DMatrix::from_fn(n, n, |i, j| d[i] * self.w[(i, j)] * d[j]);
        let mut eigenvalues: Vec<f64> =
            wn.clone().symmetric_eigenvalues().iter().copied().collect();
        eigenvalues.sort_by(f64::total_cmp);
        let largest = eigenvalues.last().copied().unwrap_or(0.0).max(0.0);
        let rank = eigenvalues
            .iter()
            .filter(|&&l| l > RANK_TOLERANCE * largest && l > 0.0)
            .count();
        let smallest = eigenvalues.first().copied().unwrap_or(0.0);
        let condition = if rank == n && smallest > 0.0 {
            largest / smallest
        } else {
            f64::INFINITY
        };
        let posterior = (DMatrix::identity(n, n) + &wn)
            .cholesky()
            .map(|c| c.inverse())
            .unwrap_or_else(|| DMatrix::identity(n, n));
        let variance_ratio = (0..n).map(|i| posterior[(i, i)].clamp(0.0, 1.0)).collect();
        let mut sensor_information = self.sensor_diagonal.clone();
        for (i, mut col) in sensor_information.column_iter_mut().enumerate() {
            col *= prior[i];
        }
        GramianSummary {
            rank,
            condition,
            eigenvalues,
            variance_ratio,
            sensor_information,
        }
    }
}
