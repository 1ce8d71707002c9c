//! The equations of motion of the rigid closed chain with its hydraulics (notes §7).
//!
//! ```text
//! arm i:   M_i q̈_i + h_i = τ_i − J_iᵀ F_i           τ_i from the actuators (f · dx/dq, vane torque)
//! object:  M_O V̇ + C_O(ω) V + G_O = U_1 F_1 + U_2 F_2
//! weld i:  J_i q̈_i + J̇_i q̇_i = U_iᵀ V̇ + b_i,       b_i = −2ζω ė_i − ω² e_i (Baumgarte)
//! ```
//! Eliminating q̈ and V̇ gives the 12 × 12 symmetric positive-definite system for F = [F_1; F_2]:
//! `(diag(Λ_1⁻¹, Λ_2⁻¹) + Uᵀ M_O⁻¹ U) F = [J_i M_i⁻¹(τ_i − h_i) + J̇_i q̇_i]_i + Uᵀ M_O⁻¹(C_O V + G_O) − b`,
//! with Λ_i⁻¹ = J_i M_i⁻¹ J_iᵀ. F_i is the wrench arm i applies to the object at {Ti}, in {Ti} axes:
//! what the wrist sensor measures. The multipliers are unique while both Jacobians have full rank.
//! With a compliant grasp there is no closure: F_i = K e_i + D ė_i from the wrist springs.

use crate::model::{Grasp, PlantModel};
use crate::state::{ARM_LEN, PlantState, StateVector};
use dualarm_hydraulics::{ActuatorForces, ActuatorState};
use dualarm_vdc_core::spatial::rotation_vector;
use dualarm_vdc_core::{DOF, JointVector, Pose, Twist, Wrench};
use nalgebra::{Matrix6, Quaternion, SMatrix, SVector, Vector6};

/// Valve commands of both arms, one per joint, held over a control period.
pub type Commands = [[f64; DOF]; 2];

/// Everything a derivative evaluation computes besides the state rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantOutputs {
    /// F_i: the wrench arm i applies to the object at {Ti}, in {Ti} axes (the wrist sensors).
    pub grasp_wrenches: [Wrench; 2],
    /// Joint torques the actuators produce (N·m).
    pub joint_torques: [JointVector; 2],
    /// Forces (or torques) along each actuator's stroke.
    pub actuator_forces: [[ActuatorForces; DOF]; 2],
    /// Joint accelerations (rad/s²).
    pub joint_accelerations: [JointVector; 2],
    /// Object acceleration d/dt(^O V), in {O} axes.
    pub object_acceleration: Twist,
    /// Position-level closure error e_i of flange i against {Ti}: [position; rotation vector], {Ti} axes.
    pub closure_error: [Vector6<f64>; 2],
    /// Velocity-level closure error ė_i = J_i q̇_i − U_iᵀ ^O V.
    pub closure_rate_error: [Vector6<f64>; 2],
    /// Acceleration-level closure residual J_i q̈_i + J̇_i q̇_i − U_iᵀ V̇ − b_i (round-off only).
    pub closure_acceleration_residual: [Vector6<f64>; 2],
}

/// Why the equations of motion could not be solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantError {
    /// The closure system is singular: an arm's Jacobian lost rank.
    SingularClosure,
    /// The state holds a non-finite number.
    NonFinite,
}

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PlantError::SingularClosure => "the closure is singular (an arm lost Jacobian rank)",
            PlantError::NonFinite => "the plant state became non-finite",
        })
    }
}

impl std::error::Error for PlantError {}

/// State rates and outputs at state `x` under `commands`. With `stabilise` false the Baumgarte
/// terms are left out (to measure their share in the wrenches).
pub fn derivative(
    model: &PlantModel,
    x: &StateVector,
    commands: &Commands,
    stabilise: bool,
) -> Result<(StateVector, PlantOutputs), PlantError> {
    if !x.iter().all(|v| v.is_finite()) {
        return Err(PlantError::NonFinite);
    }
    let s = PlantState::from_vector(x);
    let mut dx = StateVector::zeros();
    let obj = &model.object;
    let r_o = s.object.orientation.to_rotation_matrix();
    let pose_o = Pose::new(r_o, s.object.position);
    let v_o = s.object.twist;
    let omega = v_o.fixed_rows::<3>(3).into_owned();
    let g_up_o = r_o.inverse() * (-model.gravity());
    let m_o_inv = obj
        .body
        .mass_matrix()
        .cholesky()
        .ok_or(PlantError::SingularClosure)?
        .inverse();
    let object_bias = obj.body.coriolis_matrix(&omega) * v_o + obj.body.gravity_wrench(&g_up_o);
    let (w, z) = (
        model.settings.baumgarte_omega,
        model.settings.baumgarte_zeta,
    );

    let mut a = SMatrix::<f64, 12, 12>::zeros();
    let mut rhs = SVector::<f64, 12>::zeros();
    let mut u = [Matrix6::zeros(); 2];
    let mut minv_jt = [SMatrix::<f64, DOF, 6>::zeros(); 2];
    let mut minv_f = [JointVector::zeros(); 2];
    let mut jac = [SMatrix::<f64, 6, DOF>::zeros(); 2];
    let mut jdqd = [Twist::zeros(); 2];
    let mut b = [Vector6::zeros(); 2];
    let mut out = PlantOutputs {
        grasp_wrenches: [Wrench::zeros(); 2],
        joint_torques: [JointVector::zeros(); 2],
        actuator_forces: [[ActuatorForces::default(); DOF]; 2],
        joint_accelerations: [JointVector::zeros(); 2],
        object_acceleration: Twist::zeros(),
        closure_error: [Vector6::zeros(); 2],
        closure_rate_error: [Vector6::zeros(); 2],
        closure_acceleration_residual: [Vector6::zeros(); 2],
    };

    for (i, (arm, st)) in model.arms.iter().zip(&s.arms).enumerate() {
        let t = arm.model.terms(&st.q, &st.qd);
        let mut tau = JointVector::zeros();
        for j in 0..DOF {
            let (xs, xd, lever) = arm.stroke(j, st.q[j], st.qd[j]);
            let d = arm.actuators[j]
                .model
                .derivative(&st.actuators[j], xs, xd, commands[i][j]);
            tau[j] = d.forces.net() * lever;
            out.actuator_forces[i][j] = d.forces;
            let k = i * ARM_LEN + 2 * DOF + j * ActuatorState::LEN;
            dx.fixed_rows_mut::<{ ActuatorState::LEN }>(k)
                .copy_from_slice(&d.rates.to_array());
        }
        out.joint_torques[i] = tau;
        let grasp = obj.grasp(i);
        u[i] = grasp.u();
        let target = pose_o.compose(grasp);
        let rt = target.rotation.inverse();
        let ep = rt * (t.flange_pose.translation - target.translation);
        let er = rotation_vector(&(rt * t.flange_pose.rotation));
        let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
        let edot = t.flange_twist - u[i].transpose() * v_o;
        out.closure_error[i] = e;
        out.closure_rate_error[i] = edot;
        b[i] = if stabilise {
            -2.0 * z * w * edot - w * w * e
        } else {
            Vector6::zeros()
        };
        let chol = t.mass.cholesky().ok_or(PlantError::SingularClosure)?;
        minv_jt[i] = chol.solve(&t.jacobian.transpose());
        minv_f[i] = chol.solve(&(tau - t.bias));
        jac[i] = t.jacobian;
        jdqd[i] = t.flange_bias_acceleration;
        let lambda_inv = t.jacobian * minv_jt[i];
        a.fixed_view_mut::<6, 6>(6 * i, 6 * i)
            .copy_from(&lambda_inv);
        let r = t.jacobian * minv_f[i] + jdqd[i] + u[i].transpose() * m_o_inv * object_bias - b[i];
        rhs.fixed_rows_mut::<6>(6 * i).copy_from(&r);
        let o = i * ARM_LEN;
        dx.fixed_rows_mut::<DOF>(o).copy_from(&st.qd);
    }
    let fi = match model.grasp {
        Grasp::Rigid => {
            for i in 0..2 {
                for k in 0..2 {
                    let block = u[i].transpose() * m_o_inv * u[k];
                    let mut view = a.fixed_view_mut::<6, 6>(6 * i, 6 * k);
                    view += block;
                }
            }
            let f = a.cholesky().ok_or(PlantError::SingularClosure)?.solve(&rhs);
            [
                f.fixed_rows::<6>(0).into_owned(),
                f.fixed_rows::<6>(6).into_owned(),
            ]
        }
        Grasp::Compliant { stiffness, damping } => [0, 1].map(|i| {
            stiffness.component_mul(&out.closure_error[i])
                + damping.component_mul(&out.closure_rate_error[i])
        }),
    };
    let vdot = m_o_inv * (u[0] * fi[0] + u[1] * fi[1] - object_bias);
    for i in 0..2 {
        let qdd = minv_f[i] - minv_jt[i] * fi[i];
        out.grasp_wrenches[i] = fi[i];
        out.joint_accelerations[i] = qdd;
        out.closure_acceleration_residual[i] =
            jac[i] * qdd + jdqd[i] - u[i].transpose() * vdot - b[i];
        dx.fixed_rows_mut::<DOF>(i * ARM_LEN + DOF).copy_from(&qdd);
    }
    out.object_acceleration = vdot;
    let o = 2 * ARM_LEN;
    let lin = v_o.fixed_rows::<3>(0).into_owned();
    dx.fixed_rows_mut::<3>(o).copy_from(&(r_o * lin));
    let q = s.object.orientation.quaternion();
    let qdot = q * Quaternion::new(0.0, omega.x, omega.y, omega.z) * 0.5;
    dx.fixed_rows_mut::<4>(o + 3)
        .copy_from_slice(&[qdot.w, qdot.i, qdot.j, qdot.k]);
    dx.fixed_rows_mut::<6>(o + 7).copy_from(&vdot);
    Ok((dx, out))
}
