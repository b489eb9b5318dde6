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
//! stays in [1 - dt / [`TAU_MIN`], 1]. A small margin toward 1
//! ([`TAU_MARGIN`]) keeps it at 1 where the likelihood gains little from
//! forgetting (a prior for the AR(1) coefficient of a force the model
//! lacks, which is persistent).
//!
//! The observer calls [`RobustShaping::predict`] once the transition matrix
//! F of the step is known and [`RobustShaping::correct`] after each
//! correction; psi is the caller's (3g, only the acceleration level moves).

use crate::linalg::{mul_into, Cholesky, Lu};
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

/// Shortest carried-force time constant `dt / (1 - psi_a)` (s): psi_a >=
/// 1 - dt / TAU_MIN (0.98 at dt = 5 ms).
pub const TAU_MIN: f64 = 0.25;
/// The margin toward 1, as a time constant (s): psi_a settles at the
/// likelihood's value plus dt / TAU_MARGIN (0.005 at dt = 5 ms). Measured
/// in docs/RESULTS.md section 6: without it the likelihood's psi_a on the
/// gyro-coupler sets (0.992-0.996) costs 2-5 % of force RMSE.
pub const TAU_MARGIN: f64 = 1.0;
/// Memory of the Gauss-Newton recursion in corrections: the gain is `1 / k`
/// for the first `MEMORY` corrections, then `1 / MEMORY` (10 s at 200 Hz).
pub const MEMORY: usize = 2000;

/// Parameters of the robust rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustParams {
    /// Step of the observer (s).
    pub dt: f64,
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
    psi_min: f64,
    margin: f64,
    g: usize,
    m: usize,
    /// xi_j (3g each), column j.
    xi: DMatrix<f64>,
    scratch: DMatrix<f64>,
    /// Gauss-Newton normalizers R_j.
    r: Vec<f64>,
    /// Factors of `Mbar` and `S`, and a column of `Mbar^-1`.
    lu: Lu,
    chol: Cholesky,
    column: Vec<f64>,
    lu_scratch: Vec<f64>,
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
            psi_min: (1.0 - params.dt / TAU_MIN).max(0.0),
            margin: params.dt / TAU_MARGIN,
            g,
            m: n_sensors,
            xi: DMatrix::zeros(n_states, g),
            scratch: DMatrix::zeros(n_states, g),
            r: vec![0.0; g],
            lu: Lu::new(g),
            chol: Cholesky::new(n_sensors),
            column: vec![0.0; g],
            lu_scratch: vec![0.0; g],
            phi: vec![0.0; n_sensors],
            sinv_phi: vec![0.0; n_sensors],
            sinv_y: vec![0.0; n_sensors],
            corrections: 0,
        }
    }

    /// Stops (or resumes) the updates of psi.
    pub fn set_frozen(&mut self, frozen: bool) {
        self.params.frozen = frozen;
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
        let ok = self.lu.factor(mbar).is_ok();
        for j in 0..g {
            // Column j of Mbar^-1: d(carried force)/d psi_j = e_j Qm_j (Qm
            // after the scaling; before it differs by at most 2 %).
            self.column.fill(0.0);
            self.column[j] = 1.0;
            if ok {
                self.lu
                    .solve_in_place(&mut self.column, &mut self.lu_scratch);
            }
            for k in 0..g {
                let i = 2 * g + k;
                self.xi[(i, j)] *= psi[i];
                if ok {
                    self.xi[(i, j)] += self.column[k] * force[j];
                }
            }
        }
        mul_into(&mut self.scratch, 1.0, f, &self.xi);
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
        if self.chol.factor(s).is_err() {
            return;
        }
        self.sinv_y.copy_from_slice(y);
        self.chol.solve_in_place(&mut self.sinv_y);
        let gamma = 1.0 / (self.corrections.min(MEMORY) as f64);
        for j in 0..g {
            for c in 0..m {
                self.phi[c] = (0..ns).map(|i| h[(c, i)] * self.xi[(i, j)]).sum();
            }
            self.sinv_phi.copy_from_slice(&self.phi);
            self.chol.solve_in_place(&mut self.sinv_phi);
            let info: f64 = (0..m).map(|c| self.phi[c] * self.sinv_phi[c]).sum();
            let grad: f64 = (0..m).map(|c| self.phi[c] * self.sinv_y[c]).sum();
            self.r[j] += gamma * (info - self.r[j]);
            if !self.params.frozen && self.r[j] > 0.0 && grad.is_finite() {
                let i = 2 * g + j;
                // The margin moves the fixed point from the likelihood's psi*
                // to psi* + margin (E[grad / R] = psi* - psi there).
                let step = grad / self.r[j] + self.margin;
                psi[i] = (psi[i] + gamma * step).clamp(self.psi_min, 1.0);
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
