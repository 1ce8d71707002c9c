//! Compliance motion control of the held object (the paper's eqs. 14–28; docs/theory.md §0 and §5).
//!
//! ```text
//! (14) ^O V_r = ^O V_d + E
//! (15) ^O V_d = [^O R_W ẋ_d; ^O R_W ω_d]
//! (16) E = [k_x ^O R_W (x_d − x); k_ω μ]                       μ: vector part of q(^O R_D), w ≥ 0
//! (17) ^{Ti}V_r = ^O U_Tiᵀ (^O V_r ± ½ A_fη (η̃_d − η̃))        + for T1, − for T2
//! (18) dη̃_d/dt = C_fη (η_d − η̃_d),  (19) dη̃/dt = C_fη (η − η̃)
//! (21) ^O F*_r = Y_O θ̂_O + K_O (^O V_r − ^O V),  θ̂_O by projection with s_O = Y_Oᵀ(^O V_r − ^O V)
//! (22) ^{Ti}F_r = ^{Ti}U_O (½ ^O F*_r ± η_d)
//! (27) η_d = N ^O F*_r,  N from eq. (26)'s least squares on the unit wrenches
//! ```
//! d/dt ^O V_r of eq. (20) ([`RequiredRate`]): by default the filtered derivative of the whole
//! required velocity the regressor uses, ^O V_r + c̄ (below), with the filter every body of the
//! arms differentiates its own V_r with. It keeps the impulse of a velocity step (eq. 29 starts
//! the circle from rest with ẏ_d ≠ 0), which every arm body sees, so the object's required
//! wrench and the arms' agree at the step. The alternative forms the feedforward part analytically,
//! [^O R_W ẍ_d − ^O ω × ^O R_W ẋ_d; ^O R_W ω̇_d − ^O ω × ^O R_W ω_d] (^O ω measured), and filters
//! E alone: it drops the impulse.
//!
//! The arms' joint-level feedback. Each arm realises q̇_r = q̇_d + λ (q_d − q), so at its grasp
//! cut it is asked for eq. (17)'s ^{Ti}V_r (up to the IK's residual and J(q) ≠ J(q_d)) plus
//! c_i = λ J_i(q_i)(q_d,i − q_i). The virtual power flows of the object
//! and the arms cancel at the cuts only if the object's required velocity is the one its
//! neighbours are asked for, so eq. (21) and the adaptation use ^O V_r + c̄, c̄ the mean of the c_i
//! moved to {O} ([`ObjectMeasured::arm_feedback`]); eq. (17) still gives the arms eq. (14)'s ^O V_r
//! (they add c_i themselves). The mean is the net-motion part: the half-difference of the c_i is an
//! internal motion, like eq. (17)'s squeeze term, and its flow against the internal-wrench error
//! is left uncancelled. Without c̄ the arms' integral of q_d − q removes ^O V_r − ^O V at rest and
//! θ̂_O loses its signal (docs/results.md, "The mass estimate"). With the filtered d/dt ^O V_r,
//! c̄ is differentiated with the rest, as each arm body differentiates a V_r that contains its
//! joint feedback: the regressor's V_r and V̇_r are then one signal and its derivative. On
//! `paper` this gives CMC 3.54 mm maximum position error (4.01 mm analytic); docs/results.md has
//! the rest.

use crate::adaptation::Adaptation;
use crate::consistent_body::ConsistentBody;
use crate::filters::{Biquad, BiquadBank};
use crate::wrist_estimator::{WristEstimator, WristEstimatorState, WristTick};
use dualarm_model::body_tree::twist_in_frame;
use dualarm_model::internal_force::{Weight, internal_wrench, net_wrench, optimal_internal_map};
use dualarm_model::regressor::{Parameters, regressor, regressor_times, regressor_transpose_times};
use dualarm_model::spatial::{Pose, Twist, Wrench, join, split};
use nalgebra::{Matrix3, Matrix6, Rotation3, UnitQuaternion, Vector3, Vector6};

/// The gains of Table I.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectGains {
    /// k_x of eq. (16) (1/s).
    pub position: f64,
    /// k_ω of eq. (16) (1/s).
    pub orientation: f64,
    /// A_fη (diagonal) of eq. (17).
    pub internal_force: Vector6<f64>,
    /// C_fη (diagonal) of eqs. (18)–(19) (1/s).
    pub internal_filter: Vector6<f64>,
    /// K_O of eq. (21).
    pub velocity: Matrix6<f64>,
}

/// The measured state of the object, as the controller estimates it from the arms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectMeasured {
    /// Position of {O} in the world (m).
    pub position: Vector3<f64>,
    /// Orientation ^W R_O.
    pub rotation: Rotation3<f64>,
    /// Twist ^O V, {O} axes.
    pub twist: Twist,
    /// Wrist wrenches ^{Ti}F: what arm i applies to the object, {Ti} axes.
    pub wrist: [Wrench; 2],
    /// c̄: the arms' joint-level feedback λ J_i (q_d,i − q_i) moved to {O} and averaged, {O} axes
    /// (the module's doc); zeros for eq. (14) literally.
    pub arm_feedback: Twist,
}

/// The desired motion of {O} (world axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectDesired {
    /// x_d (m).
    pub position: Vector3<f64>,
    /// ẋ_d (m/s).
    pub velocity: Vector3<f64>,
    /// ẍ_d (m/s²).
    pub acceleration: Vector3<f64>,
    /// ^W R_D.
    pub rotation: Rotation3<f64>,
    /// ω_d (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// ω̇_d (rad/s²).
    pub angular_acceleration: Vector3<f64>,
}

impl ObjectDesired {
    /// At rest at `position` and `rotation`.
    pub fn at_rest(position: Vector3<f64>, rotation: Rotation3<f64>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            rotation,
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

/// How the object controller forms d/dt ^O V_r (eq. 20).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RequiredRate {
    /// The filtered derivative of ^O V_r + c̄, as every arm body differentiates its V_r.
    Filtered,
    /// ^O R_W ẍ_d − ^O ω × ^O R_W ẋ_d analytically, plus the filtered derivative of E.
    AnalyticFeedforward,
}

/// The constant description of the object controller.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectController {
    /// {T1} and {T2} in {O}.
    pub grasp: [Pose; 2],
    /// Gains.
    pub gains: ObjectGains,
    /// Adaptation gains and bounds of θ_O.
    pub adaptation: Adaptation<13>,
    /// World gravity (m/s²).
    pub gravity: Vector3<f64>,
    /// How d/dt ^O V_r is formed.
    pub required_rate: RequiredRate,
    /// Cut-off of its filtered derivative (Hz).
    pub rate_cutoff_hz: f64,
    /// Damping ratio of that filter.
    pub rate_damping: f64,
    /// Control period (s).
    pub dt: f64,
    /// The wrist-sensor estimator whose prediction error joins the adaptation's signal (`None`:
    /// the paper's law, eq. (21)'s tracking error alone).
    pub wrist: Option<WristEstimator>,
    /// The set θ̂_O is projected into after each step of the box (`None`: the box alone, the
    /// paper's projection).
    pub consistent: Option<ConsistentBody>,
    u: [Matrix6<f64>; 2],
    grasp_inverse: [Pose; 2],
    u_inverse: [Matrix6<f64>; 2],
    eta_map: Matrix6<f64>,
}

/// The object controller's memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectControllerState {
    /// θ̂_O.
    pub estimate: Parameters,
    /// η̃: the filtered measured internal wrench (eq. 19).
    pub eta_filtered: Wrench,
    /// η̃_d: the filtered desired internal wrench (eq. 18).
    pub eta_desired_filtered: Wrench,
    /// The filtered derivative of the required twist ^O V_r.
    pub rate_filter: BiquadBank<6>,
    /// The wrist-sensor estimator's filters (with [`ObjectController::wrist`]).
    pub wrist: Option<WristEstimatorState>,
    started: bool,
}

impl ObjectControllerState {
    /// Whether the filters (18)–(19) have taken their first input: with the filtered wrenches,
    /// what a saved run's object controller must get back.
    pub fn started_mut(&mut self) -> &mut bool {
        &mut self.started
    }
}

/// What one tick of the object controller computed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjectTick {
    /// ^O V_r (eq. 14): what eq. (17) asks of the arms.
    pub required_twist: Twist,
    /// d/dt ^O V_r.
    pub required_twist_rate: Twist,
    /// ^O V_r + c̄ − ^O V: the error of eq. (21) and of the adaptation.
    pub velocity_error: Twist,
    /// ^{Ti}V_r of eq. (17), {Ti} axes: each flange's required twist.
    pub required_flange_twists: [Twist; 2],
    /// ^O F*_r of eq. (21).
    pub required_net_wrench: Wrench,
    /// ^{Ti}F_r of eq. (22), {Ti} axes: each arm's required tip wrench.
    pub required_grasp_wrenches: [Wrench; 2],
    /// η of eq. (12) from the wrist sensors.
    pub eta: Wrench,
    /// η_d of eq. (27).
    pub eta_desired: Wrench,
    /// η̃ and η̃_d used in eq. (17) this tick.
    pub eta_filtered: Wrench,
    /// η̃_d used in eq. (17) this tick.
    pub eta_desired_filtered: Wrench,
    /// The wrist-sensor estimator's tick (with [`ObjectController::wrist`]).
    pub wrist: Option<WristTick>,
}

/// μ of eq. (16): the vector part of the unit quaternion of ^O R_D, with a non-negative scalar.
pub fn orientation_error(rotation: &Rotation3<f64>, desired: &Rotation3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&(rotation.inverse() * desired));
    let v = q.imag();
    if q.w < 0.0 { -v } else { v }
}

impl ObjectController {
    /// The controller for grasps `grasp` ({Ti} in {O}) with weighting `weight` (W_η of eq. 26);
    /// `None` when W_η is not symmetric positive definite.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        grasp: [Pose; 2],
        gains: ObjectGains,
        weight: &Weight,
        adaptation: Adaptation<13>,
        gravity: Vector3<f64>,
        required_rate: RequiredRate,
        rate_cutoff_hz: f64,
        rate_damping: f64,
        dt: f64,
    ) -> Option<Self> {
        let u = grasp.map(|g| g.u());
        let grasp_inverse = grasp.map(|g| g.inverse());
        let u_inverse = grasp_inverse.map(|g| g.u());
        // Eq. (27) is eq. (26) for the required net wrench.
        let eta_map = optimal_internal_map(&u[0], &u[1], weight)?;
        Some(Self {
            grasp,
            gains,
            adaptation,
            gravity,
            required_rate,
            rate_cutoff_hz,
            rate_damping,
            dt,
            wrist: None,
            consistent: None,
            u,
            grasp_inverse,
            u_inverse,
            eta_map,
        })
    }

    /// This controller with the wrist-sensor estimator `wrist` beside the paper's law.
    pub fn with_wrist(self, wrist: WristEstimator) -> Self {
        Self {
            wrist: Some(wrist),
            ..self
        }
    }

    /// This controller with θ̂_O kept a consistent body ([`ConsistentBody`]) after each step.
    pub fn with_consistent_body(self, consistent: ConsistentBody) -> Self {
        Self {
            consistent: Some(consistent),
            ..self
        }
    }

    /// ^O U_Ti: moves arm i's wrench at {Ti} to {O}.
    pub fn grasp_transform(&self, i: usize) -> &Matrix6<f64> {
        &self.u[i]
    }

    /// {O} in {Ti}: grasp i inverted, as [`object_from_grasps`] takes it.
    pub fn grasp_inverse(&self) -> &[Pose; 2] {
        &self.grasp_inverse
    }

    /// A twist of flange i (at {Ti}, {Ti} axes) moved to {O}: ^{Ti}U_Oᵀ ^{Ti}V.
    pub fn twist_to_object(&self, i: usize, twist: &Twist) -> Twist {
        self.u_inverse[i].tr_mul(twist)
    }

    /// N of eq. (27): η_d = N ^O F*_r.
    pub fn eta_map(&self) -> &Matrix6<f64> {
        &self.eta_map
    }

    /// The state before the first tick, from the initial estimate θ̂_O(0).
    pub fn start(&self, estimate: Parameters) -> ObjectControllerState {
        ObjectControllerState {
            estimate,
            eta_filtered: Wrench::zeros(),
            eta_desired_filtered: Wrench::zeros(),
            rate_filter: Biquad::derivative(self.rate_cutoff_hz, self.rate_damping, self.dt).bank(),
            wrist: self.wrist.map(|w| w.start()),
            started: false,
        }
    }

    /// A state in mid-run: estimate θ̂_O and filter states η̃, η̃_d given; the derivative filter
    /// of d/dt ^O V_r starts at the next tick's input.
    pub fn resume(
        &self,
        estimate: Parameters,
        eta_filtered: Wrench,
        eta_desired_filtered: Wrench,
    ) -> ObjectControllerState {
        ObjectControllerState {
            eta_filtered,
            eta_desired_filtered,
            started: true,
            ..self.start(estimate)
        }
    }

    /// One control period.
    pub fn tick(
        &self,
        state: &mut ObjectControllerState,
        measured: &ObjectMeasured,
        desired: &ObjectDesired,
    ) -> ObjectTick {
        let g = &self.gains;
        let to_o: Matrix3<f64> = *measured.rotation.inverse().matrix();
        let v = measured.twist;
        let (_, omega) = split(&v);
        let velocity_d = to_o * desired.velocity;
        let omega_d = to_o * desired.angular_velocity;
        let mu = orientation_error(&measured.rotation, &desired.rotation);
        let e = join(
            &(to_o * (desired.position - measured.position) * g.position),
            &(mu * g.orientation),
        );
        let asked = join(&velocity_d, &omega_d) + e;
        let required = asked + measured.arm_feedback;
        let required_rate = match self.required_rate {
            RequiredRate::Filtered => state.rate_filter.step(&required),
            RequiredRate::AnalyticFeedforward => {
                let feedforward = join(
                    &(to_o * desired.acceleration - omega.cross(&velocity_d)),
                    &(to_o * desired.angular_acceleration - omega.cross(&omega_d)),
                );
                feedforward + state.rate_filter.step(&e)
            }
        };
        let error = required - v;
        let g_up = to_o * (-self.gravity);
        let y = regressor(&required, &required_rate, &omega, &g_up);
        let net = regressor_times(&y, &state.estimate) + g.velocity * error;
        let eta = internal_wrench(
            &self.u[0],
            &self.u[1],
            &measured.wrist[0],
            &measured.wrist[1],
        );
        let eta_desired = self.eta_map * net;
        if !state.started {
            // The filters (18)–(19) start at their first input.
            state.eta_filtered = eta;
            state.eta_desired_filtered = eta_desired;
            state.started = true;
        }
        let squeeze = g
            .internal_force
            .component_mul(&(state.eta_desired_filtered - state.eta_filtered))
            * 0.5;
        let mut out = ObjectTick {
            required_twist: asked,
            required_twist_rate: required_rate,
            velocity_error: error,
            required_flange_twists: [
                self.u[0].tr_mul(&(asked + squeeze)),
                self.u[1].tr_mul(&(asked - squeeze)),
            ],
            required_net_wrench: net,
            required_grasp_wrenches: [
                self.u_inverse[0] * (net * 0.5 + eta_desired),
                self.u_inverse[1] * (net * 0.5 - eta_desired),
            ],
            eta,
            eta_desired,
            eta_filtered: state.eta_filtered,
            eta_desired_filtered: state.eta_desired_filtered,
            wrist: None,
        };
        let c = &g.internal_filter;
        state.eta_desired_filtered +=
            c.component_mul(&(eta_desired - state.eta_desired_filtered)) * self.dt;
        state.eta_filtered += c.component_mul(&(eta - state.eta_filtered)) * self.dt;
        let mut signal = regressor_transpose_times(&y, &error);
        if let (Some(w), Some(ws)) = (&self.wrist, &mut state.wrist) {
            let measured_net = net_wrench(
                &self.u[0],
                &self.u[1],
                &measured.wrist[0],
                &measured.wrist[1],
            );
            let tick = w.step(ws, &v, &g_up, &measured_net, &state.estimate);
            signal += tick.signal;
            out.wrist = Some(tick);
        }
        self.adaptation
            .update(&mut state.estimate, &signal, self.dt);
        if let Some(c) = &self.consistent {
            c.project(&mut state.estimate);
        }
        out
    }
}

/// The object's pose and twist as the arms see them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectEstimate {
    /// Position of {O} (m).
    pub position: Vector3<f64>,
    /// ^W R_O.
    pub rotation: Rotation3<f64>,
    /// ^O V, {O} axes.
    pub twist: Twist,
    /// Distance between the two arms' estimates of {O} (m).
    pub disagreement_m: f64,
    /// Angle between the two arms' estimates of {O} (rad).
    pub disagreement_rad: f64,
}

/// The object's pose and twist from the two arms: each flange's world pose and twist (flange
/// axes) composed with its constant grasp; positions averaged, rotations by the sign-aligned,
/// normalised quaternion mean, twists moved to {O} and averaged.
pub fn object_from_flanges(
    flange: &[Pose; 2],
    flange_twist: &[Twist; 2],
    grasp: &[Pose; 2],
) -> ObjectEstimate {
    object_from_grasps(flange, flange_twist, &grasp.map(|g| g.inverse()))
}

/// [`object_from_flanges`] from {O} in each {Ti} (`object_in_flange`, the grasps inverted once
/// by the controller that holds them).
pub fn object_from_grasps(
    flange: &[Pose; 2],
    flange_twist: &[Twist; 2],
    object_in_flange: &[Pose; 2],
) -> ObjectEstimate {
    let o = [0, 1].map(|i| flange[i].compose(&object_in_flange[i]));
    let q = o.map(|p| UnitQuaternion::from_rotation_matrix(&p.rotation));
    let q1 = if q[0].coords.dot(&q[1].coords) < 0.0 {
        -q[1].coords
    } else {
        q[1].coords
    };
    let mean = UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(q[0].coords + q1));
    // ^{Ti}V = ^O U_Tiᵀ ^O V, so ^O V = (^O U_Tiᵀ)⁻¹ ^{Ti}V = ^{Ti}U_Oᵀ ^{Ti}V, from U's
    // structure rather than as a 6 × 6 product.
    let twist = [0, 1].map(|i| twist_in_frame(&object_in_flange[i], &flange_twist[i]));
    ObjectEstimate {
        position: (o[0].translation + o[1].translation) * 0.5,
        rotation: mean.to_rotation_matrix(),
        twist: (twist[0] + twist[1]) * 0.5,
        disagreement_m: (o[0].translation - o[1].translation).norm(),
        disagreement_rad: q[0].angle_to(&q[1]),
    }
}
