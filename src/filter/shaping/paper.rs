//! The paper's psi update, as specified (docs/ALGORITHMS.md, "The paper's rule";
//! paper Eqs. 21-23): components with `|rho_j| < threshold / sqrt(samples)`
//! count as white; every other component moves psi along its unit gain
//! column, `psi += K_j / |K_j| * rho_j / n`; psi is clamped to [0, 1].

use super::{PsiRule, RuleInput, Shaping};

#[derive(Debug, Clone)]
struct PaperRule {
    rho: Vec<f64>,
}

pub(super) fn build(_params: &Shaping, _n: usize, m: usize) -> Box<dyn PsiRule> {
    Box::new(PaperRule { rho: vec![0.0; m] })
}

impl PsiRule for PaperRule {
    fn update(&mut self, input: &RuleInput<'_>, psi: &mut [f64]) {
        let band = input.params.threshold / (input.samples as f64).sqrt();
        for (r, &raw) in self.rho.iter_mut().zip(input.rho) {
            *r = if raw.abs() < band { 0.0 } else { raw };
        }
        let n = input.params.window as f64;
        let k = input.gain;
        for j in 0..self.rho.len() {
            if self.rho[j] == 0.0 {
                continue;
            }
            let norm = (0..psi.len())
                .map(|i| k[(i, j)] * k[(i, j)])
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 {
                for i in 0..psi.len() {
                    psi[i] += k[(i, j)] / norm * self.rho[j] / n;
                }
            }
        }
        for v in psi.iter_mut() {
            *v = v.clamp(0.0, 1.0);
        }
    }

    fn clone_box(&self) -> Box<dyn PsiRule> {
        Box::new(self.clone())
    }
}
