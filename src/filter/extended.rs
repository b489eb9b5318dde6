//! A total-state discrete extended Kalman filter, generic over a small model
//! trait, with the constraint passes of the smoothly constrained Kalman
//! filter (SCKF).
//!
//! The state `x` (n) is the whole state, not an error around a nominal one
//! (contrast `kalman.rs`). The classic discrete EKF (Simon, "Optimal State
//! Estimation", 2006, Chapter 13; Gelb, "Applied Optimal Estimation", 1974,
//! Chapter 6):
//!
//! ```text
//! x-, F  = f(x), df/dx at x                      model.predict
//! P-     = F P F^T + Q                           Q full (n x n)
//! h, H   = h(x-), dh/dx at x-                    model.measure
//! y~     = y - h
//! S      = H P- H^T + Rv,    Rv = diag(std^2)
//! K      = P- H^T S^-1
//! x+     = x- + K y~
//! P+     = (I - K H) P- (I - K H)^T + K Rv K^T   (Joseph, expanded: below)
//! model.absorb(x)                                (the model may adjust x)
//! ```
//!
//! then, when the model has constraints (`k > 0`) and the filter was built
//! with [`SmoothConstraints`], the SCKF's passes (De Geeter, Van Brussel,
//! De Schutter, Decreton, "A smoothly constrained Kalman filter", IEEE TPAMI
//! 19 (1997); Teixeira, Chandrasekar, Tôrres, Aguirre, Bernstein, "State
//! estimation for linear and non-linear equality-constrained systems",
//! Int. J. Control 82 (2009)): the constraints
//! `c(x) = 0` (k) are taken as measurements of zero with a noise `Xi` that
//! shrinks from pass to pass, relinearized at each pass:
//!
//! ```text
//! C     = dc/dx at x,   Xi = a C P C^T           (once, from the P above)
//! while max_i |c_i(x)| > tolerance, at most `passes` times:
//!     K  = P C^T (C P C^T + Xi)^-1
//!     x  = x - K c(x)
//!     P  = (I - K C) P                           lower triangle, mirrored
//!     Xi = Xi exp(-b)
//!     c, C at the new x
//! ```
//!
//! With `Xi = 0` a single pass is the projection of the estimate onto a
//! linear constraint (Simon and Chia, "Kalman filtering with state equality
//! constraints", IEEE TAES 38 (2002)), which makes `P` singular in the
//! constraint's directions; the shrinking `Xi` reaches it in a few passes,
//! relinearizing a nonlinear constraint in between, while `C P C^T + Xi`
//! stays positive definite. The residual of the constraints after the passes
//! (`max |c|`, the RMS of `c` and the passes taken) is recorded each step:
//! [`ExtendedFilter::constraint_residual`].
//!
//! A step without a reading (`step(None)`): the prior becomes the state, the
//! model absorbs it, and the constraint passes run too, with `Xi` from `P-`.
//! Forward Euler moves the estimate off the constraints at every prediction;
//! without the passes it would stay off them for the whole gap between
//! readings, and the next correction would start from there.
//!
//! A reading of NaN means "no reading of that sensor at this step": its row
//! of `H` and its innovation are set to zero, which decouples it from `S`
//! and makes its column of `K` exactly zero, so the step equals one without
//! that sensor (as in `kalman.rs`). Nothing is allocated after
//! [`ExtendedFilter::new`]; a covariance that stops being positive definite
//! or a state that stops being finite is an `Err` naming it.

use super::innovation::innovation_statistics;
use crate::linalg::{mul_into, mul_sparse_symmetric_into, Cholesky};
use crate::observers::InnovationStatistics;
use nalgebra::DMatrix;

/// A model observed by [`ExtendedFilter`]: the discrete dynamics `f`, the
/// readings `h`, and optionally the constraints `c`, each with its Jacobian.
/// Errors are messages.
pub trait DiscreteModel {
    /// Dimension `n` of the state `x`.
    fn state_len(&self) -> usize;
    /// Number `m` of readings of a step.
    fn reading_len(&self) -> usize;
    /// Standard deviations of the readings' noise (`m`), `Rv = diag(std^2)`.
    fn reading_std(&self) -> &[f64];
    /// `x -> f(x)` in place; `F = df/dx` (`n x n`) at the `x` given.
    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String>;
    /// `P = F P F^T` in place, for a transition whose structure makes that
    /// cheaper than the two dense products (the SCKF's `[I, dt I; 0, I]`);
    /// `false`, the default, leaves `P` and the filter forms the products.
    fn propagate_covariance(&self, _p: &mut DMatrix<f64>) -> bool {
        false
    }
    /// `h(x)` (`m`) and `H = dh/dx` (`m x n`) at `x`.
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String>;
    /// Adjusts the state after the correction, or after a step without one
    /// (a DEKF's dependent coordinates). The default keeps it.
    fn absorb(&mut self, _x: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
    /// Number `k` of constraints `c(x) = 0` (none by default).
    fn constraint_len(&self) -> usize {
        0
    }
    /// `c(x)` (`k`) and `C = dc/dx` (`k x n`) at `x`.
    fn constraints(
        &mut self,
        _x: &[f64],
        _c: &mut [f64],
        _cj: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        Ok(())
    }
}

/// The SCKF's constraint passes: `Xi = a C P C^T`, shrunk by `exp(-b)`
/// after each pass, at most `passes` passes while `max |c| > tolerance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothConstraints {
    pub a: f64,
    pub b: f64,
    pub passes: usize,
    pub tolerance: f64,
}

impl Default for SmoothConstraints {
    /// `a = 0.1`, `b = 10`, 5 passes, tolerance `1e-3`.
    fn default() -> Self {
        Self {
            a: 0.1,
            b: 10.0,
            passes: 5,
            tolerance: 1e-3,
        }
    }
}

impl SmoothConstraints {
    /// `a > 0`, `b >= 0`, `passes >= 1`, `tolerance > 0`, all finite.
    pub fn check(&self) -> Result<(), String> {
        if !(self.a > 0.0 && self.a.is_finite()) {
            return Err(format!("a must be finite and > 0, got {}", self.a));
        }
        if !(self.b >= 0.0 && self.b.is_finite()) {
            return Err(format!("b must be finite and >= 0, got {}", self.b));
        }
        if self.passes < 1 {
            return Err(format!("passes must be >= 1, got {}", self.passes));
        }
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(format!(
                "tolerance must be finite and > 0, got {}",
                self.tolerance
            ));
        }
        Ok(())
    }
}

/// The constraints' residual after a step's passes (all zero for a model
/// without constraints). Recorded whenever the model has constraints, with
/// or without [`SmoothConstraints`] (then `passes` is 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstraintResidual {
    /// `max_i |c_i(x)|`.
    pub max: f64,
    /// `sqrt(sum_i c_i(x)^2 / k)`.
    pub rms: f64,
    /// Passes taken this step.
    pub passes: usize,
}

/// A total-state extended Kalman filter on `model`, optionally with the
/// SCKF's constraint passes.
#[derive(Debug, Clone)]
pub struct ExtendedFilter<M> {
    pub model: M,
    constraints: Option<SmoothConstraints>,
    q: DMatrix<f64>,
    x: Vec<f64>,
    p: DMatrix<f64>,
    f: DMatrix<f64>,
    ft: DMatrix<f64>,
    fp: DMatrix<f64>,
    h: DMatrix<f64>,
    ht: DMatrix<f64>,
    pht: DMatrix<f64>,
    s: DMatrix<f64>,
    k: DMatrix<f64>,
    /// `K S / 2 - P- H^T` (n x m), the Joseph form's factor.
    u: DMatrix<f64>,
    /// A column of the constraint passes' `Y Y^T` (n).
    column: Vec<f64>,
    chol: Cholesky,
    expected: Vec<f64>,
    innovation: Vec<f64>,
    /// The last correction's NIS sample and `ln det S` (`None` after a
    /// step without one), and its workspace (m).
    statistics: Option<InnovationStatistics>,
    statistics_work: Vec<f64>,
    /// Reading noise std (the model's, taken once: `Rv` is constant).
    std: Vec<f64>,
    // The constraint passes' workspaces (k = the model's constraint count).
    c: Vec<f64>,
    cj: DMatrix<f64>,
    ct: DMatrix<f64>,
    pct: DMatrix<f64>,
    w: DMatrix<f64>,
    xi: DMatrix<f64>,
    /// `Y = P C^T L^-T` (n x k) and `L^-1 c` (k), `L L^T = C P C^T + Xi`.
    y: DMatrix<f64>,
    lc: Vec<f64>,
    chol_c: Cholesky,
    residual: ConstraintResidual,
}

impl<M: DiscreteModel> ExtendedFilter<M> {
    /// A filter from the state `x0` (n) with covariance `p0` (n x n) and the
    /// plant noise `q` (n x n, full), with the constraint passes when
    /// `constraints` is given.
    pub fn new(
        model: M,
        x0: Vec<f64>,
        p0: DMatrix<f64>,
        q: DMatrix<f64>,
        constraints: Option<SmoothConstraints>,
    ) -> Result<Self, String> {
        let (n, m, k) = (
            model.state_len(),
            model.reading_len(),
            model.constraint_len(),
        );
        if x0.len() != n {
            return Err(format!("x0 has {} values, expected {n}", x0.len()));
        }
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(format!("x0[{i}] must be finite, got {}", x0[i]));
        }
        check_covariance("p0", &p0, n)?;
        check_covariance("q", &q, n)?;
        let std = model.reading_std().to_vec();
        if std.len() != m {
            return Err(format!(
                "reading_std has {} values, expected {m}",
                std.len()
            ));
        }
        if let Some(i) = std.iter().position(|s| !(*s >= 0.0 && s.is_finite())) {
            return Err(format!(
                "reading_std[{i}] must be finite and >= 0, got {}",
                std[i]
            ));
        }
        if let Some(sc) = &constraints {
            sc.check()?;
        }
        let z = |r, c| DMatrix::zeros(r, c);
        Ok(Self {
            constraints,
            q,
            x: x0,
            p: p0,
            f: z(n, n),
            ft: z(n, n),
            fp: z(n, n),
            h: z(m, n),
            ht: z(n, m),
            pht: z(n, m),
            s: z(m, m),
            k: z(n, m),
            u: z(n, m),
            column: vec![0.0; n],
            chol: Cholesky::new(m),
            expected: vec![0.0; m],
            innovation: vec![0.0; m],
            statistics: None,
            statistics_work: vec![0.0; m],
            std,
            c: vec![0.0; k],
            cj: z(k, n),
            ct: z(n, k),
            pct: z(n, k),
            w: z(k, k),
            xi: z(k, k),
            y: z(n, k),
            lc: vec![0.0; k],
            chol_c: Cholesky::new(k),
            residual: ConstraintResidual::default(),
            model,
        })
    }

    /// One step: predict, then correct with `reading` (m values, NaN for a
    /// sensor without a reading) if there is one, let the model absorb the
    /// state, then run the constraint passes (with or without a reading).
    pub fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        let n = self.x.len();
        if self.q.shape() != (n, n) {
            return Err(format!(
                "the plant noise q is {} x {}, expected {n} x {n}",
                self.q.nrows(),
                self.q.ncols()
            ));
        }
        // Checked before the model sees it, so a bad reading leaves the
        // filter as it was.
        if let Some(y) = reading {
            let m = self.std.len();
            if y.len() != m {
                return Err(format!("a reading has {} values, expected {m}", y.len()));
            }
            if let Some(i) = y.iter().position(|v| v.is_infinite()) {
                return Err(format!("reading[{i}] is not finite ({})", y[i]));
            }
        }
        self.predict()?;
        self.statistics = None;
        match reading {
            Some(y) => self.correct(y)?,
            None => self.innovation.fill(0.0),
        }
        self.model.absorb(&mut self.x)?;
        check_state("the absorbed state", &self.x)?;
        self.constrain()
    }

    /// `x- = f(x)`, `P- = F P F^T + Q`.
    fn predict(&mut self) -> Result<(), String> {
        self.model.predict(&mut self.x, &mut self.f)?;
        check_state("the predicted state", &self.x)?;
        if !self.model.propagate_covariance(&mut self.p) {
            self.f.transpose_to(&mut self.ft);
            mul_into(&mut self.fp, 1.0, &self.f, &self.p);
            mul_into(&mut self.p, 1.0, &self.fp, &self.ft);
        }
        add_into(&mut self.p, &self.q);
        symmetrize(&mut self.p);
        check_covariance_diagonal("the predicted covariance P-", &self.p)
    }

    fn correct(&mut self, y: &[f64]) -> Result<(), String> {
        let (n, m) = (self.x.len(), self.std.len());
        self.model
            .measure(&self.x, &mut self.expected, &mut self.h)?;
        for i in 0..m {
            if y[i].is_nan() {
                self.innovation[i] = 0.0;
                for c in 0..n {
                    self.h[(i, c)] = 0.0;
                }
            } else {
                self.innovation[i] = y[i] - self.expected[i];
            }
        }
        if let Some(i) = self.innovation.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "the innovation is not finite (entry {i}: h = {})",
                self.expected[i]
            ));
        }
        self.h.transpose_to(&mut self.ht);
        mul_into(&mut self.pht, 1.0, &self.p, &self.ht);
        mul_into(&mut self.s, 1.0, &self.h, &self.pht);
        for i in 0..m {
            self.s[(i, i)] += self.std[i] * self.std[i];
        }
        self.chol
            .factor(&self.s)
            .map_err(|_| "the innovation covariance S is not positive definite".to_string())?;
        // K = P- H^T S^-1, row by row: S k_i^T = (P- H^T)_i^T (S symmetric),
        // the rows solved side by side (the bits of one solve each).
        self.k.copy_from(&self.pht);
        self.chol.solve_rows_in_place(&mut self.k);
        self.statistics = innovation_statistics(
            &self.chol,
            &self.s,
            &self.innovation,
            |i| !y[i].is_nan(),
            &mut self.statistics_work,
        );
        for i in 0..n {
            self.x[i] += (0..m)
                .map(|j| self.k[(i, j)] * self.innovation[j])
                .sum::<f64>();
        }
        self.joseph_update();
        check_state("the corrected state", &self.x)?;
        check_covariance_diagonal("the corrected covariance P+", &self.p)
    }

    /// `P+ = (I - K H) P- (I - K H)^T + K Rv K^T`, expanded on `G = P- H^T`
    /// and `S` (both at hand): `P- - K G^T - G K^T + K S K^T`, the same
    /// matrix for any `K` (not only the optimal one, so the Joseph form's
    /// robustness stays), as `P- + U K^T + K U^T` with `U = K S / 2 - G`.
    /// It costs `n^2 m` where the two dense products cost `2 n^3` (`m` is
    /// 1-6 readings, `n` 10-16 on all natural coordinates). `P-` is
    /// symmetric, so the lower triangle is computed and mirrored.
    fn joseph_update(&mut self) {
        let (n, m) = (self.p.nrows(), self.std.len());
        // U = K S / 2 - G; S from its lower triangle (the triangle the
        // factorization read), so `K S K^T` is symmetric.
        for c in 0..m {
            for i in 0..n {
                let mut ks = 0.0;
                for d in 0..m {
                    let sdc = if d >= c {
                        self.s[(d, c)]
                    } else {
                        self.s[(c, d)]
                    };
                    ks += self.k[(i, d)] * sdc;
                }
                self.u[(i, c)] = 0.5 * ks - self.pht[(i, c)];
            }
        }
        for j in 0..n {
            for i in j..n {
                let mut v = 0.0;
                for c in 0..m {
                    v += self.u[(i, c)] * self.k[(j, c)] + self.k[(i, c)] * self.u[(j, c)];
                }
                let pij = self.p[(i, j)] + v;
                self.p[(i, j)] = pij;
                self.p[(j, i)] = pij;
            }
        }
    }

    /// The constraint passes (see the module's doc), and the residual.
    fn constrain(&mut self) -> Result<(), String> {
        let k = self.c.len();
        if k == 0 {
            self.residual = ConstraintResidual::default();
            return Ok(());
        }
        self.evaluate_constraints()?;
        let mut passes = 0;
        if let Some(sc) = self.constraints {
            let shrink = libm::exp(-sc.b);
            let n = self.x.len();
            while passes < sc.passes && self.residual.max > sc.tolerance {
                // P C^T and C P C^T at the current linearization.
                self.cj.transpose_to(&mut self.ct);
                mul_into(&mut self.pct, 1.0, &self.p, &self.ct);
                // C is sparse (a constraint reads a few coordinates), and
                // C P C^T symmetric: its lower triangle, mirrored.
                mul_sparse_symmetric_into(&mut self.w, &self.cj, &self.pct);
                if passes == 0 {
                    for (x, w) in self.xi.as_mut_slice().iter_mut().zip(self.w.as_slice()) {
                        *x = w * sc.a;
                    }
                }
                add_into(&mut self.w, &self.xi);
                self.chol_c.factor(&self.w).map_err(|_| {
                    format!(
                        "the constraint pass's matrix C P C^T + Xi is not positive definite \
                         (pass {})",
                        passes + 1
                    )
                })?;
                // With W = C P C^T + Xi = L L^T and Y = P C^T L^-T (rows
                // forward-solved side by side): K c = Y (L^-1 c) and
                // K (P C^T)^T = P C^T W^-1 C P = Y Y^T, so the passes take
                // the forward halves of the solves only.
                self.y.copy_from(&self.pct);
                self.chol_c.forward_rows_in_place(&mut self.y);
                self.lc.copy_from_slice(&self.c);
                self.chol_c.forward_in_place(&mut self.lc);
                for i in 0..n {
                    self.x[i] -= (0..k).map(|j| self.y[(i, j)] * self.lc[j]).sum::<f64>();
                }
                // P = (I - K C) P = P - Y Y^T: the lower triangle,
                // mirrored, so P stays symmetric bit for bit.
                let y = self.y.as_slice();
                let p = self.p.as_mut_slice();
                for j in 0..n {
                    // Column j of Y Y^T below the diagonal, summed over c in
                    // increasing order.
                    let t = &mut self.column[j..n];
                    t.fill(0.0);
                    for c in 0..k {
                        let f = y[c * n + j];
                        if f != 0.0 {
                            for (t, x) in t.iter_mut().zip(&y[c * n + j..(c + 1) * n]) {
                                *t += f * x;
                            }
                        }
                    }
                    for (i, t) in (j..n).zip(t.iter()) {
                        let pij = p[j * n + i] - t;
                        p[j * n + i] = pij;
                        p[i * n + j] = pij;
                    }
                }
                for x in self.xi.as_mut_slice() {
                    *x *= shrink;
                }
                passes += 1;
                check_state("the constrained state", &self.x)?;
                check_covariance_diagonal("the constrained covariance", &self.p)?;
                self.evaluate_constraints()?;
            }
        }
        self.residual.passes = passes;
        Ok(())
    }

    /// `c` and `C` at `x`, and the residual's max and RMS.
    fn evaluate_constraints(&mut self) -> Result<(), String> {
        self.model.constraints(&self.x, &mut self.c, &mut self.cj)?;
        if let Some(i) = self.c.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "the constraint c[{i}] is not finite ({})",
                self.c[i]
            ));
        }
        let k = self.c.len() as f64;
        self.residual.max = self.c.iter().fold(0.0, |a, v| a.max(v.abs()));
        self.residual.rms = (self.c.iter().map(|v| v * v).sum::<f64>() / k).sqrt();
        Ok(())
    }

    /// The state `x` (after the last step).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// `P` (after the last step).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// The last correction's `nu^T S^-1 nu` and `ln det S` on the readings
    /// present (`None` after a step without a correction).
    pub fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.statistics
    }

    /// The last step's innovation `y - h(x-)` (m; zero for an absent
    /// sensor, and all zeros after a step without a reading).
    pub fn innovation(&self) -> &[f64] {
        &self.innovation
    }

    /// The constraints' residual after the last step.
    pub fn constraint_residual(&self) -> ConstraintResidual {
        self.residual
    }

    /// `c(x)` at the state after the last step (empty without constraints).
    pub fn constraint_values(&self) -> &[f64] {
        &self.c
    }

    /// The plant noise `Q` (n x n).
    pub fn plant_noise(&self) -> &DMatrix<f64> {
        &self.q
    }

    /// The plant noise, to set (checked for its shape at each step; a `Q`
    /// that makes `P-` lose positive definiteness is an error then).
    pub fn plant_noise_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.q
    }

    /// The constraint passes' parameters, if any.
    pub fn smooth_constraints(&self) -> Option<&SmoothConstraints> {
        self.constraints.as_ref()
    }
}

/// `a += b` on the storage (nalgebra's operator walks it by iterators).
fn add_into(a: &mut DMatrix<f64>, b: &DMatrix<f64>) {
    debug_assert_eq!(a.shape(), b.shape());
    for (x, y) in a.as_mut_slice().iter_mut().zip(b.as_slice()) {
        *x += y;
    }
}

/// `a = (a + a^T) / 2`.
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

fn check_state(what: &str, x: &[f64]) -> Result<(), String> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("{what} is not finite (x[{i}] = {})", x[i])),
        None => Ok(()),
    }
}

/// A variance of exactly 0 is a state known exactly (a projection's
/// direction); a negative or non-finite one is a lost covariance.
fn check_covariance_diagonal(what: &str, p: &DMatrix<f64>) -> Result<(), String> {
    for i in 0..p.nrows() {
        let v = p[(i, i)];
        if !(v >= 0.0 && v.is_finite()) {
            return Err(format!(
                "{what} lost positive definiteness (P[{i},{i}] = {v})"
            ));
        }
    }
    Ok(())
}

/// `name` is n x n, finite, symmetric (to round-off) with a diagonal >= 0.
fn check_covariance(name: &str, a: &DMatrix<f64>, n: usize) -> Result<(), String> {
    if a.shape() != (n, n) {
        return Err(format!(
            "{name} is {} x {}, expected {n} x {n}",
            a.nrows(),
            a.ncols()
        ));
    }
    if let Some(v) = a.iter().find(|v| !v.is_finite()) {
        return Err(format!("{name} must be finite, got an entry {v}"));
    }
    let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for i in 0..n {
        if a[(i, i)] < 0.0 {
            return Err(format!(
                "{name} must have a diagonal >= 0, got {name}[{i},{i}] = {}",
                a[(i, i)]
            ));
        }
        for j in 0..i {
            if (a[(i, j)] - a[(j, i)]).abs() > 1e-12 * scale {
                return Err(format!(
                    "{name} must be symmetric, got {name}[{i},{j}] = {} and {name}[{j},{i}] = {}",
                    a[(i, j)],
                    a[(j, i)]
                ));
            }
        }
    }
    Ok(())
}
