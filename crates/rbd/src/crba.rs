//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q) (RBDA §6.2, Table 6.2).

use nalgebra::{DMatrix, DVector};

use crate::check;
use crate::error::Result;
use crate::kinematics;
use crate::model::Model;
use crate::spatial::Motion;
use crate::workspace::Workspace;

/// CRBA pass into `ws.m` (inputs validated, world placements computed), in world coordinates
/// (Pinocchio's WORLD convention): with the world-frame composite inertias I^c_i and joint axes
/// S_i, `M[i][j] = S_jᵀ I^c_i S_i` for j on the path from i to the root, so no spatial
/// transform is needed along that path.
pub(crate) fn pass(model: &Model, ws: &mut Workspace) {
    ws.m.fill(0.0);
    // world-frame inertia and joint axis of every body
    for (i, b) in model.bodies.iter().enumerate() {
        ws.ic[i] = ws.o_m_i[i].act_inertia(&b.inertia);
        ws.s_o[i] = ws.o_m_i[i].act_motion(&b.joint.motion_subspace()).to_vector();
    }
    // backward pass over bodies: the composite inertia of subtree i is complete when i is reached
    for i in (0..model.bodies.len()).rev() {
        // F = I^c_i S_i ; M[i][i] = S_iᵀ F
        let f = ws.ic[i].mul_motion(&Motion::from_vector(&ws.s_o[i])).to_vector();
        ws.m[(i, i)] = ws.s_o[i].dot(&f);
        // M[i][j] = S_jᵀ F along the path to the root
        let mut j = model.parents[i];
        while j != usize::MAX {
            let mij = ws.s_o[j].dot(&f);
            ws.m[(i, j)] = mij;
            ws.m[(j, i)] = mij;
            j = model.parents[j];
        }
        // accumulate I^c_λ(i) += I^c_i (same frame)
        let p = model.parents[i];
        if p != usize::MAX {
            let ici = ws.ic[i];
            ws.ic[p] += ici;
        }
    }
}

/// Joint-space mass matrix M(q) by the Composite Rigid Body Algorithm (Chapter 6, RBDA,
/// Featherstone 2008), full and symmetric (both triangles filled, unlike Pinocchio's `crba`).
///
/// Result in [`Workspace::mass_matrix`]. Column i equals `rnea(q, 0, e_i) − g(q)`.
pub fn crba<'w>(model: &Model, ws: &'w mut Workspace, q: &DVector<f64>) -> Result<&'w DMatrix<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    kinematics::placements(model, ws, q);
    pass(model, ws);
    Ok(&ws.m)
}
