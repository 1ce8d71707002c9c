//! The kinematic and static design check of a scenario's arms along its whole path.
//!
//! Both arms follow the path by inverse kinematics (the flange at {O}'s desired pose composed with
//! the grasp, from the scenario's start posture), and at every sample the report records the joint
//! margins to the limits, the cylinder stroke margins, the shoulder-to-wrist distance against the
//! full reach, the smallest singular value of the 6 × 7 Jacobian (angular rows × 1 m), and the
//! static actuator demand while the object is held, for two load shares: each arm carrying half of
//! the net wrench at {O}, and the minimum-contact-force share of eq. (26) (W = I).

use crate::ScenarioError;
use crate::setup::Setup;
use crate::trajectory::Path;
use dualarm_model::ik::{IkSettings, solve};
use dualarm_model::internal_force::{Weight, grasp_wrenches, optimal_internal_wrench};
use dualarm_model::machine::ArmSetup;
use dualarm_model::{DOF, JointVector, Pose, RigidBody, Wrench};
use nalgebra::Vector3;

/// An IK error (m, rad) below which a sample counts as reached: the solver stops at 1e-12, and on
/// a few samples stagnates between 1e-12 and 1e-10.
const REACHED: f64 = 1e-9;

/// One arm's figures along the path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArmReport {
    /// Joint angles at each sample (rad).
    pub joint_angles: Vec<[f64; DOF]>,
    /// Smallest singular value of the Jacobian with its angular rows × 1 m, at each sample (m).
    pub min_singular_value: Vec<f64>,
    /// Shoulder-to-wrist distance over the full reach, at each sample.
    pub reach_ratio: Vec<f64>,
    /// Smallest distance of each joint to its nearer limit over the path (rad).
    pub joint_margin: [f64; DOF],
    /// Smallest distance of each actuator to its nearer end stop over the path, as a fraction of
    /// its stroke (or angular range).
    pub stroke_margin: [f64; DOF],
    /// Peak static demand of each actuator (N for cylinders, N·m for rotary actuators) with each
    /// arm carrying half the net wrench.
    pub demand_half_share: [f64; DOF],
    /// Peak static demand with the minimum-contact-force share of eq. (26).
    pub demand_min_contact: [f64; DOF],
    /// Smallest ratio of available force (in the direction needed) to demand, over both shares.
    pub capacity_ratio: [f64; DOF],
    /// Size and oil-column frequency of each actuator.
    pub actuators: [ActuatorSummary; DOF],
}

/// What an actuator is: its size, its valve and the frequency of its oil column.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorSummary {
    /// True for a cylinder, false for a vane rotary actuator.
    pub cylinder: bool,
    /// Bore (m) of a cylinder, or displacement (m³/rad) of a rotary actuator.
    pub size: f64,
    /// Rod diameter (m) of a cylinder; 0 for a rotary actuator.
    pub rod_diameter: f64,
    /// Stroke (m) or angular range (rad).
    pub stroke: f64,
    /// Valve size: nominal flow of its P→A edge at 70 bar (L/min).
    pub valve_flow_lpm: f64,
    /// Oil-column natural frequency at the start pose (Hz): √(k_h / m) with the joint's own inertia
    /// (the arm with half the object welded to the flange, the other joints locked), k_h the
    /// locked chambers' stiffness reflected to the joint through the exact lever arm.
    pub natural_frequency_hz: f64,
}

/// The design check of both arms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DesignReport {
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Arm 1 (left, {T1}).
    pub left: ArmReport,
    /// Arm 2 (right, {T2}).
    pub right: ArmReport,
    /// Largest torque of the grasp wrenches of the minimum-contact share (N·m): ≈ 0 when the
    /// wrists carry pure forces.
    pub min_contact_grasp_moment: f64,
    /// The two arms' closest approach along the path (the links' capsules of `arm.link_radii`).
    pub clearance: PathClearance,
}

/// The clearances along the path (signed distances, m: negative while shapes overlap).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathClearance {
    /// The smallest distance between a link of arm 1 and one of arm 2.
    pub arms: f64,
    /// Those links (1-based: arm 1's, arm 2's).
    pub links: (usize, usize),
    /// When (s).
    pub time: f64,
    /// The smallest distance between an arm's links (the last left out) and the object.
    pub object: f64,
    /// The smallest distance between an arm's links and the supports (infinite without).
    pub supports: f64,
}

/// Force an actuator can deliver in the direction of `demand` at supply pressure.
fn capacity(setup: &ArmSetup, joint: usize, demand: f64) -> f64 {
    let a = &setup.actuators[joint].model;
    let (ps, pr) = (a.supply.supply_pressure, a.supply.return_pressure);
    let c = &a.chambers;
    if demand >= 0.0 {
        c.area_a * ps - c.area_b * pr
    } else {
        c.area_b * ps - c.area_a * pr
    }
}

/// Actuator force (or torque) and stroke position for joint torque `tau` at `q`.
fn actuator_demand(setup: &ArmSetup, q: &JointVector, tau: &JointVector, j: usize) -> (f64, f64) {
    let (x, _, lever) = setup.stroke(j, q[j], 0.0);
    (tau[j] / lever, x)
}

/// Size and oil-column frequency of every actuator at `q`, with `payload` welded to the flange.
fn summaries(setup: &ArmSetup, q: &JointVector, payload: &RigidBody) -> [ActuatorSummary; DOF] {
    let m = &setup.model;
    let jf = m.jacobian_flange(q);
    let inertia = m.mass_matrix(q, true) + jf.transpose() * payload.mass_matrix() * jf;
    std::array::from_fn(|j| {
        let a = &setup.actuators[j].model;
        let c = &a.chambers;
        let (x, _, lever) = setup.stroke(j, q[j], 0.0);
        // Any pressure above cavitation: there the stiffness does not depend on it.
        let p = a.supply.supply_pressure;
        let k = c.hydraulic_stiffness(p, p, x) * lever * lever;
        let cylinder = matches!(
            setup.actuators[j].drive,
            dualarm_model::machine::Drive::Cylinder { .. }
        );
        let bore = |area: f64| (4.0 * area / std::f64::consts::PI).sqrt();
        ActuatorSummary {
            cylinder,
            size: if cylinder { bore(c.area_a) } else { c.area_a },
            rod_diameter: if cylinder {
                bore(c.area_a - c.area_b)
            } else {
                0.0
            },
            stroke: c.stroke,
            valve_flow_lpm: a.valve.flow.p1 * 70e5_f64.sqrt() * 60_000.0,
            natural_frequency_hz: (k / inertia[(j, j)]).sqrt() / (2.0 * std::f64::consts::PI),
        }
    })
}

fn track(
    setup: &ArmSetup,
    path: &Path,
    times: &[f64],
    targets: &[Pose],
    wrenches: &[[Wrench; 2]],
) -> Result<ArmReport, ScenarioError> {
    let m = &setup.model;
    let mut r = ArmReport {
        joint_margin: [f64::INFINITY; DOF],
        stroke_margin: [f64::INFINITY; DOF],
        capacity_ratio: [f64::INFINITY; DOF],
        ..Default::default()
    };
    let settings = IkSettings::default();
    let mut q = setup.posture;
    let reach = {
        let p = m.body_poses(&q);
        (p[3].translation - p[1].translation).norm() + (p[5].translation - p[3].translation).norm()
    };
    for ((target, shares), t) in targets.iter().zip(wrenches).zip(times) {
        q = match solve(m, target, &q, &setup.posture, &settings) {
            Ok(q) => q,
            // Stagnation a little above the solver's tolerance is a reached pose, not a miss.
            Err(f) if f.error < REACHED => f.q,
            Err(f) => {
                return Err(ScenarioError::new(
                    path.key(),
                    format!(
                        "at t = {t} s the path, held at the grasps, leaves the reach of the arm \
                         as `arm` describes it (IK error {:.3e})",
                        f.error
                    ),
                ));
            }
        };
        // Angular rows × 1 m: numerically the Jacobian itself, in metres throughout.
        r.min_singular_value
            .push(m.jacobian_world(&q).singular_values().min());
        let p = m.body_poses(&q);
        r.reach_ratio
            .push((p[5].translation - p[1].translation).norm() / reach);
        for (k, link) in m.links.iter().enumerate() {
            r.joint_margin[k] = r.joint_margin[k].min((q[k] - link.lower).min(link.upper - q[k]));
        }
        let jf = m.jacobian_flange(&q);
        let g = m.gravity_torques(&q, true);
        for (share, f) in shares.iter().enumerate() {
            let tau = g + jf.transpose() * f;
            for k in 0..DOF {
                let (demand, x) = actuator_demand(setup, &q, &tau, k);
                let stroke = setup.actuators[k].model.chambers.stroke;
                r.stroke_margin[k] = r.stroke_margin[k].min(x.min(stroke - x) / stroke);
                let peak = if share == 0 {
                    &mut r.demand_half_share
                } else {
                    &mut r.demand_min_contact
                };
                peak[k] = peak[k].max(demand.abs());
                r.capacity_ratio[k] =
                    r.capacity_ratio[k].min(capacity(setup, k, demand) / demand.abs());
            }
        }
        r.joint_angles.push(q.into());
    }
    Ok(r)
}

impl DesignReport {
    /// Runs the check at `samples` evenly spaced times over the scenario's duration.
    pub fn run(setup: &Setup, samples: usize) -> Result<Self, ScenarioError> {
        if samples < 2 {
            return Err(ScenarioError::new(
                "",
                "a design report needs at least 2 samples",
            ));
        }
        let s = &setup.scenario().spec;
        let [left, right] = &setup.plant().arms;
        let object = &setup.plant().object;
        let g_up = -Vector3::from(s.world.gravity);
        let (u1, u2) = (object.grasp_left.u(), object.grasp_right.u());
        let mut report = DesignReport::default();
        let mut targets = [Vec::new(), Vec::new()];
        let mut shares = [Vec::new(), Vec::new()];
        let path = setup.path();
        for k in 0..samples {
            let t = s.trajectory.duration * k as f64 / (samples - 1).max(1) as f64;
            let pose = Pose::new(path.at(t).rotation, path.at(t).position);
            // At rest the net wrench on the object is its gravity term G_O (§1.3), in {O} axes.
            let f = object
                .body
                .gravity_wrench(&(pose.rotation.inverse() * g_up));
            let half = grasp_wrenches(&u1, &u2, &f, &Wrench::zeros());
            let eta = optimal_internal_wrench(&u1, &u2, &f, &Weight::identity())
                .expect("the scenario checked eq. (26) for these grasps");
            let best = grasp_wrenches(&u1, &u2, &f, &eta);
            report.min_contact_grasp_moment = report
                .min_contact_grasp_moment
                .max(best.0.fixed_rows::<3>(3).norm())
                .max(best.1.fixed_rows::<3>(3).norm());
            targets[0].push(pose.compose(&object.grasp_left));
            targets[1].push(pose.compose(&object.grasp_right));
            shares[0].push([half.0, best.0]);
            shares[1].push([half.1, best.1]);
            report.times.push(t);
        }
        report.left = track(left, path, &report.times, &targets[0], &shares[0])?;
        report.right = track(right, path, &report.times, &targets[1], &shares[1])?;
        let q: Vec<[JointVector; 2]> = report
            .left
            .joint_angles
            .iter()
            .zip(&report.right.joint_angles)
            .map(|(a, b)| [JointVector::from(*a), JointVector::from(*b)])
            .collect();
        let poses: Vec<Pose> = report
            .times
            .iter()
            .map(|t| {
                let d = path.at(*t);
                Pose::new(d.rotation, d.position)
            })
            .collect();
        let ((arms, j, k, at), to_object, to_supports) =
            crate::clearance::along(&crate::clearance::shapes(setup), &q, &poses);
        report.clearance = PathClearance {
            arms,
            links: (j + 1, k + 1),
            time: report.times[at],
            object: to_object,
            supports: to_supports,
        };
        // Half the object, expressed in each flange frame (the flange coincides with {Ti}).
        let half = object.body.scaled(0.5);
        for (arm, setup, grasp) in [
            (&mut report.left, &left, &object.grasp_left),
            (&mut report.right, &right, &object.grasp_right),
        ] {
            let q0 = JointVector::from(arm.joint_angles[0]);
            let payload = half.in_frame(grasp.rotation.matrix(), &grasp.translation);
            arm.actuators = summaries(setup, &q0, &payload);
        }
        Ok(report)
    }
}
