//! The score of a value on recorded readings, where there is no truth:
//! the innovations' negative log-likelihood
//! `sum_k (ln det S_k + nu_k^T S_k^-1 nu_k)` over the corrections after
//! the warm-up (docs/ALGORITHMS.md, "Tuning on any scenario"), from each
//! correction's `Estimator::innovation_statistics`. The constant
//! `m ln 2 pi` of each correction is left out: it is the same for every
//! value tried on the same readings.

use super::scenario::{Measure, Outcome};
use crate::error::{Error, Result};
use crate::experiment::assembly::initial_state;
use crate::experiment::checked::CheckedScenario;
use crate::experiment::readings::Readings;
use crate::experiment::run::{new_observer, observer_options, Monitor, Observations};
use crate::experiment::scenario::Scenario;
use crate::observers::Method;

/// The negative log-likelihood of `method`'s innovations on `readings`
/// with `setup`'s values (`Err`: why the run failed, or that the method
/// gives no innovation covariance).
pub fn innovations_nll(
    setup: &CheckedScenario,
    readings: &Readings,
    method: Method,
    monitor: &mut dyn Monitor,
) -> Result<std::result::Result<f64, String>> {
    let failed = |e: Error| match e {
        Error::Numerical { time, cause, .. } => Ok(Err(format!("at t = {time:.3} s: {cause}"))),
        other => Err(other),
    };
    let initial = match initial_state(&setup.model, "observer") {
        Ok(x) => x,
        Err(e) => return failed(e),
    };
    let options = observer_options(setup, method);
    let mut observer = match new_observer(setup, method, &initial, &options) {
        Ok(o) => o,
        Err(e) => return failed(e),
    };
    let from = setup.scenario.warmup_step();
    let steps = setup.steps;
    let (mut sum, mut corrections) = (0.0, 0usize);
    for k in 1..=steps {
        let reading = Observations::reading(readings, k);
        if let Err(e) = observer.step(reading, method.name()) {
            return failed(e);
        }
        if k >= from && reading.is_some() {
            if let Some(s) = observer.innovation_statistics() {
                sum += s.log_det + s.normalized;
                corrections += 1;
            }
        }
        if k % 1024 == 0 && !monitor.progress(k as f64 / steps as f64, method.name()) {
            return Err(Error::Cancelled);
        }
    }
    Ok(match corrections {
        0 => Err("no correction after the warm-up gave its innovation covariance".into()),
        _ if !sum.is_finite() => Err("the log-likelihood is not finite".into()),
        _ => Ok(sum),
    })
}

/// The outcomes of a batch of scenarios on the same recorded readings
/// (each scenario the tuned one with other values): each method's
/// likelihood. `setup` is the scenario checked with the readings
/// (`readings::read`), whose steps every scenario takes.
pub fn outcomes_on_readings(
    setup: &CheckedScenario,
    readings: &Readings,
    scenario: &Scenario,
    monitor: &mut dyn Monitor,
) -> Result<Vec<Outcome>> {
    let mut trial = CheckedScenario::new(scenario)?;
    trial.scenario.duration = setup.scenario.duration;
    trial.steps = setup.steps;
    scenario
        .methods
        .iter()
        .map(|&m| Ok(innovations_nll(&trial, readings, m, monitor)?.map(Measure::Nll)))
        .collect()
}

/// That every sensor of `setup` has readings in `readings` after the
/// warm-up: the likelihood is of all of them (an error at `readings`
/// naming those without).
pub fn check_sensors_read(setup: &CheckedScenario, readings: &Readings) -> Result<()> {
    let from = setup.scenario.warmup_step();
    let first = readings.step.partition_point(|&k| (k as usize) < from);
    let m = readings.m;
    let labels = crate::experiment::run::Labels::of(setup).sensors;
    let missing: Vec<&str> = (0..m)
        .filter(|&j| (first..readings.rows()).all(|r| readings.values[r * m + j].is_nan()))
        .map(|j| labels[j].as_str())
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    Err(Error::field(
        "readings",
        format!(
            "no reading of {} after the warm-up: tuning on readings scores the innovations of every sensor of the scenario, so each needs readings (or remove it from the scenario's sensors)",
            missing.join(", ")
        ),
    ))
}
