//! Reduced-order derivatives and local fault tolerance (PK 3, 4.1), wrapped by
//! `faultkin.tolerance`.

use faultkin::tolerance as tol;
use pyo3::prelude::*;

use crate::convert::configs;
use crate::errors::{detached, ok};
use crate::robot::PyRobot;

/// Failure sets of all k-RODs (0-based joint indices, lexicographic).
#[pyfunction]
pub fn _failure_sets(n: usize, k: usize) -> Vec<Vec<usize>> {
    tol::subsets(n, k)
}

/// Unit normal of the motion plane of a planar arm, or None.
#[pyfunction]
pub fn _planar_normal(robot: PyRef<'_, PyRobot>) -> Option<[f64; 3]> {
    tol::planar_normal(&robot.inner).map(|u| [u.x, u.y, u.z])
}

/// ROD Jacobians, flat: (rows, C, m, n - k) row-major; returns (data, rows, single).
#[pyfunction]
pub fn _rod_jacobians(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    q: &Bound<'_, PyAny>,
    task: Vec<usize>,
    k: usize,
) -> PyResult<(Vec<f64>, usize, bool)> {
    let rob = robot.inner.clone();
    let c = configs(py, q, rob.n())?;
    ok(py, tol::check_rows(&task))?;
    let data = detached(py, || tol::rod_jacobians(&rob, &c.data, c.rows, &task, k))?;
    Ok((data, c.rows, c.single))
}

/// Local fault tolerance, flat rows of `lft_width(C)` values; returns (data, rows, single).
#[pyfunction]
pub fn _local_fault_tolerance(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    q: &Bound<'_, PyAny>,
    task: Vec<usize>,
    k: usize,
    tol: f64,
) -> PyResult<(Vec<f64>, usize, bool)> {
    let rob = robot.inner.clone();
    let c = configs(py, q, rob.n())?;
    let data = detached(py, || {
        tol::local_fault_tolerance(&rob, &c.data, c.rows, &task, k, tol)
    })?;
    Ok((data, c.rows, c.single))
}
