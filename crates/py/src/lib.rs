//! Python bindings of the workspace: the native module `hfic._native` of the Python package
//! `hfic` (the pure-Python part is `python/hfic`, built into one wheel by maturin).
//!
//! [`Model`] wraps an [`rbd::Model`] with its own [`rbd::Workspace`] and input buffers, so a
//! call allocates nothing but its output arrays. Inputs are anything numpy converts to float64;
//! shapes are checked here, values (finiteness) by `rbd`. Every `rbd` error becomes one of the
//! exceptions of `hfic._errors` with the Rust message.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector, Dim, Matrix, RawStorage};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rbd::{FrameId, LoadOptions, RbdError, Workspace};

mod errors {
    #![allow(missing_docs, unreachable_pub)]
    // The exception classes live in Python (multiple inheritance: InputError is a ValueError too).
    pyo3::import_exception!(hfic._errors, HficError);
    pyo3::import_exception!(hfic._errors, ModelError);
    pyo3::import_exception!(hfic._errors, ModelFileError);
    pyo3::import_exception!(hfic._errors, InputError);
    pyo3::import_exception!(hfic._errors, NumericalError);
}
use errors::{HficError, InputError, ModelError, ModelFileError, NumericalError};

/// An error of model loading: a missing file is `ModelFileError`, everything else `ModelError`.
fn load_err(e: RbdError) -> PyErr {
    match e {
        RbdError::Io { .. } => ModelFileError::new_err(e.to_string()),
        _ => ModelError::new_err(e.to_string()),
    }
}

/// An error of an algorithm call.
fn call_err(e: RbdError) -> PyErr {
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

/// A shape as Python prints it: `(7,)`, `(3, 2)`.
fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Copy an array-like of shape `(dst.len(),)` into `dst` (no allocation when `x` already is a
/// float64 array).
fn read_vector(dst: &mut DVector<f64>, what: &str, x: &Bound<'_, PyAny>) -> PyResult<()> {
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = x
        .extract()
        .map_err(|e| InputError::new_err(format!("{what}: not convertible to a float64 array ({e})")))?;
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

fn vector_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A C-ordered numpy copy of a (column-major) nalgebra matrix.
fn matrix_out<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A robot model loaded from URDF, with its own workspace.
///
/// Conventions (those of the Rust crate `rbd`): SI units, gravity (0, 0, -9.81) m/s², one
/// coordinate per movable joint (nq = nv; a continuous joint's coordinate is its angle), spatial
/// vectors [linear; angular], Jacobians in world axes at the frame origin (Pinocchio's
/// LOCAL_WORLD_ALIGNED).
#[pyclass(module = "hfic", name = "Model")]
#[derive(Debug)]
pub struct Model {
    model: rbd::Model,
    ws: Workspace,
    q: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
    tool: Option<(String, FrameId)>,
}

impl Model {
    fn build(
        loaded: rbd::Result<rbd::Model>,
        tool_frame: Option<String>,
        locked: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut model = loaded.map_err(load_err)?;
        if let Some(locked) = locked {
            let (names, values) = locked_joints(locked)?;
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            model = model.reduced(&names, &values).map_err(load_err)?;
        }
        let ws = Workspace::try_new(&model).map_err(load_err)?;
        let n = model.nv();
        let mut this =
            Self { model, ws, q: DVector::zeros(n), v: DVector::zeros(n), a: DVector::zeros(n), tool: None };
        if let Some(name) = tool_frame {
            let id = this.frame_id(&name)?;
            this.tool = Some((name, id));
        }
        Ok(this)
    }

    fn frame_id(&self, name: &str) -> PyResult<FrameId> {
        self.model.frame_id(name).map_err(|_| {
            let known: Vec<&str> = self.model.frames().iter().map(|f| f.name.as_str()).collect();
            InputError::new_err(format!("unknown frame '{name}' (frames: {})", known.join(", ")))
        })
    }

    /// The frame named, or the tool frame when `None`.
    fn resolve(&self, frame: Option<&str>) -> PyResult<FrameId> {
        match (frame, &self.tool) {
            (Some(name), _) => self.frame_id(name),
            (None, Some((_, id))) => Ok(*id),
            (None, None) => Err(InputError::new_err(
                "no frame given and the model has no tool_frame (pass frame= or Model.from_urdf(..., tool_frame=...))",
            )),
        }
    }
}

/// `locked` as names and values: a mapping name → position, or a sequence of names (locked at 0).
fn locked_joints(locked: &Bound<'_, PyAny>) -> PyResult<(Vec<String>, Vec<f64>)> {
    if let Ok(d) = locked.cast::<PyDict>() {
        let mut names = Vec::with_capacity(d.len());
        let mut values = Vec::with_capacity(d.len());
        for (k, v) in d.iter() {
            names.push(k.extract::<String>().map_err(|_| {
                InputError::new_err(format!("locked: joint names must be strings, got {k:?}"))
            })?);
            values.push(v.extract::<f64>().map_err(|_| {
                InputError::new_err(format!(
                    "locked: the value of '{}' must be a number, got {v:?}",
                    names[names.len() - 1]
                ))
            })?);
        }
        return Ok((names, values));
    }
    if locked.is_instance_of::<pyo3::types::PyString>() {
        return Err(InputError::new_err(
            "locked: a list of joint names or a dict name -> position, not a string",
        ));
    }
    let names: Vec<String> = locked
        .extract()
        .map_err(|_| InputError::new_err("locked: a list of joint names or a dict name -> position"))?;
    let values = vec![0.0; names.len()];
    Ok((names, values))
}

#[pymethods]
impl Model {
    /// Load a URDF file.
    ///
    /// `tool_frame` is the default frame of the frame methods; `locked` removes joints, frozen
    /// at a position (a dict name -> position, or a list of names locked at 0), as Pinocchio's
    /// `buildReducedModel`; `mimic_as_independent` loads `<mimic>` joints as independent joints
    /// (Pinocchio's behaviour; otherwise they are an error); `strict` rejects inertias that
    /// violate the triangle inequality.
    #[staticmethod]
    #[pyo3(signature = (path, tool_frame=None, locked=None, mimic_as_independent=false, strict=false))]
    fn from_urdf(
        path: PathBuf,
        tool_frame: Option<String>,
        locked: Option<&Bound<'_, PyAny>>,
        mimic_as_independent: bool,
        strict: bool,
    ) -> PyResult<Self> {
        let opts = LoadOptions { strict, mimic_as_independent };
        Self::build(rbd::Model::from_urdf_file_with(&path, opts), tool_frame, locked)
    }

    /// Load a model from URDF text; the options are those of `from_urdf`.
    #[staticmethod]
    #[pyo3(signature = (urdf, tool_frame=None, locked=None, mimic_as_independent=false, strict=false))]
    fn from_urdf_string(
        urdf: &str,
        tool_frame: Option<String>,
        locked: Option<&Bound<'_, PyAny>>,
        mimic_as_independent: bool,
        strict: bool,
    ) -> PyResult<Self> {
        let opts = LoadOptions { strict, mimic_as_independent };
        Self::build(rbd::Model::from_urdf_str_with(urdf, opts), tool_frame, locked)
    }

    /// The robot's name (URDF `<robot name>`).
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// Number of position coordinates (= nv).
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Number of velocity coordinates.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// The movable joints, in coordinate order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(str::to_owned).collect()
    }

    /// Every frame (links, joints, user frames), in id order.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The default frame of the frame methods, or None.
    #[getter]
    fn tool_frame(&self) -> Option<&str> {
        self.tool.as_ref().map(|(n, _)| n.as_str())
    }

    /// What the loader warned about (mimic joints loaded as independent, massless links, ...).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model.warnings().iter().map(|w| w.to_string()).collect()
    }

    /// Lower position limits (nv,).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.model.lower_position_limits().as_slice())
    }

    /// Upper position limits (nv,).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.model.upper_position_limits().as_slice())
    }

    /// Velocity limits (nv,).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.model.velocity_limits().as_slice())
    }

    /// Effort limits (nv,).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.model.effort_limits().as_slice())
    }

    /// Inverse dynamics: tau = M(q) a + C(q, v) v + g(q), shape (nv,).
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vector(&mut self.q, "q", q)?;
        read_vector(&mut self.v, "v", v)?;
        read_vector(&mut self.a, "a", a)?;
        let tau = rbd::rnea(&self.model, &mut self.ws, &self.q, &self.v, &self.a).map_err(call_err)?;
        Ok(vector_out(py, tau.as_slice()))
    }

    /// Joint-space mass matrix M(q), full and symmetric, shape (nv, nv).
    fn crba<'py>(&mut self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        read_vector(&mut self.q, "q", q)?;
        let m: &DMatrix<f64> = rbd::crba(&self.model, &mut self.ws, &self.q).map_err(call_err)?;
        Ok(matrix_out(py, m))
    }

    /// Coriolis matrix C(q, v) (Christoffel-consistent: dM/dt = C + Cᵀ), shape (nv, nv).
    fn coriolis_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        read_vector(&mut self.q, "q", q)?;
        read_vector(&mut self.v, "v", v)?;
        let c = rbd::coriolis_matrix(&self.model, &mut self.ws, &self.q, &self.v).map_err(call_err)?;
        Ok(matrix_out(py, c))
    }

    /// Generalized gravity g(q), shape (nv,).
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vector(&mut self.q, "q", q)?;
        let g = rbd::generalized_gravity(&self.model, &mut self.ws, &self.q).map_err(call_err)?;
        Ok(vector_out(py, g.as_slice()))
    }

    /// Forward dynamics (articulated-body algorithm): the acceleration under tau, shape (nv,).
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vector(&mut self.q, "q", q)?;
        read_vector(&mut self.v, "v", v)?;
        read_vector(&mut self.a, "tau", tau)?;
        let qdd = rbd::aba(&self.model, &mut self.ws, &self.q, &self.v, &self.a).map_err(call_err)?;
        Ok(vector_out(py, qdd.as_slice()))
    }

    /// Placement of a frame in the world as a 4 x 4 homogeneous matrix [[R, p], [0, 1]]
    /// (R maps frame coordinates to world coordinates). `frame` defaults to the tool frame.
    #[pyo3(signature = (q, frame=None))]
    fn frame_placement<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self.resolve(frame)?;
        read_vector(&mut self.q, "q", q)?;
        let x = rbd::frame_placement(&self.model, &mut self.ws, &self.q, id).map_err(call_err)?;
        let h = Array2::from_shape_fn((4, 4), |(i, j)| match (i, j) {
            (3, 3) => 1.0,
            (3, _) => 0.0,
            (_, 3) => x.translation[i],
            _ => x.rotation[(i, j)],
        });
        Ok(h.into_pyarray(py))
    }

    /// Frame Jacobian, shape (6, nv): rows [linear; angular] in world axes at the frame origin
    /// (Pinocchio's LOCAL_WORLD_ALIGNED). `frame` defaults to the tool frame.
    #[pyo3(signature = (q, frame=None))]
    fn frame_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self.resolve(frame)?;
        read_vector(&mut self.q, "q", q)?;
        let j = rbd::frame_jacobian(&self.model, &mut self.ws, &self.q, id).map_err(call_err)?;
        Ok(matrix_out(py, j))
    }

    /// J̇(q, v) v of a frame, shape (6,): the classical acceleration of the frame origin and the
    /// angular acceleration at zero joint acceleration, world axes (Pinocchio's
    /// getFrameClassicalAcceleration, LOCAL_WORLD_ALIGNED). `frame` defaults to the tool frame.
    #[pyo3(signature = (q, v, frame=None))]
    fn frame_jdot_qd<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let id = self.resolve(frame)?;
        read_vector(&mut self.q, "q", q)?;
        read_vector(&mut self.v, "v", v)?;
        let a = rbd::frame_jdot_qd(&self.model, &mut self.ws, &self.q, &self.v, id).map_err(call_err)?;
        Ok(vector_out(py, a.as_slice()))
    }

    fn __repr__(&self) -> String {
        match &self.tool {
            Some((t, _)) => {
                format!("Model('{}', nq={}, tool_frame='{t}')", self.model.name(), self.model.nq())
            }
            None => format!("Model('{}', nq={})", self.model.name(), self.model.nq()),
        }
    }
}

/// The native module `hfic._native`.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
