//! Frame Jacobians J(q), their time derivative J̇(q, q̇) and J̇ q̇ (RBDA §4.7, Jacobian columns
//! from the world-frame motion subspaces; derivative by Ṡ_j = v_j × S_j, RBDA eq. 2.37/5.8).
//!
//! Rows are [linear; angular] in **world axes at the frame origin** (Pinocchio's
//! LOCAL_WORLD_ALIGNED): `J q̇ = (ṗ, ω)` with `p` the frame origin. The body-frame variant
//! ([`frame_jacobian_local`]) expresses both parts in the frame's own axes (Pinocchio's LOCAL).

use nalgebra::{DVector, Matrix6xX, Vector3, Vector6};

use crate::check;
use crate::error::Result;
use crate::kinematics;
use crate::model::{FrameId, Model};
use crate::spatial::{Motion, Se3};
use crate::workspace::Workspace;

#[inline]
fn set_col(j: &mut Matrix6xX<f64>, c: usize, lin: &Vector3<f64>, ang: &Vector3<f64>) {
    let mut col = j.column_mut(c);
    col[0] = lin.x;
    col[1] = lin.y;
    col[2] = lin.z;
    col[3] = ang.x;
    col[4] = ang.y;
    col[5] = ang.z;
}

/// Fill ws.j with the LWA Jacobian of frame `id` from the world joint axes (placements and
/// axes already computed); returns the frame origin p.
pub(crate) fn fill_jacobian(model: &Model, ws: &mut Workspace, id: FrameId) -> Vector3<f64> {
    ws.j.fill(0.0);
    let p = kinematics::frame(model, ws, id).translation;
    let mut body = model.frames[id.0].body;
    // walk the ancestors of the frame's body: column j = [s_lin + s_ang × p; s_ang]
    while let Some(b) = body {
        let s = Motion::from_vector(&ws.s_o[b]);
        set_col(&mut ws.j, b, &(s.lin + s.ang.cross(&p)), &s.ang);
        body = model.bodies[b].parent;
    }
    p
}

/// Frame Jacobian J (6 × nv), [linear; angular] in world axes at the frame origin.
///
/// `J q̇` is (velocity of the frame origin, angular velocity), both in world axes. Columns of
/// joints that do not move the frame are zero. Stored in [`Workspace::jacobian`].
pub fn frame_jacobian<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    id: FrameId,
) -> Result<&'w Matrix6xX<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::frame(model, id)?;
    kinematics::placements_and_axes(model, ws, q);
    fill_jacobian(model, ws, id);
    check::output("frame Jacobian", ws.j.as_slice())?;
    Ok(&ws.j)
}

/// Body-frame Jacobian (6 × nv): [linear; angular] in the frame's own axes at its origin
/// (Pinocchio's LOCAL), `J_local = diag(Rᵀ, Rᵀ) J` with R the frame's world rotation.
pub fn frame_jacobian_local<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    id: FrameId,
) -> Result<&'w Matrix6xX<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::frame(model, id)?;
    kinematics::placements_and_axes(model, ws, q);
    fill_jacobian(model, ws, id);
    let rt = kinematics::frame(model, ws, id).rotation.transpose();
    for mut col in ws.j.column_iter_mut() {
        let lin = rt * Vector3::new(col[0], col[1], col[2]);
        let ang = rt * Vector3::new(col[3], col[4], col[5]);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
    check::output("frame Jacobian", ws.j.as_slice())?;
    Ok(&ws.j)
}

/// Time derivative J̇(q, q̇) of the world-aligned frame Jacobian (6 × nv); also fills J.
///
/// With `S_j` the world-frame axis of joint j (at the world origin) and `v_j` its body's
/// world-frame twist, `Ṡ_j = v_j × S_j` (RBDA eq. 2.37). Column j of J is
/// `[s_lin + s_ang × p; s_ang]`, so its derivative is
/// `[ṡ_lin + ṡ_ang × p + s_ang × ṗ; ṡ_ang]`, with `ṗ` the velocity of the frame origin.
/// Stored in [`Workspace::jacobian_dot`] (and J in [`Workspace::jacobian`]).
pub fn frame_jacobian_dot<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    id: FrameId,
) -> Result<&'w Matrix6xX<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    check::frame(model, id)?;
    kinematics::velocities(model, ws, q, qd);
    fill_jacobian_dot(model, ws, id);
    check::output("frame Jacobian", ws.j.as_slice())?;
    check::output("frame Jacobian derivative", ws.jdot.as_slice())?;
    Ok(&ws.jdot)
}

/// Fill J and J̇ from the world axes and their rates (velocities already computed); returns
/// the frame origin p and its velocity ṗ.
pub(crate) fn fill_jacobian_dot(
    model: &Model,
    ws: &mut Workspace,
    id: FrameId,
) -> (Vector3<f64>, Vector3<f64>) {
    let p = fill_jacobian(model, ws, id);
    ws.jdot.fill(0.0);
    let Some(kb) = model.frames[id.0].body else {
        return (p, Vector3::zeros());
    };
    // velocity of the frame origin
    let ovk = ws.ov[kb];
    let pdot = ovk.lin + ovk.ang.cross(&p);
    let mut body = Some(kb);
    while let Some(b) = body {
        let s = Motion::from_vector(&ws.s_o[b]);
        let sd = Motion::from_vector(&ws.sdot_o[b]);
        let lin = sd.lin + sd.ang.cross(&p) + s.ang.cross(&pdot);
        set_col(&mut ws.jdot, b, &lin, &sd.ang);
        body = model.bodies[b].parent;
    }
    (p, pdot)
}

/// J̇ q̇ of a frame: the classical acceleration of the frame origin and the angular
/// acceleration at q̈ = 0, in world axes (Pinocchio's `getFrameClassicalAcceleration`, LWA,
/// after `forwardKinematics(q, q̇, 0)`). Fills J and J̇ as well.
pub fn frame_jdot_qd(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    id: FrameId,
) -> Result<Vector6<f64>> {
    frame_jacobian_dot(model, ws, q, qd, id)?;
    ws.jdot_qd = &ws.jdot * qd;
    check::output("J̇ q̇", ws.jdot_qd.as_slice())?;
    Ok(ws.jdot_qd)
}

/// Pose, twist and J̇q̇ of one frame, from one kinematics pass ([`frame_motion`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameMotion {
    /// Placement of the frame in world.
    pub placement: Se3,
    /// Twist `J q̇`: [velocity of the frame origin; angular velocity], world axes.
    pub velocity: Motion,
    /// `J̇ q̇`: classical acceleration of the origin and angular acceleration at q̈ = 0.
    pub jdot_qd: Vector6<f64>,
}

/// Everything a task-space controller needs about one frame in one pass: placement, twist,
/// J and J̇ (left in [`Workspace::jacobian`] and [`Workspace::jacobian_dot`]) and J̇ q̇.
/// Same values as [`frame_placement`](crate::frame_placement), [`frame_velocity`](crate::frame_velocity),
/// [`frame_jacobian_dot`] and [`frame_jdot_qd`], computed once.
pub fn frame_motion(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    id: FrameId,
) -> Result<FrameMotion> {
    frame_jacobian_dot(model, ws, q, qd, id)?;
    let placement = kinematics::frame(model, ws, id);
    let twist = &ws.j * qd;
    ws.jdot_qd = &ws.jdot * qd;
    check::output_se3("frame placement", &placement)?;
    check::output("frame twist", twist.as_slice())?;
    check::output("J̇ q̇", ws.jdot_qd.as_slice())?;
    Ok(FrameMotion { placement, velocity: Motion::from_vector(&twist), jdot_qd: ws.jdot_qd })
}
