//! Grasp wrenches, the internal wrench, and the least-squares internal-force optimisation
//! (the paper's eqs. 7–12 and 23–28).
//!
//! F_i = ^{Ti}F is the wrench arm i applies to the object at {Ti}, in {Ti} axes (eq. 6's sign);
//! U_i = ^O U_{Ti} moves it to {O}. With ^O U_T = diag(U_1, U_2) and ^T U_O its inverse:
//! ```text
//! (6)   ^O F* = U_1 F_1 + U_2 F_2                         net wrench on the object
//! (7)   F_T = ^T U_O [Ω_m Ω_f] [^O F*; η]                 Ω_m = ½[I I]ᵀ, Ω_f = [I −I]ᵀ
//! (12)  η = Φ ^O U_T F_T                                  Φ = ½[I −I]
//! (26)  η_opt = −(A_ηᵀ W A_η)⁻¹ A_ηᵀ W B_η,   A_η = ^T U_O Ω_f,  B_η = ^T U_O Ω_m ^O F*
//! ```
//! η_opt minimises F_Tᵀ W F_T over the wrenches that produce ^O F* (the "minimum contact force").

use crate::spatial::Wrench;
use nalgebra::{Matrix6, SMatrix, SVector};

/// 12 × 12 weighting matrix W_η.
pub type Weight = SMatrix<f64, 12, 12>;

fn inverse_u(u: &Matrix6<f64>) -> Matrix6<f64> {
    // U(R, r)⁻¹ = U(Rᵀ, −Rᵀ r): the blocks of U give R and (r×)R.
    let r = u.fixed_view::<3, 3>(0, 0).into_owned();
    let rt = r.transpose();
    let rx = u.fixed_view::<3, 3>(3, 0) * rt;
    let mut inv = Matrix6::zeros();
    inv.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    inv.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    inv.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-rt * rx));
    inv
}

/// Eq. (6): the net wrench at {O} of the two grasp wrenches.
pub fn net_wrench(u1: &Matrix6<f64>, u2: &Matrix6<f64>, f1: &Wrench, f2: &Wrench) -> Wrench {
    u1 * f1 + u2 * f2
}

/// Eq. (12): the internal wrench η from the two grasp wrenches.
pub fn internal_wrench(u1: &Matrix6<f64>, u2: &Matrix6<f64>, f1: &Wrench, f2: &Wrench) -> Wrench {
    0.5 * (u1 * f1 - u2 * f2)
}

/// Eq. (7): the grasp wrenches that produce the net wrench `f_net` with internal wrench `eta`.
pub fn grasp_wrenches(
    u1: &Matrix6<f64>,
    u2: &Matrix6<f64>,
    f_net: &Wrench,
    eta: &Wrench,
) -> (Wrench, Wrench) {
    (
        inverse_u(u1) * (0.5 * f_net + eta),
        inverse_u(u2) * (0.5 * f_net - eta),
    )
}

/// Eqs. (23)–(26): the internal wrench that minimises F_Tᵀ W F_T for the net wrench `f_net`;
/// `None` when W is not symmetric positive definite or the grasps make the normal matrix
/// singular in floating point.
pub fn optimal_internal_wrench(
    u1: &Matrix6<f64>,
    u2: &Matrix6<f64>,
    f_net: &Wrench,
    w: &Weight,
) -> Option<Wrench> {
    let symmetric = (w - w.transpose()).amax() <= 1e-12 * w.amax();
    if !symmetric || w.cholesky().is_none() {
        return None;
    }
    let (i1, i2) = (inverse_u(u1), inverse_u(u2));
    let mut a = SMatrix::<f64, 12, 6>::zeros();
    a.fixed_view_mut::<6, 6>(0, 0).copy_from(&i1);
    a.fixed_view_mut::<6, 6>(6, 0).copy_from(&(-i2));
    let mut b = SVector::<f64, 12>::zeros();
    b.fixed_rows_mut::<6>(0).copy_from(&(i1 * (0.5 * f_net)));
    b.fixed_rows_mut::<6>(6).copy_from(&(i2 * (0.5 * f_net)));
    let atw = a.transpose() * w;
    let normal = atw * a;
    let rhs = -(atw * b);
    normal.cholesky().map(|c| c.solve(&rhs))
}

/// Eq. (26) is linear in the net wrench, η_opt = N ^O F*: N, whose columns are eq. (26) for the
/// unit wrenches, so that a loop applies one 6 × 6 product per tick. `None` when
/// [`optimal_internal_wrench`] is.
pub fn optimal_internal_map(
    u1: &Matrix6<f64>,
    u2: &Matrix6<f64>,
    w: &Weight,
) -> Option<Matrix6<f64>> {
    let mut n = Matrix6::zeros();
    for k in 0..6 {
        let e = Wrench::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
        n.set_column(k, &optimal_internal_wrench(u1, u2, &e, w)?);
    }
    Some(n)
}
