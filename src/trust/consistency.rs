//! Time-averaged NEES and NIS with their two-sided 95 % chi-square bands
//! (docs/ALGORITHMS.md, "Consistency: NEES and NIS").
//!
//! For N samples of a consistent filter, `N * average` of the normalized
//! squared errors is chi-square with `sum of the samples' dimensions`
//! degrees of freedom (Bar-Shalom, Li and Kirubarajan, ch. 5), so the
//! average's band is `[chi2_0.025(d), chi2_0.975(d)] / N`.

use crate::linalg::Cholesky;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// The two-sided band's tail probabilities.
pub const BAND_LOWER: f64 = 0.025;
pub const BAND_UPPER: f64 = 0.975;

/// An accumulator of normalized squared errors (NEES or NIS).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Accumulator {
    sum: f64,
    degrees: usize,
    samples: usize,
}

/// What an accumulator gives: the average, its band, whether inside.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Averaged {
    pub average: f64,
    pub lower: f64,
    pub upper: f64,
    pub samples: usize,
    /// The dimension of one sample (the mean when it varies).
    pub dimension: f64,
}

impl Averaged {
    /// Whether the average lies inside its 95 % band.
    pub fn inside(&self) -> bool {
        self.average >= self.lower && self.average <= self.upper
    }
}

impl Accumulator {
    /// One sample `value = e^T P^-1 e` of dimension `dimension` (the
    /// length of `e`); a non-finite value is not counted.
    pub fn add(&mut self, value: f64, dimension: usize) {
        if value.is_finite() && dimension > 0 {
            self.sum += value;
            self.degrees += dimension;
            self.samples += 1;
        }
    }

    /// The average and its band, `None` without samples.
    pub fn averaged(&self) -> Option<Averaged> {
        if self.samples == 0 {
            return None;
        }
        let n = self.samples as f64;
        Some(Averaged {
            average: self.sum / n,
            lower: chi_square_quantile(BAND_LOWER, self.degrees as f64) / n,
            upper: chi_square_quantile(BAND_UPPER, self.degrees as f64) / n,
            samples: self.samples,
            dimension: self.degrees as f64 / n,
        })
    }
}

/// The NEES of a run's steps without allocating: `e^T P^-1 e` on a
/// covariance block of a fixed dimension `d`, factored in place.
#[derive(Debug, Clone)]
pub struct NeesWorkspace {
    block: DMatrix<f64>,
    chol: Cholesky,
    e: Vec<f64>,
}

impl NeesWorkspace {
    pub fn new(d: usize) -> Self {
        Self {
            block: DMatrix::zeros(d, d),
            chol: Cholesky::new(d),
            e: vec![0.0; d],
        }
    }

    pub fn dimension(&self) -> usize {
        self.e.len()
    }

    /// The error vector to fill (`d`).
    pub fn error_mut(&mut self) -> &mut [f64] {
        &mut self.e
    }

    /// `e^T P^-1 e` with `P` the leading `d x d` block of `p`, `None` when
    /// it is not positive definite or `e` is not finite.
    pub fn sample(&mut self, p: &DMatrix<f64>) -> Option<f64> {
        let d = self.e.len();
        if self.e.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for j in 0..d {
            for i in 0..d {
                self.block[(i, j)] = p[(i, j)];
            }
        }
        self.chol.factor(&self.block).ok()?;
        // With L L^T = P, e^T P^-1 e = |L^-1 e|^2.
        self.chol.forward_in_place(&mut self.e);
        Some(self.e.iter().map(|v| v * v).sum())
    }
}

/// Why `nees` or `nis` lies outside its 95 % band, `None` when each is
/// inside or absent (docs/ALGORITHMS.md, "Lost track", the flag rules).
pub fn inconsistency(nees: Option<&Averaged>, nis: Option<&Averaged>) -> Option<String> {
    let reasons: Vec<String> = [("NEES", nees), ("NIS", nis)]
        .into_iter()
        .filter_map(|(name, a)| {
            let a = a?;
            let (side, claim) = if a.average > a.upper {
                ("above", "less")
            } else if a.average < a.lower {
                ("below", "more")
            } else {
                return None;
            };
            Some(format!(
                "{name} {} {side} its 95 % band [{}, {}] (dimension {}): the covariance claims {claim} error than there is",
                significant(a.average),
                significant(a.lower),
                significant(a.upper),
                significant(a.dimension)
            ))
        })
        .collect();
    (!reasons.is_empty()).then(|| reasons.join("; "))
}

/// Three significant digits (a whole number as it is).
fn significant(v: f64) -> String {
    if v == libm::round(v) && v.abs() < 1e4 {
        format!("{v}")
    } else if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
        format!("{v:.2e}")
    } else {
        let digits = (2 - libm::floor(libm::log10(v.abs().max(1e-300))) as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// `e^T P^-1 e`, `None` when `P` is not positive definite.
pub fn normalized_squared(e: &[f64], p: &DMatrix<f64>) -> Option<f64> {
    let chol = p.clone().cholesky()?;
    let v = DVector::from_column_slice(e);
    let w = chol.solve(&v);
    Some(v.dot(&w))
}

/// The `p` quantile of the chi-square distribution with `k` degrees of
/// freedom: exact for k = 1 and 2, the Wilson-Hilferty cube-root
/// approximation above (relative error below 0.5 % at k = 3 for the 2.5 %
/// and 97.5 % points, shrinking like 1/k; tests/consistency.rs holds it
/// to tabulated values).
pub fn chi_square_quantile(p: f64, k: f64) -> f64 {
    if !(p > 0.0 && p < 1.0 && k > 0.0) {
        return f64::NAN;
    }
    if k == 1.0 {
        let z = normal_quantile(0.5 + 0.5 * p);
        return z * z;
    }
    if k == 2.0 {
        return -2.0 * libm::log(1.0 - p);
    }
    let c = 2.0 / (9.0 * k);
    let t = 1.0 - c + normal_quantile(p) * libm::sqrt(c);
    k * t * t * t
}

/// The standard normal quantile (Acklam's rational approximation,
/// relative error below 1.2e-9).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail(libm::sqrt(-2.0 * libm::log(p)))
    } else if p > 1.0 - 0.02425 {
        -tail(libm::sqrt(-2.0 * libm::log(1.0 - p)))
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}
