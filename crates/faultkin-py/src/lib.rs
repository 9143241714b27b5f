//! `faultkin._core`: thin PyO3 bindings of the faultkin core. They convert and validate
//! arguments, release the GIL around the core's work and map its errors onto
//! `faultkin.errors`; no mathematics lives here.

// Python argument names follow the papers (T, S, I).
#![allow(non_snake_case)]

use pyo3::prelude::*;

mod convert;
mod errors;
mod failure;
mod measures;
mod models;
mod moments;
mod robot;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<moments::PyMoments>()?;
    m.add_class::<failure::Calibration>()?;
    m.add_class::<failure::Locked>()?;
    m.add_class::<failure::FreeSwinging>()?;
    m.add_class::<failure::JointErrors>()?;
    m.add_function(wrap_pyfunction!(measures::point_error, m)?)?;
    m.add_function(wrap_pyfunction!(measures::object_measure, m)?)?;
    m.add_function(wrap_pyfunction!(measures::object_measure_gradient, m)?)?;
    m.add_function(wrap_pyfunction!(measures::measures, m)?)?;
    m.add_function(wrap_pyfunction!(measures::measures_gradient, m)?)?;
    m.add_function(wrap_pyfunction!(measures::measures_and_gradient, m)?)?;
    m.add_function(wrap_pyfunction!(models::_rrc_k1207i, m)?)?;
    m.add_function(wrap_pyfunction!(models::_paredis_5dof, m)?)?;
    m.add_function(wrap_pyfunction!(models::_paredis_8dof, m)?)?;
    m.add_function(wrap_pyfunction!(models::_planar, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
