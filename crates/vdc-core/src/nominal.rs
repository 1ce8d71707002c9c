//! The controllers a machine's description and a set of gains describe: one arm's VDC on a
//! nominal model (the true model scaled by the gains' uncertainty factors; areas and geometry
//! exact), adaptation bounds set around that nominal model (never around the truth), and the
//! object controller with its initial estimate.

use crate::adaptation::Adaptation;
use crate::arm_controller::{ArmController, ArmEstimates, FilterSettings};
use crate::consistent_body::ConsistentBody;
use crate::gains::{AdaptationSpec, ControllerSpec, Estimator, Projection};
use crate::hydraulic_control::{
    ActuatorAdaptation, ActuatorController, ActuatorEstimates, ActuatorGains, ActuatorGeometry,
    CylinderParameters, ValveParameters,
};
use crate::joint_reference::RedundancySettings;
use crate::object_controller::{ObjectController, ObjectGains, RequiredRate};
use crate::wrist_estimator::WristEstimator;
use dualarm_hydraulics::Actuator;
use dualarm_hydraulics::friction::FRICTION_PARAMETERS;
use dualarm_model::arm_model::BODIES;
use dualarm_model::internal_force::Weight;
use dualarm_model::machine::ArmSetup;
use dualarm_model::regressor::Parameters;
use dualarm_model::{ArmModel, DOF, JointVector, Pose, RigidBody};
use nalgebra::{Matrix6, SVector, Vector3, Vector6};

/// Gains that describe no controller, with the dotted scenario key at fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GainsError {
    /// The key, as a scenario file spells it.
    pub key: &'static str,
    /// What is wrong.
    pub message: &'static str,
}

impl std::fmt::Display for GainsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl std::error::Error for GainsError {}

/// The arm model the controller believes: every link and cylinder body scaled by `factor`; the
/// last link carries the controller's estimate `payload` (a body in the flange frame) as it is.
pub fn nominal_arm(model: &ArmModel, payload: Option<&RigidBody>, factor: f64) -> ArmModel {
    let mut links = model.links;
    for l in &mut links {
        l.body = l.body.scaled(factor);
    }
    let mut cylinders = model.cylinders;
    for c in &mut cylinders {
        c.barrel = c.barrel.scaled(factor);
        c.rod = c.rod.scaled(factor);
    }
    let nominal = ArmModel::new(model.base, links, model.flange, cylinders, model.gravity)
        .expect("the cylinders were validated with the true model");
    match payload {
        Some(p) => nominal.with_payload(p),
        None => nominal,
    }
}

fn bounded<const N: usize>(
    nominal: &SVector<f64, N>,
    bounds: [f64; 2],
    gain: f64,
) -> Adaptation<N> {
    Adaptation::around(nominal, bounds[0], bounds[1], SVector::repeat(gain))
}

/// The nominal estimates of one actuator and its controller.
fn actuator_controller(
    a: &Actuator,
    joint: usize,
    spec: &ControllerSpec,
) -> (ActuatorController, ActuatorEstimates) {
    let u = &spec.uncertainty;
    let g = ActuatorGeometry::of(a);
    let friction = SVector::<f64, FRICTION_PARAMETERS>::from(a.friction.coefficients.to_array())
        .zip_map(
            &SVector::<f64, FRICTION_PARAMETERS>::from_fn(|k, _| u.friction[k % 2]),
            |c, f| c * f,
        );
    let v = &a.valve.flow;
    let estimates = ActuatorEstimates {
        friction,
        cylinder: CylinderParameters::new(
            1.0 / (u.bulk_modulus * a.chambers.fluid.bulk_modulus),
            g.area_a,
            g.area_b,
            u.leakage * a.chambers.leakage,
        ),
        valve: ValveParameters::new(v.p1, v.n1, v.p2, v.n2) * u.valve_flow,
    };
    let d: &AdaptationSpec = &spec.adaptation;
    let c = &estimates.cylinder;
    let controller = ActuatorController {
        geometry: g,
        friction_shape: a.friction.shape,
        gains: ActuatorGains {
            rate: spec.arm.rate_gains[joint],
            force: spec.arm.force_gains[joint],
        },
        adaptation: ActuatorAdaptation {
            friction: bounded(&friction, d.friction_bounds, d.friction_gains[joint]),
            // The areas are exact and pinned; 1/β and the leakage adapt within their bounds.
            cylinder: Adaptation {
                gain: SVector::from([d.bulk_modulus_gain, 0.0, 0.0, d.leakage_gain]),
                lower: SVector::from([
                    d.bulk_modulus_bounds[0] * c[0],
                    c[1],
                    c[2],
                    d.leakage_bounds[0] * c[3],
                ]),
                upper: SVector::from([
                    d.bulk_modulus_bounds[1] * c[0],
                    c[1],
                    c[2],
                    d.leakage_bounds[1] * c[3],
                ]),
            },
            valve: bounded(&estimates.valve, d.valve_bounds, d.valve_gains[joint]),
        },
        force_rate_cutoff_hz: spec.filters.force_rate_cutoff_hz,
        friction_states: spec.arm.friction_states,
    };
    (controller, estimates)
}

/// What an arm's controller believes its flange carries (a body in the flange frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Payload<'a> {
    /// Nothing: the flange's load reaches it as the required tip wrench (CMC), or not at all.
    None,
    /// This body, welded into the last link's estimate and adapted with it.
    Adapted(&'a RigidBody),
    /// This body, held fixed while the last link's own parameters adapt
    /// ([`ArmController::fixed_payload`]).
    Fixed(&'a RigidBody),
}

/// One arm's controller and its initial estimates, for the true arm `arm` whose flange carries
/// `payload` as the controller believes it, with control period `dt`.
pub fn arm_controller(
    arm: &ArmSetup,
    payload: Payload<'_>,
    spec: &ControllerSpec,
    dt: f64,
) -> (ArmController, ArmEstimates) {
    let adapted = match payload {
        Payload::Adapted(p) => Some(p),
        Payload::None | Payload::Fixed(_) => None,
    };
    let model = nominal_arm(&arm.model, adapted, spec.uncertainty.inertia);
    let fixed_payload = match payload {
        Payload::Fixed(p) => Some(model.payload_in_last_link(p).parameters()),
        Payload::None | Payload::Adapted(_) => None,
    };
    let bodies: [_; BODIES] = std::array::from_fn(|b| model.bodies()[b].inertia.parameters());
    let pairs: [_; DOF] =
        std::array::from_fn(|j| actuator_controller(&arm.actuators[j].model, j, spec));
    let a = &spec.arm;
    let k = Vector6::new(
        a.body_gain[0],
        a.body_gain[0],
        a.body_gain[0],
        a.body_gain[1],
        a.body_gain[1],
        a.body_gain[1],
    );
    let d = &spec.adaptation;
    let f = &spec.filters;
    let controller = ArmController {
        actuators: pairs.map(|p| p.0),
        body_gains: [k; BODIES],
        body_adaptation: bodies.map(|t| bounded(&t, d.inertia_bounds, d.inertia_gain)),
        fixed_payload,
        joint_gain: a.joint_gain,
        redundancy: RedundancySettings {
            weights: JointVector::from(a.joint_weights),
            damping_threshold: a.damping_threshold,
            damping_max: a.damping_max,
            posture_gain: a.posture_gain,
            pose_gain: a.pose_gain,
        },
        filters: FilterSettings {
            rate_cutoff_hz: f.rate_cutoff_hz,
            pressure_cutoff_hz: f.pressure_cutoff_hz,
            required_rate_cutoff_hz: f.required_rate_cutoff_hz,
            damping: f.damping,
        },
        dt,
        model,
    };
    (
        controller,
        ArmEstimates {
            bodies,
            actuators: pairs.map(|p| p.1),
        },
    )
}

/// The controller's initial estimate of the object, in {O}.
pub fn initial_object(spec: &ControllerSpec) -> RigidBody {
    let o = &spec.object_initial;
    let i = o.inertia;
    RigidBody {
        mass: o.mass,
        com: o.com.into(),
        inertia: nalgebra::Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]),
    }
}

/// Bounds of θ_O around the initial estimate `theta` (never the truth): the mass and the
/// central inertias within `[low, high]` × their guess; the first moments m r within
/// ±(high · m) · `com_bound`, the second moments m r² within [0, guess · high + high · m ·
/// com_bound²], the products within ±(high · m · com_bound² + high · max I).
pub fn object_adaptation(
    theta: &Parameters,
    bounds: [f64; 2],
    com_bound: f64,
    gain: &Parameters,
) -> Adaptation<13> {
    let [low, high] = bounds;
    let m = high * theta[0];
    let i_max = theta[10].max(theta[11]).max(theta[12]) * high;
    let mut lower = Parameters::zeros();
    let mut upper = Parameters::zeros();
    for k in 0..13 {
        let (lo, hi) = match k {
            0 | 10..=12 => (low * theta[k], high * theta[k]),
            1..=3 => (theta[k] - m * com_bound, theta[k] + m * com_bound),
            4..=6 => (0.0, high * theta[k] + m * com_bound * com_bound),
            _ => {
                let r = m * com_bound * com_bound + i_max;
                (theta[k] - r, theta[k] + r)
            }
        };
        lower[k] = lo;
        upper[k] = hi;
    }
    Adaptation {
        gain: *gain,
        lower,
        upper,
    }
}

/// The object controller of a scenario for the grasps `grasp` ({Ti} in {O}), and θ̂_O(0).
pub fn object_controller(
    spec: &ControllerSpec,
    grasp: [Pose; 2],
    gravity: Vector3<f64>,
    dt: f64,
) -> Result<(ObjectController, Parameters), GainsError> {
    let o = &spec.object;
    let theta = initial_object(spec).parameters();
    let gains = ObjectGains {
        position: o.position_gain,
        orientation: o.orientation_gain,
        internal_force: o.internal_force_gain.into(),
        internal_filter: o.internal_filter.into(),
        velocity: Matrix6::from_diagonal(&Vector6::from(o.velocity_gain)),
    };
    let weight = Weight::from_diagonal(&SVector::<f64, 12>::from(o.weight));
    let controller = ObjectController::new(
        grasp,
        gains,
        &weight,
        object_adaptation(
            &theta,
            o.adaptation_bounds,
            o.com_bound_m,
            &Parameters::from(o.adaptation_gain),
        ),
        gravity,
        if o.analytic_feedforward {
            RequiredRate::AnalyticFeedforward
        } else {
            RequiredRate::Filtered
        },
        spec.filters.required_rate_cutoff_hz,
        spec.filters.damping,
        dt,
    )
    .ok_or(GainsError {
        key: "controller.object.weight",
        message: "W_eta must be symmetric positive definite",
    })?;
    let controller = match o.estimator {
        Estimator::Paper => controller,
        Estimator::Wrist => controller.with_wrist(WristEstimator {
            filter_rate: o.wrist_filter_rate,
            gain: o.wrist_gain,
            dt,
        }),
    };
    let controller = match o.projection {
        Projection::Box => controller,
        Projection::Consistent => {
            let lower = &controller.adaptation.lower;
            let inertia_floor = lower[10].min(lower[11]).min(lower[12]);
            controller.with_consistent_body(ConsistentBody {
                com_bound: o.com_bound_m,
                inertia_floor,
            })
        }
    };
    Ok((controller, theta))
}
