//! Reduced-order derivatives and local fault tolerance (PK 3, 4.1), wrapped by
//! `faultkin.tolerance`.

use faultkin::task_space::{planar_normal, Task};
use faultkin::tolerance as tol;
use pyo3::prelude::*;

use crate::convert::configs;
use crate::errors::{detached, ok};
use crate::ik::task_rows;
use crate::robot::PyRobot;

/// Failure sets of all k-RODs (0-based joint indices, lexicographic).
#[pyfunction]
pub fn _failure_sets(py: Python<'_>, n: usize, k: usize) -> PyResult<Vec<Vec<usize>>> {
    ok(py, tol::subsets(n, k))
}

/// Unit normal of the motion plane of a planar arm, or None.
#[pyfunction]
pub fn _planar_normal(robot: PyRef<'_, PyRobot>) -> Option<[f64; 3]> {
    planar_normal(&robot.inner).map(|u| [u.x, u.y, u.z])
}

/// The rows of `[vx, vy, vz, wx, wy, wz]` of the task `"position"` or `"pose"` for this robot
/// (a planar arm in the xy plane: `[0, 1]` and `[0, 1, 5]`).
#[pyfunction]
pub fn _task_rows(py: Python<'_>, robot: PyRef<'_, PyRobot>, task: &str) -> PyResult<Vec<usize>> {
    Ok(ok(py, Task::for_robot(&robot.inner, task))?.rows().to_vec())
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
    per_posture(py, &robot, q, &task, |rob, qs, rows, task| {
        tol::rod_jacobians(rob, qs, rows, task, k)
    })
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
    per_posture(py, &robot, q, &task, |rob, qs, rows, task| {
        tol::local_fault_tolerance(rob, qs, rows, task, k, tol)
    })
}

/// `f(robot, q, rows, task)` on the configurations `q` and the task rows `task`, with the GIL
/// released: the flat per-posture results of the ROD, local-fault-tolerance and post-failure
/// entry points, returned as (data, rows, single).
pub(crate) fn per_posture<F>(
    py: Python<'_>,
    robot: &PyRobot,
    q: &Bound<'_, PyAny>,
    task: &[usize],
    f: F,
) -> PyResult<(Vec<f64>, usize, bool)>
where
    F: FnOnce(&faultkin::Robot, &[f64], usize, &Task) -> faultkin::Result<Vec<f64>> + Send,
{
    let rob = &robot.inner;
    let c = configs(py, q, rob.n())?;
    let task = task_rows(py, task)?;
    let data = detached(py, || f(rob, &c.data, c.rows, &task))?;
    Ok((data, c.rows, c.single))
}
