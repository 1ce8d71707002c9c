//! Bindings of the controller's equations (`dualarm.vdc`): each Python function calls the very
//! Rust function the controllers use, so that tests can check them against NumPy references.

use dualarm_model::internal_force::{self, Weight};
use dualarm_model::regressor::{Parameters, regressor};
use dualarm_model::spatial::u_matrix;
use dualarm_model::{RigidBody, Wrench};
use dualarm_vdc_core::adaptation;
use dualarm_vdc_core::hydraulic_control::{ActuatorGeometry, ValveParameters};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn fixed<const R: usize, const C: usize>(
    name: &str,
    a: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<SMatrix<f64, R, C>> {
    let v = a.as_array();
    if v.shape() != [R, C] {
        return Err(PyValueError::new_err(format!(
            "{name}: needs shape ({R}, {C}), got {:?}",
            v.shape()
        )));
    }
    Ok(SMatrix::<f64, R, C>::from_fn(|i, j| v[[i, j]]))
}

fn vec_n<const N: usize>(name: &str, v: &[f64]) -> PyResult<nalgebra::SVector<f64, N>> {
    if v.len() != N {
        return Err(PyValueError::new_err(format!(
            "{name}: needs {N} values, got {}",
            v.len()
        )));
    }
    Ok(nalgebra::SVector::<f64, N>::from_column_slice(v))
}

/// The vector `key` of `dict`, or zeros when the caller leaves it out.
fn optional_vec<const N: usize>(
    dict: &Bound<'_, pyo3::types::PyDict>,
    key: &str,
) -> PyResult<nalgebra::SVector<f64, N>> {
    match dict.get_item(key)? {
        Some(v) => vec_n::<N>(key, &v.extract::<Vec<f64>>()?),
        None => Ok(nalgebra::SVector::zeros()),
    }
}

fn out2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn out1<'py, const N: usize>(
    py: Python<'py>,
    v: &nalgebra::SVector<f64, N>,
) -> Bound<'py, PyArray1<f64>> {
    v.as_slice().to_vec().into_pyarray(py)
}

/// ^A U_B = [R 0; (r×)R R] from a rotation (3, 3) and a translation (3).
#[pyfunction]
pub(crate) fn u_transform<'py>(
    py: Python<'py>,
    rotation: PyReadonlyArrayDyn<'py, f64>,
    translation: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r: Matrix3<f64> = fixed("rotation", &rotation)?;
    let t: Vector3<f64> = vec_n("translation", &translation)?;
    Ok(out2(py, &u_matrix(&r, &t)))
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
        &vec_n("vr", &vr)?,
        &vec_n("dvr", &dvr)?,
        &vec_n("omega", &omega)?,
        &vec_n("g_up", &g_up)?,
    );
    Ok(out2(py, &y))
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
        com: vec_n("com", &com)?,
        inertia: fixed("inertia", &inertia)?,
    };
    let theta: Parameters = body.parameters();
    Ok(out1(py, &theta))
}

/// The projection function P(s, ρ, θ⁻, θ⁺, θ̂) of docs/theory.md §1.5.
#[pyfunction]
pub(crate) fn projection(s: f64, rho: f64, lower: f64, upper: f64, estimate: f64) -> f64 {
    adaptation::projection(s, rho, lower, upper, estimate)
}

/// Two wrenches (or twists) as the rows of a (2, 6) array.
fn pair<'py>(py: Python<'py>, a: &Wrench, b: &Wrench) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((2, 6), |(i, k)| if i == 0 { a[k] } else { b[k] }).into_pyarray(py)
}

fn wrench(name: &str, v: &[f64]) -> PyResult<Wrench> {
    vec_n::<6>(name, v)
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
    let (u1, u2): (Matrix6<f64>, Matrix6<f64>) = (fixed("u1", &u1)?, fixed("u2", &u2)?);
    Ok(out1(
        py,
        &internal_force::internal_wrench(&u1, &u2, &wrench("f1", &f1)?, &wrench("f2", &f2)?),
    ))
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
    let (u1, u2): (Matrix6<f64>, Matrix6<f64>) = (fixed("u1", &u1)?, fixed("u2", &u2)?);
    let (a, b) =
        internal_force::grasp_wrenches(&u1, &u2, &wrench("f_net", &f_net)?, &wrench("eta", &eta)?);
    Ok(pair(py, &a, &b))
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
    let (u1, u2): (Matrix6<f64>, Matrix6<f64>) = (fixed("u1", &u1)?, fixed("u2", &u2)?);
    let w: Weight = fixed("weight", &weight)?;
    let eta = internal_force::optimal_internal_wrench(&u1, &u2, &wrench("f_net", &f_net)?, &w)
        .ok_or_else(|| PyValueError::new_err("weight: must be symmetric positive definite"))?;
    Ok(out1(py, &eta))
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
    Ok(out1(py, &g.cylinder_regressor(x, xdot, pa, pb, force_rate)))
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
    Ok(out1(py, &g.valve_regressor(x, pa, pb, u)))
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
    let v: ValveParameters = vec_n("valve", &valve)?;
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
    measured: &Bound<'py, pyo3::types::PyDict>,
    desired: &Bound<'py, pyo3::types::PyDict>,
    analytic_feedforward: bool,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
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
    let d: SMatrix<f64, 4, 6> = fixed("diagonals", &diagonals)?;
    let row = |k: usize| Vector6::from_fn(|i, _| d[(k, i)]);
    let gains = vec_n::<2>("gains", &gains)?;
    let a: SMatrix<f64, 3, 13> = fixed("adaptation", &adaptation)?;
    let controller = ObjectController::new(
        [pose(0), pose(1)],
        ObjectGains {
            position: gains[0],
            orientation: gains[1],
            internal_force: row(0),
            internal_filter: row(1),
            velocity: Matrix6::from_diagonal(&row(2)),
        },
        &fixed::<12, 12>("weight", &weight)?,
        adaptation::Adaptation {
            gain: a.row(0).transpose(),
            lower: a.row(1).transpose(),
            upper: a.row(2).transpose(),
        },
        vec_n::<3>("gravity", &gravity)?,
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
    let get = |dict: &Bound<'py, pyo3::types::PyDict>, key: &str| -> PyResult<Vec<f64>> {
        let v = dict
            .get_item(key)?
            .ok_or_else(|| PyValueError::new_err(format!("{key}: missing")))?;
        v.extract::<Vec<f64>>()
    };
    let rotation = |v: Vec<f64>, key: &str| -> PyResult<Rotation3<f64>> {
        let m = vec_n::<9>(key, &v)?;
        Ok(Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(
            m.as_slice(),
        )))
    };
    let wrist = get(measured, "wrist")?;
    let wrist = vec_n::<12>("wrist", &wrist)?;
    let m = ObjectMeasured {
        position: vec_n::<3>("position", &get(measured, "position")?)?,
        rotation: rotation(get(measured, "rotation")?, "rotation")?,
        twist: vec_n::<6>("twist", &get(measured, "twist")?)?,
        wrist: [
            Twist::from_column_slice(&wrist.as_slice()[..6]),
            Twist::from_column_slice(&wrist.as_slice()[6..]),
        ],
        // Optional: eq. (14) literally when the caller leaves it out.
        arm_feedback: optional_vec::<6>(measured, "arm_feedback")?,
    };
    let dd = ObjectDesired {
        position: vec_n::<3>("position", &get(desired, "position")?)?,
        velocity: vec_n::<3>("velocity", &get(desired, "velocity")?)?,
        acceleration: vec_n::<3>("acceleration", &get(desired, "acceleration")?)?,
        rotation: rotation(get(desired, "rotation")?, "rotation")?,
        // Optional: the orientation held (ω_d = 0) when the caller leaves them out.
        angular_velocity: optional_vec::<3>(desired, "angular_velocity")?,
        angular_acceleration: optional_vec::<3>(desired, "angular_acceleration")?,
    };
    let mut state = controller.resume(
        vec_n::<13>("estimate", &estimate)?,
        wrench("eta_filtered", &eta_filtered)?,
        wrench("eta_desired_filtered", &eta_desired_filtered)?,
    );
    let t = controller.tick(&mut state, &m, &dd);
    let out = pyo3::types::PyDict::new(py);
    out.set_item("required_twist", out1(py, &t.required_twist))?;
    out.set_item("required_twist_rate", out1(py, &t.required_twist_rate))?;
    out.set_item(
        "required_flange_twists",
        pair(
            py,
            &t.required_flange_twists[0],
            &t.required_flange_twists[1],
        ),
    )?;
    out.set_item("required_net_wrench", out1(py, &t.required_net_wrench))?;
    out.set_item(
        "required_grasp_wrenches",
        pair(
            py,
            &t.required_grasp_wrenches[0],
            &t.required_grasp_wrenches[1],
        ),
    )?;
    out.set_item("eta", out1(py, &t.eta))?;
    out.set_item("eta_desired", out1(py, &t.eta_desired))?;
    out.set_item("eta_filtered_next", out1(py, &state.eta_filtered))?;
    out.set_item(
        "eta_desired_filtered_next",
        out1(py, &state.eta_desired_filtered),
    )?;
    out.set_item("estimate_next", out1(py, &state.estimate))?;
    Ok(out)
}
