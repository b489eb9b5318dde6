//! `presets()`: everything a UI needs to generate its controls, from the
//! core's tables (mechanisms, named sensor sets, methods, the parameter
//! table of experiment/parameters.rs, model-error kinds, limits).

use crate::experiment::assembly::initial_state;
use crate::experiment::levels::{level_infos, LevelInfo};
use crate::experiment::parameters::{bar_error_parameters, parameters, Parameter};
use crate::experiment::run::MAX_HISTORY_POINTS;
use crate::experiment::scenario::{MAX_STEPS, MIN_STEPS};
use crate::model::linkage::{presets, Linkage, LinkageDescription, PointRef};
use crate::model::sensors::{self, SensorField, SensorSpec};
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
    /// Each DOF's kind: `angle` (rad, N m) or `slider` (m, N).
    dof_kinds: Vec<&'static str>,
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
    fields: &'static [SensorField],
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
    let sensor_sets = sensors::all_set_names()
        .filter_map(|set| {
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
        plant_noise: crate::observers::tuned::random_walk(name)?,
        dofs: linkage.dofs.iter().map(|d| d.name.clone()).collect(),
        dof_kinds: linkage.dofs.iter().map(|d| d.kind.name()).collect(),
        bars,
        points,
        coordinates: linkage.coordinate_labels(),
        sensor_sets,
        description,
    })
}

pub(crate) fn presets_value() -> PresetsValue {
    PresetsValue {
        mechanisms: presets::NAMES.iter().filter_map(|n| mechanism_info(n)).collect(),
        sensor_sets: vec![
            SensorSetInfo { name: "encoder", label: "Encoder on each crank", help: "The position of every DOF: a bar's angle (rad), a slider's displacement (m)." },
            SensorSetInfo { name: "gyro-crank", label: "Gyroscope on each crank", help: "The angular velocity of every DOF bar (rad/s)." },
            SensorSetInfo { name: "gyro-coupler", label: "Gyroscope on each coupler", help: "The angular velocity of the bar hinged at each crank's tip (rad/s)." },
            SensorSetInfo { name: "accelerometers", label: "Accelerometers at each crank tip", help: "Normal and longitudinal specific force at each crank's tip (m/s^2)." },
        ],
        // One row per kind of the sensor catalogue (model/sensors/catalogue.rs).
        sensor_kinds: sensors::CATALOGUE
            .iter()
            .map(|r| SensorKindInfo {
                kind: r.name,
                label: r.label,
                unit: r.unit,
                default_std: r.default_std,
                fields: r.fields,
            })
            .collect(),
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
                    plant_noise_unit: spec.plant_noise.unit(),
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
            ModelErrorKind { name: "initialAngle", label: "Initial position", help: "The model starts at wrong positions (angles, or slider displacements).", parameters: vec!["modelErrors.initialAngle"] },
            ModelErrorKind { name: "initialVelocity", label: "Initial velocity", help: "The model starts at wrong velocities (angular, or along a slider's guide).", parameters: vec!["modelErrors.initialVelocity"] },
            ModelErrorKind { name: "bars", label: "Bar mass and length", help: "Bars of the model with wrong mass or length: entries {bar, massScale, lengthScale} of modelErrors.bars.", parameters: vec!["modelErrors.bars"] },
            ModelErrorKind { name: "damping", label: "Unmodelled damping", help: "Friction in the real mechanism that the model lacks.", parameters: vec!["modelErrors.damping"] },
            ModelErrorKind { name: "torque", label: "Unmodelled torque or force", help: "A constant torque (a force at a slider DOF) in the real mechanism that the model lacks.", parameters: vec!["modelErrors.torque"] },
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
