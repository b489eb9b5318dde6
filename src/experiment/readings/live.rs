//! The streaming observer (docs/READINGS.md, "Following a stream"):
//! readings pushed one at a time, each applied at its step by the rule of
//! `timing.rs` (the file parser's), every method of the scenario stepped
//! as soon as a step's readings are in, and each completed step given as
//! one row of the history's columns. Nothing grows with the stream: the
//! caller keeps what it wants of the rows.
//!
//! A step's readings are in when a reading of a later step arrives (a
//! later reading of the same step would join it) or the stream ends; the
//! steps without readings in between only predict. The numbers are those
//! of the batch run on the same file (the same observers on the same
//! readings at the same steps).

use super::layout::Layout;
use super::timing::Clock;
use crate::error::{Error, Result};
use crate::experiment::assembly::initial_state;
use crate::experiment::checked::CheckedScenario;
use crate::experiment::columns::{history_columns, Column, Quantity, Series};
use crate::experiment::result::Rmse;
use crate::experiment::run::{new_observer, observer_options, Labels};
use crate::experiment::scenario::MAX_STEPS;
use crate::experiment::statistics::ErrorSums;
use crate::observers::{Method, Observer};
use serde::Serialize;

/// What a stream was, and each method's RMSE where a truth was given.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LiveSummary {
    /// Steps observed (the step of the last reading).
    pub steps: usize,
    /// s
    pub duration: f64,
    /// Rows (pushes) accepted.
    pub rows: usize,
    /// Readings applied per sensor.
    pub readings: Vec<usize>,
    /// Readings replaced by a later one of the same sensor in one step.
    pub replaced: usize,
    /// Rows off the grid of dt (applied at their nearest step).
    pub off_grid: usize,
    /// Intervals between rows over twice the most common one.
    pub gaps: usize,
    /// The longest interval between rows (s).
    pub longest_gap: f64,
    /// Rows refused (a time going back, a bad line) and skipped.
    pub skipped: usize,
    /// Per method: the RMSE over the steps after the warm-up (NaN where no
    /// truth was given).
    pub methods: Vec<LiveMethod>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LiveMethod {
    pub method: Method,
    pub rmse: Rmse,
}

/// The streaming observer of a scenario's methods.
pub struct Live {
    setup: CheckedScenario,
    layout: Layout,
    observers: Vec<(Method, Observer)>,
    clock: Clock,
    /// The step whose readings are being gathered.
    pending: Option<usize>,
    values: Vec<f64>,
    truth: Vec<f64>,
    /// The last step completed.
    done: usize,
    columns: Vec<Column>,
    row: Vec<f64>,
    counts: Vec<usize>,
    replaced: usize,
    rows: usize,
    skipped: usize,
    sums: Vec<ErrorSums>,
    p_diag: Vec<f64>,
    failed: Option<Error>,
}

impl Live {
    /// The observers of every method of `setup` at their initial state;
    /// the rows show the columns of `layout.truth` listed in `truth_shown`.
    pub fn new(setup: CheckedScenario, truth_shown: &[usize]) -> Result<Self> {
        let layout = Layout::new(&setup);
        let initial = initial_state(&setup.model, "observer")?;
        let mut observers = Vec::new();
        for &method in &setup.scenario.methods {
            let options = observer_options(&setup, method);
            observers.push((method, new_observer(&setup, method, &initial, &options)?));
        }
        let m = layout.sensors.len();
        let g = setup.model.g();
        let labels = Labels::of(&setup);
        let columns: Vec<Column> = history_columns(&labels, &setup.scenario.methods, m, false)
            .into_iter()
            .filter(|c| match c.series {
                Series::Truth(Quantity::Coordinate, _) | Series::Model(..) => false,
                Series::Truth(q, i) => truth_shown.contains(&truth_index(q, i)),
                _ => true,
            })
            .collect();
        let zeros = ErrorSums::new(g);
        Ok(Self {
            clock: Clock::new(setup.scenario.dt, MAX_STEPS),
            sums: vec![zeros; observers.len()],
            observers,
            pending: None,
            values: vec![f64::NAN; m],
            truth: vec![f64::NAN; layout.truth.len()],
            done: 0,
            row: vec![f64::NAN; columns.len()],
            columns,
            counts: vec![0; m],
            replaced: 0,
            rows: 0,
            skipped: 0,
            p_diag: vec![0.0; 3 * g],
            failed: None,
            layout,
            setup,
        })
    }

    /// The columns' names of the rows given for each step.
    pub fn column_names(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.name.clone()).collect()
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn setup(&self) -> &CheckedScenario {
        &self.setup
    }

    /// The last step completed.
    pub fn steps_done(&self) -> usize {
        self.done
    }

    /// Whether an observer's failure has ended the stream (every later
    /// push returns it).
    pub fn has_failed(&self) -> bool {
        self.failed.is_some()
    }

    /// Counts a row refused before it reached [`Live::push`] (a bad line).
    pub fn skip(&mut self) {
        self.skipped += 1;
    }

    /// A reading at time `t`: `values` one per sensor (NaN: none), `truth`
    /// one per column of `layout.truth` (NaN: unknown) or empty. Every step
    /// it completes is given to `emit` as a row of [`Live::column_names`];
    /// returns how many. A time that cannot be placed, or a value that is
    /// not finite, is an error (path `t`, `readings`, `truth`) and the row
    /// is skipped; an observer's failure ends the stream.
    pub fn push(
        &mut self,
        t: f64,
        values: &[f64],
        truth: &[f64],
        emit: &mut dyn FnMut(&[f64]),
    ) -> Result<usize> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if let Err(e) = self.check(values, truth) {
            self.skipped += 1;
            return Err(e);
        }
        let placed = match self.clock.place(t) {
            Ok(p) => p,
            Err(message) => {
                self.skipped += 1;
                return Err(Error::field("t", message));
            }
        };
        self.rows += 1;
        let mut completed = 0;
        if !placed.same_step {
            completed = self.advance(placed.step - 1, emit)?;
            self.pending = Some(placed.step);
            self.values.fill(f64::NAN);
            self.truth.fill(f64::NAN);
        }
        // The latest reading of a sensor in a step is kept.
        for (j, &v) in values.iter().enumerate() {
            if !v.is_nan() {
                if self.values[j].is_nan() {
                    self.counts[j] += 1;
                } else {
                    self.replaced += 1;
                }
                self.values[j] = v;
            }
        }
        for (i, &v) in truth.iter().enumerate() {
            if !v.is_nan() {
                self.truth[i] = v;
            }
        }
        if values.iter().any(|v| !v.is_nan()) {
            self.clock.reading_at(placed.step);
        }
        Ok(completed)
    }

    fn check(&self, values: &[f64], truth: &[f64]) -> Result<()> {
        let (m, tc) = (self.values.len(), self.truth.len());
        if values.len() != m {
            return Err(Error::field(
                "readings",
                format!(
                    "has {} value(s), the scenario has {m} sensor(s): {}",
                    values.len(),
                    self.layout.described()
                ),
            ));
        }
        if !truth.is_empty() && truth.len() != tc {
            return Err(Error::field(
                "truth",
                format!("has {} value(s): expected none or {tc}", truth.len()),
            ));
        }
        for (name, list) in [("readings", values), ("truth", truth)] {
            if let Some(j) = list.iter().position(|v| v.is_infinite()) {
                return Err(Error::field(format!("{name}[{j}]"), "is not finite"));
            }
        }
        Ok(())
    }

    /// Ends the stream: the last step's readings are applied, then the
    /// summary.
    pub fn close(&mut self, emit: &mut dyn FnMut(&[f64])) -> Result<LiveSummary> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if let Some(k) = self.pending {
            self.advance(k, emit)?;
            self.pending = None;
        }
        Ok(self.summary())
    }

    /// What the stream was so far.
    pub fn summary(&self) -> LiveSummary {
        let gaps = self.clock.gaps();
        LiveSummary {
            steps: self.clock.last_step(),
            duration: self.clock.last_step() as f64 * self.setup.scenario.dt,
            rows: self.rows,
            readings: self.counts.clone(),
            replaced: self.replaced,
            off_grid: self.clock.off_grid,
            gaps: gaps.count,
            longest_gap: gaps.longest,
            skipped: self.skipped,
            methods: self
                .observers
                .iter()
                .zip(&self.sums)
                .map(|((method, _), sums)| LiveMethod {
                    method: *method,
                    rmse: sums.rmse(*method),
                })
                .collect(),
        }
    }

    /// Runs the steps up to `last`; the pending step with its readings.
    fn advance(&mut self, last: usize, emit: &mut dyn FnMut(&[f64])) -> Result<usize> {
        let start = self.done;
        let warmup_step = self.setup.scenario.warmup_step();
        let nd = self.setup.model.n_dependent();
        while self.done < last {
            let k = self.done + 1;
            let here = self.pending == Some(k);
            let reading =
                (here && self.values.iter().any(|v| !v.is_nan())).then_some(&self.values[..]);
            for ((method, obs), sums) in self.observers.iter_mut().zip(&mut self.sums) {
                if let Err(e) = obs.step(reading, method.name()) {
                    self.failed = Some(e.clone());
                    return Err(e);
                }
                if k >= warmup_step && here {
                    sums.add_against(|q, i| self.truth[4 * i + q], obs.state(), obs.force(), nd);
                }
            }
            self.fill_row(k, here);
            emit(&self.row);
            self.done = k;
        }
        Ok(self.done - start)
    }

    /// The row of step `k` (`here`: the step of the pending readings).
    fn fill_row(&mut self, k: usize, here: bool) {
        let nd = self.setup.model.n_dependent();
        let dt = self.setup.scenario.dt;
        let mut diag_of = usize::MAX;
        for (c, column) in self.columns.iter().enumerate() {
            self.row[c] = match column.series {
                Series::Time => k as f64 * dt,
                Series::Reading(j) if here => self.values[j],
                Series::Truth(q, i) if here => self.truth[truth_index(q, i)],
                Series::Method(m, q, i) => {
                    let obs = &self.observers[m].1;
                    if matches!(q, Quantity::Covariance) && diag_of != m {
                        obs.covariance_diagonal(&mut self.p_diag);
                        diag_of = m;
                    }
                    method_value(
                        obs,
                        q,
                        i,
                        nd,
                        here.then_some(&self.values[..]),
                        &self.p_diag,
                    )
                }
                _ => f64::NAN,
            };
        }
    }
}

/// The index in `layout.truth` of quantity `q` of DOF `i` (`Layout::new`
/// lists the four quantities of each DOF in turn).
fn truth_index(q: Quantity, i: usize) -> usize {
    let quantity = match q {
        Quantity::Position => 0,
        Quantity::Velocity => 1,
        Quantity::Acceleration => 2,
        _ => 3,
    };
    4 * i + quantity
}

/// A method's series at this step, as `statistics.rs` records it.
fn method_value(
    obs: &Observer,
    q: Quantity,
    i: usize,
    nd: usize,
    reading: Option<&[f64]>,
    p_diag: &[f64],
) -> f64 {
    let s = obs.state();
    match q {
        Quantity::Position => s.q[nd + i],
        Quantity::Velocity => s.qd[nd + i],
        Quantity::Acceleration => s.qdd[nd + i],
        Quantity::Force => obs.force().map_or(f64::NAN, |f| f[i]),
        Quantity::Coordinate => s.q[i],
        Quantity::Innovation => match reading {
            Some(r) if !r[i].is_nan() => obs.innovation()[i],
            _ => f64::NAN,
        },
        Quantity::PlantNoise => obs.plant_noise()[i],
        Quantity::Psi => obs.psi()[i],
        Quantity::Covariance => p_diag[i],
    }
}
