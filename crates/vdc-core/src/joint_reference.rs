//! Desired joint motion for the redundant 7-DoF arm (the paper's Fig. 5, step 2).
//!
//! Two modes:
//! - (i) closed-loop IK on a desired flange pose trajectory: q̇_d = J^#(q_d) (V_d + λ e(X_d, X(q_d)))
//!   plus a null-space pull towards a posture; the pose feedback keeps the integrated angles on the
//!   task (no drift). Used by a single arm and by the PC baseline.
//! - (ii) integration of a required flange twist: q̇_d = J^#(q_d) V_r,flange from q_d(0) = q(0). Used
//!   by the object controller, where departing from the nominal pose is how the compliance acts.
//!
//! J^# = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + μ² I)⁻¹ is a weighted pseudo-inverse, damped only near singularity:
//! μ² = μ_max² (1 − (σ_min/σ_0)²) when the smallest singular value σ_min falls below σ_0.
//! Joint-level required rates follow as q̇_r = q̇_d + λ_q (q_d − q).

use dualarm_model::arm_model::ArmModel;
use dualarm_model::body_tree::{Jacobian, JointVector};
use dualarm_model::cholesky::Cholesky;
use dualarm_model::ik::{
    pose_error, pseudo_inverse_times, regularised_pseudo_inverse_times, weighted_transpose,
};
use dualarm_model::spatial::{Pose, Twist};

/// Settings of the redundancy resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RedundancySettings {
    /// Joint weights W (diagonal): larger moves a joint less.
    pub weights: JointVector,
    /// Singular value σ_0 below which damping starts (m).
    pub damping_threshold: f64,
    /// Largest damping μ_max (m).
    pub damping_max: f64,
    /// Gain of the null-space pull towards the posture (1/s).
    pub posture_gain: f64,
    /// Pose feedback gain λ of mode (i) (1/s).
    pub pose_gain: f64,
}

/// J^# r for the weighted, damped pseudo-inverse J^#, without forming J^#.
pub fn weighted_pseudo_inverse_times(
    j: &Jacobian,
    s: &RedundancySettings,
    r: &Twist,
) -> JointVector {
    let threshold2 = s.damping_threshold.powi(2);
    let w_inv = s.weights.map(|w| 1.0 / w);
    let wjt = weighted_transpose(j, &w_inv);
    // The undamped core J W⁻¹ Jᵀ ≼ max(W⁻¹) J Jᵀ, so σ_min² = λ_min(J Jᵀ) is at least
    // λ_min(J W⁻¹ Jᵀ) / max(W⁻¹) ≥ 1 / (tr((J W⁻¹ Jᵀ)⁻¹) max(W⁻¹)): where that clears σ_0², the
    // factor the solve needs has shown σ_min ≥ σ_0 (μ = 0): one product and one factor in all.
    // The bound is within a factor 6 of λ_min, so it clears whenever σ_min ≥ √6 σ_0 (with
    // W = I; on `paper` σ_min is near 0.4 against σ_0 = 0.05).
    if let Some(c) = Cholesky::new(j * wjt)
        && c.inverse_trace() * w_inv.max() * threshold2 <= 1.0
    {
        return pseudo_inverse_times(Some(&c), &wjt, r);
    }
    // Otherwise the exact test: σ_min ≥ σ_0 exactly when J Jᵀ − σ_0² I is positive
    // semi-definite, a 6 × 6 Cholesky, and the SVD (a third of a tick) only below.
    let clear =
        Cholesky::new(j * j.transpose() - nalgebra::Matrix6::identity() * threshold2).is_some();
    let mu2 = if clear {
        0.0
    } else {
        let sigma = j.singular_values().min();
        s.damping_max.powi(2) * (1.0 - (sigma / s.damping_threshold).powi(2)).max(0.0)
    };
    regularised_pseudo_inverse_times(j, &w_inv, mu2, r)
}

/// The desired joint motion and its task residual.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointReference {
    /// Desired angles q_d (rad).
    pub q: JointVector,
    /// Desired rates q̇_d (rad/s).
    pub qd: JointVector,
    /// ‖J(q_d) q̇_d − V‖: how much of the commanded flange twist the joints do not realise.
    pub residual: f64,
}

impl JointReference {
    /// Starts at the measured angles, at rest.
    pub fn at(q: &JointVector) -> Self {
        Self {
            q: *q,
            qd: JointVector::zeros(),
            residual: 0.0,
        }
    }

    /// Mode (i): one step `dt` of closed-loop IK towards the flange pose `desired` moving with
    /// `twist` (world axes, [v; ω] of the flange origin).
    pub fn track_pose(
        &mut self,
        model: &ArmModel,
        desired: &Pose,
        twist: &Twist,
        posture: &JointVector,
        s: &RedundancySettings,
        dt: f64,
    ) {
        let (pose, jacobian) = model.flange_kinematics(&self.q);
        let v = twist + pose_error(desired, &pose) * s.pose_gain;
        self.integrate(&ArmModel::to_world(&pose, &jacobian), &v, posture, s, dt);
    }

    /// Mode (ii): one step `dt` integrating the required flange twist `twist` (flange axes).
    pub fn follow_twist(
        &mut self,
        model: &ArmModel,
        twist: &Twist,
        posture: &JointVector,
        s: &RedundancySettings,
        dt: f64,
    ) {
        self.integrate(&model.flange_kinematics(&self.q).1, twist, posture, s, dt);
    }

    fn integrate(
        &mut self,
        j: &Jacobian,
        v: &Twist,
        posture: &JointVector,
        s: &RedundancySettings,
        dt: f64,
    ) {
        // J^# v + (I − J^# J) p without forming the projector: J^# (v − J p) + p.
        let pull = (posture - self.q) * s.posture_gain;
        self.qd = weighted_pseudo_inverse_times(j, s, &(v - j * pull)) + pull;
        self.residual = (j * self.qd - v).norm();
        self.q += self.qd * dt;
    }

    /// Joint-level required rates q̇_r = q̇_d + λ_q (q_d − q).
    pub fn required_rates(&self, q: &JointVector, gain: f64) -> JointVector {
        self.qd + (self.q - q) * gain
    }
}
