//! VDC of a valve-controlled actuator (docs/theory.md §2.2): the cylinder and valve regressors and the exact
//! inverse valve map. A vane actuator is the same with A_a = A_b = D and the angle as stroke (§2.3).
//!
//! With x the stroke, s_p its length, V_0 the dead volumes and ν the regularised root:
//! ```text
//! Y_d = [ ḟ_pr, ẋ/(V_0a/A_a + x), ẋ/(V_0b/A_b + s_p − x),
//!         (p_a − p_b)(A_a V_0b + A_b V_0a + A_a A_b s_p) / ((V_0a + A_a x)(V_0b + A_b(s_p − x))) ]
//! θ_d = [ 1/β, A_a, A_b, c_l ]
//! Y_v(u) = [ ν(p_S−p_a) S(u) u/h_a, ν(p_a−p_R) S(−u) u/h_a, ν(p_S−p_b) S(−u) u/h_b, ν(p_b−p_R) S(u) u/h_b ]
//! θ_v = [ c_p1, c_n1, c_p2, c_n2 ],   h_a = V_0a/A_a + x,  h_b = V_0b/A_b + s_p − x
//! ```
//! For the plant of the hydraulics crate (no relief flow, no cavitation, no null leakage),
//! Y_d(ḟ_p) θ_d = Y_v(u) θ_v exactly: A_a ṗ_a − A_b ṗ_b divided by β. The control law is
//! `u_fr = Y_d θ̂_d + k_x (ẋ_r − ẋ) + k_f (f_pr − f_p)` and the valve command the u with
//! Y_v(u) θ̂_v = u_fr, solved in closed form on either side of u = 0.
//!
//! The controller's copy of the friction states (bristle deflection z and low-passed speed ṽ,
//! which set the Coulomb part's direction and the sliding factor of Y_f θ̂_f) integrates the
//! required rate ẋ_r by default ([`FrictionStates::Required`]); the viscous and static terms take
//! the measured ẋ and f_p. On the filtered measured rate ([`FrictionStates::Measured`], the
//! wiring of the HIAB crane model, docs/model.md) the Coulomb part flips one filter and spool
//! lag after each reversal and pushes the joint back: a delayed relay that limit-cycles at
//! 26–29 Hz near zero velocity (docs/theory.md §2.2).

use crate::adaptation::Adaptation;
use crate::filters::Biquad;
pub use crate::gains::FrictionStates;
use dualarm_hydraulics::Actuator;
use dualarm_hydraulics::friction::{FRICTION_PARAMETERS, FrictionShape, FrictionState};
use dualarm_hydraulics::orifice::nu;
use dualarm_model::COMMAND_RANGE;
use nalgebra::SVector;

/// What the controller knows exactly of an actuator: its geometry and the supply pressures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorGeometry {
    /// Chamber A area (m², or displacement m³/rad).
    pub area_a: f64,
    /// Chamber B area (m², or m³/rad).
    pub area_b: f64,
    /// Stroke s_p (m, or rad).
    pub stroke: f64,
    /// Dead volume of chamber A (m³).
    pub dead_volume_a: f64,
    /// Dead volume of chamber B (m³).
    pub dead_volume_b: f64,
    /// Supply pressure p_S (Pa).
    pub supply_pressure: f64,
    /// Return pressure p_R (Pa).
    pub return_pressure: f64,
    /// Transition pressure of the regularised root ν (Pa).
    pub transition_pressure: f64,
}

/// The cylinder regressor's parameter vector θ_d = [1/β, A_a, A_b, c_l].
pub type CylinderParameters = SVector<f64, 4>;
/// The valve regressor's parameter vector θ_v = [c_p1, c_n1, c_p2, c_n2].
pub type ValveParameters = SVector<f64, 4>;

impl ActuatorGeometry {
    /// The geometry and supply of an actuator model: what the controller may know exactly.
    pub fn of(a: &Actuator) -> Self {
        Self {
            area_a: a.chambers.area_a,
            area_b: a.chambers.area_b,
            stroke: a.chambers.stroke,
            dead_volume_a: a.chambers.dead_volume_a,
            dead_volume_b: a.chambers.dead_volume_b,
            supply_pressure: a.supply.supply_pressure,
            return_pressure: a.supply.return_pressure,
            transition_pressure: a.valve.transition_pressure,
        }
    }

    /// This geometry fed by the supply pressure `supply` (Pa): the valve's flow follows the supply
    /// the machine has, not the one it was built for (docs/theory.md §2.5).
    pub fn with_supply(&self, supply: f64) -> Self {
        Self {
            supply_pressure: supply,
            ..*self
        }
    }

    /// (h_a, h_b) = (V_0a/A_a + x, V_0b/A_b + s_p − x): chamber volumes per area.
    pub(crate) fn heights(&self, x: f64) -> (f64, f64) {
        (
            self.dead_volume_a / self.area_a + x,
            self.dead_volume_b / self.area_b + self.stroke - x,
        )
    }

    /// Y_d at stroke `x`, rate `xdot`, pressures `pa`, `pb`, and force rate `force_rate`.
    pub fn cylinder_regressor(
        &self,
        x: f64,
        xdot: f64,
        pa: f64,
        pb: f64,
        force_rate: f64,
    ) -> SVector<f64, 4> {
        let (ha, hb) = self.heights(x);
        let (aa, ab) = (self.area_a, self.area_b);
        let (v0a, v0b) = (self.dead_volume_a, self.dead_volume_b);
        let leak = (pa - pb) * (aa * v0b + ab * v0a + aa * ab * self.stroke)
            / ((v0a + aa * x) * (v0b + ab * (self.stroke - x)));
        SVector::<f64, 4>::new(force_rate, xdot / ha, xdot / hb, leak)
    }

    /// The four root terms ν(p_S−p_a)/h_a, ν(p_a−p_R)/h_a, ν(p_S−p_b)/h_b, ν(p_b−p_R)/h_b.
    fn roots(&self, x: f64, pa: f64, pb: f64) -> [f64; 4] {
        let (ha, hb) = self.heights(x);
        let tr = self.transition_pressure;
        let (ps, pr) = (self.supply_pressure, self.return_pressure);
        [
            nu(ps - pa, tr) / ha,
            nu(pa - pr, tr) / ha,
            nu(ps - pb, tr) / hb,
            nu(pb - pr, tr) / hb,
        ]
    }

    /// Y_v(u) at stroke `x` and pressures `pa`, `pb`.
    pub fn valve_regressor(&self, x: f64, pa: f64, pb: f64, u: f64) -> SVector<f64, 4> {
        Self::valve_regressor_from(&self.roots(x, pa, pb), u)
    }

    /// Y_v(u) from the root terms `r` of [`ActuatorGeometry::roots`].
    fn valve_regressor_from(r: &[f64; 4], u: f64) -> SVector<f64, 4> {
        let (up, un) = (u.max(0.0), u.min(0.0));
        SVector::<f64, 4>::new(r[0] * up, r[1] * un, r[2] * un, r[3] * up)
    }

    /// The valve command u with Y_v(u) θ̂_v = `u_fr` (before saturation). Each side's denominator
    /// is floored at `floor` (a fraction of its value at full pressure drops) so that a chamber at
    /// supply or tank pressure cannot ask for an unbounded opening.
    pub fn inverse_valve_map(
        &self,
        x: f64,
        pa: f64,
        pb: f64,
        u_fr: f64,
        valve: &ValveParameters,
    ) -> f64 {
        self.inverse_valve_map_from(&self.roots(x, pa, pb), x, u_fr, valve)
    }

    /// [`ActuatorGeometry::inverse_valve_map`] from the root terms `r` at stroke `x`: a tick
    /// computes them once for the map and the regressor.
    fn inverse_valve_map_from(
        &self,
        r: &[f64; 4],
        x: f64,
        u_fr: f64,
        valve: &ValveParameters,
    ) -> f64 {
        let (ha, hb) = self.heights(x);
        let full = (self.supply_pressure - self.return_pressure).sqrt();
        let floor = 1e-3 * full * (valve.max() / ha.min(hb));
        if u_fr >= 0.0 {
            u_fr / (valve[0] * r[0] + valve[3] * r[3]).max(floor)
        } else {
            u_fr / (valve[1] * r[1] + valve[2] * r[2]).max(floor)
        }
    }
}

/// Feedback gains of one actuator's control law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorGains {
    /// k_x on the rate error (m for a cylinder; HIAB crane model: 5e-3 for lift and tilt).
    pub rate: f64,
    /// k_f on the force error (m²/(N·s); HIAB crane model: 2e-8).
    pub force: f64,
}

/// Estimates the controller adapts for one actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorEstimates {
    /// Friction parameters θ̂_f.
    pub friction: SVector<f64, FRICTION_PARAMETERS>,
    /// Cylinder parameters θ̂_d = [1/β, A_a, A_b, c_l].
    pub cylinder: CylinderParameters,
    /// Valve coefficients θ̂_v = [c_p1, c_n1, c_p2, c_n2].
    pub valve: ValveParameters,
}

/// Adaptation gains and bounds of one actuator's three parameter sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorAdaptation {
    /// θ_f, with s = Y_fᵀ (ẋ_r − ẋ).
    pub friction: Adaptation<FRICTION_PARAMETERS>,
    /// θ_d, with s = Y_dᵀ (f_pr − f_p).
    pub cylinder: Adaptation<4>,
    /// θ_v, with s = −Y_vᵀ (f_pr − f_p): the opposite sign of θ_d's (docs/theory.md §2.2, derived from the
    /// Lyapunov function; more flow than modelled makes f_p overshoot, and ĉ must then grow).
    pub valve: Adaptation<4>,
}

/// The constant description of one actuator's controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorController {
    /// Exact geometry and supply.
    pub geometry: ActuatorGeometry,
    /// The friction family's shape, shared with the plant.
    pub friction_shape: FrictionShape,
    /// Feedback gains.
    pub gains: ActuatorGains,
    /// Adaptation laws.
    pub adaptation: ActuatorAdaptation,
    /// Cut-off of the filtered derivative of f_pr (Hz; HIAB crane model: 8 Hz).
    pub force_rate_cutoff_hz: f64,
    /// The rate the controller's friction states integrate.
    pub friction_states: FrictionStates,
}

/// The controller's own dynamic state for one actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorControllerState {
    /// Current estimates.
    pub estimates: ActuatorEstimates,
    /// The controller's copy of the friction states, integrated from the rate that
    /// [`ActuatorController::friction_states`] names (ẋ_r by default, else the filtered ẋ).
    pub friction: FrictionState,
    /// Filtered derivative of the required force, ḟ_pr.
    pub force_rate: Biquad,
}

/// What one actuator control step needs: measured (filtered) signals and the mechanical demand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorInputs {
    /// Stroke x.
    pub x: f64,
    /// Stroke rate ẋ (filtered derivative of the stroke sensor).
    pub xdot: f64,
    /// Chamber pressures (filtered).
    pub pa: f64,
    /// Chamber B pressure (filtered).
    pub pb: f64,
    /// Required stroke rate ẋ_r.
    pub xdot_required: f64,
    /// Required net actuator force f_cr from the mechanical VDC.
    pub force_required: f64,
    /// Measured supply pressure p_S (Pa), which the root terms of Y_v and the inverse valve map
    /// take in place of the geometry's nominal one.
    pub supply: f64,
}

/// What one actuator control step produced.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorOutputs {
    /// Valve command, saturated to ±1.
    pub command: f64,
    /// The command before saturation.
    pub command_unsaturated: f64,
    /// Required pressure-induced force f_pr = f_cr + Y_f θ̂_f.
    pub force_pressure_required: f64,
    /// Measured pressure-induced force f_p.
    pub force_pressure: f64,
}

impl ActuatorController {
    /// The state at the first sample: estimates at `nominal`, friction relaxed, the force-rate
    /// filter starting at its first input.
    pub fn start(&self, nominal: ActuatorEstimates, dt: f64) -> ActuatorControllerState {
        ActuatorControllerState {
            estimates: nominal,
            friction: FrictionState::default(),
            force_rate: Biquad::derivative(self.force_rate_cutoff_hz, 1.0, dt),
        }
    }

    /// One control period of length `dt`: the valve command (docs/theory.md §2.2, steps 1–4).
    pub fn tick(
        &self,
        state: &mut ActuatorControllerState,
        input: &ActuatorInputs,
        dt: f64,
    ) -> ActuatorOutputs {
        // A sagging supply met with the nominal p_S asks too little opening.
        let g = &self.geometry.with_supply(input.supply);
        let (x, xdot, pa, pb) = (input.x, input.xdot, input.pa, input.pb);
        let est = &mut state.estimates;
        let f_p = g.area_a * pa - g.area_b * pb;
        let y_f = SVector::<f64, FRICTION_PARAMETERS>::from(self.friction_shape.regressor(
            &state.friction,
            xdot,
            f_p,
        ));
        let f_pr = input.force_required + y_f.dot(&est.friction);
        let f_pr_rate = state.force_rate.step(f_pr);
        let y_d = g.cylinder_regressor(x, xdot, pa, pb, f_pr_rate);
        let rate_error = input.xdot_required - xdot;
        let force_error = f_pr - f_p;
        let u_fr =
            y_d.dot(&est.cylinder) + self.gains.rate * rate_error + self.gains.force * force_error;
        let roots = g.roots(x, pa, pb);
        let u = g.inverse_valve_map_from(&roots, x, u_fr, &est.valve);
        let y_v = ActuatorGeometry::valve_regressor_from(&roots, u);
        let a = &self.adaptation;
        a.friction
            .update(&mut est.friction, &(y_f * rate_error), dt);
        a.cylinder
            .update(&mut est.cylinder, &(y_d * force_error), dt);
        a.valve.update(&mut est.valve, &(-y_v * force_error), dt);
        let states_rate = match self.friction_states {
            FrictionStates::Required => input.xdot_required,
            FrictionStates::Measured => xdot,
        };
        let rates = self
            .friction_shape
            .state_rates(&state.friction, states_rate);
        state.friction.bristle += dt * rates.bristle;
        state.friction.speed += dt * rates.speed;
        ActuatorOutputs {
            command: u.clamp(-COMMAND_RANGE, COMMAND_RANGE),
            command_unsaturated: u,
            force_pressure_required: f_pr,
            force_pressure: f_p,
        }
    }
}
