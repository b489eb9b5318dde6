//! Observability before a run (docs/ALGORITHMS.md, "Observability"): the
//! error-state system of the errorEKF linearized along the model's own
//! motion over the first [`WINDOW_SECONDS`]; per method family (with force
//! states, force-free) the covariance recursion with the family's plant
//! noise, filtered against open loop, gives the verdict per DOF and
//! quantity, and the Gramian (no plant noise) its rank and conditioning.

use super::gramian::{Gramian, GramianSummary};
use super::riccati::Riccati;
use crate::error::{Error, Result};
use crate::experiment::run::observer_options;
use crate::experiment::simulation::Setup;
use crate::filter::van_loan::van_loan;
use crate::filter::ErrorStateModel;
use crate::model::observed::LinkageModel;
use crate::model::sensors::sensor_label;
use crate::observers::Method;
use nalgebra::DMatrix;
use serde::Serialize;

/// The window the Gramian is taken over (s, or the run when shorter).
pub const WINDOW_SECONDS: f64 = 6.0;
/// A state is observed when the readings keep its variance at the window's
/// end at most this fraction of its open-loop variance (they remove at
/// least nine tenths).
pub const OBSERVED_RATIO: f64 = 0.1;
/// A state is not observed when the readings leave it more than this
/// fraction of its open-loop variance (they remove less than a tenth).
pub const NOT_OBSERVED_RATIO: f64 = 0.9;
/// A sensor depends on a state when its own information on it is at least
/// this fraction of the prior's.
pub const SENSITIVE_INFORMATION: f64 = 1e-3;

/// The verdict on one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Verdict {
    Observed,
    Weakly,
    NotObserved,
}

impl Verdict {
    fn of(ratio: f64) -> Self {
        if ratio <= OBSERVED_RATIO {
            Verdict::Observed
        } else if ratio <= NOT_OBSERVED_RATIO {
            Verdict::Weakly
        } else {
            Verdict::NotObserved
        }
    }

    pub fn text(self) -> &'static str {
        match self {
            Verdict::Observed => "observed",
            Verdict::Weakly => "weakly observed",
            Verdict::NotObserved => "not observed",
        }
    }
}

/// One quantity of one DOF.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct StateVerdict {
    pub verdict: Verdict,
    /// With the family's plant noise, the worst over the window's second
    /// half of the filtered variance over its open-loop variance (for a
    /// position, over the smaller of that and its prior): the verdict's
    /// figure.
    pub variance_ratio: f64,
    /// Posterior over prior variance of the initial error by the Gramian
    /// (no plant noise): the deterministic system's figure, for comparison.
    pub gramian_ratio: f64,
}

/// One DOF in one family.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct DofVerdict {
    pub dof: String,
    pub position: StateVerdict,
    pub velocity: StateVerdict,
    /// The force at the DOF (its acceleration state); `None` in the
    /// force-free family, which does not estimate it.
    pub force: Option<StateVerdict>,
    /// Why it is not fully observed (naming the sensors); `None` when it is.
    pub reason: Option<String>,
}

/// The methods of one family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Family {
    /// errorEKF and the other methods with force states.
    ForceStates,
    /// The methods without force states (positions and velocities).
    ForceFree,
}

impl Family {
    pub fn label(self) -> &'static str {
        match self {
            Family::ForceStates => "with force states",
            Family::ForceFree => "force-free",
        }
    }
}

/// One family's Gramian and verdicts.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FamilyObservability {
    pub family: Family,
    /// The scenario's methods in this family.
    pub methods: Vec<String>,
    /// The method whose plant noise the recursion takes (errorEKF,
    /// errorEKF_CF), and that value in its meaning (rad^2/s^4 per step of
    /// the random walk; rad^2/s^3 the white acceleration's intensity).
    pub representative: String,
    pub plant_noise: f64,
    pub states: usize,
    pub rank: usize,
    /// Of the prior-normalized Gramian (`null` in JSON when singular).
    #[serde(serialize_with = "finite_or_null")]
    pub condition: f64,
    pub dofs: Vec<DofVerdict>,
}

impl FamilyObservability {
    /// Whether every state of the family is observed.
    pub fn all_observed(&self) -> bool {
        self.dofs.iter().all(|d| d.reason.is_none())
    }
}

/// The scenario's observability.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Observability {
    /// The window's length (s) and its steps with readings.
    pub window: f64,
    pub readings: usize,
    pub families: Vec<FamilyObservability>,
}

fn finite_or_null<S: serde::Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// What one family accumulates over the window: its Gramian (rank,
/// conditioning, the sensors' shares) and its covariance recursion.
struct Accumulated {
    family: Family,
    representative: Method,
    plant_noise: f64,
    gramian: Gramian,
    riccati: Riccati,
}

impl Accumulated {
    /// The family's states start at the filter's prior `P0 = p0 I`; the
    /// plant noise is the representative's (`observer_options`): the
    /// random walk on the accelerations, or Van Loan's blocks of the white
    /// acceleration on `[z, zd]` (docs/ALGORITHMS.md, "The observer family").
    fn new(setup: &Setup, family: Family, g: usize, m: usize) -> Self {
        let representative = match family {
            Family::ForceStates => Method::ERROR_EKF,
            Family::ForceFree => Method::ErrorEkfCf,
        };
        let options = observer_options(setup, representative);
        let q = options.plant_noise;
        let (n, noise) = match family {
            Family::ForceStates => {
                let mut noise = DMatrix::zeros(3 * g, 3 * g);
                for k in 2 * g..3 * g {
                    noise[(k, k)] = q;
                }
                (3 * g, noise)
            }
            Family::ForceFree => (2 * g, van_loan(q, g, setup.scenario.dt)),
        };
        let p0 = DMatrix::identity(n, n) * options.initial_covariance;
        // An angle is judged against its prior too: one the readings leave
        // as uncertain as at the start is not tracked, however much they
        // slow its open-loop drift (docs/ALGORITHMS.md, "Observability").
        let cap = (0..n)
            .map(|i| {
                if i < g {
                    options.initial_covariance
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        Self {
            family,
            representative,
            plant_noise: q,
            gramian: Gramian::new(n, m),
            riccati: Riccati::new(p0, noise, cap),
        }
    }

    fn propagate(&mut self, f: &DMatrix<f64>) {
        self.gramian.propagate(f);
        self.riccati.propagate(f);
    }

    /// `r` is the readings' noise covariance the recursion takes; the
    /// Gramian takes the sensors' own `std`.
    fn observe(&mut self, h: &DMatrix<f64>, std: &[f64], r: &DMatrix<f64>) {
        self.gramian.observe(h, std);
        self.riccati.observe(h, r);
    }
}

/// The observability of a set-up's sensors on its model with errors.
pub fn observability(setup: &Setup) -> Result<Observability> {
    let sc = &setup.scenario;
    let (l, sensors, dt) = (&setup.model, &setup.model_sensors, sc.dt);
    let (g, m) = (l.g(), sensors.len());
    let steps = ((WINDOW_SECONDS / dt).round() as usize).clamp(1, setup.steps.max(1));
    let initial = Setup::initial_state(l, "observability")?;
    let mut model = LinkageModel::new(l.clone(), sensors.clone(), initial, dt);
    let mut full = Accumulated::new(setup, Family::ForceStates, g, m);
    let mut free = Accumulated::new(setup, Family::ForceFree, g, m);
    let (mut f, mut h) = (DMatrix::zeros(3 * g, 3 * g), DMatrix::zeros(m, 3 * g));
    let (mut x, mut expected) = (vec![0.0; 3 * g], vec![0.0; m]);
    let (mut f_free, mut h_free) = (DMatrix::zeros(2 * g, 2 * g), DMatrix::zeros(m, 2 * g));
    let mut readings = 0;
    let std = sensors.stds.clone();
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        m,
        std.iter().map(|s| s * s),
    ));
    let mut r_free = r.clone();
    let prior = sc.filter.initial_covariance;
    for k in 1..=steps {
        let at = |cause: String| Error::numerical("observability", k as f64 * dt, cause);
        model.predict(&mut x, &mut f).map_err(at)?;
        full.propagate(&f);
        f_free.copy_from(&f.view((0, 0), (2 * g, 2 * g)));
        free.propagate(&f_free);
        if k % sc.sample_every.max(1) == 0 {
            model.observe(&mut expected, &mut h).map_err(at)?;
            full.observe(&h, &std, &r);
            force_free_h(&f, &h, g, dt, &mut h_free);
            acceleration_noise(&h, &r, g, free.plant_noise / dt, &mut r_free);
            free.observe(&h_free, &std, &r_free);
            readings += 1;
        }
        model.skip_correction(&x).map_err(at)?;
        if 2 * k > steps {
            full.riccati.judge();
            free.riccati.judge();
        }
    }
    let labels: Vec<String> = sensors.specs.iter().map(sensor_label).collect();
    let dofs: Vec<String> = l.dofs.iter().map(|d| d.name.clone()).collect();
    let family = |acc: &Accumulated| {
        let methods = sc
            .methods
            .iter()
            .filter(|m| m.spec().estimates_force == (acc.family == Family::ForceStates))
            .map(|m| m.name().to_string())
            .collect();
        let states = acc.riccati.filtered().nrows();
        let summary = acc.gramian.summary(&vec![prior; states]);
        let ratios = acc.riccati.variance_ratio();
        let mut found = verdicts(acc.family, methods, &summary, ratios, &dofs, &labels);
        found.representative = acc.representative.name().to_string();
        found.plant_noise = acc.plant_noise;
        found
    };
    Ok(Observability {
        window: steps as f64 * dt,
        readings,
        families: vec![family(&full), family(&free)],
    })
}

/// The readings' noise in the force-free family: its accelerations are
/// `zdd(z, zd) + w`, `w` white of intensity `q`, so a reading of an
/// acceleration reads `w` too; over one step `w`'s mean has the variance
/// `q / dt` (`per_step`), which adds `H_a (q / dt) H_a^T` to `R` (its
/// correlation with the step's plant noise neglected). Without it an
/// accelerometer would fix an angle the force-free filters cannot.
fn acceleration_noise(
    h: &DMatrix<f64>,
    r: &DMatrix<f64>,
    g: usize,
    per_step: f64,
    out: &mut DMatrix<f64>,
) {
    let h_a = h.columns(2 * g, g);
    out.copy_from(r);
    out.gemm(per_step, &h_a, &h_a.transpose(), 1.0);
}

/// `H` of the force-free family: its accelerations are the dynamics'
/// `zdd(z, zd)`, so an acceleration column moves into the position and
/// velocity columns through `A = dzdd/dz`, `B = dzdd/dzd` (read from the
/// velocity rows of the errorEKF's `F`: `dt A` and `I + dt B`), as the
/// force-free filters' own `H` does (docs/ALGORITHMS.md, "errorEKF_CF and
/// errorEKF_EJ").
fn force_free_h(f: &DMatrix<f64>, h: &DMatrix<f64>, g: usize, dt: f64, out: &mut DMatrix<f64>) {
    for r in 0..h.nrows() {
        for c in 0..2 * g {
            let mut v = h[(r, c)];
            for k in 0..g {
                let delta = if c == g + k { 1.0 } else { 0.0 };
                let jac = (f[(g + k, c)] - delta) / dt;
                v += h[(r, 2 * g + k)] * jac;
            }
            out[(r, c)] = v;
        }
    }
}

/// The verdicts of one family: `ratios` (filtered over open loop, per
/// state) judge, the Gramian's summary `s` gives the rank, conditioning,
/// its own ratios and the sensors' shares the reasons name.
fn verdicts(
    family: Family,
    methods: Vec<String>,
    s: &GramianSummary,
    ratios: &[f64],
    dofs: &[String],
    sensors: &[String],
) -> FamilyObservability {
    let g = dofs.len();
    let state = |i: usize| StateVerdict {
        verdict: Verdict::of(ratios[i]),
        variance_ratio: ratios[i],
        gramian_ratio: s.variance_ratio[i],
    };
    let dofs = dofs
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let mut indices = vec![("position", k), ("velocity", g + k)];
            if family == Family::ForceStates {
                indices.push(("force", 2 * g + k));
            }
            let states: Vec<(&str, usize, StateVerdict)> =
                indices.iter().map(|&(q, i)| (q, i, state(i))).collect();
            DofVerdict {
                dof: name.clone(),
                position: state(k),
                velocity: state(g + k),
                force: (family == Family::ForceStates).then(|| state(2 * g + k)),
                reason: reason(name, &states, s, sensors),
            }
        })
        .collect();
    FamilyObservability {
        family,
        methods,
        representative: String::new(),
        plant_noise: 0.0,
        states: ratios.len(),
        rank: s.rank,
        condition: s.condition,
        dofs,
    }
}

/// One line on a DOF whose states are not all observed: which, by how
/// much, and the sensors whose readings depend on them; when the Gramian
/// alone would call them observed, that the plant noise is the cause.
fn reason(
    dof: &str,
    states: &[(&str, usize, StateVerdict)],
    s: &GramianSummary,
    sensors: &[String],
) -> Option<String> {
    let short: Vec<&(&str, usize, StateVerdict)> = states
        .iter()
        .filter(|(_, _, v)| v.verdict != Verdict::Observed)
        .collect();
    if short.is_empty() {
        return None;
    }
    let what: Vec<String> = short
        .iter()
        .map(|(q, _, v)| {
            format!(
                "{q} {} ({:.0} % of its open-loop or prior variance left)",
                v.verdict.text(),
                100.0 * v.variance_ratio
            )
        })
        .collect();
    let reading: Vec<&str> = (0..sensors.len())
        .filter(|&j| {
            short
                .iter()
                .any(|&&(_, i, _)| s.sensor_information[(j, i)] >= SENSITIVE_INFORMATION)
        })
        .map(|j| sensors[j].as_str())
        .collect();
    let why = if reading.is_empty() {
        format!(
            "no sensor's reading depends on it ({})",
            if sensors.is_empty() {
                "no sensors".to_string()
            } else {
                sensors.join(", ")
            }
        )
    } else {
        let deterministic = short
            .iter()
            .all(|(_, _, v)| Verdict::of(v.gramian_ratio) == Verdict::Observed);
        let how = if deterministic {
            "through the coupling with the other states: enough to fix its initial error, \
             too little to bound its drift under the plant noise"
        } else {
            "too little or only together with other states"
        };
        format!(
            "only {} depend{} on it, {how}",
            reading.join(", "),
            if reading.len() == 1 { "s" } else { "" },
        )
    };
    Some(format!("{dof}: {}; {why}", what.join(", ")))
}

impl Observability {
    /// The text the CLI prints before its tables: one line for the families
    /// of the scenario's methods, then one line per DOF not fully observed.
    pub fn text(&self) -> String {
        let shown: Vec<&FamilyObservability> = self
            .families
            .iter()
            .filter(|f| !f.methods.is_empty())
            .collect();
        let summary: Vec<String> = shown
            .iter()
            .map(|f| {
                let verdict = if f.all_observed() {
                    "every DOF observed".to_string()
                } else {
                    let short = f.dofs.iter().filter(|d| d.reason.is_some()).count();
                    format!("{short} DOF(s) not fully observed")
                };
                format!(
                    "{} rank {} of {}, {verdict}",
                    f.family.label(),
                    f.rank,
                    f.states
                )
            })
            .collect();
        let mut out = format!(
            "Observability over the first {} s ({} readings): {}\n",
            self.window,
            self.readings,
            summary.join("; ")
        );
        for f in &shown {
            for reason in f.dofs.iter().filter_map(|d| d.reason.as_ref()) {
                out.push_str(&format!("  {}: {reason}\n", f.family.label()));
            }
        }
        out
    }
}
