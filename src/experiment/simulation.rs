//! The three-simulation method (paper Section 2, docs/ALGORITHMS.md, "The three-simulation method"):
//! the ground truth, the model with errors, and seeded noisy readings of
//! the ground truth. The third simulation, the observer, runs in
//! [`crate::experiment::run`].

use crate::error::{Error, Problems, Result};
use crate::experiment::evaluation::PERIODOGRAM_F64_PER_SAMPLE;
use crate::experiment::scenario::{sensor_specs, Mechanism, ModelErrors, Onset, Scenario};
use crate::model::linkage::{
    Dynamics, Kinematics, Linkage, LinkageDescription, MotionState, Ranged,
};
use crate::model::sensors::{SensorKind, SensorSet};
use crate::observers::cekf::ReadingTimes;
use crate::observers::{tuned, Method, OptionsKind, PlantNoiseMeaning};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Histories keep at most this many samples per series by default
/// (decimated by a whole stride); statistics always use every step.
pub const MAX_HISTORY_POINTS: usize = 40_000;

/// Largest [`Setup::memory_estimate`] of a run: 1 GiB, well inside
/// the 4 GiB of a WebAssembly page.
pub const MAX_RUN_BYTES: usize = 1 << 30;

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
    /// The augmented shaping filter's S per DOF of the model.
    pub sh_aug_noise: Vec<f64>,
    pub steps: usize,
}

impl Setup {
    /// The plant noise `method` runs with: `filter.plantNoise` when given;
    /// else the preset's value for the method's family (the errorEKF
    /// family's hand-tuned variance, or the force-free filters' intensity
    /// chosen by `mbkf tune`, `observers/tuned.rs`).
    pub fn plant_noise_of(&self, method: Method) -> f64 {
        if method.spec().plant_noise == PlantNoiseMeaning::RandomWalk {
            return self.plant_noise;
        }
        let sc = &self.scenario;
        sc.filter
            .plant_noise
            .or(match &sc.mechanism {
                Mechanism::Preset(name) => tuned::intensity(name, method),
                Mechanism::Custom(_) => None,
            })
            .unwrap_or(self.plant_noise)
    }

    /// The reading intensity of CEKF and CEKF_TR per sensor kind:
    /// `filter.readingTime` for every kind when given; else the preset's
    /// choice for the method and kind (`mbkf tune --reading-time`,
    /// `observers/tuned.rs`), the kind's row of the sensor catalogue
    /// (the literature's 1 s) where it has none.
    pub fn reading_times_of(&self, method: Method) -> ReadingTimes {
        let sc = &self.scenario;
        if let Some(tau) = sc.filter.reading_time {
            return ReadingTimes::all(tau);
        }
        let tuned = |kind: SensorKind| match &sc.mechanism {
            Mechanism::Preset(name) => tuned::reading_time(name, method, kind),
            Mechanism::Custom(_) => None,
        };
        ReadingTimes::from_fn(|kind| tuned(kind).unwrap_or(kind.row().reading_time))
    }

    /// Validates every field of `scenario` (all problems at once) and builds
    /// both linkages and sensor sets, for a run whose histories keep
    /// [`MAX_HISTORY_POINTS`] samples per series.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        Self::with_history(scenario, MAX_HISTORY_POINTS)
    }

    /// [`Setup::new`] for histories of at most `max_points` samples per
    /// series: the memory limit is checked for that size.
    pub fn with_history(scenario: &Scenario, max_points: usize) -> Result<Self> {
        let mut p = Problems::default();
        scenario.check_ranges(&mut p);
        let e = &scenario.model_errors;
        let description = match scenario.linkage() {
            Ok(d) => Some(d),
            Err(err) => {
                p.extend("", err);
                None
            }
        };
        // The user's linkage first, so that its problems name its fields;
        // then the real mechanism and the model, whose problems can only
        // come from the model errors.
        let built = description.as_ref().and_then(|d| match Linkage::new(d) {
            Ok(_) => Some(d),
            Err(err) => {
                p.extend("mechanism", err);
                None
            }
        });
        // Problems a model error causes are reported at that field while the
        // linkage is changed; what is left names the linkage.
        // Problems a model error causes are reported at that field (by
        // check_ranges, or while the linkage is changed); what is left names
        // the linkage.
        let build = |d: LinkageDescription, p: &mut Problems, whose: &str| {
            Linkage::new(&d).map_err(|err| {
                if !p.0.iter().any(|f| f.path.starts_with("modelErrors")) {
                    p.push("modelErrors", format!("the {whose} linkage: {err}"));
                }
            })
        };
        let truth = built.and_then(|d| {
            let t = truth_description(d, e, &mut p);
            build(t, &mut p, "real mechanism's").ok()
        });
        let mut built = None;
        if let (Some(d), Some(truth)) = (&description, truth) {
            for (i, b) in e.bars.iter().enumerate() {
                if truth.bar_index(&b.bar).is_none() {
                    p.push(
                        format!("modelErrors.bars[{i}].bar"),
                        truth.unknown_bar(&b.bar),
                    );
                }
            }
            let m = model_description(d, &truth, e, &mut p);
            let model = build(m, &mut p, "model's");
            let specs = sensor_specs(&scenario.sensors, &truth);
            match (model, specs) {
                (Ok(model), Ok(specs)) => {
                    let gravity = truth.gravity;
                    // Validated on the real mechanism; the model keeps every
                    // sensor where it is on the real bars.
                    match SensorSet::new(&specs, &truth, gravity) {
                        Ok(ts) => match SensorSet::on_model(&specs, &model, gravity) {
                            Ok(ms) => built = Some((truth, model, ts, ms)),
                            Err(err) => p.extend("", err),
                        },
                        Err(err) => p.extend("", err),
                    }
                }
                (_, s) => {
                    if let Err(err) = s {
                        p.extend("", err);
                    }
                }
            }
        }
        if let (Some((_, model, _, _)), Some(noise)) = (&built, &scenario.filter.sh_aug_noise) {
            if noise.len() != model.g() {
                p.push(
                    "filter.shAugNoise",
                    format!(
                        "lists {} values for {} DOF(s): one per DOF",
                        noise.len(),
                        model.g()
                    ),
                );
            }
        }
        if let Some((_, model, _, _)) = &built {
            // L + lambda = alpha^2 (L + kappa) with L = 2 g: the scaled
            // transform needs it positive (docs/ALGORITHMS.md, "UKF").
            let uses_ukf = scenario
                .methods
                .iter()
                .any(|m| m.options() == OptionsKind::Unscented);
            let f = &scenario.filter;
            let l = 2.0 * model.g() as f64;
            if uses_ukf && f.ukf_alpha > 0.0 && !(l + f.ukf_kappa > 0.0) {
                p.push(
                    "filter.ukfKappa",
                    format!(
                        "kappa = {} makes L + lambda = alpha^2 (L + kappa) <= 0 for L = {l} (2 x {} DOFs): give kappa > {}",
                        f.ukf_kappa,
                        model.g(),
                        -l
                    ),
                );
            }
        }
        let (truth, model, truth_sensors, model_sensors) = match built {
            Some(b) if p.is_empty() => b,
            _ => return Err(Error::Invalid(p.0)),
        };
        let setup = Self {
            plant_noise: scenario.plant_noise().expect("checked by check_ranges"),
            sh_aug_noise: scenario
                .sh_aug_noise(model.g())
                .expect("checked by check_ranges"),
            steps: scenario.steps(),
            scenario: scenario.clone(),
            truth,
            model,
            truth_sensors,
            model_sensors,
        };
        let bytes = setup.memory_estimate(max_points);
        if bytes > MAX_RUN_BYTES {
            return Err(Error::field(
                "duration",
                format!(
                    "the run would hold about {} MB ({} steps; {} DOF(s), {} reading(s) every {} step(s)), more than the limit of {} MB: \
                     shorten it, enlarge dt or sampleEvery, or use fewer sensors",
                    bytes >> 20,
                    setup.steps,
                    setup.truth.g(),
                    setup.truth_sensors.len(),
                    scenario.sample_every,
                    MAX_RUN_BYTES >> 20
                ),
            ));
        }
        // Both linkages must assemble at their initial angles: a field
        // error here, not a numerical failure at t = 0 (the model only
        // when the truth does, so one cause is told once).
        let mut p = Problems::default();
        let checks = [
            (&setup.truth, "mechanism", "the linkage"),
            (&setup.model, "modelErrors", "the model with errors"),
        ];
        for (l, path, what) in checks {
            if let Err(e) = Self::initial_state(l, what) {
                let cause = match e {
                    Error::Numerical { cause, .. } => cause,
                    other => other.to_string(),
                };
                p.push(
                    path,
                    format!("{what} cannot be assembled at its initial angles: {cause}"),
                );
                // The element to look at first (the page's linkage editor
                // marks it): the constraint the failed position problem
                // left farthest from closure.
                if let (true, Some(field)) = (path == "mechanism", farthest_constraint(l)) {
                    p.push(
                        format!("mechanism.{field}"),
                        "its constraint is the one farthest from closure where the assembly stopped: look here first",
                    );
                }
                break;
            }
        }
        p.into_result(setup)
    }

    /// An upper bound of the bytes a run of this set-up holds at its peak
    /// when its histories keep at most `max_points` samples per series: the
    /// two trajectories, the reference force, the readings, one method's
    /// innovations and periodogram work space, and every history
    /// (tests/memory.rs checks it against a counting allocator: within 2.5x).
    pub fn memory_estimate(&self, max_points: usize) -> usize {
        let (g, n, m) = (self.truth.g(), self.truth.n(), self.truth_sensors.len());
        let steps = self.steps;
        let readings = steps / self.scenario.sample_every.max(1);
        let stride = (steps + 1).div_ceil(max_points.max(2)).max(1);
        let recorded = steps / stride + 1;
        let methods = self.scenario.methods.len();
        let f = std::mem::size_of::<f64>();
        let trajectories = 2 * ((steps + 1) * 3 * g + recorded * (n + 1)) * f;
        let reference_force = (steps + 1) * g * f;
        // The readings, and the innovations after the warm-up with the
        // growth of their buffers (run.rs preallocates only one of them).
        let readings_and_innovations = 5 * readings * m * f;
        let periodogram = readings * PERIODOGRAM_F64_PER_SAMPLE * f;
        let histories = recorded * f * (1 + 2 * (4 * g + n) + methods * (11 * g + n + m));
        // The smoother's record is freed before the periodogram is made.
        let (record, smoothed) = self.smoothing_bytes(steps, recorded);
        trajectories
            + reference_force
            + readings_and_innovations
            + periodogram.max(record)
            + histories
            + smoothed
    }

    /// What smoothing adds to a run of `steps` steps recording `recorded`
    /// samples per series (zeros without `smooth`): the largest smoother
    /// record of its methods (one method's at a time, freed at the end of
    /// its backward pass, before that method's periodogram is made) and
    /// the smoothed histories (docs/ALGORITHMS.md, "The fixed-interval
    /// smoother").
    pub fn smoothing_bytes(&self, steps: usize, recorded: usize) -> (usize, usize) {
        if !self.scenario.smooth {
            return (0, 0);
        }
        let (g, n) = (self.model.g(), self.model.n());
        let sizes = self
            .scenario
            .methods
            .iter()
            .filter_map(|m| m.spec().smoother);
        let record = sizes
            .clone()
            .map(|size| {
                let (states, nominal) = size(n, g);
                crate::filter::SmootherRecord::bytes(states, nominal, steps)
            })
            .max()
            .unwrap_or(0);
        let histories = recorded * sizes.count() * 7 * g * std::mem::size_of::<f64>();
        (record, histories)
    }

    /// The consistent initial state of `l` (position problem at its
    /// initial angles, velocity and acceleration problems).
    pub fn initial_state(l: &Linkage, context: &str) -> Result<MotionState> {
        let mut s = MotionState::zeros(l.n());
        s.q.copy_from_slice(&l.initial_guess);
        let mut dy = Dynamics::new(l);
        assemble_from_guess(l, &mut dy.kin, &mut s.q)
            .and_then(|_| dy.accelerations(l, &l.initial_velocities, &vec![0.0; l.g()], &mut s))
            .map_err(|cause| Error::numerical(format!("{context}: assembly"), 0.0, cause))?;
        Ok(s)
    }
}

/// The description field (`bars[1]`, `bodies[0].points[2]`, `dofs[0]`)
/// of the constraint farthest from closure where the position problem from
/// the initial guess stops (a length row's `|d^2 - L^2| / 2L` is about
/// `|d - L|` in m, like the other rows). None where it assembles or the
/// iterate is not finite.
pub fn farthest_constraint(l: &Linkage) -> Option<String> {
    let mut kin = Kinematics::new(l);
    let mut q = l.initial_guess.clone();
    if assemble_from_guess(l, &mut kin, &mut q).is_ok() {
        return None;
    }
    let mut phi = vec![0.0; l.n_dependent()];
    Kinematics::constraints(l, &q, &mut phi);
    let miss = |r: usize| match l.bars.get(r) {
        Some(b) => phi[r].abs() / (2.0 * b.length),
        None => phi[r].abs(),
    };
    let row = (0..phi.len())
        .filter(|&r| miss(r).is_finite())
        .max_by(|&a, &b| miss(a).total_cmp(&miss(b)))?;
    Some(l.constraint_field(row))
}

/// The position problem from a guess (`q`, its DOF angles fixed): from `q`
/// as it is, and if that fails, once more with the moving end of every DOF
/// bar placed at its angle. A described guess can make the Jacobian
/// singular although the linkage assembles: the four-bar's crank tip at
/// (0, 2) with the DOF's y form (crank angle below 0.775 rad) gives the
/// crank and DOF rows the same direction.
pub fn assemble_from_guess(
    l: &Linkage,
    kin: &mut Kinematics,
    q: &mut [f64],
) -> Result<usize, String> {
    let guess = q.to_vec();
    kin.assemble(l, q).or_else(|_| {
        q.copy_from_slice(&guess);
        let nd = l.n_dependent();
        for (k, d) in l.dofs.iter().enumerate() {
            let theta = q[nd + k];
            q[d.tip] = d.pivot[0] + d.length * libm::cos(theta);
            q[d.tip + 1] = d.pivot[1] + d.length * libm::sin(theta);
        }
        kin.assemble(l, q)
    })
}

/// The real mechanism: the description plus the unmodelled forces.
/// Values out of range are reported at the `modelErrors` field that moved
/// them there.
fn truth_description(
    d: &LinkageDescription,
    e: &ModelErrors,
    p: &mut Problems,
) -> LinkageDescription {
    let mut t = d.clone();
    for (i, dof) in t.dofs.iter_mut().enumerate() {
        dof.damping += e.damping;
        dof.torque += e.torque;
        let whose = "real mechanism's";
        blame(
            p,
            "modelErrors.damping",
            whose,
            Ranged::Damping,
            format!("dofs[{i}].damping"),
            dof.damping,
        );
        blame(
            p,
            "modelErrors.torque",
            whose,
            Ranged::Torque,
            format!("dofs[{i}].torque"),
            dof.torque,
        );
    }
    t
}

/// Checks `value` of the description's field `field`; a problem is pushed
/// at the scenario field `path` that changed it (once per path: a value out
/// of range on its own already says it all).
fn blame(p: &mut Problems, path: &str, whose: &str, rule: Ranged, field: String, value: f64) {
    let mut q = Problems::default();
    rule.check(&mut q, field, value);
    for f in q.0 {
        if !p.0.iter().any(|x| x.path == path) {
            p.push(
                path,
                format!("makes the {whose} {} invalid: {}", f.path, f.message),
            );
        }
    }
}

/// The model with errors: gravity, initial angles and velocities, bar
/// masses and lengths (the unmodelled forces are left out).
fn model_description(
    d: &LinkageDescription,
    truth: &Linkage,
    e: &ModelErrors,
    p: &mut Problems,
) -> LinkageDescription {
    let whose = "model's";
    let mut m = d.clone();
    m.gravity[1] += e.gravity;
    blame(
        p,
        "modelErrors.gravity",
        whose,
        Ranged::Gravity,
        "gravity[1]".into(),
        m.gravity[1],
    );
    for (k, dof) in m.dofs.iter_mut().enumerate() {
        let angle = truth.initial_angles[k] + e.initial_angle;
        dof.angle = Some(angle);
        dof.velocity += e.initial_velocity;
        blame(
            p,
            "modelErrors.initialAngle",
            whose,
            Ranged::Angle,
            format!("dofs[{k}].angle"),
            angle,
        );
        blame(
            p,
            "modelErrors.initialVelocity",
            whose,
            Ranged::Velocity,
            format!("dofs[{k}].velocity"),
            dof.velocity,
        );
    }
    // Masses and inertia factors compound over the entries naming a bar or
    // body, the last length holds; a problem is the last entry's.
    let nb = d.bars.len();
    // The product of the inertiaScale entries per bar or body.
    let mut inertia_scale = vec![1.0; truth.bars.len()];
    for (j, b) in e.bars.iter().enumerate() {
        let Some(i) = truth.bar_index(&b.bar) else {
            continue;
        };
        let length = truth.bars[i].length * b.length_scale;
        let last = !e.bars[j + 1..].iter().any(|later| later.bar == b.bar);
        let (mass, field) = if i < nb {
            let bar = &mut m.bars[i];
            bar.mass *= b.mass_scale;
            bar.length = Some(length);
            if b.inertia_scale != 1.0 {
                p.push(
                    format!("modelErrors.bars[{j}].inertiaScale"),
                    format!("\"{}\" is a bar, its inertia m l^2 / 12: describe it as a body to change its inertia alone", b.bar),
                );
            }
            (bar.mass, format!("bars[{i}]"))
        } else {
            let body = &mut m.bodies[i - nb];
            body.mass *= b.mass_scale;
            body.length = Some(length);
            inertia_scale[i] *= b.inertia_scale;
            (body.mass, format!("bodies[{}]", i - nb))
        };
        if last {
            let path = |field: &str| format!("modelErrors.bars[{j}].{field}");
            let (mass_path, length_path) = (path("massScale"), path("lengthScale"));
            blame(
                p,
                &mass_path,
                whose,
                Ranged::Mass,
                format!("{field}.mass"),
                mass,
            );
            blame(
                p,
                &length_path,
                whose,
                Ranged::Length,
                format!("{field}.length"),
                length,
            );
        }
    }
    // A body keeps its shape: its centre scales with its length, and its
    // inertia with the mass, the length squared and the inertia factor
    // (left to the defaults where those come from the outline and nothing
    // but the mass and length changed).
    for (k, body) in m.bodies.iter_mut().enumerate() {
        let (t, i) = (&truth.bars[nb + k], nb + k);
        let s = body.length.map_or(1.0, |l| l / t.length);
        if let Some(c) = &mut body.centre {
            *c = [c[0] * s, c[1] * s];
        }
        if body.inertia.is_some() || inertia_scale[i] != 1.0 {
            let inertia = t.inertia * (body.mass / t.mass) * s * s * inertia_scale[i];
            body.inertia = Some(inertia);
            let j = e.bars.iter().rposition(|b| b.bar == t.name).unwrap_or(0);
            blame(
                p,
                &format!("modelErrors.bars[{j}].inertiaScale"),
                whose,
                Ranged::Inertia,
                format!("bodies[{k}].inertia"),
                inertia,
            );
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
