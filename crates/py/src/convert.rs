//! Errors and conversions shared by the bindings: Rust errors → the exceptions of
//! `hfic._errors`, numpy ↔ nalgebra, JSON values ↔ Python objects.

use nalgebra::{DVector, Dim, Matrix, Matrix3, RawStorage, Vector3};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rbd::{RbdError, Se3};

pub(crate) mod errors {
    #![allow(missing_docs, unreachable_pub)]
    // The exception classes live in Python (multiple inheritance: InputError is a ValueError too).
    pyo3::import_exception!(hfic._errors, HficError);
    pyo3::import_exception!(hfic._errors, ModelError);
    pyo3::import_exception!(hfic._errors, ModelFileError);
    pyo3::import_exception!(hfic._errors, InputError);
    pyo3::import_exception!(hfic._errors, NumericalError);
    pyo3::import_exception!(hfic._errors, ScenarioError);
    pyo3::import_exception!(hfic._errors, ScenarioFileError);
    pyo3::import_exception!(hfic._errors, SimulationError);
}
use errors::{
    HficError, InputError, ModelError, ModelFileError, NumericalError, ScenarioError, ScenarioFileError,
};

/// An error of model loading: a missing file is `ModelFileError`, everything else `ModelError`.
pub(crate) fn load_err(e: RbdError) -> PyErr {
    match e {
        RbdError::Io { .. } => ModelFileError::new_err(e.to_string()),
        _ => ModelError::new_err(e.to_string()),
    }
}

/// An error of an algorithm call.
pub(crate) fn call_err(e: RbdError) -> PyErr {
    let msg = e.to_string();
    match e {
        RbdError::DimensionMismatch { .. }
        | RbdError::NonFinite { .. }
        | RbdError::UnknownFrame { .. }
        | RbdError::FrameIdOutOfRange { .. }
        | RbdError::UnknownJoint { .. }
        | RbdError::NotARotation { .. } => InputError::new_err(msg),
        RbdError::Overflow { .. } | RbdError::NotPositiveDefinite { .. } => NumericalError::new_err(msg),
        RbdError::NotComputed { .. } | RbdError::WorkspaceMismatch { .. } => HficError::new_err(msg),
        _ => ModelError::new_err(msg),
    }
}

/// An error of a surface or of the contact constraint: bad geometry or an undefined query is
/// `InputError`, an unreadable mesh file `ModelFileError`, a bad mesh `ModelError`.
pub(crate) fn constraint_err(e: constraints::ConstraintError) -> PyErr {
    use constraints::ConstraintError as E;
    let msg = e.to_string();
    match e {
        E::Rbd(r) => call_err(r),
        E::MeshFileRead { .. } => ModelFileError::new_err(msg),
        E::BadMesh { .. } | E::MeshFileFormat { .. } | E::MeshFileGeometry { .. } => ModelError::new_err(msg),
        E::WorkspaceMismatch { .. } => HficError::new_err(msg),
        _ => InputError::new_err(msg),
    }
}

/// An error of a controller tick: a wrong or non-finite input is `InputError`; a law that
/// cannot produce a torque from valid input (singular J̄, non-finite τ) is `NumericalError`.
pub(crate) fn control_err(e: control::ControlError) -> PyErr {
    use control::ControlError as E;
    let msg = e.to_string();
    match e {
        E::Rbd(r) => call_err(r),
        E::Constraint(c) => constraint_err(c),
        E::NonFinite { .. }
        | E::DimensionMismatch { .. }
        | E::InvalidParameter { .. }
        | E::Unsupported { .. } => InputError::new_err(msg),
        _ => NumericalError::new_err(msg),
    }
}

/// An error of a scenario: an unreadable file is `ScenarioFileError`, its robot model's errors
/// are those of `Model.from_urdf`, everything else (syntax, key, range, build) `ScenarioError`.
pub(crate) fn scenario_err(e: repro::scenario::ScenarioError) -> PyErr {
    use repro::scenario::ScenarioError as E;
    let msg = e.to_string();
    match e {
        E::Read(_) => ScenarioFileError::new_err(msg),
        E::Urdf { source: RbdError::Io { .. }, .. } => ModelFileError::new_err(msg),
        E::Urdf { .. } | E::Model { .. } => ModelError::new_err(msg),
        _ => ScenarioError::new_err(msg),
    }
}

/// A shape as Python prints it: `(7,)`, `(3, 2)`.
fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// `x` as a float64 array (a copy only when it is not one already).
fn as_array<'py>(what: &str, x: &Bound<'py, PyAny>) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    x.extract().map_err(|e| InputError::new_err(format!("{what}: not convertible to a float64 array ({e})")))
}

/// Copy an array-like of shape `(dst.len(),)` into `dst` (no allocation when `x` already is a
/// float64 array).
pub(crate) fn read_vector(dst: &mut DVector<f64>, what: &str, x: &Bound<'_, PyAny>) -> PyResult<()> {
    let arr = as_array(what, x)?;
    if arr.shape() != [dst.len()] {
        return Err(InputError::new_err(format!(
            "{what}: expected shape ({},), got {}",
            dst.len(),
            shape_str(arr.shape())
        )));
    }
    for (d, s) in dst.iter_mut().zip(arr.as_array().iter()) {
        *d = *s;
    }
    Ok(())
}

/// A 3-vector (shape (3,)), finite.
pub(crate) fn read_vec3(what: &str, x: &Bound<'_, PyAny>) -> PyResult<Vector3<f64>> {
    let mut v = DVector::zeros(3);
    read_vector(&mut v, what, x)?;
    finite(what, v.as_slice())?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A (rows, cols) array as rows, with `cols` fixed and finite entries.
pub(crate) fn read_rows(what: &str, x: &Bound<'_, PyAny>, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let arr = as_array(what, x)?;
    let shape = arr.shape().to_vec();
    if shape.len() != 2 || shape[1] != cols {
        return Err(InputError::new_err(format!(
            "{what}: expected shape (N, {cols}), got {}",
            shape_str(&shape)
        )));
    }
    let a = arr.as_array();
    let rows: Vec<Vec<f64>> = a.outer_iter().map(|r| r.iter().copied().collect()).collect();
    for (i, r) in rows.iter().enumerate() {
        finite(&format!("{what}[{i}]"), r)?;
    }
    Ok(rows)
}

fn finite(what: &str, x: &[f64]) -> PyResult<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(InputError::new_err(format!("{what}[{i}] is not finite ({})", x[i]))),
        None => Ok(()),
    }
}

/// A pose from a 4 × 4 homogeneous matrix [[R, p], [0, 1]] (R maps frame to world axes):
/// finite, last row (0, 0, 0, 1), R a proper rotation within `rbd::limits::ROTATION_TOL`.
pub(crate) fn read_pose(what: &str, x: &Bound<'_, PyAny>) -> PyResult<Se3> {
    let arr = as_array(what, x)?;
    if arr.shape() != [4, 4] {
        return Err(InputError::new_err(format!(
            "{what}: expected a 4 x 4 homogeneous matrix, got shape {}",
            shape_str(arr.shape())
        )));
    }
    let a = arr.as_array();
    let h: Vec<f64> = a.iter().copied().collect();
    finite(what, &h)?;
    let at = |i: usize, j: usize| h[4 * i + j];
    if [at(3, 0), at(3, 1), at(3, 2), at(3, 3)] != [0.0, 0.0, 0.0, 1.0] {
        return Err(InputError::new_err(format!(
            "{what}: the last row of a homogeneous matrix must be (0, 0, 0, 1), got ({}, {}, {}, {})",
            at(3, 0),
            at(3, 1),
            at(3, 2),
            at(3, 3)
        )));
    }
    let r = Matrix3::from_fn(|i, j| at(i, j));
    let deviation = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    let tol = rbd::limits::ROTATION_TOL;
    if !(deviation <= tol && (det - 1.0).abs() <= tol) {
        return Err(InputError::new_err(format!(
            "{what}: the upper-left 3 x 3 block is not a rotation (max |RᵀR − I| = {deviation:.3e}, det = {det:.6}; tolerance {tol:e})"
        )));
    }
    Ok(Se3::new(r, Vector3::new(at(0, 3), at(1, 3), at(2, 3))))
}

/// The 4 × 4 homogeneous matrix of a pose.
pub(crate) fn pose_out<'py>(py: Python<'py>, x: &Se3) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((4, 4), |(i, j)| match (i, j) {
        (3, 3) => 1.0,
        (3, _) => 0.0,
        (_, 3) => x.translation[i],
        _ => x.rotation[(i, j)],
    })
    .into_pyarray(py)
}

pub(crate) fn vector_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A C-ordered numpy copy of a (column-major) nalgebra matrix.
pub(crate) fn matrix_out<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A (len / cols, cols) array from row-major data.
pub(crate) fn rows_out<'py>(py: Python<'py>, data: &[f64], cols: usize) -> Bound<'py, PyArray2<f64>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    Array2::from_shape_fn((rows, cols), |(i, j)| data[i * cols + j]).into_pyarray(py)
}

/// A JSON value as a Python object (objects → dict, arrays → list, null → None).
pub(crate) fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        V::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_bound_py_any(py)?,
            (None, Some(f)) => f.into_bound_py_any(py)?,
            (None, None) => py.None().into_bound(py),
        },
        V::String(s) => PyString::new(py, s).into_any(),
        V::Array(a) => {
            let items = a.iter().map(|x| json_to_py(py, x)).collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        V::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python value (dict, list/tuple, str, bool, int, float, None, numpy scalars and arrays via
/// `tolist`) as JSON; `what` names it in the error.
pub(crate) fn py_to_json(what: &str, x: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    use serde_json::Value as V;
    if x.is_none() {
        return Ok(V::Null);
    }
    if x.is_instance_of::<PyBool>() {
        return Ok(V::Bool(x.extract()?));
    }
    if x.is_instance_of::<PyInt>() {
        return match x.extract::<i64>() {
            Ok(i) => Ok(V::from(i)),
            Err(_) => Err(InputError::new_err(format!("{what}: integer {x} is too large"))),
        };
    }
    if x.is_instance_of::<PyFloat>() {
        let f: f64 = x.extract()?;
        return serde_json::Number::from_f64(f)
            .map(V::Number)
            .ok_or_else(|| InputError::new_err(format!("{what}: {f} is not a finite number")));
    }
    if let Ok(s) = x.cast::<PyString>() {
        return Ok(V::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = x.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| InputError::new_err(format!("{what}: keys must be strings, got {k}")))?;
            let inner = py_to_json(&format!("{what}.{key}"), &v)?;
            m.insert(key, inner);
        }
        return Ok(V::Object(m));
    }
    if x.is_instance_of::<PyList>() || x.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, v) in x.try_iter()?.enumerate() {
            items.push(py_to_json(&format!("{what}[{i}]"), &v?)?);
        }
        return Ok(V::Array(items));
    }
    if x.hasattr("tolist")? {
        // numpy arrays and scalars
        return py_to_json(what, &x.call_method0("tolist")?);
    }
    Err(InputError::new_err(format!(
        "{what}: {} is not a TOML value (use dict, list, str, bool, int, float)",
        x.get_type().name()?
    )))
}
