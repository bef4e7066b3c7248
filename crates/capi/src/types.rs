//! The C structs that mirror `control::Diagnostics`, `control::Tuning` and a simulator's
//! measurement. The conversions destructure the Rust types field by field, so a field added on
//! the Rust side fails to compile here until the C struct has it too.

use control::robot::{GuardFlags, Phase};
use control::{Diagnostics, ForceGains, ForceTerms, ImpedanceGains, RobotStatus, Tuning};
use nalgebra::Vector3;

/// F_Φ^ctrl term by term (eq. 19 + eq. 20), pressing positive [N] (`control::ForceTerms`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HficForceTerms {
    /// F_des(t).
    pub f_des: f64,
    /// The control-coupling term −Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ctrl + J_vᵀ F_v^ctrl).
    pub coupling: f64,
    /// The external-force term Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ext + J_vᵀ F_v^ext); 0 without a measurement.
    pub external: f64,
    /// The velocity term Λ_Φ (J_Φ M⁻¹ C − J̇_Φ) q̇ (the one the conventional law lacks).
    pub velocity: f64,
    /// The force feedback −k_P F̃ − k_I ∫F̃ (eq. 20; eq. 6 for the conventional law), 0 when off.
    pub pi: f64,
}

/// What the last control tick computed (`control::Diagnostics`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HficDiagnostics {
    /// Desired contact force F_des(t) [N].
    pub f_des: f64,
    /// The constraint-direction command F_Φ^ctrl [N], pressing positive.
    pub f_phi_ctrl: f64,
    /// F_Φ^ctrl term by term (eq. 19); zero for the impedance.
    pub terms: HficForceTerms,
    /// Desired tool position, world [m].
    pub p_des: [f64; 3],
    /// Φ(q), the tool's signed distance from the surface [m].
    pub phi: f64,
    /// Activation of the force controller (0 = free-space impedance, 1 = hybrid).
    pub activation: f64,
    /// σ_min of the extended Jacobian J̄ (0 when the law does not use it).
    pub sigma_min: f64,
    /// A supervised law's task phase (`control::robot::Phase` code: 0 unsupervised,
    /// 1 approach, 2 blend, 3 track, 4 lift-off, 5 retreat, 6 done, 7 fault).
    pub phase: u32,
    /// A supervised law's guard bits (`control::robot::GuardFlags`): the guards that acted at
    /// this tick and the faults raised so far; 0 for a bare law.
    pub guard_flags: u32,
    /// A supervised law's path time [s] (frozen during the approach and the blend); 0 for a
    /// bare law.
    pub path_time: f64,
}

impl From<Diagnostics> for HficDiagnostics {
    fn from(d: Diagnostics) -> Self {
        let Diagnostics { f_des, f_phi_ctrl, terms, p_des, phi, activation, sigma_min, robot } = d;
        let ForceTerms { f_des: t_des, coupling, external, velocity, pi } = terms;
        Self {
            f_des,
            f_phi_ctrl,
            terms: HficForceTerms { f_des: t_des, coupling, external, velocity, pi },
            p_des: [p_des.x, p_des.y, p_des.z],
            phi,
            activation,
            sigma_min,
            phase: u32::from(robot.phase as u8),
            guard_flags: robot.flags.0,
            path_time: robot.path_time,
        }
    }
}

impl From<&HficDiagnostics> for Diagnostics {
    fn from(d: &HficDiagnostics) -> Self {
        let HficDiagnostics {
            f_des,
            f_phi_ctrl,
            terms,
            p_des,
            phi,
            activation,
            sigma_min,
            phase,
            guard_flags,
            path_time,
        } = *d;
        // an unknown phase code is logged as unsupervised
        let phase = u8::try_from(phase).ok().and_then(Phase::from_code).unwrap_or_default();
        let HficForceTerms { f_des: t_des, coupling, external, velocity, pi } = terms;
        Diagnostics {
            f_des,
            f_phi_ctrl,
            terms: ForceTerms { f_des: t_des, coupling, external, velocity, pi },
            p_des: Vector3::from(p_des),
            phi,
            activation,
            sigma_min,
            robot: RobotStatus { phase, flags: GuardFlags(guard_flags), path_time },
        }
    }
}

/// Impedance of the free directions and the null space (`control::ImpedanceGains`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HficImpedanceGains {
    /// Translational stiffness [N/m].
    pub k_trans: f64,
    /// Rotational stiffness [N·m/rad].
    pub k_rot: f64,
    /// Damping ratio ζ (modal).
    pub zeta: f64,
    /// Null-space joint stiffness [N·m/rad].
    pub k_null: f64,
    /// Null-space joint damping [N·m·s/rad].
    pub d_null: f64,
}

/// Force feedback on the measured contact force (`control::ForceGains`, eq. 6 / eq. 20).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HficForceGains {
    /// Proportional gain k_P (N/N).
    pub kp: f64,
    /// Integral gain k_I [1/s].
    pub ki: f64,
    /// Derivative gain k_D [s].
    pub kd: f64,
    /// Anti-windup: |k_I ∫F̃| is clamped to this [N].
    pub i_limit: f64,
}

/// The settings a law may change while it runs (`control::Tuning`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HficTuning {
    /// Impedance of the free directions and the null space.
    pub impedance: HficImpedanceGains,
    /// Force feedback (ignored by the impedance law).
    pub force_feedback: HficForceGains,
    /// F_des(t) is the force profile times this factor (1: as written; ≥ 0).
    pub force_scale: f64,
}

impl From<Tuning> for HficTuning {
    fn from(t: Tuning) -> Self {
        let Tuning { impedance, force_feedback, force_scale } = t;
        let ImpedanceGains { k_trans, k_rot, zeta, k_null, d_null } = impedance;
        let ForceGains { kp, ki, kd, i_limit } = force_feedback;
        Self {
            impedance: HficImpedanceGains { k_trans, k_rot, zeta, k_null, d_null },
            force_feedback: HficForceGains { kp, ki, kd, i_limit },
            force_scale,
        }
    }
}

impl From<&HficTuning> for Tuning {
    fn from(t: &HficTuning) -> Self {
        let HficTuning { impedance, force_feedback, force_scale } = *t;
        let HficImpedanceGains { k_trans, k_rot, zeta, k_null, d_null } = impedance;
        let HficForceGains { kp, ki, kd, i_limit } = force_feedback;
        Tuning {
            impedance: ImpedanceGains { k_trans, k_rot, zeta, k_null, d_null },
            force_feedback: ForceGains { kp, ki, kd, i_limit },
            force_scale,
        }
    }
}

/// A simulator's measurement at the current tick besides q, q̇ and τ_ext (which
/// `hfic_simulator_sense` writes into the caller's arrays): the scalar arguments of
/// `hfic_controller_step`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HficSensed {
    /// Time of the tick [s].
    pub t: f64,
    /// The measured pressing force along the constraint direction [N], or NaN when the
    /// simulated sensor gives none (pass it to `hfic_controller_step` as is).
    pub f_meas: f64,
    /// The measured tool force (world axes) [N], valid when `has_f_tool`.
    pub f_tool: [f64; 3],
    /// Whether `f_tool` holds a measurement (else pass NULL as `f_tool` to the step).
    pub has_f_tool: bool,
    /// Whether the simulated sensor measures τ_ext (the momentum observer's residual, written
    /// to the caller's `tau_ext` array unless NULL); if not, that array is filled with NaN and
    /// the step takes NULL as `tau_ext`.
    pub has_tau_ext: bool,
}
