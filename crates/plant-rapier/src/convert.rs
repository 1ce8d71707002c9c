//! nalgebra (the project's types) to glam (rapier's public types) and back, at the crate's edge.

use dualarm_model::Pose;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Matrix, Pose as RPose, Rotation, Vector};

pub(crate) fn to_vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn from_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn to_rotation(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

pub(crate) fn from_rotation(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}

pub(crate) fn to_pose(p: &Pose) -> RPose {
    RPose::from_parts(
        to_vec(&p.translation),
        to_rotation(&UnitQuaternion::from_rotation_matrix(&p.rotation)),
    )
}

pub(crate) fn from_pose(p: &RPose) -> Pose {
    Pose::new(
        from_rotation(p.rotation).to_rotation_matrix(),
        from_vec(p.translation),
    )
}

pub(crate) fn to_matrix(m: &Matrix3<f64>) -> Matrix {
    // Both store columns first.
    let mut a = [0.0; 9];
    a.copy_from_slice(m.as_slice());
    Matrix::from_cols_array(&a)
}
