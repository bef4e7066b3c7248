//! Compute once, read many: one validated forward pass and one backward pass over the tree
//! that leave everything a 1 kHz task-space controller or a simulator step needs in the
//! workspace (Pinocchio's `computeAllTerms` and its compute/get pairs; MuJoCo's position and
//! velocity stages of `mj_forward`).
//!
//! [`compute_all_terms`] fills, at one (q, q̇):
//! - per body: placement, world joint axis S_i and its rate Ṡ_i = v_i × S_i, world twist v_i,
//!   bias acceleration a_i at q̈ = 0 (with the base offset a₀ = −g), world inertia;
//! - M (CRBA, world composite inertias, plus the joint armature diag(a)), C q̇ + g (RNEA at q̈ = 0) and g = S_iᵀ I^c_i a₀ (from the
//!   same composite inertias), read with [`Workspace::mass_matrix`],
//!   [`Workspace::nonlinear_effects`] and [`Workspace::gravity_torques`].
//!
//! The getters then read the workspace without another pass over the tree: any frame's
//! placement ([`get_frame_placement`]), Jacobian ([`get_frame_jacobian`]) and the full
//! [`FrameMotion`] with J̇ and J̇ q̇ ([`get_frame_motion`]); the Coriolis matrix is one more
//! backward pass over the same data ([`compute_coriolis`]), and the tree Cholesky factor of M is
//! [`crate::cholesky::factor`]. A getter called before `compute_all_terms`, or after another
//! algorithm overwrote the buffers, is the typed [`RbdError::NotComputed`].

use nalgebra::{DMatrix, DVector, Vector6};

use crate::check;
use crate::error::{RbdError, Result};
use crate::jacobian::{self, FrameMotion};
use crate::kinematics;
use crate::model::{FrameId, Model};
use crate::spatial::{Motion, Se3};
use crate::workspace::Workspace;
use crate::{crba, rnea};

/// The fused pass at (q, q̇): placements, world axes S and Ṡ, twists, bias accelerations and
/// world inertias (forward), then M, C q̇ + g and g (backward). Validates q and q̇ once.
///
/// Same values as [`crate::crba()`], [`crate::nonlinear_effects`] and
/// [`crate::generalized_gravity`] (to round-off), in one pass each way. Afterwards the
/// getters of this module and [`compute_coriolis`] read the workspace. Allocation-free.
pub fn compute_all_terms(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> Result<()> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    // forward: placements, S, Ṡ, v, a (q̈ = 0, a₀ = −g), I, f = I a + v ×* I v
    rnea::forward(model, ws, q, rnea::PassInput::new(Some(qd), None));
    // backward: C q̇ + g (RNEA) and the composite inertias, then M (CRBA) and g = Sᵀ I^c a₀ from them
    for i in (0..model.bodies.len()).rev() {
        rnea::backward_step(model, ws, i);
    }
    crba::pass(model, ws);
    let a0 = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for i in 0..model.bodies.len() {
        ws.g[i] = Motion::from_vector(&ws.s_o[i]).dot(&ws.ic[i].mul_motion(&a0));
    }
    ws.nle.copy_from(&ws.tau);
    check::output("mass matrix", ws.m.as_slice())?;
    check::output("nonlinear effects", ws.nle.as_slice())?;
    check::output("generalized gravity", ws.g.as_slice())?;
    // non-finite placements, twists or bias accelerations make M or C q̇ + g non-finite too
    ws.stages.terms = true;
    Ok(())
}

fn require_terms(ws: &Workspace, what: &'static str) -> Result<()> {
    if ws.stages.terms { Ok(()) } else { Err(RbdError::NotComputed { what, needs: "compute_all_terms" }) }
}

/// The Coriolis matrix C(q, q̇) at the state of the last [`compute_all_terms`] (one backward
/// pass over its world inertias, axes and twists; Pinocchio's `computeCoriolisMatrix` reads
/// the same data). Same value as [`crate::coriolis_matrix`]. Result in [`Workspace::coriolis`].
pub fn compute_coriolis<'w>(model: &Model, ws: &'w mut Workspace) -> Result<&'w DMatrix<f64>> {
    check::workspace(model, ws)?;
    require_terms(ws, "the Coriolis matrix")?;
    crate::coriolis::pass(model, ws);
    check::output("Coriolis matrix", ws.c.as_slice())?;
    Ok(&ws.c)
}

/// World placement of frame `id` at the configuration of the last [`compute_all_terms`].
pub fn get_frame_placement(model: &Model, ws: &Workspace, id: FrameId) -> Result<Se3> {
    check::workspace(model, ws)?;
    check::frame(model, id)?;
    require_terms(ws, "the frame placement")?;
    let x = kinematics::frame(model, ws, id);
    check::output_se3("frame placement", &x)?;
    Ok(x)
}

/// Frame Jacobian of `id` (6 × nv, [linear; angular], world axes at the frame origin) from the
/// world axes of the last [`compute_all_terms`]; stored in [`Workspace::jacobian`].
pub fn get_frame_jacobian<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    id: FrameId,
) -> Result<&'w nalgebra::Matrix6xX<f64>> {
    check::workspace(model, ws)?;
    check::frame(model, id)?;
    require_terms(ws, "the frame Jacobian")?;
    jacobian::fill_jacobian(model, ws, id);
    check::output("frame Jacobian", ws.j.as_slice())?;
    Ok(&ws.j)
}

/// Placement, twist, J, J̇ (left in [`Workspace::jacobian`] and [`Workspace::jacobian_dot`])
/// and J̇ q̇ of frame `id` at the state of the last [`compute_all_terms`]. Same values as
/// [`crate::frame_motion`]. J̇ q̇ is the classical acceleration of the origin at q̈ = 0,
/// `p̈ = a_lin + a_ang × p + ω × ṗ`, with a the body's bias acceleration of the forward pass
/// (without the gravity offset).
pub fn get_frame_motion(model: &Model, ws: &mut Workspace, id: FrameId) -> Result<FrameMotion> {
    check::workspace(model, ws)?;
    check::frame(model, id)?;
    require_terms(ws, "the frame motion")?;
    let (p, pdot) = jacobian::fill_jacobian_dot(model, ws, id);
    let placement = kinematics::frame(model, ws, id);
    let velocity = kinematics::frame_twist(model, ws, id, &p);
    let jdot_qd = match model.frames[id.0].body {
        Some(b) => {
            let a0 = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
            let a = Motion::new(ws.oa[b].lin - a0.lin, ws.oa[b].ang);
            let lin = a.lin + a.ang.cross(&p) + velocity.ang.cross(&pdot);
            Vector6::new(lin.x, lin.y, lin.z, a.ang.x, a.ang.y, a.ang.z)
        }
        None => Vector6::zeros(),
    };
    ws.jdot_qd = jdot_qd;
    check::output_se3("frame placement", &placement)?;
    check::output_motion("frame twist", &velocity)?;
    check::output("frame Jacobian derivative", ws.jdot.as_slice())?;
    check::output("J̇ q̇", jdot_qd.as_slice())?;
    Ok(FrameMotion { placement, velocity, jdot_qd })
}

/// M⁻¹ from the tree-sparse factor of the last [`crate::cholesky::factor`] (one solve per
/// column), into [`Workspace::mass_matrix_inverse`].
pub fn get_mass_matrix_inverse<'w>(model: &Model, ws: &'w mut Workspace) -> Result<&'w DMatrix<f64>> {
    check::workspace(model, ws)?;
    if !ws.stages.factor {
        return Err(RbdError::NotComputed { what: "M⁻¹", needs: "cholesky::factor" });
    }
    crate::cholesky::inverse_from_factor(model, ws);
    check::output("M⁻¹", ws.minv.as_slice())?;
    Ok(&ws.minv)
}

/// Whether the workspace holds the results of [`compute_all_terms`] (no other algorithm has
/// overwritten them since).
pub fn terms_computed(ws: &Workspace) -> bool {
    ws.stages.terms
}

/// Whether the workspace holds a valid Cholesky factor of its M.
pub fn factor_computed(ws: &Workspace) -> bool {
    ws.stages.factor
}
