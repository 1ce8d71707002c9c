//! The adaptive VDC controller of one hydraulic arm, one 1 ms tick at a time (the paper's Fig. 5
//! for one arm; docs/theory.md §1.5–§1.7 and §2.2, with the cascade of §2.2 per joint).
//!
//! ```text
//! measurements ─ filters ─► q, q̇, x, ẋ, p_a, p_b
//! flange command ─ IK (mode i or ii) ─► q_d, q̇_d ─► q̇_r = q̇_d + λ (q_d − q)
//! forward recursion: V_b = J_b(q) q̇, V_r,b = J_b(q) q̇_r; V̇_r,b by filtered differentiation
//! F*_r,b = Y_b θ̂_b + K_b (V_r,b − V_b), θ̂_b by projection                 (§1.5)
//! backward recursion with the tip wrench ─► τ_r ─► f_cr = τ_r / l′, ẋ_r = l′ q̇_r (cylinders)
//! actuator VDC (§2.2) ─► valve commands
//! ```
//! The model is immutable ([`ArmController`]); everything that changes lives in
//! [`ArmControllerState`], a fixed-size value: a tick allocates nothing and two controllers fed the
//! same measurements produce the same commands bit for bit.

use crate::adaptation::Adaptation;
use crate::filters::{Biquad, BiquadBank};
use crate::hydraulic_control::{
    ActuatorController, ActuatorControllerState, ActuatorEstimates, ActuatorInputs,
};
use crate::joint_reference::{JointReference, RedundancySettings};
use crate::virtual_decomposition::{backward_recursion, required_net_forces};
use dualarm_model::ArmMeasurements;
use dualarm_model::arm_model::{ArmModel, BODIES, BodyFrames};
use dualarm_model::body_tree::{DOF, JointVector};
use dualarm_model::regressor::Parameters;
use dualarm_model::spatial::{Pose, Twist, Wrench};
use nalgebra::Vector6;

/// What the flange is asked to do this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlangeCommand {
    /// Mode (i): follow a desired flange pose moving with `twist` (world axes, [v; ω] of the
    /// flange origin), by closed-loop IK.
    Pose {
        /// Desired flange pose in the world.
        pose: Pose,
        /// Its desired twist, world axes.
        twist: Twist,
    },
    /// Mode (ii): integrate a required flange twist (flange axes).
    Twist(Twist),
}

/// Cut-offs of the controller's filters (Hz) and their damping ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterSettings {
    /// Filtered derivative of encoders and strokes (HIAB crane model: 24 Hz).
    pub rate_cutoff_hz: f64,
    /// Low-pass of the chamber pressures (HIAB crane model: 24 Hz).
    pub pressure_cutoff_hz: f64,
    /// Filtered derivative of the required body twists, d/dt V_r (HIAB crane model: 8 Hz).
    pub required_rate_cutoff_hz: f64,
    /// Damping ratio of every second-order filter (HIAB crane model: 1).
    pub damping: f64,
}

/// The constant description of one arm's controller: its nominal model, gains and filters.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmController {
    /// Kinematics (exact geometry) of the arm; its inertial parameters are not used: the
    /// estimates in the state are.
    pub model: ArmModel,
    /// The controller of each joint's actuator.
    pub actuators: [ActuatorController; DOF],
    /// K_b of every body (links, then barrel and rod of each cylinder), diagonal: its diagonal,
    /// so that eq. (21)'s K_b (V_r − V) is six products, not a 6 × 6 matrix's 36.
    pub body_gains: [Vector6<f64>; BODIES],
    /// Adaptation gains and bounds of every body's 13 parameters.
    pub body_adaptation: [Adaptation<13>; BODIES],
    /// The parameters (last link's frame) of a payload the last body carries and the controller
    /// holds fixed while that link's own estimate adapts: Y θ̂ of the last body becomes
    /// Y (θ̂_link + θ_payload), and its adaptation signal moves θ̂_link only. The paper's PC carries
    /// half its object estimate this way (the object is unknown to it); `None` otherwise.
    pub fixed_payload: Option<Parameters>,
    /// λ of q̇_r = q̇_d + λ (q_d − q) (1/s).
    pub joint_gain: f64,
    /// Redundancy resolution of the IK.
    pub redundancy: RedundancySettings,
    /// Filters.
    pub filters: FilterSettings,
    /// Control period (s).
    pub dt: f64,
}

/// The estimates a controller starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmEstimates {
    /// θ̂ of every body.
    pub bodies: [Parameters; BODIES],
    /// Friction, cylinder and valve estimates of every actuator.
    pub actuators: [ActuatorEstimates; DOF],
}

/// Everything one arm's controller remembers between ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmControllerState {
    /// Desired joint motion.
    pub reference: JointReference,
    /// The posture the IK's null space pulls towards: the measured start (rad).
    pub posture: JointVector,
    /// θ̂ of every body.
    pub bodies: [Parameters; BODIES],
    /// Each actuator controller's state (its estimates among them).
    pub actuators: [ActuatorControllerState; DOF],
    /// The filtered derivative of each encoder: the joint rates q̇.
    pub joint_rate: [Biquad; DOF],
    /// The filtered derivative of each actuator's stroke.
    pub stroke_rate: [Biquad; DOF],
    /// The low-pass of each actuator's two chamber pressures (A, B).
    pub pressure: [[Biquad; 2]; DOF],
    /// The filtered derivative of each body's required twist.
    pub required_rate: [BiquadBank<6>; BODIES],
}

/// What a tick computed, for the valves and for the log.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmTick {
    /// Valve commands, saturated to ±1.
    pub commands: [f64; DOF],
    /// Valve commands before saturation.
    pub commands_unsaturated: [f64; DOF],
    /// Filtered joint rates q̇ (rad/s).
    pub joint_rates: JointVector,
    /// Desired joint angles q_d at this tick (rad).
    pub desired_angles: JointVector,
    /// Required joint rates q̇_r (rad/s).
    pub required_rates: JointVector,
    /// Required joint torques τ_r (N·m).
    pub required_torques: JointVector,
    /// Required pressure-induced force f_pr of each joint's actuator (N, or N·m for a vane): the
    /// force its chamber pressures are to make, which the sensor monitor checks them against.
    pub required_pressure_forces: [f64; DOF],
    /// ‖J(q_d) q̇_d − V‖ of the IK.
    pub reference_residual: f64,
    /// F*_r,b of every body (body axes).
    pub required_net_forces: [Wrench; BODIES],
    /// d/dt V_r,b of every body as the regressor used it: the filtered derivative (body axes).
    pub required_twist_rates: [Twist; BODIES],
}

/// The stroke a joint's actuator moves and its lever dx/dq at `q`: a cylinder's l′ or 1.
fn lever(
    model: &ArmModel,
    joint: usize,
    triangles: &[dualarm_model::triangle::TriangleState],
) -> f64 {
    model
        .cylinders
        .iter()
        .position(|c| c.joint == joint)
        .map_or(1.0, |i| triangles[i].length.d1)
}

impl ArmController {
    /// The state at the first measurement `m`: the reference at the measured angles, at rest, and
    /// the null-space posture there; every filter starting at its first input.
    pub fn start(&self, m: &ArmMeasurements, estimates: &ArmEstimates) -> ArmControllerState {
        let f = &self.filters;
        let rate = Biquad::derivative(f.rate_cutoff_hz, f.damping, self.dt);
        let low = Biquad::low_pass(f.pressure_cutoff_hz, f.damping, self.dt);
        let vr = Biquad::derivative(f.required_rate_cutoff_hz, f.damping, self.dt);
        ArmControllerState {
            reference: JointReference::at(&m.q),
            posture: m.q,
            bodies: estimates.bodies,
            actuators: std::array::from_fn(|j| {
                self.actuators[j].start(estimates.actuators[j], self.dt)
            }),
            joint_rate: [rate; DOF],
            stroke_rate: [rate; DOF],
            pressure: [[low; 2]; DOF],
            required_rate: [vr.bank(); BODIES],
        }
    }

    /// One control period: measurements `m`, the flange `command` and the required tip wrench
    /// `tip` (flange axes; what the flange must apply to what it holds) in; valve commands out.
    pub fn tick(
        &self,
        state: &mut ArmControllerState,
        m: &ArmMeasurements,
        command: &FlangeCommand,
        tip: &Wrench,
    ) -> ArmTick {
        let qd = self.joint_rates(state, m);
        let frames = self.model.frames(&m.q);
        let mut out = ArmTick::default();
        self.control(state, m, &frames, &qd, command, tip, &mut out);
        out
    }

    /// The first half of a tick: the filtered joint rates from the encoders (once per tick; an
    /// object controller needs them before it can give this arm its command and tip wrench).
    pub fn joint_rates(&self, state: &mut ArmControllerState, m: &ArmMeasurements) -> JointVector {
        JointVector::from_fn(|j, _| state.joint_rate[j].step(m.q[j]))
    }

    /// The rest of a tick, given the bodies' `frames` at the measured angles (an object
    /// controller reads the flange from them first) and this tick's filtered joint rates `qd`
    /// from [`ArmController::joint_rates`], written into `out` (every field): a dual-arm tick
    /// holds its arms' ticks in its own, which a returned value (1.6 kB) would be copied into.
    #[allow(clippy::too_many_arguments)]
    pub fn control(
        &self,
        state: &mut ArmControllerState,
        m: &ArmMeasurements,
        frames: &BodyFrames,
        qd: &JointVector,
        command: &FlangeCommand,
        tip: &Wrench,
        out: &mut ArmTick,
    ) {
        let dt = self.dt;
        let q = m.q;
        let qd = *qd;
        let desired_angles = state.reference.q;
        match command {
            FlangeCommand::Pose { pose, twist } => state.reference.track_pose(
                &self.model,
                pose,
                twist,
                &state.posture,
                &self.redundancy,
                dt,
            ),
            FlangeCommand::Twist(v) => {
                state
                    .reference
                    .follow_twist(&self.model, v, &state.posture, &self.redundancy, dt)
            }
        }
        let qr = state.reference.qd + (desired_angles - q) * self.joint_gain;

        // Forward recursion of V and V_r in one pass (§1.6).
        let mut twist = [Twist::zeros(); BODIES];
        let mut required = [Twist::zeros(); BODIES];
        self.model
            .velocities_into(frames, &qd, &qr, &mut twist, &mut required);
        for ((rate, filter), r) in out
            .required_twist_rates
            .iter_mut()
            .zip(&mut state.required_rate)
            .zip(&required)
        {
            *rate = filter.step(r);
        }
        let with_payload;
        let estimates = match &self.fixed_payload {
            Some(p) => {
                let mut t = state.bodies;
                t[DOF - 1] += p;
                with_payload = t;
                &with_payload
            }
            None => &state.bodies,
        };
        let mut signals = [Parameters::zeros(); BODIES];
        required_net_forces(
            &self.model,
            frames,
            &twist,
            &required,
            &out.required_twist_rates,
            estimates,
            &self.body_gains,
            &mut out.required_net_forces,
            &mut signals,
        );
        for ((adaptation, estimate), s) in self
            .body_adaptation
            .iter()
            .zip(&mut state.bodies)
            .zip(&signals)
        {
            adaptation.update(estimate, s, dt);
        }
        let torques = backward_recursion(&self.model, frames, &out.required_net_forces, tip);

        out.joint_rates = qd;
        out.desired_angles = desired_angles;
        out.required_rates = qr;
        out.required_torques = torques;
        out.reference_residual = state.reference.residual;
        for j in 0..DOF {
            let l = lever(&self.model, j, &frames.triangles);
            let x = m.strokes[j];
            let input = ActuatorInputs {
                x,
                xdot: state.stroke_rate[j].step(x),
                pa: state.pressure[j][0].step(m.pressures[j][0]),
                pb: state.pressure[j][1].step(m.pressures[j][1]),
                xdot_required: l * qr[j],
                force_required: torques[j] / l,
                supply: m.supply,
            };
            let a = self.actuators[j].tick(&mut state.actuators[j], &input, dt);
            out.commands[j] = a.command;
            out.commands_unsaturated[j] = a.command_unsaturated;
            out.required_pressure_forces[j] = a.force_pressure_required;
        }
    }
}
