//! Errors are values: every failure names the field, the method or the time.

use std::fmt;

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// One problem with an input, located by a field path such as
/// `sensors[1].bar` or `linkage.bars[0].mass`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldError {
    pub path: String,
    pub message: String,
}

impl FieldError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

/// Everything that can go wrong in mbkf.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The input is invalid; all problems found, each naming its field.
    #[error("{}", join(.0))]
    Invalid(Vec<FieldError>),
    /// A numerical failure during a simulation or an observer run.
    #[error("{context} at t = {time:.3} s: {cause}")]
    Numerical {
        context: String,
        time: f64,
        cause: String,
    },
    /// The input could not be parsed (JSON syntax or types).
    #[error("{0}")]
    Parse(String),
    /// The run was cancelled by the caller.
    #[error("cancelled")]
    Cancelled,
}

fn join(errors: &[FieldError]) -> String {
    let parts: Vec<String> = errors.iter().map(ToString::to_string).collect();
    parts.join("; ")
}

impl Error {
    /// A single invalid field.
    pub fn field(path: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid(vec![FieldError::new(path, message)])
    }

    /// A numerical failure of `context` (a method or a simulation) at time `time`.
    pub fn numerical(context: impl Into<String>, time: f64, cause: impl Into<String>) -> Self {
        Error::Numerical {
            context: context.into(),
            time,
            cause: cause.into(),
        }
    }

    /// Adds `context` in front of the context of a numerical error, or in
    /// front of every path of an invalid-input error (an empty `context`
    /// leaves them as they are).
    pub fn within(self, context: &str) -> Self {
        if context.is_empty() {
            return self;
        }
        match self {
            Error::Numerical {
                context: c,
                time,
                cause,
            } => Error::Numerical {
                context: format!("{context}: {c}"),
                time,
                cause,
            },
            Error::Invalid(errors) => Error::Invalid(
                errors
                    .into_iter()
                    .map(|e| FieldError {
                        path: if e.path.is_empty() {
                            context.to_string()
                        } else {
                            format!("{context}.{}", e.path)
                        },
                        message: e.message,
                    })
                    .collect(),
            ),
            other => other,
        }
    }

    /// The field errors, when the input was invalid.
    pub fn field_errors(&self) -> &[FieldError] {
        match self {
            Error::Invalid(e) => e,
            _ => &[],
        }
    }
}

/// A number as messages show it: plain when moderate, in exponent form
/// when huge or tiny (`1e308`, not 309 digits).
pub fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Collects field errors so that validation reports every problem at once.
#[derive(Debug, Default)]
pub struct Problems(pub Vec<FieldError>);

impl Problems {
    pub fn push(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.0.push(FieldError::new(path, message));
    }

    /// Requires `value` to be finite and strictly positive.
    pub fn positive(&mut self, path: impl Into<String>, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.push(
                path,
                format!("must be a finite number > 0 (got {})", show(value)),
            );
        }
    }

    /// Requires `value` to be finite.
    pub fn finite(&mut self, path: impl Into<String>, value: f64) {
        if !value.is_finite() {
            self.push(
                path,
                format!("must be a finite number (got {})", show(value)),
            );
        }
    }

    /// Requires `lo <= value <= hi`.
    pub fn in_range(&mut self, path: impl Into<String>, value: f64, lo: f64, hi: f64) {
        if !(value.is_finite() && value >= lo && value <= hi) {
            self.push(
                path,
                format!(
                    "must be between {} and {} (got {})",
                    show(lo),
                    show(hi),
                    show(value)
                ),
            );
        }
    }

    /// Requires `0 < value <= hi`.
    pub fn positive_at_most(&mut self, path: impl Into<String>, value: f64, hi: f64) {
        if !(value.is_finite() && value > 0.0 && value <= hi) {
            self.push(
                path,
                format!(
                    "must be a number > 0 and <= {} (got {})",
                    show(hi),
                    show(value)
                ),
            );
        }
    }

    /// Requires `0 <= value <= hi`.
    pub fn non_negative_at_most(&mut self, path: impl Into<String>, value: f64, hi: f64) {
        if !(value.is_finite() && value >= 0.0 && value <= hi) {
            self.push(
                path,
                format!(
                    "must be a number >= 0 and <= {} (got {})",
                    show(hi),
                    show(value)
                ),
            );
        }
    }

    /// Requires `|value| <= limit`.
    pub fn magnitude_at_most(&mut self, path: impl Into<String>, value: f64, limit: f64) {
        self.in_range(path, value, -limit, limit);
    }

    pub fn extend(&mut self, prefix: &str, err: Error) {
        match err.within(prefix) {
            Error::Invalid(e) => self.0.extend(e),
            other => self.push(prefix, other.to_string()),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `Ok(value)` when no problem was found, else every problem.
    pub fn into_result<T>(self, value: T) -> Result<T> {
        if self.0.is_empty() {
            Ok(value)
        } else {
            Err(Error::Invalid(self.0))
        }
    }
}
