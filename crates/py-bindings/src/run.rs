//! Bindings of the closed loops (`dualarm._core.Run`): the single-arm VDC run or the dual-arm PC
//! and CMC runs, advanced in chunks with the GIL released; the Python layer loops over chunks,
//! shows progress and handles Ctrl-C.

use crate::model::PyScenario;
use crate::value_error;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::metrics::TrackingMetrics;
use dualarm_sim::scenario::ControllerKind;
use dualarm_sim::single_arm_run::SingleArmRun;
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

enum Inner {
    Single(Box<SingleArmRun>),
    Dual(Box<DualArmRun>),
}

/// A closed-loop run of a scenario with the controller kind `vdc`, `pc` or `cmc`.
#[pyclass(name = "Run", module = "dualarm._core")]
pub(crate) struct PyRun {
    inner: Inner,
}

fn kind(name: &str) -> PyResult<ControllerKind> {
    match name {
        "vdc" => Ok(ControllerKind::Vdc),
        "pc" => Ok(ControllerKind::Pc),
        "cmc" => Ok(ControllerKind::Cmc),
        other => Err(value_error(format!(
            "controller: unknown kind {other:?} (expected \"vdc\", \"pc\" or \"cmc\")"
        ))),
    }
}

fn tracking(d: &Bound<'_, PyDict>, m: &TrackingMetrics, wall_s: f64) -> PyResult<()> {
    d.set_item("position_error_max_m", m.position_error_max_m)?;
    d.set_item("position_error_rms_m", m.position_error_rms_m)?;
    d.set_item("orientation_error_max_deg", m.orientation_error_max_deg)?;
    d.set_item("orientation_error_rms_deg", m.orientation_error_rms_deg)?;
    d.set_item("valve_saturation_fraction", m.valve_saturation_fraction)?;
    d.set_item("wall_s", wall_s)?;
    d.set_item(
        "position_error_step_window_max_m",
        m.position_error_step_window_max_m,
    )?;
    d.set_item(
        "position_error_max_excl_step_m",
        m.position_error_max_excl_step_m,
    )
}

impl PyRun {
    fn run(&self) -> &dyn ClosedLoop {
        match &self.inner {
            Inner::Single(r) => r.as_ref(),
            Inner::Dual(r) => r.as_ref(),
        }
    }
}

#[pymethods]
impl PyRun {
    /// Builds the plant and the controller of `scenario`; `controller` overrides the scenario's
    /// `controller.kind`.
    #[new]
    #[pyo3(signature = (scenario, controller = None))]
    fn new(py: Python<'_>, scenario: &PyScenario, controller: Option<&str>) -> PyResult<Self> {
        let s = scenario.inner();
        let k = controller.map(kind).transpose()?;
        let inner = py
            .detach(|| match k.unwrap_or(s.spec.controller.kind) {
                ControllerKind::Vdc => SingleArmRun::new(s).map(|r| Inner::Single(Box::new(r))),
                k => DualArmRun::new(s, Some(k)).map(|r| Inner::Dual(Box::new(r))),
            })
            .map_err(value_error)?;
        Ok(Self { inner })
    }

    /// The controller kind in effect.
    #[getter]
    fn controller(&self) -> &'static str {
        match &self.inner {
            Inner::Single(_) => "vdc",
            Inner::Dual(r) => r.kind().name(),
        }
    }

    /// Runs up to `ticks` more control periods with the GIL released; returns how many ran.
    fn advance(&mut self, py: Python<'_>, ticks: usize) -> usize {
        let run: &mut dyn ClosedLoop = match &mut self.inner {
            Inner::Single(r) => r.as_mut(),
            Inner::Dual(r) => r.as_mut(),
        };
        py.detach(|| run.advance(ticks))
    }

    /// Whether the scenario's duration has been run.
    #[getter]
    fn finished(&self) -> bool {
        self.run().finished()
    }

    /// Control periods of the whole run.
    #[getter]
    fn total_ticks(&self) -> usize {
        self.run().total_ticks()
    }

    /// Control periods run so far.
    #[getter]
    fn ticks(&self) -> usize {
        self.run().log().rows()
    }

    /// The plant failure that stopped the run (a message), or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.run().error().map(|e| e.to_string())
    }

    /// Wall-clock time spent running (s).
    #[getter]
    fn wall_s(&self) -> f64 {
        self.run().wall_s()
    }

    /// The true mass of what the controller estimates: the payload (vdc) or the object (kg).
    #[getter]
    fn true_mass(&self) -> f64 {
        match &self.inner {
            Inner::Single(r) => r.payload_mass(),
            Inner::Dual(r) => r.object_mass(),
        }
    }

    /// Every logged channel as an array of shape (ticks, width).
    fn log_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let log = self.run().log();
        for c in &log.channels {
            let a = Array2::from_shape_vec((log.rows(), c.width), c.data.clone())
                .map_err(value_error)?;
            d.set_item(c.name, a.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// The single-arm run's estimate bounds: a dict of (lower, upper) lists shaped as the logged
    /// estimates; empty for dual-arm runs.
    fn estimate_bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let Inner::Single(r) = &self.inner else {
            return Ok(d);
        };
        let c = r.controller();
        let body = |upper: bool| -> Vec<f64> {
            c.body_adaptation
                .iter()
                .flat_map(|a| (if upper { a.upper } else { a.lower }).as_slice().to_vec())
                .collect()
        };
        d.set_item("body_estimates", (body(false), body(true)))?;
        for (which, name) in [
            "friction_estimates",
            "cylinder_estimates",
            "valve_estimates",
        ]
        .iter()
        .enumerate()
        {
            let side = |upper: bool| -> Vec<f64> {
                c.actuators
                    .iter()
                    .flat_map(|a| {
                        let a = &a.adaptation;
                        let (lo, hi) = match which {
                            0 => (a.friction.lower.as_slice(), a.friction.upper.as_slice()),
                            1 => (a.cylinder.lower.as_slice(), a.cylinder.upper.as_slice()),
                            _ => (a.valve.lower.as_slice(), a.valve.upper.as_slice()),
                        };
                        (if upper { hi } else { lo }).to_vec()
                    })
                    .collect()
            };
            d.set_item(*name, (side(false), side(true)))?;
        }
        Ok(d)
    }

    /// The metrics of the ticks run so far (None before the first tick).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let d = PyDict::new(py);
        match &self.inner {
            Inner::Single(r) => {
                let Some(m) = r.metrics() else {
                    return Ok(None);
                };
                tracking(&d, &m, r.wall_s())?;
                d.set_item("payload_mass_estimate_final_kg", r.payload_mass_estimate())?;
                d.set_item("ramp_in_s", r.ramp_in_s())?;
            }
            Inner::Dual(r) => {
                let Some(m) = r.metrics() else {
                    return Ok(None);
                };
                tracking(&d, &m.tracking, r.wall_s())?;
                d.set_item("internal_force_max_n", m.internal_force_max_n)?;
                d.set_item("internal_moment_max_nm", m.internal_moment_max_nm)?;
                d.set_item("internal_force_rms_n", m.internal_force_rms_n)?;
                d.set_item("internal_moment_rms_nm", m.internal_moment_rms_nm)?;
                d.set_item("eta_force_max_n", m.eta_force_max_n)?;
                d.set_item("eta_moment_max_nm", m.eta_moment_max_nm)?;
                d.set_item("grasp_force_max_n", m.grasp_force_max_n)?;
                d.set_item("grasp_moment_max_nm", m.grasp_moment_max_nm)?;
                d.set_item("mass_estimate_final_kg", m.mass_estimate_final_kg)?;
                d.set_item(
                    "mass_estimate_mean_last2s_kg",
                    m.mass_estimate_mean_last2s_kg,
                )?;
                d.set_item("mass_estimate_error_pct", m.mass_estimate_error_pct)?;
                d.set_item("mass_converged", m.mass_converged)?;
                d.set_item(
                    "payload_mass_estimate_final_kg",
                    m.payload_mass_estimate_final_kg,
                )?;
                d.set_item("ramp_in_s", r.ramp_in_s())?;
            }
        }
        Ok(Some(d))
    }
}
