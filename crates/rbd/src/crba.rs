//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q) (RBDA §6.2, Table 6.2).

use nalgebra::{DMatrix, DVector};

use crate::check;
use crate::error::Result;
use crate::kinematics;
use crate::model::Model;
use crate::workspace::Workspace;

/// CRBA pass into `ws.m` (inputs validated, placements computed).
pub(crate) fn pass(model: &Model, ws: &mut Workspace) {
    ws.m.fill(0.0);
    for (i, b) in model.bodies.iter().enumerate() {
        ws.ic[i] = b.inertia;
    }
    // backward pass over bodies: the composite inertia of subtree i is complete when i is reached
    for i in (0..model.bodies.len()).rev() {
        let bi = &model.bodies[i];
        // F = I^c_i S_i ; M[i][i] = S_iᵀ F
        let mut f = ws.ic[i].mul_motion(&bi.joint.motion_subspace());
        ws.m[(i, i)] = bi.joint.motion_subspace().dot(&f);
        // walk to the root: F = X_j* F ; M[i][λ(j)] = S_λ(j)ᵀ F
        let mut j = i;
        while let Some(p) = model.bodies[j].parent {
            f = ws.li_m_i[j].act_force(&f);
            j = p;
            let mij = model.bodies[j].joint.motion_subspace().dot(&f);
            ws.m[(i, j)] = mij;
            ws.m[(j, i)] = mij;
        }
        // accumulate I^c_λ(i) += X_i* I^c_i X_i⁻¹
        if let Some(p) = bi.parent {
            let icp = ws.li_m_i[i].act_inertia(&ws.ic[i]);
            ws.ic[p] += icp;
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
