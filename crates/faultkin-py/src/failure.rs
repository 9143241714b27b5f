//! Failure modes as Python classes: `Calibration`, `Locked`, `FreeSwinging`, `JointErrors`.

use faultkin::failure::FailureSpec;
use faultkin::{batched, FailureMode, Robot};
use nalgebra::Vector3;
use pyo3::prelude::*;

use crate::convert::{batch_array, configs, vector3, FloatArray};
use crate::errors::{dimension, invalid, ok};
use crate::measures::check_whole_batch;
use crate::robot::PyRobot;
use crate::slices::{failure_rows, sliced};

/// The core failure mode of any failure object for a robot with `n` joints, resolved (by the
/// core's broadcasting rules, [`FailureSpec::resolve`]) from the object's own specification (no
/// intermediate copy: the single-call path).
pub fn mode(py: Python<'_>, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<FailureMode> {
    if let Ok(c) = obj.cast::<Locked>() {
        return ok(py, c.get().spec.resolve(n));
    }
    if let Ok(c) = obj.cast::<FreeSwinging>() {
        return ok(py, c.get().spec.resolve(n));
    }
    ok(py, extract(py, obj)?.resolve(n))
}

/// Reads any failure object as the core's specification.
pub fn extract(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<FailureSpec> {
    if let Ok(c) = obj.cast::<Calibration>() {
        return Ok(c.get().spec.clone());
    }
    if let Ok(c) = obj.cast::<Locked>() {
        return Ok(c.get().spec.clone());
    }
    if let Ok(c) = obj.cast::<FreeSwinging>() {
        return Ok(c.get().spec.clone());
    }
    if let Ok(c) = obj.cast::<JointErrors>() {
        return Ok(c.get().spec.clone());
    }
    let ty = obj
        .get_type()
        .name()
        .map(|s| s.to_string())
        .unwrap_or_default();
    Err(invalid(
        py,
        format!(
            "failure must be a faultkin.Calibration, Locked, FreeSwinging or JointErrors, got {ty}"
        ),
    ))
}

fn errors_impl<'py>(
    py: Python<'py>,
    spec: &FailureSpec,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = robot.inner.n();
    let c = configs(py, q, n)?;
    let mode = ok(py, spec.resolve(n))?;
    let r = &robot.inner;
    ok(py, check_whole_batch(r, &c.data, c.rows, &mode))?;
    let out = sliced(py, c.rows, |a, b| {
        let mode = failure_rows(&mode, n, a, b);
        batched::errors(r, &c.data[a * n..b * n], b - a, &mode)
    })?;
    batch_array(py, out, &c, &[n])
}

fn jacobian_impl<'py>(
    py: Python<'py>,
    spec: &FailureSpec,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = robot.inner.n();
    let c = configs(py, q, n)?;
    let mode = ok(py, spec.resolve(n))?;
    let r: &Robot = &robot.inner;
    ok(py, check_whole_batch(r, &c.data, c.rows, &mode))?;
    let out = sliced(py, c.rows, |a, b| {
        let mode = failure_rows(&mode, n, a, b);
        batched::error_jacobian(r, &c.data[a * n..b * n], b - a, &mode)
    })?;
    batch_array(py, out, &c, &[n, n])
}

macro_rules! failure_methods {
    ($ty:ident) => {
        #[pymethods]
        impl $ty {
            /// Error ``q̃_i`` of every joint i if that joint fails, (n,) for q (n,) or (N, n).
            fn errors<'py>(
                &self,
                py: Python<'py>,
                robot: PyRef<'py, PyRobot>,
                q: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, PyAny>> {
                errors_impl(py, &self.spec, &robot, q)
            }

            /// Jacobian ``[i, j] = ∂q̃_i/∂q_j``, (n, n) or (N, n, n).
            fn error_jacobian<'py>(
                &self,
                py: Python<'py>,
                robot: PyRef<'py, PyRobot>,
                q: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, PyAny>> {
                jacobian_impl(py, &self.spec, &robot, q)
            }

            fn __repr__(&self) -> String {
                self.repr()
            }
        }
    };
}

/// Calibration error: ``q̃_i = offsets[i]``, constant (EM section V.A). ``offsets`` is a scalar
/// (the same error for every joint) or (n,).
#[pyclass(module = "faultkin", frozen)]
pub struct Calibration {
    spec: FailureSpec,
}

#[pymethods]
impl Calibration {
    #[new]
    fn py_new(py: Python<'_>, offsets: &Bound<'_, PyAny>) -> PyResult<Self> {
        let a = FloatArray::extract(py, offsets, "offsets")?;
        if a.shape.len() > 1 || a.data.is_empty() {
            return Err(dimension(
                py,
                format!(
                    "offsets: expected a scalar or shape (n,), got {}",
                    a.shape_str()
                ),
            ));
        }
        Ok(Self {
            spec: FailureSpec::Calibration(a.data),
        })
    }

    /// The offsets given (a scalar is kept as one value).
    #[getter]
    fn offsets(&self) -> Vec<f64> {
        match &self.spec {
            FailureSpec::Calibration(v) => v.clone(),
            _ => vec![],
        }
    }
}

impl Calibration {
    fn repr(&self) -> String {
        format!("Calibration({:?})", self.offsets())
    }
}
failure_methods!(Calibration);

/// Locked joint: it stays at ``q_locked[i]`` while the command moves on,
/// ``q̃_i = q_locked_i − q_i``; ``q_locked`` is (n,).
#[pyclass(module = "faultkin", frozen)]
pub struct Locked {
    spec: FailureSpec,
}

#[pymethods]
impl Locked {
    #[new]
    fn py_new(py: Python<'_>, q_locked: &Bound<'_, PyAny>) -> PyResult<Self> {
        let a = FloatArray::extract(py, q_locked, "q_locked")?;
        if a.shape.len() != 1 {
            return Err(dimension(
                py,
                format!("q_locked: expected shape (n,), got {}", a.shape_str()),
            ));
        }
        Ok(Self {
            spec: FailureSpec::Locked(a.data),
        })
    }

    /// Where each joint locks, (n,).
    #[getter]
    fn q_locked(&self) -> Vec<f64> {
        match &self.spec {
            FailureSpec::Locked(v) => v.clone(),
            _ => vec![],
        }
    }
}

impl Locked {
    fn repr(&self) -> String {
        format!("Locked({:?})", self.q_locked())
    }
}
failure_methods!(Locked);

/// Free-swinging failure (EM section V.B): the failed joint loses torque while the healthy joints
/// hold. A revolute joint turns, along the shorter arc, until the centre of mass of the links it
/// carries is lowest along ``gravity`` (3,) (base frame, m/s²), stopping at a joint limit on that
/// arc; no torque means no motion. A prismatic joint slides along gravity's component to its
/// limit that way (an unbounded limit is an error).
#[pyclass(module = "faultkin", frozen)]
pub struct FreeSwinging {
    spec: FailureSpec,
}

#[pymethods]
impl FreeSwinging {
    #[new]
    #[pyo3(signature = (gravity = None))]
    fn py_new(py: Python<'_>, gravity: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let g = match gravity {
            Some(g) => vector3(py, g, "gravity")?,
            None => Vector3::new(0.0, 0.0, -9.81),
        };
        if g.iter().any(|v| !v.is_finite()) {
            return Err(crate::errors::raise(
                py,
                crate::errors::ErrorClass::NotFinite,
                format!("gravity must be finite, got {g:?}"),
            ));
        }
        Ok(Self {
            spec: FailureSpec::FreeSwinging(g),
        })
    }

    /// Gravity in the base frame, (3,).
    #[getter]
    fn gravity(&self) -> Vec<f64> {
        match &self.spec {
            FailureSpec::FreeSwinging(g) => g.as_slice().to_vec(),
            _ => vec![],
        }
    }
}

impl FreeSwinging {
    fn repr(&self) -> String {
        format!("FreeSwinging(gravity={:?})", self.gravity())
    }
}
failure_methods!(FreeSwinging);

/// User-supplied joint errors: ``errors`` (n,) or (N, n) (one row per configuration of a batch),
/// and optionally ``jacobian`` (n, n) or (N, n, n), ``[i, j] = ∂q̃_i/∂q_j``, needed by gradients.
#[pyclass(module = "faultkin", frozen)]
pub struct JointErrors {
    spec: FailureSpec,
}

#[pymethods]
impl JointErrors {
    #[new]
    #[pyo3(signature = (errors, jacobian = None))]
    fn py_new(
        py: Python<'_>,
        errors: &Bound<'_, PyAny>,
        jacobian: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let e = FloatArray::extract(py, errors, "errors")?;
        if e.shape.is_empty() || e.shape.len() > 2 {
            return Err(dimension(
                py,
                format!(
                    "errors: expected shape (n,) or (N, n), got {}",
                    e.shape_str()
                ),
            ));
        }
        let jac = match jacobian.filter(|j| !j.is_none()) {
            None => None,
            Some(j) => {
                let j = FloatArray::extract(py, j, "jacobian")?;
                let n = *e.shape.last().unwrap_or(&0);
                let mut want = e.shape.clone();
                want.push(n);
                if j.shape != want {
                    let w = FloatArray {
                        shape: want,
                        data: vec![],
                    }
                    .shape_str();
                    return Err(dimension(
                        py,
                        format!(
                            "jacobian: expected shape {w} to match errors {}, got {}",
                            e.shape_str(),
                            j.shape_str()
                        ),
                    ));
                }
                Some(j.data)
            }
        };
        Ok(Self {
            spec: FailureSpec::Given {
                shape: e.shape,
                errors: e.data,
                jacobian: jac,
            },
        })
    }
}

impl JointErrors {
    fn repr(&self) -> String {
        match &self.spec {
            FailureSpec::Given {
                shape, jacobian, ..
            } => format!(
                "JointErrors(shape={shape:?}, jacobian={})",
                jacobian.is_some()
            ),
            _ => "JointErrors()".into(),
        }
    }
}
failure_methods!(JointErrors);
