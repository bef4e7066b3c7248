//! Shared test fixtures: the LWR model, surfaces and small controllers.
#![allow(dead_code, unreachable_pub)]

use control::{ControlInput, Controller, Diagnostics};
use nalgebra::{DVector, Vector3};
use rbd::{Model, Workspace};

pub const TOOL: &str = "lwr_tool_tip";

pub fn lwr() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/lwr4plus.urdf")).unwrap()
}

/// A bent, well-conditioned configuration with the tool pointing down.
pub fn q_work() -> DVector<f64> {
    DVector::from_vec(vec![0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
}

/// Tool-tip position at q.
pub fn tool_point(m: &Model, q: &DVector<f64>) -> Vector3<f64> {
    let mut ws = Workspace::new(m);
    rbd::frame_placement(m, &mut ws, q, m.frame_id(TOOL).unwrap()).unwrap().translation
}

/// A horizontal plane (normal +z) at height `z`.
pub fn plane_at(z: f64) -> constraints::Plane {
    constraints::Plane::from_point_normal(Vector3::new(0.0, 0.0, z), Vector3::z()).unwrap()
}

/// τ = 0.
pub struct Zero(pub usize);
impl Controller for Zero {
    fn nv(&self) -> usize {
        self.0
    }
    fn step(&mut self, _: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        tau.fill(0.0);
        Ok(())
    }
    fn name(&self) -> &str {
        "zero"
    }
}

/// τ = g(q) − d M_ii q̇_i + J_pᵀ(−F(t) n) with n = +z: gravity compensation, a joint damping
/// scaled by the mass-matrix diagonal (d in 1/s; a plain joint damping would be unstable at
/// 1 kHz on the wrist, whose link inertia is only the tool's), and a pushing force F(t) along −z
/// at the tool (F > 0 presses on a plane below).
pub struct Push {
    pub model: Model,
    pub ws: Workspace,
    pub tool: rbd::FrameId,
    pub damping: f64,
    pub force: fn(f64) -> f64,
    pub last_f: f64,
}
impl Push {
    pub fn new(model: &Model, damping: f64, force: fn(f64) -> f64) -> Self {
        Self {
            model: model.clone(),
            ws: Workspace::new(model),
            tool: model.frame_id(TOOL).unwrap(),
            damping,
            force,
            last_f: 0.0,
        }
    }
}
impl Controller for Push {
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        let f = (self.force)(input.t);
        self.last_f = f;
        let n = tau.len();
        let mm = rbd::crba(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] = -self.damping * mm[(k, k)] * input.qd[k];
        }
        let g = rbd::generalized_gravity(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] += g[k];
        }
        let j = rbd::frame_jacobian(&self.model, &mut self.ws, input.q, self.tool)?;
        for k in 0..n {
            tau[k] += -f * j[(2, k)];
        }
        Ok(())
    }
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics { f_des: self.last_f, ..Diagnostics::default() }
    }
    fn name(&self) -> &str {
        "push"
    }
}

/// A joint-space PD around q_ref, scaled by the mass-matrix diagonal (kp in 1/s², kd in 1/s),
/// with gravity compensation and a constant tool force −F z.
pub struct JointPd {
    pub model: Model,
    pub ws: Workspace,
    pub tool: rbd::FrameId,
    pub q_ref: DVector<f64>,
    pub kp: f64,
    pub kd: f64,
    pub force: f64,
}
impl JointPd {
    pub fn new(model: &Model, q_ref: &DVector<f64>, kp: f64, kd: f64, force: f64) -> Self {
        Self {
            model: model.clone(),
            ws: Workspace::new(model),
            tool: model.frame_id(TOOL).unwrap(),
            q_ref: q_ref.clone(),
            kp,
            kd,
            force,
        }
    }
}
impl Controller for JointPd {
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        let n = tau.len();
        let mm = rbd::crba(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] = -mm[(k, k)] * (self.kp * (input.q[k] - self.q_ref[k]) + self.kd * input.qd[k]);
        }
        let g = rbd::generalized_gravity(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] += g[k];
        }
        let j = rbd::frame_jacobian(&self.model, &mut self.ws, input.q, self.tool)?;
        for k in 0..n {
            tau[k] += -self.force * j[(2, k)];
        }
        Ok(())
    }
    fn name(&self) -> &str {
        "joint_pd"
    }
}

/// τ = g + J_pᵀ f − d M_ii q̇ with a constant world force f on the tool.
pub struct ToolForce {
    pub model: Model,
    pub ws: Workspace,
    pub tool: rbd::FrameId,
    pub force: Vector3<f64>,
    pub damping: f64,
}
impl ToolForce {
    pub fn new(model: &Model, force: Vector3<f64>, damping: f64) -> Self {
        Self {
            model: model.clone(),
            ws: Workspace::new(model),
            tool: model.frame_id(TOOL).unwrap(),
            force,
            damping,
        }
    }
}
impl Controller for ToolForce {
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        let n = tau.len();
        let mm = rbd::crba(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] = -self.damping * mm[(k, k)] * input.qd[k];
        }
        let g = rbd::generalized_gravity(&self.model, &mut self.ws, input.q)?;
        for k in 0..n {
            tau[k] += g[k];
        }
        let j = rbd::frame_jacobian(&self.model, &mut self.ws, input.q, self.tool)?;
        let f = self.force;
        for k in 0..n {
            tau[k] += j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z;
        }
        Ok(())
    }
    fn name(&self) -> &str {
        "tool_force"
    }
}

/// A cylinder of radius r whose axis is along world x, with its top line through `top`.
pub fn cylinder_under(top: Vector3<f64>, r: f64) -> constraints::Cylinder {
    // parry's cylinder axis is local +Y: rotate local Y onto world X
    let rot = nalgebra::Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    constraints::Cylinder::new(r, 1.0, rbd::Se3::new(rot, top - Vector3::new(0.0, 0.0, r))).unwrap()
}
