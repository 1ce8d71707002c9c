//! Bindings of the closed loops (`dualarm._core.Run`): the single-arm VDC run or the dual-arm PC
//! and CMC runs, advanced in chunks with the GIL released; the Python layer loops over chunks,
//! shows progress and handles Ctrl-C.

use crate::convert::{self, dict};
use crate::model::PyScenario;
use crate::{scenario_error, value_error};
use dualarm_sim::closed_loop::{ClosedLoop, ValveOverride};
use dualarm_sim::linearize::LinearizeOptions;
use dualarm_sim::snapshot::Snapshot;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A closed-loop run of a scenario under a controller of the registry: the single arm's `vdc` or
/// a dual-arm one (`pc`, `pc-adaptive`, `cmc`).
#[pyclass(name = "Run", module = "dualarm._core")]
pub(crate) struct PyRun {
    pub(crate) inner: Box<dyn ClosedLoop + Sync>,
}

#[pymethods]
impl PyRun {
    /// Builds the plant and the controller of `scenario`; `controller` overrides the scenario's
    /// `controller.kind`.
    #[new]
    #[pyo3(signature = (scenario, controller = None))]
    fn new(py: Python<'_>, scenario: &PyScenario, controller: Option<&str>) -> PyResult<Self> {
        let setup = scenario.setup();
        py.detach(|| dualarm_sim::closed_loop::run(setup, controller))
            .map(|inner| Self { inner })
            .map_err(scenario_error)
    }

    /// The controller in effect.
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.controller_name()
    }

    /// Simulated time at the start of the next tick (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Everything that decides the run's future (its log's rows aside): restored, the run
    /// continues bit for bit as it would have from here.
    fn snapshot(&self) -> PySnapshot {
        PySnapshot {
            inner: self.inner.snapshot(),
        }
    }

    /// Sets the run to `snapshot`, one of this run's (or of a run of the same scenario and
    /// controller): the log drops the rows after its tick where it still holds them.
    fn restore(&mut self, snapshot: &PySnapshot) -> PyResult<()> {
        self.inner.restore(&snapshot.inner).map_err(value_error)
    }

    /// Adds `residual` (14 entries, arm by arm) to the controller's commands before the valves'
    /// clip, from the next tick on; an entry exactly zero leaves its command untouched, bit for
    /// bit.
    fn set_residual(&mut self, residual: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let v = residual.as_slice().map_err(value_error)?.to_vec();
        self.inner
            .set_valve_override(ValveOverride::Offset(v))
            .map_err(scenario_error)
    }

    /// Holds the valve commands `commands` (14 entries, arm by arm, clipped to ±1) from the next
    /// tick on; the controller runs on, unheard.
    fn hold_valves(&mut self, commands: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let v = commands.as_slice().map_err(value_error)?.to_vec();
        self.inner
            .set_valve_override(ValveOverride::Hold(v))
            .map_err(scenario_error)
    }

    /// Gives the valves the controller's commands again (no residual, nothing held).
    fn release_valves(&mut self) -> PyResult<()> {
        self.inner
            .set_valve_override(ValveOverride::Controller)
            .map_err(scenario_error)
    }

    /// What a learning agent sees now, without copying the log: (observation, truth, the last
    /// tick's applied valve commands, η − η_opt from the measured wrist wrenches), named by
    /// `agent_names()`. A ScenarioError for a single-arm run.
    #[allow(clippy::type_complexity)]
    fn agent_view<'py>(&self, py: Python<'py>) -> PyResult<crate::agent::ViewArrays<'py>> {
        let v = dualarm_sim::agent::view(&*self.inner).map_err(scenario_error)?;
        Ok(crate::agent::view_arrays(py, &v))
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
        self.inner.log().ticks()
    }

    /// The failure that stopped the run (a message), or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.inner.error().map(|e| e.to_string())
    }

    /// Where and when the run stopped: {"time", "arm", "joint", "quantity", "value",
    /// "reason"} (arm and joint 0-based or None), or None while it has not.
    #[getter]
    fn stop<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(e) = self.inner.error() else {
            return Ok(None);
        };
        Ok(Some(dict!(py, {
            "time" => e.time,
            "arm" => e.arm,
            "joint" => e.joint,
            "quantity" => e.quantity,
            "value" => e.value,
            "reason" => &e.reason,
        })))
    }

    /// Wall-clock time spent running (s).
    #[getter]
    fn wall_s(&self) -> f64 {
        self.inner.wall_s()
    }

    /// The true mass of what the controller estimates: the payload (vdc) or the object (kg).
    #[getter]
    fn true_mass(&self) -> f64 {
        self.inner.true_mass()
    }

    /// What went wrong without stopping the run, one sentence each.
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings()
    }

    /// Every logged channel as an array of shape (rows, *shape), its declared shape
    /// (`channel_info`): (rows,) for one number per tick, (rows, 2, 7) for both arms' joints.
    fn log_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let log = self.inner.log();
        for (spec, data) in log.channels() {
            d.set_item(spec.name, convert::channel(py, spec, log.rows(), data)?)?;
        }
        Ok(d)
    }

    /// Forgets the rows kept so far (a caller streaming the log has written `log_arrays`
    /// elsewhere), so that the log in use holds one chunk; the ticks count on.
    fn clear_log(&mut self) {
        self.inner.record_mut().log.clear_rows();
    }

    /// Every logged channel's declaration: name -> {"shape", "unit", "description"}, as the
    /// entries of `dualarm.channel_info()`.
    fn channel_info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (spec, _) in self.inner.log().channels() {
            d.set_item(spec.name, convert::channel_spec(py, spec)?)?;
        }
        Ok(d)
    }

    /// The single-arm run's estimate bounds: estimate channel -> (lower, upper), each array
    /// of the channel's declared shape; empty for dual-arm runs.
    fn estimate_bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let log = self.inner.log();
        for b in self.inner.estimate_bounds() {
            let (spec, _) = log
                .find(b.name)
                .ok_or_else(|| value_error(format!("{}: no such channel", b.name)))?;
            let bounds = (
                convert::array(py, spec.shape, b.lower)?,
                convert::array(py, spec.shape, b.upper)?,
            );
            d.set_item(b.name, bounds)?;
        }
        Ok(d)
    }

    /// The metrics of the ticks run so far (None before the first tick).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.inner
            .metrics()
            .map(|m| convert::metrics(py, &m))
            .transpose()
    }
}

/// One whole closed-loop run of `controller` on `scenario` (GIL released), timed: µs per tick.
/// The speed report pairs each MuJoCo timing with one of these.
#[pyfunction]
#[pyo3(signature = (scenario, controller = "cmc"))]
pub(crate) fn closed_loop_tick_us(
    py: Python<'_>,
    scenario: &PyScenario,
    controller: &str,
) -> PyResult<f64> {
    let setup = scenario.setup();
    let (wall, ticks) = py
        .detach(|| dualarm_sim::speed::timed_run(setup, controller))
        .map_err(scenario_error)?;
    Ok(1e6 * wall / ticks.max(1) as f64)
}

/// `n` plant periods, controller ticks or closed-loop ticks (`what`: "plant_period",
/// "control_tick", "closed_loop_tick") of `controller` on `scenario`, each set up afresh: what
/// `dualarm bench --instructions` has callgrind count (GIL released).
#[pyfunction]
#[pyo3(signature = (scenario, controller, what, n))]
pub(crate) fn instruction_batch(
    py: Python<'_>,
    scenario: &PyScenario,
    controller: &str,
    what: &str,
    n: usize,
) -> PyResult<()> {
    let what = dualarm_sim::speed::Counted::parse(what).map_err(scenario_error)?;
    let setup = scenario.setup();
    py.detach(|| dualarm_sim::speed::instruction_batch(setup, controller, what, n))
        .map_err(scenario_error)
}

/// The speed report's timings of `controller` on `scenario` (GIL released): per controller tick,
/// plant period and closed-loop tick, the median, smallest and largest over `repeats` batches
/// (µs), whole runs over `runs` (s), the real-time factor and the evaluations per period.
#[pyfunction]
#[pyo3(signature = (scenario, controller = "cmc", repeats = 7, runs = 3))]
pub(crate) fn speed_report<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    controller: &str,
    repeats: usize,
    runs: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = scenario.setup();
    let r = py
        .detach(|| dualarm_sim::speed::report(setup, controller, repeats, runs))
        .map_err(scenario_error)?;
    Ok(dict!(py, {
        "control_tick_us" => convert::timing(py, &r.control_tick_us)?,
        "plant_period_us" => convert::timing(py, &r.plant_period_us)?,
        "closed_loop_tick_us" => convert::timing(py, &r.closed_loop_tick_us)?,
        "run_s" => convert::timing(py, &r.run_s)?,
        "realtime_factor" => r.realtime_factor,
        "evaluations_per_period" => r.evaluations_per_period,
        "engine" => &r.engine,
        "ticks" => r.ticks,
    }))
}

/// A closed loop's state at one tick (`Run.snapshot()`): the continuous states as a vector with
/// one name per entry, and the rest (generators, counters, bookkeeping) kept whole for a restore.
#[pyclass(name = "Snapshot", module = "dualarm._core", frozen)]
pub(crate) struct PySnapshot {
    inner: Snapshot,
}

#[pymethods]
impl PySnapshot {
    /// The tick it was taken at (ticks run before it).
    #[getter]
    fn tick(&self) -> usize {
        self.inner.tick()
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The continuous states in SI units, in the order of `names`.
    #[getter]
    fn vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, &self.inner.vector())
    }

    /// One name per entry of `vector` (`arm1.J2.p_a`, `object.rotation[x]`, `cmc.theta_O[0]`).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.names()
    }

    /// What is not in the vector, as name -> text (the tick, the log's counts, what the copy
    /// holds besides the vector).
    #[getter]
    fn discrete<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, value) in self.inner.discrete() {
            d.set_item(name, value)?;
        }
        Ok(d)
    }

    /// A copy whose continuous states are `vector` (as `vector` orders them); the entries equal
    /// to this snapshot's bit for bit are left as they are.
    fn with_vector(&self, vector: PyReadonlyArray1<'_, f64>) -> PyResult<Self> {
        let v = vector.as_slice().map_err(value_error)?;
        self.inner
            .with_vector(v)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// Every value that decides the run's future beyond its scenario as exact bits, to save:
    /// (names, words as uint64). A ValueError for an engine whose state cannot be saved (naming
    /// `plant.engine`) or a run stopped by a failure.
    fn bits<'py>(&self, py: Python<'py>) -> PyResult<(Vec<String>, Bound<'py, PyArray1<u64>>)> {
        let (names, words) = self.inner.bits().map_err(value_error)?;
        Ok((names, convert::vector(py, &words)))
    }

    /// This snapshot (of a run built anew from a scenario) with saved `bits` of a run of the
    /// same scenario and controller: restored, the run continues as that one. A ValueError,
    /// naming the first entry that differs, for the bits of another run.
    fn with_bits(&self, names: Vec<String>, words: PyReadonlyArray1<'_, u64>) -> PyResult<Self> {
        let w = words.as_slice().map_err(value_error)?;
        self.inner
            .with_bits(&names, w)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    fn __len__(&self) -> usize {
        self.inner.vector().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Snapshot(tick={}, time={:.3} s, {} states)",
            self.inner.tick(),
            self.inner.time(),
            self.inner.vector().len()
        )
    }
}

/// The loop of `scenario` under `controller` (`"none"`: the environment alone, its commands
/// held) linearised about its snapshot at the tick nearest `at` (s), with the GIL released:
/// {"A" (n × n, one control period, on the snapshot vector in SI units), "B" (n × 14, the valve
/// commands), "C" (the outputs × n), "G" (the closure's constraints × n), "names", "inputs",
/// "outputs", "constraints", "kinks" ([(name, why, asymmetry)]), "u0", "x0", "steps", "period",
/// "at", "controller", "wall_s"}.
#[pyfunction]
#[pyo3(signature = (scenario, controller = None, at = 1.5, relative_step = 1e-6, threads = 2))]
pub(crate) fn linearize<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    controller: Option<&str>,
    at: f64,
    relative_step: f64,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = scenario.setup();
    let options = LinearizeOptions {
        relative_step,
        threads,
    };
    let m = py
        .detach(|| dualarm_sim::linearize::linearize(setup, controller, at, &options))
        .map_err(scenario_error)?;
    let (p, q, k) = (m.outputs.len(), m.inputs.len(), m.constraints.len());
    let kinks: Vec<(String, &str, f64)> = m
        .kinks
        .into_iter()
        .map(|k| (k.name, k.why, k.asymmetry))
        .collect();
    Ok(dict!(py, {
        "A" => convert::array(py, &[m.n, m.n], m.a)?,
        "B" => convert::array(py, &[m.n, q], m.b)?,
        "C" => convert::array(py, &[p, m.n], m.c)?,
        "G" => convert::array(py, &[k, m.n], m.closure)?,
        "names" => m.names,
        "inputs" => m.inputs,
        "outputs" => m.outputs,
        "constraints" => m.constraints,
        "kinks" => kinks,
        "u0" => convert::vector(py, &m.u0),
        "x0" => convert::vector(py, &m.x0),
        "steps" => convert::vector(py, &m.steps),
        "period" => m.period,
        "at" => m.at,
        "controller" => m.controller,
        "wall_s" => m.wall_s,
    }))
}
