//! The plant's fixed step: fourth order, the command held over each control period, with
//! Runge–Kutta–Nyström stage positions so that two of the four stages share their position work.
//!
//! Mechanics, pressures, spools and friction states advance together in one state vector. Every
//! rate, pressure and other first-order state takes classical RK4's stages; every position-level
//! coordinate — the arms' angles and the object's position and quaternion — takes the Nyström
//! stages (docs/theory.md §7, "Integration")
//! ```text
//! Q₂ = Q₃ = P + h/2 Ṗ + h²/8 P̈₁,      Q₄ = P + h Ṗ + h²/2 P̈₃
//! ```
//! with Ṗ the position rates at the step's start and P̈ₖ their derivative at stage k, so that
//! stage 3 reuses stage 2's angle-only work (poses, mass matrices and their factors, Jacobians,
//! the closure matrix's factor). The update is RK4's on every state, which for the arms' angles is
//! Nyström's q + h q̇ + h²/6 (q̈₁ + q̈₂ + q̈₃). After each step the object's quaternion is
//! renormalised (a projection onto the unit sphere).
//!
//! The valves' slew limiters and spools are linear under the held command, so they are not left to
//! RK4: each stage point and the step's end take their exact states ([`SpoolMotion`]), and the
//! pressures' stages see the spools where they are at those times.

use crate::dynamics::{Dynamics, Evaluation, all_finite};
use crate::error::PlantError;
use crate::model::PlantModel;
use crate::state::{ARM_LEN, StateVector, actuator_block};
use dualarm_hydraulics::valve::SpoolState;
use dualarm_hydraulics::{ActuatorState, SpoolMotion, spool_motion::SpoolPath};
use dualarm_model::{DOF, ValveCommands};
use nalgebra::{Quaternion, SVector, UnitQuaternion, Vector3};

/// Where the object's state starts in the flat layout: position, quaternion, then twist.
const OBJECT: usize = 2 * ARM_LEN;

/// How many position-level coordinates the Nyström stages take: both arms' angles, the object's
/// position and quaternion.
const POSITIONS: usize = 2 * DOF + 7;

/// What an integration step writes besides the state, kept from one step to the next so that no
/// step clears or copies it anew: the stages' position work and outputs, their points and rates,
/// and the valves' spool motions for the step size.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    pub(crate) eval: Evaluation,
    spools: [[SpoolMotion; DOF]; 2],
    stages: Stages,
}

/// A step's stage point (the step's end state once it returns) and the rates k₂, k₃, k₄.
#[derive(Clone, Debug)]
struct Stages {
    point: StateVector,
    k: [StateVector; 3],
}

impl Default for Stages {
    fn default() -> Self {
        Self {
            point: StateVector::zeros(),
            k: [StateVector::zeros(); 3],
        }
    }
}

/// Where the spool of actuator `j` of the arm whose layout starts at `arm` sits in a flat state.
pub(crate) fn spool_row(arm: usize, j: usize) -> usize {
    arm + actuator_block(j).start + ActuatorState::SPOOL
}

/// The exact paths over a step of the spools of an arm's actuators (`motions`), from the state
/// `x` whose arm layout starts at `arm`, under `commands`.
pub(crate) fn spool_paths(
    motions: &[SpoolMotion; DOF],
    x: &[f64],
    arm: usize,
    commands: &[f64; DOF],
) -> [SpoolPath; DOF] {
    std::array::from_fn(|j| {
        motions[j].path(&SpoolState::read(&x[spool_row(arm, j)..]), commands[j])
    })
}

/// Writes the spools' states at the fraction `s` of the step (½ or 1) into `y`.
pub(crate) fn put_spools(y: &mut [f64], arm: usize, paths: &[SpoolPath; DOF], s: f64) {
    for (j, path) in paths.iter().enumerate() {
        path.at(s).write(&mut y[spool_row(arm, j)..]);
    }
}

impl Dynamics<'_> {
    /// The rates at `x` under `commands` into `dx`, the position work and the outputs left in
    /// `eval` (the closure's acceleration residual with `diagnostics` only: a stage's outputs are
    /// scratch).
    pub(crate) fn evaluate_in(
        &self,
        x: &StateVector,
        commands: &ValveCommands,
        eval: &mut Evaluation,
        dx: &mut StateVector,
        diagnostics: bool,
    ) -> Result<(), PlantError> {
        self.positions(x, &mut eval.positions)?;
        self.rates(x, eval, commands, true, diagnostics, dx)
    }

    /// One step of size `h` whose first stage is `k1`, the rates at `x` under `commands`; the
    /// end state is left in `ws`'s stage point. One point serves the three stages: stage 3 is
    /// stage 2's point but for its rates, stage 4 overwrites both, and RK4's update reads only
    /// `x` and the rates.
    fn step(
        &self,
        x: &StateVector,
        k1: &StateVector,
        commands: &ValveCommands,
        h: f64,
        ws: &mut Workspace,
    ) -> Result<(), PlantError> {
        let paths: [[SpoolPath; DOF]; 2] = std::array::from_fn(|i| {
            spool_paths(&ws.spools[i], x.as_slice(), i * ARM_LEN, &commands[i])
        });
        let spools_at = |y: &mut StateVector, s: f64| {
            for (i, p) in paths.iter().enumerate() {
                put_spools(y.as_mut_slice(), i * ARM_LEN, p, s);
            }
        };
        let eval = &mut ws.eval;
        let Stages {
            point: y,
            k: [k2, k3, k4],
        } = &mut ws.stages;
        stage_point(y, x, k1, 0.5 * h);
        spools_at(y, 0.5);
        nystrom_positions(y, x, k1, &second_derivatives(x, k1), 0.5 * h);
        self.evaluate_in(y, commands, eval, k2, false)?;
        let q2 = positions_of(y);
        stage_point(y, x, k2, 0.5 * h);
        spools_at(y, 0.5);
        set_positions(y, &q2);
        self.rates(y, eval, commands, true, false, k3)?;
        let p_dd = second_derivatives(y, k3);
        stage_point(y, x, k3, h);
        spools_at(y, 1.0);
        nystrom_positions(y, x, k1, &p_dd, h);
        self.evaluate_in(y, commands, eval, k4, false)?;
        rk4_update(y, x, [k1, k2, k3, k4], h);
        spools_at(y, 1.0);
        let norm = y.fixed_rows::<4>(OBJECT + 3).norm();
        y.fixed_rows_mut::<4>(OBJECT + 3).unscale_mut(norm);
        if all_finite(y) {
            Ok(())
        } else {
            Err(PlantError::NonFinite)
        }
    }

    /// Advances one control period with `substeps` steps.
    pub fn advance(
        &self,
        x: &StateVector,
        commands: &ValveCommands,
        period: f64,
        substeps: usize,
    ) -> Result<StateVector, PlantError> {
        let mut ws = Workspace::default();
        let mut k1 = StateVector::zeros();
        self.evaluate_in(x, commands, &mut ws.eval, &mut k1, false)?;
        self.advance_from(x, &k1, commands, period, substeps, &mut ws)
            .copied()
    }

    /// [`Dynamics::advance`] given the rates `k1` at `x` under `commands`: a plant that evaluated
    /// them at the end of its last period (for its sensors) saves the first stage, with
    /// [`Dynamics::rates_under`] for the new commands. `ws` is the plant's own workspace, which
    /// holds the end state returned.
    pub fn advance_from<'w>(
        &self,
        x: &StateVector,
        k1: &StateVector,
        commands: &ValveCommands,
        period: f64,
        substeps: usize,
        ws: &'w mut Workspace,
    ) -> Result<&'w StateVector, PlantError> {
        let h = period / substeps as f64;
        for (motions, arm) in ws.spools.iter_mut().zip(&self.model.arms) {
            for (m, a) in motions.iter_mut().zip(&arm.actuators) {
                m.refit(&a.model.valve, h);
            }
        }
        self.step(x, k1, commands, h, ws)?;
        for _ in 1..substeps {
            let y = ws.stages.point;
            let mut k = StateVector::zeros();
            self.evaluate_in(&y, commands, &mut ws.eval, &mut k, false)?;
            self.step(&y, &k, commands, h, ws)?;
        }
        Ok(&ws.stages.point)
    }
}

/// The position-level coordinates' second derivatives P̈ at the state `y` with rates `k`: the
/// arms' q̈ (read from `k`), and for the object d/dt(R v) = R (v̇ + ω × v) and
/// d/dt(½ q ⊗ ω) = ½ (q̇ ⊗ ω + q ⊗ ω̇), the twist and its rate in {O} axes.
fn second_derivatives(y: &StateVector, k: &StateVector) -> SVector<f64, POSITIONS> {
    let mut a = SVector::<f64, POSITIONS>::zeros();
    for i in 0..2 {
        a.fixed_rows_mut::<DOF>(i * DOF)
            .copy_from(&k.fixed_rows::<DOF>(i * ARM_LEN + DOF));
    }
    let q = UnitQuaternion::from_quaternion(Quaternion::new(
        y[OBJECT + 3],
        y[OBJECT + 4],
        y[OBJECT + 5],
        y[OBJECT + 6],
    ));
    let v = Vector3::new(y[OBJECT + 7], y[OBJECT + 8], y[OBJECT + 9]);
    let w = Vector3::new(y[OBJECT + 10], y[OBJECT + 11], y[OBJECT + 12]);
    let vd = Vector3::new(k[OBJECT + 7], k[OBJECT + 8], k[OBJECT + 9]);
    let wd = Vector3::new(k[OBJECT + 10], k[OBJECT + 11], k[OBJECT + 12]);
    let p_dd = q * (vd + w.cross(&v));
    let q_d = Quaternion::new(k[OBJECT + 3], k[OBJECT + 4], k[OBJECT + 5], k[OBJECT + 6]);
    let q_dd = (q_d * Quaternion::from_imag(w) + q.quaternion() * Quaternion::from_imag(wd)) * 0.5;
    a.fixed_rows_mut::<3>(2 * DOF).copy_from(&p_dd);
    a.fixed_rows_mut::<4>(2 * DOF + 3)
        .copy_from_slice(&[q_dd.w, q_dd.i, q_dd.j, q_dd.k]);
    a
}

/// The rows of the position-level coordinates in the flat layout, in the order of
/// [`second_derivatives`].
fn position_rows() -> impl Iterator<Item = usize> {
    (0..DOF)
        .chain(ARM_LEN..ARM_LEN + DOF)
        .chain(OBJECT..OBJECT + 7)
}

/// Writes the Nyström stage positions P + c Ṗ + c²/2 P̈ into `y`, with P and Ṗ from `x` and its
/// rates `k1`.
fn nystrom_positions(
    y: &mut StateVector,
    x: &StateVector,
    k1: &StateVector,
    p_dd: &SVector<f64, POSITIONS>,
    c: f64,
) {
    for (n, r) in position_rows().enumerate() {
        y[r] = x[r] + c * k1[r] + 0.5 * c * c * p_dd[n];
    }
}

/// The position-level coordinates of `y`, in the order of [`second_derivatives`].
fn positions_of(y: &StateVector) -> [f64; POSITIONS] {
    let mut p = [0.0; POSITIONS];
    for (n, r) in position_rows().enumerate() {
        p[n] = y[r];
    }
    p
}

/// Gives `y` the position-level coordinates `p` (of [`positions_of`]).
fn set_positions(y: &mut StateVector, p: &[f64; POSITIONS]) {
    for (n, r) in position_rows().enumerate() {
        y[r] = p[n];
    }
}

/// One classical RK4 step of size `h` of dx/dt = f(x), with the states known exactly over the
/// step written by `exact(y, s)` into the stage points (s = ½, 1) and the result.
///
/// The stage points and the update are written element by element into one buffer: as whole
/// vector expressions each of them made temporaries of the state (for the dual-arm plant, a
/// kilobyte copied per operation), for the same arithmetic, term by term.
pub(crate) fn rk4<const N: usize>(
    mut f: impl FnMut(&SVector<f64, N>) -> Result<SVector<f64, N>, PlantError>,
    x: &SVector<f64, N>,
    h: f64,
    exact: impl Fn(&mut SVector<f64, N>, f64),
) -> Result<SVector<f64, N>, PlantError> {
    let k1 = f(x)?;
    let mut y = SVector::<f64, N>::zeros();
    stage_point(&mut y, x, &k1, 0.5 * h);
    exact(&mut y, 0.5);
    let k2 = f(&y)?;
    stage_point(&mut y, x, &k2, 0.5 * h);
    exact(&mut y, 0.5);
    let k3 = f(&y)?;
    stage_point(&mut y, x, &k3, h);
    exact(&mut y, 1.0);
    let k4 = f(&y)?;
    rk4_update(&mut y, x, [&k1, &k2, &k3, &k4], h);
    exact(&mut y, 1.0);
    Ok(y)
}

/// y = x + c k. Over slices: nalgebra's element iterators track (row, column) at every step.
fn stage_point<const N: usize>(
    y: &mut SVector<f64, N>,
    x: &SVector<f64, N>,
    k: &SVector<f64, N>,
    c: f64,
) {
    for ((yi, xi), ki) in y
        .as_mut_slice()
        .iter_mut()
        .zip(x.as_slice())
        .zip(k.as_slice())
    {
        *yi = xi + ki * c;
    }
}

/// RK4's update y = x + h/6 (k₁ + 2k₂ + 2k₃ + k₄).
fn rk4_update<const N: usize>(
    y: &mut SVector<f64, N>,
    x: &SVector<f64, N>,
    k: [&SVector<f64, N>; 4],
    h: f64,
) {
    let w = h / 6.0;
    let (x, [k1, k2, k3, k4]) = (x.as_slice(), k.map(|k| k.as_slice()));
    for (i, yi) in y.as_mut_slice().iter_mut().enumerate() {
        *yi = x[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * w;
    }
}

/// Advances one control period with `substeps` steps, the object's terms prepared once for all of
/// its evaluations.
pub fn advance(
    model: &PlantModel,
    x: &StateVector,
    commands: &ValveCommands,
    period: f64,
    substeps: usize,
) -> Result<StateVector, PlantError> {
    Dynamics::new(model)?.advance(x, commands, period, substeps)
}
