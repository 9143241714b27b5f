//! The failure measures of EM sections II–IV.

use std::sync::atomic::{AtomicBool, Ordering};

use faultkin::{batched, simd, Phi};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{batch_array, batch_output, configs, vector3, BatchRows, Configs};
use crate::errors::{attached, detached, invalid, ok, raise, ErrorClass};
use crate::failure;
use crate::moments::PyMoments;
use crate::object_set::Objects;
use crate::robot::PyRobot;
use crate::slices::{failure_rows, sliced, sliced_into};

fn phi(py: Python<'_>, name: &str) -> PyResult<Phi> {
    ok(py, Phi::parse(name))
}

/// A 0-based joint or link index; anything but an int in `0..n` is an `InvalidArgumentError`
/// that names the argument (pyo3's own conversion would raise OverflowError or TypeError).
fn index(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<usize> {
    let ty = || {
        obj.get_type()
            .name()
            .map(|s| s.to_string())
            .unwrap_or_default()
    };
    let Ok(v) = obj.extract::<i64>() else {
        return Err(invalid(
            py,
            format!("{what} must be an integer index, got {}", ty()),
        ));
    };
    match usize::try_from(v) {
        Ok(u) if u < n => Ok(u),
        _ => Err(invalid(
            py,
            format!(
                "{what} = {v} is out of range for a robot with {n} joints (valid: 0..{})",
                n - 1
            ),
        )),
    }
}

/// The object's moments; `InvalidArgumentError` for anything else (None included).
fn moments_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<PyMoments> {
    obj.extract::<PyMoments>().map_err(|_| {
        let ty = obj
            .get_type()
            .name()
            .map(|s| s.to_string())
            .unwrap_or_default();
        invalid(py, format!("moments must be a faultkin.Moments, got {ty}"))
    })
}

/// What the per-point and per-object entry points read alike: the joint index `i`, the link
/// index `k`, the configurations, the failure mode and φ, checked as one batch.
struct ObjectCall {
    i: usize,
    k: usize,
    c: Configs,
    mode: faultkin::FailureMode,
    phi: Phi,
}

impl ObjectCall {
    fn read(
        py: Python<'_>,
        robot: &faultkin::Robot,
        q: &Bound<'_, PyAny>,
        (i, k): (&Bound<'_, PyAny>, &Bound<'_, PyAny>),
        failure: &Bound<'_, PyAny>,
        phi: &str,
    ) -> PyResult<Self> {
        let n = robot.n();
        let i = index(py, i, "i (joint index)", n)?;
        let k = index(py, k, "k (link index)", n)?;
        let c = configs(py, q, n)?;
        let mode = failure::mode(py, failure, n)?;
        let phi = self::phi(py, phi)?;
        ok(py, check_whole_batch(robot, &c.data, c.rows, &mode))?;
        Ok(Self { i, k, c, mode, phi })
    }

    /// `f(configurations, rows, failure rows)` over the batch in slices (Ctrl-C checked between
    /// them), as an array of `item` per configuration with the leading N dropped for one q.
    fn run<'py, F>(
        &self,
        py: Python<'py>,
        robot: &faultkin::Robot,
        item: &[usize],
        f: F,
    ) -> PyResult<Bound<'py, PyAny>>
    where
        F: Fn(&[f64], usize, &faultkin::FailureMode) -> faultkin::Result<Vec<f64>> + Sync,
    {
        let n = robot.n();
        let out = sliced(py, self.c.rows, |a, b| {
            f(
                &self.c.data[a * n..b * n],
                b - a,
                &failure_rows(&self.mode, n, a, b),
            )
        })?;
        batch_array(py, out, &self.c, item)
    }
}

/// Point error ``e_i`` (EM eq. 1): how far the point ``r`` (3,), fixed in the frame of link
/// index ``k``, moves when joint index ``i`` fails with ``failure``. ``phi`` is "path" (path
/// length with stationary healthy joints, eq. 2) or "euclidean" (distance, eq. 3); a prismatic
/// joint gives ``|q̃_i|`` whatever phi. Zero when ``i > k``. Returns a float for q (n,) or (N,)
/// for q (N, n). Indices are 0-based (joint ``i`` is the paper's joint i+1).
#[pyfunction]
#[pyo3(signature = (robot, q, i, k, r, failure, phi = "euclidean"))]
pub fn point_error<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    i: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    phi: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let rob = &robot.inner;
    let call = ObjectCall::read(py, rob, q, (i, k), failure, phi)?;
    let r = vector3(py, r, "r")?;
    call.run(py, rob, &[], |qs, rows, mode| {
        batched::point_error(rob, qs, rows, call.i, call.k, &r, mode, call.phi)
    })
}

/// Object measure ``o_i`` (EM eq. 6) of the object with ``moments`` on link index ``k`` for a
/// failure of joint index ``i``: the weighted integral of ``e_i²`` over the object, computed
/// without integration by eq. (14) (revolute) or (15) (prismatic). A float for q (n,), (N,) for
/// q (N, n).
#[pyfunction]
#[pyo3(signature = (robot, q, i, k, moments, failure, phi = "euclidean"))]
pub fn object_measure<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    i: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    moments: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    phi: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let rob = &robot.inner;
    let call = ObjectCall::read(py, rob, q, (i, k), failure, phi)?;
    let m = moments_arg(py, moments)?.inner;
    call.run(py, rob, &[], |qs, rows, mode| {
        batched::object_measure(rob, qs, rows, call.i, call.k, &m, mode, call.phi)
    })
}

/// Gradient ``∂o_i/∂q_j`` of :func:`object_measure` for all j (EM eqs. 16–21), including the
/// failure mode's ``∂q̃_i/∂q_j``: (n,) or (N, n).
#[pyfunction]
#[pyo3(signature = (robot, q, i, k, moments, failure, phi = "euclidean"))]
pub fn object_measure_gradient<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    i: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    moments: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    phi: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let rob = &robot.inner;
    let call = ObjectCall::read(py, rob, q, (i, k), failure, phi)?;
    let m = moments_arg(py, moments)?.inner;
    call.run(py, rob, &[rob.n()], |qs, rows, mode| {
        batched::object_measure_gradient(rob, qs, rows, call.i, call.k, &m, mode, call.phi)
    })
}

/// Multi-object measure ``ô_i`` for every joint at once (EM eq. 22): the sum over links k ≥ i of
/// the object measures of ``objects`` (a sequence of n Moments or None, entry k on link index k),
/// in O(n) per configuration. Returns (n,) for q (n,) or (N, n) for q (N, n); entry i is joint
/// index i (the paper's joint i+1).
///
/// Example::
///
///     >>> robot = faultkin.models.rrc_k1207i()
///     >>> objects = robot.link_objects("cylinders")
///     >>> faultkin.measures(robot, q, faultkin.FreeSwinging((-9.81, 0, 0)), objects, phi="path")
#[pyfunction]
#[pyo3(signature = (robot, q, failure, objects, phi = "euclidean"))]
pub fn measures<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    objects: &Bound<'py, PyAny>,
    phi: &str,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(measure_arrays(py, &robot, q, failure, objects, phi, false)?.0)
}

/// ô, and with `gradient` ∇ô (else `None`), as arrays: the entry points' one body. One
/// contiguous float64 configuration takes the single-call path (held GIL, no batch
/// conversion); anything else is read as a batch and run in slices on the SIMD kernel, which
/// writes straight into the arrays returned.
fn measure_arrays<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    objects: &Bound<'py, PyAny>,
    phi: &str,
    gradient: bool,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    let rob = &robot.inner;
    let n = rob.n();
    let mode = failure::mode(py, failure, n)?;
    let objs = Objects::read(py, objects, n)?;
    let (objs, p) = (objs.as_slice(), self::phi(py, phi)?);
    if let Some(q) = single_row(q, n) {
        return single_call(py, rob, &q, (&mode, objs, p), gradient);
    }
    let q = BatchRows::read(py, q, n)?;
    let (qs, (rows, single)) = (q.data()?, q.shape());
    // the configurations are checked a slice at a time, as they are copied (see the slices)
    ok(py, check_mode(rob, &mode, rows))?;
    let values = batch_output(py, (rows, single), &[n])?;
    let grads = match gradient {
        true => Some(batch_output(py, (rows, single), &[n, n])?),
        false => None,
    };
    {
        // fresh arrays that nothing else holds: the borrows cannot fail
        let mut v = values.try_readwrite()?;
        let mut g = match grads.as_ref() {
            Some(g) => Some(g.try_readwrite()?),
            None => None,
        };
        let v = v.as_slice_mut()?;
        let mut g = match g.as_mut() {
            Some(g) => Some(g.as_slice_mut()?),
            None => None,
        };
        let overflowed = AtomicBool::new(false);
        let run = |a: usize, b: usize, qs: &[f64], v: &mut [f64], g: Option<&mut [f64]>| {
            batched::check_batch_rows(rob, qs, b - a, a)?;
            let mode = failure_rows(&mode, n, a, b);
            if !simd::evaluate_into(rob, qs, b - a, &mode, objs, p, v, g)? {
                overflowed.store(true, Ordering::Relaxed);
            }
            Ok(())
        };
        let g_rows = g.as_deref_mut().map(|g| (n * n, g));
        sliced_into(py, (n, qs), (n, &mut *v), g_rows, run)?;
        if overflowed.into_inner() {
            // the kernel flags an overflow as it writes; this names the first one
            ok(py, batched::check_overflows(v, g.unwrap_or_default()))?;
        }
    }
    Ok((values.into_any(), grads.map(|g| g.into_any())))
}

/// Joints up to which a single call computes ô in a buffer on the stack.
const STACK_JOINTS: usize = 64;

/// ô (and ∇ô) of one configuration as arrays, computed with the GIL held: ô into a buffer on
/// the stack (a heap one beyond [`STACK_JOINTS`]), ∇ô into the vector the array then owns.
fn single_call<'py>(
    py: Python<'py>,
    rob: &faultkin::Robot,
    q: &[f64],
    (mode, objs, p): (&faultkin::FailureMode, &[faultkin::Moments], Phi),
    gradient: bool,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    let n = rob.n();
    let (mut stack, mut heap) = ([0.0; STACK_JOINTS], Vec::new());
    let v = if n <= STACK_JOINTS {
        &mut stack[..n]
    } else {
        heap.resize(n, 0.0);
        &mut heap[..]
    };
    let mut g = if gradient {
        vec![0.0; n * n]
    } else {
        Vec::new()
    };
    let grads = gradient.then_some(&mut g[..]);
    let finite = attached(py, || {
        simd::evaluate_into(rob, q, 1, mode, objs, p, v, grads)
    })?;
    if !finite {
        ok(py, batched::check_overflows(v, &g))?;
    }
    let g = match gradient {
        true => Some(PyArray1::from_vec(py, g).reshape([n, n])?.into_any()),
        false => None,
    };
    Ok((PyArray1::from_slice(py, v).into_any(), g))
}

/// The checks of a batch that name a row, run once on the whole batch before it is sliced
/// (inside a slice the row numbers would start again at 0).
pub(crate) fn check_whole_batch(
    robot: &faultkin::Robot,
    qs: &[f64],
    rows: usize,
    mode: &faultkin::FailureMode,
) -> faultkin::Result<()> {
    batched::check_batch(robot, qs, rows)?;
    check_mode(robot, mode, rows)
}

/// The failure mode checked against the robot and a batch of `rows` configurations.
fn check_mode(
    robot: &faultkin::Robot,
    mode: &faultkin::FailureMode,
    rows: usize,
) -> faultkin::Result<()> {
    mode.validate(robot)?;
    batched::check_failure_rows(mode, rows)
}

/// `q` when it is one contiguous float64 configuration (the single-call fast path); `None`
/// sends anything else through the general conversion. Copied out under the GIL rather than
/// borrowed: numpy's borrow tracking (a hash-map insert and remove per call) costs more than
/// copying n values.
fn single_row(q: &Bound<'_, PyAny>, n: usize) -> Option<Vec<f64>> {
    let arr = q.cast::<PyArray1<f64>>().ok()?;
    (arr.len() == n).then(|| arr.to_vec().ok()).flatten()
}

/// Gradients of :func:`measures`: ``[i, j] = ∂ô_i/∂q_j``, (n, n) or (N, n, n), in O(n²) per
/// configuration (EM eqs. 32–36), including the failure mode's ``∂q̃_i/∂q_j``.
#[pyfunction]
#[pyo3(signature = (robot, q, failure, objects, phi = "euclidean"))]
pub fn measures_gradient<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    objects: &Bound<'py, PyAny>,
    phi: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let (_, g) = measures_and_gradient(py, robot, q, failure, objects, phi)?;
    Ok(g)
}

/// ``(ô, ∂ô/∂q)`` together, sharing the work: ((n,), (n, n)) or ((N, n), (N, n, n)).
#[pyfunction]
#[pyo3(signature = (robot, q, failure, objects, phi = "euclidean"))]
pub fn measures_and_gradient<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    objects: &Bound<'py, PyAny>,
    phi: &str,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    match measure_arrays(py, &robot, q, failure, objects, phi, true)? {
        (v, Some(g)) => Ok((v, g)),
        _ => Err(raise(
            py,
            ErrorClass::Internal,
            "gradients asked for and not made",
        )),
    }
}

/// :func:`measures` (or, with ``gradient=True``, :func:`measures_and_gradient`) on the scalar
/// reference path of the core, one configuration at a time: the baseline of
/// benchmarks/measures.py (same arguments, same results to rounding).
#[pyfunction]
#[pyo3(signature = (robot, q, failure, objects, phi = "euclidean", gradient = false))]
pub fn _measures_scalar<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    q: &Bound<'py, PyAny>,
    failure: &Bound<'py, PyAny>,
    objects: &Bound<'py, PyAny>,
    phi: &str,
    gradient: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let rob = &robot.inner;
    let n = rob.n();
    let c = configs(py, q, n)?;
    let mode = failure::mode(py, failure, n)?;
    let objs = Objects::read(py, objects, n)?;
    let objs = objs.as_slice();
    let p = self::phi(py, phi)?;
    if !gradient {
        let out = detached(py, || {
            batched::measures_scalar(rob, &c.data, c.rows, &mode, objs, p)
        })?;
        return batch_array(py, out, &c, &[n]);
    }
    let (v, g) = detached(py, || {
        batched::measures_gradient_scalar(rob, &c.data, c.rows, &mode, objs, p)
    })?;
    let pair = (
        batch_array(py, v, &c, &[n])?,
        batch_array(py, g, &c, &[n, n])?,
    );
    Ok(pyo3::types::PyTuple::new(py, [pair.0, pair.1])?.into_any())
}
