//! The summary statistics recomputed from stride-1 histories, written
//! again here (not with the code under test): the RMSE over the steps from
//! the warm-up step on, the lag-1 autocorrelation of the innovations there
//! (docs/ALGORITHMS.md, "Evaluation"). Shared by `tests/identities.rs` and
//! `tests/study.rs`.
#![allow(dead_code)]

use mbkf::experiment::run::{MethodHistory, MethodSummary, Rmse, Whiteness};

/// The first step the statistics count: `warmup / dt` steps in.
pub fn warmup_step(warmup: f64, dt: f64) -> usize {
    (warmup / dt).round() as usize
}

pub fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n as f64).sqrt()
}

/// Lag-1 autocorrelation (Eq. 21) of a whole sequence.
pub fn lag1(y: &[f64]) -> f64 {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let den: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let num: f64 = y.windows(2).map(|w| (w[1] - mean) * (w[0] - mean)).sum();
    num / den
}

/// Per-DOF columns of a row-major `steps x g` array.
pub fn columns(flat: &[f64], g: usize) -> Vec<Vec<f64>> {
    (0..g)
        .map(|i| flat.chunks_exact(g).map(|row| row[i]).collect())
        .collect()
}

/// The truth a method is scored against, per DOF: position, velocity,
/// acceleration and the reference force.
pub struct Truth<'a> {
    pub levels: [&'a [Vec<f64>]; 4],
}

/// `summary` equals the statistics recomputed from the stride-1 history
/// `mh` (see [`check_statistics`]).
pub fn check_summary(summary: &MethodSummary, mh: &MethodHistory, truth: &Truth<'_>, w: usize) {
    check_statistics(
        summary.method.name(),
        &summary.rmse,
        &summary.innovation,
        mh,
        truth,
        w,
    );
}

/// `rmse` and `innovation` equal the statistics recomputed from the
/// stride-1 history `mh` against `truth` from step `w` on: RMSE to 1e-12,
/// the lag-1 autocorrelation to 1e-9, the number of innovations.
pub fn check_statistics(
    name: &str,
    rmse: &Rmse,
    innovation: &Whiteness,
    mh: &MethodHistory,
    truth: &Truth<'_>,
    w: usize,
) {
    let est = [
        &mh.motion.position,
        &mh.motion.velocity,
        &mh.motion.acceleration,
        &mh.motion.force,
    ];
    let got = [
        &rmse.position,
        &rmse.velocity,
        &rmse.acceleration,
        &rmse.force,
    ];
    for (level, what) in ["position", "velocity", "acceleration", "force"]
        .iter()
        .enumerate()
    {
        for dof in 0..est[level].len() {
            let (e, t) = (&est[level][dof], &truth.levels[level][dof]);
            assert_eq!(e.len(), t.len(), "{name} {what}: stride-1 histories");
            let r = rms(e[w..].iter().zip(&t[w..]).map(|(a, b)| a - b));
            assert!(
                (r - got[level][dof]).abs() <= 1e-12 * r,
                "{name} {what} dof {dof}: recomputed {r} vs summary {}",
                got[level][dof]
            );
        }
    }
    for (j, inn) in mh.innovation.iter().enumerate() {
        let seq: Vec<f64> = inn[w..].iter().copied().filter(|v| !v.is_nan()).collect();
        assert_eq!(seq.len(), innovation.samples, "{name} sensor {j}");
        let l = lag1(&seq);
        let s = innovation.lag1_autocorrelation[j];
        assert!(
            (l - s).abs() < 1e-9,
            "{name} sensor {j}: lag-1 {l} vs summary {s}"
        );
    }
}
