//! The paper's mechanisms (Section 2, Tables 1-2) as linkage descriptions.

use super::{BarSpec, DofSpec, LinkageDescription, PointSpec};
use std::f64::consts::PI;

fn point(name: &str, x: f64, y: f64, fixed: bool) -> PointSpec {
    PointSpec {
        name: name.into(),
        x,
        y,
        fixed,
    }
}

fn bar(name: &str, from: &str, to: &str, mass: f64, length: Option<f64>) -> BarSpec {
    BarSpec {
        name: name.into(),
        from: from.into(),
        to: to.into(),
        mass,
        length,
    }
}

fn dof(bar: &str, angle: f64) -> DofSpec {
    DofSpec {
        bar: bar.into(),
        angle: Some(angle),
        velocity: 0.0,
        damping: 0.0,
        torque: 0.0,
    }
}

/// Four-bar linkage (1 DOF): ground A-B = 10 m, crank A-P1 (2 m, 2 kg),
/// coupler P1-P2 (8 m, 8 kg), rocker P2-B (5 m, 5 kg); crank at pi/3,
/// assembled with P2 above the x axis; gravity only.
pub fn four_bar() -> LinkageDescription {
    LinkageDescription {
        name: "four-bar".into(),
        gravity: [0.0, -9.81],
        points: vec![
            point("A", 0.0, 0.0, true),
            point("B", 10.0, 0.0, true),
            point("P1", 0.0, 2.0, false),
            point("P2", 10.0, 5.0, false),
        ],
        bars: vec![
            bar("crank", "A", "P1", 2.0, Some(2.0)),
            bar("coupler", "P1", "P2", 8.0, Some(8.0)),
            bar("rocker", "B", "P2", 5.0, Some(5.0)),
        ],
        bodies: vec![],
        dofs: vec![dof("crank", PI / 3.0)],
    }
}

/// Five-bar linkage (2 DOF): ground A-B = 3 m, left crank A-P1 (0.5 m,
/// 3 kg), left coupler P1-P2 (sqrt(4.25) m, 1 kg), right coupler P2-P3
/// (sqrt(10.25) m, 2 kg), right crank B-P3 (0.5 m, 3 kg); cranks at 0 and
/// pi; lengths are the distances of the initial points.
pub fn five_bar() -> LinkageDescription {
    LinkageDescription {
        name: "five-bar".into(),
        gravity: [0.0, -9.81],
        points: vec![
            point("A", 0.0, 0.0, true),
            point("B", 3.0, 0.0, true),
            point("P1", 0.5, 0.0, false),
            point("P2", 0.0, 2.0, false),
            point("P3", 2.5, 0.0, false),
        ],
        bars: vec![
            bar("left-crank", "A", "P1", 3.0, None),
            bar("left-coupler", "P1", "P2", 1.0, None),
            bar("right-coupler", "P2", "P3", 2.0, None),
            bar("right-crank", "B", "P3", 3.0, None),
        ],
        bodies: vec![],
        dofs: vec![dof("left-crank", 0.0), dof("right-crank", PI)],
    }
}

/// The preset names, in the order the UI lists them.
pub const NAMES: [&str; 2] = ["four-bar", "five-bar"];

/// The preset named `name`.
pub fn by_name(name: &str) -> Option<LinkageDescription> {
    match name {
        "four-bar" => Some(four_bar()),
        "five-bar" => Some(five_bar()),
        _ => None,
    }
}

/// The hand-tuned errorEKF plant noise (variance of the acceleration
/// noise, rad^2/s^4) of a preset: the same for every sensor set of a
/// mechanism (docs/ALGORITHMS.md, "Tuning constants").
pub fn tuned_plant_noise(name: &str) -> Option<f64> {
    match name {
        "four-bar" => Some(2.2907e-3),
        "five-bar" => Some(0.10996),
        _ => None,
    }
}

/// The plant-noise intensity (rad^2/s^3, a white acceleration noise per
/// DOF) of a force-free filter on a preset: the grid point `mbkf tune`
/// chooses on seed 1 of the preset's paper scenario (docs/RESULTS.md,
/// "Which observer").
pub fn tuned_intensity(preset: &str, method: &str) -> Option<f64> {
    let row = TUNED_INTENSITIES
        .iter()
        .find(|(p, m, _)| *p == preset && *m == method)?;
    Some(row.2)
}

/// (preset, method, intensity): `mbkf tune`'s choices.
pub const TUNED_INTENSITIES: &[(&str, &str, f64)] = &[
    ("four-bar", "errorEKF_CF", 3e-2),
    ("four-bar", "errorEKF_EJ", 3e-2),
    ("five-bar", "errorEKF_CF", 1.0),
    ("five-bar", "errorEKF_EJ", 1.0),
    ("four-bar", "DEKF", 3e-2),
    ("five-bar", "DEKF", 0.3),
    ("four-bar", "UKF", 3e-2),
    ("five-bar", "UKF", 1.0),
    ("four-bar", "CEKF", 3.0),
    ("five-bar", "CEKF", 100.0),
    ("four-bar", "CEKF_TR", 3.0),
    ("five-bar", "CEKF_TR", 100.0),
    ("four-bar", "SCKF", 3e-2),
    ("five-bar", "SCKF", 3e-1),
];

/// CEKF's and CEKF_TR's reading time `tau` (s; the reading intensity
/// `Rc = tau Rv`) for a sensor kind on a preset: the grid point `mbkf tune
/// --reading-time` chooses (docs/ALGORITHMS.md, "CEKF and CEKF_TR"). A
/// kind without a row has the literature's `Rc = Rv` (1 s).
pub fn tuned_reading_time(preset: &str, method: &str, kind: &str) -> Option<f64> {
    let row = TUNED_READING_TIMES
        .iter()
        .find(|(p, m, k, _)| *p == preset && *m == method && *k == kind)?;
    Some(row.3)
}

/// (preset, method, sensor kind, reading time in s): `mbkf tune
/// --reading-time`'s choices.
pub const TUNED_READING_TIMES: &[(&str, &str, &str, f64)] = &[
    // --sensors gyro-crank,gyro-coupler
    ("four-bar", "CEKF", "gyroscope", 100.0),
    ("five-bar", "CEKF", "gyroscope", 3e3),
    ("four-bar", "CEKF_TR", "gyroscope", 10.0),
    ("five-bar", "CEKF_TR", "gyroscope", 100.0),
    // --sensors accelerometers
    ("four-bar", "CEKF", "accelerometer", 1e5),
    ("five-bar", "CEKF", "accelerometer", 300.0),
    ("four-bar", "CEKF_TR", "accelerometer", 1e5),
    ("five-bar", "CEKF_TR", "accelerometer", 300.0),
    // --sensors as the one sensor {"kind": "markerVelocity", "point":
    // "P1", "axis": "y"} on the four-bar: the grid 0.1 s to 1e4 s by
    // decades with `filter.readingTime`, the time of least position RMSE
    // over 30 s (CEKF fails at 1 s). The other new kinds' best is the
    // literature's 1 s (docs/ALGORITHMS.md, "CEKF and CEKF_TR").
    ("four-bar", "CEKF", "markerVelocity", 10.0),
];

/// The plant noise `S` of the augmented shaping filter on each DOF's
/// acceleration noise state (rad^2/s^4) for a preset, the values used with
/// the paper's mechanisms (docs/ALGORITHMS.md, "The earlier shaping filter by state augmentation").
pub fn augmented_noise(name: &str) -> Option<Vec<f64>> {
    match name {
        "four-bar" => Some(vec![2.3428e-6]),
        "five-bar" => Some(vec![7.1105e-4, 2.1196e-4]),
        _ => None,
    }
}
