//! # stride-py
//!
//! The Python module `stride` (native part `stride._stride`): plan, run, sweep and
//! stream terrain into an online planner from Python, results as numpy arrays.
//! Every function calls the library functions the `stride` CLI calls
//! (`stride_sim::experiment`), with the CLI's defaults, so results are the CLI's.

mod arrays;
mod errors;
mod models;
mod online;
mod options;
mod plan;
mod policy;
mod run;
mod setup;
mod sweep;
mod terrain;

use pyo3::prelude::*;

/// The native module; `stride/__init__.py` re-exports it.
#[pymodule]
fn _stride(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add("InvalidInput", errors::invalid_input_type(py)?)?;
    m.add_class::<terrain::PyTerrain>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_class::<run::PyRunResult>()?;
    m.add_class::<sweep::PySweepResult>()?;
    m.add_class::<online::PyOnlinePlanner>()?;
    m.add_function(wrap_pyfunction!(terrain::course, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add("FAILURE_NAMES", sweep::failure_names(py)?)?;
    models::register(m)?;
    Ok(())
}
