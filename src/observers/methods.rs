//! The methods: one table, [`METHODS`], of a name, the add-ons and a
//! one-line description, read by the CLI, the wasm API (`presets()`), the
//! page and the docs. The paper's three methods are [`PAPER_METHODS`], the
//! subset used by `mbkf paper`, the default scenario and the fixtures: a new
//! method joins them only when it is added there too.
//!
//! Each row holds the method's constructor (`build`): a method is one file
//! (its filter on the linkage, `observers/`) and one row here.

use super::{cekf, dekf, error_state, force_free, sckf, ukf, Estimator, ObserverInput};
use crate::filter::augmented::AugmentedShaping;
use crate::filter::shaping::Shaping;
use crate::filter::UnscentedParameters;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// How a method shapes the plant noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapingAddOn {
    None,
    /// The paper's shaping weights psi on the carried force
    /// (`filter/shaping/`, rule from `filter.shapingRule`).
    Weights,
    /// The earlier filter: the state augmented with coloured-noise states
    /// (`filter/augmented.rs`).
    Augmented,
}

/// A method's constructor: its filter on the linkage, or why the options
/// do not make one.
pub type Build = fn(&ObserverInput) -> Result<Box<dyn Estimator>, String>;

/// What a smoothing method keeps per step, for a linkage of `n`
/// coordinates and `g` DOFs: `(error-state length, nominal-state length)`
/// of its [`crate::filter::SmootherRecord`].
pub type SmootherSize = fn(n: usize, g: usize) -> (usize, usize);

/// One row of the methods table.
#[derive(Debug)]
pub struct MethodSpec {
    /// The paper's name, used in scenarios, tables and the API.
    pub name: &'static str,
    /// A short label for menus.
    pub label: &'static str,
    /// ML plant noise (Eq. 18).
    pub adaptation: bool,
    pub shaping: ShapingAddOn,
    /// Whether it estimates the force at the DOFs (else "not estimated").
    pub estimates_force: bool,
    /// What `filter.plantNoise` means for it: the errorEKF family's is the
    /// variance of the acceleration's random walk per step (rad^2/s^4);
    /// the force-free filters' is the intensity of a white acceleration
    /// noise (rad^2/s^3), discretized by Van Loan.
    pub plant_noise_unit: &'static str,
    pub build: Build,
    /// The fixed-interval smoother's record size, for the methods that
    /// have one (the error-state filters; docs/ALGORITHMS.md, "The
    /// fixed-interval smoother").
    pub smoother: Option<SmootherSize>,
    /// One line for the docs, the CLI and the page.
    pub description: &'static str,
}

/// The errorEKF family's plant-noise unit.
const RANDOM_WALK: &str = "rad²/s⁴";
/// The force-free filters' plant-noise unit.
const INTENSITY: &str = "rad²/s³";

/// Every method.
pub const METHODS: &[MethodSpec] = &[
    MethodSpec {
        name: "errorEKF",
        label: "errorEKF (hand-tuned plant noise)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: true,
        plant_noise_unit: RANDOM_WALK,
        build: error_state::build,
        smoother: Some(error_state::smoother_size),
        description: "error-state EKF with force estimation, constant hand-tuned plant noise",
    },
    MethodSpec {
        name: "AerrorEKF",
        label: "AerrorEKF (ML-adaptive plant noise)",
        adaptation: true,
        shaping: ShapingAddOn::None,
        estimates_force: true,
        plant_noise_unit: RANDOM_WALK,
        build: error_state::build,
        smoother: Some(error_state::smoother_size),
        description: "errorEKF with the plant noise estimated by maximum likelihood over N corrections",
    },
    MethodSpec {
        name: "AerrorEKF_SH",
        label: "AerrorEKF_SH (adaptive + shaping filter)",
        adaptation: true,
        shaping: ShapingAddOn::Weights,
        estimates_force: true,
        plant_noise_unit: RANDOM_WALK,
        build: error_state::build,
        smoother: Some(error_state::smoother_size),
        description: "AerrorEKF plus the paper's shaping filter: the carried force weighted by psi from the innovation's autocorrelation",
    },
    MethodSpec {
        name: "errorEKF_SHaug",
        label: "errorEKF_SHaug (augmented shaping filter)",
        adaptation: false,
        shaping: ShapingAddOn::Augmented,
        estimates_force: true,
        plant_noise_unit: RANDOM_WALK,
        build: error_state::build,
        smoother: Some(error_state::augmented_smoother_size),
        description: "the earlier shaping filter: state augmented with coloured-noise states, weights from the acceleration corrections' autocorrelation",
    },
    MethodSpec {
        name: "AerrorEKF_SHaug",
        label: "AerrorEKF_SHaug (adaptive + augmented shaping filter)",
        adaptation: true,
        shaping: ShapingAddOn::Augmented,
        estimates_force: true,
        plant_noise_unit: RANDOM_WALK,
        build: error_state::build,
        smoother: Some(error_state::augmented_smoother_size),
        description: "errorEKF_SHaug with the noise states' plant noise estimated by maximum likelihood",
    },
    MethodSpec {
        name: "errorEKF_CF",
        label: "errorEKF_CF (no force states, constant F)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: force_free::build_constant,
        smoother: Some(force_free::smoother_size),
        description: "error-state EKF on positions and velocities without force states, constant transition F = [I, dt I; 0, I]",
    },
    MethodSpec {
        name: "errorEKF_EJ",
        label: "errorEKF_EJ (no force states, exact Jacobians)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: force_free::build_exact,
        smoother: Some(force_free::smoother_size),
        description: "error-state EKF on positions and velocities without force states, transition F = I + dt [0, I; A, B] from the dynamics' exact Jacobians",
    },
    MethodSpec {
        name: "DEKF",
        label: "DEKF (discrete EKF, total state, Euler)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: dekf::build,
        smoother: None,
        description: "the classic discrete EKF on the independent positions and velocities, forward-Euler prediction",
    },
    MethodSpec {
        name: "UKF",
        label: "UKF (unscented, 4g + 1 multibody steps)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: ukf::build,
        smoother: None,
        description: "the scaled unscented Kalman filter on the independent positions and velocities: sigma points propagated by the trapezoidal step, no Jacobians",
    },
    MethodSpec {
        name: "CEKF",
        label: "CEKF (continuous EKF, P by Euler)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: cekf::build_euler,
        smoother: None,
        description: "the continuous-time EKF on the independent positions and velocities: the state by the trapezoidal rule with the gain term, the covariance by forward Euler",
    },
    MethodSpec {
        name: "CEKF_TR",
        label: "CEKF_TR (continuous EKF, P by the trapezoidal rule)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: cekf::build_trapezoidal,
        smoother: None,
        description: "the continuous-time EKF with the covariance integrated by the trapezoidal rule inside the state's Newton loop",
    },
    MethodSpec {
        name: "SCKF",
        label: "SCKF (smoothly constrained KF on all natural coordinates)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise_unit: INTENSITY,
        build: sckf::build,
        smoother: None,
        description: "total-state EKF on every natural coordinate and velocity (forward Euler, DOF noise mapped through R), the constraints enforced by the smoothly constrained filter's passes",
    },
];

/// The paper's three methods, in its order.
pub const PAPER_METHODS: [Method; 3] =
    [Method::ERROR_EKF, Method::AERROR_EKF, Method::AERROR_EKF_SH];

/// A method: a handle to a row of [`METHODS`], by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Method(&'static str);

impl Method {
    pub const ERROR_EKF: Method = Method("errorEKF");
    pub const AERROR_EKF: Method = Method("AerrorEKF");
    pub const AERROR_EKF_SH: Method = Method("AerrorEKF_SH");

    /// Every method of the table, in its order.
    pub fn all() -> impl Iterator<Item = Method> {
        METHODS.iter().map(|m| Method(m.name))
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::all().find(|m| m.0 == name)
    }

    /// The method's name.
    pub fn name(self) -> &'static str {
        self.0
    }

    /// The method's row.
    pub fn spec(self) -> &'static MethodSpec {
        METHODS
            .iter()
            .find(|m| m.name == self.0)
            .expect("a Method is made from a row of METHODS")
    }

    /// Whether the plant noise is estimated by maximum likelihood.
    pub fn adapts(self) -> bool {
        self.spec().adaptation
    }

    /// Whether the scenario's `filter.shapingRule` moves its weights.
    pub fn uses_shaping_rule(self) -> bool {
        self.spec().shaping == ShapingAddOn::Weights
    }

    /// Whether it has the fixed-interval smoother.
    pub fn smooths(self) -> bool {
        self.spec().smoother.is_some()
    }

    /// Whether one of the paper's three.
    pub fn in_paper(self) -> bool {
        PAPER_METHODS.contains(&self)
    }

    /// Every method's name, joined by ", " (for messages).
    pub fn names() -> String {
        Self::all().map(Method::name).collect::<Vec<_>>().join(", ")
    }
}

impl Serialize for Method {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        crate::filter::names::deserialize_name(d, Method::all().map(Method::name).collect())
            .map(Method)
    }
}

/// How an observer is configured: the method's parameters and add-ons (the
/// scenario's `filter` fields; the window study varies them).
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverOptions {
    /// The plant noise of every DOF, in the method's meaning
    /// ([`MethodSpec::plant_noise_unit`]): the errorEKF family's initial
    /// (errorEKF: constant) variance `sigma_a` of the acceleration's random
    /// walk (rad^2/s^4), the force-free filters' white-noise intensity
    /// (rad^2/s^3).
    pub plant_noise: f64,
    /// Initial covariance `P0 = p0 I`.
    pub initial_covariance: f64,
    /// The ML window N, when the plant noise adapts.
    pub adaptation: Option<usize>,
    /// The shaping weights psi (AerrorEKF_SH).
    pub shaping: Option<Shaping>,
    /// The augmented shaping filter (…_SHaug).
    pub augmented: Option<AugmentedShaping>,
    /// The UKF's alpha, beta, kappa.
    pub unscented: UnscentedParameters,
    /// CEKF's and CEKF_TR's reading intensity per sensor kind.
    pub reading_times: super::cekf::ReadingTimes,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every method outside the errorEKF family has a tuned plant noise on
    /// every preset (else it would run with the errorEKF's, in another
    /// unit).
    #[test]
    fn every_intensity_method_is_tuned_on_every_preset() {
        for m in METHODS.iter().filter(|m| m.plant_noise_unit == INTENSITY) {
            for p in crate::model::linkage::presets::NAMES {
                assert!(
                    crate::model::linkage::presets::tuned_intensity(p, m.name).is_some(),
                    "{} on {p}: run mbkf tune and add its row to TUNED_INTENSITIES",
                    m.name
                );
            }
        }
    }

    /// The TypeScript union of method names is the table's names: the npm
    /// package's types cannot fall behind a new row.
    #[test]
    fn the_typescript_method_names_are_the_tables() {
        let types = include_str!("../wasm/types.d.ts");
        let line = types
            .lines()
            .find(|l| l.starts_with("export type MethodName ="))
            .expect("types.d.ts declares MethodName");
        let names: Vec<&str> = line.split('"').skip(1).step_by(2).collect();
        let table: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
        assert_eq!(names, table);
    }
}
