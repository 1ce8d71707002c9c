//! Spatial algebra: twists, wrenches and the force/velocity transformation U (docs/theory.md §1.1–§1.2).
//!
//! A twist ^A V = [v; ω] is the linear velocity of {A}'s origin and the angular velocity, both in
//! {A} axes; a wrench ^A F = [f; m] is the force and the moment about {A}'s origin, in {A} axes.
//! For frames A and B on one rigid body, with ^A R_B rotating B-components into A and ^A r_AB the
//! vector from A's origin to B's in A:
//! ```text
//! ^A U_B = [ R        0 ]      ^A F = ^A U_B ^B F   (the same wrench, moved from B to A)
//!          [ (r×) R   R ]      ^B V = ^A U_Bᵀ ^A V  (the same rigid motion, seen at B)
//! ```

use nalgebra::{Matrix3, Matrix6, Rotation3, UnitQuaternion, Vector3, Vector6};

/// A twist [v; ω] (m/s, rad/s).
pub type Twist = Vector6<f64>;
/// A wrench [f; m] (N, N·m).
pub type Wrench = Vector6<f64>;

/// The skew-symmetric matrix (r×) with (r×) a = r × a.
pub fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// A rigid transform: the pose of a frame {B} in a frame {A}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// ^A R_B: rotates B-components into A.
    pub rotation: Rotation3<f64>,
    /// ^A r_AB: B's origin in A.
    pub translation: Vector3<f64>,
}

impl Pose {
    /// The identity pose.
    pub fn identity() -> Self {
        Self {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pose from a rotation and a translation.
    pub fn new(rotation: Rotation3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// ^A T_C = ^A T_B · ^B T_C.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// ^B T_A from ^A T_B.
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.inverse();
        Pose {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// A point given in B, expressed in A.
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// The 4×4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut m = nalgebra::Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(self.rotation.matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// The mirror image S T S in the plane x = 0 (S = diag(−1, 1, 1)): p' = S p, R' = S R S, so
    /// the mirrored frame stays right-handed.
    pub fn mirrored(&self) -> Pose {
        let s = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
        Pose::new(
            Rotation3::from_matrix_unchecked(s * self.rotation.matrix() * s),
            s * self.translation,
        )
    }

    /// ^A U_B of this pose (§1.2).
    pub fn u(&self) -> Matrix6<f64> {
        u_matrix(self.rotation.matrix(), &self.translation)
    }
}

/// ^A U_B = [R 0; (r×)R R] from ^A R_B and ^A r_AB (§1.2).
pub fn u_matrix(rotation: &Matrix3<f64>, r: &Vector3<f64>) -> Matrix6<f64> {
    let mut u = Matrix6::zeros();
    u.fixed_view_mut::<3, 3>(0, 0).copy_from(rotation);
    u.fixed_view_mut::<3, 3>(3, 3).copy_from(rotation);
    u.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(skew(r) * rotation));
    u
}

/// Quaternion (w, x, y, z) of a rotation, with w ≥ 0.
pub fn quaternion_wxyz(rotation: &Rotation3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(rotation);
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

/// The rotation of a unit quaternion given as (w, x, y, z) (normalised here).
pub fn rotation_from_wxyz(q: [f64; 4]) -> Rotation3<f64> {
    let uq = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
    uq.to_rotation_matrix()
}

/// Rotation vector (angle × axis) of a rotation, from its quaternion: 2 atan2(|v|, w) v/|v|.
///
/// Accurate at small angles, where an arccos of the trace loses half the digits.
pub fn rotation_vector(rotation: &Rotation3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(rotation);
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// Splits a six-vector into its linear and angular halves.
pub fn split(v: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        v.fixed_rows::<3>(0).into_owned(),
        v.fixed_rows::<3>(3).into_owned(),
    )
}

/// Joins linear and angular halves into a six-vector.
pub fn join(linear: &Vector3<f64>, angular: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
    )
}
