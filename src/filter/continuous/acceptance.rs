//! The step's end: the model's `absorb`, the checks of `x1` and `P1`, and
//! taking them as the new state (with the change of `P` that may start the
//! next step's `P1`).

use super::{ContinuousFilter, ContinuousModel};

impl<M: ContinuousModel> ContinuousFilter<M> {
    /// Takes the converged `x1`, `P1` as the state, or `Err` (keeping the
    /// step's start) where they are not finite or `P1` lost its positive
    /// diagonal.
    pub(super) fn accept(&mut self, correcting: bool) -> Result<(), String> {
        let n = self.x.len();
        self.model.absorb(&mut self.x1)?;
        if let Some(i) = self.x1.iter().position(|v| !v.is_finite()) {
            return Err(format!("the state is not finite (x[{i}] = {})", self.x1[i]));
        }
        if let Some(k) = self.p1.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "the state covariance is not finite (P[{},{}] = {})",
                k % n,
                k / n,
                self.p1.as_slice()[k]
            ));
        }
        for i in 0..n {
            let d = self.p1[(i, i)];
            if !(d >= 0.0) {
                return Err(format!(
                    "the state covariance lost positive definiteness (P[{i},{i}] = {d})"
                ));
            }
        }
        for (d, (p1, p)) in self
            .last_p_change
            .as_mut_slice()
            .iter_mut()
            .zip(self.p1.as_slice().iter().zip(self.p.as_slice()))
        {
            *d = p1 - p;
        }
        self.last_converged = true;
        self.last_correcting = correcting;
        self.last_w.copy_from_slice(&self.w);
        self.x.copy_from_slice(&self.x1);
        self.p.copy_from(&self.p1);
        Ok(())
    }
}
