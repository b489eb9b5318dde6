//! The one rule that puts a reading's time on the observer's steps
//! (docs/READINGS.md, "Readings at their own times"), shared by the file
//! parser (`csv.rs`) and the live observer (`live.rs`): a reading is
//! applied at the nearest step of dt, as if taken at that step's time;
//! several readings of one sensor in one step: the latest is kept; a time
//! before the previous row's is refused. The clock also counts what the
//! rule did (times off the grid, the gaps between rows).

use crate::error::show;
use crate::experiment::checked::MAX_RUN_BYTES;
use crate::experiment::scenario::MAX_STEPS;

/// A time is on the grid when it is within this fraction of dt of a step.
pub const GRID_TOLERANCE: f64 = 1e-3;

/// Intervals between rows counted one by one, in steps; longer ones share
/// the last bucket.
const INTERVAL_BUCKETS: usize = 1024;

/// Where a time falls: its step, and whether the previous row had the same
/// step (its readings then join that row's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Placed {
    pub step: usize,
    pub same_step: bool,
}

/// The gaps between readings: an interval more than twice the most common
/// one between consecutive steps with a reading.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gaps {
    pub count: usize,
    /// The longest interval between consecutive steps with a reading (s).
    pub longest: f64,
}

/// The steps of successive times, from step 1 to `limit`.
#[derive(Debug, Clone)]
pub struct Clock {
    dt: f64,
    limit: usize,
    previous: Option<(f64, usize)>,
    /// Rows whose time is off the grid (more than [`GRID_TOLERANCE`] of dt
    /// from their step).
    pub off_grid: usize,
    /// `intervals[d]`: how many consecutive steps with a reading are `d`
    /// steps apart.
    intervals: Vec<usize>,
    longest: usize,
    last_reading: Option<usize>,
}

impl Clock {
    pub fn new(dt: f64, limit: usize) -> Self {
        Self {
            dt,
            limit,
            previous: None,
            off_grid: 0,
            intervals: vec![0; INTERVAL_BUCKETS + 1],
            longest: 0,
            last_reading: None,
        }
    }

    /// The step of the time `t` of the next row; the message of why it has
    /// none (the row is then not counted).
    pub fn place(&mut self, t: f64) -> Result<Placed, String> {
        let dt = self.dt;
        if t.is_nan() {
            return Err("is empty: every row needs its time (s)".into());
        }
        // On the grid this is the step today's files have always had.
        let k = (t / dt).round();
        if k < 1.0 {
            return Err(format!(
                "{} s: readings start at t = dt = {} s (t = 0 is the observer's initial state; a time is applied at its nearest step)",
                show(t),
                show(dt)
            ));
        }
        if k > self.limit as f64 {
            return Err(self.too_far(t, k));
        }
        let k = k as usize;
        let mut same_step = false;
        if let Some((t0, k0)) = self.previous {
            if t < t0 {
                return Err(format!(
                    "{} s is before the previous row's {} s: times must not go back (the line is refused)",
                    show(t),
                    show(t0)
                ));
            }
            same_step = k == k0;
        }
        if (t / dt - k as f64).abs() > GRID_TOLERANCE {
            self.off_grid += 1;
        }
        self.previous = Some((t, k));
        Ok(Placed { step: k, same_step })
    }

    fn too_far(&self, t: f64, k: f64) -> String {
        let limit = self.limit;
        format!(
            "{} s is step {} of dt: at most {limit} steps ({} s) of readings are allowed{}",
            show(t),
            show(k),
            show(limit as f64 * self.dt),
            if limit < MAX_STEPS {
                format!(
                    " with these columns (the memory limit of {} MB)",
                    MAX_RUN_BYTES >> 20
                )
            } else {
                " (the scenario's step limit)".into()
            }
        )
    }

    /// Notes that step `k` (the last placed) has a reading, for the gaps.
    pub fn reading_at(&mut self, k: usize) {
        if let Some(k0) = self.last_reading.filter(|&k0| k > k0) {
            let d = k - k0;
            self.intervals[d.min(INTERVAL_BUCKETS)] += 1;
            self.longest = self.longest.max(d);
        }
        self.last_reading = Some(k);
    }

    /// The step of the last row placed (0 before any).
    pub fn last_step(&self) -> usize {
        self.previous.map_or(0, |(_, k)| k)
    }

    /// The gaps so far.
    pub fn gaps(&self) -> Gaps {
        let common = (1..self.intervals.len())
            .max_by_key(|&d| (self.intervals[d], std::cmp::Reverse(d)))
            .filter(|&d| self.intervals[d] > 0);
        let count = common.map_or(0, |c| self.intervals.iter().skip(2 * c + 1).sum::<usize>());
        Gaps {
            count,
            longest: self.longest as f64 * self.dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_goes_to_its_nearest_step_and_later_readings_join_it() {
        let mut c = Clock::new(0.01, 100);
        assert_eq!(c.place(0.0129).unwrap().step, 1);
        assert_eq!(c.off_grid, 1);
        let p = c.place(0.0149).unwrap();
        assert_eq!((p.step, p.same_step), (1, true));
        assert_eq!(c.place(0.0151).unwrap().step, 2);
        assert_eq!(c.place(0.03).unwrap().step, 3);
        assert_eq!(c.off_grid, 3);
        assert!(c.place(0.029).unwrap_err().contains("must not go back"));
        assert!(c.place(0.004).is_err());
    }

    #[test]
    fn a_gap_is_an_interval_over_twice_the_common_one() {
        let mut c = Clock::new(0.01, 1000);
        for k in [2, 4, 6, 8, 10, 12, 17, 19, 21, 40] {
            c.place(k as f64 * 0.01).unwrap();
            c.reading_at(k);
            c.reading_at(k);
        }
        c.place(0.45).unwrap();
        let g = c.gaps();
        assert_eq!(g.count, 2);
        assert!((g.longest - 0.19).abs() < 1e-12);
    }
}
