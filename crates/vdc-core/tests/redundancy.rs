//! The damping of the weighted pseudo-inverse: none while σ_min ≥ σ_0 (then J J^# = I), and
//! μ² = μ_max² (1 − (σ_min/σ_0)²) below, on Jacobians with chosen singular values.
#![allow(missing_docs)]

use dualarm_model::ik::regularised_pseudo_inverse;
use dualarm_model::{Jacobian, JointVector};
use dualarm_vdc_core::joint_reference::{RedundancySettings, weighted_pseudo_inverse_times};
use nalgebra::{Matrix6, SMatrix, Vector6};

/// J = U diag(σ) V₆ᵀ with orthonormal U (6 × 6) and V₆ (7 × 6) from QR of fixed matrices.
fn jacobian(sigma: &Vector6<f64>) -> Jacobian {
    let a = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
    let b = SMatrix::<f64, 7, 7>::from_fn(|i, j| ((i * 5 + j * 11) as f64 * 0.23).cos());
    let u = a.qr().q();
    let v = b.qr().q().fixed_columns::<6>(0).into_owned();
    u * Matrix6::from_diagonal(sigma) * v.transpose()
}

/// J^# column by column, as the IK applies it to one vector at a time.
fn weighted_pseudo_inverse(j: &Jacobian, s: &RedundancySettings) -> SMatrix<f64, 7, 6> {
    let mut jp = SMatrix::<f64, 7, 6>::zeros();
    for k in 0..6 {
        jp.set_column(
            k,
            &weighted_pseudo_inverse_times(j, s, &Vector6::from_fn(|i, _| f64::from(i == k))),
        );
    }
    jp
}

fn settings() -> RedundancySettings {
    RedundancySettings {
        weights: JointVector::repeat(1.0),
        damping_threshold: 0.05,
        damping_max: 0.04,
        posture_gain: 0.0,
        pose_gain: 1.0,
    }
}

#[test]
fn no_damping_above_the_threshold() {
    let j = jacobian(&Vector6::new(1.2, 0.9, 0.7, 0.4, 0.2, 0.0501));
    let jp = weighted_pseudo_inverse(&j, &settings());
    assert!((j * jp - Matrix6::identity()).norm() < 1e-10);
    // Well clear of σ_0, where the factor's trace bound proves it without the exact test, with
    // unequal weights: W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ as the matrix form gives it.
    let s = RedundancySettings {
        weights: JointVector::from_fn(|i, _| 1.0 + 0.5 * i as f64),
        ..settings()
    };
    let j = jacobian(&Vector6::new(1.2, 0.9, 0.8, 0.7, 0.6, 0.5));
    let jp = weighted_pseudo_inverse(&j, &s);
    let expect = regularised_pseudo_inverse(&j, &s.weights.map(|w| 1.0 / w), 0.0);
    assert!((jp - expect).norm() < 1e-12 * expect.norm());
    assert!((j * jp - Matrix6::identity()).norm() < 1e-10);
}

#[test]
fn damping_follows_the_law_below_the_threshold() {
    let s = settings();
    for smallest in [0.049, 0.03, 0.01, 0.0] {
        let j = jacobian(&Vector6::new(1.2, 0.9, 0.7, 0.4, 0.2, smallest));
        let jp = weighted_pseudo_inverse(&j, &s);
        let mu2 = 0.04f64.powi(2) * (1.0 - (smallest / 0.05f64).powi(2));
        let expect = regularised_pseudo_inverse(&j, &JointVector::repeat(1.0), mu2);
        assert!(
            (jp - expect).norm() < 1e-9 * expect.norm(),
            "σ_min {smallest}"
        );
        // Damped: the smallest direction is attenuated, J J^# ≠ I there.
        assert!((j * jp - Matrix6::identity()).norm() > 1e-3);
    }
}
