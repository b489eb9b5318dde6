//! Constraints, their Jacobian and the position, velocity and acceleration
//! problems (docs/ALGORITHMS.md, "Kinematics").

use super::{DofKind, Guide, Linkage, PointRef, Slider};
use crate::linalg::Lu;
use nalgebra::DMatrix;

/// Newton iterations allowed for the position problem.
const MAX_NEWTON: usize = 50;

/// Positions, velocities and accelerations of all `n` coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl MotionState {
    pub fn zeros(n: usize) -> Self {
        Self {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
        }
    }

    /// Copies `other` without allocating.
    pub fn copy_from(&mut self, other: &MotionState) {
        self.q.copy_from_slice(&other.q);
        self.qd.copy_from_slice(&other.qd);
        self.qdd.copy_from_slice(&other.qdd);
    }
}

/// Whether a DOF uses the y form `yP - yF - L sin(theta)` (true) or the x
/// form `xP - xF - L cos(theta)`: the one whose theta-derivative is large.
#[inline]
fn y_form(sin: f64) -> bool {
    sin.abs() < 0.7
}

/// Kinematics workspace for one linkage: the Jacobian `Phi_q`, the LU of
/// its dependent block and scratch vectors, allocated once.
#[derive(Debug, Clone)]
pub struct Kinematics {
    nd: usize,
    g: usize,
    /// `Phi_q` (nd x n) at the last [`Kinematics::factor`] point.
    pub jac: DMatrix<f64>,
    lu: Lu,
    /// Whether `lu` holds a factorization (of some recent point).
    factored: bool,
    /// Counts factorizations, so that callers can tell whether `lu` still
    /// belongs to the point they evaluated ([`Kinematics::stamp`]).
    stamp: u64,
    phi: Vec<f64>,
    rhs: Vec<f64>,
    scratch: Vec<f64>,
    /// Per DOF at the last [`Kinematics::jacobian`] point: the coefficient
    /// of its row in `dPhi_q[v] w` (`v_theta w_theta` times `L sin` in the y
    /// form, `L cos` in the x form) and that coefficient's theta-derivative.
    curvature: Vec<[f64; 2]>,
    /// Per DOF: the last angle and its sine and cosine. The position
    /// problem holds the DOF angles fixed, so its iterations and the
    /// factorization at its solution share them (the trigonometry was 8 %
    /// of a step's instructions).
    trig: Vec<[f64; 3]>,
    /// Position tolerance on |Phi|_inf (m^2 for bars).
    tol: f64,
}

impl Kinematics {
    pub fn new(l: &Linkage) -> Self {
        let (nd, g) = (l.n_dependent(), l.g());
        let scale = l.bars.iter().map(|b| b.length).fold(1.0_f64, f64::max);
        Self {
            nd,
            g,
            jac: DMatrix::zeros(nd, nd + g),
            lu: Lu::new(nd),
            factored: false,
            stamp: 0,
            phi: vec![0.0; nd],
            rhs: vec![0.0; nd],
            scratch: vec![0.0; nd],
            curvature: vec![[0.0; 2]; g],
            trig: vec![[f64::NAN; 3]; g],
            tol: 1e-12 * scale * scale,
        }
    }

    /// Constraint residuals `Phi(q)` (nd values).
    pub fn constraints(l: &Linkage, q: &[f64], phi: &mut [f64]) {
        Self::constraints_with(l, q, phi, |_, theta| (libm::sin(theta), libm::cos(theta)));
    }

    /// sin and cos of DOF `k`'s angle `theta`, from the cache if it is the
    /// last angle seen.
    #[inline]
    fn dof_trig(trig: &mut [[f64; 3]], k: usize, theta: f64) -> (f64, f64) {
        let c = &mut trig[k];
        if c[0].to_bits() != theta.to_bits() {
            *c = [theta, libm::sin(theta), libm::cos(theta)];
        }
        (c[1], c[2])
    }

    fn constraints_with(
        l: &Linkage,
        q: &[f64],
        phi: &mut [f64],
        mut trig: impl FnMut(usize, f64) -> (f64, f64),
    ) {
        for (r, b) in l.bars.iter().enumerate() {
            let (pi, pj) = (b.from.get(q, true), b.to.get(q, true));
            let (dx, dy) = (pi[0] - pj[0], pi[1] - pj[1]);
            phi[r] = dx * dx + dy * dy - b.length * b.length;
        }
        for (k, rp) in l.rigid.iter().enumerate() {
            let (p, i, j) = (
                rp.point.get(q, true),
                rp.from.get(q, true),
                rp.to.get(q, true),
            );
            let r = l.bars.len() + 2 * k;
            // p - (1 - a) i - a j - b J (j - i), J (x, y) = (-y, x).
            phi[r] = p[0] - (1.0 - rp.a) * i[0] - rp.a * j[0] + rp.b * (j[1] - i[1]);
            phi[r + 1] = p[1] - (1.0 - rp.a) * i[1] - rp.a * j[1] - rp.b * (j[0] - i[0]);
        }
        for (k, s) in l.sliders.iter().enumerate() {
            phi[l.slider_rows() + k] = slider_constraint(s, q);
        }
        let nb = l.dof_rows();
        let nd = l.n_dependent();
        for (k, d) in l.dofs.iter().enumerate() {
            if d.kind == DofKind::Slider {
                // u . (P - through) - s.
                let u = d.direction;
                phi[nb + k] =
                    u[0] * (q[d.tip] - d.pivot[0]) + u[1] * (q[d.tip + 1] - d.pivot[1]) - q[nd + k];
                continue;
            }
            let (sin, cos) = trig(k, q[nd + k]);
            phi[nb + k] = if y_form(sin) {
                q[d.tip + 1] - d.pivot[1] - d.length * sin
            } else {
                q[d.tip] - d.pivot[0] - d.length * cos
            };
        }
    }

    /// Fills `self.jac` with `Phi_q(q)`.
    pub fn jacobian(&mut self, l: &Linkage, q: &[f64]) {
        // The slice's fill is a memset; nalgebra's element iterator costs
        // some ten instructions per entry.
        self.jac.as_mut_slice().fill(0.0);
        for (r, b) in l.bars.iter().enumerate() {
            let (pi, pj) = (b.from.get(q, true), b.to.get(q, true));
            let (dx, dy) = (2.0 * (pi[0] - pj[0]), 2.0 * (pi[1] - pj[1]));
            if let PointRef::Moving(i) = b.from {
                self.jac[(r, i)] = dx;
                self.jac[(r, i + 1)] = dy;
            }
            if let PointRef::Moving(j) = b.to {
                self.jac[(r, j)] = -dx;
                self.jac[(r, j + 1)] = -dy;
            }
        }
        for (k, rp) in l.rigid.iter().enumerate() {
            let r = l.bars.len() + 2 * k;
            // Constant: d/d(point) = I, d/d(from) = -(1 - a) I + b J,
            // d/d(to) = -a I - b J.
            for (end, s, t) in [
                (rp.point, 1.0, 0.0),
                (rp.from, rp.a - 1.0, rp.b),
                (rp.to, -rp.a, -rp.b),
            ] {
                if let PointRef::Moving(c) = end {
                    self.jac[(r, c)] = s;
                    self.jac[(r, c + 1)] = -t;
                    self.jac[(r + 1, c)] = t;
                    self.jac[(r + 1, c + 1)] = s;
                }
            }
        }
        for (k, s) in l.sliders.iter().enumerate() {
            slider_jacobian_row(s, q, l.slider_rows() + k, &mut self.jac);
        }
        let nb = l.dof_rows();
        for (k, d) in l.dofs.iter().enumerate() {
            let c = self.nd + k;
            if d.kind == DofKind::Slider {
                // Linear: constant row, no curvature.
                self.jac[(nb + k, d.tip)] = d.direction[0];
                self.jac[(nb + k, d.tip + 1)] = d.direction[1];
                self.jac[(nb + k, c)] = -1.0;
                self.curvature[k] = [0.0, 0.0];
                continue;
            }
            let (sin, cos) = Self::dof_trig(&mut self.trig, k, q[c]);
            if y_form(sin) {
                self.jac[(nb + k, d.tip + 1)] = 1.0;
                self.jac[(nb + k, c)] = -d.length * cos;
                self.curvature[k] = [d.length * sin, d.length * cos];
            } else {
                self.jac[(nb + k, d.tip)] = 1.0;
                self.jac[(nb + k, c)] = d.length * sin;
                self.curvature[k] = [d.length * cos, -d.length * sin];
            }
        }
    }

    /// `(dPhi_q/dt) qd` (nd values), the velocity-squared terms of the
    /// acceleration problem.
    pub fn jacobian_dot_qd(l: &Linkage, q: &[f64], qd: &[f64], out: &mut [f64]) {
        for (r, b) in l.bars.iter().enumerate() {
            let (vi, vj) = (b.from.get(qd, false), b.to.get(qd, false));
            let (dx, dy) = (vi[0] - vj[0], vi[1] - vj[1]);
            out[r] = 2.0 * (dx * dx + dy * dy);
        }
        // The rigid points' rows are linear: no velocity terms.
        out[l.bars.len()..l.slider_rows()].fill(0.0);
        for (k, s) in l.sliders.iter().enumerate() {
            out[l.slider_rows() + k] = slider_bilinear(s, qd, qd);
        }
        let nb = l.dof_rows();
        let nd = l.n_dependent();
        for (k, d) in l.dofs.iter().enumerate() {
            if d.kind == DofKind::Slider {
                out[nb + k] = 0.0;
                continue;
            }
            let (theta, w) = (q[nd + k], qd[nd + k]);
            let sin = libm::sin(theta);
            out[nb + k] = if y_form(sin) {
                d.length * sin * w * w
            } else {
                d.length * libm::cos(theta) * w * w
            };
        }
    }

    /// Solves `Phi_d^T x = b` in place (nd values) with the factorization of
    /// the last [`Kinematics::factor`].
    pub fn solve_dependent_transpose(&mut self, b: &mut [f64]) {
        self.lu.solve_transpose_in_place(b, &mut self.scratch);
    }

    /// The tangent of the consistent motion `s` (`s.qd = R zd`,
    /// `s.qdd = R zdd + Rdot zd`, `Phi_q` factored at `s.q`, `r` its `R`)
    /// along a change `(dz, dzd, dzdd)` of the independent coordinates:
    ///
    /// `dq = R dz`; `dqd = R dzd + dR zd`, where `Phi_q dR = -dPhi_q[dq] R`;
    /// `dqdd` from differentiating `Phi_q qdd + (dPhi_q[qd]) qd = 0`:
    /// `Phi_q dqdd = -(dPhi_q[dq] qdd + d/dq((dPhi_q[qd]) qd) dq + 2 dPhi_q[qd] dqd)`.
    /// Two solves with the factorization at `s` (one if `dz = 0`): exact
    /// derivatives of `q(z)`, `qd` and `qdd` for the Jacobians.
    #[allow(clippy::too_many_arguments)]
    pub fn tangent(
        &mut self,
        l: &Linkage,
        r: &DMatrix<f64>,
        s: &MotionState,
        dz: &[f64],
        dzd: &[f64],
        dzdd: &[f64],
        out: &mut MotionState,
    ) {
        self.tangent_up_to(l, r, s, dz, dzd, dzdd, 2, out);
    }

    /// [`Kinematics::tangent`] up to the derivative `order`: `out.q` alone
    /// (0), also `out.qd` (1, one solve fewer), or all three (2); the
    /// others are left as they were. The measurement Jacobian asks for what
    /// its sensors read (encoders positions, gyroscopes velocities).
    #[allow(clippy::too_many_arguments)]
    pub fn tangent_up_to(
        &mut self,
        l: &Linkage,
        r: &DMatrix<f64>,
        s: &MotionState,
        dz: &[f64],
        dzd: &[f64],
        dzdd: &[f64],
        order: usize,
        out: &mut MotionState,
    ) {
        let nd = self.nd;
        mul_r(r, dz, &mut out.q);
        if order == 0 {
            return;
        }
        mul_r(r, dzd, &mut out.qd);
        let moves = dz.iter().any(|v| *v != 0.0);
        if moves {
            self.jacobian_derivative_here(l, &out.q, &s.qd);
            self.lu.solve_in_place(&mut self.rhs, &mut self.scratch);
            for (o, v) in out.qd[..nd].iter_mut().zip(&self.rhs) {
                *o -= v;
            }
        }
        if order == 1 {
            return;
        }
        mul_r(r, dzdd, &mut out.qdd);
        if !moves && dzd.iter().all(|v| *v == 0.0) {
            // Only the accelerations change: dqdd = R dzdd.
            return;
        }
        // 2 dPhi_q[qd] dqd (+ dPhi_q[dq] qdd + d/dq((dPhi_q[qd]) qd) dq).
        for (row, b) in l.bars.iter().enumerate() {
            let d = |v: &[f64]| {
                let (a, c) = (b.from.get(v, false), b.to.get(v, false));
                [a[0] - c[0], a[1] - c[1]]
            };
            let (w, dw) = (d(&s.qd), d(&out.qd));
            let mut v = 4.0 * (w[0] * dw[0] + w[1] * dw[1]);
            if moves {
                let (x, a) = (d(&out.q), d(&s.qdd));
                v += 2.0 * (x[0] * a[0] + x[1] * a[1]);
            }
            self.rhs[row] = v;
        }
        self.rhs[l.bars.len()..l.slider_rows()].fill(0.0);
        for (k, sl) in l.sliders.iter().enumerate() {
            // Quadratic like a bar's: 2 B(qd, dqd) + B(dq, qdd).
            let mut v = 2.0 * slider_bilinear(sl, &s.qd, &out.qd);
            if moves {
                v += slider_bilinear(sl, &out.q, &s.qdd);
            }
            self.rhs[l.slider_rows() + k] = v;
        }
        let nb = l.dof_rows();
        for (k, [kd, kt]) in self.curvature.iter().enumerate() {
            let c = nd + k;
            let mut v = 2.0 * kd * s.qd[c] * out.qd[c];
            if moves {
                v += (kd * s.qdd[c] + kt * s.qd[c] * s.qd[c]) * out.q[c];
            }
            self.rhs[nb + k] = v;
        }
        self.lu.solve_in_place(&mut self.rhs, &mut self.scratch);
        for (o, v) in out.qdd[..nd].iter_mut().zip(&self.rhs) {
            *o -= v;
        }
    }

    /// `(dPhi_q[v]) w` at the last factored point (its trigonometry
    /// cached), into `self.rhs`.
    fn jacobian_derivative_here(&mut self, l: &Linkage, v: &[f64], w: &[f64]) {
        Self::derivative_with(l, &self.curvature, self.nd, v, w, &mut self.rhs);
    }

    fn derivative_with(
        l: &Linkage,
        curvature: &[[f64; 2]],
        nd: usize,
        v: &[f64],
        w: &[f64],
        out: &mut [f64],
    ) {
        for (r, b) in l.bars.iter().enumerate() {
            let (vi, vj) = (b.from.get(v, false), b.to.get(v, false));
            let (wi, wj) = (b.from.get(w, false), b.to.get(w, false));
            out[r] = 2.0 * ((vi[0] - vj[0]) * (wi[0] - wj[0]) + (vi[1] - vj[1]) * (wi[1] - wj[1]));
        }
        out[l.bars.len()..l.slider_rows()].fill(0.0);
        for (k, s) in l.sliders.iter().enumerate() {
            out[l.slider_rows() + k] = slider_bilinear(s, v, w);
        }
        let nb = l.dof_rows();
        for (k, [kd, _]) in curvature.iter().enumerate() {
            out[nb + k] = kd * v[nd + k] * w[nd + k];
        }
    }

    /// `(dPhi_q[v]) w` (nd values) at the last factored point: the change
    /// of the constraint Jacobian along `v`, applied to `w`. Symmetric in
    /// `v`, `w`; with `v = w = qd` it is [`Kinematics::jacobian_dot_qd`].
    pub fn jacobian_derivative_at_factored(
        &self,
        l: &Linkage,
        v: &[f64],
        w: &[f64],
        out: &mut [f64],
    ) {
        Self::derivative_with(l, &self.curvature, self.nd, v, w, out);
    }

    /// Builds `Phi_q(q)` and factors its dependent block.
    pub fn factor(&mut self, l: &Linkage, q: &[f64]) -> Result<(), String> {
        self.jacobian(l, q);
        self.factored = false;
        self.stamp += 1;
        self.lu.factor_leading(&self.jac).map_err(|_| {
            "singular constraint Jacobian (the linkage is at a singular or locked position)"
                .to_string()
        })?;
        self.factored = true;
        Ok(())
    }

    /// Changes whenever the factorization (and the cached trigonometry)
    /// changes.
    pub fn stamp(&self) -> u64 {
        self.stamp
    }

    /// Position problem: Newton-Raphson on the dependent coordinates of `q`
    /// with the DOF angles held fixed, until |Phi|_inf is below the
    /// tolerance. Returns the number of iterations.
    ///
    /// The steps reuse the last factorization (a chord method: the callers
    /// start from a nearby point, where the Jacobian barely differs) and
    /// refactor whenever the residual fails to drop tenfold.
    pub fn assemble(&mut self, l: &Linkage, q: &mut [f64]) -> Result<usize, String> {
        let mut last = f64::INFINITY;
        for it in 0..=MAX_NEWTON {
            let trig = &mut self.trig;
            Self::constraints_with(l, q, &mut self.phi, |k, theta| {
                Self::dof_trig(trig, k, theta)
            });
            // `f64::max` drops NaN, so non-finite values are checked apart.
            let res = self.phi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !res.is_finite()
                || self.phi.iter().any(|v| !v.is_finite())
                || q.iter().any(|v| !v.is_finite())
            {
                return Err("the position problem produced a non-finite residual".into());
            }
            if res < self.tol {
                return Ok(it);
            }
            if it == MAX_NEWTON {
                break;
            }
            if !self.factored || res > 0.1 * last {
                self.factor(l, q)?;
            }
            last = res;
            for (r, v) in self.rhs.iter_mut().zip(&self.phi) {
                *r = -v;
            }
            self.lu.solve_in_place(&mut self.rhs, &mut self.scratch);
            for (qi, dq) in q.iter_mut().zip(&self.rhs) {
                *qi += dq;
            }
        }
        Err(format!(
            "the position problem did not converge in {MAX_NEWTON} Newton iterations (the linkage cannot assemble at these angles)"
        ))
    }

    /// `R` (n x g) at the last factored point: column k is the velocity of
    /// every coordinate for `zd = e_k` (Eq. 2).
    pub fn velocity_matrix(&mut self, r: &mut DMatrix<f64>) {
        r.as_mut_slice().fill(0.0);
        for k in 0..self.g {
            for i in 0..self.nd {
                self.rhs[i] = -self.jac[(i, self.nd + k)];
            }
            self.lu.solve_in_place(&mut self.rhs, &mut self.scratch);
            for i in 0..self.nd {
                r[(i, k)] = self.rhs[i];
            }
            r[(self.nd + k, k)] = 1.0;
        }
    }

    /// `Rdot zd` (n values): the acceleration-problem solution for `zdd = 0`
    /// at the last factored point, with velocities `qd`.
    pub fn acceleration_bias(&mut self, l: &Linkage, qd: &[f64], out: &mut [f64]) {
        // (dPhi_q[qd]) qd with the factored point's cached trigonometry:
        // `jacobian_dot_qd` there.
        self.jacobian_derivative_here(l, qd, qd);
        for v in self.rhs.iter_mut() {
            *v = -*v;
        }
        self.lu.solve_in_place(&mut self.rhs, &mut self.scratch);
        out[..self.nd].copy_from_slice(&self.rhs);
        out[self.nd..].fill(0.0);
    }

    /// Completes `s` from its positions and the independent velocities and
    /// accelerations: `qd = R zd`, `qdd = R zdd + Rdot zd`. Needs `R` of the
    /// factored point `s.q`.
    pub fn complete(
        &mut self,
        l: &Linkage,
        r: &DMatrix<f64>,
        zd: &[f64],
        zdd: &[f64],
        s: &mut MotionState,
    ) {
        mul_r(r, zd, &mut s.qd);
        self.acceleration_bias(l, &s.qd, &mut s.qdd);
        for (i, v) in s.qdd.iter_mut().enumerate() {
            for k in 0..self.g {
                *v += r[(i, k)] * zdd[k];
            }
        }
    }
}

/// `out = R x`, column by column, skipping the zeros of `x` (the
/// Jacobians' directions are unit vectors).
#[inline]
pub fn mul_r(r: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    let n = r.nrows();
    let out = &mut out[..n];
    out.fill(0.0);
    for (col, &xk) in r.as_slice().chunks_exact(n).zip(x) {
        if xk != 0.0 {
            for (o, rik) in out.iter_mut().zip(col) {
                *o += rik * xk;
            }
        }
    }
}

/// A slider's constraint (docs/ALGORITHMS.md, "Sliders"): on a fixed guide
/// `n . (P - A)`, `n = J u = (-u_y, u_x)`; on a moving guide through `i`,
/// `j`, the cross product `(P - i) x (j - i)`.
fn slider_constraint(s: &Slider, q: &[f64]) -> f64 {
    let p = [q[s.point], q[s.point + 1]];
    match s.guide {
        Guide::Fixed { through, direction } => {
            -direction[1] * (p[0] - through[0]) + direction[0] * (p[1] - through[1])
        }
        Guide::Moving { from, to } => {
            let (i, j) = (from.get(q, true), to.get(q, true));
            (p[0] - i[0]) * (j[1] - i[1]) - (p[1] - i[1]) * (j[0] - i[0])
        }
    }
}

/// Row `row` of `Phi_q` for a slider: `n` at `P` on a fixed guide; on a
/// moving one `d/dP = (j_y - i_y, -(j_x - i_x))`, `d/dj = (-(P_y - i_y),
/// P_x - i_x)`, `d/di = (P_y - j_y, j_x - P_x)`.
fn slider_jacobian_row(s: &Slider, q: &[f64], row: usize, jac: &mut DMatrix<f64>) {
    let c = s.point;
    match s.guide {
        Guide::Fixed { direction, .. } => {
            jac[(row, c)] = -direction[1];
            jac[(row, c + 1)] = direction[0];
        }
        Guide::Moving { from, to } => {
            let p = [q[c], q[c + 1]];
            let (i, j) = (from.get(q, true), to.get(q, true));
            jac[(row, c)] = j[1] - i[1];
            jac[(row, c + 1)] = -(j[0] - i[0]);
            if let PointRef::Moving(ci) = from {
                jac[(row, ci)] = p[1] - j[1];
                jac[(row, ci + 1)] = j[0] - p[0];
            }
            if let PointRef::Moving(cj) = to {
                jac[(row, cj)] = -(p[1] - i[1]);
                jac[(row, cj + 1)] = p[0] - i[0];
            }
        }
    }
}

/// `(dPhi_q[v]) w` of a slider's row: 0 on a fixed guide (linear); on a
/// moving one `B(v, w) = (v_P - v_i) x (w_j - w_i) + (w_P - w_i) x (v_j -
/// v_i)`, symmetric, with `B(qd, qd)` the row of `(dPhi_q/dt) qd`.
fn slider_bilinear(s: &Slider, v: &[f64], w: &[f64]) -> f64 {
    let Guide::Moving { from, to } = s.guide else {
        return 0.0;
    };
    let rel = |x: &[f64], a: PointRef, b: [f64; 2]| {
        let pa = a.get(x, false);
        [b[0] - pa[0], b[1] - pa[1]]
    };
    let (vp, wp) = ([v[s.point], v[s.point + 1]], [w[s.point], w[s.point + 1]]);
    let (vj, wj) = (to.get(v, false), to.get(w, false));
    let (dv, dw) = (rel(v, from, vp), rel(w, from, wp));
    let (ev, ew) = (rel(v, from, vj), rel(w, from, wj));
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    cross(dv, ew) + cross(dw, ev)
}
