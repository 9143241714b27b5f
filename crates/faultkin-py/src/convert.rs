//! Conversions between Python values and the core's plain slices. Validation of shapes lives
//! here so every message names the argument.

use nalgebra::{IsometryMatrix3, Matrix3, Matrix4, Rotation3, Translation3, Vector3};
use numpy::{
    IntoPyArray, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;

use crate::errors::{dimension, invalid, to_py};

/// A float64 array read from any array-like: its shape and its values in C order.
pub struct FloatArray {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

impl FloatArray {
    /// Reads `obj` (a numpy array, list, tuple or scalar) as float64, naming `what` on failure.
    pub fn extract(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Self> {
        if let Ok(arr) = obj.cast::<PyArrayDyn<f64>>() {
            let ro = arr.readonly();
            let shape = ro.shape().to_vec();
            // as_slice() also accepts Fortran order, whose memory order is not C order
            let data = match ro.as_slice() {
                Ok(s) if arr.is_c_contiguous() => s.to_vec(),
                _ => ro.as_array().iter().copied().collect(),
            };
            return Ok(Self { shape, data });
        }
        let np = py.import("numpy")?;
        // numpy would drop the imaginary part with only a warning: a silent wrong number (an
        // object numpy cannot read at all fails in asarray below, with its own message)
        let complex = np.call_method1("iscomplexobj", (obj,));
        if complex.is_ok_and(|c| c.is_truthy().unwrap_or(false)) {
            return Err(invalid(
                py,
                format!("{what} must be real numbers, got complex values"),
            ));
        }
        // numpy would parse strings ("1.5" becomes 1.5): refuse them as the wrappers do
        let kind = np
            .call_method1("asarray", (obj,))
            .and_then(|a| a.getattr("dtype")?.getattr("kind")?.extract::<String>());
        if kind.is_ok_and(|k| k == "U" || k == "S") {
            return Err(invalid(
                py,
                format!("{what} must be an array of numbers, got strings"),
            ));
        }
        let converted = np
            .call_method1("asarray", (obj, "float64"))
            .map_err(|e| invalid(py, format!("{what} must be an array of numbers: {e}")))?;
        let arr = converted
            .cast::<PyArrayDyn<f64>>()
            .map_err(|_| invalid(py, format!("{what} must be an array of numbers")))?;
        let ro = arr.readonly();
        Ok(Self {
            shape: ro.shape().to_vec(),
            data: ro.as_array().iter().copied().collect(),
        })
    }

    pub fn shape_str(&self) -> String {
        let dims: Vec<String> = self.shape.iter().map(|d| d.to_string()).collect();
        if dims.len() == 1 {
            format!("({},)", dims[0])
        } else {
            format!("({})", dims.join(", "))
        }
    }
}

/// A batch of configurations: `rows` of `n` values, and whether the input was a single (n,) row.
pub struct Configs {
    pub data: Vec<f64>,
    pub rows: usize,
    pub single: bool,
}

/// Reads `q` of shape (n,) or (N, n).
pub fn configs(py: Python<'_>, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Configs> {
    let a = FloatArray::extract(py, obj, "q")?;
    match a.shape.as_slice() {
        [m] if *m == n => Ok(Configs {
            data: a.data,
            rows: 1,
            single: true,
        }),
        [rows, m] if *m == n => Ok(Configs {
            data: a.data,
            rows: *rows,
            single: false,
        }),
        _ => Err(dimension(
            py,
            format!(
                "q: expected shape ({n},) or (N, {n}) for a robot with {n} joints, got {}",
                a.shape_str()
            ),
        )),
    }
}

/// The configurations of a batch as given: borrowed from a C-contiguous float64 array of shape
/// (N, n), to be read under the GIL only (a slice at a time, see `slices::sliced_into`), or
/// converted into a copy (any other array-like).
pub enum BatchRows<'py> {
    Borrowed(PyReadonlyArray2<'py, f64>),
    Converted(Configs),
}

impl<'py> BatchRows<'py> {
    /// Reads `q` of shape (n,) or (N, n), borrowing it where it can.
    pub fn read(py: Python<'py>, q: &Bound<'py, PyAny>, n: usize) -> PyResult<Self> {
        if let Ok(arr) = q.cast::<PyArray2<f64>>() {
            if arr.is_c_contiguous() && arr.shape()[1] == n {
                if let Ok(borrowed) = arr.try_readonly() {
                    return Ok(Self::Borrowed(borrowed));
                }
            }
        }
        configs(py, q, n).map(Self::Converted)
    }

    /// The values, row after row.
    pub fn data(&self) -> PyResult<&[f64]> {
        match self {
            Self::Borrowed(a) => Ok(a.as_slice()?),
            Self::Converted(c) => Ok(&c.data),
        }
    }

    /// The number of rows, and whether the input was one (n,) configuration.
    pub fn shape(&self) -> (usize, bool) {
        match self {
            Self::Borrowed(a) => (a.shape()[0], false),
            Self::Converted(c) => (c.rows, c.single),
        }
    }
}

/// Reads an array of exactly `shape`.
pub fn fixed(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
    shape: &[usize],
) -> PyResult<Vec<f64>> {
    let a = FloatArray::extract(py, obj, what)?;
    if a.shape != shape {
        let want = FloatArray {
            shape: shape.to_vec(),
            data: vec![],
        }
        .shape_str();
        return Err(dimension(
            py,
            format!("{what}: expected shape {want}, got {}", a.shape_str()),
        ));
    }
    Ok(a.data)
}

pub fn vector3(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let v = fixed(py, obj, what, &[3])?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

pub fn matrix3(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix3<f64>> {
    let v = fixed(py, obj, what, &[3, 3])?;
    Ok(Matrix3::from_row_slice(&v))
}

/// A rigid transform from a (4, 4) homogeneous matrix; rejects non-rigid ones.
pub fn transform(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<IsometryMatrix3<f64>> {
    let v = fixed(py, obj, what, &[4, 4])?;
    transform_from_rows(py, &v, what)
}

/// A rigid transform from 16 row-major values.
pub fn transform_from_rows(
    py: Python<'_>,
    v: &[f64],
    what: &str,
) -> PyResult<IsometryMatrix3<f64>> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(crate::errors::raise(
            py,
            crate::errors::ErrorClass::NotFinite,
            format!("{what} must be finite (entry {i} is {})", v[i]),
        ));
    }
    let m = Matrix4::from_row_slice(v);
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let orth = (r.transpose() * r - Matrix3::identity()).abs().max();
    let bottom =
        (m[(3, 0)].abs() + m[(3, 1)].abs() + m[(3, 2)].abs() + (m[(3, 3)] - 1.0).abs()) > 1e-9;
    if orth > 1e-6 || r.determinant() < 0.0 || bottom {
        return Err(invalid(
            py,
            format!("{what} is not a rigid homogeneous transform (rotation error {orth:.1e})"),
        ));
    }
    let t = Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
    Ok(IsometryMatrix3::from_parts(
        t,
        Rotation3::from_matrix_unchecked(r),
    ))
}

/// Wraps `data` as a numpy array of `shape`.
pub fn array<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let flat = data.into_pyarray(py);
    Ok(flat.reshape(shape.to_vec())?.into_any())
}

/// Wraps a batch result: per-row shape `item`, with the leading N dropped for single inputs.
pub fn batch_array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    c: &Configs,
    item: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let shape = batch_shape(c.rows, c.single, item);
    if shape.is_empty() {
        return Ok(pyo3::types::PyFloat::new(py, data[0]).into_any());
    }
    array(py, data, &shape)
}

/// The shape of a batch result: `item` per row, after N unless the input was one configuration.
fn batch_shape(rows: usize, single: bool, item: &[usize]) -> Vec<usize> {
    let mut shape = Vec::with_capacity(item.len() + 1);
    if !single {
        shape.push(rows);
    }
    shape.extend_from_slice(item);
    shape
}

/// An array in the shape of a batch result (see [`batch_array`]) for the core to write every
/// value of; its contents are unset until then (a zero fill would be one more pass over the
/// memory). The array is numpy's own allocation (for large ones numpy asks for transparent
/// huge pages, so that first writes fault a page per 2 MiB, not per 4 KiB), and one that does
/// not fit is an `AllocationError` naming the batch's results, like the core's.
pub fn batch_output<'py>(
    py: Python<'py>,
    (rows, single): (usize, bool),
    item: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let shape = batch_shape(rows, single, item);
    let empty = py.import("numpy")?.getattr("empty")?;
    match empty.call1((shape.clone(),)) {
        Ok(a) => Ok(a.cast_into::<PyArrayDyn<f64>>()?),
        Err(e) if e.is_instance_of::<PyMemoryError>(py) => {
            let failed = faultkin::FaultkinError::AllocationFailed {
                what: "the batch's results".into(),
                count: shape.iter().map(|&d| d as u128).product(),
            };
            Err(to_py(py, failed))
        }
        Err(e) => Err(e),
    }
}

pub fn vec3_array<'py>(py: Python<'py>, v: &Vector3<f64>) -> PyResult<Bound<'py, PyAny>> {
    array(py, v.as_slice().to_vec(), &[3])
}

pub fn mat3_array<'py>(py: Python<'py>, m: &Matrix3<f64>) -> PyResult<Bound<'py, PyAny>> {
    let mut v = Vec::with_capacity(9);
    for r in 0..3 {
        for c in 0..3 {
            v.push(m[(r, c)]);
        }
    }
    array(py, v, &[3, 3])
}

pub fn transform_array<'py>(
    py: Python<'py>,
    t: &IsometryMatrix3<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut v = vec![0.0; 16];
    faultkin::batched::write_transform(t, &mut v);
    array(py, v, &[4, 4])
}
