//! Results that say when to trust them: observability before a run
//! ([`mod@observability`]), the NEES/NIS consistency of a run's covariances
//! ([`consistency`]) and the lost-track test ([`lost_track`]);
//! docs/ALGORITHMS.md, "Observability", "Consistency: NEES and NIS" and
//! "Lost track".

pub mod consistency;
pub mod gramian;
pub mod lost_track;
pub mod observability;
pub mod riccati;

pub use observability::{observability, Observability};
