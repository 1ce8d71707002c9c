//! The initial state: at rest, holding the object at the start of its path.
//!
//! Joint angles from inverse kinematics of each flange at {O}'s start pose composed with its grasp,
//! from the scenario's start posture; the grasp wrenches are the minimum-contact-force share of
//! eq. (26) (W = I) of the object's weight; each actuator delivers the static torque
//! τ_i = G_i(q_i) + J_iᵀ F_i, with the chamber against the load at the scenario's fraction of the
//! supply pressure and the other in equilibrium; spools centred, friction relaxed.

use crate::model::PlantModel;
use crate::state::{ArmState, ObjectState, PlantState};
use dualarm_hydraulics::ActuatorState;
use dualarm_model::ik::{IkFailure, IkSettings, solve};
use dualarm_model::internal_force::{Weight, grasp_wrenches, optimal_internal_wrench};
use dualarm_model::{DOF, Pose, Twist, Wrench};
use nalgebra::UnitQuaternion;

/// The start pose could not be reached by an arm.
#[derive(Clone, Debug, PartialEq)]
pub struct Unreachable {
    /// 0 for the left arm, 1 for the right.
    pub arm: usize,
    /// The solver's last iterate and error.
    pub failure: IkFailure,
}

impl PlantModel {
    /// The state at rest holding the object with {O} at `object_pose`.
    pub fn rest_state(&self, object_pose: &Pose) -> Result<PlantState, Unreachable> {
        self.rest_state_holding(object_pose, 1.0, 0.0)
    }

    /// [`PlantModel::rest_state`] with the arms carrying the share `carried` of the object's
    /// weight (0 for an object resting on a support, which carries the rest) and squeezing it
    /// by `squeeze` (N): an internal force along the line from {T1} to {T2}, each arm pushing
    /// towards the other.
    pub fn rest_state_holding(
        &self,
        object_pose: &Pose,
        carried: f64,
        squeeze: f64,
    ) -> Result<PlantState, Unreachable> {
        let g_up_o = object_pose.rotation.inverse() * (-self.gravity());
        let weight = self.object.body.gravity_wrench(&g_up_o) * carried;
        let (u1, u2) = (self.object.grasp_left.u(), self.object.grasp_right.u());
        let eta = optimal_internal_wrench(&u1, &u2, &weight, &Weight::identity())
            .expect("the scenario checked eq. (26) for these grasps");
        let (f1, f2) = grasp_wrenches(&u1, &u2, &weight, &eta);
        let (f1, f2) = if squeeze == 0.0 {
            (f1, f2)
        } else {
            let (t1, t2) = (&self.object.grasp_left, &self.object.grasp_right);
            let line = (t2.translation - t1.translation).normalize() * squeeze;
            let push = |t: &Pose, f: nalgebra::Vector3<f64>| {
                let f = t.rotation.inverse() * f;
                Wrench::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
            };
            (f1 + push(t1, line), f2 + push(t2, -line))
        };
        let mut arms = [None, None];
        for (i, (arm, f)) in self.arms.iter().zip([f1, f2]).enumerate() {
            let target = object_pose.compose(self.object.grasp(i));
            let q = solve(
                &arm.model,
                &target,
                &arm.posture,
                &arm.posture,
                &IkSettings::default(),
            )
            .map_err(|failure| Unreachable { arm: i, failure })?;
            let tau =
                arm.model.gravity_torques(&q, true) + arm.model.jacobian_flange(&q).transpose() * f;
            let actuators: [ActuatorState; DOF] = std::array::from_fn(|j| {
                let a = &arm.actuators[j].model;
                let (_, _, lever) = arm.stroke(j, q[j], 0.0);
                a.rest_state(
                    tau[j] / lever,
                    self.settings.low_side_fraction * a.supply.supply_pressure,
                )
            });
            arms[i] = Some(ArmState {
                q,
                qd: Default::default(),
                actuators,
            });
        }
        Ok(PlantState {
            arms: arms.map(|a| a.expect("both arms solved")),
            object: ObjectState {
                position: object_pose.translation,
                orientation: UnitQuaternion::from_rotation_matrix(&object_pose.rotation),
                twist: Twist::zeros(),
            },
        })
    }
}
