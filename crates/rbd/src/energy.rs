//! Kinetic and potential energy (RBDA §2.13 for the kinetic energy of a rigid body).

use nalgebra::DVector;

use crate::check;
use crate::error::Result;
use crate::kinematics;
use crate::model::Model;
use crate::workspace::Workspace;

/// Kinetic energy `T = ½ q̇ᵀ M(q) q̇ = Σ_i ½ v_iᵀ I_i v_i + Σ_i ½ a_i q̇_i²` \[J\] (the second
/// sum is the joint armature's, [`Model::armature`]).
pub fn kinetic_energy(model: &Model, ws: &mut Workspace, q: &DVector<f64>, qd: &DVector<f64>) -> Result<f64> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    check::joint_vector(model, "qd", qd)?;
    kinematics::velocities(model, ws, q, qd);
    kinematics::world_inertias(model, ws);
    let t: f64 = (0..model.bodies.len())
        .map(|i| 0.5 * (ws.ov[i].dot(&ws.oi[i].mul_motion(&ws.ov[i])) + model.armature[i] * qd[i] * qd[i]))
        .sum();
    check::output("kinetic energy", &[t])?;
    Ok(t)
}

/// Potential energy of gravity `V = −Σ_i m_i gᵀ c_i` \[J\] (zero at the world origin), so that
/// `∂V/∂q = g(q)` of [`crate::generalized_gravity`].
pub fn potential_energy(model: &Model, ws: &mut Workspace, q: &DVector<f64>) -> Result<f64> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    kinematics::placements(model, ws, q);
    let v: f64 = model
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| {
            // world first moment m c_w = R h + m t
            let x = &ws.o_m_i[i];
            let h_w = x.rotation * b.inertia.h + b.inertia.mass * x.translation;
            -model.gravity.dot(&h_w)
        })
        .sum();
    check::output("potential energy", &[v])?;
    Ok(v)
}
