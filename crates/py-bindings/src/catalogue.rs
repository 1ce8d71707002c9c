//! Bindings of what a user looks up without running: metrics, log channels and controllers.

use dualarm_sim::catalogue;
use dualarm_sim::controllers::REGISTRY;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Every metric a run can report: key -> {"unit", "definition", "runs"}.
#[pyfunction]
pub(crate) fn metric_info(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for l in catalogue::metrics() {
        let e = PyDict::new(py);
        e.set_item("unit", l.spec.unit)?;
        e.set_item("definition", l.spec.definition)?;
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
        let e = PyDict::new(py);
        e.set_item("shape", l.spec.shape.to_vec())?;
        e.set_item("unit", l.spec.unit)?;
        e.set_item("description", l.spec.description)?;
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
            let e = PyDict::new(py);
            e.set_item("key", k.path)?;
            e.set_item("type", k.kind)?;
            e.set_item("unit", k.unit)?;
            e.set_item("default", k.default)?;
            e.set_item("range", k.range.describe())?;
            e.set_item("meaning", k.meaning)?;
            Ok(e)
        })
        .collect()
}

/// The built-in fault cases: a list of (name, the TOML of one `[[faults]]` entry).
#[pyfunction]
pub(crate) fn fault_cases() -> Vec<(&'static str, &'static str)> {
    dualarm_sim::faults::CASES.to_vec()
}
