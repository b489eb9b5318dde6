//! Comparison of JSON digests of run results, shared by the native fixture
//! test (`tests/wasm_fixture.rs`) and the wasm test (`tests/wasm.rs`).

use serde_json::Value;

/// Compares two JSON values, recording differences beyond `tol` and the
/// largest relative deviation seen. Numbers: relative to max(1, |a|, |b|);
/// null equals null (NaN is written as null). Series digests: sums
/// relative to the series' magnitude (sum of |x|), the last value
/// relative to max(1, |last|, mean |x|).
pub fn compare(path: &str, a: &Value, b: &Value, tol: f64, d: &mut Diffs) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            d.check(path, x, y, x.abs().max(y.abs()).max(1.0), tol);
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                compare(&format!("{path}[{i}]"), x, y, tol, d);
            }
        }
        (Value::Object(x), Value::Object(y)) if x.contains_key("abs") && y.contains_key("abs") => {
            let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
            let n = f(a, "len").max(1.0);
            let scale = f(a, "abs").max(f(b, "abs")).max(1.0);
            let (la, lb) = (f(a, "last"), f(b, "last"));
            d.check(&format!("{path}.sum"), f(a, "sum"), f(b, "sum"), scale, tol);
            d.check(&format!("{path}.abs"), f(a, "abs"), f(b, "abs"), scale, tol);
            d.check(
                &format!("{path}.last"),
                la,
                lb,
                (scale / n).max(la.abs()).max(lb.abs()).max(1.0),
                tol,
            );
            if a["len"] != b["len"] {
                d.out
                    .push(format!("{path}.len: {} vs {}", a["len"], b["len"]));
            }
        }
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
            for (k, v) in x {
                match y.get(k) {
                    Some(w) => compare(&format!("{path}.{k}"), v, w, tol, d),
                    None => d.out.push(format!("{path}.{k}: missing")),
                }
            }
        }
        _ if a == b => {}
        _ => d.out.push(format!("{path}: {a} vs {b}")),
    }
}

#[derive(Default)]
pub struct Diffs {
    pub out: Vec<String>,
    pub worst: f64,
}

impl Diffs {
    pub fn check(&mut self, path: &str, x: f64, y: f64, scale: f64, tol: f64) {
        if x.is_nan() && y.is_nan() {
            return;
        }
        let r = (x - y).abs() / scale;
        if x.is_nan() != y.is_nan() || r > tol {
            self.out
                .push(format!("{path}: {x:e} vs {y:e} (scale {scale:e})"));
        }
        if r.is_finite() {
            self.worst = self.worst.max(r);
        }
    }
}
