//! Errors and conversions shared by the bindings: Rust errors → the exceptions of
//! `hfic._errors`, numpy ↔ nalgebra, JSON values ↔ Python objects (bounded, converted before
//! any lock), and [`Guarded`], the mutex of a class's buffers that refuses re-entrant calls.

use std::ops::{Deref, DerefMut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use nalgebra::{DVector, Dim, Matrix, Matrix3, RawStorage, Vector3};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::sync::MutexExt;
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
        RbdError::Io { .. } | RbdError::Read(_) => ModelFileError::new_err(e.to_string()),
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
        | RbdError::UnknownLink { .. }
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
        E::MeshFileRead { .. } | E::MeshFileRefused(_) => ModelFileError::new_err(msg),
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
        E::Urdf { source, .. } if matches!(*source, RbdError::Io { .. } | RbdError::Read(_)) => {
            ModelFileError::new_err(msg)
        }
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

/// Deepest nesting of lists, tuples, dicts (and `tolist()` results) [`py_to_json`] converts.
pub(crate) const MAX_DEPTH: usize = 64;
/// Most values (containers and scalars, counted together) [`py_to_json`] converts for one
/// argument.
pub(crate) const MAX_ITEMS: usize = 1_000_000;

/// An exception raised by user code during a conversion (`__array__`, `__float__`, `tolist`,
/// `__iter__` …) as an `InputError` naming the argument; a `KeyboardInterrupt` or `SystemExit`
/// passes unchanged.
fn user_err(what: &str, doing: &str, e: PyErr) -> PyErr {
    let is_exception = Python::attach(|py| e.is_instance_of::<pyo3::exceptions::PyException>(py));
    if !is_exception {
        return e;
    }
    let msg = e.to_string();
    let msg: String =
        if msg.chars().count() > 160 { msg.chars().take(160).chain("…".chars()).collect() } else { msg };
    InputError::new_err(format!("{what}: {doing} ({msg})"))
}

/// A `Check` error (a value out of the documented bounds) as an `InputError`.
pub(crate) fn check_err(e: repro::scenario::ScenarioError) -> PyErr {
    InputError::new_err(e.to_string())
}

/// `x` as a float64 array (a copy only when it is not one already): anything numpy converts to
/// an array of booleans, integers, floats or Python objects with `__float__`; complex numbers,
/// strings and other dtypes are refused. `shape_ok` is checked before the conversion to
/// float64 (a wrong shape is refused without copying). Python code may run here (`__array__`,
/// `__float__`): call it before taking any lock.
fn as_array<'py>(
    what: &str,
    x: &Bound<'py, PyAny>,
    shape_ok: impl Fn(&[usize]) -> PyResult<()>,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let borrowed = |a: &Bound<'py, PyArrayDyn<f64>>| {
        a.try_readonly().map_err(|e| InputError::new_err(format!("{what}: {e}")))
    };
    if let Ok(a) = x.cast::<PyArrayDyn<f64>>() {
        shape_ok(a.shape())?;
        return borrowed(a);
    }
    let py = x.py();
    let np = py.import("numpy")?;
    let arr: Bound<'py, PyUntypedArray> = match x.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => np
            .call_method1("asarray", (x,))
            .map_err(|e| user_err(what, "not convertible to a float64 array", e))?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| {
                InputError::new_err(format!(
                    "{what}: not convertible to a float64 array (numpy.asarray returned another type)"
                ))
            })?,
    };
    let dtype = arr.dtype();
    match dtype.kind() {
        b'f' | b'i' | b'u' | b'b' | b'O' => {}
        b'c' => {
            return Err(InputError::new_err(format!(
                "{what}: not convertible to a float64 array: complex values are refused (dtype {dtype}); pass x.real if the real part is meant"
            )));
        }
        b'U' | b'S' => {
            return Err(InputError::new_err(format!(
                "{what}: not convertible to a float64 array: strings are not numbers (dtype {dtype})"
            )));
        }
        _ => {
            return Err(InputError::new_err(format!(
                "{what}: not convertible to a float64 array: dtype {dtype} is not a number type"
            )));
        }
    }
    shape_ok(arr.shape())?;
    let f = arr
        .call_method1("astype", (np.getattr("float64")?,))
        .map_err(|e| user_err(what, "not convertible to a float64 array", e))?;
    let f = f.cast_into::<PyArrayDyn<f64>>().map_err(|_| {
        InputError::new_err(format!(
            "{what}: not convertible to a float64 array (astype returned another type)"
        ))
    })?;
    borrowed(&f)
}

/// A vector argument of length `n`, converted (Python code may run: before any lock); copy it
/// into a buffer with [`ArgVector::copy_to`] once the lock is held.
#[derive(Debug)]
pub(crate) struct ArgVector<'py>(PyReadonlyArrayDyn<'py, f64>);

impl ArgVector<'_> {
    /// Copy into `dst` (of the length checked).
    pub(crate) fn copy_to(&self, dst: &mut DVector<f64>) {
        for (d, s) in dst.iter_mut().zip(self.0.as_array().iter()) {
            *d = *s;
        }
    }

    /// The values (a copy).
    pub(crate) fn to_vec(&self) -> Vec<f64> {
        self.0.as_array().iter().copied().collect()
    }
}

/// An array-like of shape `(n,)` (no copy when `x` already is a float64 array).
pub(crate) fn arg_vector<'py>(what: &str, x: &Bound<'py, PyAny>, n: usize) -> PyResult<ArgVector<'py>> {
    let arr = as_array(what, x, |shape| {
        if shape == [n] {
            Ok(())
        } else {
            Err(InputError::new_err(format!("{what}: expected shape ({n},), got {}", shape_str(shape))))
        }
    })?;
    Ok(ArgVector(arr))
}

/// A real number argument (not checked for finiteness): a Python or numpy real number, or an
/// object with `__float__`; a complex number (Python's or numpy's) is an `InputError` naming
/// the argument, not its real part.
pub(crate) fn read_real(what: &str, x: &Bound<'_, PyAny>) -> PyResult<f64> {
    if x.is_instance_of::<PyFloat>() || x.is_instance_of::<PyInt>() {
        return x.extract::<f64>();
    }
    let numpy_complex = || {
        x.getattr("dtype")
            .and_then(|d| d.getattr("kind"))
            .and_then(|k| k.extract::<String>())
            .is_ok_and(|k| k == "c")
    };
    if x.is_instance_of::<pyo3::types::PyComplex>() || numpy_complex() {
        return Err(InputError::new_err(format!(
            "{what}: complex value {} where a real number is expected (pass .real if the real part is meant)",
            short(x)
        )));
    }
    x.extract::<f64>().map_err(|e| user_err(what, "not a real number", e))
}

/// An optional real argument, `default` when None.
pub(crate) fn read_real_or(what: &str, x: Option<&Bound<'_, PyAny>>, default: f64) -> PyResult<f64> {
    x.map_or(Ok(default), |x| read_real(what, x))
}

/// A finite number from anything numpy converts to one float64 (a Python or numpy number, a
/// 0-d array, an object with `__float__`); complex and strings are refused.
pub(crate) fn read_scalar(what: &str, x: &Bound<'_, PyAny>) -> PyResult<f64> {
    let arr = as_array(what, x, |shape| {
        if shape.is_empty() {
            Ok(())
        } else {
            Err(InputError::new_err(format!("{what}: expected a number, got shape {}", shape_str(shape))))
        }
    })?;
    let v = arr.as_array().iter().copied().next().unwrap_or(f64::NAN);
    if v.is_finite() { Ok(v) } else { Err(InputError::new_err(format!("{what} = {v} is not finite"))) }
}

/// A vector of length `n`, finite.
pub(crate) fn read_finite(what: &str, x: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let v = arg_vector(what, x, n)?.to_vec();
    finite(what, &v)?;
    Ok(v)
}

/// A 3-vector (shape (3,)), finite.
pub(crate) fn read_vec3(what: &str, x: &Bound<'_, PyAny>) -> PyResult<Vector3<f64>> {
    let v = read_finite(what, x, 3)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A column of one value per row: an array-like of shape (N,), as float64 values (not checked
/// for finiteness).
pub(crate) fn read_column(what: &str, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let arr = as_array(what, x, |shape| {
        if shape.len() == 1 {
            Ok(())
        } else {
            Err(InputError::new_err(format!(
                "{what}: expected one value per row, shape (N,), got {}",
                shape_str(shape)
            )))
        }
    })?;
    Ok(arr.as_array().iter().copied().collect())
}

/// A (rows, cols) array with `cols` fixed, flattened row by row (not checked for finiteness).
pub(crate) fn read_matrix(what: &str, x: &Bound<'_, PyAny>, cols: usize) -> PyResult<Vec<f64>> {
    let arr = as_array(what, x, |shape| {
        if shape.len() == 2 && shape[1] == cols {
            Ok(())
        } else {
            Err(InputError::new_err(format!("{what}: expected shape (N, {cols}), got {}", shape_str(shape))))
        }
    })?;
    // C order whatever the array's layout
    Ok(arr.as_array().iter().copied().collect())
}

/// A (rows, cols) array as rows, with `cols` fixed and finite entries.
pub(crate) fn read_rows(what: &str, x: &Bound<'_, PyAny>, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let arr = as_array(what, x, |shape| {
        if shape.len() == 2 && shape[1] == cols {
            Ok(())
        } else {
            Err(InputError::new_err(format!("{what}: expected shape (N, {cols}), got {}", shape_str(shape))))
        }
    })?;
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
    let arr = as_array(what, x, |shape| {
        if shape == [4, 4] {
            Ok(())
        } else {
            Err(InputError::new_err(format!(
                "{what}: expected a 4 x 4 homogeneous matrix, got shape {}",
                shape_str(shape)
            )))
        }
    })?;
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
/// `tolist`) as JSON; `what` names it in the errors. At most [`MAX_DEPTH`] levels deep and
/// [`MAX_ITEMS`] values in all; a container that contains itself is refused (by `id`).
pub(crate) fn py_to_json(what: &str, x: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    ToJson { what, items: 0, ancestors: Vec::new(), path: Vec::new() }.convert(x)
}

/// One step of a path inside a converted value.
enum Seg {
    Index(usize),
    Key(String),
}

/// The state of one [`py_to_json`] conversion.
struct ToJson<'a> {
    what: &'a str,
    items: usize,
    /// `id()` of the containers on the path to the current value (kept alive by the callers).
    ancestors: Vec<usize>,
    path: Vec<Seg>,
}

/// `repr(x)`, at most 40 characters (or the type name if repr fails).
fn short(x: &Bound<'_, PyAny>) -> String {
    let r = x.repr().ok().and_then(|r| r.to_cow().ok().map(|c| c.into_owned()));
    match r {
        Some(r) if r.chars().count() > 40 => r.chars().take(40).chain("…".chars()).collect(),
        Some(r) => r,
        None => type_name(x),
    }
}

fn type_name(x: &Bound<'_, PyAny>) -> String {
    x.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "object".into())
}

impl ToJson<'_> {
    /// Where the current value is: `q0[3]`, `tuning.impedance.k_trans`; a long path is
    /// shortened to its first and last steps.
    fn here(&self) -> String {
        let seg = |s: &Seg| match s {
            Seg::Index(i) => format!("[{i}]"),
            Seg::Key(k) => format!(".{k}"),
        };
        let mut out = self.what.to_string();
        if self.path.len() <= 6 {
            self.path.iter().for_each(|s| out.push_str(&seg(s)));
        } else {
            self.path[..2].iter().for_each(|s| out.push_str(&seg(s)));
            out.push('…');
            self.path[self.path.len() - 2..].iter().for_each(|s| out.push_str(&seg(s)));
        }
        out
    }

    fn err(&self, why: String) -> PyErr {
        InputError::new_err(format!("{}: {why}", self.here()))
    }

    fn convert(&mut self, x: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
        use serde_json::Value as V;
        self.items += 1;
        if self.items > MAX_ITEMS {
            return Err(InputError::new_err(format!(
                "{}: more than {MAX_ITEMS} values in all (the limit of a converted argument)",
                self.what
            )));
        }
        if x.is_none() {
            return Ok(V::Null);
        }
        if x.is_instance_of::<PyBool>() {
            return Ok(V::Bool(x.extract()?));
        }
        if x.is_instance_of::<PyInt>() {
            return match x.extract::<i64>() {
                Ok(i) => Ok(V::from(i)),
                Err(_) => Err(self.err(format!("integer {} is out of the 64-bit range", short(x)))),
            };
        }
        if x.is_instance_of::<PyFloat>() {
            let f: f64 = x.extract()?;
            return serde_json::Number::from_f64(f)
                .map(V::Number)
                .ok_or_else(|| self.err(format!("{f} is not a finite number")));
        }
        if let Ok(s) = x.cast::<PyString>() {
            return match s.to_cow() {
                Ok(c) => Ok(V::String(c.into_owned())),
                Err(_) => Err(self.err("the string is not valid Unicode (lone surrogates)".into())),
            };
        }
        let is_container = x.is_instance_of::<PyDict>()
            || x.is_instance_of::<PyList>()
            || x.is_instance_of::<PyTuple>()
            || x.hasattr("tolist").unwrap_or(false);
        if !is_container {
            return Err(self.err(format!(
                "{} is not a TOML value (use dict, list, str, bool, int, float)",
                type_name(x)
            )));
        }
        if self.ancestors.len() >= MAX_DEPTH {
            return Err(self.err(format!("nested deeper than {MAX_DEPTH} levels")));
        }
        let id = x.as_ptr() as usize;
        if self.ancestors.contains(&id) {
            return Err(self.err("contains itself (a cyclic reference)".into()));
        }
        self.ancestors.push(id);
        let r = self.container(x);
        self.ancestors.pop();
        r
    }

    fn container(&mut self, x: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
        use serde_json::Value as V;
        if let Ok(d) = x.cast::<PyDict>() {
            // a snapshot of the items: the values' conversions may change the dict
            let items = d.items();
            let mut m = serde_json::Map::new();
            for kv in items.iter() {
                let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = kv.extract()?;
                let Ok(key) = k.cast::<PyString>().map(|s| s.to_cow().map(|c| c.into_owned())) else {
                    return Err(self.err(format!("keys must be strings, got {}", type_name(&k))));
                };
                let key = key.map_err(|_| self.err("a key is not valid Unicode".into()))?;
                self.path.push(Seg::Key(key.clone()));
                let inner = self.convert(&v);
                self.path.pop();
                m.insert(key, inner?);
            }
            return Ok(V::Object(m));
        }
        if x.is_instance_of::<PyList>() || x.is_instance_of::<PyTuple>() {
            let mut items = Vec::new();
            let it = x.try_iter().map_err(|e| user_err(&self.here(), "iterating failed", e))?;
            for (i, v) in it.enumerate() {
                let v = v.map_err(|e| user_err(&self.here(), "iterating failed", e))?;
                self.path.push(Seg::Index(i));
                let inner = self.convert(&v);
                self.path.pop();
                items.push(inner?);
            }
            return Ok(V::Array(items));
        }
        // numpy arrays and scalars
        if let Ok(a) = x.cast::<PyUntypedArray>()
            && a.len() > MAX_ITEMS
        {
            return Err(InputError::new_err(format!(
                "{}: an array of {} values is more than the {MAX_ITEMS} of a converted argument",
                self.here(),
                a.len()
            )));
        }
        let list = x.call_method0("tolist").map_err(|e| user_err(&self.here(), "tolist() failed", e))?;
        self.convert(&list)
    }
}

// ---- Guarded: the mutex of a class's buffers ----
//
// Every argument is converted before the lock is taken (Python code — `__array__`,
// `__float__`, `tolist` — may run during a conversion and call the same object), so no Python
// code runs while a lock is held; the owner check refuses a re-entrant call instead of waiting
// for itself forever, should that ever change.

thread_local! {
    /// One byte per thread: its address names the thread while it lives (never 0).
    static THREAD_TOKEN: u8 = const { 0 };
}

fn this_thread() -> usize {
    THREAD_TOKEN.with(|t| std::ptr::from_ref(t) as usize)
}

/// A mutex around `T` that knows the thread holding it.
#[derive(Debug)]
pub(crate) struct Guarded<T> {
    /// The class, for the message (`hfic.Model`).
    class: &'static str,
    inner: Mutex<T>,
    /// [`this_thread`] of the holder, 0 when free.
    owner: AtomicUsize,
}

/// The locked buffers; unlocking clears the owner.
pub(crate) struct GuardedRef<'a, T> {
    guard: MutexGuard<'a, T>,
    owner: &'a AtomicUsize,
}

impl<T> Guarded<T> {
    pub(crate) fn new(class: &'static str, value: T) -> Self {
        Self { class, inner: Mutex::new(value), owner: AtomicUsize::new(0) }
    }

    /// Lock for this call. A call from another thread is waited for with the GIL released (no
    /// deadlock); a call from this thread while it holds the lock (a re-entrant call) is an
    /// `HficError`. A lock poisoned by a panic is taken over: every call rewrites its inputs
    /// before reading them.
    pub(crate) fn lock(&self, py: Python<'_>) -> PyResult<GuardedRef<'_, T>> {
        let me = this_thread();
        if self.owner.load(Ordering::Acquire) == me {
            return Err(HficError::new_err(format!(
                "{} is in use by a call on this thread (a re-entrant call, e.g. from an argument's \
                 __array__ or __float__): convert the arguments first",
                self.class
            )));
        }
        let guard = self.inner.lock_py_attached(py).unwrap_or_else(|e| e.into_inner());
        self.owner.store(me, Ordering::Release);
        Ok(GuardedRef { guard, owner: &self.owner })
    }
}

impl<T> Drop for GuardedRef<'_, T> {
    fn drop(&mut self) {
        // before the guard itself is dropped (fields drop after this)
        self.owner.store(0, Ordering::Release);
    }
}

impl<T> Deref for GuardedRef<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.guard
    }
}

impl<T> DerefMut for GuardedRef<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.guard
    }
}
