//! Thin PyO3 bindings: module `dualarm._core`. All logic lives in the library crates; this layer
//! converts arguments and results (through `convert`, its one conversion module), maps errors
//! to `ValueError` and releases the GIL around long runs.

mod agent;
mod catalogue;
mod convert;
mod hydraulics;
mod model;
mod plant;
mod run;
mod vdc;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Any error with a message that names its field becomes a `ValueError`.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A scenario that does not load, as `dualarm.errors.ScenarioError`: a `ValueError` whose message
/// starts with the dotted key, and a `dualarm.Error`.
pub(crate) fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    let message = e.to_string();
    Python::attach(|py| {
        py.import("dualarm.errors")
            .and_then(|m| m.getattr("ScenarioError"))
            .and_then(|class| class.call1((message.clone(),)))
            .map_or_else(|_| PyValueError::new_err(message), PyErr::from_value)
    })
}

/// The `dualarm._core` extension module (`dualarm._core_v3` when built for x86-64-v3).
#[pymodule]
#[cfg_attr(feature = "x86-64-v3", pyo3(name = "_core_v3"))]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The v3 build stands in for `dualarm._core` (python/dualarm/_native.py): its functions take
    // that module's name, so that a pickled one names the module every install provides.
    #[cfg(feature = "x86-64-v3")]
    m.setattr("__name__", "dualarm._core")?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The instruction set the module was compiled for; the package loads the best one the CPU runs.
    m.add(
        "__build__",
        if cfg!(feature = "x86-64-v3") {
            "x86-64-v3"
        } else {
            "portable"
        },
    )?;
    // Empty when the extension was not built from a git checkout.
    m.add("__git_revision__", env!("DUALARM_GIT_REVISION"))?;
    // Whether the checkout had uncommitted changes to tracked files at build time (None: unknown).
    let dirty = match env!("DUALARM_GIT_DIRTY") {
        "true" => Some(true),
        "false" => Some(false),
        _ => None,
    };
    m.add("__git_dirty__", dirty)?;
    m.add_class::<hydraulics::PyCylinderParams>()?;
    m.add_class::<model::PyScenario>()?;
    m.add_class::<model::PyArmModel>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<run::PyRun>()?;
    m.add_class::<run::PySnapshot>()?;
    m.add_class::<agent::PyAgentSpec>()?;
    for f in [
        wrap_pyfunction!(vdc::u_transform, m)?,
        wrap_pyfunction!(vdc::body_regressor, m)?,
        wrap_pyfunction!(vdc::body_parameters, m)?,
        wrap_pyfunction!(vdc::projection, m)?,
        wrap_pyfunction!(vdc::internal_wrench, m)?,
        wrap_pyfunction!(vdc::grasp_wrenches, m)?,
        wrap_pyfunction!(vdc::optimal_internal_wrench, m)?,
        wrap_pyfunction!(vdc::cylinder_regressor, m)?,
        wrap_pyfunction!(vdc::valve_regressor, m)?,
        wrap_pyfunction!(vdc::inverse_valve_map, m)?,
        wrap_pyfunction!(vdc::object_controller_tick, m)?,
    ] {
        m.add_function(f)?;
    }
    m.add_function(wrap_pyfunction!(catalogue::metric_info, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue::channel_info, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue::scenario_keys, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue::fault_cases, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue::fault_combinations, m)?)?;
    m.add_function(wrap_pyfunction!(run::speed_report, m)?)?;
    m.add_function(wrap_pyfunction!(run::closed_loop_tick_us, m)?)?;
    m.add_function(wrap_pyfunction!(run::instruction_batch, m)?)?;
    m.add_function(wrap_pyfunction!(run::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(agent::agent_names, m)?)?;
    m.add_function(wrap_pyfunction!(hydraulics::nu, m)?)?;
    m.add_function(wrap_pyfunction!(hydraulics::flow_coefficient, m)?)?;
    m.add_function(wrap_pyfunction!(hydraulics::cylinder_derivative, m)?)?;
    m.add_function(wrap_pyfunction!(hydraulics::simulate_cylinder, m)?)?;
    m.add_function(wrap_pyfunction!(hydraulics::linearize_cylinder, m)?)?;
    Ok(())
}
