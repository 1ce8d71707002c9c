//! Inverse kinematics of the redundant 7-DoF arm for a flange pose.
//!
//! Newton iterations on the pose error e = [p_d − p; rotation vector of R_d Rᵀ] (world axes) with the
//! damped pseudo-inverse J^# = Jᵀ (J Jᵀ + λ² I)⁻¹ of the world Jacobian, and a null-space step
//! (I − J^# J) k (q_posture − q) that resolves the redundancy towards a posture.

use crate::arm_model::ArmModel;
use crate::body_tree::{Jacobian, JointVector};
use crate::cholesky::Cholesky;
use crate::spatial::{Pose, rotation_vector};
use nalgebra::{Matrix6, Vector6};

/// Settings of the solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// Damping λ of the pseudo-inverse (m); 0 for the exact one.
    pub damping: f64,
    /// Gain of the null-space pull towards the posture (per iteration).
    pub posture_gain: f64,
    /// Convergence threshold on |e| (m and rad).
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            damping: 1e-6,
            posture_gain: 0.2,
            tolerance: 1e-12,
            max_iterations: 200,
        }
    }
}

/// Pose error [p_d − p; rotation vector of R_d Rᵀ] of `actual` against `desired`, in world axes.
pub fn pose_error(desired: &Pose, actual: &Pose) -> Vector6<f64> {
    let dp = desired.translation - actual.translation;
    let dr = rotation_vector(&(desired.rotation * actual.rotation.inverse()));
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The regularised, weighted pseudo-inverse W⁻¹ Jᵀ (J W⁻¹ Jᵀ + μ² I)⁻¹ of a 6 × 7 Jacobian, for the
/// diagonal `w_inv` = W⁻¹ and `mu2` = μ².
pub fn regularised_pseudo_inverse(
    j: &Jacobian,
    w_inv: &JointVector,
    mu2: f64,
) -> nalgebra::SMatrix<f64, 7, 6> {
    let (core, wjt) = regularised_core(j, w_inv, mu2);
    pseudo_inverse_from(core.as_ref(), &wjt)
}

/// The factor of the core J W⁻¹ Jᵀ + μ² I (none where it is not positive definite) and W⁻¹ Jᵀ.
fn regularised_core(
    j: &Jacobian,
    w_inv: &JointVector,
    mu2: f64,
) -> (Option<Cholesky<6>>, nalgebra::SMatrix<f64, 7, 6>) {
    let wjt = weighted_transpose(j, w_inv);
    (Cholesky::new(j * wjt + Matrix6::identity() * mu2), wjt)
}

/// W⁻¹ Jᵀ for the diagonal `w_inv` = W⁻¹, row by row: the diagonal's product without its
/// 7 × 7 × 6 multiplications.
pub fn weighted_transpose(j: &Jacobian, w_inv: &JointVector) -> nalgebra::SMatrix<f64, 7, 6> {
    let mut wjt = j.transpose();
    for (mut row, w) in wjt.row_iter_mut().zip(w_inv.iter()) {
        row *= *w;
    }
    wjt
}

/// W⁻¹ Jᵀ core⁻¹ from `wjt` = W⁻¹ Jᵀ and the factor of the symmetric core (J W⁻¹ Jᵀ + μ² I);
/// zeros without a factor.
pub fn pseudo_inverse_from(
    core: Option<&Cholesky<6>>,
    wjt: &nalgebra::SMatrix<f64, 7, 6>,
) -> nalgebra::SMatrix<f64, 7, 6> {
    // W⁻¹ Jᵀ core⁻¹ = (core⁻¹ J W⁻¹)ᵀ for the symmetric core: two substitutions, no inverse.
    core.map_or_else(nalgebra::SMatrix::zeros, |c| {
        c.back(&c.forward(&wjt.transpose())).transpose()
    })
}

/// W⁻¹ Jᵀ core⁻¹ r from `wjt` = W⁻¹ Jᵀ and the factor of the symmetric core (J W⁻¹ Jᵀ + μ² I),
/// without the matrix: two substitutions of one vector and one product, where
/// [`pseudo_inverse_from`] substitutes six columns; zeros without a factor.
pub fn pseudo_inverse_times(
    core: Option<&Cholesky<6>>,
    wjt: &nalgebra::SMatrix<f64, 7, 6>,
    r: &Vector6<f64>,
) -> JointVector {
    core.map_or_else(JointVector::zeros, |c| wjt * c.back(&c.forward(r)))
}

/// [`regularised_pseudo_inverse`]`(j, w_inv, mu2) r`, as [`pseudo_inverse_times`] forms it.
pub fn regularised_pseudo_inverse_times(
    j: &Jacobian,
    w_inv: &JointVector,
    mu2: f64,
    r: &Vector6<f64>,
) -> JointVector {
    let (core, wjt) = regularised_core(j, w_inv, mu2);
    pseudo_inverse_times(core.as_ref(), &wjt, r)
}

/// The damped pseudo-inverse Jᵀ (J Jᵀ + λ² I)⁻¹ of a 6 × 7 Jacobian.
pub fn damped_pseudo_inverse(j: &Jacobian, damping: f64) -> nalgebra::SMatrix<f64, 7, 6> {
    regularised_pseudo_inverse(j, &JointVector::repeat(1.0), damping * damping)
}

/// The IK did not converge.
#[derive(Clone, Debug, PartialEq)]
pub struct IkFailure {
    /// The last iterate.
    pub q: JointVector,
    /// Its error norm.
    pub error: f64,
}

/// Joint angles that put the flange at `target`, starting from `seed`, pulled towards `posture`.
pub fn solve(
    model: &ArmModel,
    target: &Pose,
    seed: &JointVector,
    posture: &JointVector,
    settings: &IkSettings,
) -> Result<JointVector, IkFailure> {
    let mut q = *seed;
    let mut error = f64::INFINITY;
    for _ in 0..settings.max_iterations {
        let e = pose_error(target, &model.flange_pose(&q));
        error = e.norm();
        if error < settings.tolerance {
            return Ok(q);
        }
        let j = model.jacobian_world(&q);
        let jp = damped_pseudo_inverse(&j, settings.damping);
        let null = nalgebra::SMatrix::<f64, 7, 7>::identity() - jp * j;
        q += jp * e + null * (settings.posture_gain * (posture - q));
    }
    Err(IkFailure { q, error })
}
