//! The fixed-interval Rauch-Tung-Striebel smoother of an error-state
//! filter (docs/ALGORITHMS.md, "The fixed-interval smoother").
//!
//! The forward pass ([`super::KalmanFilter`] with
//! [`keep_for_smoothing`](super::KalmanFilter::keep_for_smoothing)) keeps,
//! per step k, what the backward pass reads: `F_k`, `P-_k`, the prior mean
//! `x-_k`, the posterior `x+_k`, `P+_k`, the mean `m_k` of the error the
//! model keeps after absorbing `x+_k` (zero for a model that absorbs it
//! all) and the model's nominal state. The error coordinates are those of
//! the model: `x+_k - m_k` is what moved into the nominal state at step k.
//! Going back from `e_N = m_N`, `Ps_N = P+_N`:
//!
//! ```text
//! C_k   = P+_k F_(k+1)^T (P-_(k+1))^-1
//! e_k   = m_k + C_k (e_(k+1) + x+_(k+1) - m_(k+1) - x-_(k+1))
//! Ps_k  = P+_k + C_k (Ps_(k+1) - P-_(k+1)) C_k^T
//! ```
//!
//! `e_k` is the smoothed error around the nominal state of step k; the
//! model composes the two ([`super::ErrorStateModel::compose`]).
//! Symmetric matrices are kept packed (their upper triangle by columns).
//! The forward pass allocates nothing after [`SmootherRecord::new`]; the
//! backward pass allocates its few n x n workspaces once.

use crate::linalg::{mul_into, Cholesky};
use nalgebra::DMatrix;

/// What the backward pass gives of step k: `visit(k, nominal_k, e_k, Ps_k)`.
pub type BackwardVisit<'a> =
    dyn FnMut(usize, &[f64], &[f64], &DMatrix<f64>) -> Result<(), String> + 'a;

/// A predicted variance below this fraction of the largest is a state
/// known exactly: the smoother's gain leaves it out (a pseudo-inverse of
/// `P-` on the states with a variance).
const KNOWN_EXACTLY: f64 = 1e-14;

/// What the forward pass keeps for the backward pass, for at most
/// `capacity` steps after the initial state.
#[derive(Debug, Clone)]
pub struct SmootherRecord {
    n: usize,
    nominal_len: usize,
    capacity: usize,
    /// Steps 1..: `F`, packed `P-`, `x-`.
    f: Vec<f64>,
    p_prior: Vec<f64>,
    x_prior: Vec<f64>,
    /// Steps 0..: packed `P+`, `x+`, `m`, the nominal state.
    p_post: Vec<f64>,
    x_post: Vec<f64>,
    retained: Vec<f64>,
    nominal: Vec<f64>,
}

/// The length of a packed symmetric n x n matrix.
fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

fn pack(p: &DMatrix<f64>, out: &mut Vec<f64>) {
    for j in 0..p.ncols() {
        for i in 0..=j {
            out.push(p[(i, j)]);
        }
    }
}

fn unpack(packed: &[f64], p: &mut DMatrix<f64>) {
    let mut c = 0;
    for j in 0..p.ncols() {
        for i in 0..=j {
            p[(i, j)] = packed[c];
            p[(j, i)] = packed[c];
            c += 1;
        }
    }
}

impl SmootherRecord {
    /// Room for `capacity` steps of an `n`-state filter whose model's
    /// nominal state has `nominal_len` values.
    pub fn new(n: usize, nominal_len: usize, capacity: usize) -> Self {
        let (steps, states) = (capacity, capacity + 1);
        Self {
            n,
            nominal_len,
            capacity,
            f: Vec::with_capacity(steps * n * n),
            p_prior: Vec::with_capacity(steps * packed_len(n)),
            x_prior: Vec::with_capacity(steps * n),
            p_post: Vec::with_capacity(states * packed_len(n)),
            x_post: Vec::with_capacity(states * n),
            retained: Vec::with_capacity(states * n),
            nominal: Vec::with_capacity(states * nominal_len),
        }
    }

    /// The bytes a record of `capacity` steps holds (the backward pass's
    /// workspaces are a few n x n matrices more).
    pub fn bytes(n: usize, nominal_len: usize, capacity: usize) -> usize {
        let per_step = n * n + 2 * packed_len(n) + 3 * n + nominal_len;
        (capacity + 1) * per_step * std::mem::size_of::<f64>()
    }

    /// Steps recorded after the initial state.
    pub fn steps(&self) -> usize {
        self.x_prior.len() / self.n.max(1)
    }

    /// The state after step k's correction (step 0: the initial state).
    pub(crate) fn push_posterior(
        &mut self,
        p: &DMatrix<f64>,
        x: &[f64],
        retained: &[f64],
        nominal: &[f64],
    ) -> Result<(), String> {
        if self.x_post.len() / self.n.max(1) > self.capacity {
            return Err(self.full());
        }
        debug_assert_eq!(nominal.len(), self.nominal_len);
        pack(p, &mut self.p_post);
        self.x_post.extend_from_slice(x);
        self.retained.extend_from_slice(retained);
        self.nominal.extend_from_slice(nominal);
        Ok(())
    }

    /// Step k's prediction.
    pub(crate) fn push_prior(
        &mut self,
        f: &DMatrix<f64>,
        p: &DMatrix<f64>,
        x: &[f64],
    ) -> Result<(), String> {
        if self.steps() >= self.capacity {
            return Err(self.full());
        }
        self.f.extend_from_slice(f.as_slice());
        pack(p, &mut self.p_prior);
        self.x_prior.extend_from_slice(x);
        Ok(())
    }

    fn full(&self) -> String {
        format!("the smoother's record is full ({} steps)", self.capacity)
    }

    /// The backward pass: `visit(k, nominal_k, e_k, Ps_k)` for k from the
    /// last recorded step down to 0. A `P-` that is not positive definite
    /// (no gain `C` to form) is an error naming the step.
    pub fn backward(&self, visit: &mut BackwardVisit) -> Result<(), String> {
        let n = self.n;
        let last = self.steps();
        if self.x_post.len() != (last + 1) * n {
            return Err("the smoother's record ends inside a step".into());
        }
        let (np, nn) = (packed_len(n), n * n);
        let zero = || DMatrix::<f64>::zeros(n, n);
        let (mut f, mut p_post, mut p_prior) = (zero(), zero(), zero());
        let (mut fp, mut gain, mut diff, mut cd) = (zero(), zero(), zero(), zero());
        let mut ps = zero();
        // One factorization and one matrix per size of the states with a
        // variance.
        let mut factor_by_size: Vec<Cholesky> = (0..=n).map(Cholesky::new).collect();
        let mut reduced_by_size: Vec<DMatrix<f64>> =
            (0..=n).map(|m| DMatrix::zeros(m, m)).collect();
        let mut active = Vec::with_capacity(n);
        let mut column = vec![0.0; n];
        let mut e = vec![0.0; n];
        let mut jump = vec![0.0; n];
        let nominal = |k: usize| &self.nominal[k * self.nominal_len..(k + 1) * self.nominal_len];
        e.copy_from_slice(&self.retained[last * n..(last + 1) * n]);
        unpack(&self.p_post[last * np..(last + 1) * np], &mut ps);
        visit(last, nominal(last), &e, &ps)?;
        for k in (0..last).rev() {
            // Step k + 1's prediction is entry k of the prior arrays.
            f.as_mut_slice()
                .copy_from_slice(&self.f[k * nn..(k + 1) * nn]);
            unpack(&self.p_prior[k * np..(k + 1) * np], &mut p_prior);
            unpack(&self.p_post[k * np..(k + 1) * np], &mut p_post);
            // C^T = (P-)^+ F P+, column by column (P- symmetric), on the
            // states with a variance: a state known exactly (the augmented
            // filter's noise states at a weight of 0) has no gain column.
            mul_into(&mut fp, 1.0, &f, &p_post);
            let largest = (0..n).map(|i| p_prior[(i, i)]).fold(0.0, f64::max);
            active.clear();
            active.extend((0..n).filter(|&i| p_prior[(i, i)] > KNOWN_EXACTLY * largest));
            let na = active.len();
            let chol = &mut factor_by_size[na];
            let reduced = &mut reduced_by_size[na];
            for (c, &j) in active.iter().enumerate() {
                for (r, &i) in active.iter().enumerate() {
                    reduced[(r, c)] = p_prior[(i, j)];
                }
            }
            chol.factor(reduced).map_err(|_| {
                format!("the predicted covariance P- of step {} is not positive definite: no smoother gain", k + 1)
            })?;
            gain.fill(0.0);
            for j in 0..n {
                for (r, &i) in active.iter().enumerate() {
                    column[r] = fp[(i, j)];
                }
                chol.solve_in_place(&mut column[..na]);
                for (r, &i) in active.iter().enumerate() {
                    gain[(j, i)] = column[r];
                }
            }
            let a = (k + 1) * n;
            for i in 0..n {
                jump[i] =
                    e[i] + self.x_post[a + i] - self.retained[a + i] - self.x_prior[k * n + i];
            }
            for i in 0..n {
                let mut v = self.retained[k * n + i];
                for j in 0..n {
                    v += gain[(i, j)] * jump[j];
                }
                e[i] = v;
            }
            // Ps_k = P+_k + C (Ps_(k+1) - P-_(k+1)) C^T, symmetrized.
            for (d, (s, p)) in diff
                .as_mut_slice()
                .iter_mut()
                .zip(ps.as_slice().iter().zip(p_prior.as_slice()))
            {
                *d = s - p;
            }
            mul_into(&mut cd, 1.0, &gain, &diff);
            gain.transpose_to(&mut fp);
            mul_into(&mut ps, 1.0, &cd, &fp);
            for j in 0..n {
                for i in 0..=j {
                    let v = p_post[(i, j)] + 0.5 * (ps[(i, j)] + ps[(j, i)]);
                    ps[(i, j)] = v;
                    ps[(j, i)] = v;
                }
            }
            visit(k, nominal(k), &e, &ps)?;
        }
        Ok(())
    }
}
