//! The lost-track test of a run (docs/ALGORITHMS.md, "Lost track"): a
//! method has lost the mechanism when an estimated DOF angle is more than
//! pi away from the truth at any recorded step after the warm-up (the
//! estimate is on another turn or branch, whatever its covariance says),
//! or when a DOF's normalized squared position error `e^2 / P` stays above
//! [`WIDE_BOUND`] for [`SUSTAINED_SECONDS`] in a row (a consistent filter
//! exceeds it with probability 1e-8 per sample).

use serde::Serialize;

/// The angle error beyond which the estimate is on another turn (rad).
pub const ANGLE_BOUND: f64 = std::f64::consts::PI;
/// A bound on `e^2 / P` of one DOF's position that a consistent filter
/// passes with probability about 1e-8 (the chi-square(1) point is 32.8).
pub const WIDE_BOUND: f64 = 32.8;
/// How long the normalized error must stay beyond [`WIDE_BOUND`] (s).
pub const SUSTAINED_SECONDS: f64 = 1.0;

/// Why a method lost track.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct LostTrack {
    /// The DOF's name.
    pub dof: String,
    /// When the test first failed (s).
    pub time: f64,
    pub reason: String,
}

/// One DOF's recorded series: the time, the true and estimated position
/// (an angle in rad, a slider's displacement in m) and the estimate's
/// variance (NaN where not kept).
#[derive(Debug, Clone, Copy)]
pub struct DofSeries<'a> {
    pub dof: &'a str,
    /// Whether the DOF is an angle: the beyond-pi test is an angle's (a
    /// slider's displacement has no other turn), the variance test is
    /// every DOF's.
    pub angle: bool,
    pub time: &'a [f64],
    pub truth: &'a [f64],
    pub estimate: &'a [f64],
    pub variance: &'a [f64],
}

/// The first failure of the lost-track test on `series` at times
/// `>= warmup`, or `None` when the method kept track.
pub fn lost_track(series: &DofSeries, warmup: f64) -> Option<LostTrack> {
    let mut beyond_since: Option<f64> = None;
    for k in 0..series.time.len() {
        let t = series.time[k];
        if t < warmup {
            continue;
        }
        if series.truth[k].is_nan() {
            // No truth at this step (recorded readings): nothing to test.
            continue;
        }
        let e = series.estimate[k] - series.truth[k];
        let beyond = if series.angle {
            !(e.abs() <= ANGLE_BOUND)
        } else {
            !e.is_finite()
        };
        if beyond {
            return Some(LostTrack {
                dof: series.dof.to_string(),
                time: t,
                reason: if series.angle {
                    format!(
                        "{}: the angle error reached {:.2} rad at t = {t:.2} s, beyond pi: the estimate has left the mechanism's motion",
                        series.dof,
                        e.abs()
                    )
                } else {
                    format!(
                        "{}: the displacement error is {} m at t = {t:.2} s: the estimate has left the mechanism's motion",
                        series.dof,
                        e.abs()
                    )
                },
            });
        }
        let v = series.variance.get(k).copied().unwrap_or(f64::NAN);
        if e * e / v > WIDE_BOUND {
            let since = *beyond_since.get_or_insert(t);
            if t - since >= SUSTAINED_SECONDS {
                return Some(LostTrack {
                    dof: series.dof.to_string(),
                    time: since,
                    reason: format!(
                        "{}: the position error stayed above {WIDE_BOUND} times its variance from t = {since:.2} s for {SUSTAINED_SECONDS} s: the covariance no longer covers the error",
                        series.dof
                    ),
                });
            }
        } else {
            beyond_since = None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series<'a>(
        angle: bool,
        time: &'a [f64],
        truth: &'a [f64],
        estimate: &'a [f64],
        variance: &'a [f64],
    ) -> DofSeries<'a> {
        DofSeries {
            dof: "d",
            angle,
            time,
            truth,
            estimate,
            variance,
        }
    }

    #[test]
    fn beyond_pi_is_an_angles_test_and_not_a_sliders() {
        // A 4 rad (or 4 m) error with a covariance that covers it: an angle
        // is on another turn; a slider's displacement is merely far.
        let time = [0.0, 0.1, 0.2];
        let truth = [0.0; 3];
        let estimate = [0.0, 4.0, 4.0];
        let variance = [100.0; 3];
        let angle = lost_track(&series(true, &time, &truth, &estimate, &variance), 0.0);
        assert_eq!(angle.map(|l| l.time), Some(0.1));
        assert!(lost_track(&series(false, &time, &truth, &estimate, &variance), 0.0).is_none());
        let nan = [0.0, f64::NAN, 0.0];
        let slider = lost_track(&series(false, &time, &truth, &nan, &variance), 0.0);
        let reason = slider.map(|l| l.reason).unwrap_or_default();
        assert!(
            reason.contains("displacement error is NaN m") && !reason.contains("rad"),
            "{reason}"
        );
    }
}
