//! Recursive Newton–Euler inverse dynamics (RBDA §5.3, Table 5.1), generalized gravity and
//! nonlinear effects.
//!
//! `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ_i J_iᵀ f_i^ext`. Gravity enters as a fictitious
//! acceleration of the fixed base, `a_0 = −g` (RBDA §5.3), as in Pinocchio and spatial_v2.

use nalgebra::DVector;

use crate::check;
use crate::error::{RbdError, Result};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::workspace::Workspace;

/// The RNEA passes into `ws.tau` (inputs validated). `qd`/`qdd` `None` means zero.
pub(crate) fn pass(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: Option<&DVector<f64>>,
    qdd: Option<&DVector<f64>>,
    gravity: bool,
    f_ext: Option<&[Force]>,
) {
    let a0 = if gravity { Motion::new(-model.gravity, nalgebra::Vector3::zeros()) } else { Motion::zero() };
    // forward pass: placements, velocities, accelerations, net body forces
    for (i, b) in model.bodies.iter().enumerate() {
        ws.li_m_i[i] = b.joint.placement_in_parent(&b.x_tree, q[i]);
        ws.o_m_i[i] = match b.parent {
            Some(p) => ws.o_m_i[p].compose(&ws.li_m_i[i]),
            None => ws.li_m_i[i],
        };
        let s = b.joint.motion_subspace();
        let vj = s.scale(qd.map_or(0.0, |v| v[i]));
        let (v_parent, a_parent) = match b.parent {
            Some(p) => (ws.v[p], ws.a[p]),
            None => (Motion::zero(), a0),
        };
        // v_i = X_i⁻¹ v_λ + S q̇_i ;  a_i = X_i⁻¹ a_λ + S q̈_i + v_i × S q̇_i
        ws.v[i] = ws.li_m_i[i].inv_act_motion(&v_parent) + vj;
        ws.a[i] =
            ws.li_m_i[i].inv_act_motion(&a_parent) + s.scale(qdd.map_or(0.0, |a| a[i])) + ws.v[i].cross(&vj);
        // f_i = I_i a_i + v_i ×* I_i v_i − f_i^ext
        let y = &b.inertia;
        ws.f[i] = y.mul_motion(&ws.a[i]) + ws.v[i].cross_force(&y.mul_motion(&ws.v[i]));
        if let Some(fe) = f_ext {
            ws.f[i] = ws.f[i] - fe[i];
        }
    }
    // backward pass: τ_i = Sᵀ f_i, f_λ += X_i* f_i
    for i in (0..model.bodies.len()).rev() {
        let b = &model.bodies[i];
        ws.tau[i] = b.joint.motion_subspace().dot(&ws.f[i]);
        if let Some(p) = b.parent {
            let fp = ws.li_m_i[i].act_force(&ws.f[i]);
            ws.f[p] += fp;
        }
    }
}

/// Inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` by RNEA (RBDA Table 5.1).
///
/// Inputs of length `model.nv()`. Result in [`Workspace::tau`].
pub fn rnea<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> Result<&'w DVector<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    check::joint_vector(model, "qdd", qdd)?;
    pass(model, ws, q, Some(qd), Some(qdd), true, None);
    Ok(&ws.tau)
}

/// RNEA with external wrenches: `τ = M q̈ + C q̇ + g − Σ_i J_iᵀ f_i^ext`.
///
/// `f_ext[i]` is the wrench applied **to** body i by the environment, [force; moment about the
/// body-frame origin] in body-frame axes (Pinocchio's `fext` convention); one per body
/// (`model.nv()` entries). Result in [`Workspace::tau`].
pub fn rnea_with_external_forces<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    f_ext: &[Force],
) -> Result<&'w DVector<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    check::joint_vector(model, "qdd", qdd)?;
    if f_ext.len() != model.nv() {
        return Err(RbdError::DimensionMismatch { what: "f_ext", expected: model.nv(), got: f_ext.len() });
    }
    check::finite("f_ext", f_ext.iter().flat_map(|f| f.lin.iter().chain(f.ang.iter()).copied()))?;
    pass(model, ws, q, Some(qd), Some(qdd), true, Some(f_ext));
    Ok(&ws.tau)
}

/// Generalized gravity `g(q)` (RNEA with q̇ = q̈ = 0). Result in [`Workspace::gravity_torques`].
pub fn generalized_gravity<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w DVector<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    pass(model, ws, q, None, None, true, None);
    ws.g.copy_from(&ws.tau);
    Ok(&ws.g)
}

/// Nonlinear effects `C(q, q̇) q̇ + g(q)` (RNEA with q̈ = 0). Result in
/// [`Workspace::nonlinear_effects`].
pub fn nonlinear_effects<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> Result<&'w DVector<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    pass(model, ws, q, Some(qd), None, true, None);
    ws.nle.copy_from(&ws.tau);
    Ok(&ws.nle)
}
