//! numpy arrays from the library's vectors.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyList;

/// `rows` as an `(n, N)` float64 array.
pub fn rows<'py, const N: usize>(py: Python<'py>, rows: &[[f64; N]]) -> Bound<'py, PyArray2<f64>> {
    Array2::from(rows.to_vec()).into_pyarray(py)
}

/// `v` as a 1-D array.
pub fn column<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    v.into_pyarray(py)
}

/// A numpy structured array of `n` records with `fields` (name, dtype, column):
/// each column an array of `n` rows (or `n × k` for a `(k,)` field).
pub fn structured<'py>(
    py: Python<'py>,
    n: usize,
    fields: Vec<(&str, &str, Bound<'py, PyAny>)>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let spec = PyList::empty(py);
    for (name, dtype, col) in &fields {
        let shape = col.getattr("shape")?;
        if shape.len()? > 1 {
            spec.append((name, dtype, (shape.get_item(1)?,)))?;
        } else {
            spec.append((name, dtype))?;
        }
    }
    let dtype = np.call_method1("dtype", (spec,))?;
    let out = np.call_method1("zeros", (n, dtype))?;
    for (name, _, col) in fields {
        out.set_item(name, col)?;
    }
    Ok(out)
}
