//! The columns of a run's history as a table: one name per series, the
//! names of `mbkf run --history` (its `--help` lists them), in its order.
//! The CLI writes them with every step's values; the wasm API gives the
//! names with where each series is in the JS result, for the page's
//! Histories CSV.

use crate::experiment::run::{History, Labels};
use crate::observers::Method;

/// Which recorded quantity a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Position,
    Velocity,
    Acceleration,
    Force,
    /// A natural coordinate of `q`.
    Coordinate,
    Innovation,
    PlantNoise,
    Psi,
    Covariance,
}

impl Quantity {
    /// The field of the serialized history (`Motion`, `MethodHistory`).
    fn field(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Force => "force",
            Quantity::Coordinate => "coordinates",
            Quantity::Innovation => "innovation",
            Quantity::PlantNoise => "plantNoise",
            Quantity::Psi => "psi",
            Quantity::Covariance => "covariance",
        }
    }
}

/// Where a column's values are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    Time,
    /// Sensor j's readings (not in a `History`: the caller has them).
    Reading(usize),
    Truth(Quantity, usize),
    Model(Quantity, usize),
    /// The k-th method of the history.
    Method(usize, Quantity, usize),
    /// The k-th method's smoothed series (motion and covariance).
    Smoothed(usize, Quantity, usize),
}

/// One column: its name and its series.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    pub name: String,
    pub series: Series,
}

impl Series {
    /// The values in `h` (readings: in `readings`, one list per sensor).
    pub fn values<'a>(&self, h: &'a History, readings: &'a [Vec<f64>]) -> Option<&'a [f64]> {
        use crate::experiment::run::Motion;
        let motion = |m: &'a Motion, q: Quantity, i: usize| {
            let list = match q {
                Quantity::Position => &m.position,
                Quantity::Velocity => &m.velocity,
                Quantity::Acceleration => &m.acceleration,
                Quantity::Force => &m.force,
                Quantity::Coordinate => &m.coordinates,
                _ => return None,
            };
            list.get(i).map(Vec::as_slice)
        };
        match *self {
            Series::Time => Some(&h.time),
            Series::Reading(j) => readings.get(j).map(Vec::as_slice),
            Series::Truth(q, i) => motion(&h.truth, q, i),
            Series::Model(q, i) => motion(&h.model, q, i),
            Series::Method(k, q, i) => {
                let mh = h.methods.get(k)?;
                let list = match q {
                    Quantity::Innovation => &mh.innovation,
                    Quantity::PlantNoise => &mh.plant_noise,
                    Quantity::Psi => &mh.psi,
                    Quantity::Covariance => &mh.covariance,
                    _ => return motion(&mh.motion, q, i),
                };
                list.get(i).map(Vec::as_slice)
            }
            Series::Smoothed(k, q, i) => {
                let sh = h.methods.get(k)?.smoothed.as_ref()?;
                match q {
                    Quantity::Covariance => sh.covariance.get(i).map(Vec::as_slice),
                    _ => motion(&sh.motion, q, i),
                }
            }
        }
    }

    /// The dotted path of the series in the JS result's `history`
    /// (`truth.position.0`, `methods.1.psi.2`); `None` for readings.
    pub fn js_path(&self) -> Option<String> {
        let motion_or = |q: Quantity| match q {
            Quantity::Innovation | Quantity::PlantNoise | Quantity::Psi | Quantity::Covariance => {
                ""
            }
            _ => "motion.",
        };
        match *self {
            Series::Time => Some("time".into()),
            Series::Reading(_) => None,
            Series::Truth(q, i) => Some(format!("truth.{}.{i}", q.field())),
            Series::Model(q, i) => Some(format!("model.{}.{i}", q.field())),
            Series::Method(k, q, i) => {
                Some(format!("methods.{k}.{}{}.{i}", motion_or(q), q.field()))
            }
            Series::Smoothed(k, q, i) => Some(format!(
                "methods.{k}.smoothed.{}{}.{i}",
                motion_or(q),
                q.field()
            )),
        }
    }
}

/// The columns of a history with these labels and methods and `readings`
/// sensors' readings, in the order of `mbkf run --history`; with `smooth`,
/// each smoothing method's smoothed series after its own.
pub fn history_columns(
    labels: &Labels,
    methods: &[Method],
    readings: usize,
    smooth: bool,
) -> Vec<Column> {
    let mut cols = vec![Column {
        name: "t".into(),
        series: Series::Time,
    }];
    let level = ["position", "velocity", "acceleration"];
    let levels = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];
    // Truth: the reference force; the model without observer: none.
    let motion = |cols: &mut Vec<Column>,
                  prefix: &str,
                  at: &dyn Fn(Quantity, usize) -> Series,
                  force: bool| {
        for (i, d) in labels.dofs.iter().enumerate() {
            for (name, q) in level.iter().zip(levels) {
                cols.push(Column {
                    name: format!("{prefix}.{d}.{name}"),
                    series: at(q, i),
                });
            }
            if force {
                cols.push(Column {
                    name: format!("{prefix}.{d}.force"),
                    series: at(Quantity::Force, i),
                });
            }
        }
        for (c, name) in labels.coordinates.iter().enumerate() {
            cols.push(Column {
                name: format!("{prefix}.q.{name}"),
                series: at(Quantity::Coordinate, c),
            });
        }
    };
    motion(&mut cols, "gt", &|q, i| Series::Truth(q, i), true);
    motion(&mut cols, "model", &|q, i| Series::Model(q, i), false);
    for j in 0..readings {
        cols.push(Column {
            name: format!("reading.{j}"),
            series: Series::Reading(j),
        });
    }
    let g = labels.dofs.len();
    for (k, m) in methods.iter().enumerate() {
        let name = m.name();
        // A method without force states has no force column.
        let force = m.spec().estimates_force;
        motion(&mut cols, name, &|q, i| Series::Method(k, q, i), force);
        for j in 0..labels.sensors.len() {
            cols.push(Column {
                name: format!("{name}.innovation.{j}"),
                series: Series::Method(k, Quantity::Innovation, j),
            });
        }
        for (i, d) in labels.dofs.iter().enumerate() {
            cols.push(Column {
                name: format!("{name}.plantNoise.{d}"),
                series: Series::Method(k, Quantity::PlantNoise, i),
            });
        }
        for (q, tag) in [(Quantity::Psi, "psi"), (Quantity::Covariance, "P")] {
            for i in 0..3 * g {
                cols.push(Column {
                    name: format!("{name}.{tag}.{}.{}", labels.dofs[i % g], level[i / g]),
                    series: Series::Method(k, q, i),
                });
            }
        }
        if smooth && m.smooths() {
            for (i, d) in labels.dofs.iter().enumerate() {
                let quantities = levels
                    .iter()
                    .zip(level)
                    .chain(force.then_some((&Quantity::Force, "force")));
                for (&q, tag) in quantities {
                    cols.push(Column {
                        name: format!("{name}.smoothed.{d}.{tag}"),
                        series: Series::Smoothed(k, q, i),
                    });
                }
            }
            for i in 0..3 * g {
                cols.push(Column {
                    name: format!("{name}.smoothed.P.{}.{}", labels.dofs[i % g], level[i / g]),
                    series: Series::Smoothed(k, Quantity::Covariance, i),
                });
            }
        }
    }
    cols
}
