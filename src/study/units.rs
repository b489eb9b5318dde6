//! The units of the DOFs' levels as the tables and reports print them. Their
//! one source is each DOF's kind (`DofKind::units`: rad, rad/s, rad/s², N m
//! for an angle; m, m/s, m/s², N for a slider's displacement): a table of
//! DOFs of one kind gives the units in its header, a table of both kinds
//! beside each DOF's name.

use crate::experiment::levels::Level;
use crate::experiment::result::Labels;
use crate::experiment::scenario::Scenario;
use crate::model::linkage::{DofKind, Linkage};
use crate::observers::PlantNoiseMeaning;

/// The kinds of a table's DOFs, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct DofUnits {
    kinds: Vec<DofKind>,
}

impl DofUnits {
    pub fn new(kinds: Vec<DofKind>) -> Self {
        Self { kinds }
    }

    /// The kinds of a run's DOFs, from their labels: a name other than
    /// `slider`, or none (the labels leave the kinds out when every DOF is
    /// an angle), is an angle.
    pub fn of_labels(labels: &Labels) -> Self {
        Self::of_names(&labels.dof_kinds, labels.dofs.len())
    }

    /// The kinds of `g` DOFs from their names (`dofKinds` in JSON).
    pub fn of_names(names: &[String], g: usize) -> Self {
        let kind = |i: usize| match names.get(i).map(String::as_str) {
            Some(name) if name == DofKind::Slider.name() => DofKind::Slider,
            _ => DofKind::Angle,
        };
        Self::new((0..g).map(kind).collect())
    }

    /// The kinds of a scenario's DOFs, from its compiled mechanism; none
    /// (so the angle units) when it does not compile, a problem reported
    /// where the scenario is checked.
    pub fn of_scenario(scenario: &Scenario) -> Self {
        let kinds = scenario
            .linkage()
            .and_then(|d| Linkage::new(&d))
            .map(|l| l.dofs.iter().map(|d| d.kind).collect())
            .unwrap_or_default();
        Self::new(kinds)
    }

    /// The kinds' JSON names (`dofKinds`).
    pub fn names(&self) -> Vec<String> {
        self.kinds.iter().map(|k| k.name().to_string()).collect()
    }

    /// The kind every DOF has (an angle when there are none), or `None`
    /// for a linkage with both.
    pub fn shared(&self) -> Option<DofKind> {
        match self.kinds.first() {
            None => Some(DofKind::Angle),
            Some(&k) => self.kinds.iter().all(|&o| o == k).then_some(k),
        }
    }

    /// The kind of DOF `i` (an angle beyond the list).
    pub fn kind(&self, i: usize) -> DofKind {
        self.kinds.get(i).copied().unwrap_or(DofKind::Angle)
    }

    /// The unit of `level` for DOF `i`.
    pub fn unit(&self, i: usize, level: Level) -> &'static str {
        level_unit(level, self.kind(i))
    }

    /// A level's column heading: `position (rad)`, or `position` when the
    /// DOFs have both kinds (their cells carry the units, [`Self::dof_cell`]).
    pub fn heading(&self, level: Level) -> String {
        match self.shared() {
            Some(k) => format!("{} ({})", level.key(), level_unit(level, k)),
            None => level.key().to_string(),
        }
    }

    /// DOF `i`'s cell, named `name`: the name alone under headings with
    /// the units, else with its own units after it.
    pub fn dof_cell(&self, i: usize, name: &str) -> String {
        match self.shared() {
            Some(_) => name.to_string(),
            None => format!("{name} ({})", self.kind(i).units().join(", ")),
        }
    }

    /// The unit of a plant noise of `meaning` on these DOFs: the variance
    /// of an acceleration (the random walk's, per step, m²/s⁴ for a slider)
    /// or a white acceleration's intensity (m²/s³); both kinds' units for a
    /// linkage with both (one value serves every DOF).
    pub fn plant_noise(&self, meaning: PlantNoiseMeaning) -> String {
        let of = |k: DofKind| plant_noise_unit(meaning, k);
        match self.shared() {
            Some(k) => of(k),
            None => format!("{} or {}", of(DofKind::Angle), of(DofKind::Slider)),
        }
    }
}

/// The unit of `level` for a DOF of `kind`.
pub fn level_unit(level: Level, kind: DofKind) -> &'static str {
    let [position, velocity, acceleration, force] = kind.units();
    match level {
        Level::Position => position,
        Level::Velocity => velocity,
        Level::Acceleration => acceleration,
        Level::Force => force,
    }
}

/// The unit of a plant noise of `meaning` for a DOF of `kind`
/// (docs/ALGORITHMS.md, "Tuning constants"): the square of the position's
/// unit over s⁴ (a variance per step of the acceleration's random walk) or
/// s³ (an intensity).
pub fn plant_noise_unit(meaning: PlantNoiseMeaning, kind: DofKind) -> String {
    let time = match meaning {
        PlantNoiseMeaning::RandomWalk => "s⁴",
        PlantNoiseMeaning::Intensity => "s³",
    };
    format!("{}²/{time}", level_unit(Level::Position, kind))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_angle_keeps_the_levels_and_methods_units() {
        for l in Level::ALL {
            assert_eq!(level_unit(l, DofKind::Angle), l.unit());
        }
        for m in [PlantNoiseMeaning::RandomWalk, PlantNoiseMeaning::Intensity] {
            assert_eq!(plant_noise_unit(m, DofKind::Angle), m.unit());
        }
    }

    #[test]
    fn one_kind_in_the_header_both_beside_the_dofs() {
        let slider = DofUnits::new(vec![DofKind::Slider]);
        assert_eq!(slider.heading(Level::Force), "force (N)");
        assert_eq!(slider.dof_cell(0, "piston"), "piston");
        assert_eq!(slider.plant_noise(PlantNoiseMeaning::RandomWalk), "m²/s⁴");
        let mixed = DofUnits::new(vec![DofKind::Angle, DofKind::Slider]);
        assert_eq!(mixed.heading(Level::Velocity), "velocity");
        assert_eq!(
            mixed.dof_cell(0, "crank"),
            "crank (rad, rad/s, rad/s², N m)"
        );
        assert_eq!(mixed.dof_cell(1, "piston"), "piston (m, m/s, m/s², N)");
        assert_eq!(
            mixed.plant_noise(PlantNoiseMeaning::Intensity),
            "rad²/s³ or m²/s³"
        );
        let names = ["angle".to_string(), "slider".to_string()];
        assert_eq!(DofUnits::of_names(&names, 2), mixed);
        assert_eq!(DofUnits::of_names(&[], 1).shared(), Some(DofKind::Angle));
    }
}
