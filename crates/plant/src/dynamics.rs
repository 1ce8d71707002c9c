//! The equations of motion of the rigid closed chain with its hydraulics (docs/theory.md §7).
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

use crate::error::PlantError;
use crate::model::{Grasp, PlantModel};
use crate::state::{ARM_LEN, ArmState, PlantState, StateVector, actuator_block};
use dualarm_hydraulics::ActuatorForces;
use dualarm_model::arm_model::{
    ArmModel, ArmPair, ArmPositions, CYLINDERS, PairPositionScratch, PairVelocityScratch,
};
use dualarm_model::body_tree::force_cross;
use dualarm_model::cholesky::Cholesky;
use dualarm_model::machine::{ArmSetup, ObjectModel};
use dualarm_model::spatial::rotation_vector;
use dualarm_model::triangle::TriangleState;
use dualarm_model::{DOF, JointVector, Pose, Twist, ValveCommands, Wrench};
use nalgebra::{Matrix6, Quaternion, SMatrix, SVector, Vector6};

/// Everything a derivative evaluation computes besides the state rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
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

/// State rates and outputs at state `x` under `commands`. With `stabilise` false the Baumgarte
/// terms are left out (to measure their share in the wrenches).
pub fn derivative(
    model: &PlantModel,
    x: &StateVector,
    commands: &ValveCommands,
    stabilise: bool,
) -> Result<(StateVector, PlantOutputs), PlantError> {
    Dynamics::new(model)?.derivative(x, commands, stabilise)
}

/// The object's constant terms of the equations of motion: the grasp transforms U_i, M_O, M_O⁻¹,
/// M_O⁻¹ U_i and the object's block Uᵀ M_O⁻¹ U of the closure matrix (the object is described in
/// {O}, so none of them depends on the state). A plant keeps them from one period to the next and
/// renews them when the object changes.
#[derive(Clone, Debug)]
pub(crate) struct ObjectTerms {
    u: [Matrix6<f64>; 2],
    m_o: Matrix6<f64>,
    m_o_inv: Matrix6<f64>,
    m_o_inv_u: [Matrix6<f64>; 2],
    object_block: SMatrix<f64, 12, 12>,
}

impl ObjectTerms {
    /// The terms of `object`.
    pub(crate) fn new(object: &ObjectModel) -> Result<Self, PlantError> {
        let m_o = object.body.mass_matrix();
        let m_o_inv = m_o.cholesky().ok_or(PlantError::SingularClosure)?.inverse();
        let u = [0, 1].map(|i| object.grasp(i).u());
        let m_o_inv_u = u.map(|u| m_o_inv * u);
        let mut object_block = SMatrix::<f64, 12, 12>::zeros();
        for (i, u_i) in u.iter().enumerate() {
            for (k, m_o_inv_u_k) in m_o_inv_u.iter().enumerate() {
                object_block
                    .fixed_view_mut::<6, 6>(6 * i, 6 * k)
                    .copy_from(&u_i.tr_mul(m_o_inv_u_k));
            }
        }
        Ok(Self {
            u,
            m_o,
            m_o_inv,
            m_o_inv_u,
            object_block,
        })
    }
}

/// The equations of motion of one model, with the object's constant terms prepared for the many
/// derivative evaluations of an integration.
#[derive(Clone, Debug)]
pub struct Dynamics<'a> {
    pub(crate) model: &'a PlantModel,
    object: std::borrow::Cow<'a, ObjectTerms>,
    /// The arms, when one pass of the tree algorithms (position work and RNEA) serves both.
    pair: Option<ArmPair<'a>>,
}

impl<'a> Dynamics<'a> {
    /// Prepares the object's terms of `model` and pairs its arms.
    pub fn new(model: &'a PlantModel) -> Result<Self, PlantError> {
        Ok(Self {
            model,
            object: std::borrow::Cow::Owned(ObjectTerms::new(&model.object)?),
            pair: pair(model),
        })
    }

    /// The equations of `model` with its object's terms `object`, prepared before
    /// ([`ObjectTerms::new`] of its object).
    pub(crate) fn prepared(model: &'a PlantModel, object: &'a ObjectTerms) -> Self {
        Self {
            model,
            object: std::borrow::Cow::Borrowed(object),
            pair: pair(model),
        }
    }

    /// State rates and outputs at state `x` under `commands`; see [`derivative`].
    ///
    /// Each arm's M_i = L_i L_iᵀ is factored once and one forward substitution gives
    /// [B_i y_i] = L_i⁻¹ [J_iᵀ (τ_i − h_i)]; then Λ_i⁻¹ = B_iᵀ B_i, J_i M_i⁻¹(τ_i − h_i) = B_iᵀ y_i and
    /// q̈_i = L_i⁻ᵀ(y_i − B_i F_i), so no inverse is formed.
    pub fn derivative(
        &self,
        x: &StateVector,
        commands: &ValveCommands,
        stabilise: bool,
    ) -> Result<(StateVector, PlantOutputs), PlantError> {
        let mut eval = Evaluation::default();
        self.positions(x, &mut eval.positions)?;
        let mut dx = StateVector::zeros();
        self.rates(x, &mut eval, commands, stabilise, true, &mut dx)?;
        Ok((dx, eval.outputs))
    }

    /// The part of an evaluation at `x` that depends on the arms' angles alone, written into
    /// `work`: each arm's poses, mass matrix M_i = L_i L_iᵀ and its factor, Jacobian J_i,
    /// B_i = L_i⁻¹ J_iᵀ, and the factor of the closure matrix diag(B_iᵀ B_i) + Uᵀ M_O⁻¹ U (Λ_i⁻¹ =
    /// B_iᵀ B_i). An integrator whose stages share their angles computes it once for them.
    pub(crate) fn positions(
        &self,
        x: &StateVector,
        work: &mut PositionWork,
    ) -> Result<(), PlantError> {
        let q = [0, 1].map(|i| JointVector::from_column_slice(&x.as_slice()[i * ARM_LEN..][..DOF]));
        if !q.iter().all(|q| q.iter().all(|v| v.is_finite())) {
            return Err(PlantError::NonFinite);
        }
        let [a, b] = &mut work.arms;
        match &self.pair {
            Some(pair) => pair.positions(
                [&q[0], &q[1]],
                [&mut a.positions, &mut b.positions],
                &mut work.pair,
            ),
            None => {
                for (i, w) in [a, b].into_iter().enumerate() {
                    self.model.arms[i].model.positions(&q[i], &mut w.positions);
                }
            }
        }
        for w in &mut work.arms {
            if !w.factor.refactor(|a| a.copy_from(w.positions.mass())) {
                return Err(PlantError::SingularClosure);
            }
            w.b = w.factor.forward(&w.positions.jacobian.transpose());
        }
        if let Grasp::Rigid = self.model.grasp {
            let arms = &work.arms;
            let fill = |a: &mut SMatrix<f64, 12, 12>| {
                a.copy_from(&self.object.object_block);
                for (i, w) in arms.iter().enumerate() {
                    // The factor reads the lower triangle only.
                    for r in 0..6 {
                        for c in 0..=r {
                            a[(6 * i + r, 6 * i + c)] += w.b.column(r).dot(&w.b.column(c));
                        }
                    }
                }
            };
            if !work.closure.refactor(fill) {
                return Err(PlantError::SingularClosure);
            }
        }
        Ok(())
    }

    /// The rest of an evaluation at `x`, given the position work of its angles: the arms' rate
    /// terms and actuators, y_i = L_i⁻¹(τ_i − h_i), then J_i M_i⁻¹(τ_i − h_i) = B_iᵀ y_i, the
    /// grasp wrenches F and q̈_i = L_i⁻ᵀ(y_i − B_i F_i), so that no inverse is formed. The rates
    /// go into `dx`, every entry of it written (an integrator's stage buffers are not cleared
    /// first); on an error, some. With `diagnostics` false (an integrator's stage, whose outputs
    /// no one reads) the closure's acceleration residual in the outputs is left as it was.
    pub(crate) fn rates(
        &self,
        x: &StateVector,
        eval: &mut Evaluation,
        commands: &ValveCommands,
        stabilise: bool,
        diagnostics: bool,
        dx: &mut StateVector,
    ) -> Result<(), PlantError> {
        let Evaluation {
            positions: work,
            outputs: out,
            velocities,
        } = eval;
        if !all_finite(x) {
            return Err(PlantError::NonFinite);
        }
        let model = self.model;
        let s = PlantState::from_vector(x);
        let obj = &model.object;
        let r_o = s.object.orientation.to_rotation_matrix();
        let pose_o = Pose::new(r_o, s.object.position);
        let v_o = s.object.twist;
        let g_up_o = r_o.inverse() * (-model.gravity());
        // C_O(ω) V = V ×* M_O V, the velocity-product wrench of §1.3 without forming C_O.
        let terms = &*self.object;
        let object_bias = force_cross(&v_o, &(terms.m_o * v_o)) + obj.body.gravity_wrench(&g_up_o);
        let m_inv_bias = terms.m_o_inv * object_bias;
        let (w, z) = (
            model.settings.baumgarte_omega,
            model.settings.baumgarte_zeta,
        );
        let u = &terms.u;

        let positions = [0, 1].map(|i| &work.arms[i].positions);
        let rate_terms = match &self.pair {
            Some(pair) => pair.rate_terms(positions, [&s.arms[0].qd, &s.arms[1].qd], velocities),
            None => [0, 1].map(|i| model.arms[i].model.rate_terms(positions[i], &s.arms[i].qd)),
        };
        let mut arm_part = |i: usize| -> ArmPart {
            let (arm, st, p, t) = (&model.arms[i], &s.arms[i], &work.arms[i], &rate_terms[i]);
            let tau = actuator_torques(
                arm,
                st,
                &p.positions.triangles,
                &commands[i],
                &mut dx.as_mut_slice()[i * ARM_LEN..(i + 1) * ARM_LEN],
                &mut out.actuator_forces[i],
            );
            out.joint_torques[i] = tau;
            let target = pose_o.compose(obj.grasp(i));
            let rt = target.rotation.inverse();
            let flange = &p.positions.flange_pose;
            let ep = rt * (flange.translation - target.translation);
            let er = rotation_vector(&(rt * flange.rotation));
            let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
            let edot = t.flange_twist - u[i].tr_mul(&v_o);
            out.closure_error[i] = e;
            out.closure_rate_error[i] = edot;
            dx.fixed_rows_mut::<DOF>(i * ARM_LEN).copy_from(&st.qd);
            ArmPart {
                y: p.factor.forward(&(tau - t.bias)),
                bias_acceleration: t.flange_bias_acceleration,
                baumgarte: if stabilise {
                    -2.0 * z * w * edot - w * w * e
                } else {
                    Vector6::zeros()
                },
            }
        };
        let arms = [arm_part(0), arm_part(1)];
        let fi = match model.grasp {
            Grasp::Rigid => {
                let mut rhs = SVector::<f64, 12>::zeros();
                for (i, (p, w)) in arms.iter().zip(&work.arms).enumerate() {
                    let bty = Vector6::from_fn(|r, _| w.b.column(r).dot(&p.y));
                    let r = bty + p.bias_acceleration + u[i].tr_mul(&m_inv_bias) - p.baumgarte;
                    rhs.fixed_rows_mut::<6>(6 * i).copy_from(&r);
                }
                let a = &work.closure;
                let f = a.back(&a.forward(&rhs));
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
        let vdot = terms.m_o_inv_u[0] * fi[0] + terms.m_o_inv_u[1] * fi[1] - m_inv_bias;
        for (i, (p, w)) in arms.iter().zip(&work.arms).enumerate() {
            let y = p.y - w.b * fi[i];
            let qdd = w.factor.back(&y);
            out.grasp_wrenches[i] = fi[i];
            out.joint_accelerations[i] = qdd;
            if diagnostics {
                out.closure_acceleration_residual[i] = w.positions.jacobian * qdd
                    + p.bias_acceleration
                    - u[i].tr_mul(&vdot)
                    - p.baumgarte;
            }
            dx.fixed_rows_mut::<DOF>(i * ARM_LEN + DOF).copy_from(&qdd);
        }
        out.object_acceleration = vdot;
        let o = 2 * ARM_LEN;
        let (lin, omega) = (v_o.fixed_rows::<3>(0), v_o.fixed_rows::<3>(3));
        dx.fixed_rows_mut::<3>(o).copy_from(&(r_o * lin));
        let q = s.object.orientation.quaternion();
        let qdot = q * Quaternion::new(0.0, omega.x, omega.y, omega.z) * 0.5;
        dx.fixed_rows_mut::<4>(o + 3)
            .copy_from_slice(&[qdot.w, qdot.i, qdot.j, qdot.k]);
        dx.fixed_rows_mut::<6>(o + 7).copy_from(&vdot);
        Ok(())
    }

    /// The rates at `x` under `commands`, given its `rates` under other commands: the commands
    /// drive only the valves' spools, never a force, so only the spools' rates are redone (a
    /// bit-identical shortcut; test `reused_first_stage…`).
    pub fn rates_under(
        &self,
        x: &StateVector,
        rates: &StateVector,
        commands: &ValveCommands,
    ) -> StateVector {
        let mut dx = *rates;
        for (i, arm) in self.model.arms.iter().enumerate() {
            let part = i * ARM_LEN..(i + 1) * ARM_LEN;
            let (st, old) = (
                ArmState::read(&x.as_slice()[part.clone()]),
                ArmState::read(&rates.as_slice()[part.clone()]),
            );
            for (j, actuator) in arm.actuators.iter().enumerate() {
                let r =
                    actuator
                        .model
                        .rates_under(&st.actuators[j], &old.actuators[j], commands[i][j]);
                dx.as_mut_slice()[part.clone()][actuator_block(j)].copy_from_slice(&r.to_array());
            }
        }
        dx
    }
}

/// The arms of `model` side by side, when their trees allow it.
fn pair(model: &PlantModel) -> Option<ArmPair<'_>> {
    ArmModel::side_by_side([&model.arms[0].model, &model.arms[1].model])
}

/// The joint torques the actuators of `arm` deliver at `st` under `commands`; each actuator's
/// state rates go into its block of `rates` (the arm's part of the state layout), its forces into
/// `forces`. `triangles` are the cylinders' triangles at `st.q`.
pub(crate) fn actuator_torques(
    arm: &ArmSetup,
    st: &ArmState,
    triangles: &[TriangleState; CYLINDERS],
    commands: &[f64; DOF],
    rates: &mut [f64],
    forces: &mut [ActuatorForces; DOF],
) -> JointVector {
    let mut tau = JointVector::zeros();
    for j in 0..DOF {
        let (xs, xd, lever) = arm.stroke_from(j, st.q[j], st.qd[j], triangles);
        let d = arm.actuators[j]
            .model
            .derivative(&st.actuators[j], xs, xd, commands[j]);
        tau[j] = d.forces.net() * lever;
        forces[j] = d.forces;
        rates[actuator_block(j)].copy_from_slice(&d.rates.to_array());
    }
    tau
}

/// Whether every entry is finite. Over the slice: nalgebra's element iterator tracks (row,
/// column) and costs five times as much on the 139 entries, checked at every evaluation.
pub(crate) fn all_finite<const N: usize>(x: &SVector<f64, N>) -> bool {
    x.as_slice().iter().all(|v| v.is_finite())
}

/// What one derivative evaluation leaves besides the rates, kept by an integrator from one
/// evaluation to the next: the position work, the outputs and the rate work's scratch.
#[derive(Clone, Debug, Default)]
pub(crate) struct Evaluation {
    pub(crate) positions: PositionWork,
    pub(crate) outputs: PlantOutputs,
    /// The scratch of both arms' RNEA side by side.
    velocities: PairVelocityScratch,
}

/// The position work of an evaluation ([`Dynamics::positions`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct PositionWork {
    arms: [ArmPositionWork; 2],
    /// The scratch of both arms' position work side by side.
    pair: PairPositionScratch,
    /// The factor of the closure matrix (rigid grasp; unused with a compliant one).
    closure: Cholesky<12>,
}

impl PositionWork {
    /// Each arm's cylinder triangles at the angles of the work.
    pub(crate) fn triangles(&self) -> [[TriangleState; CYLINDERS]; 2] {
        [0, 1].map(|i| self.arms[i].positions.triangles)
    }
}

/// One arm's position work.
#[derive(Clone, Debug, Default)]
struct ArmPositionWork {
    /// Poses, M, J and the triangles at the angles.
    positions: ArmPositions,
    /// M = L Lᵀ.
    factor: Cholesky<DOF>,
    /// B = L⁻¹ Jᵀ.
    b: SMatrix<f64, DOF, 6>,
}

/// One arm's rate-dependent share of the closure solve.
struct ArmPart {
    /// y = L⁻¹ (τ − h).
    y: JointVector,
    /// J̇ q̇ of the flange.
    bias_acceleration: Twist,
    /// The Baumgarte term b (zero unless stabilising).
    baumgarte: Vector6<f64>,
}
