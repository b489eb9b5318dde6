//! What every run's result must hold: finite numbers only (NaN only where
//! documented), psi in [0, 1], covariances not negative. Shared by the fuzz
//! campaigns (`tests/fuzz.rs`), the validation regressions
//! (`tests/validation.rs`) and the memory measurements (`tests/memory.rs`).

use mbkf::experiment::run::RunResult;

pub fn all_finite(what: &str, v: &[f64]) -> Result<(), String> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(format!("{what}[{i}] = {} is not finite", v[i])),
        None => Ok(()),
    }
}

fn series_finite(what: &str, s: &[Vec<f64>]) -> Result<(), String> {
    for (i, v) in s.iter().enumerate() {
        all_finite(&format!("{what}[{i}]"), v)?;
    }
    Ok(())
}

/// A result holds finite numbers only (NaN only where documented: the
/// innovation at steps without a reading, the KS statistics of fewer than
/// 5 innovations).
pub fn check_result(r: &RunResult) -> Result<(), String> {
    // Every method completed or is listed as failed (at a time, with a
    // reason), in the scenario's order.
    let mut listed: Vec<_> = r.methods.iter().map(|m| m.method).collect();
    listed.extend(r.failures.iter().map(|f| f.method));
    listed.sort_by_key(|m| r.scenario.methods.iter().position(|x| x == m));
    if listed != r.scenario.methods {
        return Err("a method is missing from the result".into());
    }
    for f in &r.failures {
        if !(f.time.is_finite() && f.time > 0.0) || f.reason.is_empty() {
            return Err(format!(
                "{} failed at {} with '{}'",
                f.method.name(),
                f.time,
                f.reason
            ));
        }
    }
    for m in &r.methods {
        let name = m.method.name();
        for level in mbkf::experiment::levels::Level::ALL {
            use mbkf::experiment::levels::PerLevel;
            // A level the method does not estimate is NaN, and marked.
            if m.rmse.estimates(level) {
                all_finite(&format!("{name} rmse.{}", level.key()), m.rmse.level(level))?;
            }
        }
        let w = &m.innovation;
        all_finite(&format!("{name} lag1"), &w.lag1_autocorrelation)?;
        if w.samples >= 5 {
            // No periodogram (NaN) only for an innovation without variance
            // (a sensor whose noise underflows on an exact model): its lag-1
            // is then exactly 0 too (evaluation.rs).
            for (i, &ks) in w.ks_distance.iter().enumerate() {
                let constant = w.lag1_autocorrelation[i] == 0.0 && w.band[i].is_nan();
                if !(ks.is_finite() && w.band[i].is_finite() || ks.is_nan() && constant) {
                    return Err(format!(
                        "{name} ks ({} samples)[{i}] = {ks}, band {}, lag-1 {}",
                        w.samples, w.band[i], w.lag1_autocorrelation[i]
                    ));
                }
            }
        }
        if !(m.observer_seconds.is_finite() && m.observer_seconds >= 0.0) {
            return Err(format!("{name}: observer time {}", m.observer_seconds));
        }
    }
    let h = &r.history;
    all_finite("time", &h.time)?;
    for (who, motion) in [("truth", &h.truth), ("model", &h.model)] {
        series_finite(&format!("{who}.position"), &motion.position)?;
        series_finite(&format!("{who}.velocity"), &motion.velocity)?;
        series_finite(&format!("{who}.acceleration"), &motion.acceleration)?;
        series_finite(&format!("{who}.force"), &motion.force)?;
        series_finite(&format!("{who}.coordinates"), &motion.coordinates)?;
    }
    for m in &h.methods {
        let name = m.method.name();
        series_finite(&format!("{name}.position"), &m.motion.position)?;
        series_finite(&format!("{name}.velocity"), &m.motion.velocity)?;
        series_finite(&format!("{name}.acceleration"), &m.motion.acceleration)?;
        series_finite(&format!("{name}.force"), &m.motion.force)?;
        series_finite(&format!("{name}.plantNoise"), &m.plant_noise)?;
        series_finite(&format!("{name}.covariance"), &m.covariance)?;
        series_finite(&format!("{name}.psi"), &m.psi)?;
        if m.psi.iter().flatten().any(|p| !(0.0..=1.0).contains(p)) {
            return Err(format!("{name}: psi outside [0, 1]"));
        }
        // 0 is a state known exactly (a sensor of ~zero noise on an exact
        // model; the augmented filter's unfed noise states): kalman.rs.
        if m.covariance.iter().flatten().any(|p| *p < 0.0) {
            return Err(format!("{name}: a covariance diagonal entry < 0"));
        }
        for (j, s) in m.innovation.iter().enumerate() {
            if s.iter().any(|v| v.is_infinite()) {
                return Err(format!("{name}: innovation[{j}] infinite"));
            }
        }
    }
    Ok(())
}
