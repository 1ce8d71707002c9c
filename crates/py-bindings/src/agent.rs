//! Bindings of a learning agent's steps (`dualarm._core.AgentSpec`, [`dualarm_sim::agent`]):
//! one run's step, or several runs' steps in threads with the GIL released.

use crate::convert;
use crate::run::PyRun;
use crate::{scenario_error, value_error};
use dualarm_model::DOF;
use dualarm_sim::agent::{self, ActionMode, AgentView, Bounds, Step, StepSpec, Weights};
use dualarm_sim::closed_loop::ClosedLoop;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// A view as (observation, truth, applied commands, measured η − η_opt).
pub(crate) type ViewArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

pub(crate) fn view_arrays<'py>(py: Python<'py>, v: &AgentView) -> ViewArrays<'py> {
    (
        convert::vector(py, &v.observation),
        convert::vector(py, &v.truth),
        convert::vector(py, &v.applied),
        convert::vector(py, &v.measured_excess),
    )
}

/// A step as (observation, truth, applied, reward, terms, terminated reason or None, truncated).
type StepTuple<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
    Bound<'py, PyArray1<f64>>,
    Option<String>,
    bool,
);

/// Several runs' steps stacked: (observations, truths, applied, rewards, terms, reasons,
/// truncated).
type StepsTuple<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<Option<String>>,
    Vec<bool>,
);

fn previous_commands(p: &[f64]) -> PyResult<[f64; 2 * DOF]> {
    p.try_into().map_err(|_| {
        value_error(format!(
            "previous: must have the 14 valve commands, got {}",
            p.len()
        ))
    })
}

/// How an agent's steps run and are scored: `action` ("residual" or "valves"),
/// `ticks_per_step` control periods per step, `residual_bound` (the residual's clip),
/// `weights` (w_p 1/m², w_o 1/rad², w_f 1/N², w_u), and the termination bounds
/// `max_position_error` (m) and `max_internal_force` (N) on the truth.
#[pyclass(name = "AgentSpec", module = "dualarm._core", frozen)]
pub(crate) struct PyAgentSpec {
    inner: StepSpec,
}

#[pymethods]
impl PyAgentSpec {
    #[new]
    #[pyo3(signature = (action, ticks_per_step, residual_bound, weights, max_position_error, max_internal_force))]
    fn new(
        action: &str,
        ticks_per_step: usize,
        residual_bound: f64,
        weights: [f64; 4],
        max_position_error: f64,
        max_internal_force: f64,
    ) -> PyResult<Self> {
        let mode = match action {
            "residual" => ActionMode::Residual {
                bound: residual_bound,
            },
            "valves" => ActionMode::Valves,
            other => {
                return Err(value_error(format!(
                    "action: must be \"residual\" or \"valves\", got {other:?}"
                )));
            }
        };
        let [position, orientation, internal, command_change] = weights;
        let inner = StepSpec {
            mode,
            ticks: ticks_per_step,
            weights: Weights {
                position,
                orientation,
                internal,
                command_change,
            },
            bounds: Bounds {
                position_error: max_position_error,
                internal_force: max_internal_force,
            },
        };
        inner.check().map_err(scenario_error)?;
        Ok(Self { inner })
    }

    /// One step of `run` (the GIL released): `action` (14 entries, arm-major) over the step's
    /// ticks, scored against the `previous` step's applied commands.
    fn step<'py>(
        &self,
        py: Python<'py>,
        mut run: PyRefMut<'py, PyRun>,
        action: PyReadonlyArray1<'py, f64>,
        previous: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<StepTuple<'py>> {
        let action = action.as_slice().map_err(value_error)?;
        let previous = previous_commands(previous.as_slice().map_err(value_error)?)?;
        let spec = &self.inner;
        let inner = &mut *run.inner;
        let s = py
            .detach(|| agent::step(inner, spec, action, &previous))
            .map_err(scenario_error)?;
        Ok(step_tuple(py, s))
    }

    /// One step of each of `runs` with its row of `actions` and of `previous`, the runs spread
    /// over `threads` threads with the GIL released; each run's step is the one `step` takes.
    /// An error names the run's index.
    #[pyo3(signature = (runs, actions, previous, threads = 2))]
    fn step_many<'py>(
        &self,
        py: Python<'py>,
        mut runs: Vec<PyRefMut<'py, PyRun>>,
        actions: PyReadonlyArray2<'py, f64>,
        previous: PyReadonlyArray2<'py, f64>,
        threads: usize,
    ) -> PyResult<StepsTuple<'py>> {
        let n = runs.len();
        let (actions, previous) = (actions.as_array(), previous.as_array());
        if actions.nrows() != n || previous.nrows() != n {
            return Err(value_error(format!(
                "actions: must have one row per run ({n}), got {} (previous: {})",
                actions.nrows(),
                previous.nrows()
            )));
        }
        let actions: Vec<Vec<f64>> = actions.rows().into_iter().map(|r| r.to_vec()).collect();
        let previous = previous
            .rows()
            .into_iter()
            .map(|r| previous_commands(&r.to_vec()))
            .collect::<PyResult<Vec<_>>>()?;
        let action_slices: Vec<&[f64]> = actions.iter().map(Vec::as_slice).collect();
        let mut inners: Vec<&mut Box<dyn ClosedLoop + Sync>> =
            runs.iter_mut().map(|r| &mut r.inner).collect();
        let spec = &self.inner;
        let steps =
            py.detach(|| agent::step_many(&mut inners, spec, &action_slices, &previous, threads));
        let steps = steps
            .into_iter()
            .enumerate()
            .map(|(i, s)| s.map_err(|e| scenario_error(format!("{e} (environment {i})"))))
            .collect::<PyResult<Vec<Step>>>()?;
        let stack = |f: &dyn Fn(&Step) -> &[f64]| convert::rows(py, steps.iter().map(f));
        Ok((
            stack(&|s| &s.view.observation)?,
            stack(&|s| &s.view.truth)?,
            stack(&|s| &s.view.applied)?,
            convert::vector(py, &steps.iter().map(|s| s.reward).collect::<Vec<_>>()),
            stack(&|s| &s.terms)?,
            steps.iter().map(|s| s.terminated.clone()).collect(),
            steps.iter().map(|s| s.truncated).collect(),
        ))
    }
}

fn step_tuple(py: Python<'_>, s: Step) -> StepTuple<'_> {
    (
        convert::vector(py, &s.view.observation),
        convert::vector(py, &s.view.truth),
        convert::vector(py, &s.view.applied),
        s.reward,
        convert::vector(py, &s.terms),
        s.terminated,
        s.truncated,
    )
}

/// The names of an agent's observation and of its truth ([`agent::observation_names`],
/// [`agent::truth_names`]).
#[pyfunction]
pub(crate) fn agent_names() -> (Vec<String>, Vec<String>) {
    (agent::observation_names(), agent::truth_names())
}
