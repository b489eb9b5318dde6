//! A [`LinkageDescription`] compiled into a [`Linkage`]: one stage per
//! file, run in the order their problems are reported (sizes, points,
//! bars, bodies, sliders, DOFs and the constraint count), then the mass
//! matrix and the gravity force of the valid description.

mod bars;
mod bodies;
mod dofs;
mod mass;
mod points;
mod sizes;
mod sliders;

use super::limits::{MAX_LENGTH, MAX_NAME, MIN_LENGTH};
use super::{Linkage, LinkageDescription};
use crate::error::{Problems, Result};
use crate::linalg::SparseRows;

impl Linkage {
    /// Validates `description` (every problem at once, each naming its
    /// field) and compiles it. It does not assemble: see
    /// [`Kinematics::assemble`](super::Kinematics::assemble).
    pub fn new(description: &LinkageDescription) -> Result<Self> {
        let d = description;
        let mut p = Problems::default();
        // Sizes first: the checks below compare names pairwise.
        if !sizes::check(d, &mut p) {
            return Err(crate::Error::Invalid(p.0));
        }
        let (points, moving) = points::layout(d, &mut p);
        let mut bars = bars::compile(d, &points, &mut p);
        let rigid = bodies::compile(d, &points, &mut bars, &mut p);
        let sliders = sliders::compile(d, &points, &bars, &mut p);
        let dofs = dofs::compile(d, &points, &bars, &sliders, &mut p);
        dofs::check_count(d, rigid.len(), moving, &mut p);
        p.into_result(())?;
        let n = 2 * moving + dofs.dofs.len();
        let (mass, gravity_force) = mass::assemble(&bars, &sliders, d.gravity, n);
        let mut initial_guess = Vec::with_capacity(n);
        for pt in d.points.iter().filter(|x| !x.fixed) {
            initial_guess.extend([pt.x, pt.y]);
        }
        initial_guess.extend(&dofs.initial_angles);
        Ok(Linkage {
            description: d.clone(),
            points,
            bars,
            rigid,
            sliders,
            dofs: dofs.dofs,
            gravity: d.gravity,
            moving,
            mass_rows: SparseRows::from_dense(&mass),
            mass,
            gravity_force,
            initial_angles: dofs.initial_angles,
            initial_velocities: dofs.initial_velocities,
            initial_guess,
        })
    }
}

/// Checks a point's, bar's or body's `name` at `path`: not blank, at most
/// `MAX_NAME` characters.
fn check_name(p: &mut Problems, path: String, name: &str) {
    if name.trim().is_empty() {
        p.push(path, "must not be empty");
    } else if name.chars().count() > MAX_NAME {
        p.push(
            path,
            format!(
                "must be at most {MAX_NAME} characters (got {})",
                name.chars().count()
            ),
        );
    }
}

/// The names of the described points, comma-separated (for error
/// messages).
fn point_names(d: &LinkageDescription) -> String {
    d.points
        .iter()
        .map(|x| x.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The index of the described point `name`.
fn find_point(d: &LinkageDescription, name: &str) -> Option<usize> {
    d.points.iter().position(|x| x.name == name)
}

/// The "no point named ..." message for `name`.
fn unknown_point(d: &LinkageDescription, name: &str) -> String {
    format!("no point named \"{name}\"; points are {}", point_names(d))
}

/// The names of the described bars, then bodies, comma-separated.
fn element_names(d: &LinkageDescription) -> String {
    d.bars
        .iter()
        .map(|x| x.name.as_str())
        .chain(d.bodies.iter().map(|x| x.name.as_str()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A problem at `path` if one of the first `earlier` bars and bodies (bars
/// first) is named `n` too.
fn check_duplicate(
    d: &LinkageDescription,
    p: &mut Problems,
    path: String,
    n: &str,
    earlier: usize,
) {
    let before = d
        .bars
        .iter()
        .map(|x| &x.name)
        .chain(d.bodies.iter().map(|x| &x.name));
    if before.take(earlier).any(|o| o == n) {
        p.push(path, format!("duplicate bar or body name \"{n}\""));
    }
}

/// The distance of two described points, checked as a length when it
/// stands for one (`length` not given).
fn described_length(
    d: &LinkageDescription,
    p: &mut Problems,
    path: String,
    f: usize,
    t: usize,
) -> f64 {
    let (pf, pt) = (&d.points[f], &d.points[t]);
    let dist = ((pf.x - pt.x).powi(2) + (pf.y - pt.y).powi(2)).sqrt();
    if !(dist > 0.0) {
        p.push(path, "the initial points coincide: give the length");
    } else if dist.is_finite() && !(MIN_LENGTH..=MAX_LENGTH).contains(&dist) {
        p.push(
            path,
            format!("the initial points are {dist} m apart: bars must be between {MIN_LENGTH} and {MAX_LENGTH} m long"),
        );
    }
    dist
}
