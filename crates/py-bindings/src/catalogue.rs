//! Bindings of what a user looks up without running: metrics, log channels and controllers.

use crate::convert::{self, dict};
use dualarm_sim::catalogue;
use dualarm_sim::controllers::REGISTRY;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Every metric a run can report: key -> {"unit", "definition", "runs"}.
#[pyfunction]
pub(crate) fn metric_info(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for l in catalogue::metrics() {
        let e = convert::metric_spec(py, l.spec)?;
        e.set_item("runs", l.runs)?;
        d.set_item(l.spec.key, e)?;
    }
    Ok(d)
}

/// Every log channel a run can write: name -> a list of its declarations, each
/// {"shape", "unit", "description", "runs"} (one arm's runs and both arms' shape some alike).
#[pyfunction]
pub(crate) fn channel_info(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for l in catalogue::channels() {
        let e = convert::channel_spec(py, l.spec)?;
        e.set_item("runs", l.runs)?;
        if let Some(list) = d.get_item(l.spec.name)? {
            list.call_method1("append", (e,))?;
        } else {
            d.set_item(l.spec.name, vec![e])?;
        }
    }
    Ok(d)
}

/// Every controller a run can use: name -> one line (`vdc` runs one arm; the others both).
#[pyfunction]
pub(crate) fn controllers(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for e in REGISTRY {
        d.set_item(e.name, e.description)?;
    }
    Ok(d)
}

/// Every scenario key: a list of {"key", "type", "unit", "default", "range", "meaning"}.
#[pyfunction]
pub(crate) fn scenario_keys(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    dualarm_sim::scenario::keys::KEYS
        .iter()
        .map(|k| {
            Ok(dict!(py, {
                "key" => k.path,
                "type" => k.kind,
                "unit" => k.unit,
                "default" => k.default,
                "range" => k.range.describe(),
                "meaning" => k.meaning,
            }))
        })
        .collect()
}

/// The built-in fault cases: a list of (name, the TOML of one `[[faults]]` entry).
#[pyfunction]
pub(crate) fn fault_cases() -> Vec<(&'static str, &'static str)> {
    dualarm_sim::faults::CASES.to_vec()
}

/// The built-in combinations of two fault cases at once: a list of their case names.
#[pyfunction]
pub(crate) fn fault_combinations() -> Vec<[&'static str; 2]> {
    dualarm_sim::faults::COMBINATIONS.to_vec()
}
