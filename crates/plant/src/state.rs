//! The plant's state: both arms (joints and actuators) and the object, and its flat layout.

use crate::error::PlantError;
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

/// Where actuator `j`'s state sits within an arm's layout (q, q̇, then each actuator's state):
/// add `i * ARM_LEN` for arm i of the plant's state vector.
pub(crate) fn actuator_block(j: usize) -> std::ops::Range<usize> {
    let k = 2 * DOF + j * ActuatorState::LEN;
    k..k + ActuatorState::LEN
}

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
    /// Checks that every number is finite, naming the first field (`q`, `qd`, `actuators`) that
    /// is not.
    pub fn check(&self) -> Result<(), PlantError> {
        require(all_finite(self.q.iter()), "q", "finite")?;
        require(all_finite(self.qd.iter()), "qd", "finite")?;
        require(
            self.actuators
                .iter()
                .all(|x| all_finite(x.to_array().iter())),
            "actuators",
            "finite",
        )
    }

    /// Writes the arm's layout (q, q̇, then each actuator's state) into `out` (`ARM_LEN` long).
    pub fn write(&self, out: &mut [f64]) {
        out[..DOF].copy_from_slice(self.q.as_slice());
        out[DOF..2 * DOF].copy_from_slice(self.qd.as_slice());
        for (j, a) in self.actuators.iter().enumerate() {
            out[actuator_block(j)].copy_from_slice(&a.to_array());
        }
    }

    /// Reads the layout of [`ArmState::write`].
    pub fn read(v: &[f64]) -> Self {
        ArmState {
            q: JointVector::from_column_slice(&v[..DOF]),
            qd: JointVector::from_column_slice(&v[DOF..2 * DOF]),
            actuators: std::array::from_fn(|j| {
                let mut a = [0.0; ActuatorState::LEN];
                a.copy_from_slice(&v[actuator_block(j)]);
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

/// The raw numbers of a state as a caller writes them (Python, a file): per arm the joint angles,
/// rates and actuator states; the object's position, quaternion (w, x, y, z) at any non-zero
/// scale, and twist in {O} axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawState {
    /// Joint angles (rad), arm 1 then arm 2.
    pub q: [[f64; DOF]; 2],
    /// Joint rates (rad/s).
    pub qd: [[f64; DOF]; 2],
    /// Each actuator's state in the layout of `ActuatorState::to_array`.
    pub actuators: [[[f64; ActuatorState::LEN]; DOF]; 2],
    /// Position of {O} (m).
    pub object_position: [f64; 3],
    /// Orientation of {O}, (w, x, y, z), any non-zero scale.
    pub object_quaternion: [f64; 4],
    /// Twist of {O} in {O} axes, [v; ω].
    pub object_twist: [f64; 6],
}

fn all_finite<'a>(mut v: impl Iterator<Item = &'a f64>) -> bool {
    v.all(|x| x.is_finite())
}

fn require(ok: bool, field: &'static str, requirement: &'static str) -> Result<(), PlantError> {
    if ok {
        Ok(())
    } else {
        Err(PlantError::InvalidInput { field, requirement })
    }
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
    /// The state `raw` describes, its quaternion normalised; an error names the first field that
    /// is not finite (or a zero quaternion).
    pub fn from_raw(raw: &RawState) -> Result<Self, PlantError> {
        require(all_finite(raw.q.as_flattened().iter()), "q", "finite")?;
        require(all_finite(raw.qd.as_flattened().iter()), "qd", "finite")?;
        require(
            all_finite(raw.actuators.as_flattened().as_flattened().iter()),
            "actuators",
            "finite",
        )?;
        require(
            all_finite(raw.object_position.iter()),
            "object_position",
            "finite",
        )?;
        require(
            all_finite(raw.object_twist.iter()),
            "object_twist",
            "finite",
        )?;
        let w = raw.object_quaternion;
        // Scaled by its largest component, so that a tiny or huge quaternion normalises finitely.
        let largest = w.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        require(
            all_finite(w.iter()) && largest > 0.0,
            "object_quaternion",
            "finite and not zero",
        )?;
        let arm = |i: usize| ArmState {
            q: JointVector::from(raw.q[i]),
            qd: JointVector::from(raw.qd[i]),
            actuators: raw.actuators[i].map(|a| ActuatorState::from_array(&a)),
        };
        Ok(PlantState {
            arms: [arm(0), arm(1)],
            object: ObjectState {
                position: Vector3::from(raw.object_position),
                orientation: UnitQuaternion::from_quaternion(
                    nalgebra::Quaternion::new(w[0], w[1], w[2], w[3]) / largest,
                ),
                twist: Twist::from(raw.object_twist),
            },
        })
    }

    /// Checks that every number of the state is finite, naming the first field that is not.
    pub fn check(&self) -> Result<(), PlantError> {
        for a in &self.arms {
            a.check()?;
        }
        let o = &self.object;
        require(all_finite(o.position.iter()), "object_position", "finite")?;
        require(
            all_finite(o.orientation.coords.iter()),
            "object_quaternion",
            "finite",
        )?;
        require(all_finite(o.twist.iter()), "object_twist", "finite")
    }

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
