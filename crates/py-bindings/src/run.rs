//! Bindings of the closed loop (`dualarm._core.SingleArmRun`): the run advances in chunks with the
//! GIL released; the Python layer loops over chunks, shows progress and handles Ctrl-C.

use crate::model::PyScenario;
use crate::value_error;
use dualarm_sim::single_arm_run::SingleArmRun;
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The single-arm VDC closed loop of a scenario with `controller.kind = "vdc"`.
#[pyclass(name = "SingleArmRun", module = "dualarm._core")]
pub(crate) struct PySingleArmRun {
    inner: SingleArmRun,
}

#[pymethods]
impl PySingleArmRun {
    /// Builds the plant and the controller of `scenario`.
    #[new]
    fn new(py: Python<'_>, scenario: &PyScenario) -> PyResult<Self> {
        let s = scenario.inner();
        let inner = py.detach(|| SingleArmRun::new(s)).map_err(value_error)?;
        Ok(Self { inner })
    }

    /// Runs up to `ticks` more control periods with the GIL released; returns how many ran.
    fn advance(&mut self, py: Python<'_>, ticks: usize) -> usize {
        let run = &mut self.inner;
        py.detach(|| run.advance(ticks))
    }

    /// Whether the scenario's duration has been run.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// Control periods of the whole run.
    #[getter]
    fn total_ticks(&self) -> usize {
        self.inner.total_ticks()
    }

    /// Control periods run so far.
    #[getter]
    fn ticks(&self) -> usize {
        self.inner.log().rows()
    }

    /// The plant failure that stopped the run (a message), or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.inner.error().map(|e| e.to_string())
    }

    /// Wall-clock time spent running (s).
    #[getter]
    fn wall_s(&self) -> f64 {
        self.inner.wall_s()
    }

    /// The payload's true mass (kg).
    #[getter]
    fn payload_mass(&self) -> f64 {
        self.inner.payload_mass()
    }

    /// Every logged channel as an array of shape (ticks, width).
    fn log<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let log = self.inner.log();
        for c in &log.channels {
            let a = Array2::from_shape_vec((log.rows(), c.width), c.data.clone())
                .map_err(value_error)?;
            d.set_item(c.name, a.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// The estimates' bounds: a dict of (lower, upper) arrays shaped as the logged estimates.
    fn estimate_bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.controller();
        let d = PyDict::new(py);
        let flat =
            |f: &dyn Fn(usize) -> Vec<f64>, n: usize| -> Vec<f64> { (0..n).flat_map(f).collect() };
        let body = |upper: bool| {
            flat(
                &|b| {
                    let a = &c.body_adaptation[b];
                    (if upper { a.upper } else { a.lower }).as_slice().to_vec()
                },
                c.body_adaptation.len(),
            )
        };
        d.set_item("body_estimates", (body(false), body(true)))?;
        let act = |which: usize, upper: bool| {
            flat(
                &|j| {
                    let a = &c.actuators[j].adaptation;
                    let (lo, hi) = match which {
                        0 => (a.friction.lower.as_slice(), a.friction.upper.as_slice()),
                        1 => (a.cylinder.lower.as_slice(), a.cylinder.upper.as_slice()),
                        _ => (a.valve.lower.as_slice(), a.valve.upper.as_slice()),
                    };
                    (if upper { hi } else { lo }).to_vec()
                },
                c.actuators.len(),
            )
        };
        for (k, name) in [
            "friction_estimates",
            "cylinder_estimates",
            "valve_estimates",
        ]
        .iter()
        .enumerate()
        {
            d.set_item(*name, (act(k, false), act(k, true)))?;
        }
        Ok(d)
    }

    /// The shared metrics of the ticks run so far (None before the first tick).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(m) = self.inner.metrics() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("position_error_max_m", m.position_error_max_m)?;
        d.set_item("position_error_rms_m", m.position_error_rms_m)?;
        d.set_item("orientation_error_max_deg", m.orientation_error_max_deg)?;
        d.set_item("orientation_error_rms_deg", m.orientation_error_rms_deg)?;
        d.set_item("valve_saturation_fraction", m.valve_saturation_fraction)?;
        d.set_item("wall_s", self.inner.wall_s())?;
        d.set_item(
            "position_error_step_window_max_m",
            m.position_error_step_window_max_m,
        )?;
        d.set_item(
            "position_error_max_excl_step_m",
            m.position_error_max_excl_step_m,
        )?;
        d.set_item(
            "payload_mass_estimate_final_kg",
            self.inner.payload_mass_estimate(),
        )?;
        d.set_item("ramp_in_s", self.inner.ramp_in_s())?;
        Ok(Some(d))
    }
}
