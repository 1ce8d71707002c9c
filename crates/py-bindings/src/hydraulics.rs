//! Bindings of the fluid-power models (`dualarm.hydraulics`).

use crate::convert::{self, dict, vector};
use crate::value_error;
use dualarm_hydraulics::loaded_cylinder::{LoadedCylinder, STANDARD_GRAVITY, Start};
use dualarm_hydraulics::orifice;
use dualarm_hydraulics::{ActuatorState, CylinderParams};
use dualarm_sim::linearize::{central_differences, typical_size};
use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyAttributeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Parameters of a valve-controlled cylinder (Python class `CylinderParams`).
#[pyclass(name = "CylinderParams", module = "dualarm._core", from_py_object)]
#[derive(Clone)]
pub(crate) struct PyCylinderParams {
    inner: CylinderParams,
}

#[pymethods]
impl PyCylinderParams {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut fields = Vec::new();
        for (k, v) in kwargs.iter().flat_map(|d| d.iter()) {
            let name: String = k.extract()?;
            let value: f64 = v
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{name}: must be a number")))?;
            fields.push((name, value));
        }
        let inner = CylinderParams::default()
            .with(fields.iter().map(|(n, v)| (n.as_str(), *v)))
            .map_err(value_error)?;
        Ok(Self { inner })
    }

    fn __getattr__(&self, name: &str) -> PyResult<f64> {
        self.inner
            .get(name)
            .ok_or_else(|| PyAttributeError::new_err(format!("CylinderParams has no field {name}")))
    }

    fn __setattr__(&mut self, name: &str, value: f64) -> PyResult<()> {
        self.inner.set(name, value).map_err(value_error)
    }

    /// The field names, geometry first.
    #[staticmethod]
    fn fields() -> Vec<&'static str> {
        CylinderParams::field_names().collect()
    }

    /// All fields as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in CylinderParams::field_names() {
            d.set_item(name, self.inner.get(name))?;
        }
        Ok(d)
    }

    /// Piston-side area (m²).
    #[getter]
    fn area_a(&self) -> f64 {
        self.inner.area_a()
    }

    /// Rod-side area (m²).
    #[getter]
    fn area_b(&self) -> f64 {
        self.inner.area_b()
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        let changed: Vec<String> = CylinderParams::field_names()
            .filter(|n| self.inner.get(n) != CylinderParams::default().get(n))
            .map(|n| format!("{n}={}", self.inner.get(n).unwrap_or(f64::NAN)))
            .collect();
        format!("CylinderParams({})", changed.join(", "))
    }
}

/// Regularised signed square root ν(Δp) of the orifice law.
#[pyfunction]
#[pyo3(signature = (dp, transition_pressure = orifice::DEFAULT_TRANSITION_PRESSURE))]
pub(crate) fn nu(dp: f64, transition_pressure: f64) -> f64 {
    orifice::nu(dp, transition_pressure)
}

/// Flow coefficient Q_N / sqrt(Δp_N).
#[pyfunction]
pub(crate) fn flow_coefficient(nominal_flow: f64, nominal_pressure_drop: f64) -> PyResult<f64> {
    for (name, v) in [
        ("nominal_flow", nominal_flow),
        ("nominal_pressure_drop", nominal_pressure_drop),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(PyValueError::new_err(format!(
                "{name}: must be finite and > 0, got {v}"
            )));
        }
    }
    Ok(orifice::flow_coefficient(
        nominal_flow,
        nominal_pressure_drop,
    ))
}

/// One evaluation of the actuator derivative: state is
/// (pa, pb, spool position, spool velocity, spool reference, bristle, filtered speed).
#[pyfunction]
pub(crate) fn cylinder_derivative<'py>(
    py: Python<'py>,
    params: &PyCylinderParams,
    state: [f64; ActuatorState::LEN],
    x: f64,
    xdot: f64,
    command: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let a = params.inner.actuator();
    let s = ActuatorState::from_array(&state);
    let d = a.derivative(&s, x, xdot, command);
    let friction_regressor = a
        .friction
        .shape
        .regressor(&s.friction, xdot, d.forces.pressure);
    Ok(dict!(py, {
        "rates" => vector(py, &d.rates.to_array()),
        "pressure_force" => d.forces.pressure,
        "friction_force" => d.forces.friction,
        "end_stop_force" => d.forces.end_stop,
        "friction_regressor" => vector(py, &friction_regressor),
        "flow_a" => d.flows.valve_a,
        "flow_b" => d.flows.valve_b,
        "leakage" => d.flows.leakage,
        "relief_a" => d.flows.relief_a,
        "relief_b" => d.flows.relief_b,
        "stiffness" => a.chambers.hydraulic_stiffness(s.pa, s.pb, x),
    }))
}

/// Runs a valve-controlled cylinder pushing a mass; returns a dict of numpy arrays.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (params, command, load_force, dt, load_mass, gravity, substeps, x0=None, pa0=None, pb0=None, low_side_fraction=0.25))]
pub(crate) fn simulate_cylinder<'py>(
    py: Python<'py>,
    params: &PyCylinderParams,
    command: PyReadonlyArray1<'py, f64>,
    load_force: PyReadonlyArray1<'py, f64>,
    dt: f64,
    load_mass: f64,
    gravity: bool,
    substeps: i64,
    x0: Option<f64>,
    pa0: Option<f64>,
    pb0: Option<f64>,
    low_side_fraction: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (system, substeps) = loaded_cylinder(params, load_mass, gravity, substeps)?;
    let commands = command.as_slice()?;
    let loads = load_force.as_slice()?;
    let first_load = loads.first().copied().unwrap_or(0.0);
    let start = rest(params, &system, first_load, x0, pa0, pb0, low_side_fraction)?;
    let trace = py
        .detach(|| system.simulate(&start, commands, loads, dt, substeps))
        .map_err(value_error)?;
    Ok(dict!(py, {
        "t" => vector(py, &trace.t),
        "x" => vector(py, &trace.x),
        "v" => vector(py, &trace.v),
        "pa" => vector(py, &trace.pa),
        "pb" => vector(py, &trace.pb),
        "spool" => vector(py, &trace.spool),
        "friction" => vector(py, &trace.friction),
        "volume_valve_a" => vector(py, &trace.volume_valve_a),
        "volume_valve_b" => vector(py, &trace.volume_valve_b),
        "volume_leakage" => vector(py, &trace.volume_leakage),
        "volume_relief_a" => vector(py, &trace.volume_relief_a),
        "volume_relief_b" => vector(py, &trace.volume_relief_b),
    }))
}

/// The cylinder of `params` carrying `load_mass`, and `substeps` as a count.
fn loaded_cylinder(
    params: &PyCylinderParams,
    load_mass: f64,
    gravity: bool,
    substeps: i64,
) -> PyResult<(LoadedCylinder, usize)> {
    let system = LoadedCylinder {
        actuator: params.inner.actuator(),
        mass: load_mass,
        gravity: if gravity { STANDARD_GRAVITY } else { 0.0 },
    };
    let substeps = usize::try_from(substeps).map_err(|_| {
        PyValueError::new_err(format!("substeps: must be at least 1, got {substeps}"))
    })?;
    Ok((system, substeps))
}

/// The state at rest at `x0` (mid-stroke by default) holding `load`, with the chamber against
/// the load at `low_side_fraction` of the supply pressure unless `pa0`/`pb0` are given.
fn rest(
    params: &PyCylinderParams,
    system: &LoadedCylinder,
    load: f64,
    x0: Option<f64>,
    pa0: Option<f64>,
    pb0: Option<f64>,
    low_side_fraction: f64,
) -> PyResult<Start> {
    let p = params.inner;
    let x = x0.unwrap_or(0.5 * p.geometry.stroke);
    if !(x.is_finite() && (0.0..=p.geometry.stroke).contains(&x)) {
        return Err(PyValueError::new_err(format!(
            "x0: must lie in [0, stroke], got {x}"
        )));
    }
    if !(low_side_fraction > 0.0 && low_side_fraction < 1.0) {
        return Err(PyValueError::new_err(
            "low_side_fraction: must lie in (0, 1)",
        ));
    }
    let mut start = system.rest(x, load, low_side_fraction * p.circuit.supply_pressure);
    if let Some(pa) = pa0 {
        start.actuator.pa = pa;
    }
    if let Some(pb) = pb0 {
        start.actuator.pb = pb;
    }
    for (name, value) in [("pa0", start.actuator.pa), ("pb0", start.actuator.pb)] {
        if !value.is_finite() || value <= 0.0 {
            return Err(PyValueError::new_err(format!(
                "{name}: must be finite and > 0, got {value}"
            )));
        }
    }
    Ok(start)
}

/// The loaded cylinder's map over one period `dt` (a held `command` and `load_force`,
/// `substeps` RK4 steps) linearised by central differences about its rest state (as
/// `simulate_cylinder` starts), with the GIL released: {"A" (9 × 9, on `names`, SI units),
/// "names", "x0", "steps", "period"}. The steps are the closed loop's (`relative_step` times
/// the typical size of each state, `dualarm_sim::linearize::typical_size`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (params, dt, load_mass, gravity, substeps, command=0.0, load_force=0.0, x0=None, pa0=None, pb0=None, low_side_fraction=0.25, relative_step=1e-6, threads=1))]
pub(crate) fn linearize_cylinder<'py>(
    py: Python<'py>,
    params: &PyCylinderParams,
    dt: f64,
    load_mass: f64,
    gravity: bool,
    substeps: i64,
    command: f64,
    load_force: f64,
    x0: Option<f64>,
    pa0: Option<f64>,
    pb0: Option<f64>,
    low_side_fraction: f64,
    relative_step: f64,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (system, substeps) = loaded_cylinder(params, load_mass, gravity, substeps)?;
    system.check_period(dt, substeps).map_err(value_error)?;
    for (name, value) in [("command", command), ("load_force", load_force)] {
        if !value.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{name}: must be finite, got {value}"
            )));
        }
    }
    if !(relative_step.is_finite() && relative_step > 0.0) {
        return Err(PyValueError::new_err(format!(
            "relative_step: must be finite and > 0, got {relative_step}"
        )));
    }
    let start = rest(params, &system, load_force, x0, pa0, pb0, low_side_fraction)?;
    // Named like a joint's actuator in the closed loop's snapshot, so that the steps follow the
    // same table of typical sizes.
    let names: Vec<String> = Start::NAMES
        .iter()
        .map(|n| format!("cylinder.{n}"))
        .collect();
    let x0 = start.to_array();
    let steps: Vec<f64> = names
        .iter()
        .zip(&x0)
        .map(|(name, &x)| relative_step * typical_size(name, x))
        .collect();
    let one_period = |(): &mut (), x: &[f64]| -> Result<Vec<f64>, String> {
        let mut s = [0.0; Start::LEN];
        s.copy_from_slice(x);
        let mut state = Start::from_array(&s);
        system.advance(&mut state, command, load_force, dt, substeps);
        let after = state.to_array();
        if after.iter().all(|v| v.is_finite()) {
            Ok(after.to_vec())
        } else {
            Err("the perturbed period ended in a non-finite state".to_string())
        }
    };
    let a = py
        .detach(|| central_differences(&x0, &steps, threads, || Ok(()), one_period))
        .map_err(|(i, why): (usize, String)| {
            PyValueError::new_err(format!("{}: {why}", names[i]))
        })?;
    Ok(dict!(py, {
        "A" => convert::array(py, &[Start::LEN, Start::LEN], a)?,
        "names" => names,
        "x0" => vector(py, &x0),
        "steps" => vector(py, &steps),
        "period" => dt,
    }))
}
