//! Bindings of the dual-arm environment (`dualarm.Plant`).

use crate::model::PyScenario;
use crate::scenario_error;
use dualarm_hydraulics::ActuatorState;
use dualarm_model::DOF;
use dualarm_model::ValveCommands;
use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_plant::error::PlantError;
use dualarm_plant::state::{PlantState, RawState};
use dualarm_sim::setup::plant::environment;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The simulated dual-arm environment (Python class `Plant`).
#[pyclass(name = "Plant", module = "dualarm._core")]
pub(crate) struct PyPlant {
    inner: Box<dyn Environment>,
}

fn rows<const N: usize>(a: &[[f64; N]; 2]) -> Array2<f64> {
    Array2::from_shape_fn((2, N), |(i, j)| a[i][j])
}

/// Bad input is a `ValueError` naming the field; a failure of the dynamics a `RuntimeError`.
fn plant_error(e: PlantError) -> PyErr {
    match e {
        PlantError::InvalidInput { .. } => PyValueError::new_err(e.to_string()),
        _ => pyo3::exceptions::PyRuntimeError::new_err(e.to_string()),
    }
}

#[pymethods]
impl PyPlant {
    /// The plant of `scenario`, at rest holding the object at the start of its path.
    #[new]
    fn new(py: Python<'_>, scenario: &PyScenario) -> PyResult<Self> {
        let s = scenario.setup();
        Ok(Self {
            inner: py.detach(|| environment(s)).map_err(scenario_error)?,
        })
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Control period (s): commands are held over it.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }

    /// Holds valve `commands` (shape (2, 7): arm, joint) for `duration` seconds (a whole number of
    /// control periods); the GIL is released, and Ctrl-C stops at the next period.
    #[pyo3(signature = (commands, duration = None))]
    fn step(
        &mut self,
        py: Python<'_>,
        commands: PyReadonlyArray2<'_, f64>,
        duration: Option<f64>,
    ) -> PyResult<()> {
        let c = commands.as_array();
        if c.shape() != [2, DOF] || c.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "commands: needs shape (2, {DOF}) of finite values, got {:?}",
                c.shape()
            )));
        }
        let cmd: ValveCommands = std::array::from_fn(|i| std::array::from_fn(|j| c[[i, j]]));
        let period = self.inner.control_period();
        let d = duration.unwrap_or(period);
        let n = (d / period).round();
        if !(n >= 1.0 && (n * period - d).abs() <= 1e-9 * d.max(period)) {
            return Err(PyValueError::new_err(format!(
                "duration: must be a positive whole number of control periods ({period} s)"
            )));
        }
        let mut left = n as u64;
        while left > 0 {
            let chunk = left.min(1000);
            let plant = &mut self.inner;
            py.detach(|| (0..chunk).try_for_each(|_| plant.step(&cmd)))
                .map_err(plant_error)?;
            left -= chunk;
            if py.check_signals().is_err() {
                return Err(PyKeyboardInterrupt::new_err(format!(
                    "stopped at t = {} s",
                    self.inner.time()
                )));
            }
        }
        Ok(())
    }

    /// The sensors: encoders `q` (2, 7), actuator `strokes` (2, 7), `pressures` (2, 7, 2) and the
    /// `wrist` wrenches (2, 6), each the wrench arm i applies to the object at {Ti} in {Ti} axes.
    fn measurements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.measurements();
        let d = PyDict::new(py);
        d.set_item(
            "q",
            Array2::from_shape_fn((2, DOF), |(i, j)| m.q[i][j]).into_pyarray(py),
        )?;
        d.set_item("strokes", rows(&m.strokes).into_pyarray(py))?;
        d.set_item(
            "pressures",
            Array3::from_shape_fn((2, DOF, 2), |(i, j, k)| m.pressures[i][j][k]).into_pyarray(py),
        )?;
        d.set_item(
            "wrist",
            Array2::from_shape_fn((2, 6), |(i, k)| m.wrist[i][k]).into_pyarray(py),
        )?;
        Ok(d)
    }

    /// The true state (for analysis): joint angles and rates, actuator states (pa, pb, spool
    /// position, spool velocity, spool reference, bristle, filtered speed), the object's position,
    /// quaternion (w, x, y, z) and twist (in {O} axes).
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.truth();
        let d = PyDict::new(py);
        d.set_item(
            "q",
            Array2::from_shape_fn((2, DOF), |(i, j)| s.arms[i].q[j]).into_pyarray(py),
        )?;
        d.set_item(
            "qd",
            Array2::from_shape_fn((2, DOF), |(i, j)| s.arms[i].qd[j]).into_pyarray(py),
        )?;
        d.set_item(
            "actuators",
            Array3::from_shape_fn((2, DOF, ActuatorState::LEN), |(i, j, k)| {
                s.arms[i].actuators[j].to_array()[k]
            })
            .into_pyarray(py),
        )?;
        d.set_item(
            "object_position",
            Array1::from_iter(s.object.position.iter().copied()).into_pyarray(py),
        )?;
        let q = s.object.orientation.quaternion();
        d.set_item(
            "object_quaternion",
            vec![q.w, q.i, q.j, q.k].into_pyarray(py),
        )?;
        d.set_item(
            "object_twist",
            Array1::from_iter(s.object.twist.iter().copied()).into_pyarray(py),
        )?;
        d.set_item("time", self.inner.time())?;
        Ok(d)
    }

    /// Replaces the state with a dict of the layout of `get_state()`.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
            state
                .get_item(key)?
                .ok_or_else(|| PyValueError::new_err(format!("{key}: missing")))
        };
        let q: PyReadonlyArray2<f64> = get("q")?.extract()?;
        let qd: PyReadonlyArray2<f64> = get("qd")?.extract()?;
        let act: PyReadonlyArray3<f64> = get("actuators")?.extract()?;
        let pos: PyReadonlyArray1<f64> = get("object_position")?.extract()?;
        let quat: PyReadonlyArray1<f64> = get("object_quaternion")?.extract()?;
        let tw: PyReadonlyArray1<f64> = get("object_twist")?.extract()?;
        let time: f64 = match state.get_item("time")? {
            Some(t) => t
                .extract()
                .map_err(|_| PyValueError::new_err("time: must be a number"))?,
            None => self.inner.time(),
        };
        let (q, qd, act) = (q.as_array(), qd.as_array(), act.as_array());
        for (key, shape, want) in [
            ("q", q.shape().to_vec(), vec![2, DOF]),
            ("qd", qd.shape().to_vec(), vec![2, DOF]),
            (
                "actuators",
                act.shape().to_vec(),
                vec![2, DOF, ActuatorState::LEN],
            ),
            ("object_position", pos.as_array().shape().to_vec(), vec![3]),
            (
                "object_quaternion",
                quat.as_array().shape().to_vec(),
                vec![4],
            ),
            ("object_twist", tw.as_array().shape().to_vec(), vec![6]),
        ] {
            if shape != want {
                return Err(PyValueError::new_err(format!(
                    "{key}: needs shape {want:?}, got {shape:?}"
                )));
            }
        }
        let vector =
            |a: &PyReadonlyArray1<f64>| -> PyResult<Vec<f64>> { Ok(a.as_slice()?.to_vec()) };
        let raw = RawState {
            q: std::array::from_fn(|i| std::array::from_fn(|j| q[[i, j]])),
            qd: std::array::from_fn(|i| std::array::from_fn(|j| qd[[i, j]])),
            actuators: std::array::from_fn(|i| {
                std::array::from_fn(|j| std::array::from_fn(|k| act[[i, j, k]]))
            }),
            object_position: vector(&pos)?.try_into().expect("shape checked"),
            object_quaternion: vector(&quat)?.try_into().expect("shape checked"),
            object_twist: vector(&tw)?.try_into().expect("shape checked"),
        };
        let s = PlantState::from_raw(&raw).map_err(plant_error)?;
        self.inner.set_state(&s, time).map_err(plant_error)
    }

    /// Analysis outputs: the true grasp wrenches (2, 6) from any engine; from the exact engine also
    /// the joint torques (2, 7) and the closure errors at position, velocity and acceleration level
    /// (each (2, 6)).
    fn true_outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let six = |v: &[nalgebra::Vector6<f64>; 2]| Array2::from_shape_fn((2, 6), |(i, k)| v[i][k]);
        d.set_item(
            "grasp_wrenches",
            six(&self.inner.truth().grasp_wrenches).into_pyarray(py),
        )?;
        // The closure residuals and joint torques are the exact engine's own outputs.
        let Some(exact) = self.inner.as_any().downcast_ref::<RigidPlant>() else {
            return Ok(d);
        };
        let o = exact.outputs();
        d.set_item("closure_error", six(&o.closure_error).into_pyarray(py))?;
        d.set_item(
            "closure_rate_error",
            six(&o.closure_rate_error).into_pyarray(py),
        )?;
        d.set_item(
            "closure_acceleration_residual",
            six(&o.closure_acceleration_residual).into_pyarray(py),
        )?;
        d.set_item(
            "joint_torques",
            Array2::from_shape_fn((2, DOF), |(i, j)| o.joint_torques[i][j]).into_pyarray(py),
        )?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Plant(t = {:.3} s)", self.inner.time())
    }
}
