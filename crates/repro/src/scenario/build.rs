//! What a scenario builds for a run: the plant's and the controller's models, the placed
//! surface, and the controller of each law.

use std::sync::Arc;

use constraints::mesh::file::MeshFileOptions;
use constraints::{AnySurface, Cylinder, Mesh, Plane, Sphere, Surface};
use control::reference::SurfaceTrajectory;
use control::robot::{Supervisor, SupervisorConfig};
use control::{
    Activated, ActivationConfig, ContactLaw, ContactTask, Controller, ConventionalController,
    ConventionalOptions, HybridController, HybridOptions, ImpedanceController, ImpedanceGains,
    OperationalSpaceController, TaskController,
};
use nalgebra::{DVector, Matrix3, Vector2};
use rbd::{LoadOptions, Model, Se3};

use super::{Check, Eq19Term, LawKind, LawSpec, Placement, Scenario, ScenarioError, SurfaceSpec};

/// Everything built from a scenario for one run.
#[derive(Debug)]
pub struct Built {
    /// The plant's model (exact).
    pub plant_model: Arc<Model>,
    /// The controller's model (possibly with scaled inertias, single links' inertial errors
    /// and a joint armature).
    pub controller_model: Arc<Model>,
    /// Tool frame name in both models.
    pub tool: String,
    /// q₀.
    pub q0: DVector<f64>,
    /// World placement of the surface frame.
    pub surface_pose: Se3,
    /// The mesh of a `kind = "mesh"` surface, read once and placed at `surface_pose`
    /// ([`Scenario::make_surface`] gives copies of it).
    pub surface_mesh: Option<Arc<Mesh>>,
    /// World placement of the controller's surface frame: `surface_pose` unless the model has
    /// a registration or radius error (`model.controller_surface_offset`,
    /// `controller_surface_radius_scale`).
    pub controller_surface_pose: Se3,
    /// The controller's mesh (the same mesh at `controller_surface_pose`).
    pub controller_surface_mesh: Option<Arc<Mesh>>,
}

impl Scenario {
    /// The impedance gains of a law.
    pub fn gains(&self, l: &LawSpec) -> ImpedanceGains {
        l.gains.gains()
    }

    /// Load the models, check q₀, place the surface.
    pub fn build(&self) -> Result<Built, ScenarioError> {
        let path = self.path();
        let me = |source| ScenarioError::Model { path: path.clone(), source };
        let opts =
            LoadOptions { mimic_as_independent: self.model.mimic_as_independent, ..Default::default() };
        let urdf = self.resolve(&self.model.urdf);
        let mut model = Model::from_urdf_file_with(&urdf, opts).map_err(|source| ScenarioError::Urdf {
            path: path.clone(),
            urdf: urdf.display().to_string(),
            source: Box::new(source),
        })?;
        if !self.model.locked.is_empty() {
            let names: Vec<&str> = self.model.locked.iter().map(|l| l.name.as_str()).collect();
            let vals: Vec<f64> = self.model.locked.iter().map(|l| l.value).collect();
            model = model.reduced(&names, &vals).map_err(me)?;
        }
        let tool = if self.model.tool_offset == [0.0; 3] {
            self.model.tool_frame.clone()
        } else {
            let name = format!("{}_contact", self.model.tool_frame);
            model
                .add_frame(&name, &self.model.tool_frame, Se3::from_xyz_rpy(self.model.tool_offset, [0.0; 3]))
                .map_err(me)?;
            name
        };
        if self.q0.len() != model.nv() {
            return Err(ScenarioError::Invalid {
                path,
                key: "q0".into(),
                why: format!("{} values for a {}-joint model", self.q0.len(), model.nv()),
            });
        }
        let q0 = DVector::from_column_slice(&self.q0);
        if let Some(a) = &self.model.armature {
            model = model.with_armature(a).map_err(me)?;
        }
        let mut controller_model =
            model.with_inertia_scale(self.model.controller_inertia_scale).map_err(me)?;
        for (i, e) in self.model.controller_link_errors.iter().enumerate() {
            controller_model = controller_model
                .with_link_inertia_error(&e.link, e.mass_scale, e.com_offset.into())
                .map_err(|source| ScenarioError::Invalid {
                    path: path.clone(),
                    key: format!("model.controller_link_errors[{i}]"),
                    why: source.to_string(),
                })?;
        }
        // the armature from this case's plant as it is now (a map point's K_T included)
        if let Some(a) = self.controller_armature(model.nv(), &path)? {
            controller_model = controller_model.with_armature(&a).map_err(me)?;
        }
        let mut ws = rbd::Workspace::new(&model);
        let x0 =
            rbd::frame_placement(&model, &mut ws, &q0, model.frame_id(&tool).map_err(me)?).map_err(me)?;
        // the tool-start frame: x = tool x, z = −tool z (the outward normal), origin at the tool point
        let xt = x0.rotation.column(0).into_owned();
        let n = -x0.rotation.column(2).into_owned();
        let f0 = Se3::new(Matrix3::from_columns(&[xt, n.cross(&xt), n]), x0.translation);
        let offset = |origin: &[f64; 3], rpy: &[f64; 3]| Se3::from_xyz_rpy(*origin, *rpy);
        let curved = |y: nalgebra::Vector3<f64>, radius: f64| {
            Se3::new(Matrix3::from_columns(&[n, y, n.cross(&y)]), x0.translation - n * radius)
        };
        // a mesh is read once, in its file frame, and placed below
        let surface_mesh = match &self.surface {
            SurfaceSpec::Mesh { file, scale, weld_tolerance, .. } => {
                let options = MeshFileOptions { scale: *scale, weld_tolerance: *weld_tolerance };
                let mesh = Mesh::from_file_with(self.resolve(file), Se3::identity(), &options)
                    .map_err(|e| self.mesh_error(e.to_string()))?;
                Some(mesh)
            }
            _ => None,
        };
        let plant_radius = match &self.surface {
            SurfaceSpec::Cylinder { radius, .. } | SurfaceSpec::Sphere { radius, .. } => *radius,
            _ => 0.0,
        };
        let pose_with_radius = |radius: f64| -> Result<Se3, ScenarioError> {
            Ok(match &self.surface {
                SurfaceSpec::Plane { placement, origin, rpy } => match placement {
                    Placement::ToolStart => f0.compose(&offset(origin, rpy)),
                    Placement::World => offset(origin, rpy),
                },
                // cylinder and sphere at the tool start: local X = the normal at the tool, the
                // centre `radius` below the tool point, local Y as given, local Z = X × Y
                SurfaceSpec::Cylinder { placement: Placement::ToolStart, origin, rpy, .. } => {
                    // Y (the axis) = tool-start y, so Z = −tool x and β grows along the tool x axis
                    curved(f0.rotation.column(1).into_owned(), radius).compose(&offset(origin, rpy))
                }
                SurfaceSpec::Sphere { placement: Placement::ToolStart, origin, rpy, .. } => {
                    // the tool on the equator, the azimuth growing along the tool x axis (Y = tool
                    // x), the polar axis Z = n × x
                    curved(f0.rotation.column(0).into_owned(), radius).compose(&offset(origin, rpy))
                }
                SurfaceSpec::Cylinder { placement: Placement::World, origin, rpy, .. }
                | SurfaceSpec::Sphere { placement: Placement::World, origin, rpy, .. }
                | SurfaceSpec::Mesh { placement: Placement::World, origin, rpy, .. } => offset(origin, rpy),
                SurfaceSpec::Mesh { placement: Placement::ToolStart, origin, rpy, .. } => {
                    // the part's frame at its start point: (t_u, t_v, n) at the point above the
                    // file frame's origin, which the tool-start frame then carries to the tool
                    let mesh =
                        surface_mesh.as_ref().ok_or_else(|| self.mesh_error("mesh not loaded".into()))?;
                    let start = mesh_start_frame(mesh).map_err(|e| self.mesh_error(e))?;
                    f0.compose(&offset(origin, rpy)).compose(&start.inverse())
                }
            })
        };
        let surface_pose = pose_with_radius(plant_radius)?;
        // the controller's surface: its radius error, then its offset along the start normal
        let m = &self.model;
        let controller_surface_pose =
            if m.controller_surface_offset == 0.0 && m.controller_surface_radius_scale == 1.0 {
                surface_pose
            } else {
                let p = pose_with_radius(plant_radius * m.controller_surface_radius_scale)?;
                Se3::new(p.rotation, p.translation + n * m.controller_surface_offset)
            };
        let moved = controller_surface_pose != surface_pose;
        let controller_mesh = surface_mesh.as_ref().filter(|_| moved).cloned();
        let place = |mesh: Option<Mesh>, pose: Se3| -> Result<Option<Arc<Mesh>>, ScenarioError> {
            match mesh {
                Some(m) => Ok(Some(Arc::new(m.with_pose(pose).map_err(|e| self.mesh_error(e.to_string()))?))),
                None => Ok(None),
            }
        };
        let surface_mesh = place(surface_mesh, surface_pose)?;
        let controller_surface_mesh = match controller_mesh {
            Some(m) => place(Some(m), controller_surface_pose)?,
            None => surface_mesh.clone(),
        };
        Ok(Built {
            plant_model: Arc::new(model),
            controller_model: Arc::new(controller_model),
            tool,
            q0,
            surface_pose,
            surface_mesh,
            controller_surface_pose,
            controller_surface_mesh,
        })
    }

    /// A `ScenarioError::Build` of the mesh surface.
    fn mesh_error(&self, message: String) -> ScenarioError {
        ScenarioError::Build { path: self.path(), what: "surface.file".into(), message }
    }

    /// The plant's surface (a fresh instance each call).
    pub fn make_surface(&self, b: &Built) -> Result<Box<dyn Surface>, ScenarioError> {
        Ok(Box::new(self.surface_shape(b)?))
    }

    /// The controller's surface (a fresh instance each call: one per controller): the plant's
    /// unless the model has a surface error ([`Built::controller_surface_pose`]).
    pub fn make_controller_surface(&self, b: &Built) -> Result<Box<dyn Surface>, ScenarioError> {
        let scale = self.model.controller_surface_radius_scale;
        let b = Built {
            plant_model: Arc::clone(&b.plant_model),
            controller_model: Arc::clone(&b.controller_model),
            tool: b.tool.clone(),
            q0: b.q0.clone(),
            surface_pose: b.controller_surface_pose,
            surface_mesh: b.controller_surface_mesh.clone(),
            controller_surface_pose: b.controller_surface_pose,
            controller_surface_mesh: b.controller_surface_mesh.clone(),
        };
        Ok(Box::new(self.shape_with_radius_scale(&b, scale)?))
    }

    /// The plant's surface with its concrete type (its parameters can be read back), placed.
    pub fn surface_shape(&self, b: &Built) -> Result<AnySurface, ScenarioError> {
        self.shape_with_radius_scale(b, 1.0)
    }

    /// The surface at `b.surface_pose` with its radius × `scale`.
    fn shape_with_radius_scale(&self, b: &Built, scale: f64) -> Result<AnySurface, ScenarioError> {
        let err = |e: constraints::ConstraintError| ScenarioError::Build {
            path: self.path(),
            what: "surface".into(),
            message: e.to_string(),
        };
        Ok(match &self.surface {
            SurfaceSpec::Plane { .. } => AnySurface::Plane(Plane::new(b.surface_pose)),
            SurfaceSpec::Cylinder { radius, half_height, .. } => AnySurface::Cylinder(
                Cylinder::new(radius * scale, *half_height, b.surface_pose).map_err(err)?,
            ),
            SurfaceSpec::Sphere { radius, .. } => {
                AnySurface::Sphere(Sphere::new(radius * scale, b.surface_pose).map_err(err)?)
            }
            SurfaceSpec::Mesh { .. } => match &b.surface_mesh {
                Some(m) => AnySurface::Mesh(m.clone()),
                None => {
                    return Err(self.mesh_error("the built scenario holds no mesh (build it again)".into()));
                }
            },
        })
    }

    /// The controller of law `l` with the path speed scaled by `speed` (1 = as written; checked
    /// like `sweep.speeds`, [`Check::speed_factor`]).
    pub fn make_controller(
        &self,
        b: &Built,
        l: &LawSpec,
        speed: f64,
    ) -> Result<Box<dyn Controller>, ScenarioError> {
        Check::new("the path-speed factor").speed_factor("speed", speed)?;
        let err = |what: &str| {
            let path = self.path();
            let what = what.to_owned();
            move |e: control::ControlError| ScenarioError::Build { path, what, message: e.to_string() }
        };
        let m = &b.controller_model;
        let null: Vec<usize> = self
            .model
            .null_joints
            .iter()
            .map(|n| m.joint_index(n))
            .collect::<Result<_, _>>()
            .map_err(|source| ScenarioError::Model { path: self.path(), source })?;
        let task = || -> Result<ContactTask, ScenarioError> {
            Ok(ContactTask::new(Arc::clone(m), &b.tool, self.make_controller_surface(b)?, &null)
                .map_err(err("task"))?
                .with_yaw(self.reference.yaw))
        };
        let traj = scale_speed(&self.reference.trajectory, speed);
        let gains = self.gains(l);
        let force = self.reference.force.clone();
        let imp = || {
            ImpedanceController::new(task()?, gains, traj, l.impedance_offset)
                .map(|c| c.with_reported_force(force.clone()))
                .map_err(err("impedance"))
        };
        if let Some(cfg) = &self.supervisor {
            let fail = |what: &str, e: control::ControlError| err(what)(e);
            return supervised(l, cfg, task, gains, traj, force.clone(), imp, &fail);
        }
        match l.kind {
            LawKind::Impedance => Ok(Box::new(imp()?)),
            LawKind::Hybrid | LawKind::HybridAblated => {
                let h = HybridController::new(task()?, gains, traj, force.clone(), hybrid_options(l))
                    .map_err(err("hybrid law"))?;
                activated(h, l.activation, imp, err("activation"))
            }
            LawKind::Conventional => {
                let c = ConventionalController::with_options(
                    task()?,
                    gains,
                    traj,
                    force.clone(),
                    conventional_options(l),
                )
                .map_err(err("conventional law"))?;
                activated(c, l.activation, imp, err("activation"))
            }
            LawKind::OperationalSpace => {
                let c =
                    OperationalSpaceController::new(task()?, gains, traj, force.clone(), l.force_feedback)
                        .map_err(err("operational-space law"))?;
                activated(c, l.activation, imp, err("activation"))
            }
        }
    }
}

/// The proposed law's options of `l`: its force feedback and the eq. 19 terms it drops
/// (`hybrid_ablated`: the velocity term).
fn hybrid_options(l: &LawSpec) -> HybridOptions {
    let drops = |t: Eq19Term| l.drop_terms.contains(&t);
    HybridOptions {
        force_feedback: l.force_feedback,
        ablate_velocity_term: l.kind == LawKind::HybridAblated || drops(Eq19Term::Velocity),
        ignore_free_forces: drops(Eq19Term::External),
        ablate_coupling_term: drops(Eq19Term::Coupling),
    }
}

/// The conventional law's options of `l`: its force feedback and eq. 16's feed-forward.
fn conventional_options(l: &LawSpec) -> ConventionalOptions {
    ConventionalOptions { force_feedback: l.force_feedback, feedforward: l.feedforward }
}

/// The law `l` supervised ([`control::robot::Supervisor`]): the impedance `imp` for the
/// free-space phases, the force law on its own task.
fn supervised(
    l: &LawSpec,
    cfg: &SupervisorConfig,
    task: impl Fn() -> Result<ContactTask, ScenarioError>,
    gains: control::ImpedanceGains,
    traj: SurfaceTrajectory,
    force: control::reference::ForceProfile,
    imp: impl FnOnce() -> Result<ImpedanceController, ScenarioError>,
    fail: &dyn Fn(&str, control::ControlError) -> ScenarioError,
) -> Result<Box<dyn Controller>, ScenarioError> {
    let err = |what: &'static str| move |e| fail(what, e);
    let cfg = cfg.clone();
    let s = match l.kind {
        LawKind::Impedance => Supervisor::impedance(imp()?, cfg),
        LawKind::Hybrid | LawKind::HybridAblated => {
            let h = HybridController::new(task()?, gains, traj, force, hybrid_options(l))
                .map_err(err("hybrid law"))?;
            Supervisor::with_force_law(imp()?, h, cfg)
        }
        LawKind::Conventional => {
            let c =
                ConventionalController::with_options(task()?, gains, traj, force, conventional_options(l))
                    .map_err(err("conventional law"))?;
            Supervisor::with_force_law(imp()?, c, cfg)
        }
        LawKind::OperationalSpace => {
            let c = OperationalSpaceController::new(task()?, gains, traj, force, l.force_feedback)
                .map_err(err("operational-space law"))?;
            Supervisor::with_force_law(imp()?, c, cfg)
        }
    };
    Ok(Box::new(s.map_err(err("supervisor"))?))
}

/// The law `law` alone, or with an `activation`: started in impedance (`imp` builds that
/// controller) and blended into `law` at contact.
fn activated<L: ContactLaw + 'static>(
    law: TaskController<L>,
    activation: Option<ActivationConfig>,
    imp: impl FnOnce() -> Result<ImpedanceController, ScenarioError>,
    err: impl FnOnce(control::ControlError) -> ScenarioError,
) -> Result<Box<dyn Controller>, ScenarioError> {
    Ok(match activation {
        Some(cfg) => Box::new(Activated::new(imp()?, law, cfg).map_err(err)?),
        None => Box::new(law),
    })
}

/// The frame (t_u, t_v, n) of a mesh (in its own frame) at its point above the frame's origin.
fn mesh_start_frame(mesh: &Mesh) -> Result<Se3, String> {
    let c0 = mesh.point_at(&Vector2::zeros()).map_err(|e| {
        format!(
            "{e}: with placement = \"tool_start\" the tool starts on the part above the file \
             frame's origin (local x = y = 0); move the part in its file, or use placement = \"world\""
        )
    })?;
    let mut sp = constraints::SurfacePoint::default();
    mesh.query(&c0, &mut sp).map_err(|e| e.to_string())?;
    let r = Matrix3::from_columns(&[sp.tangent_u, sp.tangent_v, sp.normal]);
    Ok(Se3::new(r, sp.closest))
}

/// The trajectory with its timing `speed` times faster (path unchanged).
pub fn scale_speed(t: &SurfaceTrajectory, speed: f64) -> SurfaceTrajectory {
    use control::reference::TimeScaling;
    let timing = match t.timing {
        TimeScaling::Quintic { t0, duration, s0, s1 } => {
            TimeScaling::Quintic { t0, duration: duration / speed, s0, s1 }
        }
        TimeScaling::Cruise { t0, ramp, rate } => TimeScaling::Cruise { t0, ramp, rate: rate * speed },
        TimeScaling::Oscillate { t0, ramp, amplitude, period } => {
            TimeScaling::Oscillate { t0, ramp, amplitude, period: period / speed }
        }
    };
    SurfaceTrajectory { path: t.path, timing }
}
