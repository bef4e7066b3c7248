//! Articulated-Body Algorithm: forward dynamics q̈ = M⁻¹(τ − C q̇ − g) in O(n)
//! (RBDA §7.3, Table 7.1).

use nalgebra::{DVector, Matrix6, Vector6};

use crate::check;
use crate::error::{RbdError, Result};
use crate::kinematics;
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::workspace::Workspace;

/// ABA passes into `ws.qdd` (inputs validated).
pub(crate) fn pass(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
) -> Result<()> {
    let n = model.bodies.len();
    ws.stages = Default::default();
    // pass 1 (outward): kinematics, velocity-product accelerations c_i, bias forces p_i
    for (i, b) in model.bodies.iter().enumerate() {
        kinematics::place_body(model, ws, i, q[i]);
        let vj = b.joint.motion_subspace().scale(qd[i]);
        ws.v[i] = match b.parent {
            Some(p) => ws.li_m_i[i].inv_act_motion(&ws.v[p]) + vj,
            None => vj,
        };
        ws.c_bias[i] = ws.v[i].cross(&vj);
        ws.ia[i] = b.inertia.to_matrix();
        let y = &b.inertia;
        ws.pa[i] = ws.v[i].cross_force(&y.mul_motion(&ws.v[i])).to_vector();
    }
    // pass 2 (inward): articulated inertias I^A_i and bias forces p^A_i
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let s = b.joint.motion_subspace().to_vector();
        let u_vec: Vector6<f64> = ws.ia[i] * s;
        // D_i = S_iᵀ I^A_i S_i + a_i: the armature adds to the joint-space articulated inertia
        let d = s.dot(&u_vec) + model.armature[i];
        if d.is_nan() || d <= 0.0 {
            return Err(RbdError::NotPositiveDefinite { joint: b.joint.name.clone(), pivot: d });
        }
        let u = tau[i] - s.dot(&ws.pa[i]);
        ws.u_vec[i] = u_vec;
        ws.d[i] = d;
        ws.u[i] = u;
        if let Some(p) = b.parent {
            // I^a = I^A − U Uᵀ / D ; p^a = p^A + I^a c + U u / D
            let ia: Matrix6<f64> = ws.ia[i] - u_vec * (u_vec.transpose() / d);
            let pa: Vector6<f64> = ws.pa[i] + ia * ws.c_bias[i].to_vector() + u_vec * (u / d);
            // transform to the parent: X* I^a X⁻¹, X* p^a
            let xf = ws.li_m_i[i].force_matrix();
            let ia_p = xf * ia * xf.transpose();
            ws.ia[p] += ia_p;
            let pa_p = ws.li_m_i[i].act_force(&Force::from_vector(&pa)).to_vector();
            ws.pa[p] += pa_p;
        }
    }
    // pass 3 (outward): accelerations, with gravity as a base acceleration a_0 = −g
    let a0 = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for (i, b) in model.bodies.iter().enumerate() {
        let a_parent = match b.parent {
            Some(p) => ws.a[p],
            None => a0,
        };
        let a_prime = ws.li_m_i[i].inv_act_motion(&a_parent) + ws.c_bias[i];
        let qdd = (ws.u[i] - ws.u_vec[i].dot(&a_prime.to_vector())) / ws.d[i];
        ws.qdd[i] = qdd;
        ws.a[i] = a_prime + b.joint.motion_subspace().scale(qdd);
    }
    Ok(())
}

/// Forward dynamics by the Articulated-Body Algorithm (Chapter 7, RBDA, Featherstone 2008):
/// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`, with M including the joint armature: the
/// joint-space articulated inertia is `D_i = S_iᵀ I^A_i S_i + a_i` (Pinocchio's `aba`).
/// Result in [`Workspace::qdd`].
///
/// Fails with [`RbdError::NotPositiveDefinite`] when an articulated inertia about a joint axis
/// is not positive (a massless subtree).
pub fn aba<'w>(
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
    pass(model, ws, q, qd, tau)?;
    check::output("joint accelerations (ABA)", ws.qdd.as_slice())?;
    Ok(&ws.qdd)
}

/// M(q)⁻¹ (n × n, symmetric) by the articulated-body recursion of Carpentier & Mansard,
/// "Analytical derivatives of rigid body dynamics algorithms", RSS 2018 (Pinocchio's
/// `computeMinverse`), in world coordinates and O(n²): a backward pass over the articulated
/// inertias I^A_i with U_i = I^A_i S_i, D_i = S_iᵀ U_i that fills row i of M⁻¹ on the subtree of
/// i (with the armature, D_i = S_iᵀ U_i + a_i as in [`aba()`]), `M⁻¹[i, i] = D_i⁻¹`, `M⁻¹[i, sub(i)∖i] = −D_i⁻¹ S_iᵀ F_i` (F_i the 6 × n map from τ to the
/// articulated bias force of body i, `F_λ += F_i + U_i M⁻¹[i, sub(i)]`), then a forward pass that completes each row from its ancestors,
/// `M⁻¹[i, i..] −= D_i⁻¹ U_iᵀ A_λ(i)` with A_i = A_λ + S_i M⁻¹[i, ..] the map from τ to the
/// acceleration of body i (stored over F_i). Same result as [`crate::cholesky::mass_matrix_inverse`]
/// (factor and one solve per column) without forming M. Result in
/// [`Workspace::mass_matrix_inverse`]; fails with [`RbdError::NotPositiveDefinite`] like ABA.
pub fn mass_matrix_inverse<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w nalgebra::DMatrix<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    kinematics::placements_and_axes(model, ws, q);
    kinematics::world_inertias(model, ws);
    minverse_pass(model, ws)?;
    check::output("M⁻¹", ws.minv.as_slice())?;
    Ok(&ws.minv)
}

/// The two passes of [`mass_matrix_inverse`] (world placements, axes and inertias computed).
/// Row i of M⁻¹ is built in column i (contiguous; M⁻¹ is symmetric) and mirrored at the end;
/// F_i is touched only on its columns i.. (its subtree in the backward pass).
fn minverse_pass(model: &Model, ws: &mut Workspace) -> Result<()> {
    let n = model.bodies.len();
    for i in 0..n {
        ws.ia[i] = ws.oi[i].to_matrix();
        ws.fcrb[i].as_mut_slice()[6 * i..6 * (i + ws.subtree[i])].fill(0.0);
    }
    let minv = ws.minv.as_mut_slice();
    // backward: articulated inertias, the subtree part of row i, the force blocks of the parent
    for i in (0..n).rev() {
        let s = ws.s_o[i];
        let u: Vector6<f64> = ws.ia[i] * s;
        let d = s.dot(&u) + model.armature[i]; // D_i = S_iᵀ U_i + a_i, as in ABA
        if d.is_nan() || d <= 0.0 {
            return Err(RbdError::NotPositiveDefinite {
                joint: model.bodies[i].joint.name.clone(),
                pivot: d,
            });
        }
        let d_inv = 1.0 / d;
        let end = i + ws.subtree[i];
        let row = &mut minv[i * n..(i + 1) * n]; // row[j] = M⁻¹[i, j]
        row[i] = d_inv;
        row[end..].fill(0.0);
        let (lower, upper) = ws.fcrb.split_at_mut(i);
        let f_i = upper[0].as_slice();
        for j in i + 1..end {
            row[j] = -d_inv * dot6(&s, &f_i[6 * j..6 * j + 6]);
        }
        let p = model.parents[i];
        if p != usize::MAX {
            // F_λ[:, sub(i)] += F_i + U M⁻¹[i, sub(i)] ; I^A_λ += I^A_i − U Uᵀ / D
            let f_p = lower[p].as_mut_slice();
            for j in i..end {
                for r in 0..6 {
                    f_p[6 * j + r] += f_i[6 * j + r] + u[r] * row[j];
                }
            }
            let (lo, hi) = ws.ia.split_at_mut(i);
            let (ia_p, ia_i) = (&mut lo[p], &hi[0]);
            for c in 0..6 {
                let uc = u[c] * d_inv;
                for r in 0..6 {
                    ia_p[(r, c)] += ia_i[(r, c)] - u[r] * uc;
                }
            }
        }
        ws.u_vec[i] = u;
        ws.d[i] = d_inv;
    }
    // forward: rows from the ancestors, F_i[:, i..] = S_i M⁻¹[i, i..] + F_λ[:, i..]
    for i in 0..n {
        let (s, u, d_inv) = (ws.s_o[i], ws.u_vec[i], ws.d[i]);
        let row = &mut minv[i * n..(i + 1) * n];
        let (lower, upper) = ws.fcrb.split_at_mut(i);
        let f_i = upper[0].as_mut_slice();
        let p = model.parents[i];
        if p == usize::MAX {
            for j in i..n {
                for r in 0..6 {
                    f_i[6 * j + r] = s[r] * row[j];
                }
            }
            continue;
        }
        let f_p = lower[p].as_slice();
        for j in i..n {
            let f_pj = &f_p[6 * j..6 * j + 6];
            row[j] -= d_inv * dot6(&u, f_pj);
            for r in 0..6 {
                f_i[6 * j + r] = s[r] * row[j] + f_pj[r];
            }
        }
    }
    // row i is column i: mirror it into the upper triangle
    for i in 0..n {
        for j in i + 1..n {
            minv[j * n + i] = minv[i * n + j];
        }
    }
    Ok(())
}

/// `aᵀ b` of a 6-vector and a column slice of six.
#[inline(always)]
fn dot6(a: &Vector6<f64>, b: &[f64]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}
