//! The three-simulation method (paper Section 2, docs/ALGORITHMS.md, "The three-simulation method"):
//! the ground truth, the model with errors, and seeded noisy readings of
//! the ground truth, on a checked scenario
//! ([`crate::experiment::checked`]). The third simulation, the observer,
//! runs in [`crate::experiment::run`].

use crate::error::{Error, Result};
use crate::experiment::assembly::{assemble_from_guess, initial_state};
use crate::experiment::scenario::{Mechanism, Onset};
use crate::model::linkage::{Dynamics, Linkage, MotionState};
use crate::model::sensors::{SensorKind, SensorSet};
use crate::observers::cekf::ReadingTimes;
use crate::observers::{tuned, Method};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The checked scenario under the name the simulations' callers have
/// always used (the tests, the library's users).
pub use crate::experiment::checked::{CheckedScenario as Setup, MAX_HISTORY_POINTS, MAX_RUN_BYTES};

impl Setup {
    /// The plant noise `method` runs with: `filter.plantNoise.<method>` or
    /// its number when given; else the preset's value for the method's
    /// family (the errorEKF family's hand-tuned variance, or the
    /// force-free filters' intensity chosen by `mbkf tune`,
    /// `observers/tuned.rs`; `Scenario::plant_noise_for`).
    pub fn plant_noise_of(&self, method: Method) -> f64 {
        self.scenario
            .plant_noise_for(method)
            .unwrap_or(self.plant_noise)
    }

    /// The reading intensity of CEKF and CEKF_TR per sensor kind:
    /// `filter.readingTime.<method>` or its number for every kind when
    /// given; else the preset's choice for the method and kind (`mbkf tune
    /// --reading-time`, `observers/tuned.rs`), the kind's row of the sensor
    /// catalogue (the literature's 1 s) where it has none.
    pub fn reading_times_of(&self, method: Method) -> ReadingTimes {
        let sc = &self.scenario;
        if let Some(tau) = sc.reading_time_for(method) {
            return ReadingTimes::all(tau);
        }
        let tuned = |kind: SensorKind| match &sc.mechanism {
            Mechanism::Preset(name) => tuned::reading_time(name, method, kind),
            Mechanism::Custom(_) => None,
        };
        ReadingTimes::from_fn(|kind| tuned(kind).unwrap_or(kind.row().reading_time))
    }

    /// The consistent initial state of `l` ([`initial_state`]).
    pub fn initial_state(l: &Linkage, context: &str) -> Result<MotionState> {
        initial_state(l, context)
    }
}

/// A simulated trajectory: the DOFs at every step, the positions of all
/// coordinates every `stride` steps (for drawing).
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    pub g: usize,
    pub n: usize,
    pub stride: usize,
    /// (steps + 1) x g, row-major by step.
    pub z: Vec<f64>,
    pub zd: Vec<f64>,
    pub zdd: Vec<f64>,
    /// ceil((steps + 1) / stride) x n.
    pub q: Vec<f64>,
    /// Mechanical energy at the recorded steps (J).
    pub energy: Vec<f64>,
}

impl Trajectory {
    /// A trajectory of `l` with no samples (a simulation not run).
    pub fn empty(l: &Linkage, stride: usize) -> Self {
        Self {
            g: l.g(),
            n: l.n(),
            stride,
            ..Self::default()
        }
    }

    fn with_capacity(l: &Linkage, steps: usize, stride: usize) -> Self {
        let (g, n) = (l.g(), l.n());
        let rec = steps / stride + 1;
        Self {
            g,
            n,
            stride,
            z: Vec::with_capacity((steps + 1) * g),
            zd: Vec::with_capacity((steps + 1) * g),
            zdd: Vec::with_capacity((steps + 1) * g),
            q: Vec::with_capacity(rec * n),
            energy: Vec::with_capacity(rec),
        }
    }

    fn record(&mut self, l: &Linkage, step: usize, s: &MotionState) {
        let nd = l.n_dependent();
        self.z.extend_from_slice(&s.q[nd..]);
        self.zd.extend_from_slice(&s.qd[nd..]);
        self.zdd.extend_from_slice(&s.qdd[nd..]);
        if step % self.stride == 0 {
            self.q.extend_from_slice(&s.q);
            self.energy.push(l.energy(&s.q, &s.qd));
        }
    }

    /// Number of steps + 1.
    pub fn len(&self) -> usize {
        self.z.len() / self.g.max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.z.is_empty()
    }
}

/// Integrates `l` from its initial state for `steps` steps of `dt`,
/// switching on `onset` (in the real mechanism) when its time comes.
/// `progress(step)` returning false cancels.
pub fn simulate(
    l: &Linkage,
    dt: f64,
    steps: usize,
    stride: usize,
    onset: Option<&Onset>,
    context: &str,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<Trajectory> {
    let mut l = l.clone();
    let mut s = initial_state(&l, context)?;
    let mut next = s.clone();
    let mut dy = Dynamics::new(&l);
    let external = vec![0.0; l.g()];
    let mut out = Trajectory::with_capacity(&l, steps, stride.max(1));
    out.record(&l, 0, &s);
    let mut switched = false;
    for k in 1..=steps {
        let t0 = (k - 1) as f64 * dt;
        if let Some(o) = onset {
            if !switched && t0 >= o.time - 1e-12 {
                for dof in &mut l.dofs {
                    dof.damping += o.damping;
                    dof.torque += o.torque;
                }
                switched = true;
            }
        }
        dy.step(&l, &s, &external, dt, &mut next)
            .map_err(|cause| Error::numerical(context, k as f64 * dt, cause))?;
        std::mem::swap(&mut s, &mut next);
        out.record(&l, k, &s);
        if k % 2000 == 0 && !progress(k) {
            return Err(Error::Cancelled);
        }
    }
    Ok(out)
}

/// Standard normal samples by Box-Muller from a seeded ChaCha8 stream,
/// with `libm`'s log/sqrt/cos so that every platform (native and
/// WebAssembly) draws the same numbers.
pub struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    pub fn new(seed: u32) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(u64::from(seed)),
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        // (0, 1]: 53 random bits, never 0 so the log is finite.
        ((self.rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    pub fn sample(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = libm::sqrt(-2.0 * libm::log(u1));
        let a = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * libm::sin(a));
        r * libm::cos(a)
    }
}

/// The readings of `sensors` on trajectory `truth` at every
/// `sample_every`-th step (steps sample_every, 2 sample_every, ...):
/// `h(q, qd, qdd)` plus Gaussian noise of each sensor's std. Returns
/// `readings x m` values, row-major.
pub fn readings(
    truth_linkage: &Linkage,
    truth: &Trajectory,
    sensors: &SensorSet,
    dt: f64,
    sample_every: usize,
    seed: u32,
) -> Result<Vec<f64>> {
    let l = truth_linkage;
    let (g, nd, m) = (l.g(), l.n_dependent(), sensors.len());
    let steps = truth.len() - 1;
    let mut out = Vec::with_capacity(steps / sample_every * m);
    let mut noise = Gaussian::new(seed);
    let mut dy = Dynamics::new(l);
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    let mut h = vec![0.0; m];
    for k in (sample_every..=steps).step_by(sample_every) {
        // Rebuild the full state from the DOFs (the trajectory keeps z only),
        // from the last reading's positions.
        let fail = |c: String| Error::numerical("readings", k as f64 * dt, c);
        if k == sample_every {
            s.q[nd..].copy_from_slice(&truth.z[k * g..(k + 1) * g]);
            assemble_from_guess(l, &mut dy.kin, &mut s.q).map_err(fail)?;
        } else {
            dy.move_dofs(l, &truth.z[k * g..(k + 1) * g], &mut s.q);
            dy.kin.assemble(l, &mut s.q).map_err(fail)?;
        }
        let zd = &truth.zd[k * g..(k + 1) * g];
        dy.kinematics_at(l, zd, &mut s).map_err(fail)?;
        let zdd = &truth.zdd[k * g..(k + 1) * g];
        for i in 0..l.n() {
            for j in 0..g {
                s.qdd[i] += dy.r[(i, j)] * zdd[j];
            }
        }
        if let Some((i, off)) = sensors.near_branch_cut(&s) {
            return Err(fail(format!(
                "sensors[{i}]: the inclinometer's bar turned {off:.3} rad from its initial angle, \
                 within {} rad of the reading's branch cut at +-pi (put it on a DOF's bar, \
                 whose angle it follows through any turn)",
                crate::model::sensors::BRANCH_MARGIN
            )));
        }
        sensors.measure(&s, &mut h);
        for (i, v) in h.iter().enumerate() {
            out.push(v + sensors.stds[i] * noise.sample());
        }
    }
    Ok(out)
}

/// The force at the DOFs the model needs to follow the ground truth:
/// `dQ_ref = Mbar_model(q) zdd_gt - Qbar_model(q, qd)` at the truth's
/// independent coordinates (docs/ALGORITHMS.md, "Evaluation"), per step (steps+1 x g).
pub fn reference_force(model: &Linkage, truth: &Trajectory, dt: f64) -> Result<Vec<f64>> {
    let l = model;
    let (g, nd) = (l.g(), l.n_dependent());
    let mut dy = Dynamics::new(l);
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    let zero = vec![0.0; g];
    let mut qbar = vec![0.0; g];
    let mut out = Vec::with_capacity(truth.z.len());
    for k in 0..truth.len() {
        let fail = |c: String| Error::numerical("reference force", k as f64 * dt, c);
        if k == 0 {
            s.q[nd..].copy_from_slice(&truth.z[k * g..(k + 1) * g]);
            assemble_from_guess(l, &mut dy.kin, &mut s.q).map_err(fail)?;
        } else {
            dy.move_dofs(l, &truth.z[k * g..(k + 1) * g], &mut s.q);
            dy.kin.assemble(l, &mut s.q).map_err(fail)?;
        }
        let zd = &truth.zd[k * g..(k + 1) * g];
        dy.kinematics_at(l, zd, &mut s).map_err(fail)?;
        let zdd = &truth.zdd[k * g..(k + 1) * g];
        qbar.copy_from_slice(dy.reduced_force(l, zd, &zero, &s));
        for i in 0..g {
            let mut v = -qbar[i];
            for j in 0..g {
                v += dy.mbar[(i, j)] * zdd[j];
            }
            out.push(v);
        }
    }
    Ok(out)
}
