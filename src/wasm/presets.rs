//! `presets()`: everything a UI needs to generate its controls, from the
//! core's tables (mechanisms, named sensor sets, methods, the parameter
//! table of experiment/parameters.rs, model-error kinds, limits).

use crate::experiment::assembly::initial_state;
use crate::experiment::levels::{level_infos, LevelInfo};
use crate::experiment::parameters::{bar_error_parameters, parameters, Parameter};
use crate::experiment::run::MAX_HISTORY_POINTS;
use crate::experiment::scenario::{MAX_STEPS, MIN_STEPS};
use crate::model::linkage::{presets, Linkage, LinkageDescription, PointRef};
use crate::model::sensors::{self, SensorSpec};
use crate::observers::methods::ShapingAddOn;
use crate::observers::{Method, PAPER_METHODS};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
pub(crate) struct PresetsValue {
    mechanisms: Vec<MechanismInfo>,
    sensor_sets: Vec<SensorSetInfo>,
    sensor_kinds: Vec<SensorKindInfo>,
    methods: Vec<&'static str>,
    method_details: Vec<MethodInfo>,
    shaping_rules: Vec<RuleInfo>,
    parameters: Vec<Parameter>,
    levels: Vec<LevelInfo>,
    bar_error_parameters: Vec<Parameter>,
    model_error_kinds: Vec<ModelErrorKind>,
    limits: Limits,
}

#[derive(Serialize)]
struct RuleInfo {
    name: &'static str,
    description: &'static str,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Limits {
    max_steps: usize,
    min_steps: usize,
    max_history_points: usize,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MechanismInfo {
    name: String,
    /// For a list (the presets' table, `model/linkage/presets.rs`).
    label: &'static str,
    /// One of the paper's two mechanisms.
    in_paper: bool,
    /// The named sensor set to start from.
    default_sensors: &'static str,
    description: crate::model::linkage::LinkageDescription,
    plant_noise: f64,
    dofs: Vec<String>,
    bars: Vec<BarInfo>,
    points: Vec<PointInfo>,
    /// Coordinate labels, in the order of `q` and of `Motion.coordinates`.
    coordinates: Vec<String>,
    sensor_sets: Vec<NamedSensors>,
}

#[derive(Serialize)]
struct BarInfo {
    name: String,
    from: String,
    to: String,
    length: f64,
    mass: f64,
}

/// A point where the assembled linkage puts it (m).
#[derive(Serialize)]
pub(crate) struct PointInfo {
    name: String,
    x: f64,
    y: f64,
    fixed: bool,
}

/// Every described point at the positions `q` (for drawing).
pub(crate) fn points_at(
    description: &LinkageDescription,
    linkage: &Linkage,
    q: &[f64],
) -> Vec<PointInfo> {
    description
        .points
        .iter()
        .zip(&linkage.points)
        .map(|(p, r)| {
            let [x, y] = r.get(q, true);
            PointInfo {
                name: p.name.clone(),
                x,
                y,
                fixed: matches!(r, PointRef::Fixed(_)),
            }
        })
        .collect()
}

#[derive(Serialize)]
struct NamedSensors {
    name: &'static str,
    sensors: Vec<SensorSpec>,
}

#[derive(Serialize)]
struct SensorSetInfo {
    name: &'static str,
    label: &'static str,
    help: &'static str,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SensorKindInfo {
    kind: &'static str,
    label: &'static str,
    unit: &'static str,
    default_std: f64,
    fields: Vec<SensorField>,
}

#[derive(Serialize)]
struct SensorField {
    name: &'static str,
    label: &'static str,
    /// "integer" (a DOF index), "number", "bar" (a bar name), "point" (a
    /// point name), "choice" (one of `options`) or "boolean".
    #[serde(rename = "type")]
    ty: &'static str,
    /// The values of a "choice".
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    options: &'static [&'static str],
    unit: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    default: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<f64>,
    help: &'static str,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MethodInfo {
    name: &'static str,
    label: &'static str,
    description: &'static str,
    adapts: bool,
    shapes: bool,
    augmented: bool,
    in_paper: bool,
    /// Whether it estimates the force (else its rmse.force is "not estimated").
    estimates_force: bool,
    /// What its `filter.plantNoise` means (rad²/s⁴ or rad²/s³).
    plant_noise_unit: &'static str,
    /// Whether it has the fixed-interval smoother (scenario `smooth`).
    smooths: bool,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct ModelErrorKind {
    name: &'static str,
    label: &'static str,
    help: &'static str,
    parameters: Vec<&'static str>,
}

fn mechanism_info(name: &str) -> Option<MechanismInfo> {
    let preset = presets::preset(name)?;
    let description = (preset.describe)();
    let linkage = Linkage::new(&description).ok()?;
    let state = initial_state(&linkage, name).ok()?;
    let points = points_at(&description, &linkage, &state.q);
    let bars = linkage
        .bars
        .iter()
        .zip(&description.bars)
        .map(|(b, d)| BarInfo {
            name: b.name.clone(),
            from: d.from.clone(),
            to: d.to.clone(),
            length: b.length,
            mass: b.mass,
        })
        .collect();
    let sensor_sets = sensors::SET_NAMES
        .iter()
        .filter_map(|&set| {
            sensors::named_set(set, &linkage)
                .ok()
                .map(|sensors| NamedSensors { name: set, sensors })
        })
        .collect();
    Some(MechanismInfo {
        name: name.to_string(),
        label: preset.label,
        in_paper: preset.in_paper,
        default_sensors: preset.default_sensors,
        plant_noise: preset.plant_noise,
        dofs: linkage
            .dofs
            .iter()
            .map(|d| linkage.bars[d.bar].name.clone())
            .collect(),
        bars,
        points,
        coordinates: linkage.coordinate_labels(),
        sensor_sets,
        description,
    })
}

pub(crate) fn presets_value() -> PresetsValue {
    let std_field = |default: f64, unit: &'static str| SensorField {
        options: &[],
        name: "std",
        label: "Noise std",
        ty: "number",
        unit,
        default: Some(default),
        min: Some(0.0),
        help:
            "Standard deviation of the reading noise (> 0); default: docs/ALGORITHMS.md, Sensors.",
    };
    let bar_field = SensorField {
        options: &[],
        name: "bar",
        label: "Bar",
        ty: "bar",
        unit: "",
        default: None,
        min: None,
        help: "The name of the bar carrying the sensor.",
    };
    PresetsValue {
        mechanisms: presets::NAMES.iter().filter_map(|n| mechanism_info(n)).collect(),
        sensor_sets: vec![
            SensorSetInfo { name: "encoder", label: "Encoder on each crank", help: "The angle of every DOF (rad)." },
            SensorSetInfo { name: "gyro-crank", label: "Gyroscope on each crank", help: "The angular velocity of every DOF bar (rad/s)." },
            SensorSetInfo { name: "gyro-coupler", label: "Gyroscope on each coupler", help: "The angular velocity of the bar hinged at each crank's tip (rad/s)." },
            SensorSetInfo { name: "accelerometers", label: "Accelerometers at each crank tip", help: "Normal and longitudinal specific force at each crank's tip (m/s^2)." },
        ],
        sensor_kinds: vec![
            SensorKindInfo {
                kind: "encoder",
                label: "Encoder",
                unit: "rad",
                default_std: sensors::ENCODER_STD,
                fields: vec![
                    SensorField { options: &[], name: "dof", label: "DOF", ty: "integer", unit: "", default: Some(0.0), min: Some(0.0), help: "The index (0-based) of the DOF whose angle is read." },
                    std_field(sensors::ENCODER_STD, "rad"),
                ],
            },
            SensorKindInfo {
                kind: "gyroscope",
                label: "Gyroscope",
                unit: "rad/s",
                default_std: sensors::GYROSCOPE_STD,
                fields: vec![
                    SensorField { help: "The bar whose angular velocity is read.", ..bar_field },
                    std_field(sensors::GYROSCOPE_STD, "rad/s"),
                ],
            },
            SensorKindInfo {
                kind: "accelerometer",
                label: "Accelerometer",
                unit: "m/s^2",
                default_std: sensors::ACCELEROMETER_STD,
                fields: vec![
                    SensorField { options: &[], name: "bar", label: "Bar", ty: "bar", unit: "", default: None, min: None, help: "The bar carrying the accelerometer." },
                    SensorField { options: &[], name: "distance", label: "Distance", ty: "number", unit: "m", default: None, min: Some(0.0), help: "From the bar's `from` point, between 0 and the bar's length." },
                    SensorField { options: &[], name: "offsetAcross", label: "Offset across", ty: "number", unit: "m", default: Some(0.0), min: None, help: "Normal to the bar, +90 degrees from its direction (0: on the bar's line)." },
                    SensorField { options: &[], name: "axisAngle", label: "Axis angle", ty: "number", unit: "rad", default: Some(0.0), min: None, help: "The axis from the bar direction: 0 along the bar, pi/2 normal to it." },
                    SensorField { options: &[], name: "gravity", label: "Gravity", ty: "boolean", unit: "", default: None, min: None, help: "On (default): the specific force, which reads -g at rest; off: the kinematic acceleration only." },
                    std_field(sensors::ACCELEROMETER_STD, "m/s^2"),
                ],
            },
            SensorKindInfo {
                kind: "inclinometer",
                label: "Inclinometer",
                unit: "rad",
                default_std: sensors::INCLINOMETER_STD,
                fields: vec![
                    SensorField { help: "The bar whose absolute angle is read (from its `from` point to its `to` point, from +x).", ..bar_field },
                    std_field(sensors::INCLINOMETER_STD, "rad"),
                ],
            },
            SensorKindInfo {
                kind: "marker",
                label: "Marker (position)",
                unit: "m",
                default_std: sensors::MARKER_STD,
                fields: vec![
                    SensorField { options: &[], name: "point", label: "Point", ty: "point", unit: "", default: None, min: None, help: "The point whose coordinate is read (a camera marker, a linear encoder)." },
                    SensorField { options: &["x", "y"], name: "axis", label: "Axis", ty: "choice", unit: "", default: None, min: None, help: "The coordinate read: x or y." },
                    std_field(sensors::MARKER_STD, "m"),
                ],
            },
            SensorKindInfo {
                kind: "markerVelocity",
                label: "Marker velocity",
                unit: "m/s",
                default_std: sensors::MARKER_VELOCITY_STD,
                fields: vec![
                    SensorField { options: &[], name: "point", label: "Point", ty: "point", unit: "", default: None, min: None, help: "The point whose velocity is read." },
                    SensorField { options: &["x", "y"], name: "axis", label: "Axis", ty: "choice", unit: "", default: None, min: None, help: "The velocity component read: x or y." },
                    std_field(sensors::MARKER_VELOCITY_STD, "m/s"),
                ],
            },
            SensorKindInfo {
                kind: "angularAccelerometer",
                label: "Angular accelerometer",
                unit: "rad/s^2",
                default_std: sensors::ANGULAR_ACCELEROMETER_STD,
                fields: vec![
                    SensorField { help: "The bar whose angular acceleration is read.", ..bar_field },
                    std_field(sensors::ANGULAR_ACCELEROMETER_STD, "rad/s^2"),
                ],
            },
        ],
        // The paper's three (the default scenario's); methodDetails lists every method.
        methods: PAPER_METHODS.iter().map(|m| m.name()).collect(),
        method_details: Method::all()
            .map(|m| {
                let spec = m.spec();
                MethodInfo {
                    name: spec.name,
                    label: spec.label,
                    description: spec.description,
                    adapts: spec.adaptation,
                    shapes: spec.shaping != ShapingAddOn::None,
                    augmented: spec.shaping == ShapingAddOn::Augmented,
                    in_paper: m.in_paper(),
                    estimates_force: spec.estimates_force,
                    plant_noise_unit: spec.plant_noise_unit,
                    smooths: m.smooths(),
                }
            })
            .collect(),
        shaping_rules: crate::filter::SHAPING_RULES
            .iter()
            .map(|r| RuleInfo {
                name: r.name,
                description: r.description,
            })
            .collect(),
        parameters: parameters(),
        levels: level_infos(),
        bar_error_parameters: bar_error_parameters(),
        model_error_kinds: vec![
            ModelErrorKind { name: "gravity", label: "Gravity", help: "The model's gravity differs from the true one.", parameters: vec!["modelErrors.gravity"] },
            ModelErrorKind { name: "initialAngle", label: "Initial angle", help: "The model starts at wrong angles.", parameters: vec!["modelErrors.initialAngle"] },
            ModelErrorKind { name: "initialVelocity", label: "Initial velocity", help: "The model starts at wrong angular velocities.", parameters: vec!["modelErrors.initialVelocity"] },
            ModelErrorKind { name: "bars", label: "Bar mass and length", help: "Bars of the model with wrong mass or length: entries {bar, massScale, lengthScale} of modelErrors.bars.", parameters: vec!["modelErrors.bars"] },
            ModelErrorKind { name: "damping", label: "Unmodelled damping", help: "Friction in the real mechanism that the model lacks.", parameters: vec!["modelErrors.damping"] },
            ModelErrorKind { name: "torque", label: "Unmodelled torque", help: "A constant torque in the real mechanism that the model lacks.", parameters: vec!["modelErrors.torque"] },
            ModelErrorKind {
                name: "onset",
                label: "Fault during the run",
                help: "Damping and torque that appear in the real mechanism at a given time (to watch the adaptation).",
                parameters: vec!["modelErrors.onset.time", "modelErrors.onset.damping", "modelErrors.onset.torque"],
            },
        ],
        limits: Limits { max_steps: MAX_STEPS, min_steps: MIN_STEPS, max_history_points: MAX_HISTORY_POINTS },
    }
}
