//! The one conversion layer between the library's values and Python's: declarations, metrics and
//! timings as dicts, vectors, matrices, poses and logged channels as numpy arrays, and Python
//! arguments (arrays, lists, dicts, override values) as the fixed-size values the library takes.
//! The other modules call these and convert nothing themselves.

use crate::value_error;
use dualarm_model::{DOF, JointVector, Pose};
use dualarm_sim::log::ChannelSpec;
use dualarm_sim::metrics::{MetricSpec, MetricValue, Metrics};
use dualarm_sim::speed::Timing;
use nalgebra::{SMatrix, SVector};
use numpy::ndarray::{Array2, Array3, ArrayD, IxDyn};
use numpy::{Element, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A dict of `key => value` entries, each value converted as `PyDict::set_item` converts it;
/// a failed conversion returns from the calling function.
macro_rules! dict {
    ($py:expr, { $($key:expr => $value:expr),* $(,)? }) => {{
        let d = pyo3::types::PyDict::new($py);
        $(d.set_item($key, $value)?;)*
        d
    }};
}
pub(crate) use dict;

/// A channel's declaration: {"shape", "unit", "description"}.
pub(crate) fn channel_spec<'py>(
    py: Python<'py>,
    spec: &ChannelSpec,
) -> PyResult<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "shape" => spec.shape.to_vec(),
        "unit" => spec.unit,
        "description" => spec.description,
    }))
}

/// A metric's declaration: {"unit", "definition"}.
pub(crate) fn metric_spec<'py>(py: Python<'py>, spec: &MetricSpec) -> PyResult<Bound<'py, PyDict>> {
    Ok(dict!(py, { "unit" => spec.unit, "definition" => spec.definition }))
}

/// A run's metrics by key: numbers, counts, flags, and None where a metric is undefined.
pub(crate) fn metrics<'py>(py: Python<'py>, metrics: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (spec, value) in metrics.iter() {
        match value {
            MetricValue::Number(x) => d.set_item(spec.key, x)?,
            MetricValue::Count(n) => d.set_item(spec.key, n)?,
            MetricValue::Flag(b) => d.set_item(spec.key, b)?,
            MetricValue::Missing => d.set_item(spec.key, py.None())?,
        }
    }
    Ok(d)
}

/// A timing over repeated batches: {"median", "min", "max"}.
pub(crate) fn timing<'py>(py: Python<'py>, t: &Timing) -> PyResult<Bound<'py, PyDict>> {
    Ok(dict!(py, { "median" => t.median, "min" => t.min, "max" => t.max }))
}

/// Numbers as a 1-D array.
pub(crate) fn vector<'py, T: Element + Copy>(
    py: Python<'py>,
    values: &[T],
) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_slice(py, values)
}

/// A matrix as a 2-D array (row, column).
pub(crate) fn matrix<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// Rows of one length (one per arm, body or cylinder) as a 2-D array.
pub(crate) fn rows<'py, 'a>(
    py: Python<'py>,
    rows: impl IntoIterator<Item = &'a [f64]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<&[f64]> = rows.into_iter().collect();
    let width = rows.first().map_or(0, |r| r.len());
    Ok(Array2::from_shape_vec((rows.len(), width), rows.concat())
        .map_err(value_error)?
        .into_pyarray(py))
}

/// Vectors of one length (both arms' wrenches, twists or joint values) as the rows of a 2-D
/// array.
pub(crate) fn vectors<'py, const N: usize>(
    py: Python<'py>,
    vectors: &[SVector<f64, N>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    rows(py, vectors.iter().map(|v| v.as_slice()))
}

/// Matrices as a 3-D array (item, row, column).
pub(crate) fn matrices<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    items: impl IntoIterator<Item = SMatrix<f64, R, C>>,
) -> Bound<'py, PyArray3<f64>> {
    let items: Vec<_> = items.into_iter().collect();
    Array3::from_shape_fn((items.len(), R, C), |(k, i, j)| items[k][(i, j)]).into_pyarray(py)
}

/// Poses as their 4 × 4 homogeneous matrices, (n, 4, 4).
pub(crate) fn poses<'py>(py: Python<'py>, poses: &[Pose]) -> Bound<'py, PyArray3<f64>> {
    matrices(py, poses.iter().map(Pose::to_homogeneous))
}

/// Numbers in row-major order as an array of `shape`.
pub(crate) fn array<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    Ok(ArrayD::from_shape_vec(IxDyn(shape), data)
        .map_err(value_error)?
        .into_pyarray(py))
}

/// A logged channel's `rows` rows as an array of shape (rows, *spec.shape): the declaration
/// shapes the data on this side, so that no reader rebuilds it.
pub(crate) fn channel<'py>(
    py: Python<'py>,
    spec: &ChannelSpec,
    rows: usize,
    data: &[f64],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let shape: Vec<usize> = std::iter::once(rows)
        .chain(spec.shape.iter().copied())
        .collect();
    array(py, &shape, data.to_vec())
}

/// The (R, C) array `name` as a matrix; a `ValueError` naming it when its shape differs.
pub(crate) fn fixed_matrix<const R: usize, const C: usize>(
    name: &str,
    a: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<SMatrix<f64, R, C>> {
    let v = a.as_array();
    if v.shape() != [R, C] {
        return Err(PyValueError::new_err(format!(
            "{name}: needs shape ({R}, {C}), got {:?}",
            v.shape()
        )));
    }
    Ok(SMatrix::<f64, R, C>::from_fn(|i, j| v[[i, j]]))
}

/// The N numbers `name` as a vector; a `ValueError` naming it when there are more or fewer.
pub(crate) fn fixed_vector<const N: usize>(name: &str, v: &[f64]) -> PyResult<SVector<f64, N>> {
    if v.len() != N {
        return Err(PyValueError::new_err(format!(
            "{name}: needs {N} values, got {}",
            v.len()
        )));
    }
    Ok(SVector::<f64, N>::from_column_slice(v))
}

/// The entry `key` of `dict`; a `ValueError` naming it when it is missing.
pub(crate) fn required<'py>(dict: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    dict.get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("{key}: missing")))
}

/// The N numbers `key` of `dict` as a vector, zeros when the caller leaves them out.
pub(crate) fn optional_vector<const N: usize>(
    dict: &Bound<'_, PyDict>,
    key: &str,
) -> PyResult<SVector<f64, N>> {
    match dict.get_item(key)? {
        Some(v) => fixed_vector::<N>(key, &v.extract::<Vec<f64>>()?),
        None => Ok(SVector::zeros()),
    }
}

/// The joint values `name`: seven finite numbers.
pub(crate) fn joints(name: &str, v: Vec<f64>) -> PyResult<JointVector> {
    if v.len() != DOF || v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: needs {DOF} finite values, got {}",
            v.len()
        )));
    }
    Ok(JointVector::from_vec(v))
}

/// How deep a Python value may nest lists and dicts (a scenario needs four levels).
const MAX_DEPTH: usize = 64;

/// A Python value as a TOML value: bool, int, float, str, and lists or dicts of them, nested at
/// most [`MAX_DEPTH`] deep (which also stops a list or dict that contains itself).
pub(crate) fn to_toml(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    to_toml_at(v, 0)
}

fn to_toml_at(v: &Bound<'_, PyAny>, depth: usize) -> Result<toml::Value, String> {
    if depth > MAX_DEPTH {
        return Err(format!(
            "nests lists or dicts deeper than {MAX_DEPTH} levels (one that contains itself?)"
        ));
    }
    let text = |e: PyErr| e.to_string();
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract::<bool>().map_err(text)?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract::<i64>().map_err(text)?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract::<f64>().map_err(text)?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract::<String>().map_err(text)?));
    }
    if !v.is_instance_of::<PyList>() && v.hasattr("tolist").map_err(text)? {
        // numpy scalars and arrays: their Python equivalents (int, float, bool, nested lists).
        return to_toml_at(&v.call_method0("tolist").map_err(text)?, depth);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.extract().map_err(text)?;
        return items
            .iter()
            .map(|x| to_toml_at(x, depth + 1))
            .collect::<Result<_, _>>()
            .map(toml::Value::Array);
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(
                k.extract::<String>().map_err(text)?,
                to_toml_at(&x, depth + 1)?,
            );
        }
        return Ok(toml::Value::Table(t));
    }
    Err(format!(
        "cannot be set from a {}",
        v.get_type().name().map_err(|e| e.to_string())?
    ))
}
