//! The Christoffel-consistent Coriolis matrix C(q, q̇), with Ṁ = C + Cᵀ (Pinocchio's
//! `computeCoriolisMatrix` is the reference).
//!
//! Method: Echeandia & Wensing, "Numerical methods to compute the Coriolis matrix and
//! Christoffel symbols for rigid-body systems", J. Comput. Nonlinear Dynam. 16(9), 2021,
//! doi:10.1115/1.4051169 (spatial_v2_extended `CoriolisMatrix.m`). In world coordinates, with
//! body Jacobians J_k (columns S_j, the world-frame joint axes of the ancestors of k),
//! `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)`, where for a body of world inertia I and twist v
//! `B(I, v) = ½ [(v×*) I − I (v×) + (I v)×̄*]` and `(h ×̄*) v = v ×* h`. Then
//! `B + Bᵀ = İ` (so Ṁ = C + Cᵀ) and `B v = v ×* I v` (so C q̇ is the RNEA bias).
//! Collecting the sum over subtrees with composite I^C_i, B^C_i gives, for j an ancestor of i,
//! `C_ii = S_iᵀ(I^C_i Ṡ_i + B^C_i S_i)`, `C_ji = S_jᵀ(I^C_i Ṡ_i + B^C_i S_i)` and
//! `C_ij = (I^C_i S_i)ᵀ Ṡ_j + (B^C_iᵀ S_i)ᵀ S_j`, with `Ṡ_j = v_j × S_j`.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector6};

use crate::check;
use crate::error::Result;
use crate::kinematics;
use crate::model::Model;
use crate::spatial::{Motion, skew};
use crate::workspace::Workspace;

/// `(v ×*)` as a 6×6 matrix in [linear; angular] order: `[[ [ω]×, 0 ], [ [v]×, [ω]× ]]`.
fn force_cross_matrix(lin: &nalgebra::Vector3<f64>, ang: &nalgebra::Vector3<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    let w = skew(ang);
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(lin));
    x
}

/// `(h ×̄*)` with `(h ×̄*) v = v ×* h`, h = (f, n): `[[0, −[f]×], [−[f]×, −[n]×]]`.
fn force_cross_bar(f: &nalgebra::Vector3<f64>, n: &nalgebra::Vector3<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    let sf: Matrix3<f64> = -skew(f);
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&sf);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&sf);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-skew(n)));
    x
}

/// Coriolis pass into `ws.c` (world axes, their rates, twists, world inertias and the world
/// composite inertias already computed, e.g. by [`crate::compute_all_terms`]).
pub(crate) fn pass(model: &Model, ws: &mut Workspace) {
    ws.c.fill(0.0);
    // world-frame Coriolis factor B of every body
    for i in 0..model.bodies.len() {
        let y = &ws.oi[i];
        let ov = ws.ov[i];
        let h = y.mul_motion(&ov);
        let p = force_cross_matrix(&ov.lin, &ov.ang) * y.to_matrix();
        ws.obc[i] = 0.5 * (p + p.transpose() + force_cross_bar(&h.lin, &h.ang));
    }
    // backward pass: composite I^C, B^C complete at i; fill row i and column i on the path to the root
    for i in (0..model.bodies.len()).rev() {
        let (s, sd) = (ws.s_o[i], ws.sdot_o[i]);
        let ic = &ws.ic[i];
        let f1: Vector6<f64> = ic.mul_motion(&Motion::from_vector(&sd)).to_vector() + ws.obc[i] * s;
        let f2: Vector6<f64> = ic.mul_motion(&Motion::from_vector(&s)).to_vector();
        let f3: Vector6<f64> = ws.obc[i].tr_mul(&s);
        ws.c[(i, i)] = s.dot(&f1);
        let mut j = model.bodies[i].parent;
        while let Some(a) = j {
            ws.c[(a, i)] = ws.s_o[a].dot(&f1);
            ws.c[(i, a)] = f2.dot(&ws.sdot_o[a]) + f3.dot(&ws.s_o[a]);
            j = model.bodies[a].parent;
        }
        if let Some(p) = model.bodies[i].parent {
            let bi = ws.obc[i];
            ws.obc[p] += bi;
        }
    }
}

/// Coriolis matrix C(q, q̇) (n × n), Christoffel-consistent: `Ṁ = C + Cᵀ` and
/// `C q̇ = rnea(q, q̇, 0) − g(q)`. Result in [`Workspace::coriolis`].
pub fn coriolis_matrix<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> Result<&'w DMatrix<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    kinematics::velocities(model, ws, q, qd);
    kinematics::world_inertias(model, ws);
    crate::crba::composite_inertias(model, ws);
    pass(model, ws);
    check::output("Coriolis matrix", ws.c.as_slice())?;
    Ok(&ws.c)
}
