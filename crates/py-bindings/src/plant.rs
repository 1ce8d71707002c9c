//! Bindings of the dual-arm environment (`dualarm.Plant`).

use crate::convert::{self, dict, required, rows, vector, vectors};
use crate::model::PyScenario;
use crate::scenario_error;
use dualarm_hydraulics::ActuatorState;
use dualarm_model::DOF;
use dualarm_model::ValveCommands;
use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_plant::error::PlantError;
use dualarm_plant::state::{PlantState, RawState};
use dualarm_sim::setup::plant::environment;
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The simulated dual-arm environment (Python class `Plant`).
#[pyclass(name = "Plant", module = "dualarm._core")]
pub(crate) struct PyPlant {
    inner: Box<dyn Environment>,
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

    /// The sensors: encoders `q` (2, 7), actuator `strokes` (2, 7), `pressures` (2, 7, 2), the
    /// `wrist` wrenches (2, 6), each the wrench arm i applies to the object at {Ti} in {Ti} axes,
    /// and the `supply` pressure transducer's reading (Pa, absolute; a float: one for the machine).
    fn measurements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.measurements();
        let pressures: Vec<f64> = m.pressures.as_flattened().as_flattened().to_vec();
        Ok(dict!(py, {
            "q" => vectors(py, &m.q)?,
            "strokes" => rows(py, m.strokes.iter().map(|s| s.as_slice()))?,
            "pressures" => convert::array(py, &[2, DOF, 2], pressures)?,
            "wrist" => vectors(py, &m.wrist)?,
            "supply" => m.supply,
        }))
    }

    /// The true state (for analysis): joint angles and rates, actuator states (pa, pb, spool
    /// position, spool velocity, spool reference, bristle, filtered speed), the object's position,
    /// quaternion (w, x, y, z) and twist (in {O} axes).
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.truth();
        let actuators: Vec<f64> = s
            .arms
            .iter()
            .flat_map(|arm| arm.actuators.iter().flat_map(|a| a.to_array()))
            .collect();
        let q = s.object.orientation.quaternion();
        Ok(dict!(py, {
            "q" => rows(py, s.arms.iter().map(|arm| arm.q.as_slice()))?,
            "qd" => rows(py, s.arms.iter().map(|arm| arm.qd.as_slice()))?,
            "actuators" => convert::array(py, &[2, DOF, ActuatorState::LEN], actuators)?,
            "object_position" => vector(py, s.object.position.as_slice()),
            "object_quaternion" => vector(py, &[q.w, q.i, q.j, q.k]),
            "object_twist" => vector(py, s.object.twist.as_slice()),
            "time" => self.inner.time(),
        }))
    }

    /// Replaces the state with a dict of the layout of `get_state()`.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let get = |key: &str| required(state, key);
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
        let d = dict!(py, { "grasp_wrenches" => vectors(py, &self.inner.truth().grasp_wrenches)? });
        // The closure residuals and joint torques are the exact engine's own outputs.
        let Some(exact) = self.inner.as_any().downcast_ref::<RigidPlant>() else {
            return Ok(d);
        };
        let o = exact.outputs();
        d.set_item("closure_error", vectors(py, &o.closure_error)?)?;
        d.set_item("closure_rate_error", vectors(py, &o.closure_rate_error)?)?;
        d.set_item(
            "closure_acceleration_residual",
            vectors(py, &o.closure_acceleration_residual)?,
        )?;
        d.set_item("joint_torques", vectors(py, &o.joint_torques)?)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Plant(t = {:.3} s)", self.inner.time())
    }
}
