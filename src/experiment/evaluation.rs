//! Accuracy and whiteness metrics (paper Section 3, docs/ALGORITHMS.md, "Evaluation").
//!
//! * [`rmse`]: root-mean-square error of an estimate against ground truth.
//! * [`lag1_autocorrelation`]: lag-1 autocorrelation of an innovation
//!   sequence (paper Tables 4-5).
//! * [`cumulative_periodogram`] and [`is_white`]: the normalized cumulative
//!   periodogram with its 95% Kolmogorov–Smirnov band (paper Figure 14).
//! * [`decimate_indices`]: evenly spaced sample indices for plotting.
//!
//! None of these functions panics.

use rustfft::algorithm::butterflies::{Butterfly16, Butterfly32};
use rustfft::algorithm::{BluesteinsAlgorithm, Radix4};
use rustfft::{num_complex::Complex, Fft, FftDirection};
use serde::Serialize;
use std::sync::Arc;

/// Root-mean-square error
///
/// ```text
/// RMSE = sqrt( (1/n) sum_{t=1..n} (estimate_t - truth_t)^2 ).
/// ```
///
/// The slices should have the same length; otherwise only the first
/// `n = min(estimate.len(), truth.len())` pairs are used. Returns 0.0 when
/// `n = 0`.
#[must_use]
pub fn rmse(estimate: &[f64], truth: &[f64]) -> f64 {
    let n = estimate.len().min(truth.len());
    if n == 0 {
        return 0.0;
    }
    let sum_sq: f64 = estimate
        .iter()
        .zip(truth)
        .map(|(e, t)| (e - t) * (e - t))
        .sum();
    libm::sqrt(sum_sq / n as f64)
}

/// Lag-1 autocorrelation of `x = (x_1..x_n)` (paper Eq. 21):
///
/// ```text
/// rho = sum_{i=2..n} (x_i - xbar)(x_{i-1} - xbar) / sum_{i=1..n} (x_i - xbar)^2,
/// ```
///
/// `xbar` the mean of `x`; `|rho| <= 1`. Returns 0.0 if `n < 3` or the
/// variance is zero. For white noise `rho` lies within `+-1.96 / sqrt(n)` 95%
/// of the time.
///
/// Computed in two passes on values shifted by `x_1` (which leaves `rho`
/// unchanged), so a constant sequence gives exactly zero variance.
#[must_use]
pub fn lag1_autocorrelation(x: &[f64]) -> f64 {
    if x.len() < 3 {
        return 0.0;
    }
    let shift = x[0];
    let mean = x.iter().map(|v| v - shift).sum::<f64>() / x.len() as f64;
    let centred = |v: &f64| v - shift - mean;
    let var: f64 = x.iter().map(|v| centred(v) * centred(v)).sum();
    if var <= 0.0 {
        return 0.0;
    }
    let cov: f64 = x.windows(2).map(|w| centred(&w[1]) * centred(&w[0])).sum();
    cov / var
}

/// Normalized cumulative periodogram of a sequence, with the white-noise
/// reference (see [`cumulative_periodogram`]).
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct CumulativePeriodogram {
    /// Fourier frequencies `j / N` in cycles per sample, `j = 1..=q`.
    pub frequencies: Vec<f64>,
    /// `C_j = sum_{i<=j} I_i / sum_{i<=q} I_i`, nondecreasing in `(0, 1]`
    /// (a leading run of zero-power frequencies gives `C_j = 0`), `C_q = 1`.
    pub values: Vec<f64>,
    /// Half-width of the 95% Kolmogorov–Smirnov band, `1.36 / sqrt(q)`.
    pub band: f64,
    /// Kolmogorov–Smirnov distance to the white-noise line,
    /// `max_j |C_j - j / q|`.
    pub ks_distance: f64,
}

/// Normalized cumulative periodogram of `x` (length `N`), the whiteness test
/// of paper Figure 14.
///
/// With the mean removed, the periodogram at the Fourier frequencies
/// `j = 1..=q`, `q = floor((N - 1) / 2)`, is
///
/// ```text
/// I_j = | sum_{t=0..N-1} x_t exp(-2 pi i j t / N) |^2,
/// ```
///
/// computed with one forward FFT of length `N`, and
///
/// ```text
/// C_j = sum_{i=1..j} I_i / sum_{i=1..q} I_i.
/// ```
///
/// For white noise the expected `C_j` is the straight line `j / q`, and the
/// whole curve stays within the Kolmogorov–Smirnov band `j / q +- 1.36 / sqrt(q)`
/// with probability about 95%.
///
/// Returns `None` if `q < 2` (`N < 5`) or the total power is zero or not
/// finite (e.g. a constant sequence, or NaN in `x`).
#[must_use]
pub fn cumulative_periodogram(x: &[f64]) -> Option<CumulativePeriodogram> {
    let q = x.len().saturating_sub(1) / 2;
    if q < 2 {
        return None;
    }
    let power = periodogram(x);
    let total: f64 = power.iter().sum();
    if !total.is_finite() || total <= 0.0 {
        return None;
    }
    let n = x.len() as f64;
    let qf = q as f64;
    let mut values = Vec::with_capacity(q);
    let mut running = 0.0;
    for p in &power {
        running += p;
        values.push(running / total);
    }
    values[q - 1] = 1.0;
    let ks_distance = values
        .iter()
        .enumerate()
        .map(|(i, c)| (c - (i + 1) as f64 / qf).abs())
        .fold(0.0, f64::max);
    Some(CumulativePeriodogram {
        frequencies: (1..=q).map(|j| j as f64 / n).collect(),
        values,
        band: 1.36 / libm::sqrt(qf),
        ks_distance,
    })
}

/// Whether the sequence passes the 95% Kolmogorov–Smirnov whiteness test:
/// `ks_distance <= band`.
#[must_use]
pub fn is_white(p: &CumulativePeriodogram) -> bool {
    p.ks_distance <= p.band
}

/// Periodogram ordinates `I_1..I_q` of the mean-removed `x`,
/// `q = floor((N - 1) / 2)` (empty if `q = 0`).
fn periodogram(x: &[f64]) -> Vec<f64> {
    let q = x.len().saturating_sub(1) / 2;
    if q == 0 {
        return Vec::new();
    }
    // Shift by x_0 before taking the mean so a constant sequence is exactly 0.
    let shift = x[0];
    let mean = x.iter().map(|v| v - shift).sum::<f64>() / x.len() as f64;
    let mut buffer: Vec<Complex<f64>> = x
        .iter()
        .map(|v| Complex::new(v - shift - mean, 0.0))
        .collect();
    dft(x.len()).process(&mut buffer);
    buffer[1..=q].iter().map(Complex::norm_sqr).collect()
}

/// The most `f64`s [`cumulative_periodogram`] holds at once per sample
/// of its sequence (for the memory estimates of a run): with
/// `M = (2N - 1).next_power_of_two() < 4N`, Bluestein keeps the buffer and
/// its twiddles (`2N` complex), its multiplier, the radix-4 twiddles and a
/// scratch of `2M` (`4M` complex): `4N + 8M < 36N` values.
pub const PERIODOGRAM_F64_PER_SAMPLE: usize = 36;

/// The forward DFT of length `n`: radix-4 for a power of two from 16 on,
/// else Bluestein's algorithm over a radix-4 FFT of the power of two
/// `>= 2n - 1`.
///
/// Two of rustfft's algorithms instead of its planner: the planner links
/// every butterfly and algorithm for arbitrary lengths, some 15 % of the
/// wasm module (docs/PERFORMANCE.md, "Size"), for a transform that runs
/// once per innovation sequence. The radix-4 FFTs start from the 16- or
/// 32-point butterfly (`Radix4::new` would link the smaller ones too).
fn dft(n: usize) -> Box<dyn Fft<f64>> {
    if n.is_power_of_two() && n >= 16 {
        Box::new(radix4(n))
    } else {
        let inner = radix4((2 * n - 1).next_power_of_two().max(16));
        Box::new(BluesteinsAlgorithm::new(n, Arc::new(inner)))
    }
}

/// The forward radix-4 FFT of a power of two `len >= 16`.
fn radix4(len: usize) -> Radix4<f64> {
    let exponent = len.trailing_zeros();
    let base: Arc<dyn Fft<f64>> = if exponent % 2 == 0 {
        Arc::new(Butterfly16::new(FftDirection::Forward))
    } else {
        Arc::new(Butterfly32::new(FftDirection::Forward))
    };
    Radix4::new_with_base((exponent - base.len().trailing_zeros()) / 2, base)
}

/// `min(len, max_points)` evenly spaced indices into a series of length `len`,
/// always including the first (0) and the last (`len - 1`) when
/// `max_points >= 2`, for plotting long series.
///
/// Index `i` of the result is `round(i (len - 1) / (max_points - 1))`,
/// strictly increasing. Returns all indices `0..len` when
/// `len <= max_points`, an empty vector when `max_points = 0`, and `[0]` when
/// `max_points = 1 < len`.
#[must_use]
pub fn decimate_indices(len: usize, max_points: usize) -> Vec<usize> {
    if len <= max_points {
        return (0..len).collect();
    }
    match max_points {
        0 => Vec::new(),
        1 => vec![0],
        m => {
            // u128 arithmetic: `i * (len - 1)` may overflow usize (32 bits on wasm32).
            let last = (len - 1) as u128;
            let steps = (m - 1) as u128;
            (0..m as u128)
                .map(|i| ((i * last + steps / 2) / steps) as usize)
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Standard normal by Box–Muller.
    fn gauss(rng: &mut ChaCha8Rng) -> f64 {
        let u1 = 1.0 - rng.gen::<f64>();
        let u2 = rng.gen::<f64>();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * PI * u2)
    }

    fn white(seed: u64, n: usize) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| gauss(&mut rng)).collect()
    }

    /// `x_t = phi x_{t-1} + e_t`, e white Gaussian.
    fn ar1(seed: u64, n: usize, phi: f64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                x = phi * x + gauss(&mut rng);
                x
            })
            .collect()
    }

    #[test]
    fn rmse_of_known_vectors() {
        assert_eq!(rmse(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 0.0);
        let got = rmse(&[1.0, 2.0, 3.0], &[1.0, 2.0, 5.0]);
        assert!((got - libm::sqrt(4.0 / 3.0)).abs() < 1e-15);
        assert!((rmse(&[3.0, -4.0], &[0.0, 0.0]) - libm::sqrt(12.5)).abs() < 1e-15);
        assert_eq!(rmse(&[], &[]), 0.0);
        assert_eq!(rmse(&[2.0, 7.0], &[0.0]), 2.0, "common prefix");
    }

    #[test]
    fn lag1_small_cases() {
        assert_eq!(lag1_autocorrelation(&[]), 0.0);
        assert_eq!(lag1_autocorrelation(&[1.0, 2.0]), 0.0);
        assert_eq!(lag1_autocorrelation(&[0.1; 50]), 0.0);
        assert_eq!(lag1_autocorrelation(&[1.0, 2.0, 3.0]), 0.0);
        assert!((lag1_autocorrelation(&[1.0, 3.0, 2.0]) + 0.5).abs() < 1e-15);
        // Alternating signs: deviations +-1, rho = -(n - 1) / n.
        let alt: Vec<f64> = (0..10)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!((lag1_autocorrelation(&alt) + 0.9).abs() < 1e-15);
    }

    #[test]
    fn lag1_of_white_noise_is_inside_band() {
        let n = 20_000;
        let rho = lag1_autocorrelation(&white(1, n));
        assert!(rho.abs() < 1.96 / libm::sqrt(n as f64), "rho = {rho}");
    }

    #[test]
    fn lag1_of_ar1_is_its_coefficient() {
        let rho = lag1_autocorrelation(&ar1(2, 20_000, 0.9));
        assert!((rho - 0.9).abs() < 0.02, "rho = {rho}");
        // Invariant under an offset.
        let shifted: Vec<f64> = ar1(2, 20_000, 0.9).iter().map(|v| v + 1000.0).collect();
        assert!((lag1_autocorrelation(&shifted) - rho).abs() < 1e-9);
    }

    #[test]
    fn white_noise_passes_the_periodogram_test() {
        // 95% band: of 200 white sequences about 190 stay inside; a binomial
        // count below 180 would happen with probability < 1e-5.
        let inside = (0..200)
            .filter(|&seed| {
                let p = cumulative_periodogram(&white(100 + seed, 2001)).unwrap();
                assert_eq!(p.values.len(), 1000);
                assert_eq!(p.values[999], 1.0);
                assert!(p.values.windows(2).all(|w| w[0] <= w[1]));
                is_white(&p)
            })
            .count();
        assert!(inside >= 180, "{inside} of 200 inside the band");
    }

    #[test]
    fn ar1_fails_the_periodogram_test() {
        let p = cumulative_periodogram(&ar1(3, 2000, 0.9)).unwrap();
        assert!(!is_white(&p));
        assert!(
            p.ks_distance > 3.0 * p.band,
            "ks {} band {}",
            p.ks_distance,
            p.band
        );
    }

    #[test]
    fn sinusoid_concentrates_at_its_frequency() {
        let n = 256;
        let k0 = 10;
        let x: Vec<f64> = (0..n)
            .map(|t| 5.0 + libm::sin(2.0 * PI * (k0 * t) as f64 / n as f64))
            .collect();
        let p = cumulative_periodogram(&x).unwrap();
        assert_eq!(p.values.len(), 127);
        assert!((p.frequencies[k0 - 1] - k0 as f64 / n as f64).abs() < 1e-15);
        assert!(p.values[k0 - 2] < 1e-12, "C_(k0-1) = {}", p.values[k0 - 2]);
        assert!(
            p.values[k0 - 1] > 1.0 - 1e-12,
            "C_k0 = {}",
            p.values[k0 - 1]
        );
        assert!(!is_white(&p));
    }

    /// Every path of [`dft`]: powers of two (radix-4 with each base
    /// butterfly), a prime and composite lengths (Bluestein), the smallest
    /// with a cumulative periodogram (q = 2).
    #[test]
    fn fft_periodogram_matches_direct_dft() {
        for n in [5, 8, 16, 32, 64, 100, 101, 128, 243, 1000] {
            fft_periodogram_matches_direct_dft_at(n);
        }
    }

    fn fft_periodogram_matches_direct_dft_at(n: usize) {
        let x = ar1(4, n, 0.5);
        let mean = x.iter().sum::<f64>() / n as f64;
        let q = (n - 1) / 2;
        let direct: Vec<f64> = (1..=q)
            .map(|j| {
                let (mut re, mut im) = (0.0, 0.0);
                for (t, v) in x.iter().enumerate() {
                    let angle = -2.0 * PI * (j * t) as f64 / n as f64;
                    re += (v - mean) * libm::cos(angle);
                    im += (v - mean) * libm::sin(angle);
                }
                re * re + im * im
            })
            .collect();
        let fft = periodogram(&x);
        assert_eq!(fft.len(), q);
        let scale = direct.iter().copied().fold(0.0, f64::max);
        for (a, b) in fft.iter().zip(&direct) {
            assert!((a - b).abs() <= 1e-9 * scale.max(1.0), "{a} vs {b}");
        }
        let total: f64 = direct.iter().sum();
        let p = cumulative_periodogram(&x).unwrap();
        let mut running = 0.0;
        for (c, d) in p.values.iter().zip(&direct) {
            running += d;
            assert!((c - running / total).abs() <= 1e-9);
        }
    }

    #[test]
    fn periodogram_degenerate_inputs() {
        assert!(cumulative_periodogram(&[]).is_none());
        assert!(
            cumulative_periodogram(&[1.0, 2.0, 3.0, 4.0]).is_none(),
            "q = 1"
        );
        assert!(cumulative_periodogram(&[0.3; 100]).is_none(), "no power");
        assert!(cumulative_periodogram(&[1.0, f64::NAN, 0.0, 2.0, 1.0]).is_none());
        let p = cumulative_periodogram(&[1.0, -2.0, 0.5, 3.0, -1.0]).unwrap();
        assert_eq!((p.values.len(), p.frequencies), (2, vec![0.2, 0.4]));
        assert!((p.band - 1.36 / libm::sqrt(2.0)).abs() < 1e-15);
    }

    #[test]
    fn periodogram_serializes_camel_case() {
        let p = cumulative_periodogram(&white(5, 11)).unwrap();
        let json = serde_json::to_string(&p).unwrap();
        assert!(json.contains("\"ksDistance\"") && json.contains("\"frequencies\""));
    }

    #[test]
    fn decimate_indices_cases() {
        assert_eq!(decimate_indices(5, 10), vec![0, 1, 2, 3, 4]);
        assert_eq!(decimate_indices(0, 10), Vec::<usize>::new());
        assert_eq!(decimate_indices(5, 0), Vec::<usize>::new());
        assert_eq!(decimate_indices(5, 1), vec![0]);
        assert_eq!(decimate_indices(10, 2), vec![0, 9]);
        assert_eq!(decimate_indices(11, 3), vec![0, 5, 10]);
        let idx = decimate_indices(180_001, 5000);
        assert_eq!((idx.len(), idx[0], idx[4999]), (5000, 0, 180_000));
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        let idx = decimate_indices(usize::MAX / 2, 7);
        assert_eq!(idx[6], usize::MAX / 2 - 1);
    }
}
