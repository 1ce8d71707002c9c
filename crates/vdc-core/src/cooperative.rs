//! The two controllers of the dual-arm experiment, one 1 ms tick each (the seed's Fig. 5).
//!
//! - [`PcController`], the separate position control baseline: each arm tracks the desired object
//!   pose composed with its constant grasp transform by IK mode (i), with half the controller's
//!   object estimate in its last body; no object loop, no internal-force feedback.
//! - [`CmcController`], compliance motion control: the object controller gives each arm its
//!   required flange twist (eq. 17), integrated by IK mode (ii), and its required tip wrench
//!   (eq. 22); the object's pose and twist come from the arms' forward kinematics.

use crate::arm_controller::{
    ArmController, ArmControllerState, ArmEstimates, ArmTick, FlangeCommand,
};
use crate::object_controller::{
    ObjectController, ObjectControllerState, ObjectDesired, ObjectEstimate, ObjectMeasured,
    ObjectTick, object_from_flanges,
};
use dualarm_model::ArmMeasurements;
use dualarm_model::body_tree::{DOF, Jacobian};
use dualarm_model::regressor::Parameters;
use dualarm_model::spatial::{Pose, Twist, Wrench};
use nalgebra::Vector3;

/// What a dual-arm tick computed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DualTick {
    /// Each arm's tick (its valve commands among them).
    pub arms: [ArmTick; 2],
    /// The object controller's tick (CMC only; zeros for PC).
    pub object: ObjectTick,
    /// The controller's estimate of {O}: position and (w, x, y, z) quaternion.
    pub object_position: Vector3<f64>,
    /// Its orientation as a unit quaternion (w, x, y, z).
    pub object_quaternion: [f64; 4],
    /// Disagreement of the two arms' estimates of {O}: distance (m) and angle (rad).
    pub disagreement: (f64, f64),
}

impl DualTick {
    /// Both arms' valve commands.
    pub fn commands(&self) -> [[f64; DOF]; 2] {
        [self.arms[0].commands, self.arms[1].commands]
    }
}

/// Each arm's flange pose and flange-axes Jacobian at the measured angles.
fn flanges(arms: &[ArmController; 2], m: &[ArmMeasurements; 2]) -> [(Pose, Jacobian); 2] {
    [0, 1].map(|i| arms[i].model.flange_kinematics(&m[i].q))
}

fn estimate_object(
    k: &[(Pose, Jacobian); 2],
    qd: &[dualarm_model::JointVector; 2],
    grasp: &[Pose; 2],
) -> ObjectEstimate {
    let flange = [k[0].0, k[1].0];
    let twist = [0, 1].map(|i| k[i].1 * qd[i]);
    object_from_flanges(&flange, &twist, grasp)
}

fn quaternion(r: &nalgebra::Rotation3<f64>) -> [f64; 4] {
    dualarm_model::spatial::quaternion_wxyz(r)
}

/// Separate position control: two arm controllers, unchanged.
#[derive(Clone, Debug, PartialEq)]
pub struct PcController {
    /// Arm 1 (left) and arm 2 (right).
    pub arms: [ArmController; 2],
    /// {T1} and {T2} in {O}.
    pub grasp: [Pose; 2],
}

/// The PC baseline's memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcState {
    /// Each arm's state.
    pub arms: [ArmControllerState; 2],
}

impl PcController {
    /// The state at the first measurements.
    pub fn start(&self, m: &[ArmMeasurements; 2], estimates: &[ArmEstimates; 2]) -> PcState {
        PcState {
            arms: [0, 1].map(|i| self.arms[i].start(&m[i], &estimates[i])),
        }
    }

    /// One control period towards the desired object motion.
    pub fn tick(
        &self,
        state: &mut PcState,
        m: &[ArmMeasurements; 2],
        desired: &ObjectDesired,
    ) -> DualTick {
        let qd = [0, 1].map(|i| self.arms[i].joint_rates(&mut state.arms[i], &m[i]));
        let o = estimate_object(&flanges(&self.arms, m), &qd, &self.grasp);
        let target = Pose::new(desired.rotation, desired.position);
        let mut out = DualTick {
            object_position: o.position,
            object_quaternion: quaternion(&o.rotation),
            disagreement: (o.disagreement_m, o.disagreement_rad),
            ..DualTick::default()
        };
        for i in 0..2 {
            // ω_d = 0: every point of the object, the grasps among them, moves with ẋ_d.
            let command = FlangeCommand::Pose {
                pose: target.compose(&self.grasp[i]),
                twist: Twist::new(
                    desired.velocity.x,
                    desired.velocity.y,
                    desired.velocity.z,
                    0.0,
                    0.0,
                    0.0,
                ),
            };
            out.arms[i] = self.arms[i].control(
                &mut state.arms[i],
                &m[i],
                &qd[i],
                &command,
                &Wrench::zeros(),
            );
        }
        out
    }
}

/// Compliance motion control: the object controller over two arm controllers.
#[derive(Clone, Debug, PartialEq)]
pub struct CmcController {
    /// Arm 1 (left) and arm 2 (right), without the object in their last bodies.
    pub arms: [ArmController; 2],
    /// The object level.
    pub object: ObjectController,
    /// Whether the object's required velocity includes the arms' joint-level feedback c̄
    /// ([`crate::object_controller`]); false is eq. (14) literally.
    pub arm_feedback: bool,
}

/// CMC's memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CmcState {
    /// Each arm's state.
    pub arms: [ArmControllerState; 2],
    /// The object controller's state.
    pub object: ObjectControllerState,
}

impl CmcController {
    /// The state at the first measurements, with θ̂_O(0) = `object_estimate`.
    pub fn start(
        &self,
        m: &[ArmMeasurements; 2],
        estimates: &[ArmEstimates; 2],
        object_estimate: Parameters,
    ) -> CmcState {
        CmcState {
            arms: [0, 1].map(|i| self.arms[i].start(&m[i], &estimates[i])),
            object: self.object.start(object_estimate),
        }
    }

    /// One control period towards the desired object motion.
    pub fn tick(
        &self,
        state: &mut CmcState,
        m: &[ArmMeasurements; 2],
        desired: &ObjectDesired,
    ) -> DualTick {
        let qd = [0, 1].map(|i| self.arms[i].joint_rates(&mut state.arms[i], &m[i]));
        let k = flanges(&self.arms, m);
        let o = estimate_object(&k, &qd, &self.object.grasp);
        let arm_feedback = if self.arm_feedback {
            // c_i = λ J_i(q_i)(q_d,i − q_i) with the q_d this tick's q̇_r will use, moved to {O}.
            let c = [0, 1].map(|i| {
                let a = &self.arms[i];
                let flange = k[i].1 * ((state.arms[i].reference.q - m[i].q) * a.joint_gain);
                self.object.twist_to_object(i, &flange)
            });
            (c[0] + c[1]) * 0.5
        } else {
            Twist::zeros()
        };
        let measured = ObjectMeasured {
            position: o.position,
            rotation: o.rotation,
            twist: o.twist,
            wrist: [m[0].wrist, m[1].wrist],
            arm_feedback,
        };
        let object = self.object.tick(&mut state.object, &measured, desired);
        let mut out = DualTick {
            object,
            object_position: o.position,
            object_quaternion: quaternion(&o.rotation),
            disagreement: (o.disagreement_m, o.disagreement_rad),
            ..DualTick::default()
        };
        for i in 0..2 {
            out.arms[i] = self.arms[i].control(
                &mut state.arms[i],
                &m[i],
                &qd[i],
                &FlangeCommand::Twist(object.required_flange_twists[i]),
                &object.required_grasp_wrenches[i],
            );
        }
        out
    }
}
