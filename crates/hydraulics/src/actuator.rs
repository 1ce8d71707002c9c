//! A valve-controlled double-acting actuator: valve, chambers, friction and end stops together.
//!
//! The state derivative is a plain function of (state, stroke, stroke rate, command, parameters),
//! with no integrator inside: a multibody plant integrates the pressures, the spool and the friction
//! states in the same state vector as its rigid bodies, and supplies the stroke and its rate from
//! its own kinematics.

use crate::chambers::{ChamberFlows, Chambers};
use crate::end_stops::EndStops;
use crate::friction::{Friction, FrictionState};
use crate::valve::{SpoolState, Supply, Valve};

/// Constant description of one actuator and its valve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Supply and return pressures.
    pub supply: Supply,
    /// The proportional valve.
    pub valve: Valve,
    /// Chamber geometry and oil.
    pub chambers: Chambers,
    /// Friction between piston (or vane) and barrel.
    pub friction: Friction,
    /// End stops at both ends of the stroke.
    pub end_stops: EndStops,
}

/// Dynamic state of an actuator besides its stroke and rate (which the mechanics own).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorState {
    /// Pressure in chamber A (Pa, absolute).
    pub pa: f64,
    /// Pressure in chamber B (Pa, absolute).
    pub pb: f64,
    /// Valve spool.
    pub spool: SpoolState,
    /// Friction model states.
    pub friction: FrictionState,
}

/// Forces (N, or N·m) an actuator applies along its stroke.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorForces {
    /// Pressure-induced force f_p = A_a p_a − A_b p_b.
    pub pressure: f64,
    /// Friction force f_f, opposing motion.
    pub friction: f64,
    /// End-stop force.
    pub end_stop: f64,
}

impl ActuatorForces {
    /// Net force delivered to the load: f_p − f_f + f_stop.
    pub fn net(&self) -> f64 {
        self.pressure - self.friction + self.end_stop
    }
}

/// Everything one derivative evaluation produces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorDerivative {
    /// Time derivative of the actuator state.
    pub rates: ActuatorState,
    /// Forces along the stroke.
    pub forces: ActuatorForces,
    /// Flows of the volume balance.
    pub flows: ChamberFlows,
}

impl ActuatorState {
    /// Number of scalars in the state.
    pub const LEN: usize = 7;
    /// Where the spool's three scalars start in [`ActuatorState::to_array`]'s layout.
    pub const SPOOL: usize = 2;

    /// The state as a flat array (p_a, p_b, spool position, spool velocity, spool reference,
    /// bristle deflection, filtered speed).
    pub fn to_array(&self) -> [f64; Self::LEN] {
        [
            self.pa,
            self.pb,
            self.spool.position,
            self.spool.velocity,
            self.spool.reference,
            self.friction.bristle,
            self.friction.speed,
        ]
    }

    /// The state from the layout of [`ActuatorState::to_array`].
    pub fn from_array(a: &[f64; Self::LEN]) -> Self {
        Self {
            pa: a[0],
            pb: a[1],
            spool: SpoolState {
                position: a[2],
                velocity: a[3],
                reference: a[4],
            },
            friction: FrictionState {
                bristle: a[5],
                speed: a[6],
            },
        }
    }
}

impl Actuator {
    /// State derivative and forces at stroke `x`, stroke rate `xdot` and valve command `command`.
    pub fn derivative(
        &self,
        s: &ActuatorState,
        x: f64,
        xdot: f64,
        command: f64,
    ) -> ActuatorDerivative {
        let q = self
            .valve
            .port_flows(&self.supply, s.spool.position, s.pa, s.pb);
        let (dpa, dpb, flows) = self.chambers.pressure_rates(s.pa, s.pb, x, xdot, q.a, q.b);
        let pressure = self.chambers.pressure_force(s.pa, s.pb);
        ActuatorDerivative {
            rates: ActuatorState {
                pa: dpa,
                pb: dpb,
                spool: self.valve.spool_rates(&s.spool, command),
                friction: self.friction.shape.state_rates(&s.friction, xdot),
            },
            forces: ActuatorForces {
                pressure,
                friction: self.friction.force(&s.friction, xdot, pressure),
                end_stop: self.end_stops.force(x, xdot, self.chambers.stroke),
            },
            flows,
        }
    }

    /// The rates at `s` under `command`, given its `rates` under another command (docs/theory.md
    /// §2.1's valve: command, slew limiter, spool): the command drives only the spool (its position
    /// reference through the slew limiter), so the pressure and friction rates stay as they were,
    /// bit for bit.
    pub fn rates_under(
        &self,
        s: &ActuatorState,
        rates: &ActuatorState,
        command: f64,
    ) -> ActuatorState {
        ActuatorState {
            spool: self.valve.spool_rates(&s.spool, command),
            ..*rates
        }
    }

    /// The state at rest holding `force` at stroke `x`: equilibrium pressures with the chamber
    /// against the load at `low_side_pressure`, spool centred, friction relaxed.
    pub fn rest_state(&self, force: f64, low_side_pressure: f64) -> ActuatorState {
        let (pa, pb) = self
            .chambers
            .equilibrium_pressures(force, low_side_pressure);
        ActuatorState {
            pa,
            pb,
            ..Default::default()
        }
    }
}
