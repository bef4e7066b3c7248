//! Forward kinematics: body and frame placements, body velocities (RBDA §4.4, Table 4.1 joint
//! models; the forward pass of RNEA, RBDA §5.3, eq. 5.7 for velocities).

use nalgebra::{DVector, Vector3};

use crate::check;
use crate::error::Result;
use crate::model::{FrameId, Model};
use crate::spatial::{Motion, Se3};
use crate::workspace::Workspace;

// ---- per-body steps (shared by every pass; inputs already validated) ----

/// Placement of body i: `li_m_i = X_T X_J(q_i)`, `o_m_i = o_m_parent li_m_i`.
#[inline]
pub(crate) fn place_body(model: &Model, ws: &mut Workspace, i: usize, q_i: f64) {
    ws.li_m_i[i] = model.axes[i].placement_in_parent(&model.bodies[i].x_tree, q_i);
    let p = model.parents[i];
    ws.o_m_i[i] = if p == usize::MAX { ws.li_m_i[i] } else { ws.o_m_i[p].compose(&ws.li_m_i[i]) };
}

/// World joint axis of body i (a unit twist at the world origin): `S_i = X_i S_J`.
#[inline]
pub(crate) fn world_axis(model: &Model, ws: &mut Workspace, i: usize) {
    ws.s_o[i] = model.axes[i].world_axis(&ws.o_m_i[i]);
}

/// World twist of body i, `v_i = v_λ + S_i q̇_i`, and the axis rate `Ṡ_i = v_i × S_i`
/// (RBDA eq. 2.37; in world coordinates velocities add without a transform).
#[inline]
pub(crate) fn world_velocity(model: &Model, ws: &mut Workspace, i: usize, qd_i: f64) {
    let s = Motion::from_vector(&ws.s_o[i]);
    let vj = s.scale(qd_i);
    ws.ov[i] = match model.bodies[i].parent {
        Some(p) => ws.ov[p] + vj,
        None => vj,
    };
    ws.sdot_o[i] = ws.ov[i].cross(&s).to_vector();
}

/// World spatial inertia of body i, `I_i = X_i* I_body X_i⁻¹`.
#[inline]
pub(crate) fn world_inertia(model: &Model, ws: &mut Workspace, i: usize) {
    ws.oi[i] = ws.o_m_i[i].act_inertia(&model.bodies[i].inertia);
}

// ---- passes (inputs already validated) ----

/// Placements of every body. Overwrites the placements, so every computed stage is cleared.
pub(crate) fn placements(model: &Model, ws: &mut Workspace, q: &DVector<f64>) {
    ws.stages = Default::default();
    for i in 0..model.bodies.len() {
        place_body(model, ws, i, q[i]);
    }
}

/// Placements and world joint axes of every body.
pub(crate) fn placements_and_axes(model: &Model, ws: &mut Workspace, q: &DVector<f64>) {
    ws.stages = Default::default();
    for i in 0..model.bodies.len() {
        place_body(model, ws, i, q[i]);
        world_axis(model, ws, i);
    }
}

/// Placements, world axes, world twists and axis rates of every body.
pub(crate) fn velocities(model: &Model, ws: &mut Workspace, q: &DVector<f64>, qd: &DVector<f64>) {
    ws.stages = Default::default();
    for i in 0..model.bodies.len() {
        place_body(model, ws, i, q[i]);
        world_axis(model, ws, i);
        world_velocity(model, ws, i, qd[i]);
    }
}

/// World inertias of every body (placements already computed).
pub(crate) fn world_inertias(model: &Model, ws: &mut Workspace) {
    for i in 0..model.bodies.len() {
        world_inertia(model, ws, i);
    }
}

/// World placements of all frames from the body placements.
pub(crate) fn frames(model: &Model, ws: &mut Workspace) {
    for (k, f) in model.frames.iter().enumerate() {
        ws.o_m_f[k] = match f.body {
            // the link and joint frames of a body are the body frame: nothing to compose
            Some(b) if is_identity(&f.placement) => ws.o_m_i[b],
            Some(b) => ws.o_m_i[b].compose(&f.placement),
            None => f.placement,
        };
    }
}

/// Whether `x` is exactly the identity (composing with it returns the other factor bit for bit).
#[inline]
fn is_identity(x: &Se3) -> bool {
    let (r, t) = (&x.rotation, &x.translation);
    t.x == 0.0
        && t.y == 0.0
        && t.z == 0.0
        && r[(0, 0)] == 1.0
        && r[(1, 1)] == 1.0
        && r[(2, 2)] == 1.0
        && r[(1, 0)] == 0.0
        && r[(2, 0)] == 0.0
        && r[(0, 1)] == 0.0
        && r[(2, 1)] == 0.0
        && r[(0, 2)] == 0.0
        && r[(1, 2)] == 0.0
}

/// World placement of one frame from the body placements.
pub(crate) fn frame(model: &Model, ws: &Workspace, id: FrameId) -> Se3 {
    let f = &model.frames[id.0];
    match f.body {
        Some(b) => ws.o_m_i[b].compose(&f.placement),
        None => f.placement,
    }
}

/// Twist of frame `id` at its origin, world axes (velocities already computed).
pub(crate) fn frame_twist(model: &Model, ws: &Workspace, id: FrameId, p: &Vector3<f64>) -> Motion {
    match model.frames[id.0].body {
        Some(b) => {
            let ov = ws.ov[b];
            Motion::new(ov.lin + ov.ang.cross(p), ov.ang)
        }
        None => Motion::zero(),
    }
}

// ---- public entry points ----

/// Forward kinematics: world placement of every body and every frame.
///
/// `q` has length `model.nq()`. Results: [`Workspace::body_placements`],
/// [`Workspace::frame_placements`]. RBDA §4.4 (Featherstone 2008).
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, q: &DVector<f64>) -> Result<()> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    placements(model, ws, q);
    frames(model, ws);
    // Every body carries its link frame, and a frame is its body's placement composed with a
    // constant one of |t| <= MAX_LENGTH: the frames are finite exactly when the bodies are.
    check::output_placements("frame placements", &ws.o_m_i)
}

/// Forward kinematics of the joints only (Pinocchio's `forwardKinematics(model, data, q)`): the
/// world placement of every body, [`Workspace::body_placements`], without the frames (use
/// [`forward_kinematics`] or [`frame_placement`] for those). Returns the body placements.
pub fn forward_kinematics_bodies<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w [Se3]> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    placements(model, ws, q);
    check::output_placements("body placements", &ws.o_m_i)?;
    Ok(&ws.o_m_i)
}

/// World placement of one frame at configuration `q` (frame → world: `p_w = R p_f + t`).
pub fn frame_placement(model: &Model, ws: &mut Workspace, q: &DVector<f64>, id: FrameId) -> Result<Se3> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::frame(model, id)?;
    placements(model, ws, q);
    let x = frame(model, ws, id);
    check::output_se3("frame placement", &x)?;
    Ok(x)
}

/// Spatial velocity of a frame, [linear; angular] in world axes at the frame origin (Pinocchio's
/// LOCAL_WORLD_ALIGNED): the linear part is the velocity of the frame origin.
pub fn frame_velocity(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    id: FrameId,
) -> Result<Motion> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    check::frame(model, id)?;
    velocities(model, ws, q, qd);
    let p = frame(model, ws, id).translation;
    let v = frame_twist(model, ws, id, &p);
    check::output_motion("frame velocity", &v)?;
    Ok(v)
}
