//! A scenario's tuning as Markdown (`mbkf tune SCENARIO.json`): per
//! method the values tried with their scores and the choice, its judgement,
//! then the scenario patch as JSON.

use super::scenario::{FieldTuning, ScenarioTuning};
use super::{Tuned, JUDGING_SEEDS, TUNING_SEED};
use crate::study::report::{markdown_table, sig3};

/// The tables of `t` and its patch.
pub fn scenario_markdown(t: &ScenarioTuning) -> String {
    let mut out = String::from("# Tuning on the scenario\n\n");
    out.push_str(if t.score == "nll" {
        "Score: the innovations' negative log-likelihood, sum over the corrections after the warm-up of ln det S + nu^T S^-1 nu, on the recorded readings (lower is better).\n"
    } else {
        "Score: geometric mean of RMSE / RMSE_start over the DOFs at position, velocity and acceleration, where start is the scenario's own values on the same readings (lower is better; 1: as good as the start).\n"
    });
    for m in &t.methods {
        out.push_str(&format!("\n## {}\n\n", m.method.name()));
        field_table(&mut out, &m.plant_noise, t.score);
        if let Some(r) = &m.reading_time {
            out.push('\n');
            field_table(&mut out, r, t.score);
        }
        if let Some(s) = &m.judged_score {
            out.push_str(&format!(
                "\nJudged on seeds {}-{}: score {} ± {} ({} of {} seeds completed).\n",
                JUDGING_SEEDS.start(),
                JUDGING_SEEDS.end(),
                sig3(s.mean),
                sig3(s.std),
                s.seeds.len(),
                m.judged.len()
            ));
        } else if !m.judged.is_empty() {
            out.push_str("\nThe choice failed on every judging seed.\n");
        }
    }
    out.push_str(&format!(
        "\n{} scenario runs. The scenario patch (`--write` merges it into the file):\n\n```json\n{}\n```\n",
        t.runs,
        serde_json::to_string_pretty(&t.patch).expect("JSON serializes")
    ));
    out
}

fn field_table(out: &mut String, f: &FieldTuning, score: &str) {
    let what = match f.tuned {
        Tuned::PlantNoise => "plant noise",
        Tuned::ReadingTime => "reading time",
    };
    let start = f.start.map_or_else(
        || "the tuned value per sensor kind".into(),
        |v| format!("{v:e}"),
    );
    let seed = if score == "nll" {
        String::new()
    } else {
        format!(" on seed {TUNING_SEED}")
    };
    out.push_str(&format!(
        "{} ({}){seed}, from {start}:\n\n",
        capitalized(what),
        f.unit
    ));
    let header = vec![
        format!("{what} ({})", f.unit),
        "score".into(),
        String::new(),
    ];
    let body: Vec<Vec<String>> = f
        .tried
        .iter()
        .map(|p| {
            vec![
                format!("{:.3e}", p.value),
                p.score.map_or_else(|| "failed".into(), sig3),
                if p.value == f.chosen {
                    "chosen".into()
                } else {
                    p.failure.clone().unwrap_or_default()
                },
            ]
        })
        .collect();
    out.push_str(&markdown_table(&header, &body));
}

fn capitalized(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}
