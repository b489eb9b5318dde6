//! The methods' tuned values per preset, keyed by [`Method`]: what a
//! scenario on a preset runs with when it does not set `filter.plantNoise`,
//! `filter.shAugNoise` or `filter.readingTime` (docs/ALGORITHMS.md,
//! "Tuning constants" and "Tuning the plant noise: the same search for
//! every method"). The preset table (`model/linkage/presets.rs`) holds the
//! mechanisms; the numbers a method was tuned to are here, beside it.
//!
//! A preset is named as in `PRESETS`; a name without a row has no tuned
//! value (a custom linkage gives its own).

use super::{Method, PlantNoiseMeaning};
use crate::model::sensors::SensorKind;

/// The errorEKF family's plant noise (rad^2/s^4), one value per preset for
/// every method of [`PlantNoiseMeaning::RandomWalk`] (the adaptive ones'
/// start): MBDE's hand-tuned values for the paper's, `mbkf tune --method
/// errorEKF --mechanism P` for the others (docs/RESULTS.md, "The presets
/// beyond the paper's").
pub const RANDOM_WALK: &[(&str, f64)] = &[
    ("four-bar", 2.2907e-3),
    ("five-bar", 0.10996),
    ("pendulum", 3e-3),
    ("crank-rocker", 1e-2),
    ("heavy-five-bar", 0.1),
    ("disc-crank-four-bar", 1e-3),
    ("watt-six-bar", 3e-3),
    // The sliders' presets, `mbkf tune --method errorEKF --mechanism P`
    // (encoder, 2026-12-24): the offset slider-crank's DOF is the piston's
    // displacement, its plant noise in m^2/s^4.
    ("slider-crank", 3e-2),
    ("offset-slider-crank", 1e-3),
    ("inverted-slider-crank", 1e-1),
];

/// The errorEKF family's plant noise (rad^2/s^4) on `preset`: the same for
/// every sensor set of a mechanism.
pub fn random_walk(preset: &str) -> Option<f64> {
    RANDOM_WALK
        .iter()
        .find(|(p, _)| *p == preset)
        .map(|row| row.1)
}

/// The augmented shaping filter's `S` per DOF (rad^2/s^4), the values used
/// with the paper's mechanisms (docs/ALGORITHMS.md, "The earlier shaping
/// filter by state augmentation"); a preset without a row takes the plant
/// noise on every DOF (as a custom linkage).
pub const AUGMENTED_NOISE: &[(&str, &[f64])] = &[
    ("four-bar", &[2.3428e-6]),
    ("five-bar", &[7.1105e-4, 2.1196e-4]),
];

/// The augmented shaping filter's `S` per DOF on `preset`, if it has its
/// own.
pub fn augmented_noise(preset: &str) -> Option<Vec<f64>> {
    AUGMENTED_NOISE
        .iter()
        .find(|(p, _)| *p == preset)
        .map(|row| row.1.to_vec())
}

/// The plant-noise intensity (rad^2/s^3, a white acceleration noise per
/// DOF) of a method of [`PlantNoiseMeaning::Intensity`] on a preset: the
/// grid point `mbkf tune` chooses on seed 1 of the preset's paper scenario
/// (docs/RESULTS.md, "Which observer").
pub fn intensity(preset: &str, method: Method) -> Option<f64> {
    INTENSITIES
        .iter()
        .find(|(p, m, _)| *p == preset && *m == method)
        .map(|row| row.2)
}

/// The plant noise `method` runs with on `preset`, in its meaning.
pub fn plant_noise(preset: &str, method: Method) -> Option<f64> {
    match method.spec().plant_noise {
        PlantNoiseMeaning::RandomWalk => random_walk(preset),
        PlantNoiseMeaning::Intensity => intensity(preset, method),
    }
}

/// (preset, method, intensity): `mbkf tune`'s choices.
pub const INTENSITIES: &[(&str, Method, f64)] = &[
    ("four-bar", Method::ErrorEkfCf, 3e-2),
    ("four-bar", Method::ErrorEkfEj, 3e-2),
    ("five-bar", Method::ErrorEkfCf, 1.0),
    ("five-bar", Method::ErrorEkfEj, 1.0),
    ("four-bar", Method::Dekf, 3e-2),
    ("five-bar", Method::Dekf, 0.3),
    ("four-bar", Method::Ukf, 3e-2),
    ("five-bar", Method::Ukf, 1.0),
    ("four-bar", Method::Cekf, 3.0),
    ("five-bar", Method::Cekf, 100.0),
    ("four-bar", Method::CekfTr, 3.0),
    ("five-bar", Method::CekfTr, 100.0),
    ("four-bar", Method::Sckf, 3e-2),
    ("five-bar", Method::Sckf, 3e-1),
    // The presets beyond the paper's: `mbkf tune --method M --mechanism P`
    // (encoder, seed 1; docs/RESULTS.md, "The presets beyond the paper's").
    ("pendulum", Method::ErrorEkfCf, 1e-1),
    ("pendulum", Method::ErrorEkfEj, 1e-1),
    ("pendulum", Method::Dekf, 1e-1),
    ("pendulum", Method::Ukf, 1e-1),
    ("pendulum", Method::Cekf, 10.0),
    ("pendulum", Method::CekfTr, 10.0),
    ("pendulum", Method::Sckf, 3e-2),
    ("crank-rocker", Method::ErrorEkfCf, 3e-1),
    ("crank-rocker", Method::ErrorEkfEj, 1e-1),
    ("crank-rocker", Method::Dekf, 1e-1),
    ("crank-rocker", Method::Ukf, 1e-1),
    ("crank-rocker", Method::Cekf, 30.0),
    ("crank-rocker", Method::CekfTr, 30.0),
    ("crank-rocker", Method::Sckf, 1e-1),
    ("heavy-five-bar", Method::ErrorEkfCf, 1.0),
    ("heavy-five-bar", Method::ErrorEkfEj, 1.0),
    ("heavy-five-bar", Method::Dekf, 0.3),
    ("heavy-five-bar", Method::Ukf, 1.0),
    ("heavy-five-bar", Method::Cekf, 100.0),
    ("heavy-five-bar", Method::CekfTr, 100.0),
    ("heavy-five-bar", Method::Sckf, 3e-1),
    ("disc-crank-four-bar", Method::ErrorEkfCf, 3e-2),
    ("disc-crank-four-bar", Method::ErrorEkfEj, 3e-2),
    ("disc-crank-four-bar", Method::Dekf, 3e-2),
    ("disc-crank-four-bar", Method::Ukf, 3e-2),
    ("disc-crank-four-bar", Method::Cekf, 3.0),
    ("disc-crank-four-bar", Method::CekfTr, 3.0),
    ("disc-crank-four-bar", Method::Sckf, 3e-2),
    ("watt-six-bar", Method::ErrorEkfCf, 1e-1),
    ("watt-six-bar", Method::ErrorEkfEj, 3e-2),
    ("watt-six-bar", Method::Dekf, 3e-2),
    ("watt-six-bar", Method::Ukf, 3e-2),
    ("watt-six-bar", Method::Cekf, 3.0),
    ("watt-six-bar", Method::CekfTr, 3.0),
    ("watt-six-bar", Method::Sckf, 1e-1),
    // The sliders' presets: `mbkf tune --method M --mechanism P` (encoder,
    // seed 1, 2026-12-24); the offset slider-crank's in m^2/s^3.
    ("slider-crank", Method::ErrorEkfCf, 3e-1),
    ("slider-crank", Method::ErrorEkfEj, 3e-1),
    ("slider-crank", Method::Dekf, 3e-1),
    ("slider-crank", Method::Ukf, 3e-1),
    ("slider-crank", Method::Cekf, 30.0),
    ("slider-crank", Method::CekfTr, 30.0),
    ("slider-crank", Method::Sckf, 3e-1),
    ("offset-slider-crank", Method::ErrorEkfCf, 1e-2),
    ("offset-slider-crank", Method::ErrorEkfEj, 1e-2),
    ("offset-slider-crank", Method::Dekf, 1e-2),
    ("offset-slider-crank", Method::Ukf, 1e-2),
    ("offset-slider-crank", Method::Cekf, 1.0),
    ("offset-slider-crank", Method::CekfTr, 1.0),
    ("offset-slider-crank", Method::Sckf, 1e-2),
    ("inverted-slider-crank", Method::ErrorEkfCf, 1.0),
    ("inverted-slider-crank", Method::ErrorEkfEj, 3e-1),
    ("inverted-slider-crank", Method::Dekf, 1.0),
    ("inverted-slider-crank", Method::Ukf, 3e-1),
    ("inverted-slider-crank", Method::Cekf, 100.0),
    ("inverted-slider-crank", Method::CekfTr, 100.0),
    ("inverted-slider-crank", Method::Sckf, 1.0),
];

/// CEKF's and CEKF_TR's reading time `tau` (s; the reading intensity
/// `Rc = tau Rv`) for a sensor kind on a preset: the grid point `mbkf tune
/// --reading-time` chooses (docs/ALGORITHMS.md, "CEKF and CEKF_TR"). A
/// kind without a row has the literature's `Rc = Rv` (1 s).
pub fn reading_time(preset: &str, method: Method, kind: SensorKind) -> Option<f64> {
    READING_TIMES
        .iter()
        .find(|(p, m, k, _)| *p == preset && *m == method && *k == kind)
        .map(|row| row.3)
}

/// (preset, method, sensor kind, reading time in s): `mbkf tune
/// --reading-time`'s choices.
pub const READING_TIMES: &[(&str, Method, SensorKind, f64)] = &[
    // --sensors gyro-crank,gyro-coupler
    ("four-bar", Method::Cekf, SensorKind::Gyroscope, 100.0),
    ("five-bar", Method::Cekf, SensorKind::Gyroscope, 3e3),
    ("four-bar", Method::CekfTr, SensorKind::Gyroscope, 10.0),
    ("five-bar", Method::CekfTr, SensorKind::Gyroscope, 100.0),
    // --sensors accelerometers
    ("four-bar", Method::Cekf, SensorKind::Accelerometer, 1e5),
    ("five-bar", Method::Cekf, SensorKind::Accelerometer, 300.0),
    ("four-bar", Method::CekfTr, SensorKind::Accelerometer, 1e5),
    ("five-bar", Method::CekfTr, SensorKind::Accelerometer, 300.0),
    // --sensors as the one marker-velocity sensor on point P1, axis y,
    // on the four-bar: the grid 0.1 s to 1e4 s by
    // decades with `filter.readingTime`, the time of least position RMSE
    // over 30 s (CEKF fails at 1 s). The other new kinds' best is the
    // literature's 1 s (docs/ALGORITHMS.md, "CEKF and CEKF_TR").
    ("four-bar", Method::Cekf, SensorKind::MarkerVelocity, 10.0),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::linkage::presets::NAMES;
    use crate::observers::OptionsKind;

    /// Every row names a preset of the table (a renamed preset would
    /// silently lose its values).
    #[test]
    fn every_row_names_a_preset() {
        let presets = RANDOM_WALK.iter().map(|r| r.0);
        let presets = presets.chain(AUGMENTED_NOISE.iter().map(|r| r.0));
        let presets = presets.chain(INTENSITIES.iter().map(|r| r.0));
        for p in presets.chain(READING_TIMES.iter().map(|r| r.0)) {
            assert!(NAMES.contains(&p), "{p} is not a preset");
        }
    }

    /// A value is keyed by the family it belongs to: an intensity by a
    /// method of that meaning, a reading time by a method that takes
    /// reading times; and each key once (the lookup takes the first row).
    #[test]
    fn every_row_is_its_methods_and_once() {
        for (i, (p, m, _)) in INTENSITIES.iter().enumerate() {
            assert_eq!(
                m.spec().plant_noise,
                PlantNoiseMeaning::Intensity,
                "{p} {m:?}"
            );
            assert!(
                !INTENSITIES[..i].iter().any(|r| r.0 == *p && r.1 == *m),
                "{p} {m:?} twice"
            );
        }
        for (i, (p, m, k, _)) in READING_TIMES.iter().enumerate() {
            assert_eq!(m.spec().options, OptionsKind::ReadingTimes, "{p} {m:?}");
            let twice = READING_TIMES[..i]
                .iter()
                .any(|r| (r.0, r.1, r.2) == (*p, *m, *k));
            assert!(!twice, "{p} {m:?} {k:?} twice");
        }
    }

    /// The lookups read the rows: a value from each table.
    #[test]
    fn the_lookups_find_their_rows() {
        assert_eq!(random_walk("five-bar"), Some(0.10996));
        assert_eq!(
            augmented_noise("five-bar"),
            Some(vec![7.1105e-4, 2.1196e-4])
        );
        assert_eq!(augmented_noise("pendulum"), None);
        assert_eq!(intensity("crank-rocker", Method::ErrorEkfCf), Some(3e-1));
        assert_eq!(intensity("crank-rocker", Method::ErrorEkfEj), Some(1e-1));
        assert_eq!(
            plant_noise("four-bar", Method::AerrorEkfSh),
            Some(2.2907e-3)
        );
        assert_eq!(plant_noise("four-bar", Method::Cekf), Some(3.0));
        assert_eq!(
            reading_time("five-bar", Method::CekfTr, SensorKind::Gyroscope),
            Some(100.0)
        );
        assert_eq!(
            reading_time("five-bar", Method::CekfTr, SensorKind::Encoder),
            None
        );
    }
}
