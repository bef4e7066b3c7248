//! The generalized gravity g(q) by a dedicated pass: gravity is the only force when q̇ = q̈ = 0,
//! and the wrench of gravity on a body depends on its mass m and world first moment h = m c
//! alone (`f = I a₀` with a₀ = (−g, 0) is (−m g, h × (−g)): the rotational inertia drops out). So
//! the forward sweep places the bodies and sums (m, h) over every subtree, and the backward sweep
//! is `g_i = S_iᵀ f^c_i` with `f^c_i = (−m^c_i g, h^c_i × (−g))` — Pinocchio's
//! `computeGeneralizedGravity` without the inertia transforms.

use nalgebra::Vector3;

use crate::kinematics;
use crate::model::Model;
use crate::workspace::Workspace;

/// World first moment of body i, `h_i = R_i h_body + m_i t_i` (placements computed).
#[inline(always)]
fn world_first_moment(model: &Model, ws: &Workspace, i: usize) -> Vector3<f64> {
    let (x, y) = (&ws.o_m_i[i], &model.bodies[i].inertia);
    x.rotation * y.h + x.translation * y.mass
}

/// g(q) into `ws.g` (inputs validated): placements, subtree mass and first moment (m^c, h^c)
/// from the leaves, then `g_i = S_iᵀ (−m^c_i g, h^c_i × (−g))`. Clears the computed stages.
pub(crate) fn pass(model: &Model, ws: &mut Workspace, q: &nalgebra::DVector<f64>) {
    let n = model.bodies.len();
    kinematics::placements(model, ws, q);
    for i in 0..n {
        ws.sub_mass[i] = model.bodies[i].inertia.mass;
        ws.sub_h[i] = world_first_moment(model, ws, i);
    }
    let a0 = -model.gravity;
    for i in (0..n).rev() {
        let (m, h) = (ws.sub_mass[i], ws.sub_h[i]);
        let s = model.axes[i].world_axis(&ws.o_m_i[i]);
        // S_iᵀ f^c_i = S_lin · (m^c a₀) + S_ang · (h^c × a₀)
        let f_lin = a0 * m;
        let f_ang = h.cross(&a0);
        ws.g[i] = s[0] * f_lin.x
            + s[1] * f_lin.y
            + s[2] * f_lin.z
            + s[3] * f_ang.x
            + s[4] * f_ang.y
            + s[5] * f_ang.z;
        let p = model.parents[i];
        if p != usize::MAX {
            ws.sub_mass[p] += m;
            ws.sub_h[p] += h;
        }
    }
}
