//! A point contact of a tool frame with a [`Surface`]: the constraint Φ(q) (eq. 7), its Jacobian
//! J_Φ (eq. 8), the derivative term J̇_Φ q̇ (eq. 13) and the free coordinates x with J_x, J̇_x
//! (Iskandar et al., RA-L 2023, Sec. III).
//!
//! With p(q) the tool point, J_p and J_ω the linear and angular rows of its world-aligned
//! Jacobian, n = ∇φ and H = ∇²φ at p (ARCHITECTURE.md):
//! - Φ = φ(p), J_Φ = nᵀ J_p, J̇_Φ = nᵀ J̇_p + (H ṗ)ᵀ J_p, J̇_Φ q̇ = nᵀ J̇_p q̇ + ṗᵀ H ṗ;
//! - free coordinates (m − c = 5 for a point contact): x_t = S (u, v) with S the surface's
//!   coordinate scale (lengths), J_t = S ∂uv/∂p J_p, J̇_t q̇ = S (∂uv/∂p J̇_p q̇ + (ṗᵀH_u ṗ, ṗᵀH_v ṗ));
//!   then three angular-velocity rows J_ω (world axes), J̇_ω q̇ from rbd;
//! - desired orientation R_des (tool z against n, [`crate::desired_tool_rotation`]), its angular
//!   velocity ω_des = W ṗ, and the orientation error [`crate::orientation_error`].
//!
//! c = 1 (the normal direction). The workspace stores J_Φ as a c × n matrix and J_x as an
//! (m − c) × n matrix so that contacts with c > 1 (e.g. a constrained tool rotation) fit the
//! same API.

use nalgebra::{DMatrix, DVector, Matrix2x3, Matrix3, Vector2, Vector3};
use rbd::{FrameId, Model, Se3};

use crate::error::{ConstraintError, Result};
use crate::orientation::{desired_tool_rotation, orientation_error};
use crate::surface::{Surface, SurfacePoint};

/// Number of constrained directions of a point contact (the normal).
pub const C_POINT: usize = 1;
/// Number of free task coordinates of a point contact (2 tangential + 3 rotational).
pub const M_FREE_POINT: usize = 5;

/// A tool frame of a robot in point contact with a surface.
#[derive(Clone, Debug)]
pub struct ContactConstraint<S: Surface> {
    surface: S,
    tool: FrameId,
    yaw: f64,
}

/// Preallocated results of [`ContactConstraint::update`] for one model.
#[derive(Clone, Debug)]
pub struct ConstraintWorkspace {
    nv: usize,
    /// The surface query at the tool point.
    pub(crate) sp: SurfacePoint,
    pub(crate) tool_pose: Se3,
    pub(crate) p_dot: Vector3<f64>,
    pub(crate) omega: Vector3<f64>,
    pub(crate) phi: DVector<f64>,
    pub(crate) j_phi: DMatrix<f64>,
    pub(crate) j_phi_dot: DMatrix<f64>,
    pub(crate) j_phi_dot_qd: DVector<f64>,
    pub(crate) x_t: Vector2<f64>,
    pub(crate) j_x: DMatrix<f64>,
    pub(crate) j_x_dot: DMatrix<f64>,
    pub(crate) j_x_dot_qd: DVector<f64>,
    pub(crate) r_des: Matrix3<f64>,
    pub(crate) omega_des: Vector3<f64>,
    pub(crate) e_o: Vector3<f64>,
}

impl ConstraintWorkspace {
    /// Buffers for a point contact on `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        Self {
            nv: n,
            sp: SurfacePoint::default(),
            tool_pose: Se3::identity(),
            p_dot: Vector3::zeros(),
            omega: Vector3::zeros(),
            phi: DVector::zeros(C_POINT),
            j_phi: DMatrix::zeros(C_POINT, n),
            j_phi_dot: DMatrix::zeros(C_POINT, n),
            j_phi_dot_qd: DVector::zeros(C_POINT),
            x_t: Vector2::zeros(),
            j_x: DMatrix::zeros(M_FREE_POINT, n),
            j_x_dot: DMatrix::zeros(M_FREE_POINT, n),
            j_x_dot_qd: DVector::zeros(M_FREE_POINT),
            r_des: Matrix3::identity(),
            omega_des: Vector3::zeros(),
            e_o: Vector3::zeros(),
        }
    }

    /// The surface query at the tool point (φ, n, ∇²φ, tangent frame, coordinates).
    pub fn surface_point(&self) -> &SurfacePoint {
        &self.sp
    }
    /// World placement of the tool frame.
    pub fn tool_pose(&self) -> &Se3 {
        &self.tool_pose
    }
    /// Velocity ṗ of the tool point (world).
    pub fn tool_velocity(&self) -> &Vector3<f64> {
        &self.p_dot
    }
    /// Angular velocity ω of the tool (world).
    pub fn tool_angular_velocity(&self) -> &Vector3<f64> {
        &self.omega
    }
    /// Φ(q) (c-vector), eq. (7): the signed distance of the tool point \[m\].
    pub fn phi(&self) -> &DVector<f64> {
        &self.phi
    }
    /// J_Φ (c × n), eq. (8).
    pub fn j_phi(&self) -> &DMatrix<f64> {
        &self.j_phi
    }
    /// J̇_Φ (c × n).
    pub fn j_phi_dot(&self) -> &DMatrix<f64> {
        &self.j_phi_dot
    }
    /// J̇_Φ q̇ (c-vector), the term of eq. (13).
    pub fn j_phi_dot_qd(&self) -> &DVector<f64> {
        &self.j_phi_dot_qd
    }
    /// Tangential free coordinates x_t = S (u, v) \[m\].
    pub fn x_tangential(&self) -> &Vector2<f64> {
        &self.x_t
    }
    /// J_x ((m − c) × n): rows 0–1 tangential, rows 2–4 angular velocity (world axes).
    pub fn j_x(&self) -> &DMatrix<f64> {
        &self.j_x
    }
    /// J̇_x ((m − c) × n).
    pub fn j_x_dot(&self) -> &DMatrix<f64> {
        &self.j_x_dot
    }
    /// J̇_x q̇ ((m − c)-vector).
    pub fn j_x_dot_qd(&self) -> &DVector<f64> {
        &self.j_x_dot_qd
    }
    /// Desired tool rotation following the surface normal.
    pub fn r_des(&self) -> &Matrix3<f64> {
        &self.r_des
    }
    /// Angular velocity of R_des along the tool motion, ω_des = W ṗ (world).
    pub fn omega_des(&self) -> &Vector3<f64> {
        &self.omega_des
    }
    /// Orientation error of the tool with respect to R_des (world axes).
    pub fn orientation_error(&self) -> &Vector3<f64> {
        &self.e_o
    }
}

impl<S: Surface> ContactConstraint<S> {
    /// A contact of the frame `tool_frame` of `model` with `surface`; the desired tool x axis is
    /// along the surface's `tangent_u` (yaw 0).
    pub fn new(model: &Model, tool_frame: &str, surface: S) -> Result<Self> {
        Ok(Self { surface, tool: model.frame_id(tool_frame)?, yaw: 0.0 })
    }

    /// Turn the desired tool x axis by `yaw` \[rad\] about the normal, from `tangent_u` towards
    /// `tangent_v`.
    pub fn with_yaw(mut self, yaw: f64) -> Self {
        self.yaw = yaw;
        self
    }

    /// The yaw of the desired tool x axis about the normal \[rad\] ([`ContactConstraint::with_yaw`]).
    pub fn yaw(&self) -> f64 {
        self.yaw
    }

    /// The surface.
    pub fn surface(&self) -> &S {
        &self.surface
    }

    /// The tool frame.
    pub fn tool_frame(&self) -> FrameId {
        self.tool
    }

    /// Evaluate the constraint at (q, q̇): Φ, J_Φ, J̇_Φ, J̇_Φ q̇, x, J_x, J̇_x, J̇_x q̇, R_des,
    /// ω_des and the orientation error, into `ws`. `rbd_ws` is left holding the tool frame's J
    /// and J̇ (world-aligned). Allocation-free. When the dynamics of the same state are needed
    /// too, run [`rbd::compute_all_terms`] once and call [`ContactConstraint::update_from_terms`].
    pub fn update(
        &self,
        model: &Model,
        rbd_ws: &mut rbd::Workspace,
        ws: &mut ConstraintWorkspace,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<()> {
        self.check_workspace(model, ws)?;
        // kinematics of the tool frame: pose, twist, J, J̇, J̇q̇ (one pass)
        let fm = rbd::frame_motion(model, rbd_ws, q, qd, self.tool)?;
        self.fill(model, rbd_ws, ws, &fm)
    }

    /// The same as [`ContactConstraint::update`], reading the tool kinematics from the state of
    /// the last [`rbd::compute_all_terms`] on `rbd_ws` instead of walking the tree again
    /// (a typed `NotComputed` error when it was not run).
    pub fn update_from_terms(
        &self,
        model: &Model,
        rbd_ws: &mut rbd::Workspace,
        ws: &mut ConstraintWorkspace,
    ) -> Result<()> {
        self.check_workspace(model, ws)?;
        let fm = rbd::get_frame_motion(model, rbd_ws, self.tool)?;
        self.fill(model, rbd_ws, ws, &fm)
    }

    fn check_workspace(&self, model: &Model, ws: &ConstraintWorkspace) -> Result<()> {
        if ws.nv != model.nv() {
            return Err(ConstraintError::WorkspaceMismatch { ws_nv: ws.nv, nv: model.nv() });
        }
        Ok(())
    }

    /// Φ, J_Φ, … from the tool frame motion `fm` and its J, J̇ in `rbd_ws` (eq. 7, 8, 13).
    fn fill(
        &self,
        model: &Model,
        rbd_ws: &rbd::Workspace,
        ws: &mut ConstraintWorkspace,
        fm: &rbd::FrameMotion,
    ) -> Result<()> {
        ws.tool_pose = fm.placement;
        ws.p_dot = fm.velocity.lin;
        ws.omega = fm.velocity.ang;
        // surface at the tool point
        self.surface.query(&fm.placement.translation, &mut ws.sp)?;
        let sp = &ws.sp;
        let (n, h, pd) = (sp.normal, sp.hessian, ws.p_dot);
        let ndot = h * pd;
        let [su, sv] = self.surface.coordinate_scale();
        let g: Matrix2x3<f64> = Matrix2x3::from_rows(&[sp.duv_dp.row(0) * su, sp.duv_dp.row(1) * sv]);
        let gdot: Matrix2x3<f64> = Matrix2x3::from_rows(&[
            (sp.d2uv_dp2[0] * pd).transpose() * su,
            (sp.d2uv_dp2[1] * pd).transpose() * sv,
        ]);
        let (j, jdot) = (rbd_ws.jacobian(), rbd_ws.jacobian_dot());
        // column by column: J_Φ = nᵀJ_p, J̇_Φ = nᵀJ̇_p + ṅᵀJ_p, tangential and angular rows of J_x
        for k in 0..model.nv() {
            let jp = Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)]);
            let jpd = Vector3::new(jdot[(0, k)], jdot[(1, k)], jdot[(2, k)]);
            ws.j_phi[(0, k)] = n.dot(&jp);
            ws.j_phi_dot[(0, k)] = n.dot(&jpd) + ndot.dot(&jp);
            let jt = g * jp;
            let jtd = g * jpd + gdot * jp;
            ws.j_x[(0, k)] = jt.x;
            ws.j_x[(1, k)] = jt.y;
            ws.j_x_dot[(0, k)] = jtd.x;
            ws.j_x_dot[(1, k)] = jtd.y;
            for r in 0..3 {
                ws.j_x[(2 + r, k)] = j[(3 + r, k)];
                ws.j_x_dot[(2 + r, k)] = jdot[(3 + r, k)];
            }
        }
        // Φ, J̇_Φq̇ = nᵀJ̇_pq̇ + ṗᵀHṗ (eq. 13), x_t, J̇_xq̇
        let acc_lin = fm.jdot_qd.fixed_rows::<3>(0).into_owned();
        ws.phi[0] = sp.phi;
        ws.j_phi_dot_qd[0] = n.dot(&acc_lin) + pd.dot(&ndot);
        ws.x_t = Vector2::new(sp.uv.x * su, sp.uv.y * sv);
        let jtdqd = g * acc_lin
            + Vector2::new(su * pd.dot(&(sp.d2uv_dp2[0] * pd)), sv * pd.dot(&(sp.d2uv_dp2[1] * pd)));
        ws.j_x_dot_qd[0] = jtdqd.x;
        ws.j_x_dot_qd[1] = jtdqd.y;
        for r in 0..3 {
            ws.j_x_dot_qd[2 + r] = fm.jdot_qd[3 + r];
        }
        // desired orientation following the normal, its rate, and the orientation error
        ws.r_des = desired_tool_rotation(&n, &sp.tangent_u, &sp.tangent_v, self.yaw);
        ws.omega_des = sp.frame_rate * pd;
        ws.e_o = orientation_error(&fm.placement.rotation, &ws.r_des);
        Ok(())
    }
}
