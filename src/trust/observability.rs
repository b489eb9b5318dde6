//! Observability before a run (docs/ALGORITHMS.md, "Observability"): the
//! error-state system of the errorEKF linearized along the model's own
//! motion over the first [`WINDOW_SECONDS`], its Gramian normalized by the
//! sensors' noise and the filter's prior, and a verdict per DOF and
//! quantity, per method family (with force states, force-free).

use super::gramian::{Gramian, GramianSummary};
use crate::error::{Error, Result};
use crate::experiment::simulation::Setup;
use crate::filter::ErrorStateModel;
use crate::model::observed::LinkageModel;
use crate::model::sensors::sensor_label;
use nalgebra::DMatrix;
use serde::Serialize;

/// The window the Gramian is taken over (s, or the run when shorter).
pub const WINDOW_SECONDS: f64 = 2.0;
/// A state is observed when the window leaves at most this fraction of its
/// prior variance (it removes at least nine tenths).
pub const OBSERVED_RATIO: f64 = 0.1;
/// A state is not observed when the window leaves more than this fraction
/// of its prior variance (it removes less than a tenth).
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
    /// Posterior over prior variance after the window.
    pub variance_ratio: f64,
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

/// The observability of a set-up's sensors on its model with errors.
pub fn observability(setup: &Setup) -> Result<Observability> {
    let sc = &setup.scenario;
    let (l, sensors, dt) = (&setup.model, &setup.model_sensors, sc.dt);
    let (g, m) = (l.g(), sensors.len());
    let steps = ((WINDOW_SECONDS / dt).round() as usize).clamp(1, setup.steps.max(1));
    let initial = Setup::initial_state(l, "observability")?;
    let mut model = LinkageModel::new(l.clone(), sensors.clone(), initial, dt);
    let (mut full, mut free) = (Gramian::new(3 * g, m), Gramian::new(2 * g, m));
    let (mut f, mut h) = (DMatrix::zeros(3 * g, 3 * g), DMatrix::zeros(m, 3 * g));
    let (mut x, mut expected) = (vec![0.0; 3 * g], vec![0.0; m]);
    let (mut f_free, mut h_free) = (DMatrix::zeros(2 * g, 2 * g), DMatrix::zeros(m, 2 * g));
    let mut readings = 0;
    let std = sensors.stds.clone();
    let prior = sc.filter.initial_covariance;
    for k in 1..=steps {
        let at = |cause: String| Error::numerical("observability", k as f64 * dt, cause);
        model.predict(&mut x, &mut f).map_err(at)?;
        full.propagate(&f);
        f_free.copy_from(&f.view((0, 0), (2 * g, 2 * g)));
        free.propagate(&f_free);
        if k % sc.sample_every.max(1) == 0 {
            model.observe(&mut expected, &mut h).map_err(at)?;
            full.observe(&h, &std);
            force_free_h(&f, &h, g, dt, &mut h_free);
            free.observe(&h_free, &std);
            readings += 1;
        }
        model.skip_correction(&x).map_err(at)?;
    }
    let labels: Vec<String> = sensors.specs.iter().map(sensor_label).collect();
    let dofs: Vec<String> = l.dofs.iter().map(|d| l.bars[d.bar].name.clone()).collect();
    let family = |family: Family, gram: &Gramian, states: usize| {
        let methods = sc
            .methods
            .iter()
            .filter(|m| m.spec().estimates_force == (family == Family::ForceStates))
            .map(|m| m.name().to_string())
            .collect();
        let summary = gram.summary(&vec![prior; states]);
        verdicts(family, methods, &summary, &dofs, &labels)
    };
    Ok(Observability {
        window: steps as f64 * dt,
        readings,
        families: vec![
            family(Family::ForceStates, &full, 3 * g),
            family(Family::ForceFree, &free, 2 * g),
        ],
    })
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

fn verdicts(
    family: Family,
    methods: Vec<String>,
    s: &GramianSummary,
    dofs: &[String],
    sensors: &[String],
) -> FamilyObservability {
    let g = dofs.len();
    let ratios = &s.variance_ratio;
    let state = |i: usize| StateVerdict {
        verdict: Verdict::of(ratios[i]),
        variance_ratio: ratios[i],
    };
    let dofs = dofs
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let mut indices = vec![("position", k), ("velocity", g + k)];
            if family == Family::ForceStates {
                indices.push(("force", 2 * g + k));
            }
            let reason = reason(name, &indices, s, sensors);
            DofVerdict {
                dof: name.clone(),
                position: state(k),
                velocity: state(g + k),
                force: (family == Family::ForceStates).then(|| state(2 * g + k)),
                reason,
            }
        })
        .collect();
    FamilyObservability {
        family,
        methods,
        states: s.variance_ratio.len(),
        rank: s.rank,
        condition: s.condition,
        dofs,
    }
}

/// One line on a DOF whose states are not all observed: which, by how
/// much, and the sensors whose readings depend on them.
fn reason(
    dof: &str,
    indices: &[(&str, usize)],
    s: &GramianSummary,
    sensors: &[String],
) -> Option<String> {
    let ratios = &s.variance_ratio;
    let short: Vec<(&str, usize)> = indices
        .iter()
        .copied()
        .filter(|&(_, i)| Verdict::of(ratios[i]) != Verdict::Observed)
        .collect();
    if short.is_empty() {
        return None;
    }
    let what: Vec<String> = short
        .iter()
        .map(|&(q, i)| {
            let r = ratios[i];
            format!(
                "{q} {} ({:.0} % of its prior variance left)",
                Verdict::of(r).text(),
                100.0 * r
            )
        })
        .collect();
    let reading: Vec<&str> = (0..sensors.len())
        .filter(|&j| {
            short
                .iter()
                .any(|&(_, i)| s.sensor_information[(j, i)] >= SENSITIVE_INFORMATION)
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
        format!(
            "only {} depend{} on it, too little or only together with other states",
            reading.join(", "),
            if reading.len() == 1 { "s" } else { "" }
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
