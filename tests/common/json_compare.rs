//! Comparison of JSON digests of run results, shared by the native fixture
//! test (`tests/wasm_fixture.rs`) and the wasm test (`tests/wasm.rs`).

use serde_json::Value;

/// How many values of a series its digest samples.
pub const SAMPLES: usize = 7;

/// `sum_i (i + 1) / len * x_i` over the non-NaN values: a series shifted
/// or reordered inside has another weighted sum (the plain sum does not
/// see it), and the weights keep it below the sum of magnitudes.
pub fn weighted_sum(s: &[f64]) -> f64 {
    let n = s.len() as f64;
    s.iter()
        .enumerate()
        .filter(|(_, x)| !x.is_nan())
        .map(|(i, x)| (i + 1) as f64 / n * x)
        .sum()
}

/// The indices that [`sampled`] reads: `SAMPLES` spread over the series,
/// the first included, not multiples of a small stride (so that a series
/// with readings every 2 or 3 steps is not sampled only at readings).
pub fn sample_indices(len: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let mut idx: Vec<usize> = (0..SAMPLES)
        .map(|j| (j * (len - 1) / SAMPLES + j) % len)
        .collect();
    idx.dedup();
    idx
}

/// The values at [`sample_indices`] (NaN as null in JSON).
pub fn sampled(s: &[f64]) -> Vec<Option<f64>> {
    sample_indices(s.len())
        .into_iter()
        .map(|i| Some(s[i]).filter(|v| !v.is_nan()))
        .collect()
}

/// Compares two JSON values, recording differences beyond `tol` and the
/// largest relative deviation seen. Numbers: relative to max(1, |a|, |b|);
/// null equals null (NaN is written as null). Series digests: sums
/// relative to the series' magnitude (sum of |x|), the last value and the
/// sampled values relative to max(1, |value|, mean |x|).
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
            let point = |x: f64, y: f64| (scale / n).max(x.abs()).max(y.abs()).max(1.0);
            d.check(&format!("{path}.last"), la, lb, point(la, lb), tol);
            let (wa, wb) = (f(a, "weighted"), f(b, "weighted"));
            d.check(&format!("{path}.weighted"), wa, wb, scale, tol);
            match (a["samples"].as_array(), b["samples"].as_array()) {
                (Some(x), Some(y)) if x.len() == y.len() => {
                    for (i, (x, y)) in x.iter().zip(y).enumerate() {
                        let (x, y) = (
                            x.as_f64().unwrap_or(f64::NAN),
                            y.as_f64().unwrap_or(f64::NAN),
                        );
                        d.check(&format!("{path}.samples[{i}]"), x, y, point(x, y), tol);
                    }
                }
                _ => d.out.push(format!(
                    "{path}.samples: {} vs {}",
                    a["samples"], b["samples"]
                )),
            }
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
