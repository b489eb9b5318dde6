//! Running a scenario: the three simulations, every requested observer on
//! the same readings, and the evaluation of paper Section 3.

use crate::error::{Error, Result};
use crate::experiment::evaluation::{
    cumulative_periodogram, decimate_indices, lag1_autocorrelation,
};
use crate::experiment::levels::Level;
use crate::experiment::scenario::Scenario;
use crate::experiment::simulation::{readings, reference_force, simulate, Setup, Trajectory};
use crate::filter::augmented::AugmentedShaping;
use crate::filter::Shaping;
use crate::filter::UnscentedParameters;
use crate::model::linkage::MotionState;
use crate::observers::methods::ShapingAddOn;
use crate::observers::{ErrorStateOptions, OptionsKind, OwnOptions};
use crate::observers::{Method, ObserverOptions};
use crate::observers::{Observer, ObserverInput};

#[cfg(not(target_arch = "wasm32"))]
pub use super::monitor::NativeClock;
pub use super::monitor::{Monitor, Scaled};
pub use super::result::{
    ConstraintResidualSummary, History, Labels, MethodFailure, MethodHistory, MethodSummary,
    Motion, Periodogram, Rmse, RunResult, SmoothedHistory, SmoothedSummary, Whiteness,
};
pub use super::simulation::MAX_HISTORY_POINTS;
/// Plotted periodograms keep at most this many frequencies.
pub const MAX_PERIODOGRAM_POINTS: usize = 2_000;

/// The observer configuration of `method` in `setup`: the scenario's
/// `filter` fields its row's `options` asks for.
pub fn observer_options(setup: &Setup, method: Method) -> ObserverOptions {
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
                noise: setup.sh_aug_noise.clone(),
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
    pub setup: Setup,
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
        setup: Setup,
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
        let model_initial = Setup::initial_state(&setup.model, "observer")?;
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
    setup: &Setup,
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

/// What an observer runs on, step by step: the readings and, where known,
/// the truth its estimates are compared with. The three simulations are one
/// source; recorded readings (`experiment/readings/`) are the other.
pub trait Observations {
    /// The reading at step `k` (1-based): `None` when no sensor read at
    /// that step, NaN for one sensor without a reading.
    fn reading(&self, k: usize) -> Option<&[f64]>;
    /// The true value of `quantity` (0 position, 1 velocity, 2 acceleration,
    /// 3 reference force) of DOF `dof` at step `k`; NaN when unknown.
    fn truth(&self, k: usize, quantity: usize, dof: usize) -> f64;
    /// At most how many readings of one sensor steps `from..` hold (the
    /// capacity of the innovation buffers).
    fn readings_from(&self, from: usize) -> usize;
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

/// `count` empty series, each with room for `capacity` values.
fn series_of(capacity: usize, count: usize) -> Vec<Vec<f64>> {
    (0..count).map(|_| Vec::with_capacity(capacity)).collect()
}

/// Empty series for `rec` recorded steps of `g` DOFs, a force series per
/// DOF if the method estimates it, and `coordinates` series of q.
fn recording_motion(rec: usize, g: usize, force: bool, coordinates: usize) -> Motion {
    Motion {
        position: series_of(rec, g),
        velocity: series_of(rec, g),
        acceleration: series_of(rec, g),
        // A force the method does not estimate has no series.
        force: series_of(rec, if force { g } else { 0 }),
        coordinates: series_of(rec, coordinates),
    }
}

/// Records the DOFs' position, velocity, acceleration (the last `g`
/// coordinates of `s`, after the `nd` dependent ones) and the force.
fn push_dofs(motion: &mut Motion, s: &MotionState, force: Option<&[f64]>, nd: usize) {
    for (i, series) in motion.position.iter_mut().enumerate() {
        series.push(s.q[nd + i]);
    }
    for (i, series) in motion.velocity.iter_mut().enumerate() {
        series.push(s.qd[nd + i]);
    }
    for (i, series) in motion.acceleration.iter_mut().enumerate() {
        series.push(s.qdd[nd + i]);
    }
    if let Some(f) = force {
        for (series, v) in motion.force.iter_mut().zip(f) {
            series.push(*v);
        }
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

/// Runs `scenario`: validation, the three simulations, every method, the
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
    let setup = Setup::with_history(scenario, max_points)?;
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
pub fn recorded_times(setup: &Setup, stride: usize) -> Vec<f64> {
    (0..=setup.steps)
        .step_by(stride)
        .map(|k| k as f64 * setup.scenario.dt)
        .collect()
}

/// The stride that keeps at most `max_points` samples of `steps + 1`.
pub fn history_stride(steps: usize, max_points: usize) -> usize {
    stride_for(steps, max_points)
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

/// The statistics loop shared by simulated and recorded readings: runs
/// `obs` over `setup.steps` steps of `data`, recording every `stride`
/// steps; RMSE where `data` knows the truth (NaN for a series it never
/// knows), whiteness of each sensor's innovations at its readings.
pub fn observe<O: Observations + ?Sized>(
    data: &O,
    setup: &Setup,
    mut obs: Observer,
    method: Method,
    stride: usize,
    monitor: &mut dyn Monitor,
    (start, span): (f64, f64),
) -> Result<(MethodSummary, MethodHistory)> {
    let sc = &setup.scenario;
    let (g, m, n, nd) = (
        setup.model.g(),
        setup.model_sensors.len(),
        setup.model.n(),
        setup.model.n_dependent(),
    );
    let steps = setup.steps;
    let rec = steps / stride + 1;
    // Not `vec![v; w]`: clones of `v` would not keep its capacity.
    let series = |w: usize| series_of(rec, w);
    let mut motion = recording_motion(rec, g, obs.force().is_some(), n);
    let (mut innovation, mut plant_noise, mut psi, mut covariance) =
        (series(m), series(g), series(3 * g), series(3 * g));
    let mut p_diag = vec![0.0; 3 * g];
    let warmup_step = sc.warmup_step();
    let smooth = sc.smooth && method.smooths();
    if smooth {
        obs.keep_for_smoothing(steps, method.name())?;
    }
    let mut errors = ErrorSums::new(g);
    let mut evaluated = series_of(data.readings_from(warmup_step), m);
    let mut elapsed = 0.0;
    // The constraints' residual (SCKF): max, and sums of squares per step.
    let mut residual: Option<ConstraintResidualSummary> = None;
    let mut residual_steps = 0usize;
    let mut record = |obs: &Observer, k: usize, reading: Option<&[f64]>| {
        let s = obs.state();
        push_dofs(&mut motion, s, obs.force(), nd);
        for (series, v) in plant_noise.iter_mut().zip(obs.plant_noise()) {
            series.push(*v);
        }
        for (c, v) in motion.coordinates.iter_mut().zip(&s.q) {
            c.push(*v);
        }
        for (j, series) in innovation.iter_mut().enumerate() {
            series.push(match reading {
                Some(r) if k > 0 && !r[j].is_nan() => obs.innovation()[j],
                _ => f64::NAN,
            });
        }
        obs.covariance_diagonal(&mut p_diag);
        for i in 0..3 * g {
            psi[i].push(obs.psi()[i]);
            covariance[i].push(p_diag[i]);
        }
    };
    let initial_plant_noise = obs.plant_noise()[..g].to_vec();
    record(&obs, 0, None);
    let chunk = 500;
    let mut k = 1;
    while k <= steps {
        let end = (k + chunk - 1).min(steps);
        let t0 = monitor.now();
        for step in k..=end {
            let reading = data.reading(step);
            obs.step(reading, method.name())?;
            if step >= warmup_step {
                if let Some(c) = obs.constraint_residual() {
                    let r = residual.get_or_insert_with(Default::default);
                    r.position_max = r.position_max.max(c.position);
                    r.velocity_max = r.velocity_max.max(c.velocity);
                    r.position_rms += c.position_rms * c.position_rms;
                    r.velocity_rms += c.velocity_rms * c.velocity_rms;
                    residual_steps += 1;
                }
                errors.add(data, step, obs.state(), obs.force(), nd);
                if let Some(r) = reading {
                    // A sensor's whiteness is over its own readings.
                    for (j, v) in evaluated.iter_mut().enumerate() {
                        if !r[j].is_nan() {
                            v.push(obs.innovation()[j]);
                        }
                    }
                }
            }
            if step % stride == 0 {
                record(&obs, step, reading);
            }
        }
        elapsed += monitor.now() - t0;
        if !monitor.progress(start + span * end as f64 / steps as f64, method.name()) {
            return Err(Error::Cancelled);
        }
        k = end + 1;
    }
    if let Some(r) = residual.as_mut() {
        r.position_rms = (r.position_rms / residual_steps as f64).sqrt();
        r.velocity_rms = (r.velocity_rms / residual_steps as f64).sqrt();
    }
    // Before the periodograms: the smoother's record is freed when its
    // pass ends, so the two never hold memory at once
    // (`Setup::memory_estimate`).
    let (smoothed, smoothed_history) = if smooth {
        let (summary, history) = smooth_observer(data, setup, &mut obs, method, stride, monitor)?;
        (Some(summary), Some(history))
    } else {
        (None, None)
    };
    let mut lag1 = Vec::with_capacity(m);
    let mut ks = Vec::with_capacity(m);
    let mut band = Vec::with_capacity(m);
    let mut periodograms = Vec::with_capacity(m);
    for seq in &evaluated {
        lag1.push(lag1_autocorrelation(seq));
        match cumulative_periodogram(seq) {
            Some(p) => {
                ks.push(p.ks_distance);
                band.push(p.band);
                let idx = decimate_indices(p.values.len(), MAX_PERIODOGRAM_POINTS);
                periodograms.push(Some(Periodogram {
                    frequencies: idx.iter().map(|&i| p.frequencies[i]).collect(),
                    values: idx.iter().map(|&i| p.values[i]).collect(),
                    band: p.band,
                    ks_distance: p.ks_distance,
                }));
            }
            None => {
                ks.push(f64::NAN);
                band.push(f64::NAN);
                periodograms.push(None);
            }
        }
    }
    let summary = MethodSummary {
        method,
        rmse: errors.rmse(method),
        innovation: Whiteness {
            lag1_autocorrelation: lag1,
            ks_distance: ks,
            band,
            // The fewest of any sensor (all equal without dropouts).
            samples: evaluated.iter().map(Vec::len).min().unwrap_or(0),
        },
        observer_seconds: elapsed,
        cost_ratio: None,
        plant_noise: initial_plant_noise,
        constraint_residual: residual,
        smoothed,
    };
    let history = MethodHistory {
        method,
        motion,
        innovation,
        plant_noise,
        psi,
        covariance,
        periodograms,
        smoothed: smoothed_history,
    };
    Ok((summary, history))
}

/// Squared errors and their counts per quantity (position, velocity,
/// acceleration, force) and DOF: a series the data never knows has a count
/// of 0 and an RMSE of NaN.
struct ErrorSums {
    sq: [Vec<f64>; 4],
    counted: [Vec<usize>; 4],
}

impl ErrorSums {
    fn new(g: usize) -> Self {
        Self {
            sq: std::array::from_fn(|_| vec![0.0; g]),
            counted: std::array::from_fn(|_| vec![0; g]),
        }
    }

    /// The estimate of step `k` against the data's truth.
    fn add<O: Observations + ?Sized>(
        &mut self,
        data: &O,
        k: usize,
        s: &MotionState,
        force: Option<&[f64]>,
        nd: usize,
    ) {
        for i in 0..self.sq[0].len() {
            let estimate = [
                s.q[nd + i],
                s.qd[nd + i],
                s.qdd[nd + i],
                force.map_or(f64::NAN, |f| f[i]),
            ];
            for (quantity, x) in estimate.into_iter().enumerate() {
                let truth = data.truth(k, quantity, i);
                if !truth.is_nan() {
                    let e = x - truth;
                    self.sq[quantity][i] += e * e;
                    self.counted[quantity][i] += 1;
                }
            }
        }
    }

    fn rmse(&self, method: Method) -> Rmse {
        let rms = |q: usize| -> Vec<f64> {
            self.sq[q]
                .iter()
                .zip(&self.counted[q])
                .map(|(s, &c)| {
                    if c > 0 {
                        (s / c as f64).sqrt()
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        };
        Rmse {
            position: rms(0),
            velocity: rms(1),
            acceleration: rms(2),
            force: rms(3),
            not_estimated: if method.spec().estimates_force {
                vec![]
            } else {
                vec![Level::Force]
            },
        }
    }
}

/// The backward pass of an observer that kept its record: the smoothed
/// estimates' RMSE over the filter's statistics steps and their series at
/// the recorded steps (docs/ALGORITHMS.md, "The fixed-interval smoother").
fn smooth_observer<O: Observations + ?Sized>(
    data: &O,
    setup: &Setup,
    obs: &mut Observer,
    method: Method,
    stride: usize,
    monitor: &mut dyn Monitor,
) -> Result<(SmoothedSummary, SmoothedHistory)> {
    let (g, nd) = (setup.model.g(), setup.model.n_dependent());
    let warmup_step = setup.scenario.warmup_step().max(1);
    let rec = setup.steps / stride + 1;
    let mut motion = recording_motion(rec, g, method.spec().estimates_force, 0);
    let mut covariance = series_of(rec, 3 * g);
    let mut errors = ErrorSums::new(g);
    let t0 = monitor.now();
    obs.smooth(method.name(), &mut |k, s, force, p| {
        if k >= warmup_step {
            errors.add(data, k, s, force, nd);
        }
        if k % stride == 0 {
            push_dofs(&mut motion, s, force, nd);
            for (series, v) in covariance.iter_mut().zip(p) {
                series.push(*v);
            }
        }
        Ok(())
    })?;
    let seconds = monitor.now() - t0;
    // Visited from the last step back: the series run forward in time.
    for s in [
        &mut motion.position,
        &mut motion.velocity,
        &mut motion.acceleration,
        &mut motion.force,
        &mut covariance,
    ] {
        s.iter_mut().for_each(|v| v.reverse());
    }
    Ok((
        SmoothedSummary {
            rmse: errors.rmse(method),
            seconds,
        },
        SmoothedHistory { motion, covariance },
    ))
}
