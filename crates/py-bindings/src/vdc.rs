//! Bindings of the controller's equations (`dualarm.vdc`): each Python function calls the very
//! Rust function the controllers use, so that tests can check them against NumPy references.

use crate::convert::{
    dict, fixed_matrix, fixed_vector, matrix, optional_vector, required, vector, vectors,
};
use dualarm_model::internal_force::{self, Weight};
use dualarm_model::regressor::{Parameters, regressor};
use dualarm_model::spatial::u_matrix;
use dualarm_model::{RigidBody, Wrench};
use dualarm_vdc_core::adaptation;
use dualarm_vdc_core::hydraulic_control::{ActuatorGeometry, ValveParameters};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};
use numpy::{PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// ^A U_B = [R 0; (r×)R R] from a rotation (3, 3) and a translation (3).
#[pyfunction]
pub(crate) fn u_transform<'py>(
    py: Python<'py>,
    rotation: PyReadonlyArrayDyn<'py, f64>,
    translation: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r: Matrix3<f64> = fixed_matrix("rotation", &rotation)?;
    let t: Vector3<f64> = fixed_vector("translation", &translation)?;
    Ok(matrix(py, &u_matrix(&r, &t)))
}

/// The 6 × 13 regressor Y(V_r, V̇_r, ω, g_up) of docs/theory.md §1.4.
#[pyfunction]
pub(crate) fn body_regressor<'py>(
    py: Python<'py>,
    vr: Vec<f64>,
    dvr: Vec<f64>,
    omega: Vec<f64>,
    g_up: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let y = regressor(
        &fixed_vector("vr", &vr)?,
        &fixed_vector("dvr", &dvr)?,
        &fixed_vector("omega", &omega)?,
        &fixed_vector("g_up", &g_up)?,
    );
    Ok(matrix(py, &y))
}

/// The 13 parameters θ of a body (mass, centre of mass, central inertia (3, 3)).
#[pyfunction]
pub(crate) fn body_parameters<'py>(
    py: Python<'py>,
    mass: f64,
    com: Vec<f64>,
    inertia: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let body = RigidBody {
        mass,
        com: fixed_vector("com", &com)?,
        inertia: fixed_matrix("inertia", &inertia)?,
    };
    let theta: Parameters = body.parameters();
    Ok(vector(py, theta.as_slice()))
}

/// The projection function P(s, ρ, θ⁻, θ⁺, θ̂) of docs/theory.md §1.5.
#[pyfunction]
pub(crate) fn projection(s: f64, rho: f64, lower: f64, upper: f64, estimate: f64) -> f64 {
    adaptation::projection(s, rho, lower, upper, estimate)
}

fn wrench(name: &str, v: &[f64]) -> PyResult<Wrench> {
    fixed_vector::<6>(name, v)
}

/// Eq. (12): η from the two grasp wrenches, with U_1 = ^O U_T1 and U_2 = ^O U_T2 (6, 6).
#[pyfunction]
pub(crate) fn internal_wrench<'py>(
    py: Python<'py>,
    u1: PyReadonlyArrayDyn<'py, f64>,
    u2: PyReadonlyArrayDyn<'py, f64>,
    f1: Vec<f64>,
    f2: Vec<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (u1, u2): (Matrix6<f64>, Matrix6<f64>) =
        (fixed_matrix("u1", &u1)?, fixed_matrix("u2", &u2)?);
    let eta = internal_force::internal_wrench(&u1, &u2, &wrench("f1", &f1)?, &wrench("f2", &f2)?);
    Ok(vector(py, eta.as_slice()))
}

/// Eq. (7): the grasp wrenches (2, 6) that give net wrench `f_net` with internal wrench `eta`.
#[pyfunction]
pub(crate) fn grasp_wrenches<'py>(
    py: Python<'py>,
    u1: PyReadonlyArrayDyn<'py, f64>,
    u2: PyReadonlyArrayDyn<'py, f64>,
    f_net: Vec<f64>,
    eta: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (u1, u2): (Matrix6<f64>, Matrix6<f64>) =
        (fixed_matrix("u1", &u1)?, fixed_matrix("u2", &u2)?);
    let (a, b) =
        internal_force::grasp_wrenches(&u1, &u2, &wrench("f_net", &f_net)?, &wrench("eta", &eta)?);
    vectors(py, &[a, b])
}

/// Eq. (26): the internal wrench minimising F_Tᵀ W F_T for the net wrench `f_net`; W is (12, 12).
#[pyfunction]
pub(crate) fn optimal_internal_wrench<'py>(
    py: Python<'py>,
    u1: PyReadonlyArrayDyn<'py, f64>,
    u2: PyReadonlyArrayDyn<'py, f64>,
    f_net: Vec<f64>,
    weight: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (u1, u2): (Matrix6<f64>, Matrix6<f64>) =
        (fixed_matrix("u1", &u1)?, fixed_matrix("u2", &u2)?);
    let w: Weight = fixed_matrix("weight", &weight)?;
    let eta = internal_force::optimal_internal_wrench(&u1, &u2, &wrench("f_net", &f_net)?, &w)
        .ok_or_else(|| PyValueError::new_err("weight: must be symmetric positive definite"))?;
    Ok(vector(py, eta.as_slice()))
}

/// The geometry argument of the actuator functions: (A_a, A_b, s_p, V_0a, V_0b, p_S, p_R, Δp_tr).
fn actuator(g: &[f64]) -> PyResult<ActuatorGeometry> {
    let [
        area_a,
        area_b,
        stroke,
        dead_volume_a,
        dead_volume_b,
        supply_pressure,
        return_pressure,
        transition_pressure,
    ] = <[f64; 8]>::try_from(g)
        .map_err(|_| PyValueError::new_err(format!("geometry: needs 8 values, got {}", g.len())))?;
    Ok(ActuatorGeometry {
        area_a,
        area_b,
        stroke,
        dead_volume_a,
        dead_volume_b,
        supply_pressure,
        return_pressure,
        transition_pressure,
    })
}

/// Y_d of docs/theory.md §2.2 at (x, ẋ, p_a, p_b, ḟ); `geometry` = (A_a, A_b, s_p, V_0a, V_0b, p_S, p_R, Δp_tr).
#[pyfunction]
pub(crate) fn cylinder_regressor<'py>(
    py: Python<'py>,
    geometry: Vec<f64>,
    x: f64,
    xdot: f64,
    pa: f64,
    pb: f64,
    force_rate: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let g = actuator(&geometry)?;
    Ok(vector(
        py,
        g.cylinder_regressor(x, xdot, pa, pb, force_rate).as_slice(),
    ))
}

/// Y_v(u) of docs/theory.md §2.2.
#[pyfunction]
pub(crate) fn valve_regressor<'py>(
    py: Python<'py>,
    geometry: Vec<f64>,
    x: f64,
    pa: f64,
    pb: f64,
    u: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let g = actuator(&geometry)?;
    Ok(vector(py, g.valve_regressor(x, pa, pb, u).as_slice()))
}

/// The valve command u with Y_v(u) θ̂_v = u_fr (docs/theory.md §2.2).
#[pyfunction]
pub(crate) fn inverse_valve_map(
    geometry: Vec<f64>,
    x: f64,
    pa: f64,
    pb: f64,
    u_fr: f64,
    valve: Vec<f64>,
) -> PyResult<f64> {
    let g = actuator(&geometry)?;
    let v: ValveParameters = fixed_vector("valve", &valve)?;
    Ok(g.inverse_valve_map(x, pa, pb, u_fr, &v))
}

/// One tick of the object controller (eqs. 12, 14–22, 27 and the θ̂_O update) from a state in
/// mid-run, with every input explicit. `grasp` is (2, 4, 4): the poses of {T1} and {T2} in {O};
/// `gains` holds k_x, k_ω; `diagonals` (4, 6) holds A_fη, C_fη, K_O and W_η's first six, with
/// `weight` the full (12, 12) W_η; `adaptation` (3, 13) holds ρ, lower and upper bounds.
/// `analytic_feedforward` picks eq. (20)'s form (`controller.object.analytic_feedforward`): from
/// a resumed state the filtered derivative's first output is zero, the analytic one is not.
#[pyfunction]
#[pyo3(signature = (grasp, gains, diagonals, weight, adaptation, gravity, dt, estimate, eta_filtered, eta_desired_filtered, measured, desired, analytic_feedforward = true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn object_controller_tick<'py>(
    py: Python<'py>,
    grasp: PyReadonlyArrayDyn<'py, f64>,
    gains: Vec<f64>,
    diagonals: PyReadonlyArrayDyn<'py, f64>,
    weight: PyReadonlyArrayDyn<'py, f64>,
    adaptation: PyReadonlyArrayDyn<'py, f64>,
    gravity: Vec<f64>,
    dt: f64,
    estimate: Vec<f64>,
    eta_filtered: Vec<f64>,
    eta_desired_filtered: Vec<f64>,
    measured: &Bound<'py, PyDict>,
    desired: &Bound<'py, PyDict>,
    analytic_feedforward: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use dualarm_model::{Pose, Twist};
    use dualarm_vdc_core::object_controller::{
        ObjectController, ObjectDesired, ObjectGains, ObjectMeasured, RequiredRate,
    };
    use nalgebra::{Rotation3, Vector6};
    let g = grasp.as_array();
    if g.shape() != [2, 4, 4] {
        return Err(PyValueError::new_err("grasp: needs shape (2, 4, 4)"));
    }
    let pose = |i: usize| {
        let r = Matrix3::from_fn(|a, b| g[[i, a, b]]);
        Pose::new(
            Rotation3::from_matrix_unchecked(r),
            Vector3::new(g[[i, 0, 3]], g[[i, 1, 3]], g[[i, 2, 3]]),
        )
    };
    let d: SMatrix<f64, 4, 6> = fixed_matrix("diagonals", &diagonals)?;
    let row = |k: usize| Vector6::from_fn(|i, _| d[(k, i)]);
    let gains = fixed_vector::<2>("gains", &gains)?;
    let a: SMatrix<f64, 3, 13> = fixed_matrix("adaptation", &adaptation)?;
    let controller = ObjectController::new(
        [pose(0), pose(1)],
        ObjectGains {
            position: gains[0],
            orientation: gains[1],
            internal_force: row(0),
            internal_filter: row(1),
            velocity: Matrix6::from_diagonal(&row(2)),
        },
        &fixed_matrix::<12, 12>("weight", &weight)?,
        adaptation::Adaptation {
            gain: a.row(0).transpose(),
            lower: a.row(1).transpose(),
            upper: a.row(2).transpose(),
        },
        fixed_vector::<3>("gravity", &gravity)?,
        if analytic_feedforward {
            RequiredRate::AnalyticFeedforward
        } else {
            RequiredRate::Filtered
        },
        8.0,
        1.0,
        dt,
    )
    .ok_or_else(|| PyValueError::new_err("weight: must be symmetric positive definite"))?;
    let get = |dict: &Bound<'py, PyDict>, key: &str| -> PyResult<Vec<f64>> {
        required(dict, key)?.extract::<Vec<f64>>()
    };
    let rotation = |v: Vec<f64>, key: &str| -> PyResult<Rotation3<f64>> {
        let m = fixed_vector::<9>(key, &v)?;
        Ok(Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(
            m.as_slice(),
        )))
    };
    let wrist = get(measured, "wrist")?;
    let wrist = fixed_vector::<12>("wrist", &wrist)?;
    let measured_state = ObjectMeasured {
        position: fixed_vector::<3>("position", &get(measured, "position")?)?,
        rotation: rotation(get(measured, "rotation")?, "rotation")?,
        twist: fixed_vector::<6>("twist", &get(measured, "twist")?)?,
        wrist: [
            Twist::from_column_slice(&wrist.as_slice()[..6]),
            Twist::from_column_slice(&wrist.as_slice()[6..]),
        ],
        // Optional: eq. (14) literally when the caller leaves it out.
        arm_feedback: optional_vector::<6>(measured, "arm_feedback")?,
    };
    let desired_state = ObjectDesired {
        position: fixed_vector::<3>("position", &get(desired, "position")?)?,
        velocity: fixed_vector::<3>("velocity", &get(desired, "velocity")?)?,
        acceleration: fixed_vector::<3>("acceleration", &get(desired, "acceleration")?)?,
        rotation: rotation(get(desired, "rotation")?, "rotation")?,
        // Optional: the orientation held (ω_d = 0) when the caller leaves them out.
        angular_velocity: optional_vector::<3>(desired, "angular_velocity")?,
        angular_acceleration: optional_vector::<3>(desired, "angular_acceleration")?,
    };
    let mut state = controller.resume(
        fixed_vector::<13>("estimate", &estimate)?,
        wrench("eta_filtered", &eta_filtered)?,
        wrench("eta_desired_filtered", &eta_desired_filtered)?,
    );
    let t = controller.tick(&mut state, &measured_state, &desired_state);
    Ok(dict!(py, {
        "required_twist" => vector(py, t.required_twist.as_slice()),
        "required_twist_rate" => vector(py, t.required_twist_rate.as_slice()),
        "required_flange_twists" => vectors(py, &t.required_flange_twists)?,
        "required_net_wrench" => vector(py, t.required_net_wrench.as_slice()),
        "required_grasp_wrenches" => vectors(py, &t.required_grasp_wrenches)?,
        "eta" => vector(py, t.eta.as_slice()),
        "eta_desired" => vector(py, t.eta_desired.as_slice()),
        "eta_filtered_next" => vector(py, state.eta_filtered.as_slice()),
        "eta_desired_filtered_next" => vector(py, state.eta_desired_filtered.as_slice()),
        "estimate_next" => vector(py, state.estimate.as_slice()),
    }))
}
