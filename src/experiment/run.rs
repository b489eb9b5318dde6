//! Running a checked scenario: the three simulations, every requested
//! observer on the same readings, and the evaluation of paper Section 3
//! (its loop in [`crate::experiment::statistics`]).

use crate::error::{Error, Result};
use crate::experiment::assembly::initial_state;
use crate::experiment::checked::CheckedScenario;
use crate::experiment::scenario::Scenario;
use crate::experiment::simulation::{readings, reference_force, simulate, Trajectory};
use crate::filter::augmented::AugmentedShaping;
use crate::filter::Shaping;
use crate::filter::UnscentedParameters;
use crate::model::linkage::MotionState;
use crate::model::sensors::sensor_label;
use crate::observers::methods::ShapingAddOn;
use crate::observers::{ErrorStateOptions, OptionsKind, OwnOptions};
use crate::observers::{Method, ObserverOptions};
use crate::observers::{Observer, ObserverInput};

pub use super::checked::MAX_HISTORY_POINTS;
#[cfg(not(target_arch = "wasm32"))]
pub use super::monitor::NativeClock;
pub use super::monitor::{Monitor, Scaled};
pub use super::result::{
    ConstraintResidualSummary, History, Labels, MethodFailure, MethodHistory, MethodSummary,
    Motion, Periodogram, Rmse, RunResult, SmoothedHistory, SmoothedSummary, Whiteness,
};
pub use super::statistics::{observe, Observations, MAX_PERIODOGRAM_POINTS};

/// The observer configuration of `method` in `setup`: the scenario's
/// `filter` fields its row's `options` asks for, a per-method value
/// (`filter.plantNoise.<method>`) before the scenario's number before the
/// tuned default (`experiment/scenario/per_method.rs`).
pub fn observer_options(setup: &CheckedScenario, method: Method) -> ObserverOptions {
    let f = &setup.scenario.filter;
    let spec = method.spec();
    let own = match spec.options {
        OptionsKind::None => OwnOptions::None,
        OptionsKind::ErrorState => OwnOptions::ErrorState(ErrorStateOptions {
            adaptation: method.adapts().then_some(f.ml_window),
            shaping: (spec.shaping == ShapingAddOn::Weights).then_some(Shaping {
                window: f.sh_window,
                initial_psi: f.initial_psi,
                threshold: f.sh_threshold,
                rule: f.shaping_rule,
                dt: setup.scenario.dt,
                frozen: false,
            }),
            augmented: (spec.shaping == ShapingAddOn::Augmented).then(|| AugmentedShaping {
                window: f.sh_aug_window,
                initial_weight: f.sh_aug_initial_weight,
                noise: setup.sh_aug_noise_of(method),
                initial_noise_covariance: f.sh_aug_initial_covariance,
            }),
        }),
        OptionsKind::Unscented => OwnOptions::Unscented(UnscentedParameters {
            alpha: f.ukf_alpha,
            beta: f.ukf_beta,
            kappa: f.ukf_kappa,
        }),
        OptionsKind::ReadingTimes => OwnOptions::ReadingTimes(setup.reading_times_of(method)),
    };
    ObserverOptions {
        plant_noise: setup.plant_noise_of(method),
        initial_covariance: f.initial_covariance,
        own,
    }
}

/// The first two simulations and the readings, shared by every method.
#[derive(Debug, Clone)]
pub struct ThreeSimulations {
    pub setup: CheckedScenario,
    pub truth: Trajectory,
    /// Empty when the run skips it ([`OpenLoop::Skip`]).
    pub model: Trajectory,
    /// readings x m, row-major (see [`readings`]).
    pub readings: Vec<f64>,
    /// (steps + 1) x g.
    pub reference_force: Vec<f64>,
    pub model_initial: MotionState,
}

/// Whether a run simulates the model with errors on its own (open loop).
/// Its trajectory is only shown (`history.model`, the page's "model"
/// curves): runs that keep no history skip it (the paper study, the page's
/// second worker of a split run); the methods' results are the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpenLoop {
    Simulate,
    /// `ThreeSimulations::model` is left empty.
    Skip,
}

impl ThreeSimulations {
    /// Simulates the ground truth and (unless skipped) the model, draws the
    /// readings and computes the reference force. `stride`: recording
    /// stride of the positions of all coordinates.
    pub fn new(
        setup: CheckedScenario,
        stride: usize,
        open_loop: OpenLoop,
        monitor: &mut dyn Monitor,
    ) -> Result<Self> {
        let sc = &setup.scenario;
        let (dt, steps) = (sc.dt, setup.steps);
        let onset = sc.model_errors.onset.as_ref();
        let total = steps as f64;
        let truth = simulate(
            &setup.truth,
            dt,
            steps,
            stride,
            onset,
            "ground truth",
            &mut |k| monitor.progress(0.1 * k as f64 / total, "ground truth"),
        )?;
        let model = match open_loop {
            OpenLoop::Simulate => simulate(
                &setup.model,
                dt,
                steps,
                stride,
                None,
                "model with errors",
                &mut |k| monitor.progress(0.1 + 0.1 * k as f64 / total, "model with errors"),
            )?,
            OpenLoop::Skip => Trajectory::empty(&setup.model, stride),
        };
        let readings = readings(
            &setup.truth,
            &truth,
            &setup.truth_sensors,
            dt,
            sc.sample_every,
            sc.seed,
        )?;
        let reference_force = reference_force(&setup.model, &truth, dt)?;
        let model_initial = initial_state(&setup.model, "observer")?;
        Ok(Self {
            setup,
            truth,
            model,
            readings,
            reference_force,
            model_initial,
        })
    }

    /// A fresh observer of `method` at time 0.
    pub fn observer(&self, method: Method) -> Result<Observer> {
        self.observer_with(method, observer_options(&self.setup, method))
    }

    /// A fresh observer of `method` with explicit options at time 0.
    pub fn observer_with(&self, method: Method, options: ObserverOptions) -> Result<Observer> {
        new_observer(&self.setup, method, &self.model_initial, &options)
    }

    /// The reading at step `k` (1-based), if one is taken then.
    pub fn reading(&self, k: usize) -> Option<&[f64]> {
        let every = self.setup.scenario.sample_every;
        let m = self.setup.truth_sensors.len();
        if k == 0 || k % every != 0 {
            return None;
        }
        let i = k / every - 1;
        self.readings.get(i * m..(i + 1) * m)
    }
}

/// Each method's observer time relative to errorEKF's, when errorEKF is
/// among `timed` (method, observer seconds) and took a measurable time
/// (the page merges runs split over workers with it, through the wasm API).
pub fn cost_ratios(timed: &[(Method, f64)]) -> Vec<Option<f64>> {
    let reference = timed
        .iter()
        .find(|(m, _)| *m == Method::ERROR_EKF)
        .map(|&(_, t)| t)
        .filter(|&t| t > 0.0);
    timed
        .iter()
        .map(|&(_, t)| reference.map(|r| t / r))
        .collect()
}

/// A fresh observer of `method` on the model with errors of `setup`, from
/// `initial` at time 0.
pub fn new_observer(
    setup: &CheckedScenario,
    method: Method,
    initial: &MotionState,
    options: &ObserverOptions,
) -> Result<Observer> {
    Observer::new(
        method,
        &ObserverInput {
            linkage: &setup.model,
            sensors: &setup.model_sensors,
            initial,
            dt: setup.scenario.dt,
            options,
        },
    )
}

impl Observations for ThreeSimulations {
    fn reading(&self, k: usize) -> Option<&[f64]> {
        ThreeSimulations::reading(self, k)
    }

    fn truth(&self, k: usize, quantity: usize, dof: usize) -> f64 {
        let g = self.truth.g;
        let series = match quantity {
            0 => &self.truth.z,
            1 => &self.truth.zd,
            2 => &self.truth.zdd,
            _ => &self.reference_force,
        };
        series[k * g + dof]
    }

    fn readings_from(&self, from: usize) -> usize {
        (self.setup.steps + 1).saturating_sub(from) / self.setup.scenario.sample_every + 1
    }
}

fn stride_for(steps: usize, max_points: usize) -> usize {
    (steps + 1).div_ceil(max_points.max(2)).max(1)
}

fn columns(data: &[f64], width: usize, stride: usize) -> Vec<Vec<f64>> {
    (0..width)
        .map(|c| {
            data.chunks_exact(width)
                .step_by(stride)
                .map(|row| row[c])
                .collect()
        })
        .collect()
}

/// The recorded series of a simulated trajectory (`force`: the reference
/// force, for the truth).
pub fn trajectory_motion(t: &Trajectory, force: Option<&[f64]>) -> Motion {
    let (g, s) = (t.g, t.stride);
    Motion {
        position: columns(&t.z, g, s),
        velocity: columns(&t.zd, g, s),
        acceleration: columns(&t.zdd, g, s),
        force: force.map_or_else(Vec::new, |f| columns(f, g, s)),
        coordinates: columns(&t.q, t.n, 1),
    }
}

/// Runs `scenario`: its check, the three simulations, every method, the
/// evaluation. Histories keep at most `max_points` samples per series.
pub fn run(scenario: &Scenario, max_points: usize, monitor: &mut dyn Monitor) -> Result<RunResult> {
    run_with(scenario, max_points, OpenLoop::Simulate, monitor)
}

/// [`run`], the model's open-loop simulation as asked (skipped: the
/// history's `model` series are empty; everything else is the same).
pub fn run_with(
    scenario: &Scenario,
    max_points: usize,
    open_loop: OpenLoop,
    monitor: &mut dyn Monitor,
) -> Result<RunResult> {
    let setup = CheckedScenario::with_history(scenario, max_points)?;
    run_checked(setup, max_points, open_loop, monitor)
}

/// [`run_with`] on a scenario checked already: only the memory of
/// `max_points` samples per history series is checked again (the check
/// may have been for another size).
pub fn run_checked(
    setup: CheckedScenario,
    max_points: usize,
    open_loop: OpenLoop,
    monitor: &mut dyn Monitor,
) -> Result<RunResult> {
    setup.check_memory(max_points)?;
    let stride = stride_for(setup.steps, max_points);
    let sims = ThreeSimulations::new(setup, stride, open_loop, monitor)?;
    let sc = &sims.setup.scenario;
    let methods = sc.methods.clone();
    let mut summaries = Vec::new();
    let mut histories = Vec::new();
    let mut failures = Vec::new();
    let mut first_error = None;
    for (i, &method) in methods.iter().enumerate() {
        let base = 0.2 + 0.8 * i as f64 / methods.len() as f64;
        let span = 0.8 / methods.len() as f64;
        match run_method(&sims, method, stride, monitor, (base, span)) {
            Ok((summary, history)) => {
                summaries.push(summary);
                histories.push(history);
            }
            // A method that diverges fails alone: the others' results are
            // kept (a run where every method fails is that error).
            Err(e @ Error::Numerical { .. }) => {
                if let Error::Numerical { time, cause, .. } = &e {
                    failures.push(MethodFailure {
                        method,
                        time: *time,
                        reason: cause.clone(),
                    });
                }
                first_error.get_or_insert(e);
            }
            Err(e) => return Err(e),
        }
    }
    if summaries.is_empty() {
        if let Some(e) = first_error {
            return Err(e);
        }
    }
    set_cost_ratios(&mut summaries);
    let setup = &sims.setup;
    Ok(RunResult {
        scenario: sc.clone(),
        labels: Labels::of(setup),
        methods: summaries,
        failures,
        sensors: setup.truth_sensors.specs.clone(),
        history: History {
            stride,
            time: recorded_times(setup, stride),
            truth: trajectory_motion(&sims.truth, Some(&sims.reference_force)),
            model: trajectory_motion(&sims.model, None),
            methods: histories,
        },
    })
}

/// Sets each method's [`cost_ratios`].
pub fn set_cost_ratios(summaries: &mut [MethodSummary]) {
    let timed: Vec<_> = summaries
        .iter()
        .map(|s| (s.method, s.observer_seconds))
        .collect();
    for (s, ratio) in summaries.iter_mut().zip(cost_ratios(&timed)) {
        s.cost_ratio = ratio;
    }
}

/// The times of the steps recorded every `stride` steps.
pub fn recorded_times(setup: &CheckedScenario, stride: usize) -> Vec<f64> {
    (0..=setup.steps)
        .step_by(stride)
        .map(|k| k as f64 * setup.scenario.dt)
        .collect()
}

/// The stride that keeps at most `max_points` samples of `steps + 1`.
pub fn history_stride(steps: usize, max_points: usize) -> usize {
    stride_for(steps, max_points)
}

impl Labels {
    /// The labels of a checked scenario: the DOF bars, the sensors and the
    /// coordinates of the real mechanism (here, so that the result types
    /// import nothing of the run).
    pub fn of(setup: &CheckedScenario) -> Self {
        let t = &setup.truth;
        let specs = &setup.truth_sensors.specs;
        Labels {
            dofs: t.dofs.iter().map(|d| d.name.clone()).collect(),
            dof_kinds: t.dofs.iter().map(|d| d.kind.name().to_string()).collect(),
            sensors: specs.iter().map(sensor_label).collect(),
            sensor_units: specs.iter().map(|s| s.unit_on(t).to_string()).collect(),
            coordinates: t.coordinate_labels(),
        }
    }
}

/// One method over the whole run, recording every `stride` steps; its
/// progress is reported as `start + span * fraction`.
pub fn run_method(
    sims: &ThreeSimulations,
    method: Method,
    stride: usize,
    monitor: &mut dyn Monitor,
    range: (f64, f64),
) -> Result<(MethodSummary, MethodHistory)> {
    let options = observer_options(&sims.setup, method);
    run_observer(sims, method, options, stride, monitor, range)
}

/// [`run_method`] with explicit observer options (the window study varies
/// them); `method` names the run in the summary and in errors.
pub fn run_observer(
    sims: &ThreeSimulations,
    method: Method,
    options: ObserverOptions,
    stride: usize,
    monitor: &mut dyn Monitor,
    range: (f64, f64),
) -> Result<(MethodSummary, MethodHistory)> {
    let observer = sims.observer_with(method, options)?;
    observe(sims, &sims.setup, observer, method, stride, monitor, range)
}
