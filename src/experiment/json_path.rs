//! The path (`sensors[0].std`, `""` for the whole text) of the JSON value
//! at a byte offset of a text: where [`parse_located`] reports a serde
//! error that serde_json located by line and column.
//!
//! serde_json places a data error right after the value it concerns: an
//! invalid scalar or a bad name after it, an unknown field after its key,
//! a missing field after the object's `}`, an invalid list or object at
//! its first character. So the path is that of the value, key or
//! container that ends (or starts) at the offset; a syntax error gets the
//! path of the innermost value being read. Two kinds of value are read
//! whole before they are checked, and their checks must fail inside
//! serde_json's reading for this to hold: names (`filter/names.rs`) and
//! sensors (`SensorEntry` in `scenario/forms.rs`).
//!
//! Computed from the text instead of tracking the path while deserializing
//! (serde_path_to_error): that wraps every type's deserializer once more,
//! about 12 KB of the gzipped wasm module (docs/PERFORMANCE.md, "Size").
//! The tests below check both give the same paths.
//!
//! [`parse_located`]: crate::experiment::scenario::parse_located

/// One open container on the way to the offset.
enum Frame {
    /// Inside an object: the key being read or whose value is being read.
    Object { key: Option<String> },
    /// Inside an array: the index of the element being read.
    Array { index: usize },
}

/// The byte offset of serde_json's `line` (1-based) and `column` (bytes
/// since the start of that line) in `text`; `None` for an error without a
/// position (line 0) or past the text's lines.
pub fn offset_of(text: &str, line: usize, column: usize) -> Option<usize> {
    let start = match line {
        0 => return None,
        1 => 0,
        _ => text.match_indices('\n').nth(line - 2)?.0 + 1,
    };
    Some((start + column).min(text.len()))
}

/// The path of the value at byte `offset` of the JSON `text` (see the
/// module's documentation), in the API's form: keys joined by `.`, array
/// indices in brackets, `""` for the top level.
pub fn path_at(text: &str, offset: usize) -> String {
    let b = text.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= offset || i >= b.len() {
            return render(&stack);
        }
        match b[i] {
            b'{' => stack.push(Frame::Object { key: None }),
            b'[' => stack.push(Frame::Array { index: 0 }),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Object { key }) => *key = None,
                Some(Frame::Array { index }) => *index += 1,
                None => {}
            },
            b'"' => {
                let end = string_end(b, i);
                if let Some(Frame::Object { key: key @ None }) = stack.last_mut() {
                    // A key: its text decoded as serde_json reads it.
                    *key = Some(serde_json::from_str(&text[i..end]).unwrap_or_default());
                }
                i = end - 1;
            }
            b':' => {}
            // A number, a literal or stray bytes, up to the next delimiter.
            _ => {
                while i + 1 < b.len() && !b"{}[],:\" \t\r\n".contains(&b[i + 1]) {
                    i += 1;
                }
            }
        }
        i += 1;
        if i >= offset {
            return render(&stack);
        }
    }
}

/// The index just past the string that starts at `b[start] == '"'` (the
/// end of the text if it is not closed).
fn string_end(b: &[u8], start: usize) -> usize {
    let mut i = start + 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

fn render(stack: &[Frame]) -> String {
    let mut path = String::new();
    for frame in stack {
        match frame {
            Frame::Object { key: Some(k) } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Object { key: None } => {}
            Frame::Array { index } => {
                path.push('[');
                path.push_str(&index.to_string());
                path.push(']');
            }
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::scenario::{parse_located, Scenario};
    use serde_json::{json, Value};

    /// The scenarios the mutations start from: every part of the format
    /// (a custom linkage, accelerometers, model errors with an onset, the
    /// filter) appears in one of them.
    const BASES: [&str; 4] = [
        include_str!("../../examples/scenarios/custom-linkage.json"),
        include_str!("../../examples/scenarios/fault-onset.json"),
        include_str!("../../examples/scenarios/five-bar-gyro-crank.json"),
        include_str!("../../examples/scenarios/heavier-coupler.json"),
    ];

    /// The problem serde_path_to_error reports for `text` (the reference),
    /// its path in the API's form (no leading dot, no unknown `?` segment).
    fn reference(text: &str) -> Option<(String, String)> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let e = serde_path_to_error::deserialize::<_, Scenario>(de).err()?;
        let path = e.path().to_string();
        let mut p = path.trim_start_matches('.');
        while let Some(rest) = p.strip_suffix(".?") {
            p = rest;
        }
        let p = if p == "?" { "" } else { p };
        Some((p.to_string(), e.into_inner().to_string()))
    }

    fn ours(text: &str) -> Option<(String, String)> {
        parse_located::<Scenario>(text, "")
            .err()
            .map(|e| (e.path, e.message))
    }

    /// Every node's pointer (`/a/0/b`) in `v`.
    fn pointers(v: &Value, at: &str, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => m
                .iter()
                .for_each(|(k, x)| pointers(x, &format!("{at}/{k}"), out)),
            Value::Array(a) => a
                .iter()
                .enumerate()
                .for_each(|(i, x)| pointers(x, &format!("{at}/{i}"), out)),
            _ => {}
        }
        out.push(at.to_string());
    }

    /// Every wrong type at every node, an unknown key in and each key
    /// removed from every object, an element more in every list: the data
    /// errors, as compact and as pretty text (other columns and lines).
    fn data_error_cases() -> Vec<String> {
        let mut cases = Vec::new();
        for base in BASES {
            let root: Value = serde_json::from_str(base).unwrap();
            let mut at = Vec::new();
            pointers(&root, "", &mut at);
            for p in &at {
                let wrong = [
                    json!("x"),
                    json!(3),
                    json!(-1.5),
                    json!([]),
                    json!({}),
                    Value::Null,
                    json!(true),
                ];
                for w in wrong {
                    let mut v = root.clone();
                    *v.pointer_mut(p).unwrap() = w;
                    cases.push(v);
                }
                let mut v = root.clone();
                match v.pointer_mut(p).unwrap() {
                    Value::Object(m) => {
                        m.insert("zz".into(), json!(1));
                        cases.push(v);
                        for k in root.pointer(p).unwrap().as_object().unwrap().keys() {
                            let mut v = root.clone();
                            v.pointer_mut(p).unwrap().as_object_mut().unwrap().remove(k);
                            cases.push(v);
                        }
                    }
                    Value::Array(a) => {
                        let last = a.last().cloned().unwrap_or(json!(0));
                        a.push(last);
                        cases.push(v);
                    }
                    _ => {}
                }
            }
        }
        cases
            .iter()
            .flat_map(|v| [v.to_string(), serde_json::to_string_pretty(v).unwrap()])
            .collect()
    }

    /// Our problem for `text` against the reference: the same message; a
    /// data error at the same path; a syntax error at the same path or
    /// inside it (ours names the element or key being read where
    /// serde_path_to_error may stop at its list or object). Whether
    /// `text` has a problem.
    fn check(text: &str) -> bool {
        let (want, got) = (reference(text), ours(text));
        let (Some(want), Some(got)) = (&want, &got) else {
            assert_eq!(got, want, "{text}");
            return false;
        };
        assert_eq!(got.1, want.1, "{text}");
        let syntax = serde_json::from_str::<Scenario>(text)
            .unwrap_err()
            .classify()
            != serde_json::error::Category::Data;
        let inside = want.0.is_empty()
            || got.0.starts_with(&format!("{}.", want.0))
            || got.0.starts_with(&format!("{}[", want.0));
        assert!(
            got.0 == want.0 || (syntax && inside),
            "{:?} vs {:?} ({}): {text}",
            got.0,
            want.0,
            if syntax { "syntax" } else { "data" }
        );
        true
    }

    #[test]
    fn data_errors_are_located_as_serde_path_to_error_locates_them() {
        let errors = data_error_cases().iter().filter(|t| check(t)).count();
        // The mutations do produce errors (1,138 of them).
        assert!(errors > 1000, "{errors} errors");
    }

    /// Syntax errors: each base text cut short and with one byte removed,
    /// at every position.
    #[test]
    fn syntax_errors_are_located_as_serde_path_to_error_locates_them() {
        let mut errors = 0;
        for base in BASES {
            for k in 0..base.len() {
                for text in [&base[..k], &format!("{}{}", &base[..k], &base[k + 1..])] {
                    if text.is_char_boundary(text.len()) && check(text) {
                        errors += 1;
                    }
                }
            }
        }
        assert!(errors > 2000, "{errors} errors");
    }

    /// The sensors are read by the scenario's own `SensorEntry`, so the
    /// reference above reads them the same way: here they are checked
    /// against serde_path_to_error reading the list as the derived
    /// `Vec<SensorSpec>`. Each node of each sensor list mutated as above,
    /// and a key given twice: the same message, at `sensors` + its path.
    /// Two differences: a `kind` that is not a string is "expected a
    /// string" (serde: "expected variant identifier"); a key given twice
    /// is placed at the key (serde: at the sensor).
    #[test]
    fn sensor_errors_are_located_as_for_the_derived_sensor_list() {
        let strip = |m: &str| m.split(" at line ").next().unwrap().to_string();
        let mut errors = 0;
        for base in BASES {
            let root: Value = serde_json::from_str(base).unwrap();
            let Some(list @ Value::Array(_)) = root.get("sensors") else {
                continue;
            };
            let mut at = Vec::new();
            pointers(list, "", &mut at);
            let mut lists = Vec::new();
            // Each sensor and each of its fields (not the list itself).
            for p in at.iter().filter(|p| !p.is_empty()) {
                for w in [json!("x"), json!(3), json!([]), json!({}), Value::Null] {
                    let mut v = list.clone();
                    *v.pointer_mut(p).unwrap() = w;
                    lists.push(v.to_string());
                }
            }
            let text = list.to_string();
            lists.push(text.replacen("\"kind\"", "\"zz\":1,\"kind\"", 1));
            lists.push(text.replacen("\"kind\"", "\"kind\":\"encoder\",\"kind\"", 1));
            lists.push(text.replacen("\"kind\":\"encoder\"", "\"kind\":\"lidar\"", 1));
            for sensors in lists {
                let de = &mut serde_json::Deserializer::from_str(&sensors);
                let want = serde_path_to_error::deserialize::<
                    _,
                    Vec<crate::model::sensors::SensorSpec>,
                >(de)
                .err()
                .map(|e| {
                    (
                        format!("sensors{}", e.path()),
                        strip(&e.into_inner().to_string()),
                    )
                });
                let mut scenario = root.clone();
                scenario["sensors"] = json!("SENSORS");
                let scenario = scenario.to_string().replace("\"SENSORS\"", &sensors);
                let got = ours(&scenario).map(|(p, m)| (p, strip(&m)));
                let kind_not_a_string = want.as_ref().is_some_and(|w| {
                    w.0.ends_with(".kind") && w.1.contains("expected variant identifier")
                });
                errors += usize::from(got.is_some());
                let twice = want
                    .as_ref()
                    .is_some_and(|w| w.1.starts_with("duplicate field"));
                if twice {
                    // The key given twice is placed at its second use, inside the sensor.
                    let (got, want) = (got.unwrap(), want.unwrap());
                    assert_eq!(got.0, format!("{}.kind", want.0), "{sensors}");
                    assert_eq!(got.1, want.1);
                } else if kind_not_a_string {
                    let got = got.unwrap();
                    assert_eq!(got.0, want.unwrap().0, "{sensors}");
                    assert!(got.1.ends_with("expected a string"), "{got:?}");
                } else {
                    assert_eq!(got, want, "{sensors}");
                }
            }
        }
        assert!(errors > 30, "{errors} errors");
    }

    #[test]
    fn offsets_of_lines_and_columns() {
        let text = "{\n  \"a\": 1,\n  \"b\": [2, \"x\"]\n}";
        assert_eq!(offset_of(text, 0, 5), None);
        assert_eq!(offset_of(text, 1, 1), Some(1));
        let line3 = text.find("  \"b\"").unwrap();
        assert_eq!(offset_of(text, 3, 13), Some(line3 + 13));
        assert_eq!(offset_of(text, 9, 1), None);
        let x = text.find("\"x\"").unwrap();
        assert_eq!(path_at(text, x + 3), "b[1]");
        assert_eq!(path_at(text, x), "b[1]");
        assert_eq!(path_at(text, x - 2), "b[0]");
        assert_eq!(path_at(text, text.find(": 1").unwrap()), "a");
        assert_eq!(path_at(text, text.len()), "");
        let nested = r#"{"a\"b": {"c": [[0, {"d": 1}]]}}"#;
        let one = nested.find("1}").unwrap();
        assert_eq!(path_at(nested, one + 1), "a\"b.c[0][1].d");
        assert_eq!(path_at(nested, one + 2), "a\"b.c[0][1]");
        assert_eq!(path_at(nested, one + 3), "a\"b.c[0]");
    }
}
