//! One step's work before its end: the readings' weights, the model at the
//! step's start, the iterations' start and the Newton (chord) iterations
//! on `x1` and, trapezoidal, `P1` (module doc, "The iterations' start" and
//! "The iterations").

use super::point::newton_matrix;
use super::{max_abs, same_bits, symmetrize, ContinuousFilter, ContinuousModel, CovarianceRule};

/// The chord method keeps the Newton matrices while each iteration cuts
/// the state's residual at least this many times...
const CHORD_CONTRACTION: f64 = 0.1;
/// ... and the last change of `P1` is at most this much of `1 + max|P1|`.
const CHORD_COVARIANCE_CHANGE: f64 = 1e-2;

impl<M: ContinuousModel> ContinuousFilter<M> {
    /// `W`'s diagonal from the reading `y` (`m` values): `1 / std^2`, zero
    /// for a NaN (an absent sensor).
    pub(super) fn weigh_reading(&mut self, y: &[f64]) -> Result<(), String> {
        let m = self.w.len();
        if y.len() != m {
            return Err(format!("a reading has {} values, expected {m}", y.len()));
        }
        for i in 0..m {
            if y[i].is_infinite() {
                return Err(format!("reading[{i}] is not finite ({})", y[i]));
            }
            self.w[i] = if y[i].is_nan() {
                0.0
            } else {
                1.0 / (self.std[i] * self.std[i])
            };
        }
        Ok(())
    }

    /// The model, the gain, `g0` and `Pdot0` at the step's start, and the
    /// innovation reported.
    pub(super) fn evaluate_start(
        &mut self,
        reading: Option<&[f64]>,
        correcting: bool,
    ) -> Result<(), String> {
        if same_bits(&self.end_at, &self.x) {
            // The model at x0 is the last step's converged end: the same
            // values it would compute again.
            std::mem::swap(&mut self.start, &mut self.end);
            self.end_at.fill(f64::NAN);
            let measured_with = Some(&self.end_w[..]).filter(|_| self.end_measured);
            self.start
                .evaluate_again(&mut self.model, &self.x, reading, &self.w, measured_with)?;
        } else {
            self.start
                .evaluate(&mut self.model, &self.x, reading, &self.w)?;
        }
        self.start.drive(&self.p, correcting);
        self.start
            .rate(&self.p, &self.qc, correcting, &mut self.fp, &mut self.psp);
        if correcting {
            self.innovation.copy_from_slice(&self.start.dy);
        } else {
            self.innovation.fill(0.0);
        }
        if let Some(i) = self.start.g.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "the state derivative is not finite at the step's start (g[{i}] = {})",
                self.start.g[i]
            ));
        }
        Ok(())
    }

    /// The iterations' start (module doc, "The iterations' start").
    pub(super) fn start_iterations(&mut self, correcting: bool) {
        let (n, dt) = (self.x.len(), self.dt);
        // The state: the trapezoid linearized at x0,
        // x1 = x0 + (I - dt/2 (F0 - K0 H0))^-1 dt g0, or the explicit
        // Euler step if that matrix is singular.
        newton_matrix(&self.start, correcting, dt, 1.0, &mut self.newton);
        for i in 0..n {
            self.residual[i] = dt * self.start.g[i];
        }
        if self.lu.factor(&self.newton).is_ok() {
            self.lu
                .solve_in_place(&mut self.residual, &mut self.scratch);
        }
        for i in 0..n {
            self.x1[i] = self.x[i] + self.residual[i];
        }
        let extrapolate = self.last_converged
            && self.last_correcting == correcting
            && (!correcting || same_bits(&self.last_w, &self.w));
        self.last_converged = false;
        if self.rule == CovarianceRule::Trapezoidal {
            // P1: P0 plus the last step's change when that keeps the
            // diagonal positive, else P0. Not the explicit step: it may be
            // far off (indefinite) when dt |P S| > 1, and the quadratic
            // equation has other roots than the positive one.
            self.p1.copy_from(&self.p);
            if extrapolate && (0..n).all(|i| self.p[(i, i)] + self.last_p_change[(i, i)] > 0.0) {
                self.p1 += &self.last_p_change;
            }
        } else {
            for (p1, (p, pd)) in self
                .p1
                .as_mut_slice()
                .iter_mut()
                .zip(self.p.as_slice().iter().zip(self.start.pdot.as_slice()))
            {
                *p1 = p + dt * pd;
            }
        }
        symmetrize(&mut self.p1);
    }

    /// The iterations on `x1` (and, trapezoidal, `P1`) until they converge
    /// (module doc, "The iterations"); `Err` after `max_iterations`.
    pub(super) fn iterate(
        &mut self,
        reading: Option<&[f64]>,
        correcting: bool,
    ) -> Result<(), String> {
        let trapezoidal = self.rule == CovarianceRule::Trapezoidal;
        let (mut r_norm, mut p_change) = (f64::NAN, 0.0_f64);
        self.iterations = 0;
        while self.iterations < self.max_iterations {
            self.iterations += 1;
            let r_last = r_norm;
            r_norm = self.evaluate_end(reading, correcting)?;
            // The Newton matrices are factored at the first iterate and
            // again only where the iterations stop contracting or P moved
            // far (a chord method: module doc, "The iterations").
            let refactor = self.iterations == 1
                || !(r_norm <= CHORD_CONTRACTION * r_last)
                || p_change > CHORD_COVARIANCE_CHANGE * (1.0 + max_abs(self.p1.as_slice()));
            if trapezoidal {
                self.newton_on_covariance(self.dt, correcting, refactor)?;
                p_change = max_abs(&self.riccati_step);
                if !p_change.is_finite() {
                    return Err(format!(
                        "the state covariance is not finite in the step's iterations (last change \
                         of P {p_change})"
                    ));
                }
            }
            if self.converged(r_norm, p_change) {
                return Ok(());
            }
            self.newton_on_state(correcting, refactor)?;
        }
        Err(format!(
            "the state equation did not converge in {} Newton iterations: residual {r_norm:e} \
             (tolerance {:e}), last change of P {p_change:e}",
            self.max_iterations, self.tolerance
        ))
    }

    /// The model at `x1`, `g1` with the gain's `P` (`P1` trapezoidal, else
    /// `P0`), and the state's residual `r`; its `max|r|`.
    fn evaluate_end(&mut self, reading: Option<&[f64]>, correcting: bool) -> Result<f64, String> {
        let (n, dt) = (self.x.len(), self.dt);
        self.end_at.fill(f64::NAN);
        self.end
            .evaluate(&mut self.model, &self.x1, reading, &self.w)?;
        self.end_at.copy_from_slice(&self.x1);
        self.end_measured = correcting;
        self.end_w.copy_from_slice(&self.w);
        let trapezoidal = self.rule == CovarianceRule::Trapezoidal;
        let p_gain = if trapezoidal { &self.p1 } else { &self.p };
        self.end.drive(p_gain, correcting);
        for i in 0..n {
            self.residual[i] =
                self.x1[i] - self.x[i] - 0.5 * dt * (self.start.g[i] + self.end.g[i]);
        }
        let r_norm = max_abs(&self.residual);
        if !r_norm.is_finite() {
            return Err(format!(
                "the state is not finite in the step's iterations (residual {r_norm})"
            ));
        }
        Ok(r_norm)
    }

    /// The convergence test: `max|r| <= tol (1 + max|x1|)` and the last
    /// change of `P1` `<= tol (1 + max|P1|)` (zero for the Euler rule).
    fn converged(&self, r_norm: f64, p_change: f64) -> bool {
        let tol = self.tolerance;
        r_norm <= tol * (1.0 + max_abs(&self.x1))
            && p_change <= tol * (1.0 + max_abs(self.p1.as_slice()))
    }

    /// The state's Newton (chord) step on `x1`, `J` factored again if
    /// `refactor`.
    fn newton_on_state(&mut self, correcting: bool, refactor: bool) -> Result<(), String> {
        let (n, dt) = (self.x.len(), self.dt);
        if self.rule == CovarianceRule::Trapezoidal && correcting {
            // The state's step from the residual at the P1 just
            // updated (`g1` is linear in P1: the block Gauss-Seidel
            // step of the coupled system), and J with its K1.
            self.end.drive(&self.p1, correcting);
            for i in 0..n {
                self.residual[i] =
                    self.x1[i] - self.x[i] - 0.5 * dt * (self.start.g[i] + self.end.g[i]);
            }
        }
        if refactor {
            // J = I - dt/2 (F1 - K1 H1), K1 H1 = P S.
            newton_matrix(&self.end, correcting, dt, 1.0, &mut self.newton);
            self.lu
                .factor(&self.newton)
                .map_err(|e| format!("the Newton matrix I - dt/2 (F - K H) is singular ({e:?})"))?;
        }
        for r in self.residual.iter_mut() {
            *r = -*r;
        }
        self.lu
            .solve_in_place(&mut self.residual, &mut self.scratch);
        for i in 0..n {
            self.x1[i] += self.residual[i];
        }
        Ok(())
    }
}
