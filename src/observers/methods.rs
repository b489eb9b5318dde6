//! The methods: one table, [`METHODS`], of a name, the add-ons and a
//! one-line description, read by the CLI, the wasm API (`presets()`), the
//! page and the docs. The paper's three methods are [`PAPER_METHODS`], the
//! subset used by `mbkf paper`, the default scenario and the fixtures: a new
//! method joins them only when it is added there too.
//!
//! Each row holds the method's constructor (`build`): a method is one file
//! (its filter on the linkage, `observers/`) and one row here.

use super::{
    cekf, dekf, error_state, force_free, sckf, ukf, Estimator, ObserverInput, OptionsKind,
};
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

/// What a method's `filter.plantNoise` means: the family it belongs to
/// for its plant noise (docs/ALGORITHMS.md, "Tuning constants").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantNoiseMeaning {
    /// The errorEKF family's: the variance of the acceleration's random
    /// walk per step (rad^2/s^4), one value per preset for the whole family
    /// (`tuned::random_walk`).
    RandomWalk,
    /// The force-free filters': the intensity of a white acceleration
    /// noise (rad^2/s^3), discretized by Van Loan; tuned per method and
    /// preset (`tuned::intensity`).
    Intensity,
}

impl PlantNoiseMeaning {
    /// Its unit, as the tables and `presets().methodDetails` print it.
    pub fn unit(self) -> &'static str {
        match self {
            Self::RandomWalk => "rad²/s⁴",
            Self::Intensity => "rad²/s³",
        }
    }
}

/// One row of the methods table.
#[derive(Debug)]
pub struct MethodSpec {
    /// The row's handle.
    pub method: Method,
    /// The paper's name, used in scenarios, tables and the API.
    pub name: &'static str,
    /// A short label for menus.
    pub label: &'static str,
    /// ML plant noise (Eq. 18).
    pub adaptation: bool,
    pub shaping: ShapingAddOn,
    /// Whether it estimates the force at the DOFs (else "not estimated").
    pub estimates_force: bool,
    /// What `filter.plantNoise` means for it.
    pub plant_noise: PlantNoiseMeaning,
    /// Which options of its own its constructor takes.
    pub options: OptionsKind,
    pub build: Build,
    /// The fixed-interval smoother's record size, for the methods that
    /// have one (the error-state filters; docs/ALGORITHMS.md, "The
    /// fixed-interval smoother").
    pub smoother: Option<SmootherSize>,
    /// One line for the docs, the CLI and the page.
    pub description: &'static str,
}

/// Every method.
pub const METHODS: &[MethodSpec] = &[
    MethodSpec {
        method: Method::ErrorEkf,
        name: "errorEKF",
        label: "errorEKF (hand-tuned plant noise)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: true,
        plant_noise: PlantNoiseMeaning::RandomWalk,
        options: OptionsKind::ErrorState,
        build: error_state::build,
        smoother: Some(error_state::smoother_size),
        description: "error-state EKF with force estimation, constant hand-tuned plant noise",
    },
    MethodSpec {
        method: Method::AerrorEkf,
        name: "AerrorEKF",
        label: "AerrorEKF (ML-adaptive plant noise)",
        adaptation: true,
        shaping: ShapingAddOn::None,
        estimates_force: true,
        plant_noise: PlantNoiseMeaning::RandomWalk,
        options: OptionsKind::ErrorState,
        build: error_state::build,
        smoother: Some(error_state::smoother_size),
        description: "errorEKF with the plant noise estimated by maximum likelihood over N corrections",
    },
    MethodSpec {
        method: Method::AerrorEkfSh,
        name: "AerrorEKF_SH",
        label: "AerrorEKF_SH (adaptive + shaping filter)",
        adaptation: true,
        shaping: ShapingAddOn::Weights,
        estimates_force: true,
        plant_noise: PlantNoiseMeaning::RandomWalk,
        options: OptionsKind::ErrorState,
        build: error_state::build,
        smoother: Some(error_state::smoother_size),
        description: "AerrorEKF plus the paper's shaping filter: the carried force weighted by psi from the innovation's autocorrelation",
    },
    MethodSpec {
        method: Method::ErrorEkfShAug,
        name: "errorEKF_SHaug",
        label: "errorEKF_SHaug (augmented shaping filter)",
        adaptation: false,
        shaping: ShapingAddOn::Augmented,
        estimates_force: true,
        plant_noise: PlantNoiseMeaning::RandomWalk,
        options: OptionsKind::ErrorState,
        build: error_state::build,
        smoother: Some(error_state::augmented_smoother_size),
        description: "the earlier shaping filter: state augmented with coloured-noise states, weights from the acceleration corrections' autocorrelation",
    },
    MethodSpec {
        method: Method::AerrorEkfShAug,
        name: "AerrorEKF_SHaug",
        label: "AerrorEKF_SHaug (adaptive + augmented shaping filter)",
        adaptation: true,
        shaping: ShapingAddOn::Augmented,
        estimates_force: true,
        plant_noise: PlantNoiseMeaning::RandomWalk,
        options: OptionsKind::ErrorState,
        build: error_state::build,
        smoother: Some(error_state::augmented_smoother_size),
        description: "errorEKF_SHaug with the noise states' plant noise estimated by maximum likelihood",
    },
    MethodSpec {
        method: Method::ErrorEkfCf,
        name: "errorEKF_CF",
        label: "errorEKF_CF (no force states, constant F)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::None,
        build: force_free::build_constant,
        smoother: Some(force_free::smoother_size),
        description: "error-state EKF on positions and velocities without force states, constant transition F = [I, dt I; 0, I]",
    },
    MethodSpec {
        method: Method::ErrorEkfEj,
        name: "errorEKF_EJ",
        label: "errorEKF_EJ (no force states, exact Jacobians)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::None,
        build: force_free::build_exact,
        smoother: Some(force_free::smoother_size),
        description: "error-state EKF on positions and velocities without force states, transition F = I + dt [0, I; A, B] from the dynamics' exact Jacobians",
    },
    MethodSpec {
        method: Method::Dekf,
        name: "DEKF",
        label: "DEKF (discrete EKF, total state, Euler)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::None,
        build: dekf::build,
        smoother: None,
        description: "the classic discrete EKF on the independent positions and velocities, forward-Euler prediction",
    },
    MethodSpec {
        method: Method::Ukf,
        name: "UKF",
        label: "UKF (unscented, 4g + 1 multibody steps)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::Unscented,
        build: ukf::build,
        smoother: None,
        description: "the scaled unscented Kalman filter on the independent positions and velocities: sigma points propagated by the trapezoidal step, no Jacobians",
    },
    MethodSpec {
        method: Method::Cekf,
        name: "CEKF",
        label: "CEKF (continuous EKF, P by Euler)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::ReadingTimes,
        build: cekf::build_euler,
        smoother: None,
        description: "the continuous-time EKF on the independent positions and velocities: the state by the trapezoidal rule with the gain term, the covariance by forward Euler",
    },
    MethodSpec {
        method: Method::CekfTr,
        name: "CEKF_TR",
        label: "CEKF_TR (continuous EKF, P by the trapezoidal rule)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::ReadingTimes,
        build: cekf::build_trapezoidal,
        smoother: None,
        description: "the continuous-time EKF with the covariance integrated by the trapezoidal rule inside the state's Newton loop",
    },
    MethodSpec {
        method: Method::Sckf,
        name: "SCKF",
        label: "SCKF (smoothly constrained KF on all natural coordinates)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        estimates_force: false,
        plant_noise: PlantNoiseMeaning::Intensity,
        options: OptionsKind::None,
        build: sckf::build,
        smoother: None,
        description: "total-state EKF on every natural coordinate and velocity (forward Euler, DOF noise mapped through R), the constraints enforced by the smoothly constrained filter's passes",
    },
];

/// The paper's three methods, in its order.
pub const PAPER_METHODS: [Method; 3] =
    [Method::ERROR_EKF, Method::AERROR_EKF, Method::AERROR_EKF_SH];

/// A method: the handle of one row of [`METHODS`] (its `method`), the key
/// of its tuned values (`observers/tuned.rs`). A scenario names it by the
/// row's `name`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    ErrorEkf,
    AerrorEkf,
    AerrorEkfSh,
    ErrorEkfShAug,
    AerrorEkfShAug,
    ErrorEkfCf,
    ErrorEkfEj,
    Dekf,
    Ukf,
    Cekf,
    CekfTr,
    Sckf,
}

impl Method {
    /// The paper's three by the names the studies and tests use.
    pub const ERROR_EKF: Method = Method::ErrorEkf;
    pub const AERROR_EKF: Method = Method::AerrorEkf;
    pub const AERROR_EKF_SH: Method = Method::AerrorEkfSh;

    /// Every method of the table, in its order.
    pub fn all() -> impl Iterator<Item = Method> {
        METHODS.iter().map(|m| m.method)
    }

    /// The method a scenario names `name` (a row's `name`).
    pub fn from_name(name: &str) -> Option<Self> {
        METHODS.iter().find(|m| m.name == name).map(|m| m.method)
    }

    /// The method's name.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The method's row.
    pub fn spec(self) -> &'static MethodSpec {
        METHODS
            .iter()
            .find(|m| m.method == self)
            .expect("every Method has its row of METHODS (tested)")
    }

    /// Whether the plant noise is estimated by maximum likelihood.
    pub fn adapts(self) -> bool {
        self.spec().adaptation
    }

    /// Whether the scenario's `filter.shapingRule` moves its weights.
    pub fn uses_shaping_rule(self) -> bool {
        self.spec().shaping == ShapingAddOn::Weights
    }

    /// Which options of its own its constructor takes.
    pub fn options(self) -> OptionsKind {
        self.spec().options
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
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name =
            crate::filter::names::deserialize_name(d, Method::all().map(Method::name).collect())?;
        Method::from_name(name).ok_or_else(|| serde::de::Error::custom("not a method's name"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::linkage::presets::NAMES;
    use crate::observers::tuned;

    /// Every variant of [`Method`]: the match stops compiling when a
    /// variant is added, until it is listed here too.
    fn every_variant() -> Vec<Method> {
        use Method::*;
        let all = [
            ErrorEkf,
            AerrorEkf,
            AerrorEkfSh,
            ErrorEkfShAug,
            AerrorEkfShAug,
            ErrorEkfCf,
            ErrorEkfEj,
            Dekf,
            Ukf,
            Cekf,
            CekfTr,
            Sckf,
        ];
        for m in all {
            match m {
                ErrorEkf | AerrorEkf | AerrorEkfSh | ErrorEkfShAug | AerrorEkfShAug
                | ErrorEkfCf | ErrorEkfEj | Dekf | Ukf | Cekf | CekfTr | Sckf => {}
            }
        }
        all.to_vec()
    }

    /// The places a new method touches, besides its file in `observers/`:
    /// 1. a variant of [`Method`] with exactly one row of [`METHODS`], whose
    ///    name a scenario reads back to it;
    /// 2. its name in the TypeScript `MethodName`
    ///    ([`the_typescript_method_names_are_the_tables`]);
    /// 3. its plant noise on every preset in `observers/tuned.rs`: the
    ///    errorEKF family's shared `RANDOM_WALK`, or its own row of
    ///    `INTENSITIES` per preset (else it would run with the errorEKF's,
    ///    in another unit);
    /// 4. a method taking reading times may have rows of `READING_TIMES`
    ///    (a kind without one has the literature's 1 s).
    #[test]
    fn a_new_method_is_one_row_and_its_tuned_values() {
        let variants = every_variant();
        assert_eq!(variants.len(), METHODS.len(), "one row per variant");
        for m in variants {
            let rows = METHODS.iter().filter(|r| r.method == m).count();
            assert_eq!(rows, 1, "{m:?}: rows of METHODS");
            assert_eq!(Method::from_name(m.name()), Some(m), "{m:?}: its name");
            for p in NAMES {
                assert!(
                    tuned::plant_noise(p, m).is_some(),
                    "{} on {p}: run mbkf tune and add its row to observers/tuned.rs",
                    m.name()
                );
            }
        }
    }

    /// The row's properties the experiment reads instead of a name: the
    /// UKF alone takes the unscented parameters (`Setup` checks kappa for
    /// it), CEKF and CEKF_TR the reading times, the errorEKF family its
    /// add-ons and the random walk's meaning.
    #[test]
    fn the_rows_say_which_options_they_take() {
        let with = |k: OptionsKind| -> Vec<&str> {
            METHODS
                .iter()
                .filter(|m| m.options == k)
                .map(|m| m.name)
                .collect()
        };
        assert_eq!(with(OptionsKind::Unscented), ["UKF"]);
        assert_eq!(with(OptionsKind::ReadingTimes), ["CEKF", "CEKF_TR"]);
        let family: Vec<&str> = METHODS
            .iter()
            .filter(|m| m.plant_noise == PlantNoiseMeaning::RandomWalk)
            .map(|m| m.name)
            .collect();
        assert_eq!(family, with(OptionsKind::ErrorState));
        assert_eq!(family.len(), 5);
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
