//! The continuous-time extended Kalman filter (the Kalman-Bucy filter,
//! extended: Jazwinski, "Stochastic Processes and Filtering Theory", 1970;
//! Gelb (ed.), "Applied Optimal Estimation", 1974, the continuous extended
//! Kalman filter of its nonlinear-estimation chapter), the CEKF that
//! Cuadrado, Dopico, Barreiro and Delgado (J. Mech. Sci. Technol. 23, 2009)
//! first ran on multibody models, generic over a small model trait
//! ([`ContinuousModel`]).
//!
//! ```text
//! x_dot = g(x, P) = f(x) + K (y - h(x)),     K = P H^T Rc^-1
//! P_dot = F P + P F^T + Qc - P H^T Rc^-1 H P          (F = df/dx, H = dh/dx)
//! ```
//!
//! `Qc` is the plant-noise intensity (full, symmetric, settable) and `Rc` the
//! reading-noise intensity, diagonal, `Rc = diag(std^2)` with `std` the
//! model's [`reading_std`](ContinuousModel::reading_std).
//!
//! **`Rc` is an intensity, not a variance.** A discrete filter sampling
//! every `dt` a reading of variance `Rv` is the continuous filter with
//! `Rc = Rv dt`: white noise of intensity `Rc`, averaged over `dt`, has
//! variance `Rc / dt`. The multibody CEKF literature takes `Rc` = the
//! sensors' variances as a tuning constant instead; with the same numbers a
//! continuous filter then trusts its readings `1/dt` times less than a
//! discrete filter given `R = Rv` (`K` scales with `Rc^-1`). Here `Rc` is
//! whatever `reading_std` says, squared: convert before if the discrete
//! meaning is wanted (`std = sqrt(Rv dt)`).
//!
//! **One step of `dt`.** The reading `y` of the step's end is held over the
//! step (a zero-order hold of the readings: with a reading that varies
//! smoothly in time this alone makes the state's global error first order
//! in `dt`, whichever rule; `tests/continuous.rs` measures it). With
//! `x0, P0` the step's start and `x1, P1` its end:
//!
//! ```text
//! g0 = f(x0) + P0 H0^T W (y - h(x0)),   Pdot0 = Pdot(x0, P0)
//! Euler (CEKF):        P1 = P0 + dt Pdot0
//!                      g1 = f(x1) + P0 H1^T W (y - h(x1))       (P0 over the step)
//! Trapezoidal (CEKF_TR): P1 = P0 + dt/2 (Pdot0 + Pdot(x1, P1))
//!                      g1 = f(x1) + P1 H1^T W (y - h(x1))       (P1 at the end)
//! x1 = x0 + dt/2 (g0 + g1)                                      (both rules)
//! ```
//!
//! with `W = Rc^-1` restricted to the sensors with a reading. `x1` is solved
//! by Newton's method on `r(x1) = x1 - x0 - dt/2 (g0 + g1)` with the
//! Jacobian `J = I - dt/2 (F1 - K1 H1)` at the current iterate (the term of
//! `dH/dx` times the innovation is left out, so Newton is exact for linear
//! models and converges linearly, at a rate of order `dt`, otherwise).
//!
//! **The iterations' start.** `x1` starts from the trapezoid linearized at
//! the step's start, `x0 + (I - dt/2 (F0 - K0 H0))^-1 dt g0` (the explicit
//! Euler step `x0 + dt g0` if that matrix is singular): exact for a linear
//! model under the Euler rule, and about one iteration closer than the
//! Euler step otherwise. For the trapezoidal rule `P1` starts from `P0`
//! plus the last step's change `P1 - P0`, when the last step converged with
//! the same readings' weights and the sum keeps a positive diagonal, else
//! from `P0`.
//!
//! **The iterations.** The Newton matrices (the state's `J` and the
//! covariance's Lyapunov operator below) are factored at the first
//! iterate and kept while each iteration cuts the state's residual at
//! least tenfold and the last change of `P1` is at most 1 % of
//! `1 + max|P1|`, else factored again at the current iterate (a chord
//! method: the iterates move by far less than the matrices' own error, the
//! left-out `dH/dx` term, over a step). For the trapezoidal rule each
//! iteration also takes one Newton step on `P1` at the current `x1`: the
//! trapezoid `P1 = P0 + dt/2 (Pdot0 + Pdot(x1, P1))` is quadratic in `P1`,
//! and its Newton step solves a Lyapunov equation
//! (`ContinuousFilter::newton_on_covariance`), so `x1` and `P1` converge
//! together, also where a fixed-point iteration on `P1` would not (it
//! contracts only while `dt |P H^T W H|` < 1, which precise sensors break).
//! The state's Newton step then takes the residual and `J` at the `P1` just
//! updated (`g1` is linear in `P1`: a block Gauss-Seidel step on the
//! coupled `(x1, P1)`, one to three iterations fewer a step than from the
//! residual at the previous `P1`, to the same tolerance). The step has
//! converged when `max|r| <= tol (1 + max|x1|)` and, trapezoidal, the last
//! change of `P1` is `<= tol (1 + max|P1|)`; after `max_iterations`
//! evaluations without that, the step is an `Err` giving the residual.
//! Defaults: `tol = 1e-12`, 50 iterations ([`ContinuousFilter::set_newton`]).
//!
//! - Between readings (`step(None)`) `W = 0`: no gain term, no
//!   `P H^T Rc^-1 H P` term (the open-loop trapezoidal integration of `f`
//!   and the Lyapunov equation of `P`); `h` is not evaluated.
//! - A reading of NaN: that sensor is absent this step (its weight in `W`
//!   and its innovation are zero), which equals the step of a model without
//!   that sensor.
//! - After the step, [`ContinuousModel::absorb`] may move `x1` (a linkage:
//!   back onto its constraints); `P1` is symmetrized. A negative or
//!   non-finite diagonal entry of `P1`, a non-finite entry of `P1` or of the
//!   state, is an `Err`; on any `Err` the filter keeps the step's start
//!   (the model may have been evaluated, and have absorbed, already).
//! - The innovation reported is `y - h(x0)`, at the step's start: the
//!   reading against the estimate it has not yet corrected, like a discrete
//!   filter's innovation (zero for absent sensors, all zero after
//!   `step(None)`).
//!
//! Nothing is allocated after [`ContinuousFilter::new`].
//!
//! The step by stage: `point.rs` the model's values at the step's start
//! and end; `iteration.rs` the readings' weights, the iterations' start,
//! the Newton (chord) iterations on `x1` and their convergence test;
//! `riccati.rs` the trapezoidal covariance's Newton step (a Lyapunov
//! equation); `acceptance.rs` the checked end taken as the new state;
//! `innovation.rs` the NIS at the discrete readings.

mod acceptance;
mod innovation;
mod iteration;
mod point;
mod riccati;

use crate::linalg::{Lu, Lyapunov};
use innovation::DiscreteInnovation;
use nalgebra::DMatrix;
use point::Point;

/// What the continuous-time filter needs of a model.
pub trait ContinuousModel {
    /// Dimension `n` of the state.
    fn state_len(&self) -> usize;
    /// Number `m` of readings.
    fn reading_len(&self) -> usize;
    /// The square roots of `Rc`'s diagonal (`m`, each > 0); read once, by
    /// [`ContinuousFilter::new`].
    fn reading_std(&self) -> &[f64];
    /// `f(x)` (`n`) and `F = df/dx` (`n x n`) at `x`.
    fn derivative(
        &mut self,
        x: &[f64],
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String>;
    /// `h(x)` (`m`) and `H = dh/dx` (`m x n`) at `x`.
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String>;
    /// After a step the model may adjust `x` (a linkage: back on its
    /// constraints). No-op by default.
    fn absorb(&mut self, _x: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
}

/// How `P` is integrated over a step (the state always by the trapezoid).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CovarianceRule {
    /// CEKF: `P1 = P0 + dt Pdot(x0, P0)`, and `P0` in the gain over the step.
    Euler,
    /// CEKF_TR: `P1 = P0 + dt/2 (Pdot(x0, P0) + Pdot(x1, P1))`, solved with
    /// `x1`, and `P1` in the gain at the step's end.
    Trapezoidal,
}

/// A continuous-time EKF on `model` (module doc for the equations).
#[derive(Debug, Clone)]
pub struct ContinuousFilter<M> {
    pub model: M,
    rule: CovarianceRule,
    dt: f64,
    tolerance: f64,
    max_iterations: usize,
    iterations: usize,
    qc: DMatrix<f64>,
    /// Reading std (the model's, taken once: `Rc` is constant).
    std: Vec<f64>,
    /// `Rc^-1`'s diagonal this step, zero for absent sensors.
    w: Vec<f64>,
    x: Vec<f64>,
    p: DMatrix<f64>,
    x1: Vec<f64>,
    p1: DMatrix<f64>,
    /// The trapezoidal covariance's Newton step: `A = I/2 - dt/2 (F1 - P1 S1)`,
    /// the solver of `A D + D A^T = -G` on `D`'s lower triangle
    /// (`linalg::Lyapunov`), `-G` (n^2) and the step `D` (n^2).
    riccati_a: DMatrix<f64>,
    riccati: Lyapunov,
    riccati_rhs: Vec<f64>,
    riccati_step: Vec<f64>,
    start: Point,
    end: Point,
    /// Where `end` was last evaluated (NaN: nowhere), and the weights its
    /// readings were weighed with (`None`: not measured). A step starts
    /// where the last one converged, at the point evaluated last: its
    /// values are taken over instead of evaluating the model again.
    end_at: Vec<f64>,
    end_measured: bool,
    end_w: Vec<f64>,
    /// The last step's change of `P`, `P1 - P0`, and whether it starts
    /// the next step's `P1`: the last step converged (`last_converged`),
    /// with a reading or not as this one (`last_correcting`) and the same
    /// weights (`last_w`).
    last_p_change: DMatrix<f64>,
    last_converged: bool,
    last_correcting: bool,
    last_w: Vec<f64>,
    fp: DMatrix<f64>,
    psp: DMatrix<f64>,
    newton: DMatrix<f64>,
    lu: Lu,
    residual: Vec<f64>,
    scratch: Vec<f64>,
    innovation: Vec<f64>,
    /// The discrete readings' NIS (`innovation.rs`), once their variance
    /// is set.
    discrete: Option<DiscreteInnovation>,
}

/// `Err` unless `a` (`name`) is an `n x n` symmetric matrix (to round-off)
/// with a non-negative, finite diagonal.
fn check_symmetric(name: &str, a: &DMatrix<f64>, n: usize) -> Result<(), String> {
    if a.shape() != (n, n) {
        return Err(format!(
            "{name} must be {n} x {n}, got {} x {}",
            a.nrows(),
            a.ncols()
        ));
    }
    for i in 0..n {
        let d = a[(i, i)];
        if !(d >= 0.0 && d.is_finite()) {
            return Err(format!("{name}[{i},{i}] must be >= 0 and finite, got {d}"));
        }
        for j in 0..i {
            let (u, l) = (a[(j, i)], a[(i, j)]);
            if !(u.is_finite() && l.is_finite())
                || (u - l).abs() > 1e-12 * (u.abs() + l.abs() + f64::MIN_POSITIVE)
            {
                return Err(format!(
                    "{name} must be symmetric and finite: {name}[{i},{j}] = {l}, {name}[{j},{i}] = {u}"
                ));
            }
        }
    }
    Ok(())
}

/// `a` and `b` hold the same bits.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits())
}

fn symmetrize(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for i in 0..n {
        for j in 0..i {
            let v = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
}

/// `max |v_i|`, NaN if any is (`f64::max` would drop a NaN).
fn max_abs(v: &[f64]) -> f64 {
    v.iter()
        .fold(0.0, |a: f64, &b| if b.abs() <= a { a } else { b.abs() })
}

impl<M: ContinuousModel> ContinuousFilter<M> {
    /// A filter from the state `x0` (n) with covariance `p0` (n x n), the
    /// plant-noise intensity `qc` (n x n), the step `dt` and the covariance
    /// rule. `Err` naming the field for a bad input: `dt` not > 0 and
    /// finite, `x0` of the wrong length or not finite, `p0` or `qc` not
    /// square n x n, not symmetric (to 1e-12 relative) or with a negative
    /// diagonal, a `reading_std` of the wrong length or not > 0.
    pub fn new(
        model: M,
        x0: Vec<f64>,
        p0: DMatrix<f64>,
        qc: DMatrix<f64>,
        dt: f64,
        rule: CovarianceRule,
    ) -> Result<Self, String> {
        let (n, m) = (model.state_len(), model.reading_len());
        if n == 0 {
            return Err("the model's state_len must be > 0, got 0".into());
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(format!("dt must be > 0 and finite, got {dt}"));
        }
        if x0.len() != n {
            return Err(format!("x0 has {} values, expected {n}", x0.len()));
        }
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(format!("x0[{i}] must be finite, got {}", x0[i]));
        }
        check_symmetric("p0", &p0, n)?;
        check_symmetric("qc", &qc, n)?;
        let std = model.reading_std().to_vec();
        if std.len() != m {
            return Err(format!(
                "reading_std has {} values, expected {m} (reading_len)",
                std.len()
            ));
        }
        if let Some(i) = std.iter().position(|s| !(*s > 0.0 && s.is_finite())) {
            return Err(format!(
                "reading_std[{i}] must be > 0 and finite (Rc = std^2), got {}",
                std[i]
            ));
        }
        let (mut p0, mut qc) = (p0, qc);
        symmetrize(&mut p0);
        symmetrize(&mut qc);
        let z = |r, c| DMatrix::zeros(r, c);
        Ok(Self {
            model,
            rule,
            dt,
            tolerance: 1e-12,
            max_iterations: 50,
            iterations: 0,
            qc,
            std,
            w: vec![0.0; m],
            x1: x0.clone(),
            x: x0,
            p1: p0.clone(),
            riccati_a: z(n, n),
            riccati: Lyapunov::new(n),
            riccati_rhs: vec![0.0; n * n],
            riccati_step: vec![0.0; n * n],
            p: p0,
            start: Point::new(n, m),
            end: Point::new(n, m),
            end_at: vec![f64::NAN; n],
            end_measured: false,
            end_w: vec![0.0; m],
            last_p_change: z(n, n),
            last_converged: false,
            last_correcting: false,
            last_w: vec![0.0; m],
            fp: z(n, n),
            psp: z(n, n),
            newton: z(n, n),
            lu: Lu::new(n),
            residual: vec![0.0; n],
            scratch: vec![0.0; n],
            innovation: vec![0.0; m],
            discrete: None,
        })
    }

    /// The Newton iterations' tolerance (relative, > 0) and cap (>= 1).
    pub fn set_newton(&mut self, tolerance: f64, max_iterations: usize) -> Result<(), String> {
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(format!("tolerance must be > 0 and finite, got {tolerance}"));
        }
        if max_iterations == 0 {
            return Err("max_iterations must be >= 1, got 0".into());
        }
        self.tolerance = tolerance;
        self.max_iterations = max_iterations;
        Ok(())
    }

    /// One step of `dt` with the reading of the step's end (`m` values,
    /// NaN for a sensor without a reading), or none: the model at the
    /// step's start, the iterations' start, the iterations on `x1` (and
    /// `P1`), and the checked end taken as the new state.
    pub fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        let reading = reading.filter(|_| !self.w.is_empty());
        if let Some(y) = reading {
            self.weigh_reading(y)?;
        }
        let correcting = reading.is_some();
        self.evaluate_start(reading, correcting)?;
        self.discrete_statistics(correcting);
        self.start_iterations(correcting);
        self.iterate(reading, correcting)?;
        self.accept(correcting)
    }

    /// The state at the end of the last step.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// `P` at the end of the last step.
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// `y - h(x0)` of the last step (its start), zero for absent sensors.
    pub fn innovation(&self) -> &[f64] {
        &self.innovation
    }

    /// The plant-noise intensity `Qc`.
    pub fn plant_noise(&self) -> &DMatrix<f64> {
        &self.qc
    }

    /// `Qc`, to change in place (unchecked: keep it symmetric, n x n).
    pub fn plant_noise_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.qc
    }

    /// Replaces `Qc`, checked as in [`new`](Self::new).
    pub fn set_plant_noise(&mut self, qc: DMatrix<f64>) -> Result<(), String> {
        check_symmetric("qc", &qc, self.x.len())?;
        self.qc = qc;
        symmetrize(&mut self.qc);
        Ok(())
    }

    /// Newton iterations of the last step (model evaluations at its end).
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn rule(&self) -> CovarianceRule {
        self.rule
    }
}
