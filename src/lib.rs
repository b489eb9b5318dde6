//! mbkf: state and force observers on planar multibody models.
//!
//! The errorEKF (error-state extended Kalman filter with force estimation),
//! AerrorEKF (plant noise by maximum likelihood) and AerrorEKF_SH (adaptive
//! plus a shaping filter), on linkages in natural coordinates, tested with
//! the three-simulation method (Rodriguez, Sanjurjo and Naya, Sensors 2025).
//! See `ARCHITECTURE.md` for the map of modules and the flow of data.
//!
//! ```
//! use mbkf::experiment::run::{run, NativeClock, MAX_HISTORY_POINTS};
//! use mbkf::experiment::scenario::Scenario;
//!
//! // The paper's four-bar with an encoder, shortened to 30 s.
//! let scenario = Scenario::from_json(r#"{"duration": 30, "warmup": 5}"#)?;
//! let result = run(&scenario, MAX_HISTORY_POINTS, &mut NativeClock::default())?;
//! for m in &result.methods {
//!     // Better than the encoder's own noise (1 degree).
//!     assert!(m.rmse.position[0] < mbkf::model::sensors::ENCODER_STD);
//! }
//! # Ok::<(), mbkf::Error>(())
//! ```

// Index loops read like the matrix formulas they implement, and `!(x > 0.0)`
// is how the checks below also reject NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod experiment;
pub mod filter;
pub mod linalg;
pub mod model;
pub mod observers;
pub mod study;
pub mod trust;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};

/// The Rust snippets of the Markdown documents, compiled and run by
/// `cargo test --doc` (this item exists only for rustdoc's doctests).
#[cfg(doctest)]
pub mod markdown_snippets {
    #[doc = include_str!("../README.md")]
    pub struct Readme;
    #[doc = include_str!("../docs/API.md")]
    pub struct Api;
    #[doc = include_str!("../docs/ALGORITHMS.md")]
    pub struct Algorithms;
    #[doc = include_str!("../docs/READINGS.md")]
    pub struct Readings;
    #[doc = include_str!("../docs/PERFORMANCE.md")]
    pub struct Performance;
    #[doc = include_str!("../docs/PLAYGROUND.md")]
    pub struct Playground;
    #[doc = include_str!("../docs/RELIABILITY.md")]
    pub struct Reliability;
    #[doc = include_str!("../docs/RESULTS.md")]
    pub struct Results;
}
