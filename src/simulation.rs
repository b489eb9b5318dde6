//! The three-simulation method (paper Section 2, ALGORITHMS.md section 4):
//! the ground truth, the model with errors, and seeded noisy readings of
//! the ground truth. The third simulation, the observer, runs in
//! [`crate::run`].

use crate::error::{Error, Problems, Result};
use crate::linkage::{Dynamics, Linkage, LinkageDescription, MotionState};
use crate::scenario::{sensor_specs, ModelErrors, Onset, Scenario};
use crate::sensors::SensorSet;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A validated scenario: both linkages, both sensor sets, the step count.
#[derive(Debug, Clone)]
pub struct Setup {
    pub scenario: Scenario,
    /// The real mechanism (ground truth), including unmodelled forces.
    pub truth: Linkage,
    /// The model with errors.
    pub model: Linkage,
    /// The sensors on the ground truth (they produce the readings).
    pub truth_sensors: SensorSet,
    /// The same sensors on the model (the observer's measurement model).
    pub model_sensors: SensorSet,
    pub plant_noise: f64,
    pub steps: usize,
}

impl Setup {
    /// Validates every field of `scenario` (all problems at once) and builds
    /// both linkages and sensor sets.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        let mut p = Problems::default();
        scenario.check_ranges(&mut p);
        let description = match scenario.linkage() {
            Ok(d) => Some(d),
            Err(e) => {
                p.extend("", e);
                None
            }
        };
        let truth = description.as_ref().and_then(|d| match Linkage::new(&truth_description(d, &scenario.model_errors)) {
            Ok(l) => Some(l),
            Err(e) => {
                p.extend("mechanism", e);
                None
            }
        });
        let mut built = None;
        if let (Some(d), Some(truth)) = (&description, truth) {
            let e = &scenario.model_errors;
            for (i, b) in e.bars.iter().enumerate() {
                if truth.bar_index(&b.bar).is_none() {
                    p.push(format!("modelErrors.bars[{i}].bar"), format!("no bar named \"{}\"; bars are {}", b.bar, truth.bar_names()));
                }
            }
            let model = Linkage::new(&model_description(d, &truth, e));
            let specs = sensor_specs(&scenario.sensors, &truth);
            match (model, specs) {
                (Ok(model), Ok(specs)) => {
                    let gravity = truth.gravity;
                    match (SensorSet::new(&specs, &truth, gravity), SensorSet::new(&specs, &model, gravity)) {
                        (Ok(ts), Ok(ms)) => built = Some((truth, model, ts, ms)),
                        (Err(e), _) | (_, Err(e)) => p.extend("", e),
                    }
                }
                (m, s) => {
                    if let Err(e) = m {
                        p.extend("modelErrors", e);
                    }
                    if let Err(e) = s {
                        p.extend("", e);
                    }
                }
            }
        }
        let (truth, model, truth_sensors, model_sensors) = match built {
            Some(b) if p.is_empty() => b,
            _ => return Err(Error::Invalid(p.0)),
        };
        Ok(Self {
            plant_noise: scenario.plant_noise().expect("checked by check_ranges"),
            steps: scenario.steps(),
            scenario: scenario.clone(),
            truth,
            model,
            truth_sensors,
            model_sensors,
        })
    }

    /// The consistent initial state of `l` (position problem at its
    /// initial angles, velocity and acceleration problems).
    pub fn initial_state(l: &Linkage, context: &str) -> Result<MotionState> {
        let mut s = MotionState::zeros(l.n());
        s.q.copy_from_slice(&l.initial_guess);
        let mut dy = Dynamics::new(l);
        dy.settle(l, &l.initial_velocities, &vec![0.0; l.g()], &mut s)
            .map_err(|cause| Error::numerical(format!("{context}: assembly"), 0.0, cause))?;
        Ok(s)
    }
}

/// The real mechanism: the description plus the unmodelled forces.
fn truth_description(d: &LinkageDescription, e: &ModelErrors) -> LinkageDescription {
    let mut t = d.clone();
    for dof in &mut t.dofs {
        dof.damping += e.damping;
        dof.torque += e.torque;
    }
    t
}

/// The model with errors: gravity, initial angles and velocities, bar
/// masses and lengths (the unmodelled forces are left out).
fn model_description(d: &LinkageDescription, truth: &Linkage, e: &ModelErrors) -> LinkageDescription {
    let mut m = d.clone();
    m.gravity[1] += e.gravity;
    for (k, dof) in m.dofs.iter_mut().enumerate() {
        dof.angle = Some(truth.initial_angles[k] + e.initial_angle);
        dof.velocity += e.initial_velocity;
    }
    for b in &e.bars {
        if let Some(i) = truth.bar_index(&b.bar) {
            m.bars[i].mass *= b.mass_scale;
            m.bars[i].length = Some(truth.bars[i].length * b.length_scale);
        }
    }
    m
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
    let mut s = Setup::initial_state(&l, context)?;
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
        Self { rng: ChaCha8Rng::seed_from_u64(u64::from(seed)), spare: None }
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
        // Rebuild the full state from the DOFs (the trajectory keeps z only).
        s.q[nd..].copy_from_slice(&truth.z[k * g..(k + 1) * g]);
        let fail = |c: String| Error::numerical("readings", k as f64 * dt, c);
        dy.kin.assemble(l, &mut s.q).map_err(fail)?;
        let zd = &truth.zd[k * g..(k + 1) * g];
        dy.kinematics_at(l, zd, &mut s).map_err(fail)?;
        let zdd = &truth.zdd[k * g..(k + 1) * g];
        for i in 0..l.n() {
            for j in 0..g {
                s.qdd[i] += dy.r[(i, j)] * zdd[j];
            }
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
/// independent coordinates (ALGORITHMS.md section 9), per step (steps+1 x g).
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
        s.q[nd..].copy_from_slice(&truth.z[k * g..(k + 1) * g]);
        let fail = |c: String| Error::numerical("reference force", k as f64 * dt, c);
        dy.kin.assemble(l, &mut s.q).map_err(fail)?;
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
