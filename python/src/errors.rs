//! The exceptions: `stride.Error`, the base of every error stride raises, and
//! `stride.InvalidInput`, raised for bad input, which is also a `ValueError`. Both
//! carry the Rust error's message.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};
use std::fmt::Display;

pyo3::create_exception!(
    stride,
    Error,
    PyException,
    "The base class of every error stride raises."
);

static INVALID_INPUT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// `stride.InvalidInput(stride.Error, ValueError)`, made once: pyo3's exceptions
/// have a single base, so the type is built with Python's `type`.
pub fn invalid_input_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let ty = INVALID_INPUT.get_or_try_init(py, || -> PyResult<Py<PyType>> {
        let ns = PyDict::new(py);
        ns.set_item("__module__", "stride")?;
        ns.set_item(
            "__doc__",
            "Bad input: a value out of range, a malformed terrain, an unreachable goal. \
             A stride.Error and a ValueError; the message is the Rust error's.",
        )?;
        let bases = (py.get_type::<Error>(), py.get_type::<PyValueError>());
        let t = py
            .import("builtins")?
            .getattr("type")?
            .call1(("InvalidInput", bases, ns))?;
        Ok(t.cast_into::<PyType>()?.unbind())
    })?;
    Ok(ty.bind(py))
}

/// A `stride.InvalidInput` with `msg`.
pub fn invalid(msg: impl Display) -> PyErr {
    let msg = msg.to_string();
    Python::attach(|py| match invalid_input_type(py) {
        Ok(t) => PyErr::from_type(t.clone(), msg),
        Err(e) => e,
    })
}

/// `?` on a Rust result: its error as `stride.InvalidInput` with its message.
pub trait OrInvalid<T> {
    /// The value, or the error as a Python exception.
    fn or_invalid(self) -> PyResult<T>;
}

impl<T, E: Display> OrInvalid<T> for Result<T, E> {
    fn or_invalid(self) -> PyResult<T> {
        self.map_err(invalid)
    }
}
