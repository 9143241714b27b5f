//! Post-failure dexterity of a design at a batch of postures, wrapped by
//! `faultkin.design.measures.post_failure`.

use faultkin::post_failure as pf;
use pyo3::prelude::*;

use crate::robot::PyRobot;
use crate::tolerance::per_posture;

/// Post-failure dexterity, flat rows of `post_failure_width(C)` values; returns
/// (data, rows, single). The GIL is released while the core works.
#[pyfunction]
pub fn _post_failure(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    q: &Bound<'_, PyAny>,
    task: Vec<usize>,
    k: usize,
) -> PyResult<(Vec<f64>, usize, bool)> {
    per_posture(py, &robot, q, &task, |rob, qs, rows, task| {
        pf::post_failure(rob, qs, rows, task, k)
    })
}
