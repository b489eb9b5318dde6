//! What a method's constructor receives besides the model: the plant noise
//! and the initial covariance every method takes, and the options of its
//! own family ([`OwnOptions`], the kind its row's `options` names). The
//! scenario's `filter` fields are one flat list; `experiment::run` picks
//! from them what the row asks for, so a method sees only its own.

use super::cekf::ReadingTimes;
use crate::filter::augmented::AugmentedShaping;
use crate::filter::shaping::Shaping;
use crate::filter::UnscentedParameters;

/// How an observer is configured (the scenario's `filter` fields for one
/// method; the window study varies them).
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverOptions {
    /// The plant noise of every DOF, in the method's meaning
    /// ([`super::PlantNoiseMeaning`]): the errorEKF family's initial
    /// (errorEKF: constant) variance `sigma_a` of the acceleration's random
    /// walk (rad^2/s^4), the force-free filters' white-noise intensity
    /// (rad^2/s^3).
    pub plant_noise: f64,
    /// Initial covariance `P0 = p0 I`.
    pub initial_covariance: f64,
    /// The options of the method's family.
    pub own: OwnOptions,
}

/// Which options of its own a method takes: a row's `options`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OptionsKind {
    /// None (errorEKF_CF, errorEKF_EJ, DEKF, SCKF).
    None,
    /// The errorEKF family's add-ons ([`ErrorStateOptions`]).
    ErrorState,
    /// The unscented transform's alpha, beta, kappa (UKF).
    Unscented,
    /// The reading time per sensor kind (CEKF, CEKF_TR).
    ReadingTimes,
}

/// The options of one family of methods.
#[derive(Debug, Clone, PartialEq)]
pub enum OwnOptions {
    None,
    ErrorState(ErrorStateOptions),
    Unscented(UnscentedParameters),
    ReadingTimes(ReadingTimes),
}

/// The errorEKF family's add-ons, set from its row (`adaptation`,
/// `shaping`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ErrorStateOptions {
    /// The ML window N, when the plant noise adapts.
    pub adaptation: Option<usize>,
    /// The shaping weights psi (AerrorEKF_SH).
    pub shaping: Option<Shaping>,
    /// The augmented shaping filter (…_SHaug).
    pub augmented: Option<AugmentedShaping>,
}

impl OwnOptions {
    /// Which kind these are.
    pub fn kind(&self) -> OptionsKind {
        match self {
            Self::None => OptionsKind::None,
            Self::ErrorState(_) => OptionsKind::ErrorState,
            Self::Unscented(_) => OptionsKind::Unscented,
            Self::ReadingTimes(_) => OptionsKind::ReadingTimes,
        }
    }
}

impl ObserverOptions {
    /// The errorEKF family's add-ons, or why these options are another
    /// family's.
    pub fn error_state(&self) -> Result<&ErrorStateOptions, String> {
        match &self.own {
            OwnOptions::ErrorState(o) => Ok(o),
            other => Err(mismatch(OptionsKind::ErrorState, other)),
        }
    }

    /// The errorEKF family's add-ons to change (`None` for another
    /// family's options).
    pub fn error_state_mut(&mut self) -> Option<&mut ErrorStateOptions> {
        match &mut self.own {
            OwnOptions::ErrorState(o) => Some(o),
            _ => None,
        }
    }

    /// The UKF's parameters, or why these options are another family's.
    pub fn unscented(&self) -> Result<UnscentedParameters, String> {
        match &self.own {
            OwnOptions::Unscented(u) => Ok(*u),
            other => Err(mismatch(OptionsKind::Unscented, other)),
        }
    }

    /// CEKF's reading times, or why these options are another family's.
    pub fn reading_times(&self) -> Result<&ReadingTimes, String> {
        match &self.own {
            OwnOptions::ReadingTimes(t) => Ok(t),
            other => Err(mismatch(OptionsKind::ReadingTimes, other)),
        }
    }
}

/// A constructor given another family's options (a caller's mistake,
/// reported as the method's error instead of a panic).
fn mismatch(wanted: OptionsKind, given: &OwnOptions) -> String {
    format!(
        "the method takes the options {wanted:?}, given {:?}",
        given.kind()
    )
}
