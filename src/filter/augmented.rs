//! The earlier shaping filter the paper compares itself with (its reference
//! \[13\]; docs/ALGORITHMS.md, "The earlier shaping filter by state augmentation"):
//! the error state `x` (3g, blocks position, velocity, acceleration) is
//! augmented with coloured-noise states `w` (3g),
//!
//! ```text
//! X = [x; w],   F_aug = | F  I |,   H_aug = [H  0],   Q_aug = blockdiag(0, S),
//!                       | 0  W |
//! X- = F_aug [0; w] = [w; W w]      (x is absorbed into the model after a correction)
//! ```
//!
//! with `S` non-zero on the noise states' accelerations only, and
//! `W = diag(W_pos, W_vel, W_acc)`: the weight `W_j` of DOF `j` acts on that
//! DOF's own three noise states (the published toolbox applies "DOF j"'s
//! weight to three consecutive entries, which mixes DOFs when g > 1; we
//! follow the method's intent). `W_j` follows the lag-1 autocorrelation
//! `r_j` of the corrected acceleration errors `dzdd+_j` over a window:
//! `W_j += r_j / k` with `k` the samples in the window, clamped to [0, 1].

use super::hooks::Correction;
use super::hooks::Hook;
use super::window::Lag1Autocorrelation;
use super::ErrorStateModel;
use nalgebra::DMatrix;
use std::ops::Range;

/// The augmented filter's parameters (scenario `filter` fields).
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedShaping {
    /// Window of corrected acceleration errors for `r_j` (250).
    pub window: usize,
    /// Initial `W_j` (0: white noise).
    pub initial_weight: f64,
    /// `S` on each DOF's acceleration noise state (rad^2/s^4); the initial
    /// value when it adapts.
    pub noise: Vec<f64>,
    /// Initial covariance of the noise states (0.001).
    pub initial_noise_covariance: f64,
}

/// A model whose error state is augmented with coloured-noise states.
#[derive(Debug, Clone)]
pub struct AugmentedModel<M> {
    inner: M,
    /// The noise states `w` after the last correction (3g).
    w: Vec<f64>,
    /// `W` per noise state (3g).
    weights: Vec<f64>,
    f_inner: DMatrix<f64>,
    h_inner: DMatrix<f64>,
    x_inner: Vec<f64>,
}

impl<M: ErrorStateModel> AugmentedModel<M> {
    /// `inner` has an error state of three blocks of g (position, velocity,
    /// acceleration), its plant noise on the last.
    pub fn new(inner: M, params: &AugmentedShaping) -> Self {
        let (n, m) = (inner.state_len(), inner.reading_len());
        assert_eq!(n, 3 * inner.noise_states().len(), "three blocks of g");
        Self {
            w: vec![0.0; n],
            weights: vec![params.initial_weight; n],
            f_inner: DMatrix::zeros(n, n),
            h_inner: DMatrix::zeros(m, n),
            x_inner: vec![0.0; n],
            inner,
        }
    }

    pub fn inner(&self) -> &M {
        &self.inner
    }

    /// Number of DOFs g.
    pub fn dofs(&self) -> usize {
        self.inner.noise_states().len()
    }

    /// `P0 = blockdiag(p0 I, params.initial_noise_covariance I)`.
    pub fn initial_covariance(&self, p0: f64, params: &AugmentedShaping) -> DMatrix<f64> {
        let n = self.inner.state_len();
        DMatrix::from_fn(2 * n, 2 * n, |i, j| match (i == j, i < n) {
            (true, true) => p0,
            (true, false) => params.initial_noise_covariance,
            _ => 0.0,
        })
    }

    /// Sets `W_j` of DOF `j` on its three noise states.
    fn set_weights(&mut self, per_dof: &[f64]) {
        let g = per_dof.len();
        for (j, &wj) in per_dof.iter().enumerate() {
            for block in 0..3 {
                self.weights[block * g + j] = wj;
            }
        }
    }
}

impl<M: ErrorStateModel> ErrorStateModel for AugmentedModel<M> {
    fn state_len(&self) -> usize {
        2 * self.inner.state_len()
    }

    fn reading_len(&self) -> usize {
        self.inner.reading_len()
    }

    /// The noise states' accelerations: the errorEKF's own plant noise is zero.
    fn noise_states(&self) -> Range<usize> {
        let (n, r) = (self.inner.state_len(), self.inner.noise_states());
        n + r.start..n + r.end
    }

    fn reading_std(&self) -> &[f64] {
        self.inner.reading_std()
    }

    fn predict(&mut self, x_prior: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let n = self.inner.state_len();
        self.inner.predict(&mut self.x_inner, &mut self.f_inner)?;
        f.fill(0.0);
        for i in 0..n {
            for j in 0..n {
                f[(i, j)] = self.f_inner[(i, j)];
            }
            f[(i, n + i)] = 1.0;
            f[(n + i, n + i)] = self.weights[i];
        }
        for i in 0..n {
            let fx: f64 = (0..n).map(|j| self.f_inner[(i, j)] * self.x_inner[j]).sum();
            x_prior[i] = fx + self.w[i];
            x_prior[n + i] = self.weights[i] * self.w[i];
        }
        Ok(())
    }

    fn observe(&mut self, expected: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let n = self.inner.state_len();
        self.inner.observe(expected, &mut self.h_inner)?;
        h.fill(0.0);
        for i in 0..h.nrows() {
            for j in 0..n {
                h[(i, j)] = self.h_inner[(i, j)];
            }
        }
        Ok(())
    }

    fn absorb(&mut self, x: &[f64]) -> Result<(), String> {
        let n = self.inner.state_len();
        self.inner.absorb(&x[..n])?;
        self.w.copy_from_slice(&x[n..]);
        Ok(())
    }

    /// Without a reading the prior is the posterior: its error part `w` is
    /// absorbed and the noise states move on to `W w`.
    fn skip_correction(&mut self, x_prior: &[f64]) -> Result<(), String> {
        self.absorb(x_prior)
    }

    /// The inner model's, then the noise states `w`.
    fn retained_mean(&self, out: &mut [f64]) {
        let n = self.inner.state_len();
        self.inner.retained_mean(&mut out[..n]);
        out[n..].copy_from_slice(&self.w);
    }

    fn nominal_len(&self) -> usize {
        self.inner.nominal_len()
    }

    fn save_nominal(&self, out: &mut [f64]) {
        self.inner.save_nominal(out)
    }

    /// The inner model's composition with the error part of `dx`.
    fn compose(&mut self, nominal: &[f64], dx: &[f64]) -> Result<(), String> {
        let n = self.inner.state_len();
        self.inner.compose(nominal, &dx[..n])
    }
}

/// The weights `W_j` from the autocorrelation of the corrected acceleration
/// errors (the hook of the augmented methods).
#[derive(Debug, Clone)]
pub struct AugmentedWeights {
    window: Lag1Autocorrelation,
    rho: Vec<f64>,
    per_dof: Vec<f64>,
    /// `W` on every error state (3g), for reports.
    expanded: Vec<f64>,
}

impl AugmentedWeights {
    pub fn new(params: &AugmentedShaping, g: usize) -> Self {
        Self {
            window: Lag1Autocorrelation::new(g, params.window),
            rho: vec![0.0; g],
            per_dof: vec![params.initial_weight; g],
            expanded: vec![params.initial_weight; 3 * g],
        }
    }
}

impl<M: ErrorStateModel> Hook<AugmentedModel<M>> for AugmentedWeights {
    fn after_correction(
        &mut self,
        model: &mut AugmentedModel<M>,
        c: &Correction<'_>,
        _plant_noise: &mut [f64],
    ) {
        let g = self.per_dof.len();
        self.window.push(&c.x[2 * g..3 * g]);
        self.window.rho(&mut self.rho);
        let k = self.window.len() as f64;
        for j in 0..g {
            self.per_dof[j] = (self.per_dof[j] + self.rho[j] / k).clamp(0.0, 1.0);
            for block in 0..3 {
                self.expanded[block * g + j] = self.per_dof[j];
            }
        }
        model.set_weights(&self.per_dof);
    }

    fn weights(&self) -> Option<&[f64]> {
        Some(&self.expanded)
    }
}
