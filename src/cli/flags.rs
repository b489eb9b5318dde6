//! The flags that set a scenario field, each declared once: the flag, the
//! field it sets (its path as the validation names it, e.g.
//! `filter.mlWindow`; docs/scenario.schema.json) and how it sets it. Both
//! applying the flags and naming a field's problems by its flag read these
//! rows ([`Given`]), so there is no separate list of renames to keep in
//! step. Also the flag groups that `run`, `paper` and `sweep` share, and
//! the values the tool parses itself (names and lists of names).

use super::failure::{Failure, Res};
use clap::Args;
use mbkf::experiment::scenario::{default_warmup, Mechanism, Scenario, Sensors};
use mbkf::filter::ShapingRule;
use mbkf::model::linkage::presets;
use mbkf::model::sensors::all_set_names;
use mbkf::observers::{Method, PAPER_METHODS};

/// A flag that sets one field of the scenario.
pub struct FieldFlag<A> {
    /// The flag as typed.
    pub flag: &'static str,
    /// The field it sets, as validation paths name it.
    pub field: &'static str,
    /// Sets the field from the parsed arguments; `Ok(false)`: the flag was
    /// not given. A value the tool itself parses (a name, a file) fails
    /// here, under the flag's name.
    pub apply: fn(&A, &mut Scenario) -> Res<bool>,
}

/// The field flags of a command, and which of them were given.
#[derive(Default)]
pub struct Given {
    rows: Vec<Row>,
}

struct Row {
    flag: &'static str,
    field: &'static str,
    given: bool,
}

impl Given {
    /// Applies `flags` of `args` to `scenario` and records them. A command
    /// with several scenarios applies each of them.
    pub fn apply<A>(
        &mut self,
        flags: &[FieldFlag<A>],
        args: &A,
        scenario: &mut Scenario,
    ) -> Res<()> {
        for f in flags {
            let given = (f.apply)(args, scenario)?;
            match self.rows.iter_mut().find(|r| r.flag == f.flag) {
                Some(r) => r.given |= given,
                None => self.rows.push(Row {
                    flag: f.flag,
                    field: f.field,
                    given,
                }),
            }
        }
        Ok(())
    }

    /// The failure of `e`. A problem of a field set by a given flag is
    /// named by the flag, the field in parentheses (`--dt (dt): must be in
    /// (0, 0.05] s (got 0)`), or a place inside the field as the flag's
    /// value names it (`--linkage: bars[0].mass: ...`). When flags were
    /// given, a problem of a field that a flag not given sets says which
    /// (`warmup (set it with --warmup): ...`: the paper's 20 s warm-up
    /// after `--duration 10`).
    pub fn failure(&self, e: mbkf::Error) -> Failure {
        let mbkf::Error::Invalid(list) = &e else {
            return Failure::from(e);
        };
        let any_given = self.rows.iter().any(|r| r.given);
        let parts: Vec<String> = list
            .iter()
            .map(|f| match self.row_of(&f.path) {
                // A place inside the flag's value (a --linkage file's
                // `bars[0].mass`) is named as in the value.
                Some(r) if r.given => match f.path[r.field.len()..].strip_prefix('.') {
                    Some(inside) => format!("{}: {inside}: {}", r.flag, f.message),
                    None => format!("{} ({}): {}", r.flag, f.path, f.message),
                },
                Some(r) if any_given => {
                    format!("{} (set it with {}): {}", f.path, r.flag, f.message)
                }
                _ => f.to_string(),
            })
            .collect();
        Failure::Input(parts.join("; "))
    }

    /// `e` without the problems of fields that no flag of the command sets,
    /// for a command whose other fields are its own placeholders
    /// (`simulate`); all of them if that would leave none.
    pub fn only_flagged(&self, e: mbkf::Error) -> mbkf::Error {
        match e {
            mbkf::Error::Invalid(list) => {
                let (flagged, other): (Vec<_>, Vec<_>) = list
                    .into_iter()
                    .partition(|f| self.row_of(&f.path).is_some());
                mbkf::Error::Invalid(if flagged.is_empty() { other } else { flagged })
            }
            other => other,
        }
    }

    /// The row whose field is `path` or contains it (`mechanism` for
    /// `mechanism.bars[0].mass`), a given one first.
    fn row_of(&self, path: &str) -> Option<&Row> {
        let inside = |r: &&Row| {
            path.strip_prefix(r.field)
                .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
        };
        let mut rows = self.rows.iter().filter(inside);
        let first = rows.next()?;
        Some(if first.given {
            first
        } else {
            rows.find(|r| r.given).unwrap_or(first)
        })
    }

    /// The (flag, field) rows offered, for the tests.
    #[cfg(test)]
    pub fn rows(&self) -> impl Iterator<Item = (&'static str, &'static str)> + '_ {
        self.rows.iter().map(|r| (r.flag, r.field))
    }
}

/// `--duration` and `--warmup` (run, paper, sweep).
#[derive(Args)]
pub struct Timing {
    /// Simulated time of every run (s) [default: 180, the paper's; `run SCENARIO.json`: the
    /// file's].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Statistics use t >= warmup (s); must be below the duration [default: min(20, duration / 5),
    /// the paper's 20 s for its 180 s; `run SCENARIO.json`: the file's].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub warmup: Option<f64>,
}

pub const TIMING: &[FieldFlag<Timing>] = &[
    FieldFlag {
        flag: "--duration",
        field: "duration",
        apply: |a, sc| {
            let Some(d) = a.duration else {
                return Ok(false);
            };
            // A warm-up on the default rule follows the new duration, unless --warmup sets it.
            if a.warmup.is_none() && sc.warmup == default_warmup(sc.duration) {
                sc.warmup = default_warmup(d);
            }
            sc.duration = d;
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--warmup",
        field: "warmup",
        apply: |a, sc| Ok(a.warmup.map(|w| sc.warmup = w).is_some()),
    },
];

/// `--method` (run, paper).
#[derive(Args)]
pub struct MethodArg {
    #[arg(long, help = method_help())]
    pub method: Option<String>,
}

/// `--method`'s help, with the methods table's names.
fn method_help() -> String {
    format!(
        "A method ({}), a comma-separated list, all (every method) or paper (the paper's three) \
         [default: paper; `run SCENARIO.json`: the file's]",
        Method::names()
    )
}

pub const METHOD: &[FieldFlag<MethodArg>] = &[FieldFlag {
    flag: "--method",
    field: "methods",
    apply: |a, sc| {
        let Some(text) = &a.method else {
            return Ok(false);
        };
        sc.methods = parse_methods(text)?;
        Ok(true)
    },
}];

/// `--seeds` (paper, sweep): not a scenario field, a list of scenarios.
#[derive(Args)]
pub struct SeedsArg {
    /// Run every scenario with several noise seeds: N (seeds 1..N) or a list (3,7,11); every
    /// RMSE and lag-1 becomes mean ± std over the seeds (JSON: {"mean", "std", "seeds":
    /// [...]}); `paper` adds the per-seed ratios between methods.
    #[arg(long, value_name = "N|LIST")]
    pub seeds: Option<String>,
}

impl SeedsArg {
    /// The seeds, when given.
    pub fn parse(&self) -> Res<Option<Vec<u32>>> {
        let Some(text) = &self.seeds else {
            return Ok(None);
        };
        mbkf::study::seeds::parse_seeds(text)
            .map(Some)
            .map_err(|e| {
                // Its problems are of the whole list (path "seeds", the wasm
                // API's option): here, of the flag.
                let list: Vec<String> = e
                    .field_errors()
                    .iter()
                    .map(|f| format!("--seeds: {}", f.message))
                    .collect();
                if list.is_empty() {
                    Failure::from(e)
                } else {
                    Failure::Input(list.join("; "))
                }
            })
    }
}

/// Sets the preset mechanism `name` (`--mechanism`); `Ok(false)`: none given.
pub fn set_mechanism(sc: &mut Scenario, name: Option<&str>) -> Res<bool> {
    let Some(name) = name else {
        return Ok(false);
    };
    if !presets::NAMES.contains(&name) {
        return Err(Failure::Input(format!(
            "--mechanism: unknown mechanism \"{name}\"; presets are {}",
            presets::NAMES.join(", ")
        )));
    }
    sc.mechanism = Mechanism::Preset(name.to_string());
    Ok(true)
}

/// Sets the named sensor set `name` (`--sensors`); `Ok(false)`: none given.
pub fn set_sensors(sc: &mut Scenario, name: Option<&str>) -> Res<bool> {
    let Some(name) = name else {
        return Ok(false);
    };
    if !all_set_names().any(|s| s == name) {
        return Err(Failure::Input(format!(
            "--sensors: unknown sensor set \"{name}\"; sets are {}",
            all_set_names().collect::<Vec<_>>().join(", ")
        )));
    }
    sc.sensors = Sensors::Named(name.to_string());
    Ok(true)
}

/// `--method`: a method, a comma-separated list, `all` or `paper`.
pub fn parse_methods(text: &str) -> Res<Vec<Method>> {
    if text == "all" {
        return Ok(Method::all().collect());
    }
    if text == "paper" {
        return Ok(PAPER_METHODS.to_vec());
    }
    text.split(',')
        .map(|s| {
            Method::from_name(s.trim()).ok_or_else(|| {
                Failure::Input(format!(
                    "--method: unknown method \"{}\"; methods are {} (or all, or paper)",
                    s.trim(),
                    Method::names()
                ))
            })
        })
        .collect()
}

/// `--shaping-rule`: a rule or a comma-separated list, each rule once.
pub fn parse_rules(text: &str) -> Res<Vec<ShapingRule>> {
    let mut rules = Vec::new();
    for part in text.split(',') {
        let rule = ShapingRule::from_name(part.trim()).ok_or_else(|| {
            let names: Vec<&str> = ShapingRule::all().map(ShapingRule::name).collect();
            Failure::Input(format!(
                "--shaping-rule: unknown rule \"{}\"; rules are {}",
                part.trim(),
                names.join(", ")
            ))
        })?;
        if rules.contains(&rule) {
            return Err(Failure::Input(format!(
                "--shaping-rule: \"{}\" is listed twice",
                rule.name()
            )));
        }
        rules.push(rule);
    }
    Ok(rules)
}
