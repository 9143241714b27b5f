//! Built-in robots (wrapped by `faultkin.models`).

use faultkin::models;
use pyo3::prelude::*;

use crate::errors::ok;
use crate::robot::PyRobot;

#[pyfunction]
pub fn _rrc_k1207i(py: Python<'_>) -> PyResult<PyRobot> {
    Ok(PyRobot::from_core(ok(py, models::rrc_k1207i())?))
}

#[pyfunction]
pub fn _paredis_5dof(py: Python<'_>, a: f64, b: f64) -> PyResult<PyRobot> {
    Ok(PyRobot::from_core(ok(py, models::paredis_5dof(a, b))?))
}

#[pyfunction]
pub fn _paredis_8dof(py: Python<'_>, a: f64, b: f64) -> PyResult<PyRobot> {
    Ok(PyRobot::from_core(ok(py, models::paredis_8dof(a, b))?))
}

#[pyfunction]
pub fn _planar(py: Python<'_>, lengths: Vec<f64>) -> PyResult<PyRobot> {
    Ok(PyRobot::from_core(ok(py, models::planar(&lengths))?))
}
