//! The virtual decomposition of one arm (docs/theory.md §1.5–§1.7): required net forces of every rigid body,
//! the backward recursion of the required forces from the tip to the base, and the required joint
//! torques and actuator forces.
//!
//! ```text
//! F*_r,b = Y_b(V_r,b, V̇_r,b, ω_b, g_b) θ̂_b + K_b (V_r,b − V_b)              (§1.5)
//! F_r,b  = F*_r,b + Σ_{c ∈ children(b)} ^b U_c F_r,c,   tip: ^7 U_flange F_tip      (§1.7)
//! τ_r,k  = Σ_{b driven by q_k} c′_b s_bᵀ F_r,b                                        (virtual power)
//! ```
//! s_b is the body's joint axis (z_τ or x_f) and c′_b the derivative of its joint coordinate in q_k:
//! 1 for a link, ψ′ for a cylinder's barrel and l′ for its rod. For a cylinder joint the sum runs
//! over the closed chain's link, barrel and rod, and the cylinder's required force is τ_r / l′: the
//! barrel and rod bodies are included exactly, as in the paper's CC1–CC3. F_tip is the wrench the
//! flange is required to apply to its environment (zero for a free arm; the object-side required
//! wrench of eq. 22 when grasping), in flange axes.

use dualarm_model::arm_model::{ArmModel, BODIES, BodyFrames};
use dualarm_model::body_tree::{Axis, DOF, JointVector, wrench_to_parent};
use dualarm_model::regressor::{Parameters, regressor_products};
use dualarm_model::spatial::{Twist, Wrench};
use nalgebra::{Vector3, Vector6};

/// Eq. (21) for every body: F*_r,b = Y_b θ̂_b + K_b (V_r,b − V_b), with ω_b from the measured
/// `twist` V_b, g_b from the body's pose in `frames` and K_b diagonal (`gains`, its diagonal),
/// written into `net`; each body's adaptation signal s_b = Y_bᵀ (V_r − V) is written into
/// `signals`.
#[allow(clippy::too_many_arguments)]
pub fn required_net_forces(
    model: &ArmModel,
    frames: &BodyFrames,
    twist: &[Twist; BODIES],
    required: &[Twist; BODIES],
    required_rate: &[Twist; BODIES],
    estimates: &[Parameters; BODIES],
    gains: &[Vector6<f64>; BODIES],
    net: &mut [Wrench; BODIES],
    signals: &mut [Parameters; BODIES],
) {
    let g_up_base = -(model.base.rotation.inverse() * model.gravity);
    // Two bodies at a time share the regressor's vector instructions; 13 leave one alone.
    let inputs = Eq21 {
        g_up_base,
        frames,
        twist,
        required,
        required_rate,
        estimates,
        gains,
    };
    for b in (0..BODIES - 1).step_by(2) {
        inputs.side_by_side([b, b + 1], net, signals);
    }
    inputs.side_by_side([BODIES - 1], net, signals);
}

/// The inputs of [`required_net_forces`].
struct Eq21<'a> {
    g_up_base: Vector3<f64>,
    frames: &'a BodyFrames,
    twist: &'a [Twist; BODIES],
    required: &'a [Twist; BODIES],
    required_rate: &'a [Twist; BODIES],
    estimates: &'a [Parameters; BODIES],
    gains: &'a [Vector6<f64>; BODIES],
}

impl Eq21<'_> {
    /// Eq. (21) of the bodies `b` side by side, each body's numbers its own computation's bit
    /// for bit.
    #[inline(always)]
    fn side_by_side<const L: usize>(
        &self,
        b: [usize; L],
        net: &mut [Wrench; BODIES],
        signals: &mut [Parameters; BODIES],
    ) {
        let omega = b.map(|b| {
            let v = &self.twist[b];
            Vector3::new(v[3], v[4], v[5])
        });
        let g = b.map(|b| self.frames.pose[b].rotation.inverse() * self.g_up_base);
        let e = b.map(|b| self.required[b] - self.twist[b]);
        let products = regressor_products(
            b.map(|b| &self.required[b]),
            b.map(|b| &self.required_rate[b]),
            omega.each_ref(),
            g.each_ref(),
            b.map(|b| &self.estimates[b]),
            e.each_ref(),
        );
        for (l, (model_part, s)) in products.into_iter().enumerate() {
            net[b[l]] = model_part + self.gains[b[l]].component_mul(&e[l]);
            signals[b[l]] = s;
        }
    }
}

/// The backward recursion of §1.7 for required net forces `net` at the bodies' `frames` (their
/// poses in their parents and the triangles) and the required tip wrench `tip`, and its result:
/// the required joint torques. The forces each joint transmits are its working storage.
pub fn backward_recursion(
    model: &ArmModel,
    frames: &BodyFrames,
    net: &[Wrench; BODIES],
    tip: &Wrench,
) -> JointVector {
    let bodies = model.bodies();
    let mut transmitted = *net;
    transmitted[DOF - 1] += wrench_to_parent(&model.flange, tip);
    for b in (0..BODIES).rev() {
        if let Some(p) = bodies[b].parent {
            let f = wrench_to_parent(&frames.local[b], &transmitted[b]);
            transmitted[p] += f;
        }
    }
    let mut joint_torques = JointVector::zeros();
    for (b, body) in bodies.iter().enumerate() {
        let rate = if b < DOF {
            1.0
        } else {
            let t = &frames.triangles[(b - DOF) / 2];
            if (b - DOF).is_multiple_of(2) {
                t.angle.d1
            } else {
                t.length.d1
            }
        };
        let along = match body.axis {
            Axis::RevoluteZ => transmitted[b][5],
            Axis::PrismaticX => transmitted[b][0],
        };
        joint_torques[body.joint] += rate * along;
    }
    joint_torques
}
