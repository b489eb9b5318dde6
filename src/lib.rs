//! mbkf: state and force observers on planar multibody models.
//!
//! See `ARCHITECTURE.md` for the map of modules and the flow of data.

// Index loops read like the matrix formulas they implement, and `!(x > 0.0)`
// is how the checks below also reject NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod evaluation;
pub mod linalg;
pub mod linkage;
pub mod observer;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod simulation;
pub mod study;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};
