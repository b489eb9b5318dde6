//! The paper's statements as the Paper view shows them, each with its
//! verdict on the runs (built by `tables.rs`).

use crate::study::reference::PaperReference;
use crate::study::report::NumberFormat;
use serde::Serialize;

/// A piece of a claim's detail: text, or a number with its format.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Piece {
    Text { text: String },
    Number { value: f64, format: NumberFormat },
}

pub(crate) fn text(t: impl Into<String>) -> Piece {
    Piece::Text { text: t.into() }
}

/// One of the paper's statements, checked on the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Claim {
    pub statement: String,
    pub detail: Vec<Piece>,
    pub holds: bool,
}

/// The claims checked on one set of runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Claims {
    pub caption: String,
    pub claims: Vec<Claim>,
}

/// The element at `floor(n / 2)` of the sorted values (the page's median).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The position RMSE with the encoder (its largest, `worst`) is below the
/// encoder's noise.
pub(crate) fn encoder_claim(reference: &PaperReference, worst: f64, suffix: &str) -> Claim {
    Claim {
        statement: format!(
            "Position RMSE with the encoder is below the encoder’s own noise ({} rad){suffix}",
            reference.encoder_std
        ),
        detail: vec![
            text("largest: "),
            Piece::Number {
                value: worst,
                format: NumberFormat::Sig3,
            },
            text(" rad"),
        ],
        holds: worst < reference.encoder_std,
    }
}

/// AerrorEKF_SH wins in most of `cases` (`wins` of them).
pub(crate) fn majority_claim(
    statement: String,
    detail: String,
    wins: usize,
    cases: usize,
) -> Claim {
    Claim {
        statement,
        detail: vec![text(detail)],
        holds: 2 * wins > cases,
    }
}

/// A median RMSE ratio `med` below 1.5 ("about the same accuracy").
pub(crate) fn median_claim(statement: String, what: &str, med: f64) -> Claim {
    Claim {
        statement,
        detail: vec![
            text(what),
            Piece::Number {
                value: med,
                format: NumberFormat::Fixed {
                    decimals: 2,
                    suffix: String::new(),
                },
            },
        ],
        holds: med < 1.5,
    }
}
