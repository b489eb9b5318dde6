//! The NIS of the continuous filter at its discrete readings
//! (docs/ALGORITHMS.md, "Consistency: NEES and NIS"). The filter itself
//! forms no innovation covariance (its gain is `P H^T Rc^-1`, with the
//! reading's intensity), so the statistics are those of the discrete
//! reading `y` at the step's end against the estimate at its start moved
//! over the step by the model alone, to first order:
//!
//! ```text
//! nu = y - h(x0) - dt H0 f(x0)
//! S  = H0 P- H0^T + Rv,   P- = P0 + dt (F0 P0 + P0 F0^T + Qc)
//! ```
//!
//! with `Rv` the readings' variance (not `Rc`), set by
//! [`ContinuousFilter::set_reading_variance_std`]. It is computed from the
//! step's start, which the step evaluates anyway, on its own workspace: the
//! estimate does not depend on it.

use super::{ContinuousFilter, ContinuousModel};
use crate::filter::innovation::innovation_statistics;
use crate::linalg::{mul_into, Cholesky};
use crate::observers::InnovationStatistics;
use nalgebra::DMatrix;

/// The workspace of the discrete readings' statistics, and the last ones.
#[derive(Debug, Clone)]
pub(super) struct DiscreteInnovation {
    /// The readings' standard deviations (`Rv = diag(std^2)`).
    std: Vec<f64>,
    p_minus: DMatrix<f64>,
    fp: DMatrix<f64>,
    ht: DMatrix<f64>,
    pht: DMatrix<f64>,
    s: DMatrix<f64>,
    chol: Cholesky,
    nu: Vec<f64>,
    work: Vec<f64>,
    pub(super) statistics: Option<InnovationStatistics>,
}

impl<M: ContinuousModel> ContinuousFilter<M> {
    /// Reports the statistics of the discrete readings of standard
    /// deviations `std` (`m`, each > 0) from the next step on.
    pub fn set_reading_variance_std(&mut self, std: &[f64]) -> Result<(), String> {
        let (n, m) = (self.x.len(), self.w.len());
        if std.len() != m {
            return Err(format!("std has {} values, expected {m}", std.len()));
        }
        if let Some(i) = std.iter().position(|s| !(*s > 0.0 && s.is_finite())) {
            return Err(format!("std[{i}] must be > 0 and finite, got {}", std[i]));
        }
        let z = |r, c| DMatrix::zeros(r, c);
        self.discrete = Some(DiscreteInnovation {
            std: std.to_vec(),
            p_minus: z(n, n),
            fp: z(n, n),
            ht: z(n, m),
            pht: z(n, m),
            s: z(m, m),
            chol: Cholesky::new(m),
            nu: vec![0.0; m],
            work: vec![0.0; m],
            statistics: None,
        });
        Ok(())
    }

    /// The last step's `nu^T S^-1 nu` and `ln det S` (module doc), `None`
    /// after a step without readings or before
    /// [`ContinuousFilter::set_reading_variance_std`].
    pub fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.discrete.as_ref().and_then(|d| d.statistics)
    }

    /// The statistics at the step's start (evaluated with the reading): an
    /// `S` that is not positive definite gives none.
    pub(super) fn discrete_statistics(&mut self, correcting: bool) {
        let Some(d) = self.discrete.as_mut() else {
            return;
        };
        d.statistics = None;
        if !correcting {
            return;
        }
        let (n, m, dt, start) = (self.x.len(), self.w.len(), self.dt, &self.start);
        mul_into(&mut d.fp, 1.0, &start.jac, &self.p);
        for j in 0..n {
            for i in 0..n {
                let rate = d.fp[(i, j)] + d.fp[(j, i)] + self.qc[(i, j)];
                d.p_minus[(i, j)] = self.p[(i, j)] + dt * rate;
            }
        }
        start.hm.transpose_to(&mut d.ht);
        mul_into(&mut d.pht, 1.0, &d.p_minus, &d.ht);
        mul_into(&mut d.s, 1.0, &start.hm, &d.pht);
        for i in 0..m {
            let present = self.w[i] != 0.0;
            if present {
                let moved: f64 = (0..n).map(|c| start.hm[(i, c)] * start.f[c]).sum();
                d.nu[i] = start.dy[i] - dt * moved;
                d.s[(i, i)] += d.std[i] * d.std[i];
                continue;
            }
            d.nu[i] = 0.0;
            for j in 0..m {
                d.s[(i, j)] = 0.0;
                d.s[(j, i)] = 0.0;
            }
            d.s[(i, i)] = 1.0;
        }
        if d.chol.factor(&d.s).is_err() {
            return;
        }
        let w = &self.w;
        d.statistics = innovation_statistics(&d.chol, &d.s, &d.nu, |i| w[i] != 0.0, &mut d.work);
    }
}
