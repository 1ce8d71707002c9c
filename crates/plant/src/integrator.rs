//! Fixed-step RK4 over the whole plant state, the command held over each control period.
//!
//! Mechanics, pressures, spools and friction states advance together in one state vector. After
//! each step the object's quaternion is renormalised (a projection onto the unit sphere).

use crate::dynamics::{Dynamics, PlantOutputs, all_finite};
use crate::error::PlantError;
use crate::model::PlantModel;
use crate::state::{ARM_LEN, StateVector};
use dualarm_model::ValveCommands;
use nalgebra::SVector;

impl Dynamics<'_> {
    /// One RK4 step of size `h` whose first stage is `k1`, the rates at `x` under `commands`.
    fn rk4_step(
        &self,
        x: &StateVector,
        k1: &StateVector,
        commands: &ValveCommands,
        h: f64,
    ) -> Result<StateVector, PlantError> {
        let mut scratch = PlantOutputs::default();
        let mut y = rk4_from(
            |y: &StateVector| self.evaluate(y, commands, true, &mut scratch),
            x,
            k1,
            h,
        )?;
        let o = 2 * ARM_LEN + 3;
        let norm = y.fixed_rows::<4>(o).norm();
        y.fixed_rows_mut::<4>(o).unscale_mut(norm);
        if all_finite(&y) {
            Ok(y)
        } else {
            Err(PlantError::NonFinite)
        }
    }

    /// Advances one control period with `substeps` RK4 steps.
    pub fn advance(
        &self,
        x: &StateVector,
        commands: &ValveCommands,
        period: f64,
        substeps: usize,
    ) -> Result<StateVector, PlantError> {
        let (k1, _) = self.derivative(x, commands, true)?;
        self.advance_from(x, &k1, commands, period, substeps)
    }

    /// [`Dynamics::advance`] given the rates `k1` at `x` under `commands`: a plant that evaluated
    /// them at the end of its last period (for its sensors) saves the first stage, with
    /// [`Dynamics::rates_under`] for the new commands.
    pub fn advance_from(
        &self,
        x: &StateVector,
        k1: &StateVector,
        commands: &ValveCommands,
        period: f64,
        substeps: usize,
    ) -> Result<StateVector, PlantError> {
        let h = period / substeps as f64;
        let mut y = self.rk4_step(x, k1, commands, h)?;
        for _ in 1..substeps {
            let (k, _) = self.derivative(&y, commands, true)?;
            y = self.rk4_step(&y, &k, commands, h)?;
        }
        Ok(y)
    }
}

/// One classical RK4 step of size `h` of dx/dt = f(x).
pub(crate) fn rk4<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> Result<SVector<f64, N>, PlantError>,
    x: &SVector<f64, N>,
    h: f64,
) -> Result<SVector<f64, N>, PlantError> {
    let k1 = f(x)?;
    rk4_from(f, x, &k1, h)
}

/// [`rk4`] with its first stage `k1 = f(x)` given.
///
/// The stage points and the update are written element by element into one buffer: as whole
/// vector expressions each of them made temporaries of the state (for the dual-arm plant, a
/// kilobyte copied per operation), for the same arithmetic, term by term.
fn rk4_from<const N: usize>(
    mut f: impl FnMut(&SVector<f64, N>) -> Result<SVector<f64, N>, PlantError>,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
) -> Result<SVector<f64, N>, PlantError> {
    // Over slices: nalgebra's element iterators track (row, column) at every step.
    let mut y = SVector::<f64, N>::zeros();
    let stage = |y: &mut SVector<f64, N>, k: &SVector<f64, N>, c: f64| {
        for ((yi, xi), ki) in y
            .as_mut_slice()
            .iter_mut()
            .zip(x.as_slice())
            .zip(k.as_slice())
        {
            *yi = xi + ki * c;
        }
    };
    stage(&mut y, k1, 0.5 * h);
    let k2 = f(&y)?;
    stage(&mut y, &k2, 0.5 * h);
    let k3 = f(&y)?;
    stage(&mut y, &k3, h);
    let k4 = f(&y)?;
    let w = h / 6.0;
    let (x, k1, k2, k3, k4) = (
        x.as_slice(),
        k1.as_slice(),
        k2.as_slice(),
        k3.as_slice(),
        k4.as_slice(),
    );
    for (i, yi) in y.as_mut_slice().iter_mut().enumerate() {
        *yi = x[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * w;
    }
    Ok(y)
}

/// Advances one control period with `substeps` RK4 steps, the object's terms prepared once for all
/// of its evaluations.
pub fn advance(
    model: &PlantModel,
    x: &StateVector,
    commands: &ValveCommands,
    period: f64,
    substeps: usize,
) -> Result<StateVector, PlantError> {
    Dynamics::new(model)?.advance(x, commands, period, substeps)
}
