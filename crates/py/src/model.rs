//! `hfic.Model`: an `rbd::Model` with its own workspace.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rbd::{FrameId, LoadOptions, Workspace};

use crate::convert::errors::InputError;
use crate::convert::{Guarded, GuardedRef};
use crate::convert::{arg_vector, call_err, load_err, matrix_out, pose_out, read_scalar, vector_out};

/// A robot model loaded from URDF, with its own workspace.
///
/// Conventions (those of the Rust crate `rbd`): SI units, gravity (0, 0, -9.81) m/s², one
/// coordinate per movable joint (nq = nv; a continuous joint's coordinate is its angle), spatial
/// vectors [linear; angular], Jacobians in world axes at the frame origin (Pinocchio's
/// LOCAL_WORLD_ALIGNED).
#[pyclass(frozen, module = "hfic", name = "Model")]
#[derive(Debug)]
pub struct Model {
    pub(crate) model: Arc<rbd::Model>,
    buffers: Guarded<Buffers>,
    pub(crate) tool: Option<(String, FrameId)>,
}

/// The mutable part of a [`Model`]: its workspace and input buffers.
#[derive(Debug)]
struct Buffers {
    ws: Workspace,
    q: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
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
        Self::wrap(model, tool_frame)
    }

    /// A Python model around a built one (`tool_frame` checked).
    pub(crate) fn wrap(model: impl Into<Arc<rbd::Model>>, tool_frame: Option<String>) -> PyResult<Self> {
        let model: Arc<rbd::Model> = model.into();
        let ws = Workspace::try_new(&model).map_err(load_err)?;
        let n = model.nv();
        let buffers = Buffers { ws, q: DVector::zeros(n), v: DVector::zeros(n), a: DVector::zeros(n) };
        let mut this = Self { model, buffers: Guarded::new("hfic.Model", buffers), tool: None };
        if let Some(name) = tool_frame {
            let id = this.frame_id(&name)?;
            this.tool = Some((name, id));
        }
        Ok(this)
    }

    /// The buffers, locked for this call (see [`Guarded::lock`]); the arguments are converted
    /// before.
    fn lock(&self, py: Python<'_>) -> PyResult<GuardedRef<'_, Buffers>> {
        self.buffers.lock(py)
    }

    pub(crate) fn frame_id(&self, name: &str) -> PyResult<FrameId> {
        self.model.frame_id(name).map_err(|_| {
            let known: Vec<&str> = self.model.frames().iter().map(|f| f.name.as_str()).collect();
            InputError::new_err(format!("unknown frame '{name}' (frames: {})", known.join(", ")))
        })
    }

    /// The frame named, or the tool frame when `None`.
    pub(crate) fn resolve(&self, frame: Option<&str>) -> PyResult<FrameId> {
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
        // a snapshot of the items: a value's `__float__` may change the dict
        let items = d.items();
        let mut names = Vec::with_capacity(items.len());
        let mut values = Vec::with_capacity(items.len());
        for kv in items.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = kv.extract()?;
            let name = k.extract::<String>().map_err(|_| {
                InputError::new_err(format!(
                    "locked: joint names must be strings, got {}",
                    k.get_type().name().map(|n| n.to_string()).unwrap_or_default()
                ))
            })?;
            values.push(read_scalar(&format!("locked['{name}']"), &v)?);
            names.push(name);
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
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let v_arg = arg_vector("v", v, self.model.nv())?;
        let a_arg = arg_vector("a", a, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        v_arg.copy_to(&mut b.v);
        a_arg.copy_to(&mut b.a);
        let tau = rbd::rnea(&self.model, &mut b.ws, &b.q, &b.v, &b.a).map_err(call_err)?;
        Ok(vector_out(py, tau.as_slice()))
    }

    /// Joint-space mass matrix M(q), full and symmetric, shape (nv, nv).
    fn crba<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        let m: &DMatrix<f64> = rbd::crba(&self.model, &mut b.ws, &b.q).map_err(call_err)?;
        Ok(matrix_out(py, m))
    }

    /// Coriolis matrix C(q, v) (Christoffel-consistent: dM/dt = C + Cᵀ), shape (nv, nv).
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let v_arg = arg_vector("v", v, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        v_arg.copy_to(&mut b.v);
        let c = rbd::coriolis_matrix(&self.model, &mut b.ws, &b.q, &b.v).map_err(call_err)?;
        Ok(matrix_out(py, c))
    }

    /// Generalized gravity g(q), shape (nv,).
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        let g = rbd::generalized_gravity(&self.model, &mut b.ws, &b.q).map_err(call_err)?;
        Ok(vector_out(py, g.as_slice()))
    }

    /// Forward dynamics (articulated-body algorithm): the acceleration under tau, shape (nv,).
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let v_arg = arg_vector("v", v, self.model.nv())?;
        let tau_arg = arg_vector("tau", tau, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        v_arg.copy_to(&mut b.v);
        tau_arg.copy_to(&mut b.a);
        let qdd = rbd::aba(&self.model, &mut b.ws, &b.q, &b.v, &b.a).map_err(call_err)?;
        Ok(vector_out(py, qdd.as_slice()))
    }

    /// Placement of a frame in the world as a 4 x 4 homogeneous matrix [[R, p], [0, 1]]
    /// (R maps frame coordinates to world coordinates). `frame` defaults to the tool frame.
    #[pyo3(signature = (q, frame=None))]
    fn frame_placement<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self.resolve(frame)?;
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        let x = rbd::frame_placement(&self.model, &mut b.ws, &b.q, id).map_err(call_err)?;
        Ok(pose_out(py, &x))
    }

    /// Frame Jacobian, shape (6, nv): rows [linear; angular] in world axes at the frame origin
    /// (Pinocchio's LOCAL_WORLD_ALIGNED). `frame` defaults to the tool frame.
    #[pyo3(signature = (q, frame=None))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self.resolve(frame)?;
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        let j = rbd::frame_jacobian(&self.model, &mut b.ws, &b.q, id).map_err(call_err)?;
        Ok(matrix_out(py, j))
    }

    /// J̇(q, v) v of a frame, shape (6,): the classical acceleration of the frame origin and the
    /// angular acceleration at zero joint acceleration, world axes (Pinocchio's
    /// getFrameClassicalAcceleration, LOCAL_WORLD_ALIGNED). `frame` defaults to the tool frame.
    #[pyo3(signature = (q, v, frame=None))]
    fn frame_jdot_qd<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let id = self.resolve(frame)?;
        let q_arg = arg_vector("q", q, self.model.nv())?;
        let v_arg = arg_vector("v", v, self.model.nv())?;
        let b = &mut *self.lock(py)?;
        q_arg.copy_to(&mut b.q);
        v_arg.copy_to(&mut b.v);
        let a = rbd::frame_jdot_qd(&self.model, &mut b.ws, &b.q, &b.v, id).map_err(call_err)?;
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
