//! The `robust` shaping rule: psi_a chosen by the innovations' likelihood.
//!
//! The paper's rule (Eqs. 21-23, `shapingRule: "paper"`) moves psi by the
//! innovation's lag-1 autocorrelation projected on the gain. Measured on
//! the paper's eight sets (docs/RESULTS.md sections 2 and 6) its noise and
//! its clamp drive psi_a far below the useful range [0.99, 1], and the
//! lag-1 of AerrorEKF's innovation is inside the white-noise band on the
//! sets where a psi_a below 1 helps, so it carries no signal there.
//!
//! This rule keeps the paper's model (the carried force is an AR(1) process,
//! `Qm <- psi_a Qm` before each step, Eq. 20) but estimates psi_a by a
//! recursive prediction-error method (Ljung's RPEM), the maximum-likelihood
//! criterion of Eq. 17 applied to psi instead of the plant noise: it
//! minimizes `sum y^T S^-1 y` over the innovations `y`. Per DOF `j`:
//!
//! - `xi_j`, the sensitivity of the predicted error state to psi_j, in the
//!   filter's own linear model: before the transition the acceleration
//!   part is scaled by psi like the force and receives `Mbar^-1 e_j Qm_j`
//!   (the derivative of the carried force), then `xi <- F xi`;
//! - after a correction, `phi = H xi` is the sensitivity of the predicted
//!   reading; a Gauss-Newton step with gain `gamma`:
//!   `R_j += gamma (phi^T S^-1 phi - R_j)`,
//!   `psi_j += gamma phi^T S^-1 y / R_j`, then `xi <- (I - K H) xi`.
//!
//! The update has no dead band and no clamp-induced drift: it moves psi
//! only where the innovations say a different psi would have predicted the
//! readings better, in either direction, and it does not depend on the sign
//! of a sensor's gain. psi starts at 1 (the neutral value: AerrorEKF) and
//! stays in [`PSI_MIN`, 1] (a carried-force time constant of at least
//! `dt / (1 - PSI_MIN)`).
//!
//! The observer calls [`RobustShaping::predict`] once the transition matrix
//! F of the step is known and [`RobustShaping::correct`] after each
//! correction; psi is the caller's (3g, only the acceleration level moves).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Which rule moves the shaping weights psi.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapingRule {
    /// The paper's rule as specified (ALGORITHMS.md section 8).
    #[default]
    Paper,
    /// Prediction-error (likelihood) estimate of psi_a, this module.
    Robust,
}

impl ShapingRule {
    pub const ALL: [ShapingRule; 2] = [ShapingRule::Paper, ShapingRule::Robust];

    pub fn name(self) -> &'static str {
        match self {
            ShapingRule::Paper => "paper",
            ShapingRule::Robust => "robust",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name)
    }
}

/// Smallest psi_a of the robust rule.
pub const PSI_MIN: f64 = 0.98;

/// Parameters of the robust rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustParams {
    /// Memory of the Gauss-Newton recursion in corrections: the gain is
    /// `1 / k` for the first `window` corrections, then `1 / window`.
    pub window: usize,
    /// Starting psi_a (the neutral 1 by default).
    pub initial_psi: f64,
    /// Freeze psi (no update): for tests and studies of a fixed psi.
    pub frozen: bool,
}

/// State of the robust rule for a model with `g` DOFs (3g error states) and
/// `m` sensors.
#[derive(Debug, Clone)]
pub struct RobustShaping {
    params: RobustParams,
    g: usize,
    m: usize,
    /// xi_j (3g each), column j.
    xi: DMatrix<f64>,
    scratch: DMatrix<f64>,
    /// Gauss-Newton normalizers R_j.
    r: Vec<f64>,
    /// `Mbar^-1` scratch.
    mbar_inv: DMatrix<f64>,
    phi: Vec<f64>,
    sinv_phi: Vec<f64>,
    sinv_y: Vec<f64>,
    corrections: usize,
}

impl RobustShaping {
    /// `n_states` = 3g, `n_sensors` = m.
    pub fn new(params: RobustParams, n_states: usize, n_sensors: usize) -> Self {
        let g = n_states / 3;
        Self {
            params,
            g,
            m: n_sensors,
            xi: DMatrix::zeros(n_states, g),
            scratch: DMatrix::zeros(n_states, g),
            r: vec![0.0; g],
            mbar_inv: DMatrix::zeros(g, g),
            phi: vec![0.0; n_sensors],
            sinv_phi: vec![0.0; n_sensors],
            sinv_y: vec![0.0; n_sensors],
            corrections: 0,
        }
    }

    /// The starting psi (every level).
    pub fn initial_psi(&self) -> f64 {
        self.params.initial_psi
    }

    /// Before the transition of a step: `force` is the carried force after
    /// the scaling by psi_a (Eq. 20), `mbar` the reduced mass matrix at the
    /// corrected state, `f` the step's transition matrix. Propagates the
    /// sensitivities to the prediction.
    pub fn predict(&mut self, f: &DMatrix<f64>, force: &[f64], mbar: &DMatrix<f64>, psi: &[f64]) {
        let g = self.g;
        let ok = match mbar.clone().try_inverse() {
            Some(inv) => {
                self.mbar_inv.copy_from(&inv);
                true
            }
            None => false,
        };
        for j in 0..g {
            for k in 0..g {
                let i = 2 * g + k;
                self.xi[(i, j)] *= psi[i];
                if ok {
                    // d(carried force)/d psi_j = e_j Qm_j (Qm before the
                    // scaling; the scaled one differs by at most 1 - PSI_MIN).
                    self.xi[(i, j)] += self.mbar_inv[(k, j)] * force[j];
                }
            }
        }
        crate::linalg::mul_into(&mut self.scratch, 1.0, f, &self.xi);
        self.xi.copy_from(&self.scratch);
    }

    /// After a correction: innovation `y` (m), Jacobian `h` (m x 3g),
    /// innovation covariance `s` (m x m), gain `k` (3g x m). Updates the
    /// acceleration level of `psi` (3g) and the sensitivities.
    pub fn correct(
        &mut self,
        y: &[f64],
        h: &DMatrix<f64>,
        s: &DMatrix<f64>,
        k: &DMatrix<f64>,
        psi: &mut [f64],
    ) {
        let (g, m, ns) = (self.g, self.m, 3 * self.g);
        self.corrections += 1;
        let Some(chol) = s.clone().cholesky() else {
            return;
        };
        let sy = chol.solve(&nalgebra::DVector::from_column_slice(y));
        self.sinv_y.copy_from_slice(sy.as_slice());
        let gamma = 1.0 / (self.corrections.min(self.params.window.max(1)) as f64);
        for j in 0..g {
            for c in 0..m {
                self.phi[c] = (0..ns).map(|i| h[(c, i)] * self.xi[(i, j)]).sum();
            }
            let sp = chol.solve(&nalgebra::DVector::from_column_slice(&self.phi));
            self.sinv_phi.copy_from_slice(sp.as_slice());
            let info: f64 = (0..m).map(|c| self.phi[c] * self.sinv_phi[c]).sum();
            let grad: f64 = (0..m).map(|c| self.phi[c] * self.sinv_y[c]).sum();
            self.r[j] += gamma * (info - self.r[j]);
            if !self.params.frozen && self.r[j] > 0.0 && grad.is_finite() {
                let i = 2 * g + j;
                psi[i] = (psi[i] + gamma * grad / self.r[j]).clamp(PSI_MIN, 1.0);
            }
        }
        // xi <- (I - K H) xi.
        for j in 0..g {
            for c in 0..m {
                self.phi[c] = (0..ns).map(|i| h[(c, i)] * self.xi[(i, j)]).sum();
            }
            for i in 0..ns {
                let d: f64 = (0..m).map(|c| k[(i, c)] * self.phi[c]).sum();
                self.xi[(i, j)] -= d;
            }
        }
    }
}
