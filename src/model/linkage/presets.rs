//! The preset mechanisms as linkage descriptions: the paper's four-bar and
//! five-bar (Section 2, Tables 1-2) and mbkf's own (a pendulum, a
//! crank-rocker four-bar, a heavy five-bar), in one table, [`PRESETS`],
//! that every front end reads (the CLI's `--mechanism`, the scenario
//! schema's enum, the page's `presets()`).
//!
//! A preset is a row: its name, label, description builder, whether it is
//! one of the paper's and its default sensor set (the methods' values tuned
//! on it are the observers', `observers/tuned.rs`). The
//! paper's own studies (paper tables, seeds, robust-eval, mixed sets,
//! window studies, the paper's reference values) loop over
//! [`PAPER_NAMES`]; everything that takes any preset over [`NAMES`].

use super::{BarSpec, BodySpec, DofSpec, LinkageDescription, PointSpec, SliderSpec};
use std::f64::consts::PI;

fn point(name: &str, x: f64, y: f64, fixed: bool) -> PointSpec {
    PointSpec {
        name: name.into(),
        x,
        y,
        fixed,
    }
}

fn bar(name: &str, from: &str, to: &str, mass: f64, length: Option<f64>) -> BarSpec {
    BarSpec {
        name: name.into(),
        from: from.into(),
        to: to.into(),
        mass,
        length,
    }
}

fn body(
    name: &str,
    points: &[&str],
    mass: f64,
    length: Option<f64>,
    centre: Option<[f64; 2]>,
    inertia: Option<f64>,
) -> BodySpec {
    BodySpec {
        name: name.into(),
        points: points.iter().map(|p| (*p).into()).collect(),
        mass,
        length,
        centre,
        inertia,
    }
}

fn dof(bar: &str, angle: f64) -> DofSpec {
    DofSpec {
        bar: bar.into(),
        slider: None,
        angle: Some(angle),
        position: None,
        velocity: 0.0,
        damping: 0.0,
        torque: 0.0,
    }
}

/// A description under gravity `(0, -9.81)`: every preset is built here, so
/// that a field the description gains is given once.
fn linkage(
    name: &str,
    points: Vec<PointSpec>,
    bars: Vec<BarSpec>,
    dofs: Vec<DofSpec>,
) -> LinkageDescription {
    LinkageDescription {
        name: name.into(),
        gravity: [0.0, -9.81],
        points,
        bars,
        bodies: vec![],
        dofs,
        sliders: vec![],
    }
}

/// Four-bar linkage (1 DOF): ground A-B = 10 m, crank A-P1 (2 m, 2 kg),
/// coupler P1-P2 (8 m, 8 kg), rocker P2-B (5 m, 5 kg); crank at pi/3,
/// assembled with P2 above the x axis; gravity only.
pub fn four_bar() -> LinkageDescription {
    linkage(
        "four-bar",
        vec![
            point("A", 0.0, 0.0, true),
            point("B", 10.0, 0.0, true),
            point("P1", 0.0, 2.0, false),
            point("P2", 10.0, 5.0, false),
        ],
        vec![
            bar("crank", "A", "P1", 2.0, Some(2.0)),
            bar("coupler", "P1", "P2", 8.0, Some(8.0)),
            bar("rocker", "B", "P2", 5.0, Some(5.0)),
        ],
        vec![dof("crank", PI / 3.0)],
    )
}

/// Five-bar linkage (2 DOF): ground A-B = 3 m, left crank A-P1 (0.5 m,
/// 3 kg), left coupler P1-P2 (sqrt(4.25) m, 1 kg), right coupler P2-P3
/// (sqrt(10.25) m, 2 kg), right crank B-P3 (0.5 m, 3 kg); cranks at 0 and
/// pi; lengths are the distances of the initial points.
pub fn five_bar() -> LinkageDescription {
    linkage(
        "five-bar",
        five_bar_points(),
        five_bar_bars(1.0),
        five_bar_dofs(),
    )
}

fn five_bar_points() -> Vec<PointSpec> {
    vec![
        point("A", 0.0, 0.0, true),
        point("B", 3.0, 0.0, true),
        point("P1", 0.5, 0.0, false),
        point("P2", 0.0, 2.0, false),
        point("P3", 2.5, 0.0, false),
    ]
}

/// The five-bar's bars with every mass times `scale`.
fn five_bar_bars(scale: f64) -> Vec<BarSpec> {
    vec![
        bar("left-crank", "A", "P1", 3.0 * scale, None),
        bar("left-coupler", "P1", "P2", 1.0 * scale, None),
        bar("right-coupler", "P2", "P3", 2.0 * scale, None),
        bar("right-crank", "B", "P3", 3.0 * scale, None),
    ]
}

fn five_bar_dofs() -> Vec<DofSpec> {
    vec![dof("left-crank", 0.0), dof("right-crank", PI)]
}

/// The pendulum's initial angle (rad from +x): 60 degrees out from hanging
/// straight down (-pi/2), so that it swings through +-60 degrees.
pub const PENDULUM_ANGLE: f64 = -PI / 2.0 + PI / 3.0;

/// Pendulum (1 DOF): one uniform bar "rod" (2 m, 5 kg) hinged at the fixed
/// point O = (0, 0), its tip P free. The DOF is the rod's angle from +x,
/// initially [`PENDULUM_ANGLE`] (-pi/6: 60 degrees from hanging down), at
/// rest; gravity alone swings it through +-60 degrees (small-angle period
/// `2 pi sqrt(2 L / 3 g)` = 2.3 s, a little longer at this amplitude).
pub fn pendulum() -> LinkageDescription {
    let (x, y) = (2.0 * PENDULUM_ANGLE.cos(), 2.0 * PENDULUM_ANGLE.sin());
    linkage(
        "pendulum",
        vec![point("O", 0.0, 0.0, true), point("P", x, y, false)],
        vec![bar("rod", "O", "P", 5.0, Some(2.0))],
        vec![dof("rod", PENDULUM_ANGLE)],
    )
}

/// A second four-bar (1 DOF), a Grashof crank-rocker: ground A-B = 4 m,
/// crank A-P1 (1 m, 1 kg), coupler P1-P2 (sqrt(13) m, 4 kg), rocker B-P2
/// (2 m, 2 kg); the crank at 0, so P1 = (1, 0) and P2 = (4, 2), the rocker
/// upright: |P2 - P1| = |(3, 2)| = sqrt(13) exactly.
///
/// Why this assignment of the lengths 1, 2, sqrt(13) (masses 1, 2,
/// 4 kg with them): shortest + longest = 1 + 4 <= 2 + sqrt(13), so it is
/// Grashof, and the shortest link is the crank, beside the ground: a
/// crank-rocker, whose crank can turn all the way round. With coupler c
/// and rocker r, `c^2 + r^2 = 17` and the diagonal B-P1 has
/// `17 - 8 cos(theta)`, so `cos(mu) = 8 cos(theta) / (4 sqrt(13))`: the
/// transmission angle `mu` between coupler and rocker stays within 56 to
/// 124 degrees at every crank angle, far from the singular 0 and 180
/// (swapping coupler and rocker gives the same range; this one starts at
/// whole-number points). Started at rest it swings under gravity alone.
pub fn four_bar_crank_rocker() -> LinkageDescription {
    linkage(
        "crank-rocker",
        vec![
            point("A", 0.0, 0.0, true),
            point("B", 4.0, 0.0, true),
            point("P1", 1.0, 0.0, false),
            point("P2", 4.0, 2.0, false),
        ],
        vec![
            bar("crank", "A", "P1", 1.0, Some(1.0)),
            bar("coupler", "P1", "P2", 4.0, Some(13f64.sqrt())),
            bar("rocker", "B", "P2", 2.0, Some(2.0)),
        ],
        vec![dof("crank", 0.0)],
    )
}

/// The paper's five-bar with every mass ten times (30, 10, 20, 30 kg), the
/// same geometry and initial angles. Under gravity alone its motion is the
/// five-bar's (mass matrix and gravity force both scale by ten); it differs
/// where a force does not scale: the unmodelled damping and torque of
/// `modelErrors`, and the estimated forces (ten times).
pub fn heavy_five_bar() -> LinkageDescription {
    linkage(
        "heavy-five-bar",
        five_bar_points(),
        five_bar_bars(10.0),
        five_bar_dofs(),
    )
}

/// The paper's four-bar with a disc for its crank (docs/ALGORITHMS.md,
/// "Rigid bodies"): the disc is hinged at its centre A, radius 2 m (the
/// crank pin P1 on its rim), 2 kg, `I = m r^2 / 2 = 4 kg m^2`, so gravity
/// has no torque on it; coupler and rocker as the paper's.
pub fn disc_crank_four_bar() -> LinkageDescription {
    let mut d = with_bodies(
        "disc-crank-four-bar",
        vec![
            point("A", 0.0, 0.0, true),
            point("B", 10.0, 0.0, true),
            point("P1", 0.0, 2.0, false),
            point("P2", 10.0, 5.0, false),
        ],
        vec![
            bar("coupler", "P1", "P2", 8.0, Some(8.0)),
            bar("rocker", "B", "P2", 5.0, Some(5.0)),
        ],
        vec![body(
            "disc",
            &["A", "P1"],
            2.0,
            Some(2.0),
            Some([0.0, 0.0]),
            Some(4.0),
        )],
    );
    d.dofs = vec![dof("disc", PI / 3.0)];
    d
}

/// A Watt six-bar (1 DOF): the ground (A, D, G) and the ternary rocker
/// D-C-E are its two ternary links, joined at D. The crank A-B (1 m,
/// 1 kg) drives the four-bar A-B-C-D (coupler B-C 2 kg); the rocker's third
/// point E drives the four-bar D-E-F-G (link E-F 1 kg, output G-F 2 kg).
/// The rocker (3 kg) keeps its outline's centre and inertia; lengths and
/// shape are those of the drawn points. Loop A-B-C-D is Grashof with the
/// crank shortest (1 + 4.03 <= 4 + 3.04): the crank can turn round.
pub fn watt_six_bar() -> LinkageDescription {
    let mut d = with_bodies(
        "watt-six-bar",
        vec![
            point("A", 0.0, 0.0, true),
            point("D", 4.0, 0.0, true),
            point("G", 8.0, 0.0, true),
            point("B", 0.0, 1.0, false),
            point("C", 3.5, 3.0, false),
            point("E", 5.5, 2.5, false),
            point("F", 7.0, 3.5, false),
        ],
        vec![
            bar("crank", "A", "B", 1.0, None),
            bar("coupler", "B", "C", 2.0, None),
            bar("link", "E", "F", 1.0, None),
            bar("output", "G", "F", 2.0, None),
        ],
        vec![body("rocker", &["D", "C", "E"], 3.0, None, None, None)],
    );
    d.dofs = vec![dof("crank", PI / 2.0)];
    d
}

/// The slider-crank's crank radius, connecting rod and offset (m), and the
/// piston's mass (kg): docs/ALGORITHMS.md, "Mechanisms".
pub const SLIDER_CRANK: SliderCrank = SliderCrank {
    crank: 0.5,
    rod: 2.0,
    offset: 0.0,
    piston: 3.0,
};

/// The offset slider-crank driven at the piston: the guide 0.2 m above the
/// crank's pivot.
pub const OFFSET_SLIDER_CRANK: SliderCrank = SliderCrank {
    crank: 0.5,
    rod: 2.0,
    offset: 0.2,
    piston: 3.0,
};

/// A slider-crank's dimensions: crank `r`, rod `l`, the guide's offset `e`
/// (the guide is the line `y = e` along +x) and the piston's mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliderCrank {
    pub crank: f64,
    pub rod: f64,
    pub offset: f64,
    pub piston: f64,
}

impl SliderCrank {
    /// The piston's place along the guide at crank angle `theta`:
    /// `x = r cos(theta) + sqrt(l^2 - (r sin(theta) - e)^2)`.
    pub fn piston_at(&self, theta: f64) -> f64 {
        let (r, l, e) = (self.crank, self.rod, self.offset);
        let across = r * libm::sin(theta) - e;
        r * libm::cos(theta) + (l * l - across * across).sqrt()
    }

    /// The linkage at crank angle `theta`: crank O-A (2 kg), rod A-B
    /// (4 kg), the piston B on the guide `y = e`.
    fn linkage(&self, name: &str, theta: f64) -> LinkageDescription {
        let (r, l) = (self.crank, self.rod);
        let a = [r * libm::cos(theta), r * libm::sin(theta)];
        let mut d = linkage(
            name,
            vec![
                point("O", 0.0, 0.0, true),
                point("A", a[0], a[1], false),
                point("B", self.piston_at(theta), self.offset, false),
            ],
            vec![
                bar("crank", "O", "A", 2.0, Some(r)),
                bar("rod", "A", "B", 4.0, Some(l)),
            ],
            vec![],
        );
        d.sliders = vec![SliderSpec {
            name: "piston".into(),
            point: "B".into(),
            through: Some([0.0, self.offset]),
            direction: Some([1.0, 0.0]),
            bar: None,
            mass: self.piston,
        }];
        d
    }
}

/// The slider-crank (1 DOF, the crank angle): crank 0.5 m, 2 kg; rod 2 m,
/// 4 kg; a 3 kg piston on a horizontal guide through the crank's pivot;
/// the crank at pi/3, at rest, swinging under gravity.
pub fn slider_crank() -> LinkageDescription {
    let mut d = SLIDER_CRANK.linkage("slider-crank", PI / 3.0);
    d.dofs = vec![dof("crank", PI / 3.0)];
    d
}

/// The offset slider-crank driven at the piston (1 DOF, the piston's
/// displacement, m): [`OFFSET_SLIDER_CRANK`], started at rest with the
/// crank 0.6 rad from hanging, so that under gravity it swings about the
/// hanging crank and the piston stays clear of the dead centres, where a
/// piston DOF locks.
pub fn offset_slider_crank() -> LinkageDescription {
    let theta = -PI / 2.0 + 0.6;
    let mut d = OFFSET_SLIDER_CRANK.linkage("offset-slider-crank", theta);
    d.dofs = vec![DofSpec {
        bar: String::new(),
        slider: Some("piston".into()),
        angle: None,
        position: Some(OFFSET_SLIDER_CRANK.piston_at(theta)),
        velocity: 0.0,
        damping: 0.0,
        torque: 0.0,
    }];
    d
}

/// The inverted slider-crank (1 DOF, the crank angle): crank O-A (0.5 m,
/// 2 kg); the guide bar C-D (2.5 m, 3 kg) hinged at C, 1.5 m from O; a
/// 1 kg block at A slides along it. |A - C| stays within 1 to 2 m, so the
/// crank turns round and the block stays on the guide bar.
pub fn inverted_slider_crank() -> LinkageDescription {
    let theta = PI / 3.0;
    let a = [0.5 * libm::cos(theta), 0.5 * libm::sin(theta)];
    let c = [1.5, 0.0];
    let (dx, dy) = (a[0] - c[0], a[1] - c[1]);
    let k = 2.5 / (dx * dx + dy * dy).sqrt();
    let mut d = linkage(
        "inverted-slider-crank",
        vec![
            point("O", 0.0, 0.0, true),
            point("C", c[0], c[1], true),
            point("A", a[0], a[1], false),
            point("D", c[0] + k * dx, c[1] + k * dy, false),
        ],
        vec![
            bar("crank", "O", "A", 2.0, Some(0.5)),
            bar("guide", "C", "D", 3.0, Some(2.5)),
        ],
        vec![dof("crank", theta)],
    );
    d.sliders = vec![SliderSpec {
        name: "block".into(),
        point: "A".into(),
        through: None,
        direction: None,
        bar: Some("guide".into()),
        mass: 1.0,
    }];
    d
}

/// [`linkage`] with bodies (the DOFs set by the caller).
fn with_bodies(
    name: &str,
    points: Vec<PointSpec>,
    bars: Vec<BarSpec>,
    bodies: Vec<BodySpec>,
) -> LinkageDescription {
    let mut d = linkage(name, points, bars, vec![]);
    d.bodies = bodies;
    d
}

/// One preset: every front end reads these rows.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// The name a scenario's `mechanism` and `--mechanism` take.
    pub name: &'static str,
    /// For a UI's list.
    pub label: &'static str,
    pub describe: fn() -> LinkageDescription,
    /// One of the paper's two (its studies run on these alone).
    pub in_paper: bool,
    /// The named sensor set a UI and `mbkf tune` start from.
    pub default_sensors: &'static str,
}

/// The presets, in the order the UI lists them.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "four-bar",
        label: "Four-bar (paper)",
        describe: four_bar,
        in_paper: true,
        default_sensors: "encoder",
    },
    Preset {
        name: "five-bar",
        label: "Five-bar (paper)",
        describe: five_bar,
        in_paper: true,
        default_sensors: "encoder",
    },
    Preset {
        name: "pendulum",
        label: "Pendulum (2 m, 5 kg)",
        describe: pendulum,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "crank-rocker",
        label: "Four-bar crank-rocker (4, 1, sqrt 13, 2 m)",
        describe: four_bar_crank_rocker,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "heavy-five-bar",
        label: "Heavy five-bar (paper's, masses x10)",
        describe: heavy_five_bar,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "disc-crank-four-bar",
        label: "Four-bar with a disc crank",
        describe: disc_crank_four_bar,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "watt-six-bar",
        label: "Watt six-bar (ternary rocker)",
        describe: watt_six_bar,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "slider-crank",
        label: "Slider-crank (0.5, 2 m, 3 kg piston)",
        describe: slider_crank,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "offset-slider-crank",
        label: "Offset slider-crank driven at the piston",
        describe: offset_slider_crank,
        in_paper: false,
        default_sensors: "encoder",
    },
    Preset {
        name: "inverted-slider-crank",
        label: "Inverted slider-crank (block on a turning guide)",
        describe: inverted_slider_crank,
        in_paper: false,
        default_sensors: "encoder",
    },
];

const fn paper_count() -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < PRESETS.len() {
        if PRESETS[i].in_paper {
            n += 1;
        }
        i += 1;
    }
    n
}

/// Every preset's name, in [`PRESETS`]' order.
pub const NAMES: [&str; PRESETS.len()] = {
    let mut out = [""; PRESETS.len()];
    let mut i = 0;
    while i < PRESETS.len() {
        out[i] = PRESETS[i].name;
        i += 1;
    }
    out
};

/// The paper's presets (four-bar, five-bar): the paper's studies.
pub const PAPER_NAMES: [&str; paper_count()] = {
    let mut out = [""; paper_count()];
    let (mut i, mut k) = (0, 0);
    while i < PRESETS.len() {
        if PRESETS[i].in_paper {
            out[k] = PRESETS[i].name;
            k += 1;
        }
        i += 1;
    }
    out
};

/// The row of the preset named `name`.
pub fn preset(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The preset named `name`.
pub fn by_name(name: &str) -> Option<LinkageDescription> {
    preset(name).map(|p| (p.describe)())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The TypeScript union of mechanism names is the table's names: the
    /// npm package's types cannot fall behind a new row.
    #[test]
    fn the_typescript_mechanism_names_are_the_tables() {
        let types = include_str!("../../wasm/types.d.ts");
        let line = types
            .lines()
            .find(|l| l.starts_with("export type MechanismName ="))
            .expect("types.d.ts declares MechanismName");
        let names: Vec<&str> = line.split('"').skip(1).step_by(2).collect();
        assert_eq!(names, NAMES);
    }
}
