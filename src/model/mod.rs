//! The multibody model: a planar linkage in natural coordinates
//! (`linkage/`: description, kinematics, matrix-R dynamics, the paper's
//! presets) and the sensors on it (`sensors.rs`), and the two as the filter's model (`observed.rs`).

pub mod linkage;
pub mod observed;
pub mod sensors;
