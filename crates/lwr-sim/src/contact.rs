//! Contact laws of the tool point with a [`constraints::Surface`]: the compliant pad
//! (Hunt–Crossley or Kelvin–Voigt normal force, regularised Coulomb + viscous friction) and the
//! rigid unilateral constraint (λ from the constrained dynamics, inelastic impact).
//!
//! Signs (ARCHITECTURE.md): Φ = φ(p) > 0 outside, n the outward normal, J_Φ = nᵀJ_p. The surface
//! pushes the tool with f = f_n n + f_t (f_n ≥ 0), so τ^ext = J_pᵀ f, and the force the robot
//! exerts on the surface is F^ext = −f (τ^ext = −J_pᵀ F^ext, eq. 2). The pressing force fed to
//! the controller, F_Φ^ext (positive when pressing), is f_n (compliant) or λ (rigid).
//!
//! Rigid contact, with h = C q̇ + g and the Baumgarte law Φ̈ + 2ω Φ̇ + ω² Φ = 0
//! (the structure of eq. 13–14 of the paper, signs for an outward J_Φ):
//! - λ = −Λ_Φ (J_Φ M⁻¹(τ − h) + J̇_Φ q̇ + 2ω Φ̇ + ω² Φ), Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹,
//!   q̈ = M⁻¹(τ − h) + M⁻¹ J_Φᵀ λ;
//! - impact (inelastic, dynamically consistent): q̇⁺ = (I − M⁻¹J_ΦᵀΛ_ΦJ_Φ) q̇⁻, impulse
//!   P = −Λ_Φ J_Φ q̇⁻ ≥ 0 along n, so M(q̇⁺ − q̇⁻) = J_Φᵀ P and J_Φ q̇⁺ = 0.

use nalgebra::{DMatrix, DVector, Vector3};
use rbd::Model;

use crate::config::{CompliantContact, ContactModel};
use crate::error::{Result, SINGULAR_MOBILITY, SimError};

/// The contact force of the compliant pad on the tool (world axes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PadForce {
    /// Normal force f_n ≥ 0 \[N\] (= the pressing force F_Φ^ext).
    pub normal: f64,
    /// Tangential friction force on the tool \[N\] (world axes, ⟂ n).
    pub tangential: Vector3<f64>,
}

impl PadForce {
    /// Total force of the surface on the tool, f_n n + f_t.
    pub fn total(&self, n: &Vector3<f64>) -> Vector3<f64> {
        n * self.normal + self.tangential
    }
}

/// Compliant pad force at signed distance `phi`, with outward normal `n` and tool-point velocity
/// `p_dot` (world).
///
/// δ = max(0, −Φ), δ̇ = −nᵀṗ. Normal: Hunt–Crossley f_n = max(0, kδⁿ(1 + d δ̇)) or Kelvin–Voigt
/// f_n = max(0, kδⁿ + d δ̇) (unilateral: never pulls). Tangential, with v_t = ṗ − n nᵀṗ:
/// f_t = −μ f_n tanh(|v_t|/v_s) v_t/|v_t| − c_v v_t, the tanh regularising the Coulomb cone so
/// that the force is Lipschitz in ṗ (at v_t → 0, tanh(|v|/v_s)/|v| → 1/v_s).
pub fn pad_force(c: &CompliantContact, phi: f64, n: &Vector3<f64>, p_dot: &Vector3<f64>) -> PadForce {
    // penetration and its rate
    if phi >= 0.0 {
        return PadForce::default();
    }
    let delta = -phi;
    let vn = n.dot(p_dot);
    let delta_dot = -vn;
    let spring = c.stiffness * delta.powf(c.exponent);
    let normal = match c.law {
        ContactModel::HuntCrossley => spring * (1.0 + c.damping * delta_dot),
        ContactModel::KelvinVoigt => spring + c.damping * delta_dot,
    }
    .max(0.0);
    // regularised Coulomb + viscous friction against the tangential velocity
    let v_t = p_dot - n * vn;
    let speed = v_t.norm();
    let coulomb_gain = if speed > 1e-12 * c.v_s { (speed / c.v_s).tanh() / speed } else { 1.0 / c.v_s };
    let tangential = -v_t * (c.mu * normal * coulomb_gain + c.viscous);
    PadForce { normal, tangential }
}

/// Elastic energy stored in the pad at signed distance `phi`: k δⁿ⁺¹/(n + 1) \[J\].
pub fn pad_energy(c: &CompliantContact, phi: f64) -> f64 {
    if phi >= 0.0 { 0.0 } else { c.stiffness * (-phi).powf(c.exponent + 1.0) / (c.exponent + 1.0) }
}

/// Constraint mobility: `y = M⁻¹ J_Φᵀ` from the Cholesky factor left in `rbd_ws` (by
/// `rbd::cholesky::forward_dynamics` or `factor`), and returns Λ_Φ⁻¹ = J_Φ M⁻¹ J_Φᵀ (c = 1).
/// A mobility below [`SINGULAR_MOBILITY`] (or not finite) at the configuration `q` is a
/// [`SimError::SingularContact`] (its time is set by the caller, `SimError::at_time`).
pub(crate) fn mobility(
    model: &Model,
    rbd_ws: &rbd::Workspace,
    j_phi: &DMatrix<f64>,
    q: &DVector<f64>,
    y: &mut DVector<f64>,
) -> Result<f64> {
    let inv_lambda = mobility_unchecked(model, rbd_ws, j_phi, y)?;
    if !(inv_lambda.is_finite() && inv_lambda >= SINGULAR_MOBILITY) {
        return Err(SimError::SingularContact {
            t: f64::NAN,
            mobility: inv_lambda,
            q: q.iter().copied().collect(),
        });
    }
    Ok(inv_lambda)
}

/// [`mobility`] without the singularity check (the caller handles a zero mobility).
pub(crate) fn mobility_unchecked(
    model: &Model,
    rbd_ws: &rbd::Workspace,
    j_phi: &DMatrix<f64>,
    y: &mut DVector<f64>,
) -> Result<f64> {
    // y = J_Φᵀ, then solve M y = J_Φᵀ in place
    for k in 0..y.len() {
        y[k] = j_phi[(0, k)];
    }
    rbd::cholesky::solve(model, rbd_ws, y)?;
    let mut inv_lambda = 0.0;
    for k in 0..y.len() {
        inv_lambda += j_phi[(0, k)] * y[k];
    }
    Ok(inv_lambda)
}

/// The rigid-contact multiplier λ from the unconstrained acceleration `qdd_free` = M⁻¹(τ − h),
/// the mobility `y` = M⁻¹J_Φᵀ with `inv_lambda` = J_Φ y, J̇_Φq̇, Φ̇, Φ and the Baumgarte
/// frequency ω: λ = −(J_Φ q̈_free + J̇_Φq̇ + 2ωΦ̇ + ω²Φ) / (J_Φ M⁻¹ J_Φᵀ).
pub(crate) fn rigid_lambda(
    j_phi: &DMatrix<f64>,
    qdd_free: &DVector<f64>,
    inv_lambda: f64,
    j_phi_dot_qd: f64,
    phi_dot: f64,
    phi: f64,
    omega: f64,
) -> f64 {
    let mut acc = j_phi_dot_qd + 2.0 * omega * phi_dot + omega * omega * phi;
    for k in 0..qdd_free.len() {
        acc += j_phi[(0, k)] * qdd_free[k];
    }
    -acc / inv_lambda
}
