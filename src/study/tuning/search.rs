//! The coarse-to-fine search of one value on the log scale
//! (docs/ALGORITHMS.md, "Tuning on any scenario"): five points evenly
//! spread over the range's decades, then three rounds that try the
//! neighbours of the best value so far at half the previous spacing
//! (each value rounded to two significant digits). At
//! most 5 + 3 x 2 = [`MAX_RUNS`] runs, fewer where a neighbour falls
//! outside the range or was tried already.
//!
//! It only proposes values and keeps their scores; who runs them (the
//! scenario search, `scenario.rs`) is outside, so that one scenario run
//! can try a value of every method at once.

use serde::Serialize;

/// The points of the first, coarse round.
pub const COARSE_POINTS: usize = 5;
/// The refining rounds after it.
pub const REFINING_ROUNDS: usize = 3;
/// The most runs one search takes.
pub const MAX_RUNS: usize = COARSE_POINTS + 2 * REFINING_ROUNDS;

/// `v` to two significant digits (`10^-1.25` is 0.056): the values a
/// patch carries stay readable, and each is exactly the one tried.
fn two_digits(v: f64) -> f64 {
    format!("{v:.1e}").parse().unwrap_or(v)
}

/// One value tried and its score (lower is better; `None`: it failed).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Tried {
    pub value: f64,
    pub score: Option<f64>,
    /// Why the run failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

/// The search of one value in `[lo, hi]` (both > 0).
#[derive(Debug, Clone, PartialEq)]
pub struct LogSearch {
    lo: f64,
    hi: f64,
    /// Rounds proposed so far.
    round: usize,
    pub tried: Vec<Tried>,
}

impl LogSearch {
    pub fn new(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            round: 0,
            tried: Vec::new(),
        }
    }

    /// The spacing (decades) of the coarse round.
    fn coarse_step(&self) -> f64 {
        (self.hi.log10() - self.lo.log10()) / (COARSE_POINTS - 1) as f64
    }

    /// The next round's values (empty: the search is over). The coarse
    /// round is the range's ends and the points evenly between them; a
    /// refining round the best value times 10^(+-s), s halving each round.
    pub fn next_round(&mut self) -> Vec<f64> {
        let values = if self.round == 0 {
            let (a, h) = (self.lo.log10(), self.coarse_step());
            (0..COARSE_POINTS)
                .map(|i| match i {
                    0 => self.lo,
                    i if i == COARSE_POINTS - 1 => self.hi,
                    i => two_digits(libm::pow(10.0, a + h * i as f64)),
                })
                .collect()
        } else if self.round > REFINING_ROUNDS {
            Vec::new()
        } else {
            let Some(best) = self.best() else {
                return Vec::new(); // every value failed: nothing to refine
            };
            let s = self.coarse_step() / libm::pow(2.0, self.round as f64);
            let b = best.log10();
            [b - s, b + s]
                .into_iter()
                .map(|x| two_digits(libm::pow(10.0, x)))
                .filter(|&v| v >= self.lo * (1.0 - 1e-9) && v <= self.hi * (1.0 + 1e-9))
                .filter(|&v| !self.tried.iter().any(|t| (t.value / v - 1.0).abs() < 1e-9))
                .collect()
        };
        self.round += 1;
        values
    }

    /// Records `value`'s score (`Err`: why its run failed).
    pub fn record(&mut self, value: f64, score: Result<f64, String>) {
        let (score, failure) = match score {
            Ok(s) if s.is_finite() => (Some(s), None),
            Ok(_) => (None, Some("not a finite score".into())),
            Err(e) => (None, Some(e)),
        };
        self.tried.push(Tried {
            value,
            score,
            failure,
        });
    }

    /// The value of the lowest score so far (the first of equal ones).
    pub fn best(&self) -> Option<f64> {
        self.tried
            .iter()
            .filter_map(|t| t.score.map(|s| (t.value, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(v, _)| v)
    }

    /// Every failure, one `value: reason` each (the error when every value
    /// failed).
    pub fn failures(&self) -> Vec<String> {
        self.tried
            .iter()
            .filter_map(|t| t.failure.as_ref().map(|f| format!("{:e}: {f}", t.value)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs the search on `f` to the end.
    fn minimize(lo: f64, hi: f64, f: impl Fn(f64) -> Result<f64, String>) -> LogSearch {
        let mut s = LogSearch::new(lo, hi);
        loop {
            let round = s.next_round();
            if round.is_empty() {
                return s;
            }
            for v in round {
                s.record(v, f(v));
            }
        }
    }

    /// A bowl in log q with its minimum between grid points is found
    /// within a quarter-decade, in at most MAX_RUNS runs.
    #[test]
    fn finds_a_minimum_between_the_coarse_points() {
        for truth in [2e-4, 3.7e-3, 0.05, 1.0, 42.0, 7e3] {
            let s = minimize(1e-4, 1e4, |q: f64| Ok((q / truth).log10().powi(2)));
            let best = s.best().unwrap();
            assert!(
                (best / truth).log10().abs() <= 0.25 + 1e-9,
                "{truth}: {best}"
            );
            assert!(s.tried.len() <= MAX_RUNS, "{}", s.tried.len());
        }
    }

    /// The coarse round is the ends and three points two decades apart;
    /// the first refinement a decade either side of the best.
    #[test]
    fn the_rounds_are_the_documented_points() {
        let mut s = LogSearch::new(1e-4, 1e4);
        let coarse = s.next_round();
        let want = [1e-4, 1e-2, 1.0, 1e2, 1e4];
        for (v, w) in coarse.iter().zip(want) {
            assert!((v / w - 1.0).abs() < 1e-12, "{v} {w}");
        }
        for &v in &coarse {
            s.record(v, Ok((v / 0.01).log10().abs()));
        }
        let first = s.next_round();
        assert_eq!(first.len(), 2);
        assert_eq!(first, [1e-3, 0.1]);
        for &v in &first {
            s.record(v, Ok((v / 0.01).log10().abs()));
        }
        assert_eq!(
            s.next_round(),
            [3.2e-3, 3.2e-2],
            "half a decade, two digits"
        );
    }

    /// Failed values never win; every value failing leaves no best and
    /// lists each failure.
    #[test]
    fn failures_score_infinity_and_are_listed() {
        let s = minimize(1e-4, 1e4, |q| {
            if q > 1.0 {
                Err("diverged".into())
            } else {
                Ok(-q)
            }
        });
        assert!((s.best().unwrap() - 1.0).abs() < 1e-12);
        let s = minimize(1e-4, 1e4, |_| Err("diverged".into()));
        assert_eq!(s.best(), None);
        assert_eq!(s.failures().len(), COARSE_POINTS);
        assert!(s.failures()[0].starts_with("1e-4: diverged"));
    }
}
