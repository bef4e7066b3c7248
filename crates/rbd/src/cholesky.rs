//! Tree-sparse Cholesky factorisation M = Lᵀ L and solves with M (RBDA §6.5, Table 6.3 "LTL"),
//! and forward dynamics through it.
//!
//! The branch-induced sparsity of M (M_ij ≠ 0 only when i, j lie on one path to the root) is
//! kept by L: `L_ij ≠ 0` only for j = i or j an ancestor of i. Factor and solve cost
//! O(n·depth), allocate nothing, and need no pivoting because M is positive definite.

use nalgebra::DVector;

use crate::check;
use crate::error::{RbdError, Result};
use crate::model::Model;
use crate::workspace::Workspace;

/// Factor `ws.m` into `ws.l` with M = Lᵀ L (RBDA Table 6.3).
pub(crate) fn factor_in_place(model: &Model, ws: &mut Workspace) -> Result<()> {
    let n = model.bodies.len();
    ws.l.copy_from(&ws.m);
    let h = &mut ws.l;
    let parents = &model.parents;
    let parent = |i: usize| (parents[i] != usize::MAX).then_some(parents[i]);
    for k in (0..n).rev() {
        let hkk = h[(k, k)];
        if hkk.is_nan() || hkk <= 0.0 {
            return Err(RbdError::NotPositiveDefinite {
                joint: model.bodies[k].joint.name.clone(),
                pivot: hkk,
            });
        }
        let hkk = hkk.sqrt();
        h[(k, k)] = hkk;
        // H_ki /= H_kk along the ancestors of k
        let mut i = parent(k);
        while let Some(ii) = i {
            h[(k, ii)] /= hkk;
            i = parent(ii);
        }
        // H_ij −= H_ki H_kj for ancestors j ⪯ i of k
        let mut i = parent(k);
        while let Some(ii) = i {
            let hki = h[(k, ii)];
            let mut j = Some(ii);
            while let Some(jj) = j {
                h[(ii, jj)] -= hki * h[(k, jj)];
                j = parent(jj);
            }
            i = parent(ii);
        }
    }
    // keep only the tree-sparse lower triangle (the upper one still holds M)
    for i in 0..n {
        for j in (i + 1)..n {
            h[(i, j)] = 0.0;
        }
    }
    Ok(())
}

/// Solve `M x = b` in place with the factor in `ws.l`: Lᵀ y = b, then L x = y.
pub(crate) fn solve_in_place(model: &Model, l: &nalgebra::DMatrix<f64>, x: &mut DVector<f64>) {
    let n = model.bodies.len();
    // Lᵀ y = b: from the leaves to the root
    for i in (0..n).rev() {
        x[i] /= l[(i, i)];
        let mut j = model.bodies[i].parent;
        while let Some(jj) = j {
            x[jj] -= l[(i, jj)] * x[i];
            j = model.bodies[jj].parent;
        }
    }
    // L x = y: from the root to the leaves
    for i in 0..n {
        let mut j = model.bodies[i].parent;
        while let Some(jj) = j {
            x[i] -= l[(i, jj)] * x[jj];
            j = model.bodies[jj].parent;
        }
        x[i] /= l[(i, i)];
    }
}

/// Factor the mass matrix last computed by [`crate::crba()`] as M = Lᵀ L (RBDA §6.5).
///
/// Result in [`Workspace::cholesky_factor`] (lower triangle, zero above). Fails with
/// [`RbdError::NotPositiveDefinite`] naming the joint of a non-positive pivot.
pub fn factor(model: &Model, ws: &mut Workspace) -> Result<()> {
    check::workspace(model, ws)?;
    factor_in_place(model, ws)
}

/// Solve `M x = b` in place (b is overwritten by x) with the factor from [`factor`].
pub fn solve(model: &Model, ws: &Workspace, b: &mut DVector<f64>) -> Result<()> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "b", b)?;
    solve_in_place(model, &ws.l, b);
    Ok(())
}

/// Forward dynamics through the mass matrix: CRBA, RNEA bias, Cholesky and solve,
/// `q̈ = M⁻¹(τ − C q̇ − g)`. Same result as [`crate::aba()`]; leaves M, its factor and the bias
/// `C q̇ + g` (in [`Workspace::nonlinear_effects`]) in the workspace. Result in [`Workspace::qdd`].
pub fn forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
) -> Result<&'w DVector<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    check::joint_vector(model, "tau", tau)?;
    crate::rnea::pass(model, ws, q, Some(qd), None, true, None);
    ws.nle.copy_from(&ws.tau);
    crate::crba::pass(model, ws);
    factor_in_place(model, ws)?;
    ws.qdd.copy_from(tau);
    ws.qdd -= &ws.nle;
    solve_in_place(model, &ws.l, &mut ws.qdd);
    Ok(&ws.qdd)
}

/// M(q)⁻¹ (n × n, symmetric) from the tree-sparse factor: CRBA, LᵀL factorisation, then one
/// solve per column (Pinocchio's `computeMinverse` computes the same by an ABA-like recursion).
/// Result in [`Workspace::mass_matrix_inverse`]; M and L are left in the workspace too.
pub fn mass_matrix_inverse<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w nalgebra::DMatrix<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    crate::kinematics::placements(model, ws, q);
    crate::crba::pass(model, ws);
    factor_in_place(model, ws)?;
    for j in 0..model.bodies.len() {
        ws.col.fill(0.0);
        ws.col[j] = 1.0;
        solve_in_place(model, &ws.l, &mut ws.col);
        ws.minv.set_column(j, &ws.col);
    }
    Ok(&ws.minv)
}
