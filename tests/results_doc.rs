//! docs/RESULTS.md cannot drift from the code: every table between
//! `<!-- checked: mbkf ARGS -->` and `<!-- end checked -->` is found, by its
//! heading, in what `mbkf ARGS` prints, and compared cell by cell: numbers
//! within one unit of the document's last printed digit, text equal
//! (docs/RESULTS.md, "Reproducing").

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// A Markdown table under its heading (of any level): the rows' cells, the header
/// row first, the `|---|` rule left out.
#[derive(Debug)]
struct Table {
    heading: String,
    rows: Vec<Vec<String>>,
}

/// The checked blocks of a document: (the command's arguments after
/// `mbkf`, the block's tables).
fn checked_blocks(doc: &str) -> Result<Vec<(String, Vec<Table>)>, String> {
    let mut blocks = Vec::new();
    let mut open: Option<(String, String)> = None;
    for (i, line) in doc.lines().enumerate() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("<!-- checked:") {
            if open.is_some() {
                return Err(format!("line {}: a checked block inside another", i + 1));
            }
            let cmd = rest.trim_end_matches("-->").trim();
            let args = cmd
                .strip_prefix("mbkf ")
                .ok_or_else(|| format!("line {}: a checked command starts with `mbkf `", i + 1))?;
            open = Some((args.to_string(), String::new()));
        } else if t == "<!-- end checked -->" {
            let (args, text) = open
                .take()
                .ok_or_else(|| format!("line {}: an end without a start", i + 1))?;
            let tables = tables(&text);
            if tables.is_empty() {
                return Err(format!("line {}: a checked block without a table", i + 1));
            }
            blocks.push((args, tables));
        } else if let Some((_, text)) = open.as_mut() {
            text.push_str(line);
            text.push('\n');
        }
    }
    if open.is_some() {
        return Err("a checked block is not closed".into());
    }
    Ok(blocks)
}

/// The tables of a Markdown text, each under the last heading before it
/// (the heading's text: the document may nest it deeper than the output).
fn tables(text: &str) -> Vec<Table> {
    let mut out: Vec<Table> = Vec::new();
    let mut heading: Option<String> = None;
    let mut in_table = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('#') {
            heading = Some(t.trim_start_matches('#').trim().to_string());
            in_table = false;
        } else if t.starts_with('|') {
            let cells: Vec<String> = t
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect();
            if cells
                .iter()
                .all(|c| !c.is_empty() && c.chars().all(|ch| ch == '-' || ch == ':'))
            {
                continue;
            }
            if !in_table {
                if let Some(h) = heading.take() {
                    out.push(Table {
                        heading: h,
                        rows: Vec::new(),
                    });
                    in_table = true;
                }
            }
            if in_table {
                out.last_mut().expect("a table is open").rows.push(cells);
            }
        } else {
            in_table = false;
        }
    }
    out
}

/// A cell as a sequence of numbers and the text between them.
#[derive(Debug, PartialEq)]
enum Token {
    Text(String),
    /// The number, its printed form.
    Number(f64, String),
}

fn tokens(cell: &str) -> Vec<Token> {
    let chars: Vec<char> = cell.chars().collect();
    let mut out = Vec::new();
    let mut text = String::new();
    let mut i = 0;
    while i < chars.len() {
        let starts_number = chars[i].is_ascii_digit()
            || (chars[i] == '-' && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        let glued = i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        if !starts_number || glued {
            text.push(chars[i]);
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
            i += 1;
        }
        if i + 1 < chars.len()
            && chars[i] == 'e'
            && (chars[i + 1].is_ascii_digit()
                || (chars[i + 1] == '-' && chars.get(i + 2).is_some_and(|c| c.is_ascii_digit())))
        {
            i += 2;
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
        }
        let printed: String = chars[start..i].iter().collect();
        match printed.parse::<f64>() {
            Ok(v) => {
                if !text.is_empty() {
                    out.push(Token::Text(std::mem::take(&mut text)));
                }
                out.push(Token::Number(v, printed));
            }
            Err(_) => text.push_str(&printed),
        }
    }
    if !text.is_empty() {
        out.push(Token::Text(text));
    }
    out
}

/// One unit of the last printed digit of a number as printed (`0.00492`:
/// 1e-5, `6.15e-4`: 1e-6); 0 for an integer, which must be equal.
fn last_digit_unit(printed: &str) -> f64 {
    let (mantissa, exponent) = match printed.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (printed, 0),
    };
    match mantissa.split_once('.') {
        Some((_, decimals)) => 10f64.powi(exponent - decimals.len() as i32),
        None if exponent != 0 => 10f64.powi(exponent),
        None => 0.0,
    }
}

/// Whether the output's cell says what the document's does.
fn cells_agree(doc: &str, out: &str) -> bool {
    let (d, o) = (tokens(doc), tokens(out));
    d.len() == o.len()
        && d.iter().zip(&o).all(|pair| match pair {
            (Token::Text(a), Token::Text(b)) => a == b,
            (Token::Number(a, printed), Token::Number(b, _)) => {
                // A little over one unit: the unit itself is a rounded power of ten.
                (a - b).abs() <= last_digit_unit(printed) * (1.0 + 1e-9)
            }
            _ => false,
        })
}

/// Every difference between a document's table and the output's table of
/// the same heading, one line each (none: they agree).
fn differences(doc: &Table, out: &Table) -> Vec<String> {
    let mut problems = Vec::new();
    if doc.rows.len() != out.rows.len() {
        problems.push(format!(
            "{}: {} rows in the document, {} in the output",
            doc.heading,
            doc.rows.len(),
            out.rows.len()
        ));
    }
    for (r, (dr, or)) in doc.rows.iter().zip(&out.rows).enumerate() {
        if dr.len() != or.len() {
            problems.push(format!(
                "{}: row {r} has {} cells, the output {}",
                doc.heading,
                dr.len(),
                or.len()
            ));
            continue;
        }
        for (c, (dc, oc)) in dr.iter().zip(or).enumerate() {
            if !cells_agree(dc, oc) {
                problems.push(format!(
                    "{}: row {r} (the header is row 0) column {c}: the document says `{dc}`, `mbkf` prints `{oc}`",
                    doc.heading
                ));
            }
        }
    }
    problems
}

/// Every problem of a document's checked tables against the outputs of
/// their commands (`outputs`: the command's arguments to what it printed).
fn check(doc: &str, outputs: &BTreeMap<String, String>) -> Vec<String> {
    let blocks = match checked_blocks(doc) {
        Ok(b) => b,
        Err(e) => return vec![e],
    };
    if blocks.is_empty() {
        return vec!["no checked block in the document".into()];
    }
    let mut problems = Vec::new();
    for (args, doc_tables) in &blocks {
        let Some(printed) = outputs.get(args) else {
            problems.push(format!("no output of `mbkf {args}`"));
            continue;
        };
        let out_tables = tables(printed);
        for t in doc_tables {
            match out_tables.iter().find(|o| o.heading == t.heading) {
                Some(o) => problems.extend(differences(t, o)),
                None => problems.push(format!("`mbkf {args}` prints no table `{}`", t.heading)),
            }
        }
    }
    problems
}

fn run_mbkf(args: &str) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args.split_whitespace())
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "mbkf {args} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("UTF-8 output")
}

#[test]
fn results_md_tables_are_what_their_commands_print() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/RESULTS.md");
    let doc = std::fs::read_to_string(&path).expect("docs/RESULTS.md is readable");
    let blocks = checked_blocks(&doc).expect("the checked blocks are well formed");
    let mut outputs = BTreeMap::new();
    for (args, _) in &blocks {
        outputs
            .entry(args.clone())
            .or_insert_with(|| run_mbkf(args));
    }
    let problems = check(&doc, &outputs);
    assert!(
        problems.is_empty(),
        "docs/RESULTS.md differs from the commands it names (rerun them and paste their tables):\n{}",
        problems.join("\n")
    );
}

const DOC: &str = "\
<!-- checked: mbkf paper -->
#### four-bar: RMSE

| sensors | method | position (rad) |
|---|---|---|
| encoder | errorEKF | 0.00492 |
| gyro-crank | errorEKF | 6.15e-4 |
<!-- end checked -->
";

fn printed(position: &str) -> BTreeMap<String, String> {
    let out = format!(
        "#### four-bar: RMSE\n\n| sensors | method | position (rad) |\n|--|--|--|\n\
         | encoder | errorEKF | {position} |\n| gyro-crank | errorEKF | 6.15e-4 |\n"
    );
    BTreeMap::from([("paper".to_string(), out)])
}

#[test]
fn a_number_within_one_unit_of_the_last_digit_agrees() {
    assert!(check(DOC, &printed("0.00492")).is_empty());
    assert!(check(DOC, &printed("0.00493")).is_empty());
    assert!(check(DOC, &printed("4.92e-3")).is_empty());
}

#[test]
fn a_number_two_units_off_is_a_difference() {
    let problems = check(DOC, &printed("0.00494"));
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].contains("0.00492"), "{problems:?}");
}

#[test]
fn a_table_missing_from_the_output_is_a_difference() {
    let out = BTreeMap::from([(
        "paper".to_string(),
        "#### five-bar: RMSE\n\n| a |\n".to_string(),
    )]);
    let problems = check(DOC, &out);
    assert!(
        problems.iter().any(|p| p.contains("prints no table")),
        "{problems:?}"
    );
}

#[test]
fn text_and_integers_must_be_equal() {
    assert!(!cells_agree("encoder 0", "encoder 1"));
    assert!(!cells_agree("yes", "no"));
    assert!(!cells_agree("50", "51"));
    assert!(cells_agree("0.0532 (0.0566)", "0.0533 (0.0566)"));
    assert!(cells_agree(
        "1.016 ± 0.004 [1.010, 1.022]",
        "1.016 ± 0.005 [1.011, 1.022]"
    ));
    assert!(!cells_agree(
        "1.016 ± 0.004 [1.010, 1.022]",
        "1.016 ± 0.004 [1.010]"
    ));
}

#[test]
fn a_document_without_checked_blocks_fails() {
    assert!(!check("# nothing checked\n", &BTreeMap::new()).is_empty());
}
