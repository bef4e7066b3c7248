//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q) (RBDA §6.2, Table 6.2).

use nalgebra::{DMatrix, DVector};

use crate::check;
use crate::error::Result;
use crate::kinematics;
use crate::model::Model;
use crate::spatial::Motion;
use crate::workspace::Workspace;

/// World composite inertias I^c_i of every subtree, `I^c_λ(i) += I^c_i` from the leaves (world
/// inertias already computed; in world coordinates no transform is needed). The one
/// representation of the composite inertia: CRBA, g and the Coriolis matrix read it.
pub(crate) fn composite_inertias(model: &Model, ws: &mut Workspace) {
    ws.ic.copy_from_slice(&ws.oi);
    for i in (0..model.bodies.len()).rev() {
        if let Some(p) = model.bodies[i].parent {
            let ici = ws.ic[i];
            ws.ic[p] += ici;
        }
    }
}

/// M from the composite inertias: `M[i][j] = S_jᵀ I^c_i S_i` for j = i and every ancestor j,
/// plus the joint armature on the diagonal, `M[i][i] += a_i` (Pinocchio's `crba`). Writes the
/// column-major storage directly (entry (i, j) at `m[j n + i]`).
pub(crate) fn fill_mass_matrix(model: &Model, ws: &mut Workspace) {
    ws.stages.factor = false;
    let n = model.bodies.len();
    let m = ws.m.as_mut_slice();
    for i in 0..n {
        // F = I^c_i S_i ; M[i][i] = S_iᵀ F + a_i
        let s_i = Motion::from_vector(&ws.s_o[i]);
        let f = ws.ic[i].mul_motion(&s_i);
        m[i * n + i] = s_i.dot(&f) + model.armature[i];
        // M[i][j] = S_jᵀ F along the path to the root (zero elsewhere)
        let mut j = model.parents[i];
        while j != usize::MAX {
            let mij = Motion::from_vector(&ws.s_o[j]).dot(&f);
            m[j * n + i] = mij;
            m[i * n + j] = mij;
            j = model.parents[j];
        }
    }
}

/// CRBA pass into `ws.m` (inputs validated; world placements, axes and inertias computed), in
/// world coordinates (Pinocchio's WORLD convention): with the world-frame composite inertias
/// I^c_i and joint axes S_i no spatial transform is needed along the path to the root.
pub(crate) fn pass(model: &Model, ws: &mut Workspace) {
    if !model.chain {
        ws.m.fill(0.0); // on a chain every entry is an ancestor pair, written below
    }
    composite_inertias(model, ws);
    fill_mass_matrix(model, ws);
}

/// Joint-space mass matrix M(q) by the Composite Rigid Body Algorithm (Chapter 6, RBDA,
/// Featherstone 2008), full and symmetric (both triangles filled, unlike Pinocchio's `crba`).
///
/// Includes the joint armature: `M = CRBA(q) + diag(a)` ([`Model::with_armature`]).
/// Result in [`Workspace::mass_matrix`]. Column i equals `rnea(q, 0, e_i) − g(q)`.
pub fn crba<'w>(model: &Model, ws: &'w mut Workspace, q: &DVector<f64>) -> Result<&'w DMatrix<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    kinematics::placements_and_axes(model, ws, q);
    kinematics::world_inertias(model, ws);
    pass(model, ws);
    check::output("mass matrix", ws.m.as_slice())?;
    Ok(&ws.m)
}
