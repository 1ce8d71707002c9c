//! The arm as a tree of rigid bodies whose joint coordinates are functions of one joint angle.
//!
//! Each body hangs from its parent through a fixed placement and a one-axis joint: a rotation about
//! the body's z axis or a translation along its x axis. The joint coordinate c is a function of one
//! arm joint angle q_k: c = q_k for a link, and for the bodies of a cylinder closed chain the
//! triangle's barrel angle ψ(q_k) and cylinder length l(q_k) (notes §1.7). The velocity recursion of
//! notes §1.6 then covers open and closed chains alike:
//! ```text
//! ^B V = ^A U_Bᵀ ^A V + s c′ q̇_k
//! ^B a = ^A U_Bᵀ ^A a + s (c′ q̈_k + c″ q̇_k²) + (^B V ×) s c′ q̇_k
//! ```
//! with s = z_τ or x_f, and a the body-frame derivative of the twist (the V̇ of §1.3).

use crate::rigid_body::RigidBody;
use crate::spatial::{Pose, Twist, skew};
use nalgebra::{Matrix6, Rotation3, SMatrix, SVector, Vector3};

/// Number of arm joints.
pub const DOF: usize = 7;

/// A 6 × 7 Jacobian: body twist per unit joint rate.
pub type Jacobian = SMatrix<f64, 6, DOF>;

/// A joint-space vector (angles, rates, torques).
pub type JointVector = SVector<f64, DOF>;

/// A joint-space matrix.
pub type JointMatrix = SMatrix<f64, DOF, DOF>;

/// The axis and kind of a body's joint to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// Rotation about the body frame's z axis (z_τ).
    RevoluteZ,
    /// Translation along the body frame's x axis (x_f).
    PrismaticX,
}

impl Axis {
    fn unit(self) -> Twist {
        match self {
            Axis::RevoluteZ => Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            Axis::PrismaticX => Twist::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }

    fn motion(self, c: f64) -> Pose {
        match self {
            Axis::RevoluteZ => Pose::new(
                Rotation3::from_axis_angle(&Vector3::z_axis(), c),
                Vector3::zeros(),
            ),
            Axis::PrismaticX => Pose::new(Rotation3::identity(), Vector3::new(c, 0.0, 0.0)),
        }
    }
}

/// The value of a joint coordinate and its first two derivatives with respect to q_k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coordinate {
    /// c(q_k).
    pub value: f64,
    /// dc/dq_k.
    pub d1: f64,
    /// d²c/dq_k².
    pub d2: f64,
}

/// The motion of every body at one state: poses, twists, velocity-product accelerations and
/// Jacobians, all in each body's own frame.
#[derive(Clone, Debug)]
pub struct TreeMotion<const N: usize> {
    /// Pose of each body in the arm's base frame.
    pub pose: [Pose; N],
    /// Body twist ^B V.
    pub twist: [Twist; N],
    /// Body-frame acceleration ^B a (with the given joint accelerations).
    pub accel: [Twist; N],
    /// Body Jacobian: ^B V = J q̇.
    pub jacobian: [Jacobian; N],
}

/// (V×) for motion vectors in [v; ω] order: [ω× v×; 0 ω×].
pub fn motion_cross(v: &Twist) -> Matrix6<f64> {
    let lin = Vector3::new(v[0], v[1], v[2]);
    let ang = Vector3::new(v[3], v[4], v[5]);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&ang));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&lin));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&ang));
    m
}

/// One body of the tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeBody {
    /// Index of the parent body; `None` for a body hanging from the base.
    pub parent: Option<usize>,
    /// Fixed pose of the joint frame in the parent body's frame.
    pub placement: Pose,
    /// The joint's axis and kind.
    pub axis: Axis,
    /// The arm joint q_k whose angle drives this body's coordinate.
    pub joint: usize,
    /// Inertial parameters in the body frame.
    pub inertia: RigidBody,
}

/// Forward pass over bodies in topological order (parents before children).
///
/// `coords[b]` is body b's joint coordinate at the current q; `qd` and `qdd` the joint rates and
/// accelerations. Gravity is not included here.
pub fn forward_pass<const N: usize>(
    bodies: &[TreeBody; N],
    coords: &[Coordinate; N],
    qd: &JointVector,
    qdd: &JointVector,
) -> TreeMotion<N> {
    let mut out = TreeMotion {
        pose: [Pose::identity(); N],
        twist: [Twist::zeros(); N],
        accel: [Twist::zeros(); N],
        jacobian: [Jacobian::zeros(); N],
    };
    for (b, body) in bodies.iter().enumerate() {
        let c = coords[b];
        let local = body.placement.compose(&body.axis.motion(c.value));
        let (pose, v_parent, a_parent, j_parent) = match body.parent {
            Some(p) => (
                out.pose[p].compose(&local),
                out.twist[p],
                out.accel[p],
                out.jacobian[p],
            ),
            None => (local, Twist::zeros(), Twist::zeros(), Jacobian::zeros()),
        };
        let ut = local.u().transpose();
        let s = body.axis.unit();
        let k = body.joint;
        let rate = c.d1 * qd[k];
        let twist = ut * v_parent + s * rate;
        let accel = ut * a_parent
            + s * (c.d1 * qdd[k] + c.d2 * qd[k] * qd[k])
            + motion_cross(&twist) * s * rate;
        let mut jac = ut * j_parent;
        let mut col = jac.column_mut(k);
        col += s * c.d1;
        out.pose[b] = pose;
        out.twist[b] = twist;
        out.accel[b] = accel;
        out.jacobian[b] = jac;
    }
    out
}

/// Generalised force `Σ_b J_bᵀ (M_b a_b + C_b(ω_b) V_b + G_b)` over the first `count` bodies of a
/// forward pass, with `g_up` (the negative of gravity) in base axes.
pub fn generalized_force<const N: usize>(
    bodies: &[TreeBody; N],
    motion: &TreeMotion<N>,
    g_up_base: &Vector3<f64>,
    count: usize,
) -> JointVector {
    let mut tau = JointVector::zeros();
    for (b, body) in bodies.iter().enumerate().take(count) {
        let g_body = motion.pose[b].rotation.inverse() * g_up_base;
        let f = body
            .inertia
            .net_wrench(&motion.twist[b], &motion.accel[b], &g_body);
        tau += motion.jacobian[b].transpose() * f;
    }
    tau
}

/// Joint-space mass matrix `Σ_b J_bᵀ M_b J_b` over the first `count` bodies.
pub fn mass_matrix<const N: usize>(
    bodies: &[TreeBody; N],
    motion: &TreeMotion<N>,
    count: usize,
) -> JointMatrix {
    let mut m = JointMatrix::zeros();
    for (b, body) in bodies.iter().enumerate().take(count) {
        let j = &motion.jacobian[b];
        m += j.transpose() * body.inertia.mass_matrix() * j;
    }
    m
}
