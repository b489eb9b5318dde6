//! Parse, don't validate: a [`Scenario`] becomes one [`CheckedScenario`]
//! (both linkages, both sensor sets, the model errors applied, the filter
//! settings, the step count, the memory of the run), every problem at once
//! with its field path. The simulations, the observers, the CLI, the wasm
//! API and the studies take that value and check nothing themselves.

use crate::error::{Error, Problems, Result};
use crate::experiment::assembly::{farthest_constraint, initial_state};
use crate::experiment::evaluation::PERIODOGRAM_F64_PER_SAMPLE;
use crate::experiment::model_errors::{model_description, truth_description};
use crate::experiment::scenario::{sensor_specs, Scenario};
use crate::model::linkage::{Linkage, LinkageDescription};
use crate::model::sensors::SensorSet;
use crate::observers::OptionsKind;

/// Histories keep at most this many samples per series by default
/// (decimated by a whole stride); statistics always use every step.
pub const MAX_HISTORY_POINTS: usize = 40_000;

/// Largest [`CheckedScenario::memory_estimate`] of a run: 1 GiB, well inside
/// the 4 GiB of a WebAssembly page.
pub const MAX_RUN_BYTES: usize = 1 << 30;

/// A checked scenario: both linkages, both sensor sets, the step count.
#[derive(Debug, Clone)]
pub struct CheckedScenario {
    pub scenario: Scenario,
    /// The real mechanism (ground truth), including unmodelled forces.
    pub truth: Linkage,
    /// The model with errors.
    pub model: Linkage,
    /// The sensors on the ground truth (they produce the readings).
    pub truth_sensors: SensorSet,
    /// The same sensors on the model (the observer's measurement model).
    pub model_sensors: SensorSet,
    /// The errorEKF family's plant noise in force (`Scenario::plant_noise`):
    /// the value of a method the scenario gives none of its own
    /// (`plant_noise_of`).
    pub plant_noise: f64,
    pub steps: usize,
}

/// Both linkages with their sensors, built from a scenario's description
/// and model errors.
struct Linkages {
    truth: Linkage,
    model: Linkage,
    truth_sensors: SensorSet,
    model_sensors: SensorSet,
}

/// The user's linkage, the real mechanism and the model, and the sensors
/// on both; None where a problem stops it (pushed to `p`).
fn build_linkages(scenario: &Scenario, p: &mut Problems) -> Option<Linkages> {
    let e = &scenario.model_errors;
    let description = match scenario.linkage() {
        Ok(d) => d,
        Err(err) => {
            p.extend("", err);
            return None;
        }
    };
    // The user's linkage first, so that its problems name its fields;
    // then the real mechanism and the model, whose problems can only
    // come from the model errors.
    if let Err(err) = Linkage::new(&description) {
        p.extend("mechanism", err);
        return None;
    }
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
    let t = truth_description(&description, e, p);
    let truth = build(t, p, "real mechanism's").ok()?;
    for (i, b) in e.bars.iter().enumerate() {
        if truth.bar_index(&b.bar).is_none() {
            p.push(
                format!("modelErrors.bars[{i}].bar"),
                truth.unknown_bar(&b.bar),
            );
        }
    }
    let m = model_description(&description, &truth, e, p);
    let model = build(m, p, "model's");
    let specs = sensor_specs(&scenario.sensors, &truth);
    let (model, specs) = match (model, specs) {
        (Ok(model), Ok(specs)) => (model, specs),
        (_, s) => {
            if let Err(err) = s {
                p.extend("", err);
            }
            return None;
        }
    };
    let gravity = truth.gravity;
    // Checked on the real mechanism; the model keeps every sensor where it
    // is on the real bars.
    let truth_sensors = SensorSet::new(&specs, &truth, gravity)
        .map_err(|err| p.extend("", err))
        .ok()?;
    let model_sensors = SensorSet::on_model(&specs, &model, gravity)
        .map_err(|err| p.extend("", err))
        .ok()?;
    Some(Linkages {
        truth,
        model,
        truth_sensors,
        model_sensors,
    })
}

/// The filter settings that depend on the model: one augmented shaping
/// noise per DOF, and the UKF's kappa.
fn check_filter(scenario: &Scenario, model: &Linkage, p: &mut Problems) {
    if let Some(noise) = &scenario.filter.sh_aug_noise {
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

impl CheckedScenario {
    /// Checks every field of `scenario` (all problems at once) and builds
    /// both linkages and sensor sets, for a run whose histories keep
    /// [`MAX_HISTORY_POINTS`] samples per series.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        Self::with_history(scenario, MAX_HISTORY_POINTS)
    }

    /// [`CheckedScenario::new`] for histories of at most `max_points`
    /// samples per series: the memory limit is checked for that size.
    pub fn with_history(scenario: &Scenario, max_points: usize) -> Result<Self> {
        let mut p = Problems::default();
        scenario.check_ranges(&mut p);
        let built = build_linkages(scenario, &mut p);
        if let Some(b) = &built {
            check_filter(scenario, &b.model, &mut p);
        }
        let b = match built {
            Some(b) if p.is_empty() => b,
            _ => return Err(Error::Invalid(p.0)),
        };
        let checked = CheckedScenario {
            plant_noise: scenario.plant_noise().expect("checked by check_ranges"),
            steps: scenario.steps(),
            scenario: scenario.clone(),
            truth: b.truth,
            model: b.model,
            truth_sensors: b.truth_sensors,
            model_sensors: b.model_sensors,
        };
        checked.check_memory(max_points)?;
        checked.check_assembly()?;
        Ok(checked)
    }

    /// The augmented shaping filter's S per DOF of the model for `method`
    /// (`Scenario::sh_aug_noise`, its plant noise on every DOF by default).
    pub fn sh_aug_noise_of(&self, method: crate::observers::Method) -> Vec<f64> {
        let g = self.model.g();
        self.scenario
            .sh_aug_noise(g, method)
            .unwrap_or_else(|| vec![self.plant_noise; g])
    }

    /// That a run keeping at most `max_points` samples per history series
    /// stays within [`MAX_RUN_BYTES`] (an error at `duration` otherwise).
    pub fn check_memory(&self, max_points: usize) -> Result<()> {
        let bytes = self.memory_estimate(max_points);
        if bytes <= MAX_RUN_BYTES {
            return Ok(());
        }
        Err(Error::field(
            "duration",
            format!(
                "the run would hold about {} MB ({} steps; {} DOF(s), {} reading(s) every {} step(s)), more than the limit of {} MB: \
                 shorten it, enlarge dt or sampleEvery, or use fewer sensors",
                bytes >> 20,
                self.steps,
                self.truth.g(),
                self.truth_sensors.len(),
                self.scenario.sample_every,
                MAX_RUN_BYTES >> 20
            ),
        ))
    }

    /// Both linkages must assemble at their initial angles: a field
    /// error here, not a numerical failure at t = 0 (the model only
    /// when the truth does, so one cause is told once).
    fn check_assembly(&self) -> Result<()> {
        let mut p = Problems::default();
        let checks = [
            (&self.truth, "mechanism", "the linkage"),
            (&self.model, "modelErrors", "the model with errors"),
        ];
        for (l, path, what) in checks {
            if let Err(e) = initial_state(l, what) {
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
        p.into_result(())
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
}
