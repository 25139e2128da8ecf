//! The one-stride models: the deadbeat controllers and apex return maps of BHop
//! (22), (25)–(29) and SLIP (11), (12)–(16), as `stride deadbeat` and
//! `stride return-map`. `stride.bhop` and `stride.slip` re-export them.

use crate::errors::OrInvalid;
use crate::options;
use numpy::PyArray1;
use pyo3::prelude::*;
use stride_core::model::bhop::{self, BhopControl};
use stride_core::model::slip::{self, SlipControl, SlipLimits};
use stride_core::model::Params;

type Out<'py> = PyResult<Bound<'py, PyArray1<f64>>>;

/// The BHop deadbeat control (25)–(29): the `u = (dy, theta, k)` (m, rad, -)
/// whose stride from `from_apex` lands exactly on `to_apex` (world apexes
/// `(y, z, ydot)`), touching down and lifting off on flat ground at height
/// `ground` (m).
///
/// Raises:
///     InvalidInput: a target no stride can reach (the message says why).
#[pyfunction]
#[pyo3(signature = (from_apex, to_apex, ground = 0.0))]
pub fn bhop_deadbeat<'py>(
    py: Python<'py>,
    from_apex: [f64; 3],
    to_apex: [f64; 3],
    ground: f64,
) -> Out<'py> {
    let (a, b) = (
        options::apex("from_apex", from_apex)?,
        options::apex("to_apex", to_apex)?,
    );
    let h = options::coordinate("ground", ground)?;
    let u = bhop::deadbeat(&Params::default(), a, b, h).or_invalid()?;
    Ok(PyArray1::from_slice(py, &u.to_array()))
}

/// The BHop apex return map (22): the next apex `(y, z, ydot)` after one stride
/// from `apex` with control `u = (dy, theta, k)` on flat ground at `ground` (m).
///
/// Raises:
///     InvalidInput: a control or apex with no next apex (the message says why).
#[pyfunction]
#[pyo3(signature = (apex, u, ground = 0.0))]
pub fn bhop_return_map<'py>(py: Python<'py>, apex: [f64; 3], u: [f64; 3], ground: f64) -> Out<'py> {
    let a = options::apex("apex", apex)?;
    let h = options::coordinate("ground", ground)?;
    let next =
        bhop::apex_return_map(&Params::default(), a, BhopControl::from_array(u), h).or_invalid()?;
    Ok(PyArray1::from_slice(py, &next.to_array()))
}

/// The SLIP deadbeat control (12)–(16): `u = (theta_td, k_c, k_d)` (rad, N/m,
/// N/m) towards `to_apex` from `from_apex` on flat ground at `ground` (m): `k_d`
/// from the energy balance (12), `(theta_td, ln k_c)` solved on the true map. An
/// unreachable target above ground gets the best effort; check it with
/// `slip_return_map`.
///
/// Raises:
///     InvalidInput: a target below ground or a solve that fails.
#[pyfunction]
#[pyo3(signature = (from_apex, to_apex, ground = 0.0))]
pub fn slip_deadbeat<'py>(
    py: Python<'py>,
    from_apex: [f64; 3],
    to_apex: [f64; 3],
    ground: f64,
) -> Out<'py> {
    let (a, b) = (
        options::apex("from_apex", from_apex)?,
        options::apex("to_apex", to_apex)?,
    );
    let h = options::coordinate("ground", ground)?;
    let d = slip::deadbeat(&Params::default(), a, b, h, &SlipLimits::default()).or_invalid()?;
    Ok(PyArray1::from_slice(py, &d.u.to_array()))
}

/// The SLIP apex return map (11): the next apex after one stride from `apex` with
/// `u = (theta_td, k_c, k_d)` on flat ground at `ground` (m), stance (10)
/// integrated numerically.
///
/// Raises:
///     InvalidInput: a stride that does not reach a next apex (the message says
///         why: a fall, the body at the ground, no liftoff).
#[pyfunction]
#[pyo3(signature = (apex, u, ground = 0.0))]
pub fn slip_return_map<'py>(py: Python<'py>, apex: [f64; 3], u: [f64; 3], ground: f64) -> Out<'py> {
    let a = options::apex("apex", apex)?;
    let h = options::coordinate("ground", ground)?;
    let next =
        slip::apex_return_map(&Params::default(), a, SlipControl::from_array(u), h).or_invalid()?;
    Ok(PyArray1::from_slice(py, &next.to_array()))
}

/// Adds the model functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bhop_deadbeat, m)?)?;
    m.add_function(wrap_pyfunction!(bhop_return_map, m)?)?;
    m.add_function(wrap_pyfunction!(slip_deadbeat, m)?)?;
    m.add_function(wrap_pyfunction!(slip_return_map, m)?)?;
    Ok(())
}
