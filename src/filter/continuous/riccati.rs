//! The trapezoidal rule's covariance: one Newton step on `P1` (a Lyapunov
//! equation) per iteration of the step (module doc, "The iterations").

use super::point::newton_matrix;
use super::{symmetrize, ContinuousFilter, ContinuousModel};

impl<M: ContinuousModel> ContinuousFilter<M> {
    /// One Newton step on the trapezoidal covariance at the current `x1`:
    /// `G(P1) = P1 - P0 - dt/2 (Pdot0 + Pdot(x1, P1)) = 0` is quadratic in
    /// `P1`; its derivative along `D` is `A D + D A^T` with
    /// `A = I/2 - dt/2 (F1 - P1 S1)` (`S1 = H1^T W H1` symmetric), so the
    /// step solves that Lyapunov equation, `A D + D A^T = -G`, for a
    /// symmetric `D` on its lower triangle (`linalg::Lyapunov`: n(n+1)/2
    /// unknowns; the Kronecker form's n^2 give the same `D` to round-off).
    /// A fixed point `P1 <- P0 + dt/2 (...)` would contract only while
    /// `dt |P S|` < 1, which precise sensors break. Leaves the change `D`
    /// in `riccati_step`. Needs `end.drive(p1, _)` done.
    pub(super) fn newton_on_covariance(
        &mut self,
        dt: f64,
        correcting: bool,
        refactor: bool,
    ) -> Result<(), String> {
        let n = self.p.nrows();
        self.end
            .rate(&self.p1, &self.qc, correcting, &mut self.fp, &mut self.psp);
        for k in 0..n * n {
            let g = self.p1.as_slice()[k]
                - self.p.as_slice()[k]
                - 0.5 * dt * (self.start.pdot.as_slice()[k] + self.end.pdot.as_slice()[k]);
            self.riccati_rhs[k] = -g;
        }
        if refactor {
            newton_matrix(&self.end, correcting, dt, 0.5, &mut self.riccati_a);
            self.riccati.factor(&self.riccati_a).map_err(|e| {
                format!("the trapezoidal covariance's Newton matrix is singular ({e:?})")
            })?;
        }
        // `G` is symmetric but for round-off (`P S P`); the solver takes its
        // symmetric part, and `D` is symmetric.
        self.riccati
            .solve_factored(&self.riccati_rhs, &mut self.riccati_step);
        for (p, d) in self.p1.as_mut_slice().iter_mut().zip(&self.riccati_step) {
            *p += d;
        }
        symmetrize(&mut self.p1);
        Ok(())
    }
}
