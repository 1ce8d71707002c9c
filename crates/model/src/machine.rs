//! The machine a controller and a plant share: each arm with the actuator of every joint, and the
//! held object with its grasp frames. Constant descriptions only; no state.

use crate::arm_model::CYLINDERS;
use crate::body_tree::Coordinate;
use crate::triangle::TriangleState;
use crate::{ArmModel, DOF, JointVector, Pose, RigidBody};
use dualarm_hydraulics::Actuator;

/// How a joint's angle maps to its actuator's stroke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// A vane actuator: θ = q + `offset` (rad).
    Rotary {
        /// Actuator angle at q = 0 (rad).
        offset: f64,
    },
    /// A cylinder through a triangle closed chain: x = l(q) − l_0.
    Cylinder {
        /// Index into `ArmModel::cylinders`.
        index: usize,
    },
}

/// The actuator of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointActuator {
    /// How the joint drives it.
    pub drive: Drive,
    /// Its hydraulic model.
    pub model: Actuator,
}

/// One arm and its actuators.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmSetup {
    /// Kinematics and dynamics.
    pub model: ArmModel,
    /// The actuator of each joint.
    pub actuators: [JointActuator; DOF],
    /// Start posture for inverse kinematics (rad).
    pub posture: JointVector,
}

impl ArmSetup {
    /// The mirror image of this arm in the plane x = 0: joint angles change sign, so the posture
    /// follows; the actuators are the same hardware.
    pub fn mirrored(&self) -> ArmSetup {
        ArmSetup {
            model: self.model.mirrored(),
            actuators: self.actuators,
            posture: -self.posture,
        }
    }

    /// Stroke (or actuator angle), its rate, and the lever dx/dq of joint `j`'s actuator, from the
    /// joint's angle and rate and the cylinder triangles' lengths at that angle.
    pub fn stroke(&self, j: usize, q: f64, qd: f64) -> (f64, f64, f64) {
        self.drive_stroke(j, q, qd, |index| {
            self.model.cylinders[index].triangle.at(q).length
        })
    }

    /// [`ArmSetup::stroke`] from the cylinders' triangles at the arm's angles (as
    /// `ArmModel::terms` returns them), so that no triangle is solved twice.
    pub fn stroke_from(
        &self,
        j: usize,
        q: f64,
        qd: f64,
        triangles: &[TriangleState; CYLINDERS],
    ) -> (f64, f64, f64) {
        self.drive_stroke(j, q, qd, |index| triangles[index].length)
    }

    fn drive_stroke(
        &self,
        j: usize,
        q: f64,
        qd: f64,
        length: impl FnOnce(usize) -> Coordinate,
    ) -> (f64, f64, f64) {
        match self.actuators[j].drive {
            Drive::Rotary { offset } => (q + offset, qd, 1.0),
            Drive::Cylinder { index } => {
                let l = length(index);
                let zero = self.model.cylinders[index].length_at_zero_stroke;
                (l.value - zero, l.d1 * qd, l.d1)
            }
        }
    }
}

/// The held object: a rigid body described in {O} (its centroid), and the grasp frames in {O}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectModel {
    /// Inertial parameters in {O}.
    pub body: RigidBody,
    /// Pose of {T1} (left grasp) in {O}.
    pub grasp_left: Pose,
    /// Pose of {T2} (right grasp) in {O}: the mirror image of {T1} in the plane x = 0.
    pub grasp_right: Pose,
}

impl ObjectModel {
    /// Pose of {Ti} in {O} for arm `i` (0 = left, 1 = right).
    pub fn grasp(&self, i: usize) -> &Pose {
        if i == 0 {
            &self.grasp_left
        } else {
            &self.grasp_right
        }
    }
}
