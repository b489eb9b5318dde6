//! The error-state Kalman step (docs/ALGORITHMS.md, "errorEKF with force estimation"; paper
//! Eqs. 5-11), generic over the model and its add-ons.
//!
//! ```text
//! hooks.before_prediction            (shaping: weight the carried force)
//! x-, F      = model.predict()
//! hooks.transition(F)
//! P-         = F P F^T + Q                                      (Eq. 6, 15)
//! h, H       = model.observe()
//! y          = o - h - H x-                                     (Eq. 7)
//! S          = H P- H^T + R,   K = P- H^T S^-1                  (Eqs. 8-9)
//! x+         = x- + K y                                         (Eq. 10)
//! P+         = (I - K H) P- (I - K H)^T + K R K^T  (Joseph)     (Eq. 11)
//! model.absorb(x+)
//! hooks.after_correction             (ML plant noise, shaping weights)
//! ```
//!
//! A reading of NaN means "no reading of that sensor at this step": its row
//! of `H` and its innovation are set to zero, which decouples it from `S`
//! and makes its column of `K` exactly zero, so the step equals one without
//! that sensor. Nothing is allocated after [`KalmanFilter::new`].

use super::gain::gain_by_rows;
use super::hooks::{Correction, Hook};
use super::innovation::innovation_statistics;
use super::smoother::SmootherRecord;
use super::ErrorStateModel;
use crate::linalg::{mul_into, Cholesky};
use crate::observers::InnovationStatistics;
use nalgebra::DMatrix;

/// What [`KalmanFilter::smooth`] gives of step k: `visit(k, model, Ps_k)`,
/// the model set to step k's smoothed state.
pub type SmoothedModel<'a, M> = dyn FnMut(usize, &M, &DMatrix<f64>) -> Result<(), String> + 'a;

/// An error-state Kalman filter on `model`, with the add-ons `hooks`.
#[derive(Debug, Clone)]
pub struct KalmanFilter<M, H = ()> {
    pub model: M,
    pub hooks: H,
    /// Plant noise on the model's noise states (`Q`'s diagonal there).
    plant_noise: Vec<f64>,
    p: DMatrix<f64>,
    f: DMatrix<f64>,
    ft: DMatrix<f64>,
    fp: DMatrix<f64>,
    fpf: DMatrix<f64>,
    h: DMatrix<f64>,
    ht: DMatrix<f64>,
    pht: DMatrix<f64>,
    s: DMatrix<f64>,
    k: DMatrix<f64>,
    ikh: DMatrix<f64>,
    ikht: DMatrix<f64>,
    tmp: DMatrix<f64>,
    chol: Cholesky,
    x_prior: Vec<f64>,
    dx: Vec<f64>,
    x: Vec<f64>,
    innovation: Vec<f64>,
    /// The last correction's NIS sample and `ln det S` (`None` after a
    /// step without one).
    statistics: Option<InnovationStatistics>,
    expected: Vec<f64>,
    present: Vec<bool>,
    /// Reading noise std (the model's, taken once: `R` is constant).
    std: Vec<f64>,
    row: Vec<f64>,
    /// Weights reported when no hook keeps any (all ones).
    ones: Vec<f64>,
    /// What the smoother needs, when kept ([`Self::keep_for_smoothing`]).
    record: Option<SmootherRecord>,
    retained: Vec<f64>,
    nominal: Vec<f64>,
    steps_taken: usize,
}

impl<M: ErrorStateModel, H: Hook<M>> KalmanFilter<M, H> {
    /// A filter with initial covariance `p0` (n x n) and initial plant noise
    /// `plant_noise` (one value per noise state of the model).
    pub fn new(model: M, hooks: H, p0: DMatrix<f64>, plant_noise: Vec<f64>) -> Self {
        let (n, m) = (model.state_len(), model.reading_len());
        assert_eq!(p0.shape(), (n, n), "P0 must be n x n");
        assert_eq!(plant_noise.len(), model.noise_states().len());
        let z = |r, c| DMatrix::zeros(r, c);
        Self {
            plant_noise,
            p: p0,
            f: z(n, n),
            ft: z(n, n),
            fp: z(n, n),
            fpf: z(n, n),
            h: z(m, n),
            ht: z(n, m),
            pht: z(n, m),
            s: z(m, m),
            k: z(n, m),
            ikh: z(n, n),
            ikht: z(n, n),
            tmp: z(n, n),
            chol: Cholesky::new(m),
            x_prior: vec![0.0; n],
            dx: vec![0.0; n],
            x: vec![0.0; n],
            innovation: vec![0.0; m],
            statistics: None,
            expected: vec![0.0; m],
            present: vec![true; m],
            std: model.reading_std().to_vec(),
            row: vec![0.0; m],
            ones: vec![1.0; n],
            record: None,
            retained: vec![0.0; n],
            nominal: Vec::new(),
            steps_taken: 0,
            model,
            hooks,
        }
    }

    /// Keeps, from now on and for at most `steps` steps, what the
    /// fixed-interval smoother needs ([`SmootherRecord`]); called before
    /// the first step. An error for a model without a smoother.
    pub fn keep_for_smoothing(&mut self, steps: usize) -> Result<(), String> {
        let len = self.model.nominal_len();
        if len == 0 {
            return Err("this filter's model has no smoother".into());
        }
        if self.steps_taken > 0 {
            return Err("the smoother's record starts before the first step".into());
        }
        let n = self.model.state_len();
        let mut record = SmootherRecord::new(n, len, steps);
        self.nominal = vec![0.0; len];
        self.model.save_nominal(&mut self.nominal);
        self.model.retained_mean(&mut self.retained);
        record.push_posterior(&self.p, &self.retained, &self.retained, &self.nominal)?;
        self.record = Some(record);
        Ok(())
    }

    /// The backward pass over the kept steps (docs/ALGORITHMS.md, "The
    /// fixed-interval smoother"): for k from the last step down to 0, the
    /// model is set to step k's smoothed state ([`ErrorStateModel::compose`])
    /// and `visit(k, model, Ps_k)` reads it. Consumes the record.
    pub fn smooth(&mut self, visit: &mut SmoothedModel<M>) -> Result<(), String> {
        let record = self
            .record
            .take()
            .ok_or("no smoother record: keep_for_smoothing was not called")?;
        let model = &mut self.model;
        record.backward(&mut |k, nominal, e, ps| {
            model.compose(nominal, e)?;
            visit(k, model, ps)
        })
    }

    /// One step: predict, then correct with `reading` (m values, NaN for a
    /// sensor without a reading) if there is one.
    pub fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        self.hooks
            .before_prediction(&mut self.model, &mut self.plant_noise);
        self.model.predict(&mut self.x_prior, &mut self.f)?;
        self.hooks.transition(&mut self.model, &mut self.f);
        self.propagate_covariance();
        if let Some(r) = self.record.as_mut() {
            r.push_prior(&self.f, &self.p, &self.x_prior)?;
        }
        self.steps_taken += 1;
        self.statistics = None;
        let corrected = reading.is_some();
        match reading {
            Some(o) => self.correct(o)?,
            None => self.model.skip_correction(&self.x_prior)?,
        }
        if let Some(r) = self.record.as_mut() {
            self.model.save_nominal(&mut self.nominal);
            self.model.retained_mean(&mut self.retained);
            let x = if corrected { &self.x } else { &self.x_prior };
            r.push_posterior(&self.p, x, &self.retained, &self.nominal)?;
        }
        Ok(())
    }

    /// `P- = F P F^T + Q`.
    fn propagate_covariance(&mut self) {
        self.f.transpose_to(&mut self.ft);
        mul_into(&mut self.fp, 1.0, &self.f, &self.p);
        mul_into(&mut self.fpf, 1.0, &self.fp, &self.ft);
        self.p.as_mut_slice().copy_from_slice(self.fpf.as_slice());
        self.model.add_plant_noise(&self.plant_noise, &mut self.p);
    }

    fn correct(&mut self, o: &[f64]) -> Result<(), String> {
        let (n, m) = (self.model.state_len(), self.model.reading_len());
        if o.len() != m {
            return Err(format!("a reading has {} values, expected {m}", o.len()));
        }
        self.model.observe(&mut self.expected, &mut self.h)?;
        let prior_is_zero = self.x_prior.iter().all(|&v| v == 0.0);
        for i in 0..m {
            self.present[i] = !o[i].is_nan();
            if !self.present[i] {
                self.innovation[i] = 0.0;
                for c in 0..n {
                    self.h[(i, c)] = 0.0;
                }
                continue;
            }
            self.innovation[i] = o[i] - self.expected[i];
            if !prior_is_zero {
                let hx: f64 = (0..n).map(|c| self.h[(i, c)] * self.x_prior[c]).sum();
                self.innovation[i] -= hx;
            }
        }
        let std = &self.std;
        self.h.transpose_to(&mut self.ht);
        mul_into(&mut self.pht, 1.0, &self.p, &self.ht);
        mul_into(&mut self.s, 1.0, &self.h, &self.pht);
        for i in 0..m {
            self.s[(i, i)] += std[i] * std[i];
        }
        self.chol
            .factor(&self.s)
            .map_err(|_| "the innovation covariance S lost positive definiteness".to_string())?;
        // K = P- H^T S^-1, row by row: S k_i^T = (P- H^T)_i^T (S symmetric).
        gain_by_rows(&self.chol, &self.pht, &mut self.row, &mut self.k);
        let present = &self.present;
        self.statistics = innovation_statistics(
            &self.chol,
            &self.s,
            &self.innovation,
            |i| present[i],
            &mut self.row,
        );
        for i in 0..n {
            self.dx[i] = (0..m).map(|j| self.k[(i, j)] * self.innovation[j]).sum();
            self.x[i] = if prior_is_zero {
                self.dx[i]
            } else {
                self.x_prior[i] + self.dx[i]
            };
        }
        self.joseph_update();
        for i in 0..n {
            // A variance of exactly 0 is a state known exactly (the
            // augmented filter's noise states with a weight of 0).
            if !(self.p[(i, i)] >= 0.0 && self.p[(i, i)].is_finite()) {
                return Err(format!(
                    "the state covariance lost positive definiteness (P[{i},{i}] = {})",
                    self.p[(i, i)]
                ));
            }
        }
        if self.x.iter().any(|v| !v.is_finite()) {
            return Err("the state correction is not finite".into());
        }
        self.model.absorb(&self.x)?;
        let c = Correction {
            x_prior: &self.x_prior,
            correction: &self.dx,
            x: &self.x,
            propagated: &self.fpf,
            p: &self.p,
            gain: &self.k,
            h: &self.h,
            s: &self.s,
            innovation: &self.innovation,
            present: &self.present,
        };
        self.hooks
            .after_correction(&mut self.model, &c, &mut self.plant_noise);
        Ok(())
    }

    /// `P+ = (I - K H) P- (I - K H)^T + K R K^T`, symmetrized.
    fn joseph_update(&mut self) {
        let (n, m, std) = (self.p.nrows(), self.std.len(), &self.std);
        mul_into(&mut self.ikh, -1.0, &self.k, &self.h);
        for i in 0..n {
            self.ikh[(i, i)] += 1.0;
        }
        self.ikh.transpose_to(&mut self.ikht);
        mul_into(&mut self.tmp, 1.0, &self.ikh, &self.p);
        mul_into(&mut self.p, 1.0, &self.tmp, &self.ikht);
        for i in 0..n {
            for j in 0..n {
                let mut v = 0.0;
                for c in 0..m {
                    v += self.k[(i, c)] * std[c] * std[c] * self.k[(j, c)];
                }
                self.p[(i, j)] += v;
            }
        }
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
                self.p[(i, j)] = v;
                self.p[(j, i)] = v;
            }
        }
    }

    /// `P` (after the last correction, or `P-` after a step without one).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// The last innovation `y` (m).
    pub fn innovation(&self) -> &[f64] {
        &self.innovation
    }

    /// The last correction's `nu^T S^-1 nu` and `ln det S` on the readings
    /// present (`None` after a step without a correction).
    pub fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.statistics
    }

    /// The last gain `K` (n x m).
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.k
    }

    /// The last posterior mean `x+` (n; zeros before the first correction).
    pub fn posterior(&self) -> &[f64] {
        &self.x
    }

    /// The plant noise on the model's noise states.
    pub fn plant_noise(&self) -> &[f64] {
        &self.plant_noise
    }

    /// The hooks' shaping weights, or ones.
    pub fn weights(&self) -> &[f64] {
        self.hooks.weights().unwrap_or(&self.ones)
    }
}
