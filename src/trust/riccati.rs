//! The covariance (Riccati) recursion of a linear(ized) system with plant
//! noise (docs/ALGORITHMS.md, "Observability"): what the readings do to each
//! state's variance while the state keeps moving under its plant noise.
//!
//! ```text
//! filtered    Pf <- F Pf F^T + Q
//!             at a reading: S = H Pf H^T + R,  Pf <- Pf - Pf H^T S^-1 H Pf
//!             (R the readings' noise with what the plant noise adds to
//!             them: the caller's)
//! open loop  Po <- F Po F^T + Q                           (no readings)
//! ratio_i   = max over the judged steps of Pf_ii / min(Po_ii, cap_i),
//!             in [0, 1]; cap_i the caller's (the prior, for an angle)
//! ```
//!
//! A state no reading depends on keeps `Pf_ii = Po_ii` (ratio 1); one the
//! readings pin down keeps a variance set by the readings' noise, a small
//! fraction of its open-loop variance and of its cap.

use nalgebra::DMatrix;

/// The filtered covariance over a window and each state's worst ratio.
#[derive(Debug, Clone)]
pub struct Riccati {
    filtered: DMatrix<f64>,
    open_loop: DMatrix<f64>,
    cap: Vec<f64>,
    worst: Vec<f64>,
    q: DMatrix<f64>,
    ft: DMatrix<f64>,
    fp: DMatrix<f64>,
    hp: DMatrix<f64>,
    s: DMatrix<f64>,
}

impl Riccati {
    /// From the prior `p0` (n x n) with the plant noise `q` (n x n) added at
    /// each step; `cap` (n, infinite for none) bounds each state's
    /// reference variance.
    pub fn new(p0: DMatrix<f64>, q: DMatrix<f64>, cap: Vec<f64>) -> Self {
        let n = p0.nrows();
        Self {
            open_loop: p0.clone(),
            cap,
            worst: vec![0.0; n],
            filtered: p0,
            q,
            ft: DMatrix::zeros(n, n),
            fp: DMatrix::zeros(n, n),
            hp: DMatrix::zeros(0, n),
            s: DMatrix::zeros(0, 0),
        }
    }

    /// One step of the transition on both: `P <- F P F^T + Q`.
    pub fn propagate(&mut self, f: &DMatrix<f64>) {
        f.transpose_to(&mut self.ft);
        for p in [&mut self.filtered, &mut self.open_loop] {
            self.fp.gemm(1.0, f, p, 0.0);
            p.gemm(1.0, &self.fp, &self.ft, 0.0);
            *p += &self.q;
        }
    }

    /// The readings of one step: `H` (m x n) with the readings' noise
    /// covariance `r` (m x m). A reading whose `S` is not positive definite
    /// (all rows zero with zero noise) changes nothing.
    pub fn observe(&mut self, h: &DMatrix<f64>, r: &DMatrix<f64>) {
        if h.nrows() == 0 {
            return;
        }
        let m = h.nrows();
        self.hp.resize_mut(m, h.ncols(), 0.0);
        self.hp.gemm(1.0, h, &self.filtered, 0.0);
        // S = (H P) H^T + R.
        self.s.resize_mut(m, m, 0.0);
        self.s.gemm(1.0, &self.hp, &h.transpose(), 0.0);
        self.s += r;
        let Some(chol) = self.s.clone().cholesky() else {
            return;
        };
        // Pf - (H P)^T S^-1 (H P), as Pf is symmetric.
        let gain_t = chol.solve(&self.hp);
        self.filtered.gemm_tr(-1.0, &self.hp, &gain_t, 1.0);
        // Keep Pf symmetric against rounding over the window.
        let n = self.filtered.nrows();
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (self.filtered[(i, j)] + self.filtered[(j, i)]);
                self.filtered[(i, j)] = v;
                self.filtered[(j, i)] = v;
            }
        }
    }

    /// Takes this step into the verdict: each state's worst ratio.
    pub fn judge(&mut self) {
        for (i, w) in self.worst.iter_mut().enumerate() {
            let reference = self.open_loop[(i, i)].min(self.cap[i]);
            *w = w.max(ratio(self.filtered[(i, i)], reference));
        }
    }

    /// The filtered covariance.
    pub fn filtered(&self) -> &DMatrix<f64> {
        &self.filtered
    }

    /// The open-loop (prediction-only) covariance.
    pub fn open_loop(&self) -> &DMatrix<f64> {
        &self.open_loop
    }

    /// Per state: the worst ratio over the judged steps.
    pub fn variance_ratio(&self) -> &[f64] {
        &self.worst
    }
}

fn ratio(filtered: f64, own: f64) -> f64 {
    if own > 0.0 {
        (filtered / own).clamp(0.0, 1.0)
    } else {
        1.0
    }
}
