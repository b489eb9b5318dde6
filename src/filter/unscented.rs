//! The scaled unscented Kalman filter (Julier & Uhlmann, "Unscented
//! filtering and nonlinear estimation", Proc. IEEE 92(3), 2004; Wan & van
//! der Merwe, "The unscented Kalman filter for nonlinear estimation", 2000),
//! generic over an [`UnscentedModel`], with additive plant and reading noise.
//!
//! ```text
//! L = state length, lambda = alpha^2 (L + kappa) - L
//! Wm_0 = lambda / (L + lambda),  Wc_0 = Wm_0 + 1 - alpha^2 + beta,
//! Wm_i = Wc_i = w = 1 / (2 (L + lambda))                 (i = 1..2L)
//! S          = chol((L + lambda) P)          (lower; S_i its column i)
//! X_0 = x,  X_i = x + S_i,  X_{L+i} = x - S_i
//! X_i       <- model.propagate(i, X_i)       (in the propagation order)
//! x-         = sum Wm_i X_i
//! P-         = sum Wc_i (X_i - x-)(X_i - x-)^T + Q            (Q full)
//! Y_i        = model.measure(i, X_i)         (points not redrawn)
//! y_mean     = sum Wm_i Y_i
//! P0         = P- - Q                 (the propagated points' covariance)
//! Pxy0       = sum Wc_i (X_i - x-)(Y_i - y_mean)^T,   G = P0^-1 Pxy0
//! Pyy        = sum Wc_i (Y_i - y_mean)(Y_i - y_mean)^T + G^T Q G + diag(std^2)
//! Pxy        = Pxy0 + Q G
//! K          = Pxy Pyy^-1
//! x+         = x- + K (y - y_mean),   P+ = P- - K Pyy K^T  (symmetrized)
//! model.absorb(x+)                           (may adjust the mean)
//! ```
//!
//! The points are not redrawn after the prediction (a model keeps state per
//! propagated point: its readings come from what it stored), so they do not
//! carry the plant noise `Q` added to `P-`. Its share of `Pyy` and `Pxy` is
//! added through the points' statistical linearization of the readings,
//! `H = Pxy0^T P0^-1` (Lefebvre, Bruyninckx & De Schutter, IEEE TAC 47(8),
//! 2002): `Pyy += H Q H^T`, `Pxy += Q H^T`. For linear readings `H` is their
//! matrix and the step is the Kalman filter's; without it the gain would
//! ignore `Q`. With `Q = 0` the term is skipped.
//!
//! The sums are formed from deviations from the propagated central point
//! (see [`UnscentedFilter::step`]): with alpha = 1e-3, `Wm_0` is about -1e6,
//! and the textbook sums lose the digits of a state far from the origin.
//!
//! A reading of NaN means "no reading of that sensor at this step": its
//! rows and columns of `Pyy` are zeroed (with a unit diagonal), its column
//! of `Pxy` and its innovation set to zero, so its column of `K` is exactly
//! zero and the step equals one without that sensor. `step(None)` only
//! predicts: the prior becomes the state. Nothing is allocated after
//! [`UnscentedFilter::new`].

use super::gain::gain_by_rows;
use super::innovation::innovation_statistics;
use super::sigma_sums::{deviations, outer_sum};
use crate::linalg::{mul_into, Cholesky};
use crate::observers::InnovationStatistics;
use nalgebra::DMatrix;

/// What the unscented filter needs of a model. Every call about a sigma
/// point carries the point's index (`0..2L+1`), so that a model may keep
/// state per point (an integrator's history per trajectory).
pub trait UnscentedModel {
    /// Length `L` of the state.
    fn state_len(&self) -> usize;
    /// Number `m` of readings of a step.
    fn reading_len(&self) -> usize;
    /// Standard deviations of the readings' noise (`m`): `Rv = diag(std^2)`.
    fn reading_std(&self) -> &[f64];
    /// Propagates sigma point `point` one step (one step of the model's
    /// integrator), in place.
    fn propagate(&mut self, point: usize, x: &mut [f64]) -> Result<(), String>;
    /// The readings `y` (`m`) of propagated point `point`, whose state is
    /// `x`; the model may use what it stored when propagating that point.
    fn measure(&mut self, point: usize, x: &[f64], y: &mut [f64]) -> Result<(), String>;
    /// May adjust the corrected mean (put dependent coordinates back on the
    /// constraints). The default keeps it.
    fn absorb(&mut self, _x: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
}

/// The parameters of the scaled unscented transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnscentedParameters {
    /// Spread of the points around the mean (> 0, typically 1e-4..1).
    pub alpha: f64,
    /// Prior knowledge of the distribution (2 is optimal for a Gaussian).
    pub beta: f64,
    /// Secondary scaling (0, or 3 - L).
    pub kappa: f64,
}

impl Default for UnscentedParameters {
    fn default() -> Self {
        Self {
            alpha: 1e-3,
            beta: 2.0,
            kappa: 0.0,
        }
    }
}

/// The weights of the points for a state length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnscentedWeights {
    /// `Wm_0 = lambda / (L + lambda)`.
    pub mean0: f64,
    /// `Wc_0 = Wm_0 + 1 - alpha^2 + beta`.
    pub covariance0: f64,
    /// `Wm_i = Wc_i = 1 / (2 (L + lambda))`, i > 0.
    pub other: f64,
}

impl UnscentedParameters {
    /// `L + lambda = alpha^2 (L + kappa)`.
    pub fn spread(&self, state_len: usize) -> f64 {
        self.alpha * self.alpha * (state_len as f64 + self.kappa)
    }

    /// The weights for a state of length `state_len`.
    pub fn weights(&self, state_len: usize) -> UnscentedWeights {
        let s = self.spread(state_len);
        let mean0 = (s - state_len as f64) / s;
        UnscentedWeights {
            mean0,
            covariance0: mean0 + 1.0 - self.alpha * self.alpha + self.beta,
            other: 1.0 / (2.0 * s),
        }
    }

    /// Whether the parameters make a transform for a state of length
    /// `state_len`; the error names the parameter and its value.
    pub fn check(&self, state_len: usize) -> Result<(), String> {
        let Self { alpha, beta, kappa } = *self;
        if !(alpha > 0.0 && alpha.is_finite()) {
            return Err(format!("alpha must be finite and > 0, got {alpha}"));
        }
        if !beta.is_finite() {
            return Err(format!("beta must be finite, got {beta}"));
        }
        if !kappa.is_finite() {
            return Err(format!("kappa must be finite, got {kappa}"));
        }
        if state_len == 0 {
            return Err("the state length must be > 0, got 0".into());
        }
        let s = self.spread(state_len);
        if state_len as f64 + kappa <= 0.0 {
            return Err(format!(
                "kappa = {kappa} makes L + lambda = {s} <= 0 for L = {state_len}"
            ));
        }
        // L + kappa > 0 here: only alpha can under- or overflow the spread.
        if !(s > 0.0 && s.is_finite()) {
            return Err(format!(
                "alpha = {alpha} makes L + lambda = {s} (not finite and > 0) for L = {state_len}"
            ));
        }
        Ok(())
    }
}

/// A scaled unscented Kalman filter on `model`.
#[derive(Debug, Clone)]
pub struct UnscentedFilter<M> {
    pub model: M,
    params: UnscentedParameters,
    /// `L + lambda`.
    spread: f64,
    /// `w = Wm_i = Wc_i`, i > 0.
    w: f64,
    /// `beta - alpha^2`: the coefficient of `m m^T` in the deviation form
    /// (see [`Self::step`]).
    central: f64,
    x: Vec<f64>,
    p: DMatrix<f64>,
    /// Lower Cholesky factor of `(L + lambda) P`, for the next draw.
    sqrt: DMatrix<f64>,
    q: DMatrix<f64>,
    std: Vec<f64>,
    order: Vec<usize>,
    seen: Vec<bool>,
    /// The sigma points, one per column (`L x (2L+1)`), propagated in place.
    points: DMatrix<f64>,
    /// Their readings (`m x (2L+1)`).
    readings: DMatrix<f64>,
    /// `e_i = X_i - X_0` (`L x 2L`) and `d_i = Y_i - Y_0` (`m x 2L`).
    e: DMatrix<f64>,
    d: DMatrix<f64>,
    dm: Vec<f64>,
    dy: Vec<f64>,
    x_prior: Vec<f64>,
    p_prior: DMatrix<f64>,
    /// `P0 = P- - Q`, its factorization, `G = P0^-1 Pxy0`, `Q G`, `G^T Q G`.
    p_points: DMatrix<f64>,
    chol_points: Cholesky,
    g: DMatrix<f64>,
    gt: DMatrix<f64>,
    qg: DMatrix<f64>,
    gqg: DMatrix<f64>,
    column: Vec<f64>,
    x_new: Vec<f64>,
    p_new: DMatrix<f64>,
    sqrt_new: DMatrix<f64>,
    y_mean: Vec<f64>,
    pyy: DMatrix<f64>,
    pxy: DMatrix<f64>,
    k: DMatrix<f64>,
    kt: DMatrix<f64>,
    kpyy: DMatrix<f64>,
    kpk: DMatrix<f64>,
    chol: Cholesky,
    row: Vec<f64>,
    innovation: Vec<f64>,
    /// The last correction's NIS sample and `ln det Pyy` (`None` without).
    statistics: Option<InnovationStatistics>,
    present: Vec<bool>,
}

impl<M: UnscentedModel> UnscentedFilter<M> {
    /// A filter at mean `x0` (L) and covariance `p0` (L x L, symmetric
    /// positive definite), with plant noise `q` (L x L, symmetric, added to
    /// every prediction).
    pub fn new(
        model: M,
        x0: Vec<f64>,
        p0: DMatrix<f64>,
        q: DMatrix<f64>,
        params: UnscentedParameters,
    ) -> Result<Self, String> {
        let (l, m) = (model.state_len(), model.reading_len());
        params.check(l)?;
        if x0.len() != l {
            return Err(format!("x0 has {} values, expected L = {l}", x0.len()));
        }
        if x0.iter().any(|v| !v.is_finite()) {
            return Err("x0 is not finite".into());
        }
        for (name, a) in [("P0", &p0), ("Q", &q)] {
            if a.shape() != (l, l) {
                return Err(format!("{name} is {:?}, expected {l} x {l}", a.shape()));
            }
            check_symmetric(name, a)?;
        }
        let std = model.reading_std().to_vec();
        if std.len() != m {
            return Err(format!(
                "the model gives {} reading std, expected m = {m}",
                std.len()
            ));
        }
        if let Some(i) = std.iter().position(|s| !(s.is_finite() && *s >= 0.0)) {
            return Err(format!(
                "reading std[{i}] must be finite and >= 0, got {}",
                std[i]
            ));
        }
        let n = 2 * l + 1;
        let z = |r, c| DMatrix::zeros(r, c);
        let mut filter = Self {
            model,
            params,
            spread: params.spread(l),
            w: params.weights(l).other,
            central: params.beta - params.alpha * params.alpha,
            x: x0,
            p: p0,
            sqrt: z(l, l),
            q,
            std,
            order: (0..n).collect(),
            seen: vec![false; n],
            points: z(l, n),
            readings: z(m, n),
            e: z(l, n - 1),
            d: z(m, n - 1),
            dm: vec![0.0; l],
            dy: vec![0.0; m],
            x_prior: vec![0.0; l],
            p_prior: z(l, l),
            p_points: z(l, l),
            chol_points: Cholesky::new(l),
            g: z(l, m),
            gt: z(m, l),
            qg: z(l, m),
            gqg: z(m, m),
            column: vec![0.0; l],
            x_new: vec![0.0; l],
            p_new: z(l, l),
            sqrt_new: z(l, l),
            y_mean: vec![0.0; m],
            pyy: z(m, m),
            pxy: z(l, m),
            k: z(l, m),
            kt: z(m, l),
            kpyy: z(l, m),
            kpk: z(l, l),
            chol: Cholesky::new(m),
            row: vec![0.0; m],
            innovation: vec![0.0; m],
            statistics: None,
            present: vec![true; m],
        };
        scaled_cholesky(&filter.p, filter.spread, &mut filter.sqrt).map_err(|j| {
            format!("the initial covariance P0 is not positive definite (pivot {j})")
        })?;
        Ok(filter)
    }

    /// One step: predict, then correct with `reading` (m values, NaN for a
    /// sensor without a reading), or let the prior be the state (`None`).
    ///
    /// The weighted sums are formed from the deviations from the propagated
    /// central point, `e_i = X_i - X_0`, `d_i = Y_i - Y_0` (i > 0):
    ///
    /// ```text
    /// m  = w sum e_i,   x- = X_0 + m,   my = w sum d_i,   y_mean = Y_0 + my
    /// P- = w sum e_i e_i^T + (beta - alpha^2) m m^T + Q
    /// Pyy = w sum d_i d_i^T + (beta - alpha^2) my my^T + Rv
    /// Pxy = w sum e_i d_i^T + (beta - alpha^2) m my^T
    /// ```
    ///
    /// These are the textbook sums exactly: `sum Wm_i = 1` and `e_0 = 0`
    /// give `sum Wm_i X_i = X_0 + m`; expanding `X_i - x- = e_i - m`, the
    /// `Wm` part of the covariance is `w sum e_i e_i^T - m m^T`, and
    /// `Wc_0 - Wm_0 = 1 - alpha^2 + beta` adds `(1 - alpha^2 + beta) m m^T`.
    /// Numerically they differ: `Wm_0` (about -1e6 for alpha = 1e-3) never
    /// multiplies a point, the large central value `X_0` is subtracted once
    /// (exactly, the points being close), and every product is at the scale
    /// of the spread; the covariances are sums of squares plus
    /// `(beta - alpha^2) m m^T`, positive semi-definite for beta >= alpha^2.
    /// The sums run over the points' indices, whatever the propagation
    /// order, so the order cannot change a bit.
    ///
    /// After an `Err`, the mean and covariance are those before the step
    /// (the model may have moved).
    pub fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        let (l, m) = (self.x.len(), self.std.len());
        if let Some(y) = reading {
            if y.len() != m {
                return Err(format!("a reading has {} values, expected {m}", y.len()));
            }
        }
        self.draw();
        for &point in &self.order {
            let column = &mut self.points.as_mut_slice()[point * l..(point + 1) * l];
            self.model.propagate(point, column)?;
            if column.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "sigma point {point} was propagated to a non-finite state"
                ));
            }
        }
        self.predict();
        self.statistics = None;
        match reading {
            Some(y) => self.correct(y)?,
            None => {
                self.x_new.copy_from_slice(&self.x_prior);
                self.p_new.copy_from(&self.p_prior);
            }
        }
        if self.x_new.iter().any(|v| !v.is_finite()) {
            return Err("the state mean is not finite".into());
        }
        // Factored now, for the next draw: a covariance that is not positive
        // definite is the error of the step that made it.
        scaled_cholesky(&self.p_new, self.spread, &mut self.sqrt_new)
            .map_err(|j| format!("the state covariance P is not positive definite (pivot {j})"))?;
        std::mem::swap(&mut self.x, &mut self.x_new);
        std::mem::swap(&mut self.p, &mut self.p_new);
        std::mem::swap(&mut self.sqrt, &mut self.sqrt_new);
        Ok(())
    }

    /// `X_0 = x`, `X_i = x + S_i`, `X_{L+i} = x - S_i`.
    fn draw(&mut self) {
        let l = self.x.len();
        for c in 0..2 * l + 1 {
            for r in 0..l {
                let s = match c {
                    0 => 0.0,
                    c if c <= l => self.sqrt[(r, c - 1)],
                    c => -self.sqrt[(r, c - 1 - l)],
                };
                self.points[(r, c)] = self.x[r] + s;
            }
        }
    }

    /// `x-`, `P-` from the propagated points (deviation form).
    fn predict(&mut self) {
        let l = self.x.len();
        deviations(&self.points, &mut self.e, self.w, &mut self.dm);
        for r in 0..l {
            self.x_prior[r] = self.points[(r, 0)] + self.dm[r];
        }
        outer_sum(
            &mut self.p_points,
            self.w,
            &self.e,
            &self.e,
            self.central,
            &self.dm,
            &self.dm,
        );
        for r in 0..l {
            for c in 0..l {
                // Q's symmetric part, so that P- stays exactly symmetric.
                let q = 0.5 * (self.q[(r, c)] + self.q[(c, r)]);
                self.p_prior[(r, c)] = self.p_points[(r, c)] + q;
            }
        }
    }

    fn correct(&mut self, y: &[f64]) -> Result<(), String> {
        let (l, m) = (self.x.len(), self.std.len());
        for &point in &self.order {
            let x = &self.points.as_slice()[point * l..(point + 1) * l];
            let out = &mut self.readings.as_mut_slice()[point * m..(point + 1) * m];
            self.model.measure(point, x, out)?;
        }
        for (i, v) in y.iter().enumerate() {
            self.present[i] = !v.is_nan();
        }
        for point in 0..2 * l + 1 {
            for i in (0..m).filter(|&i| self.present[i]) {
                if !self.readings[(i, point)].is_finite() {
                    return Err(format!("reading {i} of sigma point {point} is not finite"));
                }
            }
        }
        deviations(&self.readings, &mut self.d, self.w, &mut self.dy);
        for i in 0..m {
            self.y_mean[i] = self.readings[(i, 0)] + self.dy[i];
        }
        outer_sum(
            &mut self.pyy,
            self.w,
            &self.d,
            &self.d,
            self.central,
            &self.dy,
            &self.dy,
        );
        for i in 0..m {
            self.pyy[(i, i)] += self.std[i] * self.std[i];
        }
        outer_sum(
            &mut self.pxy,
            self.w,
            &self.e,
            &self.d,
            self.central,
            &self.dm,
            &self.dy,
        );
        if self.q.iter().any(|&v| v != 0.0) {
            self.add_plant_noise()?;
        }
        for i in 0..m {
            if self.present[i] {
                self.innovation[i] = y[i] - self.y_mean[i];
                continue;
            }
            // Decoupled with a unit variance and no innovation: its column
            // of K is exactly zero, the rest is the step without it.
            self.innovation[i] = 0.0;
            for j in 0..m {
                self.pyy[(i, j)] = 0.0;
                self.pyy[(j, i)] = 0.0;
            }
            self.pyy[(i, i)] = 1.0;
            for r in 0..l {
                self.pxy[(r, i)] = 0.0;
            }
        }
        self.chol
            .factor(&self.pyy)
            .map_err(|_| "the reading covariance Pyy is not positive definite".to_string())?;
        // K = Pxy Pyy^-1, row by row: Pyy k_r^T = (Pxy)_r^T (Pyy symmetric).
        gain_by_rows(&self.chol, &self.pxy, &mut self.row, &mut self.k);
        let (present, innovation) = (&self.present, &self.innovation);
        let (pyy, row) = (&self.pyy, &mut self.row);
        self.statistics = innovation_statistics(&self.chol, pyy, innovation, |i| present[i], row);
        for r in 0..l {
            let dx: f64 = (0..m).map(|j| self.k[(r, j)] * self.innovation[j]).sum();
            self.x_new[r] = self.x_prior[r] + dx;
        }
        self.k.transpose_to(&mut self.kt);
        mul_into(&mut self.kpyy, 1.0, &self.k, &self.pyy);
        mul_into(&mut self.kpk, 1.0, &self.kpyy, &self.kt);
        for r in 0..l {
            for c in 0..=r {
                let v = 0.5 * (self.kpk[(r, c)] + self.kpk[(c, r)]);
                let v = self.p_prior[(r, c)] - v;
                self.p_new[(r, c)] = v;
                self.p_new[(c, r)] = v;
            }
        }
        self.model.absorb(&mut self.x_new)
    }

    /// `G = P0^-1 Pxy0`, `Pxy += Q G`, `Pyy += G^T Q G` (Q's share, which
    /// the points do not carry; see the module's doc).
    fn add_plant_noise(&mut self) -> Result<(), String> {
        let (l, m) = (self.x.len(), self.std.len());
        self.chol_points.factor(&self.p_points).map_err(|_| {
            "the propagated points' covariance P- - Q is not positive definite".to_string()
        })?;
        for j in 0..m {
            for r in 0..l {
                self.column[r] = self.pxy[(r, j)];
            }
            self.chol_points.solve_in_place(&mut self.column);
            for r in 0..l {
                self.g[(r, j)] = self.column[r];
            }
        }
        // P0 is factored: its workspace now takes Q's symmetric part (as in P-).
        for r in 0..l {
            for c in 0..l {
                self.p_points[(r, c)] = 0.5 * (self.q[(r, c)] + self.q[(c, r)]);
            }
        }
        mul_into(&mut self.qg, 1.0, &self.p_points, &self.g);
        self.g.transpose_to(&mut self.gt);
        mul_into(&mut self.gqg, 1.0, &self.gt, &self.qg);
        for r in 0..l {
            for j in 0..m {
                self.pxy[(r, j)] += self.qg[(r, j)];
            }
        }
        for i in 0..m {
            for j in 0..=i {
                let v = 0.5 * (self.gqg[(i, j)] + self.gqg[(j, i)]);
                self.pyy[(i, j)] += v;
                if i != j {
                    self.pyy[(j, i)] += v;
                }
            }
        }
        Ok(())
    }

    /// The mean `x` (after the last step).
    pub fn mean(&self) -> &[f64] {
        &self.x
    }

    /// The covariance `P` (after the last step).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// `y - y_mean` of the last correction (m; 0 for a sensor without a
    /// reading).
    pub fn innovation(&self) -> &[f64] {
        &self.innovation
    }

    /// The last correction's `nu^T Pyy^-1 nu` and `ln det Pyy` on the
    /// readings present (`None` after a step without a correction).
    pub fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.statistics
    }

    /// The gain `K` of the last correction (L x m).
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.k
    }

    /// The plant noise `Q` (L x L), added to every prediction (its
    /// symmetric part).
    pub fn plant_noise(&self) -> &DMatrix<f64> {
        &self.q
    }

    /// The plant noise, to change between steps.
    pub fn plant_noise_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.q
    }

    pub fn parameters(&self) -> UnscentedParameters {
        self.params
    }

    /// The number of sigma points, `2L + 1`.
    pub fn sigma_points(&self) -> usize {
        2 * self.x.len() + 1
    }

    /// The order in which the points are propagated and measured: a
    /// permutation of `0..2L+1` (the default is that range). The results do
    /// not depend on it.
    pub fn set_propagation_order(&mut self, order: &[usize]) -> Result<(), String> {
        let n = self.sigma_points();
        if order.len() != n {
            return Err(format!(
                "the propagation order has {} points, expected 2L + 1 = {n}",
                order.len()
            ));
        }
        self.seen.fill(false);
        for &i in order {
            if i >= n || self.seen[i] {
                return Err(format!(
                    "the propagation order is not a permutation of 0..{n} (point {i})"
                ));
            }
            self.seen[i] = true;
        }
        self.order.copy_from_slice(order);
        Ok(())
    }

    pub fn propagation_order(&self) -> &[usize] {
        &self.order
    }
}

/// The lower Cholesky factor of `spread * a` (its lower triangle read),
/// into `l` (zero above the diagonal); `Err(j)` at a pivot that is not
/// positive. `crate::linalg::Cholesky` keeps its factor private, and the
/// draw needs the factor's columns.
fn scaled_cholesky(a: &DMatrix<f64>, spread: f64, l: &mut DMatrix<f64>) -> Result<(), usize> {
    let n = a.nrows();
    l.fill(0.0);
    for j in 0..n {
        let mut d = spread * a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(j);
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..n {
            let mut s = spread * a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// `a` finite and symmetric (to round-off of its largest entry).
fn check_symmetric(name: &str, a: &DMatrix<f64>) -> Result<(), String> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(format!("{name} is not finite"));
    }
    let scale = a.amax();
    for r in 0..a.nrows() {
        for c in 0..r {
            if (a[(r, c)] - a[(c, r)]).abs() > 1e-12 * scale {
                return Err(format!(
                    "{name} is not symmetric ({name}[{r},{c}] = {}, {name}[{c},{r}] = {})",
                    a[(r, c)],
                    a[(c, r)]
                ));
            }
        }
    }
    Ok(())
}
