//! A standalone run: one valve-controlled cylinder pushing a mass.
//!
//! The rod carries a point mass m along the stroke axis (vertical and up when gravity is on) and
//! an external load force F_L that pushes the rod in (positive F_L compresses, like a weight):
//! `m ẍ = f_p − f_f + f_stop − F_L − m g`. The command and the load are held constant over each
//! period `dt` and integrated with `substeps` RK4 steps per period. Besides the states, the run
//! integrates every flow of the volume balance, so the balance can be checked afterwards.

use crate::actuator::{Actuator, ActuatorState};
use crate::error::{ParamError, positive};
use crate::integrate::rk4_step;
use crate::spool_motion::SpoolMotion;
use crate::valve::SpoolState;

/// Gravitational acceleration (m/s²): the 9.81 that the project's world frame uses.
pub const STANDARD_GRAVITY: f64 = 9.81;

const MECH: usize = 2;
const QUADRATURES: usize = 5;
const N: usize = MECH + ActuatorState::LEN + QUADRATURES;

/// A cylinder and the mass it moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadedCylinder {
    /// The actuator.
    pub actuator: Actuator,
    /// Moving mass: load plus rod and piston (kg).
    pub mass: f64,
    /// Gravitational acceleration along −x (m/s²); 0 for a horizontal cylinder.
    pub gravity: f64,
}

/// Where a run starts: stroke, rate and actuator state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Start {
    /// Stroke x (m).
    pub x: f64,
    /// Stroke rate ẋ (m/s).
    pub v: f64,
    /// Pressures, spool and friction states.
    pub actuator: ActuatorState,
}

/// Samples of a run at t = 0, dt, 2 dt, …, n dt (n commands give n + 1 samples).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Time (s).
    pub t: Vec<f64>,
    /// Stroke (m).
    pub x: Vec<f64>,
    /// Stroke rate (m/s).
    pub v: Vec<f64>,
    /// Chamber A pressure (Pa).
    pub pa: Vec<f64>,
    /// Chamber B pressure (Pa).
    pub pb: Vec<f64>,
    /// Spool position (normalised).
    pub spool: Vec<f64>,
    /// Friction force f_f (N).
    pub friction: Vec<f64>,
    /// Cumulative valve flow into chamber A (m³).
    pub volume_valve_a: Vec<f64>,
    /// Cumulative valve flow into chamber B (m³).
    pub volume_valve_b: Vec<f64>,
    /// Cumulative internal leakage from A to B (m³).
    pub volume_leakage: Vec<f64>,
    /// Cumulative relief flow out of chamber A (m³).
    pub volume_relief_a: Vec<f64>,
    /// Cumulative relief flow out of chamber B (m³).
    pub volume_relief_b: Vec<f64>,
}

impl Start {
    /// Number of scalars in the state.
    pub const LEN: usize = MECH + ActuatorState::LEN;

    /// The states' names, in the order of [`Start::to_array`] (the closed loop's snapshot names
    /// of a joint's actuator, with the stroke for the angle).
    pub const NAMES: [&'static str; Self::LEN] = [
        "stroke",
        "rate",
        "p_a",
        "p_b",
        "spool",
        "spool_rate",
        "spool_reference",
        "friction.bristle",
        "friction.speed",
    ];

    /// The state as a flat array: x, ẋ, then [`ActuatorState::to_array`].
    pub fn to_array(&self) -> [f64; Self::LEN] {
        let mut y = [0.0; Self::LEN];
        y[0] = self.x;
        y[1] = self.v;
        y[MECH..].copy_from_slice(&self.actuator.to_array());
        y
    }

    /// The state from the layout of [`Start::to_array`].
    pub fn from_array(y: &[f64; Self::LEN]) -> Self {
        let mut a = [0.0; ActuatorState::LEN];
        a.copy_from_slice(&y[MECH..]);
        Self {
            x: y[0],
            v: y[1],
            actuator: ActuatorState::from_array(&a),
        }
    }
}

/// The flat run state of `start`, with the flow quadratures at zero.
fn pack(start: &Start) -> [f64; N] {
    let mut y = [0.0; N];
    y[..Start::LEN].copy_from_slice(&start.to_array());
    y
}

impl LoadedCylinder {
    /// One RK4 step of `h` (the spool's states exact, from `motion`).
    fn step(&self, y: &mut [f64; N], motion: &SpoolMotion, command: f64, load: f64, h: f64) {
        const S: usize = MECH + ActuatorState::SPOOL;
        let path = motion.path(&SpoolState::read(&y[S..]), command);
        let rates = |y: &[f64; N], _| self.rates(y, command, load);
        rk4_step(y, h, rates, |y, s| path.at(s).write(&mut y[S..]));
    }

    /// State derivative of the flat run state `y` under `command` and load force `load`.
    fn rates(&self, y: &[f64; N], command: f64, load: f64) -> [f64; N] {
        let (x, v) = (y[0], y[1]);
        let mut a = [0.0; ActuatorState::LEN];
        a.copy_from_slice(&y[MECH..MECH + ActuatorState::LEN]);
        let d = self
            .actuator
            .derivative(&ActuatorState::from_array(&a), x, v, command);
        let mut out = [0.0; N];
        out[0] = v;
        out[1] = (d.forces.net() - load) / self.mass - self.gravity;
        out[MECH..MECH + ActuatorState::LEN].copy_from_slice(&d.rates.to_array());
        let f = &d.flows;
        out[MECH + ActuatorState::LEN..]
            .copy_from_slice(&[f.valve_a, f.valve_b, f.leakage, f.relief_a, f.relief_b]);
        out
    }

    /// The state at rest at stroke `x` holding `load` (and the weight), with the chamber against
    /// the load at `low_side_pressure`.
    pub fn rest(&self, x: f64, load: f64, low_side_pressure: f64) -> Start {
        Start {
            x,
            v: 0.0,
            actuator: self
                .actuator
                .rest_state(load + self.mass * self.gravity, low_side_pressure),
        }
    }

    /// Runs `commands` (one per period `dt`) against the per-period `loads`, from `start`.
    ///
    /// `loads` has one entry per command, or a single entry used throughout.
    pub fn simulate(
        &self,
        start: &Start,
        commands: &[f64],
        loads: &[f64],
        dt: f64,
        substeps: usize,
    ) -> Result<Trace, ParamError> {
        self.check_period(dt, substeps)?;
        if !(loads.len() == 1 || loads.len() == commands.len()) {
            return Err(ParamError::new(
                "load_force",
                format!("needs 1 or {} values, got {}", commands.len(), loads.len()),
            ));
        }
        if let Some(i) = commands.iter().position(|u| !u.is_finite()) {
            return Err(ParamError::new(
                "command",
                format!("entry {i} is not finite"),
            ));
        }
        if let Some(i) = loads.iter().position(|f| !f.is_finite()) {
            return Err(ParamError::new(
                "load_force",
                format!("entry {i} is not finite"),
            ));
        }
        let mut y = pack(start);
        let mut trace = Trace::default();
        let h = dt / substeps as f64;
        let motion = SpoolMotion::new(&self.actuator.valve, h);
        self.record(&mut trace, 0.0, &y);
        for (k, &u) in commands.iter().enumerate() {
            let load = loads[if loads.len() == 1 { 0 } else { k }];
            for _ in 0..substeps {
                self.step(&mut y, &motion, u, load, h);
            }
            self.record(&mut trace, (k + 1) as f64 * dt, &y);
        }
        Ok(trace)
    }

    /// Checks the mass, a period `dt` and its `substeps`; the error names the field.
    pub fn check_period(&self, dt: f64, substeps: usize) -> Result<(), ParamError> {
        positive("dt", dt)?;
        positive("load_mass", self.mass)?;
        if substeps == 0 {
            return Err(ParamError::new("substeps", "must be at least 1"));
        }
        Ok(())
    }

    /// Advances `state` by one period `dt` under a held `command` and `load`, with `substeps` RK4
    /// steps: the building block of a closed loop around the cylinder.
    pub fn advance(&self, state: &mut Start, command: f64, load: f64, dt: f64, substeps: usize) {
        let mut y = pack(state);
        let h = dt / substeps as f64;
        let motion = SpoolMotion::new(&self.actuator.valve, h);
        for _ in 0..substeps {
            self.step(&mut y, &motion, command, load, h);
        }
        let mut s = [0.0; Start::LEN];
        s.copy_from_slice(&y[..Start::LEN]);
        *state = Start::from_array(&s);
    }

    fn record(&self, trace: &mut Trace, t: f64, y: &[f64; N]) {
        let q = MECH + ActuatorState::LEN;
        let mut a = [0.0; ActuatorState::LEN];
        a.copy_from_slice(&y[MECH..q]);
        let s = ActuatorState::from_array(&a);
        let f_p = self.actuator.chambers.pressure_force(s.pa, s.pb);
        trace.t.push(t);
        trace.x.push(y[0]);
        trace.v.push(y[1]);
        trace.pa.push(s.pa);
        trace.pb.push(s.pb);
        trace.spool.push(s.spool.position);
        trace
            .friction
            .push(self.actuator.friction.force(&s.friction, y[1], f_p));
        trace.volume_valve_a.push(y[q]);
        trace.volume_valve_b.push(y[q + 1]);
        trace.volume_leakage.push(y[q + 2]);
        trace.volume_relief_a.push(y[q + 3]);
        trace.volume_relief_b.push(y[q + 4]);
    }
}
