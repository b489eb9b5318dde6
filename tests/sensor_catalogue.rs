//! The places a sensor kind touches. A new kind is its file in
//! `src/model/sensors/` (its noise, `ROW`, checks, reading, tangent and
//! label), its row in `CATALOGUE`, its `SensorKind` and `SensorSpec`
//! variants, and the arms the compiler then asks for inside
//! `src/model/sensors/` (the matches there have no catch-all). These tests
//! hold every front end to the catalogue: the file, the row's values, the
//! scenario's schema and parser, CEKF's reading times, the editor's fields
//! (which `presets().sensorKinds` serializes; tests/wasm.rs checks its
//! kinds), and that no file outside the sensors room dispatches on kinds.
//! A field of a new type is also the list in `kind.rs` (`SensorField`),
//! `spec_from_fields` below, and the page's form (www/js/sensor-list.js).

use mbkf::experiment::scenario::{json_schema, Mechanism, Scenario, Sensors};
use mbkf::model::linkage::{presets, Linkage};
use mbkf::model::sensors::{SensorKind, SensorSet, SensorSpec, CATALOGUE, SENSOR_KINDS};
use mbkf::observers::cekf::ReadingTimes;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `markerVelocity` -> `marker_velocity`.
fn snake(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_uppercase() {
            out.push('_');
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// Whether a kind sits on a slider (a field of type "slider"): its specs
/// are built on the slider-crank, the others on the four-bar.
fn on_a_slider(kind: SensorKind) -> bool {
    kind.row().fields.iter().any(|f| f.ty == "slider")
}

/// A spec of each kind from the editor's fields alone (`std` left out, so
/// it takes its default), on the four-bar or, on a slider, the
/// slider-crank.
fn spec_from_fields(kind: SensorKind) -> Value {
    let row = kind.row();
    let mut v = json!({ "kind": row.name });
    for f in row.fields.iter().filter(|f| f.name != "std") {
        let value = match f.ty {
            "integer" => json!(0),
            "bar" => json!("crank"),
            "point" => json!("P1"),
            "slider" => json!("piston"),
            "choice" => json!(f.options[0]),
            "boolean" => json!(true),
            "number" => json!(f.default.unwrap_or(1.0)),
            other => panic!("{}: a field of unknown type {other}", row.name),
        };
        v[f.name] = value;
    }
    v
}

#[test]
fn every_row_has_its_file_and_its_values() {
    let room = Path::new(ROOT).join("src/model/sensors");
    for row in &CATALOGUE {
        let file = room.join(format!("{}.rs", snake(row.name)));
        let text = std::fs::read_to_string(&file)
            .unwrap_or_else(|_| panic!("{}: no file {}", row.name, file.display()));
        assert!(
            text.contains("pub const ROW: KindRow")
                && text.contains(&format!("name: \"{}\",", row.name)),
            "{}: its file holds its row",
            row.name
        );
        assert!(
            !row.label.is_empty() && !row.unit.is_empty(),
            "{}",
            row.name
        );
        assert!(
            row.default_std > 0.0 && row.default_std.is_finite(),
            "{}",
            row.name
        );
        assert!(row.reading_time > 0.0, "{}", row.name);
        assert!(row.derivative_order <= 2, "{}", row.name);
        // The editor's last field is the noise, with the row's default.
        let std = row.fields.last().expect("a kind has fields");
        assert_eq!(
            (std.name, std.default, std.unit),
            ("std", Some(row.default_std), row.unit),
            "{}",
            row.name
        );
    }
    // Every other file of the room is one of its shared parts.
    let kinds: Vec<String> = CATALOGUE.iter().map(|r| snake(r.name)).collect();
    for entry in std::fs::read_dir(&room).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let stem = name.trim_end_matches(".rs");
        let shared = ["mod", "kind", "catalogue", "spec", "jacobian", "sets"].contains(&stem);
        assert!(
            shared || kinds.iter().any(|k| k == stem),
            "src/model/sensors/{name} is neither a kind's file nor a shared part"
        );
    }
}

#[test]
fn every_kind_is_in_the_schema_and_the_parser() {
    let schema = json_schema();
    let in_schema: Vec<&str> = schema["$defs"]["SensorSpec"]["oneOf"]
        .as_array()
        .expect("SensorSpec is one of its kinds")
        .iter()
        .map(|k| k["properties"]["kind"]["const"].as_str().unwrap())
        .collect();
    assert_eq!(in_schema, SENSOR_KINDS);
    let names: Vec<&str> = SensorKind::all().map(SensorKind::name).collect();
    assert_eq!(names, SENSOR_KINDS);
    // The scenario parser names every kind when it meets an unknown one.
    let text = r#"{"sensors": [{"kind": "sonar"}]}"#;
    let message = Scenario::from_json(text).unwrap_err().to_string();
    for name in SENSOR_KINDS {
        assert!(message.contains(&format!("`{name}`")), "{name}: {message}");
    }
}

/// The editor's fields make a sensor the core accepts, of the row's kind,
/// unit, order and default noise, with a label; and CEKF reads its row's
/// reading time for it.
#[test]
fn every_kind_is_built_from_its_fields() {
    let four_bar = Linkage::new(&(presets::preset("four-bar").unwrap().describe)()).unwrap();
    let slider_crank = Linkage::new(&presets::slider_crank()).unwrap();
    assert!(SensorKind::all().any(on_a_slider));
    for kind in SensorKind::all() {
        let row = kind.row();
        let spec: SensorSpec = serde_json::from_value(spec_from_fields(kind))
            .unwrap_or_else(|e| panic!("{}: {e}", row.name));
        assert_eq!(spec.sensor_kind(), kind);
        assert_eq!(spec.kind(), row.name);
        assert_eq!(spec.unit(), row.unit);
        assert_eq!(spec.derivative_order(), row.derivative_order);
        assert_eq!(spec.std(), row.default_std, "{}", row.name);
        assert!(!spec.label().is_empty(), "{}", row.name);
        let (l, mechanism) = if on_a_slider(kind) {
            (&slider_crank, "slider-crank")
        } else {
            (&four_bar, "four-bar")
        };
        let set = SensorSet::new(std::slice::from_ref(&spec), l, [0.0, -9.81]);
        assert!(set.is_ok(), "{}: {:?}", row.name, set.err());
        let sc = Scenario {
            mechanism: Mechanism::Preset(mechanism.into()),
            sensors: Sensors::Custom(vec![spec.clone()]),
            ..Scenario::default()
        };
        assert_eq!(
            serde_json::to_value(&sc).unwrap()["sensors"][0]["kind"],
            row.name
        );
        assert_eq!(ReadingTimes::default().of(&spec), row.reading_time);
        let one = ReadingTimes::all(2.0).with(kind, 5.0);
        assert_eq!(one.of(&spec), 5.0, "{}", row.name);
        for other in SensorKind::all().filter(|&k| k != kind) {
            assert_eq!(
                one.of_kind(other),
                2.0,
                "{} beside {}",
                other.name(),
                row.name
            );
        }
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The text of `text` after the braces that open at `at` (or `text[at..]`
/// when none open there).
fn after_braces(text: &str, at: usize) -> &str {
    let rest = &text[at..];
    if !rest.trim_start().starts_with('{') {
        return rest;
    }
    let mut depth = 0;
    for (i, c) in rest.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return &rest[i + 1..];
                }
            }
            _ => {}
        }
    }
    ""
}

/// Outside `src/model/sensors/` no code dispatches on a sensor's kind: no
/// `SensorSpec::Kind {..} =>` arm or `|` alternative, no `matches!` on a
/// variant, no glob of the variants, and no kind's JSON name as a string
/// (a comparison with `kind()`). `encoder` is also a named set's name, so
/// only the other kinds' names are looked for. A spec is still built (and,
/// where its kind is known, taken apart with `let .. else`) anywhere.
#[test]
fn no_file_outside_the_sensors_room_dispatches_on_kinds() {
    let mut files = Vec::new();
    rust_files(&Path::new(ROOT).join("src"), &mut files);
    let room = Path::new(ROOT).join("src/model/sensors");
    let mut found = Vec::new();
    for file in files.iter().filter(|f| !f.starts_with(&room)) {
        let text = std::fs::read_to_string(file).unwrap();
        let shown = file.strip_prefix(ROOT).unwrap().display().to_string();
        let glob_or_matches = text.contains("SensorSpec::*")
            || text
                .lines()
                .any(|l| l.contains("matches!(") && l.contains("SensorSpec::"));
        if glob_or_matches {
            found.push(format!(
                "{shown}: a glob or matches! of SensorSpec's variants"
            ));
        }
        for (at, _) in text.match_indices("SensorSpec::") {
            let name_end = text[at + 12..]
                .find(|c: char| !c.is_alphanumeric() && c != '_')
                .map_or(text.len(), |n| at + 12 + n);
            let variant = &text[at + 12..name_end];
            if SensorKind::all().all(|k| !k.name().eq_ignore_ascii_case(variant)) {
                continue;
            }
            let rest = after_braces(&text, name_end);
            let fields = &text[name_end..text.len() - rest.len()];
            let next = rest.trim_start();
            // A pattern: an arm, an alternative, or a rest `..` outside a
            // `let .. else` (a spec built with fields never has `..`).
            let arm = next.starts_with("=>") || next.starts_with('|');
            if arm || (fields.contains("..") && !next.starts_with('=')) {
                found.push(format!("{shown}: a match arm on SensorSpec::{variant}"));
            }
        }
        for kind in SensorKind::all().filter(|&k| k != SensorKind::Encoder) {
            if text.contains(&format!("\"{}\"", kind.name())) {
                found.push(format!("{shown}: the kind's name \"{}\"", kind.name()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "dispatch on kinds outside src/model/sensors/:\n{}",
        found.join("\n")
    );
}
