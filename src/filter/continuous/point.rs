//! The model's values at one point of a step (its start or its end): `f`,
//! `F`, the readings' weighing, the gain and the covariance's rate.

use super::{same_bits, ContinuousModel};
use crate::linalg::mul_into;
use nalgebra::DMatrix;

/// The model's values at one point of the step, and what follows from them.
#[derive(Debug, Clone)]
pub(super) struct Point {
    pub(super) f: Vec<f64>,
    pub(super) jac: DMatrix<f64>,
    pub(super) h: Vec<f64>,
    pub(super) hm: DMatrix<f64>,
    /// `y - h(x)`, zero for absent sensors.
    pub(super) dy: Vec<f64>,
    /// `H^T W` (n x m).
    pub(super) htw: DMatrix<f64>,
    /// `H^T W H` (n x n).
    pub(super) s: DMatrix<f64>,
    /// `K = P H^T W` (n x m) for the `P` given to `drive`.
    pub(super) gain: DMatrix<f64>,
    /// `P S = K H` (n x n).
    pub(super) ps: DMatrix<f64>,
    /// `g = f + K dy`.
    pub(super) g: Vec<f64>,
    /// `Pdot` at this point.
    pub(super) pdot: DMatrix<f64>,
}

impl Point {
    pub(super) fn new(n: usize, m: usize) -> Self {
        let z = |r, c| DMatrix::zeros(r, c);
        Self {
            f: vec![0.0; n],
            jac: z(n, n),
            h: vec![0.0; m],
            hm: z(m, n),
            dy: vec![0.0; m],
            htw: z(n, m),
            s: z(n, n),
            gain: z(n, m),
            ps: z(n, n),
            g: vec![0.0; n],
            pdot: z(n, n),
        }
    }

    /// The model at `x`: `f`, `F`, and with a reading (`w` its weights,
    /// zero for absent sensors) `dy`, `H^T W`, `H^T W H`.
    pub(super) fn evaluate<M: ContinuousModel>(
        &mut self,
        model: &mut M,
        x: &[f64],
        reading: Option<&[f64]>,
        w: &[f64],
    ) -> Result<(), String> {
        model.derivative(x, &mut self.f, &mut self.jac)?;
        let Some(y) = reading else {
            return Ok(());
        };
        model.measure(x, &mut self.h, &mut self.hm)?;
        self.weigh(y, w);
        Ok(())
    }

    /// As [`Point::evaluate`] for a point that holds the model's `f`, `F`
    /// at `x` already, and `h`, `H` too when `measured_with` is the weights
    /// they were weighed with (then `H^T W`, `H^T W H` are kept if `w` is
    /// the same).
    pub(super) fn evaluate_again<M: ContinuousModel>(
        &mut self,
        model: &mut M,
        x: &[f64],
        reading: Option<&[f64]>,
        w: &[f64],
        measured_with: Option<&[f64]>,
    ) -> Result<(), String> {
        let Some(y) = reading else {
            return Ok(());
        };
        match measured_with {
            Some(w0) if same_bits(w0, w) => {
                for i in 0..w.len() {
                    self.dy[i] = if w[i] == 0.0 { 0.0 } else { y[i] - self.h[i] };
                }
            }
            Some(_) => self.weigh(y, w),
            None => {
                model.measure(x, &mut self.h, &mut self.hm)?;
                self.weigh(y, w);
            }
        }
        Ok(())
    }

    /// `dy`, `H^T W`, `H^T W H` from `h`, `H`.
    pub(super) fn weigh(&mut self, y: &[f64], w: &[f64]) {
        let (n, m) = (self.f.len(), self.h.len());
        for i in 0..m {
            // An absent sensor's `y - h` must be 0, not NaN: 0 * NaN is NaN.
            self.dy[i] = if w[i] == 0.0 { 0.0 } else { y[i] - self.h[i] };
            for c in 0..n {
                self.htw[(c, i)] = self.hm[(i, c)] * w[i];
            }
        }
        mul_into(&mut self.s, 1.0, &self.htw, &self.hm);
    }

    /// `K = P H^T W`, `P S` and `g = f + K (y - h)` for the gain's `p`.
    pub(super) fn drive(&mut self, p: &DMatrix<f64>, correcting: bool) {
        self.g.copy_from_slice(&self.f);
        if !correcting {
            return;
        }
        mul_into(&mut self.gain, 1.0, p, &self.htw);
        mul_into(&mut self.ps, 1.0, p, &self.s);
        let (n, m) = (self.g.len(), self.dy.len());
        for i in 0..n {
            let mut v = 0.0;
            for j in 0..m {
                v += self.gain[(i, j)] * self.dy[j];
            }
            self.g[i] += v;
        }
    }

    /// `Pdot = F P + P F^T + Qc - P S P` (`P` symmetric, so `P F^T` is
    /// `(F P)^T`); `fp`, `psp` scratch. `drive(p, _)` must have set `ps`.
    pub(super) fn rate(
        &mut self,
        p: &DMatrix<f64>,
        qc: &DMatrix<f64>,
        correcting: bool,
        fp: &mut DMatrix<f64>,
        psp: &mut DMatrix<f64>,
    ) {
        let n = p.nrows();
        mul_into(fp, 1.0, &self.jac, p);
        if correcting {
            mul_into(psp, 1.0, &self.ps, p);
        }
        for j in 0..n {
            for i in 0..n {
                let mut v = fp[(i, j)] + fp[(j, i)] + qc[(i, j)];
                if correcting {
                    v -= psp[(i, j)];
                }
                self.pdot[(i, j)] = v;
            }
        }
    }
}

/// `diagonal I - dt/2 (F - P S)` at `point` (`F` alone without a reading):
/// the state's Newton matrix (`diagonal` 1) and the covariance's `A`
/// (1/2).
pub(super) fn newton_matrix(
    point: &Point,
    correcting: bool,
    dt: f64,
    diagonal: f64,
    out: &mut DMatrix<f64>,
) {
    let n = out.nrows();
    for j in 0..n {
        for i in 0..n {
            let mut v = point.jac[(i, j)];
            if correcting {
                v -= point.ps[(i, j)];
            }
            out[(i, j)] = if i == j { diagonal } else { 0.0 } - 0.5 * dt * v;
        }
    }
}
