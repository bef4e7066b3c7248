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

/// Factor `ws.m` (+ `diag` on the diagonal, if given) into `ws.l` with M = Lᵀ L (RBDA
/// Table 6.3). Works on the column-major storage in the upper triangle U = Lᵀ, where the
/// ancestors of a joint are contiguous rows of its column ([`eliminate`]), then moves U to the
/// lower triangle.
pub(crate) fn factor_in_place(model: &Model, ws: &mut Workspace, diag: Option<&DVector<f64>>) -> Result<()> {
    let n = model.bodies.len();
    ws.stages.factor = false;
    ws.l.as_mut_slice().copy_from_slice(ws.m.as_slice());
    if let Some(d) = diag {
        for i in 0..n {
            ws.l[(i, i)] += d[i];
        }
    }
    let h = ws.l.as_mut_slice();
    for k in (0..n).rev() {
        let hkk = h[k * n + k];
        if hkk == f64::INFINITY {
            return Err(RbdError::Overflow { what: "mass matrix (Cholesky pivot)" });
        }
        if hkk.is_nan() || hkk <= 0.0 {
            return Err(RbdError::NotPositiveDefinite {
                joint: model.bodies[k].joint.name.clone(),
                pivot: hkk,
            });
        }
        eliminate(h, n, k, &model.parents, model.chain);
    }
    if !model.chain {
        lower_from_upper(h, n);
    }
    check::output("Cholesky factor", ws.l.as_slice())?;
    ws.stages.factor = true;
    Ok(())
}

/// Step k of the factorisation in U = Lᵀ (entry (i, k) at `h[k n + i]`): `H_ji −= H_ik H_jk / H_kk`
/// for the ancestors j ⪯ i of k, then `U_kk = √H_kk` and `U_ik = H_ik / U_kk` for the ancestors i
/// of k. The updates need only 1/H_kk, so the square root is off the critical path from one
/// pivot to the next. On a chain (parent(i) = i − 1) the ancestors are the rows 0..k: one axpy
/// per column and one scale, over contiguous memory.
#[inline(always)]
fn eliminate(h: &mut [f64], n: usize, k: usize, parents: &[usize], chain: bool) {
    let hkk = h[k * n + k];
    let r = 1.0 / hkk;
    let ukk = hkk.sqrt();
    h[k * n + k] = ukk;
    let inv = ukk * r; // 1 / U_kk
    let (left, right) = h.split_at_mut(k * n);
    let col_k = &mut right[..k];
    if chain {
        for i in 0..k {
            let c = col_k[i] * r;
            let col_i = &mut left[i * n..i * n + i + 1];
            col_i.iter_mut().zip(&col_k[..=i]).for_each(|(hji, h_jk)| *hji -= c * h_jk);
        }
        // U_ik = H_ik / U_kk moved to L_ki (row k of the lower triangle; column k is not read again)
        for i in 0..k {
            left[i * n + k] = col_k[i] * inv;
            col_k[i] = 0.0;
        }
        return;
    }
    let mut i = parents[k];
    while i != usize::MAX {
        let c = col_k[i] * r;
        let mut j = i;
        while j != usize::MAX {
            left[i * n + j] -= c * col_k[j];
            j = parents[j];
        }
        i = parents[i];
    }
    let mut i = parents[k];
    while i != usize::MAX {
        col_k[i] *= inv;
        i = parents[i];
    }
}

/// L = Uᵀ: the upper triangle moved to the lower one, zero above the diagonal (the entries of
/// non-ancestor pairs are the zeros of M).
fn lower_from_upper(h: &mut [f64], n: usize) {
    for k in 1..n {
        for i in 0..k {
            h[i * n + k] = h[k * n + i];
            h[k * n + i] = 0.0;
        }
    }
}

/// Solve `M x = b` in place with the factor in `l`: Lᵀ y = b, then L x = y.
pub(crate) fn solve_in_place(model: &Model, l: &nalgebra::DMatrix<f64>, x: &mut DVector<f64>) {
    let n = model.bodies.len();
    let parents = &model.parents;
    let l = l.as_slice();
    let x = x.as_mut_slice();
    // Lᵀ y = b: from the leaves to the root
    for i in (0..n).rev() {
        x[i] /= l[i * n + i];
        let xi = x[i];
        let mut j = parents[i];
        while j != usize::MAX {
            x[j] -= l[j * n + i] * xi;
            j = parents[j];
        }
    }
    // L x = y: from the root to the leaves
    for i in 0..n {
        let mut s = x[i];
        let mut j = parents[i];
        while j != usize::MAX {
            s -= l[j * n + i] * x[j];
            j = parents[j];
        }
        x[i] = s / l[i * n + i];
    }
}

/// Factor the mass matrix last computed by [`crate::crba()`] as M = Lᵀ L (RBDA §6.5).
///
/// Result in [`Workspace::cholesky_factor`] (lower triangle, zero above). Fails with
/// [`RbdError::NotPositiveDefinite`] naming the joint of a non-positive pivot.
pub fn factor(model: &Model, ws: &mut Workspace) -> Result<()> {
    check::workspace(model, ws)?;
    factor_in_place(model, ws, None)
}

/// Factor `M + diag(d)` (M of the last [`crate::crba()`] or [`crate::compute_all_terms`], `d` ≥ 0
/// added to the diagonal) as Lᵀ L. The diagonal keeps the tree sparsity, so this is the
/// factor of the iteration matrix of a step that treats joint springs, dampers or motor
/// inertias implicitly. M itself is left unchanged.
pub fn factor_shifted(model: &Model, ws: &mut Workspace, d: &DVector<f64>) -> Result<()> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "d", d)?;
    factor_in_place(model, ws, Some(d))
}

/// Solve `M x = b` in place (b is overwritten by x) with the factor from [`factor`] (or
/// [`factor_shifted`]). Fails with [`RbdError::NotComputed`] when the workspace holds no valid
/// factor (never factored, the last factorisation failed, or M was recomputed since).
pub fn solve(model: &Model, ws: &Workspace, b: &mut DVector<f64>) -> Result<()> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "b", b)?;
    if !ws.stages.factor {
        return Err(RbdError::NotComputed { what: "the Cholesky factor of M", needs: "cholesky::factor" });
    }
    solve_in_place(model, &ws.l, b);
    check::output("solution of M x = b", b.as_slice())?;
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
    // one forward pass (placements, axes, inertias, bias forces) serves RNEA and CRBA
    crate::rnea::pass(model, ws, q, crate::rnea::PassInput::new(Some(qd), None));
    ws.nle.copy_from(&ws.tau);
    crate::crba::pass(model, ws);
    factor_in_place(model, ws, None)?;
    ws.qdd.copy_from(tau);
    ws.qdd -= &ws.nle;
    solve_in_place(model, &ws.l, &mut ws.qdd);
    check::output("joint accelerations", ws.qdd.as_slice())?;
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
    crate::kinematics::placements_and_axes(model, ws, q);
    crate::kinematics::world_inertias(model, ws);
    crate::crba::pass(model, ws);
    factor_in_place(model, ws, None)?;
    inverse_from_factor(model, ws);
    check::output("M⁻¹", ws.minv.as_slice())?;
    Ok(&ws.minv)
}

/// M⁻¹ into `ws.minv` from the factor in `ws.l`, one solve per column.
pub(crate) fn inverse_from_factor(model: &Model, ws: &mut Workspace) {
    for j in 0..model.bodies.len() {
        ws.col.fill(0.0);
        ws.col[j] = 1.0;
        solve_in_place(model, &ws.l, &mut ws.col);
        ws.minv.set_column(j, &ws.col);
    }
}
