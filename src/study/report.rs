//! The one table model of the studies: a table is column headers, rows of
//! cells and the number format of its values. The same model is written
//! as Markdown (the CLI, the wasm API's `markdown`, docs/RESULTS.md), as
//! JSON for the page's Paper view (serde: the page only renders it) and as
//! CSV rows (the comparison CSV).

use serde::ser::SerializeSeq;
use serde::{Serialize, Serializer};
use std::fmt::Write as _;

/// How a table writes its numbers (the page's `formatter` reads the same
/// `kind`-tagged JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "camelCase")]
pub enum NumberFormat {
    /// Three significant digits ([`sig3`]; the page's `num`).
    Sig3,
    /// Fixed decimals with a typographic minus, then `suffix`.
    Fixed { decimals: usize, suffix: String },
    /// Fixed decimals as the paper prints them (ASCII minus).
    Decimals { decimals: usize },
}

impl NumberFormat {
    /// `x` in this format.
    pub fn write(&self, x: f64) -> String {
        match self {
            NumberFormat::Sig3 => sig3(x),
            NumberFormat::Fixed { decimals, suffix } => {
                let s = format!("{x:.*}", *decimals);
                match s.strip_prefix('-') {
                    Some(rest) => format!("−{rest}{suffix}"),
                    None => format!("{s}{suffix}"),
                }
            }
            NumberFormat::Decimals { decimals } => format!("{x:.*}", *decimals),
        }
    }
}

/// A number with 3 significant digits (scientific outside [1e-3, 1e5)).
pub fn sig3(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A lag-1 autocorrelation, to 4 decimals like the paper's tables.
pub fn corr4(x: f64) -> String {
    NumberFormat::Decimals { decimals: 4 }.write(x)
}

/// A header cell (`colspan`, `rowspan` 1 when not spanning).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct HeaderCell {
    pub text: String,
    pub colspan: usize,
    pub rowspan: usize,
}

/// A header cell spanning one column and one row.
pub fn th(t: impl Into<String>) -> HeaderCell {
    HeaderCell {
        text: t.into(),
        colspan: 1,
        rowspan: 1,
    }
}

/// A body cell. Fields that only the Markdown uses are left out of the
/// JSON when absent.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(
    tag = "kind",
    rename_all = "camelCase",
    rename_all_fields = "camelCase"
)]
pub enum Cell {
    /// The row's header.
    Head {
        text: String,
    },
    Text {
        text: String,
    },
    /// A value in the table's format (or the cell's own `format`),
    /// `mean ± std` when `std` is given, then `[min, max]` when `range` is.
    Value {
        value: Option<f64>,
        std: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        range: Option<[f64; 2]>,
        #[serde(skip_serializing_if = "Option::is_none")]
        format: Option<NumberFormat>,
    },
    /// Ours over the paper's, spanning `rowspan` rows; the paper's value in
    /// `paper_format` when given, else in the table's format.
    Pair {
        value: Option<f64>,
        paper: Option<f64>,
        rowspan: usize,
        #[serde(skip_serializing_if = "Option::is_none")]
        paper_format: Option<NumberFormat>,
    },
}

impl Cell {
    pub fn head(t: impl Into<String>) -> Self {
        Cell::Head { text: t.into() }
    }

    pub fn text(t: impl Into<String>) -> Self {
        Cell::Text { text: t.into() }
    }

    /// A value in the table's format (absent: `None`).
    pub fn value(value: Option<f64>) -> Self {
        Cell::Value {
            value,
            std: None,
            range: None,
            format: None,
        }
    }

    /// A value in its own format.
    pub fn number(value: Option<f64>, format: NumberFormat) -> Self {
        Cell::Value {
            value,
            std: None,
            range: None,
            format: Some(format),
        }
    }

    /// `mean ± std` in the table's format.
    pub fn mean_std(mean: Option<f64>, std: Option<f64>) -> Self {
        Cell::Value {
            value: mean,
            std,
            range: None,
            format: None,
        }
    }

    /// Ours over the paper's, one row high, both in the table's format.
    pub fn pair(value: Option<f64>, paper: Option<f64>) -> Self {
        Cell::Pair {
            value,
            paper,
            rowspan: 1,
            paper_format: None,
        }
    }

    /// The cell as Markdown text: an absent value is "—".
    fn markdown(&self, format: &NumberFormat) -> String {
        match self {
            Cell::Head { text } | Cell::Text { text } => text.clone(),
            Cell::Value { value: None, .. } | Cell::Pair { value: None, .. } => "—".into(),
            Cell::Value {
                value: Some(v),
                std,
                range,
                format: own,
            } => {
                let f = own.as_ref().unwrap_or(format);
                let mut s = f.write(*v);
                if let Some(sd) = std {
                    let _ = write!(s, " ± {}", f.write(*sd));
                }
                if let Some([lo, hi]) = range {
                    let _ = write!(s, " [{}, {}]", f.write(*lo), f.write(*hi));
                }
                s
            }
            Cell::Pair {
                value: Some(v),
                paper,
                paper_format,
                ..
            } => {
                let ours = format.write(*v);
                match paper {
                    Some(p) => {
                        let pf = paper_format.as_ref().unwrap_or(format);
                        format!("{ours} ({})", pf.write(*p))
                    }
                    None => ours,
                }
            }
        }
    }
}

/// A table: `id` names it for the page (its `data-testid`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Table {
    pub id: String,
    pub caption: Option<String>,
    pub header: Vec<Vec<HeaderCell>>,
    pub rows: Vec<Vec<Cell>>,
    pub format: NumberFormat,
}

impl Table {
    /// A table with one header row of `columns`, for Markdown or CSV.
    pub fn new(columns: Vec<String>, format: NumberFormat) -> Self {
        Self {
            id: String::new(),
            caption: None,
            header: vec![columns.into_iter().map(th).collect()],
            rows: Vec::new(),
            format,
        }
    }

    /// The text over each column: the header rows' cells covering it,
    /// joined by a space (a spanning cell names every column it spans).
    pub fn column_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        // Columns still covered by a cell of an earlier row, per column.
        let mut covered: Vec<usize> = Vec::new();
        for row in &self.header {
            let mut col = 0;
            for c in row {
                while covered.get(col).is_some_and(|&n| n > 0) {
                    col += 1;
                }
                for k in col..col + c.colspan.max(1) {
                    if names.len() <= k {
                        names.resize(k + 1, String::new());
                        covered.resize(k + 1, 0);
                    }
                    if !names[k].is_empty() && !c.text.is_empty() {
                        names[k].push(' ');
                    }
                    names[k].push_str(&c.text);
                    covered[k] = c.rowspan.max(1);
                }
                col += c.colspan.max(1);
            }
            for n in &mut covered {
                *n = n.saturating_sub(1);
            }
        }
        names
    }

    /// The table as Markdown with padded columns (readable as plain text).
    pub fn to_markdown(&self) -> String {
        let body: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| r.iter().map(|c| c.markdown(&self.format)).collect())
            .collect();
        markdown_table(&self.column_names(), &body)
    }

    /// The table's rows as CSV text (the header line first): numbers in
    /// full precision, `mean ± std` in the table's format as the page's
    /// tables show it.
    pub fn to_csv(&self) -> String {
        let field = |s: String| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s
            }
        };
        let line = |cells: Vec<String>| {
            let mut s = cells.into_iter().map(field).collect::<Vec<_>>().join(",");
            s.push('\n');
            s
        };
        let mut out = line(self.column_names());
        for r in &self.rows {
            out.push_str(&line(r.iter().map(|c| self.csv_text(c)).collect()));
        }
        out
    }

    fn csv_text(&self, c: &Cell) -> String {
        match c {
            Cell::Head { text } | Cell::Text { text } => text.clone(),
            Cell::Value {
                value: Some(m),
                std: Some(s),
                ..
            } => format!("{} ± {}", self.format.write(*m), self.format.write(*s)),
            Cell::Value { value, .. } | Cell::Pair { value, .. } => {
                value.map_or(String::new(), |v| v.to_string())
            }
        }
    }

    /// The rows as the page's comparison CSV receives them (JSON): text as
    /// a string, an absent value as `null`, a value as a number, `mean ±
    /// std` as `{mean, std}`.
    pub fn csv_rows(&self) -> CsvRows<'_> {
        CsvRows(&self.rows)
    }
}

/// A table's rows in the comparison CSV's JSON (see [`Table::csv_rows`]).
pub struct CsvRows<'a>(&'a [Vec<Cell>]);

impl<'a> Serialize for CsvRows<'a> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        #[serde(untagged)]
        enum Json<'b> {
            Text(&'b str),
            Number(Option<f64>),
            MeanStd { mean: f64, std: f64 },
        }
        let json = |c: &'a Cell| -> Json<'a> {
            match c {
                Cell::Head { text } | Cell::Text { text } => Json::Text(text),
                Cell::Value {
                    value: Some(mean),
                    std: Some(std),
                    ..
                } => Json::MeanStd {
                    mean: *mean,
                    std: *std,
                },
                Cell::Value { value, .. } | Cell::Pair { value, .. } => Json::Number(*value),
            }
        };
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for r in self.0 {
            seq.serialize_element(&r.iter().map(json).collect::<Vec<_>>())?;
        }
        seq.end()
    }
}

/// A Markdown table with padded columns (readable as plain text too).
pub fn markdown_table(header: &[String], rows: &[Vec<String>]) -> String {
    let cols = header.len();
    let mut width: Vec<usize> = header.iter().map(|h| h.chars().count().max(3)).collect();
    for r in rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::from("|");
        for (i, w) in width.iter().enumerate() {
            let c = cells.get(i).map_or("", String::as_str);
            let pad = w - c.chars().count();
            let _ = write!(s, " {c}{} |", " ".repeat(pad));
        }
        s.push('\n');
        s
    };
    let mut out = line(header);
    out.push('|');
    for w in width.iter().take(cols) {
        let _ = write!(out, "{}|", "-".repeat(w + 2));
    }
    out.push('\n');
    for r in rows {
        out.push_str(&line(r));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_table_renders_to_markdown_csv_and_json() {
        let mut t = Table::new(
            vec!["method".into(), "RMSE".into(), "lag-1".into()],
            NumberFormat::Sig3,
        );
        t.rows.push(vec![
            Cell::head("errorEKF"),
            Cell::mean_std(Some(0.004920955), Some(1e-4)),
            Cell::pair(Some(0.12345), Some(0.1)),
        ]);
        t.rows.push(vec![
            Cell::head("a, b"),
            Cell::value(None),
            Cell::number(Some(-0.29071), NumberFormat::Decimals { decimals: 4 }),
        ]);
        assert_eq!(
            t.to_markdown(),
            "| method   | RMSE              | lag-1         |\n\
             |----------|-------------------|---------------|\n\
             | errorEKF | 0.00492 ± 1.00e-4 | 0.123 (0.100) |\n\
             | a, b     | —                 | -0.2907       |\n"
        );
        assert_eq!(
            t.to_csv(),
            "method,RMSE,lag-1\nerrorEKF,0.00492 ± 1.00e-4,0.12345\n\"a, b\",,-0.29071\n"
        );
        assert_eq!(
            serde_json::to_string(&t.csv_rows()).unwrap(),
            r#"[["errorEKF",{"mean":0.004920955,"std":0.0001},0.12345],["a, b",null,-0.29071]]"#
        );
        // The page's JSON has no Markdown-only field where it is absent.
        assert_eq!(
            serde_json::to_value(&t.rows[0][1]).unwrap(),
            serde_json::json!({"kind": "value", "value": 0.004920955, "std": 1e-4})
        );
    }

    #[test]
    fn spanning_header_cells_name_every_column_they_span() {
        let mut t = Table::new(Vec::new(), NumberFormat::Sig3);
        t.header = vec![
            vec![
                HeaderCell {
                    rowspan: 2,
                    ..th("SH")
                },
                HeaderCell {
                    colspan: 2,
                    ..th("ML")
                },
                HeaderCell {
                    rowspan: 2,
                    ..th("errorEKF")
                },
            ],
            vec![th("50"), th("250")],
        ];
        assert_eq!(t.column_names(), ["SH", "ML 50", "ML 250", "errorEKF"]);
    }

    #[test]
    fn numbers_are_written_in_their_format() {
        assert_eq!(sig3(0.004920955), "0.00492");
        assert_eq!(sig3(7.717171), "7.72");
        assert_eq!(sig3(123.456), "123");
        assert_eq!(sig3(6.1e-4), "6.10e-4");
        assert_eq!(sig3(0.0), "0");
        assert_eq!(corr4(-0.29071), "-0.2907");
        assert_eq!(corr4(f64::NAN), "NaN");
        let fixed = NumberFormat::Fixed {
            decimals: 2,
            suffix: "×".into(),
        };
        assert_eq!(fixed.write(-1.234), "−1.23×");
    }
}
