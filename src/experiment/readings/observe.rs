//! Running the scenario's methods on recorded readings: the set-up from
//! the readings ([`read`]), the run ([`run_readings`]), both
//! ([`observe_readings`]).

use super::{parse, Readings};
use crate::error::{show, Error, Result};
use crate::experiment::assembly::initial_state;
use crate::experiment::checked::CheckedScenario;
use crate::experiment::run::{
    history_stride, new_observer, observe, observer_options, recorded_times, set_cost_ratios,
    trajectory_motion, History, Labels, Monitor, Motion, RunResult, Scaled,
};
use crate::experiment::scenario::Scenario;
use crate::experiment::simulation::simulate;
use serde::Serialize;
use std::io::BufRead;

/// Facts about the readings a run observed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ReadingsInfo {
    pub rows: usize,
    /// Steps observed: the step of the last row.
    pub steps: usize,
    /// The time of the last row (s): the run's duration.
    pub duration: f64,
    /// Readings per sensor (the rest of the rows have none of it).
    pub readings: Vec<usize>,
    /// The truth columns given (none: no RMSE).
    pub truth_columns: Vec<String>,
    /// Rows off the grid of dt, applied at their nearest step, and
    /// readings replaced by a later one in the same step
    /// (docs/READINGS.md, "Readings at their own times").
    pub off_grid: usize,
    pub replaced: usize,
    /// Intervals between rows over twice the most common one, and the
    /// longest interval (s).
    pub gaps: usize,
    pub longest_gap: f64,
}

/// A run of the scenario's methods on recorded readings: the same result
/// as [`crate::experiment::run::run`] (RMSE NaN where no truth is given;
/// the truth histories hold only the truth columns given), and what the
/// readings were.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ObservedRun {
    #[serde(flatten)]
    pub run: RunResult,
    pub readings: ReadingsInfo,
}

/// Checks `scenario` and reads its readings from `input`: the set-up
/// for the run (its steps and duration those of the last row) and the
/// readings. `progress(bytes)` as in [`parse`].
pub fn read<R: BufRead>(
    scenario: &Scenario,
    input: R,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<(CheckedScenario, Readings)> {
    let mut setup = CheckedScenario::new(scenario)?;
    let readings = parse(input, &setup, progress)?;
    let steps = readings.last_step();
    let sc = &mut setup.scenario;
    // The readings decide how long the run is.
    sc.duration = steps as f64 * sc.dt;
    if sc.warmup_step() > steps {
        return Err(Error::field(
            "warmup",
            format!(
                "{} s leaves no step for the statistics: the readings end at t = {} s",
                show(sc.warmup),
                show(sc.duration)
            ),
        ));
    }
    setup.steps = steps;
    Ok((setup, readings))
}

/// Runs every method of `setup` on `readings`, with the model with errors
/// from its initial state, keeping at most `max_points` samples per
/// history series.
pub fn run_readings(
    setup: &CheckedScenario,
    readings: &Readings,
    max_points: usize,
    monitor: &mut dyn Monitor,
) -> Result<ObservedRun> {
    let sc = &setup.scenario;
    let steps = setup.steps;
    let stride = history_stride(steps, max_points);
    let total = steps as f64;
    let model = simulate(
        &setup.model,
        sc.dt,
        steps,
        stride,
        None,
        "model with errors",
        &mut |k| monitor.progress(0.1 * k as f64 / total, "model with errors"),
    )?;
    let initial = initial_state(&setup.model, "observer")?;
    let methods = &sc.methods;
    let mut summaries = Vec::new();
    let mut histories = Vec::new();
    for (i, &method) in methods.iter().enumerate() {
        let span = 0.9 / methods.len() as f64;
        let observer = new_observer(setup, method, &initial, &observer_options(setup, method))?;
        let (summary, history) = observe(
            readings,
            setup,
            observer,
            method,
            stride,
            monitor,
            (0.1 + span * i as f64, span),
        )?;
        summaries.push(summary);
        histories.push(history);
    }
    set_cost_ratios(&mut summaries);
    let truth = Motion {
        position: readings.truth_series(0, steps, stride),
        velocity: readings.truth_series(1, steps, stride),
        acceleration: readings.truth_series(2, steps, stride),
        force: readings.truth_series(3, steps, stride),
        coordinates: Vec::new(),
    };
    let run = RunResult {
        scenario: sc.clone(),
        labels: Labels::of(setup),
        methods: summaries,
        failures: Vec::new(),
        sensors: setup.truth_sensors.specs.clone(),
        history: History {
            stride,
            time: recorded_times(setup, stride),
            truth,
            model: trajectory_motion(&model, None),
            methods: histories,
        },
    };
    Ok(ObservedRun {
        run,
        readings: ReadingsInfo {
            rows: readings.rows(),
            steps,
            duration: sc.duration,
            readings: readings.counts.clone(),
            truth_columns: readings
                .truth_columns
                .iter()
                .map(|(n, _, _)| n.clone())
                .collect(),
            off_grid: readings.off_grid,
            replaced: readings.replaced,
            gaps: readings.gaps.count,
            longest_gap: readings.gaps.longest,
        },
    })
}

/// [`read`] then [`run_readings`]; progress: reading the `size` bytes of
/// `input` (when known) the first tenth, the run the rest.
pub fn observe_readings<R: BufRead>(
    scenario: &Scenario,
    input: R,
    size: Option<u64>,
    max_points: usize,
    monitor: &mut dyn Monitor,
) -> Result<ObservedRun> {
    let total = size.unwrap_or(0).max(1) as f64;
    let known = size.is_some();
    let (setup, readings) = read(scenario, input, &mut |bytes| {
        let fraction = if known {
            (bytes as f64 / total).min(1.0)
        } else {
            0.0
        };
        monitor.progress(0.1 * fraction, "reading")
    })?;
    let mut rest = Scaled {
        inner: monitor,
        start: 0.1,
        span: 0.9,
    };
    run_readings(&setup, &readings, max_points, &mut rest)
}
