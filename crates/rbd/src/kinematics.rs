//! Forward kinematics: body and frame placements, body velocities (RBDA §4.4, Table 4.1 joint
//! models; the forward pass of RNEA, RBDA §5.3, eq. 5.7 for velocities).

use nalgebra::DVector;

use crate::check;
use crate::error::Result;
use crate::model::{FrameId, Model};
use crate::spatial::{Motion, Se3};
use crate::workspace::Workspace;

// ---- internal passes (inputs already validated) ----

/// Placements `li_m_i = X_T X_J(q_i)` and `o_m_i = o_m_parent li_m_i` of every body.
pub(crate) fn placements(model: &Model, ws: &mut Workspace, q: &DVector<f64>) {
    for (i, b) in model.bodies.iter().enumerate() {
        // parent-relative placement, then world placement
        ws.li_m_i[i] = b.joint.placement_in_parent(&b.x_tree, q[i]);
        ws.o_m_i[i] = match b.parent {
            Some(p) => ws.o_m_i[p].compose(&ws.li_m_i[i]),
            None => ws.li_m_i[i],
        };
    }
}

/// World placements of all frames from the body placements.
pub(crate) fn frames(model: &Model, ws: &mut Workspace) {
    for (k, f) in model.frames.iter().enumerate() {
        ws.o_m_f[k] = match f.body {
            Some(b) => ws.o_m_i[b].compose(&f.placement),
            None => f.placement,
        };
    }
}

/// World placement of one frame from the body placements.
pub(crate) fn frame(model: &Model, ws: &Workspace, id: FrameId) -> Se3 {
    let f = &model.frames[id.0];
    match f.body {
        Some(b) => ws.o_m_i[b].compose(&f.placement),
        None => f.placement,
    }
}

/// Placements plus body velocities `v_i = X_i⁻¹ v_parent + S_i q̇_i` (body and world axes).
pub(crate) fn velocities(model: &Model, ws: &mut Workspace, q: &DVector<f64>, qd: &DVector<f64>) {
    placements(model, ws, q);
    for (i, b) in model.bodies.iter().enumerate() {
        let vj = b.joint.motion_subspace().scale(qd[i]);
        ws.v[i] = match b.parent {
            Some(p) => ws.li_m_i[i].inv_act_motion(&ws.v[p]) + vj,
            None => vj,
        };
        ws.ov[i] = ws.o_m_i[i].act_motion(&ws.v[i]);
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
    Ok(())
}

/// World placement of one frame at configuration `q` (frame → world: `p_w = R p_f + t`).
pub fn frame_placement(model: &Model, ws: &mut Workspace, q: &DVector<f64>, id: FrameId) -> Result<Se3> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::frame(model, id)?;
    placements(model, ws, q);
    Ok(frame(model, ws, id))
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
    Ok(match model.frames[id.0].body {
        Some(b) => {
            let ov = ws.ov[b];
            Motion::new(ov.lin + ov.ang.cross(&p), ov.ang)
        }
        None => Motion::zero(),
    })
}
