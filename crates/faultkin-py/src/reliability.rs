//! Reliability of k-out-of-n systems (PK section 2), wrapped by `faultkin.reliability`.

use faultkin::reliability as rel;
use pyo3::prelude::*;

use crate::errors::ok;

#[pyfunction]
pub fn _rel_series(py: Python<'_>, rs: Vec<f64>) -> PyResult<f64> {
    ok(py, rel::series(&rs))
}

/// PK eq. 3 for each module reliability in `r`.
#[pyfunction]
pub fn _rel_k_out_of_n_equal(
    py: Python<'_>,
    r: Vec<f64>,
    n: usize,
    m: usize,
) -> PyResult<Vec<f64>> {
    ok(
        py,
        r.iter().map(|&x| rel::k_out_of_n_equal(x, n, m)).collect(),
    )
}

/// Exact m-out-of-n reliability of unequal modules, one system per row of `rs` (rows × n).
#[pyfunction]
pub fn _rel_k_out_of_n(py: Python<'_>, rs: Vec<f64>, n: usize, m: usize) -> PyResult<Vec<f64>> {
    if n == 0 {
        return ok(py, Ok(vec![if m == 0 { 1.0 } else { 0.0 }; 1]));
    }
    ok(
        py,
        rs.chunks(n).map(|row| rel::k_out_of_n(row, m)).collect(),
    )
}

#[pyfunction]
pub fn _rel_relative(
    py: Python<'_>,
    r: Vec<f64>,
    n: usize,
    m: usize,
    n_base: usize,
) -> PyResult<Vec<f64>> {
    ok(
        py,
        r.iter()
            .map(|&x| rel::relative_reliability(x, n, m, n_base))
            .collect(),
    )
}

#[pyfunction]
pub fn _rel_crossover(py: Python<'_>, n: usize, m: usize, n_base: usize) -> PyResult<Option<f64>> {
    ok(py, rel::crossover(n, m, n_base))
}

#[pyfunction]
pub fn _rel_unreliability_coefficients(py: Python<'_>, n: usize, m: usize) -> PyResult<Vec<i128>> {
    ok(py, rel::unreliability_coefficients(n, m))
}

#[pyfunction]
pub fn _rel_system_at(
    py: Python<'_>,
    rates: Vec<f64>,
    m: usize,
    t: Vec<f64>,
) -> PyResult<Vec<f64>> {
    ok(
        py,
        t.iter()
            .map(|&x| rel::system_reliability_at(&rates, m, x))
            .collect(),
    )
}

#[pyfunction]
pub fn _rel_mttf(py: Python<'_>, rates: Vec<f64>, m: usize) -> PyResult<f64> {
    ok(py, rel::mttf(&rates, m))
}
