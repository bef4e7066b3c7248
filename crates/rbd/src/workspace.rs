//! Preallocated state and scratch for every algorithm (Pinocchio's Data, MuJoCo's mjData).
//!
//! `Workspace::new(&model)` allocates everything once; afterwards no algorithm allocates. Each
//! algorithm writes into the workspace and returns a reference to its result; the accessors
//! below read the results of the last call that filled them.

use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Vector6};

#[cfg(doc)]
use crate::error::RbdError;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion, Se3};

/// Which results of the fused pass the workspace holds (compute/get pairs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Stages {
    /// [`crate::compute_all_terms`]: placements, world axes S and Ṡ, velocities, bias
    /// accelerations, M, C q̇ + g and g, all at one (q, q̇).
    pub(crate) terms: bool,
    /// [`crate::cholesky::factor`]: L of the M currently in the workspace.
    pub(crate) factor: bool,
}

/// Preallocated buffers sized for one [`Model`]. All 6-vectors are [linear; angular].
#[derive(Clone, Debug)]
pub struct Workspace {
    pub(crate) nv: usize,
    pub(crate) nframes: usize,
    /// What the buffers hold; every pass that overwrites a stage clears its flag.
    pub(crate) stages: Stages,
    /// Placement of body i in its parent body (`X_T X_J(q_i)`), per body.
    pub(crate) li_m_i: Vec<Se3>,
    /// Placement of body i in the world, per body.
    pub(crate) o_m_i: Vec<Se3>,
    /// Placement of each frame in the world, per frame.
    pub(crate) o_m_f: Vec<Se3>,
    /// Body spatial velocity in body coordinates, per body (ABA).
    pub(crate) v: Vec<Motion>,
    /// Body spatial velocity in world coordinates (at the world origin), per body.
    pub(crate) ov: Vec<Motion>,
    /// Body spatial acceleration (with the gravity offset) in body coordinates (ABA).
    pub(crate) a: Vec<Motion>,
    /// Spatial inertia of body i in world coordinates (Pinocchio's `oinertias`).
    pub(crate) oi: Vec<Inertia>,
    /// Composite inertia of the subtree of body i in world coordinates (CRBA; `oYcrb`).
    pub(crate) ic: Vec<Inertia>,
    /// Body bias acceleration at q̈ = 0 in world coordinates (at the world origin), with the
    /// gravity offset a₀ = (−g, 0) of the base (compute_all_terms).
    pub(crate) oa: Vec<Motion>,
    /// Body net force at q̈ = 0 in world coordinates, then its subtree sum (compute_all_terms).
    pub(crate) of: Vec<Force>,
    /// World-frame composite Coriolis factor B (Coriolis matrix).
    pub(crate) obc: Vec<Matrix6<f64>>,
    /// World-frame joint axis S_i and its time derivative, per body.
    pub(crate) s_o: Vec<Vector6<f64>>,
    pub(crate) sdot_o: Vec<Vector6<f64>>,
    /// ABA: articulated inertia, bias force, U = I^A S, D = Sᵀ U, u = τ − Sᵀ p^A, c = v × S q̇.
    pub(crate) ia: Vec<Matrix6<f64>>,
    pub(crate) pa: Vec<Vector6<f64>>,
    pub(crate) u_vec: Vec<Vector6<f64>>,
    pub(crate) d: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) c_bias: Vec<Motion>,
    /// Size of the subtree of body i (bodies i..i + subtree[i] in depth-first order).
    pub(crate) subtree: Vec<usize>,
    /// M⁻¹ recursion: the 6 × n force block of the subtree of body i (Pinocchio's `Fcrb`).
    pub(crate) fcrb: Vec<Matrix6xX<f64>>,
    /// g(q) pass: mass and world first moment m c of the subtree of body i.
    pub(crate) sub_mass: Vec<f64>,
    pub(crate) sub_h: Vec<nalgebra::Vector3<f64>>,
    /// Joint torques of the last RNEA.
    pub(crate) tau: DVector<f64>,
    /// Generalized gravity g(q).
    pub(crate) g: DVector<f64>,
    /// Nonlinear effects C(q, q̇) q̇ + g(q).
    pub(crate) nle: DVector<f64>,
    /// Joint accelerations of the last forward dynamics.
    pub(crate) qdd: DVector<f64>,
    /// Mass matrix (full, symmetric).
    pub(crate) m: DMatrix<f64>,
    /// Coriolis matrix.
    pub(crate) c: DMatrix<f64>,
    /// Cholesky factor L of M = Lᵀ L (lower triangle, tree-sparse), RBDA §6.5.
    pub(crate) l: DMatrix<f64>,
    /// M⁻¹ of the last [`crate::cholesky::mass_matrix_inverse`].
    pub(crate) minv: DMatrix<f64>,
    /// Scratch joint-space vector (a column of M⁻¹).
    pub(crate) col: DVector<f64>,
    /// Frame Jacobian (6 × nv).
    pub(crate) j: Matrix6xX<f64>,
    /// Time derivative of the frame Jacobian (6 × nv).
    pub(crate) jdot: Matrix6xX<f64>,
    /// J̇ q̇ of the last call.
    pub(crate) jdot_qd: Vector6<f64>,
}

/// Subtree sizes from the parent array (parent(i) < i, depth-first order: the subtree of i is
/// the contiguous range i..i + size).
fn subtree_sizes(model: &Model) -> Vec<usize> {
    let bodies = model.bodies();
    let mut size = vec![1; bodies.len()];
    for i in (0..bodies.len()).rev() {
        if let Some(p) = bodies[i].parent {
            size[p] += size[i];
        }
    }
    size
}

impl Workspace {
    /// Allocate every buffer for `model`, refusing models whose dense buffers would be too
    /// large: [`RbdError::ModelTooLarge`] when `model.nv()` > [`crate::limits::MAX_DENSE_NV`].
    ///
    /// The workspace holds four dense nv × nv matrices (M, C, L, M⁻¹) and the nv blocks of
    /// 6 × nv of the M⁻¹ recursion: about 80 · nv² bytes (4 MB at nv = 200, 320 MB at 2,000),
    /// plus O(nv + frames) for the rest. Use this for models from untrusted URDFs.
    pub fn try_new(model: &Model) -> Result<Self> {
        crate::validate::dense_size(model.nv())?;
        Ok(Self::new(model))
    }

    /// Allocate every buffer for `model` (about 80 · nv² bytes, see [`Workspace::try_new`]).
    ///
    /// Infallible for the models of a robot arm or hand (nv of tens); for a model of unknown
    /// size prefer [`Workspace::try_new`], which refuses nv > [`crate::limits::MAX_DENSE_NV`]
    /// instead of attempting a multi-gigabyte allocation.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        let nf = model.frames().len();
        Self {
            nv: n,
            nframes: nf,
            stages: Stages::default(),
            li_m_i: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            o_m_f: vec![Se3::identity(); nf],
            v: vec![Motion::zero(); n],
            ov: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            oi: vec![Inertia::zero(); n],
            ic: vec![Inertia::zero(); n],
            oa: vec![Motion::zero(); n],
            of: vec![Force::zero(); n],
            obc: vec![Matrix6::zeros(); n],
            s_o: vec![Vector6::zeros(); n],
            sdot_o: vec![Vector6::zeros(); n],
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u_vec: vec![Vector6::zeros(); n],
            d: vec![0.0; n],
            u: vec![0.0; n],
            c_bias: vec![Motion::zero(); n],
            subtree: subtree_sizes(model),
            fcrb: vec![Matrix6xX::zeros(n); n],
            sub_mass: vec![0.0; n],
            sub_h: vec![nalgebra::Vector3::zeros(); n],
            tau: DVector::zeros(n),
            g: DVector::zeros(n),
            nle: DVector::zeros(n),
            qdd: DVector::zeros(n),
            m: DMatrix::zeros(n, n),
            c: DMatrix::zeros(n, n),
            l: DMatrix::zeros(n, n),
            minv: DMatrix::zeros(n, n),
            col: DVector::zeros(n),
            j: Matrix6xX::zeros(n),
            jdot: Matrix6xX::zeros(n),
            jdot_qd: Vector6::zeros(),
        }
    }

    /// World placement of every body after the last kinematics pass.
    pub fn body_placements(&self) -> &[Se3] {
        &self.o_m_i
    }

    /// World placement of every frame after the last [`crate::forward_kinematics`].
    pub fn frame_placements(&self) -> &[Se3] {
        &self.o_m_f
    }

    /// Body spatial velocities in world coordinates (at the world origin) after the last pass
    /// that computed velocities.
    pub fn body_velocities_world(&self) -> &[Motion] {
        &self.ov
    }

    /// Joint torques of the last [`crate::rnea()`].
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// g(q) of the last [`crate::generalized_gravity`].
    pub fn gravity_torques(&self) -> &DVector<f64> {
        &self.g
    }

    /// C q̇ + g of the last [`crate::nonlinear_effects`].
    pub fn nonlinear_effects(&self) -> &DVector<f64> {
        &self.nle
    }

    /// q̈ of the last forward dynamics.
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }

    /// M of the last [`crate::crba()`] (full symmetric).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.m
    }

    /// C of the last [`crate::coriolis_matrix`].
    pub fn coriolis(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// The factor L (M = Lᵀ L) of the last [`crate::cholesky::factor`].
    pub fn cholesky_factor(&self) -> &DMatrix<f64> {
        &self.l
    }

    /// M⁻¹ of the last [`crate::cholesky::mass_matrix_inverse`].
    pub fn mass_matrix_inverse(&self) -> &DMatrix<f64> {
        &self.minv
    }

    /// J of the last Jacobian call.
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.j
    }

    /// J̇ of the last [`crate::frame_jacobian_dot`].
    pub fn jacobian_dot(&self) -> &Matrix6xX<f64> {
        &self.jdot
    }
}
