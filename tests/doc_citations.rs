//! Comments and documents point at documents by heading
//! (`docs/ALGORITHMS.md, "Kinematics"`), never by section number or by
//! issue: this test holds every such citation in the sources to a heading
//! that exists, so renaming a heading without its citations fails here.

use std::fs;
use std::path::{Path, PathBuf};

const ROOTS: [&str; 6] = ["src", "tests", "www/js", "scripts", "benches", "docs"];
const SOURCE_EXTENSIONS: [&str; 7] = ["rs", "js", "mjs", "sh", "ts", "html", "md"];
/// The documents at the top, which cite the others too.
const TOP_DOCUMENTS: [&str; 4] = [
    "README.md",
    "ARCHITECTURE.md",
    "CHANGELOG.md",
    "npm/README.md",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| SOURCE_EXTENSIONS.contains(&e))
        {
            out.push(path);
        }
    }
}

/// The text with line breaks inside comments joined, so that a citation
/// wrapped over two comment lines reads as one.
fn joined(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let t = line.trim_start();
        let body = ["//!", "///", "//", "* ", "#"]
            .iter()
            .find_map(|p| t.strip_prefix(p))
            .unwrap_or(t);
        out.push_str(body.trim());
        out.push(' ');
    }
    out
}

/// A citation: the document's path as written and the headings it names.
#[derive(Debug, PartialEq)]
struct Citation {
    document: String,
    headings: Vec<String>,
}

/// Every `NAME.md, "Heading"` (also `NAME.md, "A" and "B"`, `"A" to
/// "B"`, with an optional opening parenthesis) in `text`.
fn citations(text: &str) -> Vec<Citation> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = text[from..].find(".md") {
        let end = from + i + 3;
        let start = text[..end]
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || "/_-.".contains(c)))
            .map_or(0, |s| s + 1);
        let document = text[start..end].to_string();
        let mut rest = &text[end..];
        from = end;
        let Some(r) = rest.strip_prefix(", ").or_else(|| rest.strip_prefix(" (")) else {
            continue;
        };
        rest = r;
        let mut headings = Vec::new();
        while let Some(r) = rest.strip_prefix('"') {
            let Some(close) = r.find('"') else { break };
            headings.push(r[..close].to_string());
            rest = &r[close + 1..];
            let next = [" and ", " to ", " or ", ", "]
                .iter()
                .find_map(|sep| rest.strip_prefix(sep).filter(|r| r.starts_with('"')));
            match next {
                Some(r) => rest = r,
                None => break,
            }
        }
        if !headings.is_empty() {
            out.push(Citation { document, headings });
        }
    }
    out
}

/// The headings of a Markdown document without their numbers
/// (`## 6.4 Absorbing ...` gives `Absorbing ...`).
fn headings(markdown: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in markdown.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
        }
        if fenced || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#').trim();
        let unnumbered = title.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.');
        out.push(unnumbered.trim().to_string());
    }
    out
}

/// The first "issue" followed by a number in `text`, if any.
fn issue_number(text: &str) -> Option<&str> {
    text.match_indices("issue ").find_map(|(i, w)| {
        let after = &text[i + w.len()..];
        let digits = after.len() - after.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        (digits > 0).then(|| &text[i..i + w.len() + digits])
    })
}

/// The document a citation names, from the repository's top.
fn document_path(top: &Path, cited: &str) -> Option<PathBuf> {
    let name = cited.trim_start_matches("../");
    [top.join(name), top.join("docs").join(name)]
        .into_iter()
        .find(|p| p.is_file())
}

#[test]
fn citations_are_found_in_text() {
    let text = joined(
        "//! see (docs/ALGORITHMS.md, \"Kinematics\") and\n\
         //! docs/RESULTS.md, \"A\" and\n//! \"B\"; README.md alone; x.md (\"C\" to \"D\")",
    );
    let found = citations(&text);
    assert_eq!(
        found,
        vec![
            Citation {
                document: "docs/ALGORITHMS.md".into(),
                headings: vec!["Kinematics".into()],
            },
            Citation {
                document: "docs/RESULTS.md".into(),
                headings: vec!["A".into(), "B".into()],
            },
            Citation {
                document: "x.md".into(),
                headings: vec!["C".into(), "D".into()],
            },
        ]
    );
    let cited = format!("see {} 7, and", "issue");
    assert_eq!(issue_number(&cited), Some(&cited[4..11]));
    assert_eq!(issue_number("an issue with 7"), None);
    assert_eq!(
        headings("# T\n```\n# not a heading\n```\n### 6.4 Absorbing it\n## 10. What"),
        vec!["T", "Absorbing it", "What"]
    );
}

#[test]
fn every_cited_heading_exists() {
    let top = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for root in ROOTS {
        sources(&top.join(root), &mut files);
    }
    files.extend(TOP_DOCUMENTS.iter().map(|d| top.join(d)));
    files.sort();
    assert!(files.len() > 50, "found only {} source files", files.len());
    let mut problems = Vec::new();
    let mut checked = 0;
    for file in &files {
        if file.ends_with("doc_citations.rs") {
            continue;
        }
        let text = joined(&fs::read_to_string(file).unwrap());
        let name = file.strip_prefix(top).unwrap().display().to_string();
        for c in citations(&text) {
            let Some(doc) = document_path(top, &c.document) else {
                problems.push(format!("{name}: {} does not exist", c.document));
                continue;
            };
            let titles = headings(&fs::read_to_string(doc).unwrap());
            for h in &c.headings {
                checked += 1;
                if !titles.iter().any(|t| t.starts_with(h.as_str())) {
                    problems.push(format!("{name}: {} has no heading \"{h}\"", c.document));
                }
            }
        }
        for pattern in [".md section ", ".md sections "] {
            if text.contains(pattern) {
                problems.push(format!(
                    "{name}: cites a section number (`{pattern}`): cite a heading"
                ));
            }
        }
        if let Some(at) = issue_number(&text) {
            problems.push(format!(
                "{name}: cites an issue number (`{at}`): say what is"
            ));
        }
    }
    assert!(
        checked > 20,
        "only {checked} citations found: is the parser blind?"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
