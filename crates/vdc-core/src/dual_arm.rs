//! What every dual-arm controller shares: the contract a machine's control computer runs every
//! period ([`DualArmController`]: sensor readings in, valve commands out), the tick it returns, and
//! the object's pose and twist from both arms' forward kinematics.
//!
//! The controllers: [`crate::pc`] (separate position control, the baseline) and [`crate::cmc`]
//! (compliance motion control of the held object, the paper's method).

use crate::arm_controller::{ArmController, ArmControllerState, ArmTick};
use crate::object_controller::{ObjectDesired, ObjectEstimate, ObjectTick, object_from_grasps};
use dualarm_model::arm_model::BodyFrames;
use dualarm_model::body_tree::Jacobian;
use dualarm_model::regressor::Parameters;
use dualarm_model::spatial::Pose;
use dualarm_model::{ArmMeasurements, JointVector, ValveCommands};
use nalgebra::Vector3;

/// A started dual-arm controller: its constant description and its state together, ticked once
/// per control period. Implementations allocate nothing in [`DualArmController::tick_into`], so
/// that a machine can run them at 1 kHz.
pub trait DualArmController: Send + Sync + std::fmt::Debug {
    /// One control period: both arms' readings (arm 1 first) and {O}'s desired motion in; the
    /// valve commands and what the controller computed on the way out, written into `out` (every
    /// field): a loop that keeps its tick between periods has none of its 4 kB cleared and
    /// copied per period.
    fn tick_into(&mut self, m: &[ArmMeasurements; 2], desired: &ObjectDesired, out: &mut DualTick);

    /// [`DualArmController::tick_into`] into a new tick.
    fn tick(&mut self, m: &[ArmMeasurements; 2], desired: &ObjectDesired) -> DualTick {
        let mut out = DualTick::default();
        self.tick_into(m, desired, &mut out);
        out
    }

    /// Both arms' states, and θ̂_O where the controller estimates the object: a sensor monitor
    /// ([`crate::monitor`]) holds these estimates over a period whose reading it replaced.
    fn estimates(&mut self) -> (&mut [ArmControllerState; 2], Option<&mut Parameters>);
}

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
    pub fn commands(&self) -> ValveCommands {
        [self.arms[0].commands, self.arms[1].commands]
    }
}

/// Each arm's body frames at the measured angles, written into `out`: they serve the flanges'
/// kinematics ([`flanges`]) and then the arm's own tick.
pub(crate) fn body_frames(
    arms: &[ArmController; 2],
    m: &[ArmMeasurements; 2],
    out: &mut [BodyFrames; 2],
) {
    for ((arm, m), f) in arms.iter().zip(m).zip(out) {
        arm.model.frames_into(&m.q, f);
    }
}

/// Each arm's flange pose and flange-axes Jacobian from its body `frames`.
pub(crate) fn flanges(
    arms: &[ArmController; 2],
    frames: &[BodyFrames; 2],
) -> [(Pose, Jacobian); 2] {
    [0, 1].map(|i| arms[i].model.flange_kinematics_at(&frames[i]))
}

/// The object's estimate from the flanges' kinematics `k`, the joint rates `qd` and {O} in each
/// flange frame (`object_in_flange`).
pub(crate) fn estimate_object(
    k: &[(Pose, Jacobian); 2],
    qd: &[JointVector; 2],
    object_in_flange: &[Pose; 2],
) -> ObjectEstimate {
    let flange = [k[0].0, k[1].0];
    let twist = [0, 1].map(|i| k[i].1 * qd[i]);
    object_from_grasps(&flange, &twist, object_in_flange)
}

pub(crate) fn quaternion(r: &nalgebra::Rotation3<f64>) -> [f64; 4] {
    dualarm_model::spatial::quaternion_wxyz(r)
}
