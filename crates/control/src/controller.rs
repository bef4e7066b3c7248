//! The [`Controller`] trait: one call per control tick, used by `lwr-sim` and by users' own
//! 1 kHz loops.

use nalgebra::{DVector, Vector3};

use crate::error::Result;

/// What a controller receives at one tick.
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a> {
    /// Time \[s\].
    pub t: f64,
    /// Joint positions (n).
    pub q: &'a DVector<f64>,
    /// Joint velocities (n).
    pub qd: &'a DVector<f64>,
    /// Measured contact force along the constraint direction, F_Φ^ext \[N\] (c = 1: the force
    /// the tool exerts on the surface along −n, positive when pressing), if measured.
    pub f_phi_ext: Option<f64>,
    /// Measured generalized external forces in the free directions F_ẋ^ext (m − c), if measured
    /// (surface friction; eq. 19's third term).
    pub f_x_ext: Option<&'a DVector<f64>>,
    /// Measured generalized external forces in the null-space directions F_v^ext (p), if measured.
    pub f_v_ext: Option<&'a DVector<f64>>,
    /// Measured force the tool exerts on the environment at the tool point, world axes \[N\]
    /// (e.g. a 3-axis F/T sensor), if measured. When `f_x_ext`/`f_v_ext` are not given, the
    /// proposed law maps it to them (F̄^ext = Aᵀ J_pᵀ f, from τ^ext = −J_pᵀ f and eq. 12).
    pub f_tool_ext: Option<Vector3<f64>>,
    /// Estimated external joint torque τ^ext (n) of eq. 1, e.g. the momentum observer's
    /// residual, if available. When neither `f_x_ext`/`f_v_ext` nor `f_tool_ext` is given, the
    /// proposed law maps it by F̄^ext = −Aᵀ τ^ext (eq. 12).
    pub tau_ext: Option<&'a DVector<f64>>,
}

/// What a controller reports about its last tick, for logs and plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Desired contact force F_des(t) \[N\].
    pub f_des: f64,
    /// The constraint-direction control force F_Φ^ctrl of eq. 19 along +∇Φ (outward; pressing
    /// is negative), or the pressing command of the conventional law (pressing positive) \[N\].
    pub f_phi_ctrl: f64,
    /// Desired tool position (world) \[m\].
    pub p_des: Vector3<f64>,
    /// Φ(q), the tool's signed distance from the surface \[m\].
    pub phi: f64,
    /// Activation of the force controller (0 = free-space impedance, 1 = hybrid).
    pub activation: f64,
    /// σ_min of the extended Jacobian J̄ (0 when the law does not use it).
    pub sigma_min: f64,
}

/// A joint-torque controller. `step` writes τ (n) into a caller-provided buffer and never
/// allocates; errors are typed, never NaN.
pub trait Controller: Send {
    /// Number of joints n.
    fn nv(&self) -> usize;
    /// One control tick: τ from the input.
    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()>;
    /// What the last tick computed.
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics::default()
    }
    /// Clear internal state (integrators, activation) before a new run.
    fn reset(&mut self) {}
    /// A short name for logs ("hybrid", "conventional", …).
    fn name(&self) -> &str;
}
