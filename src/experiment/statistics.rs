//! The statistics loop shared by simulated and recorded readings: an
//! observer over the steps of its [`Observations`], its recorded series,
//! the RMSE where the truth is known, each sensor's innovation whiteness,
//! and the smoothed estimates where the method has a smoother (paper
//! Section 3; docs/ALGORITHMS.md, "Evaluation").

use crate::error::{Error, Result};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::evaluation::{
    cumulative_periodogram, decimate_indices, lag1_autocorrelation,
};
use crate::experiment::levels::Level;
use crate::experiment::monitor::Monitor;
use crate::experiment::result::{
    Consistency, ConstraintResidualSummary, Flags, MethodHistory, MethodSummary, Motion,
    Periodogram, Rmse, SmoothedHistory, SmoothedSummary, Whiteness,
};
use crate::model::linkage::{DofKind, MotionState};
use crate::observers::{Method, Observer};
use crate::trust::consistency::{inconsistency, Accumulator, NeesWorkspace};
use crate::trust::lost_track::{lost_track, DofSeries, LostTrack};
use nalgebra::DMatrix;

/// Plotted periodograms keep at most this many frequencies.
pub const MAX_PERIODOGRAM_POINTS: usize = 2_000;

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

/// The series of an observer recorded every `stride` steps (its history),
/// preallocated: recording allocates nothing.
struct Recording {
    motion: Motion,
    innovation: Vec<Vec<f64>>,
    plant_noise: Vec<Vec<f64>>,
    psi: Vec<Vec<f64>>,
    covariance: Vec<Vec<f64>>,
    p_diag: Vec<f64>,
    nd: usize,
}

impl Recording {
    fn new(setup: &CheckedScenario, rec: usize, force: bool) -> Self {
        let (g, m, n, nd) = (
            setup.model.g(),
            setup.model_sensors.len(),
            setup.model.n(),
            setup.model.n_dependent(),
        );
        // Not `vec![v; w]`: clones of `v` would not keep its capacity.
        let series = |w: usize| series_of(rec, w);
        Self {
            motion: recording_motion(rec, g, force, n),
            innovation: series(m),
            plant_noise: series(g),
            psi: series(3 * g),
            covariance: series(3 * g),
            p_diag: vec![0.0; 3 * g],
            nd,
        }
    }

    /// The observer's state after step `k` (`reading`: that step's).
    fn record(&mut self, obs: &Observer, k: usize, reading: Option<&[f64]>) {
        let s = obs.state();
        push_dofs(&mut self.motion, s, obs.force(), self.nd);
        for (series, v) in self.plant_noise.iter_mut().zip(obs.plant_noise()) {
            series.push(*v);
        }
        for (c, v) in self.motion.coordinates.iter_mut().zip(&s.q) {
            c.push(*v);
        }
        for (j, series) in self.innovation.iter_mut().enumerate() {
            series.push(match reading {
                Some(r) if k > 0 && !r[j].is_nan() => obs.innovation()[j],
                _ => f64::NAN,
            });
        }
        obs.covariance_diagonal(&mut self.p_diag);
        for i in 0..self.p_diag.len() {
            self.psi[i].push(obs.psi()[i]);
            self.covariance[i].push(self.p_diag[i]);
        }
    }
}

/// What the steps after the warm-up add up: the estimates' errors, each
/// sensor's innovations at its readings, the constraints' residual (SCKF:
/// max, and sums of squares per step), the NEES and NIS samples.
struct Statistics {
    errors: ErrorSums,
    evaluated: Vec<Vec<f64>>,
    residual: Option<ConstraintResidualSummary>,
    residual_steps: usize,
    nd: usize,
    /// The DOF blocks' covariance (3g x 3g) and the NEES workspace, for a
    /// method that gives that covariance.
    covariance: DMatrix<f64>,
    nees_workspace: Option<NeesWorkspace>,
    nees: Accumulator,
    nis: Accumulator,
}

impl Statistics {
    fn new<O: Observations + ?Sized>(
        data: &O,
        setup: &CheckedScenario,
        from: usize,
        obs: &Observer,
    ) -> Self {
        let g = setup.model.g();
        let mut covariance = DMatrix::zeros(3 * g, 3 * g);
        let d = obs.dof_covariance(&mut covariance);
        Self {
            errors: ErrorSums::new(g),
            evaluated: series_of(data.readings_from(from), setup.model_sensors.len()),
            residual: None,
            residual_steps: 0,
            nd: setup.model.n_dependent(),
            covariance,
            nees_workspace: (d > 0).then(|| NeesWorkspace::new(d)),
            nees: Accumulator::default(),
            nis: Accumulator::default(),
        }
    }

    /// The NEES sample of step `k`: the estimate's error on the DOF
    /// blocks against the data's truth (none where it is unknown).
    fn add_nees<O: Observations + ?Sized>(&mut self, data: &O, k: usize, obs: &Observer) {
        let Some(w) = self.nees_workspace.as_mut() else {
            return;
        };
        obs.dof_covariance(&mut self.covariance);
        let (s, nd, g) = (obs.state(), self.nd, self.errors.sq[0].len());
        for (r, e) in w.error_mut().iter_mut().enumerate() {
            let (level, dof) = (r / g, r % g);
            let estimate = [&s.q, &s.qd, &s.qdd][level][nd + dof];
            *e = estimate - data.truth(k, level, dof);
        }
        if let Some(v) = w.sample(&self.covariance) {
            self.nees.add(v, w.dimension());
        }
    }

    /// The observer after step `k` (`reading`: that step's).
    fn add<O: Observations + ?Sized>(
        &mut self,
        data: &O,
        k: usize,
        obs: &Observer,
        reading: Option<&[f64]>,
    ) {
        if let Some(c) = obs.constraint_residual() {
            let r = self.residual.get_or_insert_with(Default::default);
            r.position_max = r.position_max.max(c.position);
            r.velocity_max = r.velocity_max.max(c.velocity);
            r.position_rms += c.position_rms * c.position_rms;
            r.velocity_rms += c.velocity_rms * c.velocity_rms;
            self.residual_steps += 1;
        }
        self.errors.add(data, k, obs.state(), obs.force(), self.nd);
        self.add_nees(data, k, obs);
        if let Some(n) = obs.innovation_statistics() {
            self.nis.add(n.normalized, n.dimension);
        }
        if let Some(r) = reading {
            // A sensor's whiteness is over its own readings.
            for (j, v) in self.evaluated.iter_mut().enumerate() {
                if !r[j].is_nan() {
                    v.push(obs.innovation()[j]);
                }
            }
        }
    }

    /// The constraints' residual over the steps added: max and RMS.
    fn residual(&self) -> Option<ConstraintResidualSummary> {
        let mut residual = self.residual;
        if let Some(r) = residual.as_mut() {
            r.position_rms = (r.position_rms / self.residual_steps as f64).sqrt();
            r.velocity_rms = (r.velocity_rms / self.residual_steps as f64).sqrt();
        }
        residual
    }
}

/// Runs `obs` over `setup.steps` steps of `data`, recording every `stride`
/// steps; RMSE where `data` knows the truth (NaN for a series it never
/// knows), whiteness of each sensor's innovations at its readings.
pub fn observe<O: Observations + ?Sized>(
    data: &O,
    setup: &CheckedScenario,
    mut obs: Observer,
    method: Method,
    stride: usize,
    monitor: &mut dyn Monitor,
    range: (f64, f64),
) -> Result<(MethodSummary, MethodHistory)> {
    let sc = &setup.scenario;
    let steps = setup.steps;
    let mut recording = Recording::new(setup, steps / stride + 1, obs.force().is_some());
    let warmup_step = sc.warmup_step();
    let smooth = sc.smooth && method.smooths();
    if smooth {
        obs.keep_for_smoothing(steps, method.name())?;
    }
    let mut stats = Statistics::new(data, setup, warmup_step, &obs);
    let initial_plant_noise = obs.plant_noise()[..setup.model.g()].to_vec();
    recording.record(&obs, 0, None);
    let elapsed = step_through(
        data,
        setup,
        &mut obs,
        method,
        stride,
        monitor,
        range,
        &mut recording,
        &mut stats,
    )?;
    // Before the periodograms: the smoother's record is freed when its
    // pass ends, so the two never hold memory at once
    // (`CheckedScenario::memory_estimate`).
    let (smoothed, smoothed_history) = if smooth {
        let (summary, history) = smooth_observer(data, setup, &mut obs, method, stride, monitor)?;
        (Some(summary), Some(history))
    } else {
        (None, None)
    };
    let (innovation, periodograms) = whiteness(&stats.evaluated);
    let consistency = Consistency {
        nees: stats.nees.averaged(),
        nis: stats.nis.averaged(),
    };
    let flags = Flags {
        lost_track: first_lost_track(data, setup, &recording, stride),
        inconsistent: inconsistency(consistency.nees.as_ref(), consistency.nis.as_ref()),
    };
    let summary = MethodSummary {
        method,
        rmse: stats.errors.rmse(method),
        innovation,
        observer_seconds: elapsed,
        cost_ratio: None,
        plant_noise: initial_plant_noise,
        constraint_residual: stats.residual(),
        smoothed,
        consistency,
        flags,
    };
    let history = MethodHistory {
        method,
        motion: recording.motion,
        innovation: recording.innovation,
        plant_noise: recording.plant_noise,
        psi: recording.psi,
        covariance: recording.covariance,
        periodograms,
        smoothed: smoothed_history,
    };
    Ok((summary, history))
}

/// The earliest failure of the lost-track test over the DOFs, on the
/// recorded positions and variances against the data's truth at the
/// recorded steps (docs/ALGORITHMS.md, "Lost track").
fn first_lost_track<O: Observations + ?Sized>(
    data: &O,
    setup: &CheckedScenario,
    recording: &Recording,
    stride: usize,
) -> Option<LostTrack> {
    let steps: Vec<usize> = (0..=setup.steps).step_by(stride).collect();
    let time: Vec<f64> = steps
        .iter()
        .map(|&k| k as f64 * setup.scenario.dt)
        .collect();
    let model = &setup.model;
    let mut first: Option<LostTrack> = None;
    for (i, d) in model.dofs.iter().enumerate() {
        let dof = &d.name;
        let truth: Vec<f64> = steps.iter().map(|&k| data.truth(k, 0, i)).collect();
        let series = DofSeries {
            dof,
            angle: d.kind == DofKind::Angle,
            time: &time,
            truth: &truth,
            estimate: &recording.motion.position[i],
            variance: &recording.covariance[i],
        };
        if let Some(lost) = lost_track(&series, setup.scenario.warmup) {
            if first.as_ref().map_or(true, |f| lost.time < f.time) {
                first = Some(lost);
            }
        }
    }
    first
}

/// The steps 1..=steps of `obs` on `data` in chunks, timed (the observer's
/// seconds, returned) and reported as `start + span * fraction`.
#[allow(clippy::too_many_arguments)]
fn step_through<O: Observations + ?Sized>(
    data: &O,
    setup: &CheckedScenario,
    obs: &mut Observer,
    method: Method,
    stride: usize,
    monitor: &mut dyn Monitor,
    (start, span): (f64, f64),
    recording: &mut Recording,
    stats: &mut Statistics,
) -> Result<f64> {
    let steps = setup.steps;
    let warmup_step = setup.scenario.warmup_step();
    let mut elapsed = 0.0;
    let chunk = 500;
    let mut k = 1;
    while k <= steps {
        let end = (k + chunk - 1).min(steps);
        let t0 = monitor.now();
        for step in k..=end {
            let reading = data.reading(step);
            obs.step(reading, method.name())?;
            if step >= warmup_step {
                stats.add(data, step, obs, reading);
            }
            if step % stride == 0 {
                recording.record(obs, step, reading);
            }
        }
        elapsed += monitor.now() - t0;
        if !monitor.progress(start + span * end as f64 / steps as f64, method.name()) {
            return Err(Error::Cancelled);
        }
        k = end + 1;
    }
    Ok(elapsed)
}

/// Each sensor's innovation whiteness (lag-1 autocorrelation, the
/// cumulative periodogram's KS distance and band) and its periodogram
/// for plotting.
fn whiteness(evaluated: &[Vec<f64>]) -> (Whiteness, Vec<Option<Periodogram>>) {
    let m = evaluated.len();
    let mut lag1 = Vec::with_capacity(m);
    let mut ks = Vec::with_capacity(m);
    let mut band = Vec::with_capacity(m);
    let mut periodograms = Vec::with_capacity(m);
    for seq in evaluated {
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
    let whiteness = Whiteness {
        lag1_autocorrelation: lag1,
        ks_distance: ks,
        band,
        // The fewest of any sensor (all equal without dropouts).
        samples: evaluated.iter().map(Vec::len).min().unwrap_or(0),
    };
    (whiteness, periodograms)
}

/// Squared errors and their counts per quantity (position, velocity,
/// acceleration, force) and DOF: a series the data never knows has a count
/// of 0 and an RMSE of NaN.
/// The streaming observer keeps one per method too
/// (`readings::live`).
#[derive(Debug, Clone)]
pub(crate) struct ErrorSums {
    sq: [Vec<f64>; 4],
    counted: [Vec<usize>; 4],
}

impl ErrorSums {
    pub(crate) fn new(g: usize) -> Self {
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
        self.add_against(|quantity, i| data.truth(k, quantity, i), s, force, nd);
    }

    /// The estimate against `truth(quantity, dof)` (NaN: not known).
    pub(crate) fn add_against(
        &mut self,
        truth: impl Fn(usize, usize) -> f64,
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
                let truth = truth(quantity, i);
                if !truth.is_nan() {
                    let e = x - truth;
                    self.sq[quantity][i] += e * e;
                    self.counted[quantity][i] += 1;
                }
            }
        }
    }

    pub(crate) fn rmse(&self, method: Method) -> Rmse {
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
    setup: &CheckedScenario,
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
