//! A controller's gains, filters, adaptation and the factors of its nominal model, as a
//! scenario's `[controller]` table writes them (units in each field's documentation). Plain data:
//! [`crate::nominal`] builds the controllers from these and the machine's description.

use serde::Deserialize;

/// The nominal model the controller believes: the true model scaled by these factors.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySpec {
    /// Every link's and cylinder body's 13 inertial parameters (and a payload's).
    pub inertia: f64,
    /// Bulk modulus β.
    pub bulk_modulus: f64,
    /// Valve flow coefficients.
    pub valve_flow: f64,
    /// Internal leakage coefficient.
    pub leakage: f64,
    /// Friction parameters, alternating over the seven (×first, ×second, ×first, ...).
    pub friction: [f64; 2],
}

/// Gains and filters of one arm's VDC.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArmControlSpec {
    /// λ of q̇_r = q̇_d + λ (q_d − q) (1/s).
    pub joint_gain: f64,
    /// K_b of every body: [linear (N·s/m), angular (N·m·s/rad)], diagonal.
    pub body_gain: [f64; 2],
    /// Pose feedback gain of IK mode (i) (1/s).
    pub pose_gain: f64,
    /// Null-space pull towards the start posture (1/s).
    pub posture_gain: f64,
    /// IK joint weights (larger moves a joint less).
    pub joint_weights: [f64; 7],
    /// Smallest Jacobian singular value below which the IK is damped (m).
    pub damping_threshold: f64,
    /// Largest IK damping (m).
    pub damping_max: f64,
    /// Valve feedback gain on the stroke-rate error, per joint (k_x).
    pub rate_gains: [f64; 7],
    /// Valve feedback gain on the force error, per joint (k_f).
    pub force_gains: [f64; 7],
    /// The rate the friction compensation's internal states integrate (docs/theory.md §2.2);
    /// absent: `required`.
    #[serde(default)]
    pub friction_states: FrictionStates,
}

/// The rate the controller's copy of the friction states (bristle deflection z, low-passed speed
/// ṽ) integrates: they set the Coulomb part's direction and the sliding factor 1 − L of Y_f θ̂_f.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum FrictionStates {
    /// The required rate ẋ_r (the default): the Coulomb part turns with the reference, with no
    /// lag, so it cannot form a delayed relay with the rate filter and the spool at a reversal.
    #[default]
    Required,
    /// The filtered measured rate ẋ (the HIAB crane model's wiring; limit-cycles at 26–29 Hz at
    /// the paper scenario's joint reversals).
    Measured,
}

/// Cut-offs of the controller's filters.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// Filtered derivative of encoders and strokes (Hz).
    pub rate_cutoff_hz: f64,
    /// Low-pass of the pressures (Hz).
    pub pressure_cutoff_hz: f64,
    /// Filtered derivative of the required body twists (Hz).
    pub required_rate_cutoff_hz: f64,
    /// Filtered derivative of the required pressure force (Hz).
    pub force_rate_cutoff_hz: f64,
    /// Damping ratio of every second-order filter.
    pub damping: f64,
}

/// Adaptation gains ρ and bounds (as factors of the nominal estimate, never of the truth).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AdaptationSpec {
    /// ρ of every body's 13 inertial parameters.
    pub inertia_gain: f64,
    /// Bounds of the inertial parameters: nominal × [low, high].
    pub inertia_bounds: [f64; 2],
    /// ρ of the friction parameters, per joint.
    pub friction_gains: [f64; 7],
    /// Bounds of the friction parameters: nominal × [low, high].
    pub friction_bounds: [f64; 2],
    /// ρ of 1/β (Pa⁻² s⁻¹ scale: with the HIAB crane model's 1e-17 it is frozen).
    pub bulk_modulus_gain: f64,
    /// Bounds of 1/β: nominal × [low, high].
    pub bulk_modulus_bounds: [f64; 2],
    /// ρ of the leakage coefficient.
    pub leakage_gain: f64,
    /// Bounds of the leakage coefficient: nominal × [low, high].
    pub leakage_bounds: [f64; 2],
    /// ρ of the valve flow coefficients, per joint.
    pub valve_gains: [f64; 7],
    /// Bounds of the valve flow coefficients: nominal × [low, high].
    pub valve_bounds: [f64; 2],
}

/// The object controller (the paper's Table I) and its adaptation.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectControlSpec {
    /// k_x of eq. (16) (1/s).
    pub position_gain: f64,
    /// k_ω of eq. (16) (1/s).
    pub orientation_gain: f64,
    /// A_fη (diagonal) of eq. (17).
    pub internal_force_gain: [f64; 6],
    /// C_fη (diagonal) of eqs. (18)–(19) (1/s).
    pub internal_filter: [f64; 6],
    /// K_O (diagonal) of eq. (21).
    pub velocity_gain: [f64; 6],
    /// W_η (diagonal) of eqs. (26)–(27).
    pub weight: [f64; 12],
    /// ρ_O of each of the 13 parameters (the order of θ: mass, first moments, second moments,
    /// products, central inertias).
    pub adaptation_gain: [f64; 13],
    /// Bounds of the mass and the central inertias: initial estimate × [low, high].
    pub adaptation_bounds: [f64; 2],
    /// How far the centre of mass may sit from {O} in each axis (m), for the bounds of the first
    /// and second moments.
    pub com_bound_m: f64,
    /// Whether eq. (21) and the adaptation use the velocity the arms are asked for, eq. (14)'s
    /// ^O V_r plus the arms' joint-level feedback (true, the default), or eq. (14) literally.
    #[serde(default = "yes")]
    pub arm_feedback: bool,
    /// Whether d/dt ^O V_r of eq. (20) forms the desired motion's part analytically and filters
    /// E alone (true), or is the filtered derivative of the whole required velocity, as every arm
    /// body's (false, the default).
    #[serde(default)]
    pub analytic_feedforward: bool,
    /// How θ_O adapts: the paper's law (eq. 21's tracking error alone, the default) or with the
    /// wrist-sensor estimator's prediction error beside it.
    #[serde(default)]
    pub estimator: Estimator,
    /// The wrist-sensor estimator's filter rate a of H = a/(s + a) (1/s).
    #[serde(default = "wrist_filter_rate")]
    pub wrist_filter_rate: f64,
    /// The wrist-sensor estimator's γ, (m/s)/N: its prediction error's weight beside the
    /// tracking error.
    #[serde(default = "wrist_gain")]
    pub wrist_gain: f64,
    /// What keeps θ̂_O within bounds: the box alone, each parameter between its bounds (the
    /// default), or the box and then the nearest consistent body.
    #[serde(default)]
    pub projection: Projection,
}

/// How θ̂_O is kept within bounds ([`ObjectControlSpec::projection`]).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Projection {
    /// Each parameter between its bounds, alone (docs/theory.md §1.5).
    #[default]
    Box,
    /// The box, then the nearest body with its centre of mass within the bound and a central
    /// inertia that is positive definite and satisfies the triangle inequalities
    /// ([`crate::consistent_body`]).
    Consistent,
}

/// Which estimate of the object adapts ([`ObjectControlSpec::estimator`]).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// The paper's: eq. (21)'s tracking error.
    #[default]
    Paper,
    /// The paper's with the wrist sensors' prediction error: a composite law.
    Wrist,
}

fn yes() -> bool {
    true
}

fn wrist_filter_rate() -> f64 {
    10.0
}

fn wrist_gain() -> f64 {
    5e-4
}

/// The controller's initial estimate of the object (CMC's θ̂_O(0); PC's payloads are half of it).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectInitialSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in {O} (m).
    pub com: [f64; 3],
    /// Inertia about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg·m²).
    pub inertia: [f64; 6],
}

/// The controller of a run.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// The controller's name: `vdc` (one arm), or a dual-arm controller of the simulator's
    /// registry (`pc`, `pc-adaptive`, `cmc`).
    pub kind: String,
    /// The nominal model's factors.
    pub uncertainty: UncertaintySpec,
    /// Each arm's VDC.
    pub arm: ArmControlSpec,
    /// Filters.
    pub filters: FilterSpec,
    /// Adaptation.
    pub adaptation: AdaptationSpec,
    /// The object controller.
    pub object: ObjectControlSpec,
    /// The initial estimate of the object.
    pub object_initial: ObjectInitialSpec,
}
