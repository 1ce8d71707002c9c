//! The plant's state: both arms (joints and actuators) and the object, and its flat layout.

use dualarm_hydraulics::ActuatorState;
use dualarm_model::{DOF, JointVector, Twist};
use nalgebra::{SVector, UnitQuaternion, Vector3};

/// Scalars per arm: angles, rates, and seven actuator states.
pub const ARM_LEN: usize = 2 * DOF + DOF * ActuatorState::LEN;
/// Scalars of the object: position, quaternion (w, x, y, z), twist.
pub const OBJECT_LEN: usize = 3 + 4 + 6;
/// Length of the flat state vector.
pub const STATE_LEN: usize = 2 * ARM_LEN + OBJECT_LEN;

/// The flat state vector the integrator works on.
pub type StateVector = SVector<f64, STATE_LEN>;

/// One arm's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmState {
    /// Joint angles (rad).
    pub q: JointVector,
    /// Joint rates (rad/s).
    pub qd: JointVector,
    /// Pressures, spool and friction states of each joint's actuator.
    pub actuators: [ActuatorState; DOF],
}

impl ArmState {
    /// Writes the arm's layout (q, q̇, then each actuator's state) into `out` (`ARM_LEN` long).
    pub fn write(&self, out: &mut [f64]) {
        out[..DOF].copy_from_slice(self.q.as_slice());
        out[DOF..2 * DOF].copy_from_slice(self.qd.as_slice());
        for (j, a) in self.actuators.iter().enumerate() {
            let k = 2 * DOF + j * ActuatorState::LEN;
            out[k..k + ActuatorState::LEN].copy_from_slice(&a.to_array());
        }
    }

    /// Reads the layout of [`ArmState::write`].
    pub fn read(v: &[f64]) -> Self {
        ArmState {
            q: JointVector::from_column_slice(&v[..DOF]),
            qd: JointVector::from_column_slice(&v[DOF..2 * DOF]),
            actuators: std::array::from_fn(|j| {
                let k = 2 * DOF + j * ActuatorState::LEN;
                let mut a = [0.0; ActuatorState::LEN];
                a.copy_from_slice(&v[k..k + ActuatorState::LEN]);
                ActuatorState::from_array(&a)
            }),
        }
    }
}

/// The object's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectState {
    /// Position of {O} in the world (m).
    pub position: Vector3<f64>,
    /// Orientation of {O} in the world.
    pub orientation: UnitQuaternion<f64>,
    /// Twist ^O V of {O}, in {O} axes.
    pub twist: Twist,
}

/// The whole plant state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// Arm 1 (left) and arm 2 (right).
    pub arms: [ArmState; 2],
    /// The object.
    pub object: ObjectState,
}

impl PlantState {
    /// The flat layout: per arm q, q̇ and the actuator states; then the object's position,
    /// quaternion (w, x, y, z) and twist.
    pub fn to_vector(&self) -> StateVector {
        let mut v = StateVector::zeros();
        for (i, arm) in self.arms.iter().enumerate() {
            arm.write(&mut v.as_mut_slice()[i * ARM_LEN..(i + 1) * ARM_LEN]);
        }
        let o = 2 * ARM_LEN;
        let q = self.object.orientation.quaternion();
        v.fixed_rows_mut::<3>(o).copy_from(&self.object.position);
        v.fixed_rows_mut::<4>(o + 3)
            .copy_from_slice(&[q.w, q.i, q.j, q.k]);
        v.fixed_rows_mut::<6>(o + 7).copy_from(&self.object.twist);
        v
    }

    /// The state from the flat layout; the quaternion is normalised.
    pub fn from_vector(v: &StateVector) -> Self {
        let arm = |i: usize| ArmState::read(&v.as_slice()[i * ARM_LEN..(i + 1) * ARM_LEN]);
        let o = 2 * ARM_LEN;
        let q = nalgebra::Quaternion::new(v[o + 3], v[o + 4], v[o + 5], v[o + 6]);
        PlantState {
            arms: [arm(0), arm(1)],
            object: ObjectState {
                position: v.fixed_rows::<3>(o).into_owned(),
                orientation: UnitQuaternion::from_quaternion(q),
                twist: v.fixed_rows::<6>(o + 7).into_owned(),
            },
        }
    }
}
