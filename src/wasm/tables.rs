//! The Paper view's comparison tables (`study::tables::paper_tables`): the
//! page hands over the results of its workers and renders what comes back.

use super::convert::{error_to_js, hook, read_scenario, to_js};
use super::seeds::{field, invalid, list, read_runs, read_seeds, value, within};
use crate::experiment::run::MethodSummary;
use crate::study::seeds::SeedsStudy;
use crate::study::tables::paper_tables as core_tables;
use crate::study::{Sweep, SweepCell};
use wasm_bindgen::prelude::*;

/// Reads window-study parts as `runSweep` returns them.
fn read_sweeps(sweeps: &JsValue) -> Result<Vec<Sweep>, JsValue> {
    let mut out = Vec::new();
    for (i, s) in list(sweeps, "sweeps")?.iter().enumerate() {
        let at = |key: &str| format!("sweeps[{i}].{key}");
        let scenario = read_scenario(&field(s, "scenario"))
            .map_err(|e| invalid(within(&at("scenario"), e)))?;
        let cells: Vec<SweepCell> = value(field(s, "cells"), &at("cells"))?;
        let error_ekf: MethodSummary = value(field(s, "errorEkf"), &at("errorEkf"))?;
        out.push(Sweep {
            scenario,
            dofs: value(field(s, "dofs"), &at("dofs"))?,
            sensor_labels: value(field(s, "sensorLabels"), &at("sensorLabels"))?,
            sh_windows: value(field(s, "shWindows"), &at("shWindows"))?,
            ml_windows: value(field(s, "mlWindows"), &at("mlWindows"))?,
            cells,
            error_ekf,
        });
    }
    Ok(out)
}

/// The Paper view's tables from the single-seed comparison runs, the
/// window-study parts (`runSweep`'s results) and, for a study over seeds
/// or rules, `{seeds, runs}` (the runs of `seededScenarios`; aggregated by
/// `SeedsStudy::from_runs` as `seedsStudy` does). Any subset of the runs
/// and parts may be given: missing values are `null`.
#[wasm_bindgen(js_name = paperTables, unchecked_return_type = "PaperTables")]
pub fn paper_tables(
    #[wasm_bindgen(unchecked_param_type = "RunSummary[]")] runs: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Sweep[]")] sweeps: JsValue,
    #[wasm_bindgen(
        unchecked_param_type = "{ seeds: number[]; runs: RunSummary[] } | null | undefined"
    )]
    seeded: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let runs = read_runs(&runs, "runs")?;
    let sweeps = read_sweeps(&sweeps)?;
    let study = if seeded.is_null() || seeded.is_undefined() {
        None
    } else {
        let seeds = read_seeds(field(&seeded, "seeds"))?;
        let seeded_runs = read_runs(&field(&seeded, "runs"), "seeded.runs")?;
        Some(SeedsStudy::from_runs(&seeds, &seeded_runs).map_err(|e| error_to_js(&e))?)
    };
    to_js(&core_tables(&runs, &sweeps, study.as_ref()))
}
