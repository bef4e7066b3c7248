//! Recursive Newton–Euler inverse dynamics (RBDA §5.3, Table 5.1), generalized gravity and
//! nonlinear effects.
//!
//! `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ_i J_iᵀ f_i^ext`. Gravity enters as a fictitious
//! acceleration of the fixed base, `a_0 = −g` (RBDA §5.3), as in Pinocchio and spatial_v2.

use nalgebra::DVector;

use crate::check;
use crate::error::{RbdError, Result};
use crate::kinematics;
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::validate;
use crate::workspace::Workspace;

/// What an RNEA pass is given besides q: the joint velocities and accelerations (`None`:
/// zero) and the external wrenches on the bodies (body axes). Gravity always acts (a₀ = −g).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PassInput<'a> {
    pub(crate) qd: Option<&'a DVector<f64>>,
    pub(crate) qdd: Option<&'a DVector<f64>>,
    pub(crate) f_ext: Option<&'a [Force]>,
}

impl<'a> PassInput<'a> {
    /// q̇ and q̈ as given, no external wrenches.
    pub(crate) fn new(qd: Option<&'a DVector<f64>>, qdd: Option<&'a DVector<f64>>) -> Self {
        Self { qd, qdd, f_ext: None }
    }
}

/// The RNEA forward pass in world coordinates (Pinocchio's world-frame RNEA; RBDA §5.3 with
/// every quantity at the world origin, so velocities and accelerations add without
/// transforms): per body the placement, world axis S and its rate Ṡ = v × S, twist
/// v_i = v_λ + S q̇_i, acceleration a_i = a_λ + Ṡ q̇_i + S q̈_i (a₀ = −g with `gravity`), world
/// inertia I_i and net force f_i = I_i a_i + v_i ×* I_i v_i − f_i^ext ([`PassInput`]). Clears
/// the computed stages (it overwrites placements and velocities).
pub(crate) fn forward(model: &Model, ws: &mut Workspace, q: &DVector<f64>, input: PassInput<'_>) {
    let PassInput { qd, qdd, f_ext } = input;
    ws.stages = Default::default();
    let a0 = Motion::new(-model.gravity, nalgebra::Vector3::zeros());
    for i in 0..model.bodies.len() {
        let qd_i = qd.map_or(0.0, |v| v[i]);
        let qdd_i = qdd.map_or(0.0, |a| a[i]);
        kinematics::place_body(model, ws, i, q[i]);
        kinematics::world_axis(model, ws, i);
        kinematics::world_velocity(model, ws, i, qd_i);
        kinematics::world_inertia(model, ws, i);
        // a_i = a_λ + Ṡ_i q̇_i + S_i q̈_i
        let a_parent = model.bodies[i].parent.map_or(a0, |p| ws.oa[p]);
        let (s, sd) = (Motion::from_vector(&ws.s_o[i]), Motion::from_vector(&ws.sdot_o[i]));
        ws.oa[i] = a_parent + sd.scale(qd_i) + s.scale(qdd_i);
        // f_i = I_i a_i + v_i ×* I_i v_i − f_i^ext (f^ext given in body axes)
        let y = &ws.oi[i];
        ws.of[i] = y.mul_motion(&ws.oa[i]) + ws.ov[i].cross_force(&y.mul_motion(&ws.ov[i]));
        if let Some(fe) = f_ext {
            ws.of[i] = ws.of[i] - ws.o_m_i[i].act_force(&fe[i]);
        }
    }
}

/// One step of the RNEA backward pass: τ_i = S_iᵀ f_i, f_λ += f_i (world coordinates).
#[inline]
pub(crate) fn backward_step(model: &Model, ws: &mut Workspace, i: usize) {
    ws.tau[i] = Motion::from_vector(&ws.s_o[i]).dot(&ws.of[i]);
    if let Some(p) = model.bodies[i].parent {
        let fi = ws.of[i];
        ws.of[p] += fi;
    }
}

/// The RNEA passes into `ws.tau` (inputs validated), with the armature torque `a ∘ q̈` of
/// each joint added (Pinocchio's `rnea`; `a` constant, so it adds nothing to C q̇ or g).
pub(crate) fn pass(model: &Model, ws: &mut Workspace, q: &DVector<f64>, input: PassInput<'_>) {
    forward(model, ws, q, input);
    let qdd = input.qdd;
    for i in (0..model.bodies.len()).rev() {
        backward_step(model, ws, i);
    }
    if let Some(qdd) = qdd {
        for i in 0..model.bodies.len() {
            ws.tau[i] += model.armature[i] * qdd[i];
        }
    }
}

/// Inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` by RNEA (RBDA Table 5.1); M includes
/// the joint armature, so τ has the term `a ∘ q̈` ([`Model::with_armature`]).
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
    pass(model, ws, q, PassInput::new(Some(qd), Some(qdd)));
    check::output("RNEA torques", ws.tau.as_slice())?;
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
    validate::finite("f_ext", f_ext.iter().flat_map(|f| f.lin.iter().chain(f.ang.iter()).copied()))?;
    pass(model, ws, q, PassInput { f_ext: Some(f_ext), ..PassInput::new(Some(qd), Some(qdd)) });
    check::output("RNEA torques", ws.tau.as_slice())?;
    Ok(&ws.tau)
}

/// Generalized gravity `g(q)` (RNEA with q̇ = q̈ = 0, by a dedicated pass over the subtree
/// masses and first moments). Result in [`Workspace::gravity_torques`] (and [`Workspace::tau`]).
pub fn generalized_gravity<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w DVector<f64>> {
    check::workspace(model, ws)?;
    check::joint_vector(model, "q", q)?;
    crate::gravity::pass(model, ws, q);
    ws.tau.copy_from(&ws.g); // as before: τ of RNEA at q̇ = q̈ = 0
    check::output("generalized gravity", ws.g.as_slice())?;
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
    pass(model, ws, q, PassInput::new(Some(qd), None));
    ws.nle.copy_from(&ws.tau);
    check::output("nonlinear effects", ws.nle.as_slice())?;
    Ok(&ws.nle)
}
