//! The measurement Jacobian `H = dh/d[z, zd, zdd]`: every column through
//! the sensors' tangent ([`SensorSet::measure_tangent`]).

use super::SensorSet;
use crate::error::Result;
use crate::model::linkage::{Dynamics, Linkage, MotionState};
use nalgebra::DMatrix;

/// Workspace for the measurement Jacobian `H = dh/d[z, zd, zdd]` (m x 3g).
#[derive(Debug, Clone)]
pub struct MeasurementJacobian {
    r0: DMatrix<f64>,
    tangent: MotionState,
    column: Vec<f64>,
    unit: Vec<f64>,
    zeros: Vec<f64>,
}

impl MeasurementJacobian {
    pub fn new(l: &Linkage, m: usize) -> Self {
        Self {
            r0: DMatrix::zeros(l.n(), l.g()),
            tangent: MotionState::zeros(l.n()),
            column: vec![0.0; m],
            unit: vec![0.0; l.g()],
            zeros: vec![0.0; l.g()],
        }
    }

    /// `R` at the state of the last [`MeasurementJacobian::compute`].
    pub fn r(&self) -> &DMatrix<f64> {
        &self.r0
    }

    /// `H` at the consistent state `s` (`s.qdd = R zdd + Rdot zd`), exact:
    /// the tangent of the motion along each of `z`, `zd`, `zdd`
    /// ([`Kinematics::tangent`](crate::model::linkage::Kinematics::tangent))
    /// through the derivative of every sensor model. Leaves `dy.r` and
    /// `dy.mbar` at the positions of `s`.
    pub fn compute(
        &mut self,
        sensors: &SensorSet,
        l: &Linkage,
        dy: &mut Dynamics,
        s: &MotionState,
        h: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        let g = l.g();
        // Only the tangent's derivatives the sensors read.
        let order = sensors.derivative_order();
        dy.evaluate(l, &s.q)?;
        self.r0.as_mut_slice().copy_from_slice(dy.r.as_slice());
        for block in 0..3 {
            for j in 0..g {
                self.unit.fill(0.0);
                self.unit[j] = 1.0;
                let (u, z) = (&self.unit, &self.zeros);
                let (dz, dzd, dzdd) = match block {
                    0 => (u, z, z),
                    1 => (z, u, z),
                    _ => (z, z, u),
                };
                dy.kin
                    .tangent_up_to(l, &self.r0, s, dz, dzd, dzdd, order, &mut self.tangent);
                sensors.measure_tangent(s, &self.tangent, &mut self.column);
                for i in 0..sensors.len() {
                    h[(i, block * g + j)] = self.column[i];
                }
            }
        }
        Ok(())
    }
}
