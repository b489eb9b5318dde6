//! The one table of the scenario's scalar fields: path, label, unit,
//! default, valid range, help. `Scenario::check_ranges` (below the table)
//! checks the fixed ranges from it, and the wasm API's
//! `presets().parameters` is this table (the page builds its controls from
//! it), so a range is written once.
//!
//! A row whose bound depends on other fields (`maxField`: the duration or
//! the number of readings) or whose message says more than its range
//! (`dt`, `duration`, `sampleEvery`, `seed`) is checked by its own rule in
//! `check_ranges` (`Check::Own`); the wasm test
//! `parameter_ranges_are_the_validated_ones` holds every row to the
//! validation at both bounds.

use crate::error::{show, Problems};
use crate::experiment::scenario::{
    method_names, BarError, PerMethod, Scenario, MAX_ANGLE_ERROR, MAX_DT, MAX_READING_TIME,
    MAX_SCALE, MAX_SH_THRESHOLD, MAX_STEPS, MAX_VARIANCE, MIN_STEPS,
};
use crate::model::linkage::limits::{MAX_BARS, MAX_DAMPING, MAX_GRAVITY, MAX_TORQUE, MAX_VELOCITY};
use crate::observers::METHODS;
use serde::Serialize;

/// How `check_ranges` checks a row.
#[derive(Clone, Copy, Debug)]
pub enum Check {
    /// The value of the field in a scenario (`None`: absent), checked
    /// against the row's fixed range.
    Scenario(fn(&Scenario) -> Option<f64>),
    /// The same for a field of an entry of `modelErrors.bars`.
    Bar(fn(&BarError) -> f64),
    /// By its own rule in `check_ranges` (see the module comment).
    Own,
}

/// One scalar field of the scenario with its valid range.
#[derive(Serialize, Clone, Debug)]
#[serde(rename_all = "camelCase")]
pub struct Parameter {
    pub path: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
    /// null: none (optional field, or the preset's value).
    pub default: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub exclusive_min: bool,
    pub exclusive_max: bool,
    /// The upper bound is another value: "duration", or "readings"
    /// (duration / dt / sampleEvery).
    pub max_field: Option<&'static str>,
    pub integer: bool,
    /// Whether the field may be absent.
    pub optional: bool,
    pub help: &'static str,
    #[serde(skip)]
    pub check: Check,
    /// Worded "between lo and hi" rather than ">= 0 and <= hi".
    #[serde(skip)]
    between: bool,
}

impl Parameter {
    fn new(
        path: &'static str,
        label: &'static str,
        unit: &'static str,
        default: Option<f64>,
        help: &'static str,
    ) -> Self {
        Parameter {
            path,
            label,
            unit,
            default,
            min: None,
            max: None,
            exclusive_min: false,
            exclusive_max: false,
            max_field: None,
            integer: false,
            optional: false,
            help,
            check: Check::Own,
            between: false,
        }
    }
    fn min(mut self, v: f64, exclusive: bool) -> Self {
        self.min = Some(v);
        self.exclusive_min = exclusive;
        self
    }
    fn max(mut self, v: f64, exclusive: bool) -> Self {
        self.max = Some(v);
        self.exclusive_max = exclusive;
        self
    }
    fn max_field(mut self, f: &'static str, exclusive: bool) -> Self {
        self.max_field = Some(f);
        self.exclusive_max = exclusive;
        self
    }
    /// |value| <= limit.
    fn magnitude(self, limit: f64) -> Self {
        self.min(-limit, false).max(limit, false)
    }
    /// lo <= value <= hi, worded "between lo and hi".
    fn between(mut self, lo: f64, hi: f64) -> Self {
        self.between = true;
        self.min(lo, false).max(hi, false)
    }
    fn integer(mut self) -> Self {
        self.integer = true;
        self
    }
    fn optional(mut self) -> Self {
        self.optional = true;
        self
    }
    fn of(mut self, f: fn(&Scenario) -> Option<f64>) -> Self {
        self.check = Check::Scenario(f);
        self
    }
    fn of_bar(mut self, f: fn(&BarError) -> f64) -> Self {
        self.check = Check::Bar(f);
        self
    }

    /// Checks `value` at `path` against the row's fixed range, with the
    /// message of the range's shape ("> 0 and <= hi", "between lo and hi").
    pub fn check_value(&self, p: &mut Problems, path: String, value: f64) {
        match (self.min, self.max, self.exclusive_min) {
            (Some(0.0), Some(hi), true) => p.positive_at_most(path, value, hi),
            (Some(0.0), Some(hi), false) if !self.between => {
                p.non_negative_at_most(path, value, hi)
            }
            (Some(lo), Some(hi), false) => p.in_range(path, value, lo, hi),
            // Every table-checked row has a closed or half-open range
            // starting at 0 (the unit test below holds the table to it).
            _ => p.finite(path, value),
        }
    }
}

/// Checks every table-checked field of `s` (`Check::Scenario` and
/// `Check::Bar` rows); the rest is `check_ranges`' own.
pub fn check_table(s: &Scenario, p: &mut Problems) {
    for row in parameters() {
        if let Check::Scenario(read) = row.check {
            if let Some(v) = read(s) {
                row.check_value(p, row.path.to_string(), v);
            }
        }
    }
    if s.model_errors.bars.len() > crate::model::linkage::limits::MAX_BARS {
        return; // reported by check_ranges
    }
    let bar_rows = bar_error_parameters();
    for (i, b) in s.model_errors.bars.iter().enumerate() {
        for row in &bar_rows {
            if let Check::Bar(read) = row.check {
                row.check_value(p, format!("modelErrors.bars[{i}].{}", row.path), read(b));
            }
        }
    }
}

/// Every scalar field of a scenario, with its default and valid range.
pub fn parameters() -> Vec<Parameter> {
    type P = Parameter;
    let d = Scenario::default();
    let (f, e) = (&d.filter, &d.model_errors);
    vec![
        P::new("dt", "Integration step", "s", Some(d.dt), "Step of the trapezoidal integrator and of the observer; readings come every sampleEvery steps.").min(0.0, true).max(MAX_DT, false),
        P::new("duration", "Duration", "s", Some(d.duration), "Simulated time: at least limits.minSteps and at most limits.maxSteps steps of dt.").min(0.0, true),
        P::new("warmup", "Warm-up", "s", Some(d.warmup), "Statistics use t >= warmup (lets the adaptive methods settle); must be less than the duration. Default: min(20 s, duration / 5).").min(0.0, false).max_field("duration", true),
        P::new("seed", "Noise seed", "", Some(f64::from(d.seed)), "Seed of the sensor noise: the same seed gives the same readings on every platform.").min(0.0, false).max(f64::from(u32::MAX), false).integer(),
        P::new("sampleEvery", "Steps between readings", "", Some(d.sample_every as f64), "1: a reading every step (200 Hz at dt = 5 ms).").min(1.0, false).integer(),
        // Its absence for a custom linkage is check_ranges' own rule.
        P::new("filter.plantNoise", "Plant noise", "rad^2/s^4", None, "The errorEKF family: variance of each DOF's acceleration noise (rad^2/s^4), the errorEKF's hand-tuned value and the adaptive methods' start. The methods without force states (errorEKF_CF, errorEKF_EJ, DEKF, UKF, CEKF, CEKF_TR): the intensity of a white acceleration noise per DOF (rad^2/s^3; CEKF's reading intensity is filter.readingTime's). Absent: each method's value for the preset (mbkf tune); required for a custom linkage.").min(0.0, true).max(MAX_VARIANCE, false).optional().of(|s| s.filter.plant_noise.as_ref().and_then(PerMethod::number)),
        P::new("filter.initialCovariance", "Initial covariance P0", "", Some(f.initial_covariance), "P0 = p0 I.").min(0.0, true).max(MAX_VARIANCE, false).of(|s| Some(s.filter.initial_covariance)),
        P::new("filter.mlWindow", "ML window N", "corrections", Some(f.ml_window as f64), "Window of the maximum-likelihood plant-noise estimate (AerrorEKF, AerrorEKF_SH); at most the number of readings of the run.").min(2.0, false).max_field("readings", false).integer(),
        P::new("filter.shWindow", "Shaping window n", "innovations", Some(f.sh_window as f64), "Window of the innovation's lag-1 autocorrelation (AerrorEKF_SH); at most the number of readings of the run.").min(2.0, false).max_field("readings", false).integer(),
        P::new("filter.initialPsi", "Initial psi", "", Some(f.initial_psi), "Initial shaping weight of every state (AerrorEKF_SH).").between(0.0, 1.0).of(|s| Some(s.filter.initial_psi)),
        P::new("filter.shThreshold", "Shaping threshold", "1/sqrt(n)", Some(f.sh_threshold), "Autocorrelations within threshold/sqrt(n) count as white (1.96: the 95% band).").min(0.0, false).max(MAX_SH_THRESHOLD, false).of(|s| Some(s.filter.sh_threshold)),
        // A window longer than the run never fills, which is harmless.
        P::new("filter.shAugWindow", "Augmented shaping window", "corrections", Some(f.sh_aug_window as f64), "Window of corrected acceleration errors for the weights of the augmented shaping filter (errorEKF_SHaug, AerrorEKF_SHaug).").between(2.0, MAX_STEPS as f64).integer().of(|s| Some(s.filter.sh_aug_window as f64)),
        P::new("filter.shAugInitialWeight", "Augmented initial weight W", "", Some(f.sh_aug_initial_weight), "Initial weight of the augmented shaping filter's noise states (0: white noise, 1: random walk).").between(0.0, 1.0).of(|s| Some(s.filter.sh_aug_initial_weight)),
        P::new("filter.shAugInitialCovariance", "Augmented initial covariance", "", Some(f.sh_aug_initial_covariance), "Initial covariance of the augmented shaping filter's noise states.").min(0.0, true).max(MAX_VARIANCE, false).of(|s| Some(s.filter.sh_aug_initial_covariance)),
        P::new("filter.readingTime", "CEKF reading time", "s", None, "CEKF and CEKF_TR: the reading intensity Rc = tau Rv of every sensor (Rv its variance) as the time tau; dt is the discrete reading's own intensity, 1 s the literature's Rc = Rv; longer trusts the readings less. Absent: the preset's choice per sensor kind (mbkf tune --reading-time), 1 s for a custom linkage.").min(0.0, true).max(MAX_READING_TIME, false).optional().of(|s| s.filter.reading_time.as_ref().and_then(PerMethod::number)),
        P::new("filter.ukfAlpha", "UKF alpha", "", Some(f.ukf_alpha), "Spread of the UKF's sigma points around the mean (0 < alpha <= 1; 1e-3 the usual choice).").min(0.0, true).max(1.0, false).of(|s| Some(s.filter.ukf_alpha)),
        P::new("filter.ukfBeta", "UKF beta", "", Some(f.ukf_beta), "The UKF's weight of prior knowledge of the distribution in the central covariance weight (2: Gaussian).").between(0.0, 10.0).of(|s| Some(s.filter.ukf_beta)),
        P::new("filter.ukfKappa", "UKF kappa", "", Some(f.ukf_kappa), "The UKF's secondary scaling; alpha^2 (L + kappa) must be > 0 for the state length L = 2 g.").between(-10.0, 10.0).of(|s| Some(s.filter.ukf_kappa)),
        P::new("modelErrors.gravity", "Gravity error", "m/s^2", Some(e.gravity), "Model gravity minus true gravity along y: +1 gives the model -8.81 for a true -9.81.").magnitude(MAX_GRAVITY).of(|s| Some(s.model_errors.gravity)),
        P::new("modelErrors.initialAngle", "Initial-position error", "rad", Some(e.initial_angle), "Added to every DOF's initial position in the model: an angle's in rad, a slider's in m.").magnitude(MAX_ANGLE_ERROR).of(|s| Some(s.model_errors.initial_angle)),
        P::new("modelErrors.initialVelocity", "Initial-velocity error", "rad/s", Some(e.initial_velocity), "Added to every DOF's initial velocity in the model: an angle's in rad/s, a slider's in m/s.").magnitude(MAX_VELOCITY).of(|s| Some(s.model_errors.initial_velocity)),
        P::new("modelErrors.damping", "Unmodelled damping", "N m s/rad", Some(e.damping), "Viscous damping at every DOF of the real mechanism that the model lacks (N s/m at a slider DOF).").min(0.0, false).max(MAX_DAMPING, false).of(|s| Some(s.model_errors.damping)),
        P::new("modelErrors.torque", "Unmodelled torque or force", "N m", Some(e.torque), "Constant torque at every DOF of the real mechanism that the model lacks (a force in N at a slider DOF).").magnitude(MAX_TORQUE).of(|s| Some(s.model_errors.torque)),
        P::new("modelErrors.onset.time", "Fault onset time", "s", None, "When a fault (extra damping and torque) appears in the real mechanism; absent: no fault.").min(0.0, false).max_field("duration", false).optional(),
        P::new("modelErrors.onset.damping", "Fault damping", "N m s/rad", Some(0.0), "Extra viscous damping at every DOF from the onset on.").min(0.0, false).max(MAX_DAMPING, false).optional().of(|s| s.model_errors.onset.as_ref().map(|o| o.damping)),
        P::new("modelErrors.onset.torque", "Fault torque or force", "N m", Some(0.0), "Extra constant torque at every DOF from the onset on (a force in N at a slider DOF).").magnitude(MAX_TORQUE).optional().of(|s| s.model_errors.onset.as_ref().map(|o| o.torque)),
    ]
}

/// The fields of one entry of `modelErrors.bars` (paths relative to it).
pub fn bar_error_parameters() -> Vec<Parameter> {
    vec![
        Parameter::new(
            "massScale",
            "Mass factor",
            "",
            Some(1.0),
            "The model's mass is the true mass times this factor.",
        )
        .min(0.0, true)
        .max(MAX_SCALE, false)
        .of_bar(|b| b.mass_scale),
        Parameter::new(
            "lengthScale",
            "Length factor",
            "",
            Some(1.0),
            "The model's length is the true length times this factor.",
        )
        .min(0.0, true)
        .max(MAX_SCALE, false)
        .of_bar(|b| b.length_scale),
        Parameter::new(
            "inertiaScale",
            "Inertia factor",
            "",
            Some(1.0),
            "A body's model inertia is the true one times the mass factor, the length factor squared and this factor (bodies only).",
        )
        .min(0.0, true)
        .max(MAX_SCALE, false)
        .of_bar(|b| b.inertia_scale),
    ]
}

// The range checks live beside the table they complete, so that the table
// depends on the scenario's types and not the other way round.
impl Scenario {
    /// Checks the scalar fields (the linkage and sensors are checked when
    /// they are built). All problems at once.
    pub fn check_ranges(&self, p: &mut Problems) {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= MAX_DT) {
            p.push(
                "dt",
                format!("must be in (0, {MAX_DT}] s (got {})", show(self.dt)),
            );
        }
        p.positive("duration", self.duration);
        // The step count is known only for a valid dt and duration.
        let steps = p.is_empty().then(|| self.steps());
        if let Some(steps) = steps {
            if steps > MAX_STEPS {
                p.push("duration", format!("{steps} steps of dt exceed the limit of {MAX_STEPS}: shorten the run or enlarge dt"));
            } else if steps < MIN_STEPS {
                p.push(
                    "duration",
                    format!("must be at least {MIN_STEPS} steps of dt"),
                );
            }
        }
        if !(self.warmup.is_finite() && self.warmup >= 0.0 && self.warmup < self.duration) {
            p.push(
                "warmup",
                format!(
                    "must be >= 0 and < duration ({} s) (got {})",
                    show(self.duration),
                    show(self.warmup)
                ),
            );
        } else if let Some(steps) = steps.filter(|&s| self.warmup_step() > s) {
            p.push(
                "warmup",
                format!(
                    "leaves no step of dt for the statistics: must be at most {} s, the time of the last step (got {})",
                    show(steps as f64 * self.dt),
                    show(self.warmup)
                ),
            );
        }
        if self.sample_every == 0 {
            p.push("sampleEvery", "must be >= 1");
        } else if let Some(steps) = steps.filter(|&s| self.sample_every > s) {
            p.push(
                "sampleEvery",
                format!(
                    "must not exceed the number of steps ({steps}): the run would have no reading"
                ),
            );
        }
        if self.methods.is_empty() {
            p.push(
                "methods",
                format!("choose at least one of {}", method_names()),
            );
        }
        if self.methods.len() > METHODS.len() {
            p.push(
                "methods",
                format!(
                    "lists {} methods: each of {} at most once",
                    self.methods.len(),
                    method_names()
                ),
            );
        } else {
            for (i, m) in self.methods.iter().enumerate() {
                if self.methods[..i].contains(m) {
                    p.push(
                        format!("methods[{i}]"),
                        format!("{} is listed twice", m.name()),
                    );
                }
            }
        }
        let f = &self.filter;
        // The fixed ranges: the parameter table's (experiment/parameters.rs).
        check_table(self, p);
        // The values per method, and a custom linkage's plant noise.
        self.check_per_method(p);
        self.check_window(p, "filter.mlWindow", f.ml_window);
        self.check_window(p, "filter.shWindow", f.sh_window);
        if let Some(noise) = &f.sh_aug_noise {
            if noise.len() > crate::model::linkage::limits::MAX_DOFS {
                p.push(
                    "filter.shAugNoise",
                    format!("lists {} values, one per DOF", noise.len()),
                );
            } else {
                for (i, &v) in noise.iter().enumerate() {
                    p.non_negative_at_most(format!("filter.shAugNoise[{i}]"), v, MAX_VARIANCE);
                }
            }
        }
        let e = &self.model_errors;
        if e.bars.len() > MAX_BARS {
            p.push(
                "modelErrors.bars",
                format!(
                    "at most {MAX_BARS} entries are supported (got {})",
                    e.bars.len()
                ),
            );
        } else {
            for (i, b) in e.bars.iter().enumerate() {
                if e.bars[..i].iter().any(|o| o.bar == b.bar) {
                    p.push(
                        format!("modelErrors.bars[{i}].bar"),
                        format!("bar \"{}\" is listed twice", b.bar),
                    );
                }
            }
        }
        if let Some(o) = &e.onset {
            if !(o.time.is_finite() && o.time >= 0.0 && o.time <= self.duration) {
                p.push(
                    "modelErrors.onset.time",
                    format!(
                        "must be between 0 and duration ({} s) (got {})",
                        show(self.duration),
                        show(o.time)
                    ),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every table-checked row has a range `check_value` knows how to word
    /// (a finite-only check would silently accept anything finite).
    #[test]
    fn table_checked_rows_have_a_worded_range() {
        for row in parameters().iter().chain(&bar_error_parameters()) {
            if matches!(row.check, Check::Own) {
                continue;
            }
            let (lo, hi) = (row.min.expect(row.path), row.max.expect(row.path));
            assert!(
                row.max_field.is_none() && !row.exclusive_max,
                "{}",
                row.path
            );
            assert!(lo == 0.0 || !row.exclusive_min, "{}", row.path);
            let mut p = Problems::default();
            row.check_value(&mut p, row.path.into(), hi * 2.0 + 1.0);
            assert_eq!(p.0.len(), 1, "{}", row.path);
            let mut p = Problems::default();
            row.check_value(&mut p, row.path.into(), hi);
            assert!(p.is_empty(), "{}", row.path);
        }
    }
}
