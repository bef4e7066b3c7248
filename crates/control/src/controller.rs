//! The [`Controller`] trait: one call per control tick, used by `lwr-sim` and by users' own
//! 1 kHz loops.

use nalgebra::{DVector, Vector3, Vector6};

use crate::error::{ControlError, Result};
use crate::tuning::Tuning;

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
    /// A raw 6-axis F/T reading \[force N; moment Nm\] in the sensor's frame (the wrench the
    /// tool side exerts on the sensor), before payload compensation and taring, if measured.
    /// Only [`crate::robot::Supervisor`] reads it (its F/T pipeline turns it into `f_tool_ext`
    /// and `f_phi_ext`); the bare laws ignore it.
    pub ft_raw: Option<Vector6<f64>>,
    /// Estimated external joint torque τ^ext (n) of eq. 1, e.g. the momentum observer's
    /// residual, if available. When neither `f_x_ext`/`f_v_ext` nor `f_tool_ext` is given, the
    /// proposed law maps it by F̄^ext = −Aᵀ τ^ext (eq. 12).
    pub tau_ext: Option<&'a DVector<f64>>,
}

impl<'a> ControlInput<'a> {
    /// The input of one tick at time `t` \[s\] with joint positions `q` \[rad or m\] and
    /// velocities `qd` (n each) and no force measurement: every optional field is `None`. Add
    /// the measurements you have with the `with_*` methods:
    ///
    /// ```
    /// # use nalgebra::DVector;
    /// let (q, qd) = (DVector::zeros(7), DVector::zeros(7));
    /// let input = control::ControlInput::new(0.0, &q, &qd).with_f_phi_ext(10.0);
    /// assert_eq!(input.f_phi_ext, Some(10.0));
    /// assert!(input.tau_ext.is_none());
    /// ```
    #[must_use]
    pub fn new(t: f64, q: &'a DVector<f64>, qd: &'a DVector<f64>) -> Self {
        ControlInput {
            t,
            q,
            qd,
            f_phi_ext: None,
            f_x_ext: None,
            f_v_ext: None,
            f_tool_ext: None,
            tau_ext: None,
            ft_raw: None,
        }
    }

    /// With a raw 6-axis F/T reading in the sensor frame (see [`ControlInput::ft_raw`]).
    #[must_use]
    pub fn with_ft_raw(mut self, wrench: Vector6<f64>) -> Self {
        self.ft_raw = Some(wrench);
        self
    }

    /// With the measured contact force along the constraint direction, F_Φ^ext \[N\]: the force
    /// the tool exerts on the surface along −n (c = 1), **positive when pressing**.
    #[must_use]
    pub fn with_f_phi_ext(mut self, f: f64) -> Self {
        self.f_phi_ext = Some(f);
        self
    }

    /// With the measured generalized external forces in the free directions, F_ẋ^ext (m − c
    /// entries in the row order of J_x: two tangential forces \[N\], then three moments about the
    /// world axes \[N·m\]), exerted by the robot on the environment, τ^ext = −J_xᵀ F_ẋ^ext
    /// (e.g. surface friction; eq. 19's third term).
    #[must_use]
    pub fn with_f_x_ext(mut self, f: &'a DVector<f64>) -> Self {
        self.f_x_ext = Some(f);
        self
    }

    /// With the measured generalized external forces in the null-space directions, F_v^ext
    /// (p entries, dual to the null-space velocities v = J_v q̇: \[N·m\] for revolute joints),
    /// exerted by the robot on the environment, τ^ext = −J_vᵀ F_v^ext.
    #[must_use]
    pub fn with_f_v_ext(mut self, f: &'a DVector<f64>) -> Self {
        self.f_v_ext = Some(f);
        self
    }

    /// With the measured force the tool exerts on the environment at the tool point, world
    /// axes \[N\] (e.g. a 3-axis F/T sensor; its component along −n is the pressing force).
    /// Used for F_ẋ^ext and F_v^ext when those are not given (F̄^ext = Aᵀ J_pᵀ f).
    #[must_use]
    pub fn with_f_tool_ext(mut self, f: Vector3<f64>) -> Self {
        self.f_tool_ext = Some(f);
        self
    }

    /// With the estimated external joint torque τ^ext of eq. 1 (n entries, \[N·m\] or \[N\] per
    /// joint), the torque the environment exerts on the robot, τ^ext = −Jᵀ F^ext (e.g. the
    /// momentum observer's residual). Used when neither F_ẋ^ext/F_v^ext nor the tool force is
    /// given (F̄^ext = −Aᵀ τ^ext, eq. 12).
    #[must_use]
    pub fn with_tau_ext(mut self, tau: &'a DVector<f64>) -> Self {
        self.tau_ext = Some(tau);
        self
    }
}

/// The constraint-direction command of eq. 19 term by term, each in newtons along the
/// pressing direction −∇Φ (**pressing positive**, the convention of every force in this crate's
/// API): F_Φ^ctrl = `f_des + coupling + external + velocity + pi`. The conventional law (eq. 5–6)
/// has only `f_des` and `pi`; the impedance none of them (all zero). Dropping one named term is
/// an ablation (Simulation #1 drops `velocity`). Serialises with these field names (`hfic tick`,
/// the Python `Controller.diagnostics()["terms"]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ForceTerms {
    /// F_des(t).
    pub f_des: f64,
    /// The control-coupling term −Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ctrl + J_vᵀ F_v^ctrl) of eq. 19: what the
    /// free-direction and null-space commands would push along the normal.
    pub coupling: f64,
    /// The external-force term Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ext + J_vᵀ F_v^ext) of eq. 19 (measured
    /// friction and other free-direction forces); 0 without a measurement.
    pub external: f64,
    /// The velocity term Λ_Φ (J_Φ M⁻¹ C − J̇_Φ) q̇ of eq. 19: the centrifugal and Coriolis push
    /// along the normal (the term the conventional law lacks).
    pub velocity: f64,
    /// The force feedback −k_P F̃ − k_I ∫F̃ (eq. 20; eq. 6 for the conventional law), 0 when off.
    pub pi: f64,
}

impl ForceTerms {
    /// F_Φ^ctrl, pressing positive.
    pub fn sum(&self) -> f64 {
        self.f_des + self.coupling + self.external + self.velocity + self.pi
    }

    /// Blend two laws' terms: (1 − s) a + s b.
    pub fn blend(a: &ForceTerms, b: &ForceTerms, s: f64) -> ForceTerms {
        let mix = |x: f64, y: f64| (1.0 - s) * x + s * y;
        ForceTerms {
            f_des: mix(a.f_des, b.f_des),
            coupling: mix(a.coupling, b.coupling),
            external: mix(a.external, b.external),
            velocity: mix(a.velocity, b.velocity),
            pi: mix(a.pi, b.pi),
        }
    }
}

/// What a controller reports about its last tick, for logs and plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Desired contact force F_des(t) \[N\].
    pub f_des: f64,
    /// The constraint-direction command F_Φ^ctrl \[N\], **pressing positive** in every law:
    /// eq. 19 (+ eq. 20) for the proposed law, F_des + PI (eq. 5–6) for the conventional law,
    /// the impedance's force along −n for the impedance, the blend in a transition.
    pub f_phi_ctrl: f64,
    /// F_Φ^ctrl term by term (eq. 19), pressing positive; zero for the impedance.
    pub terms: ForceTerms,
    /// Desired tool position (world) \[m\].
    pub p_des: Vector3<f64>,
    /// Φ(q), the tool's signed distance from the surface \[m\].
    pub phi: f64,
    /// Activation of the force controller (0 = free-space impedance, 1 = hybrid).
    pub activation: f64,
    /// σ_min of the extended Jacobian J̄ (0 when the law does not use it).
    pub sigma_min: f64,
    /// The supervisor's phase and guard bits ([`crate::robot`]); `Phase::Unsupervised` and no
    /// bits for a bare law.
    pub robot: RobotStatus,
}

/// The state of a supervised task at a tick ([`crate::robot::Supervisor`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotStatus {
    /// The task phase.
    pub phase: crate::robot::Phase,
    /// The guards that acted at this tick and the faults raised so far.
    pub flags: crate::robot::GuardFlags,
    /// The path's time \[s\] (the supervisor's clock: frozen during the approach and the
    /// blend, running while tracking); 0 for a bare law.
    pub path_time: f64,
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
    /// The settings that may change while the controller runs, if it offers online tuning.
    fn tuning(&self) -> Option<Tuning> {
        None
    }
    /// Apply `tuning` from the next tick on, at once (validated first; on an error nothing
    /// changes). The force integrator is rescaled so k_I ∫F̃ stays continuous; a change of
    /// stiffness or F_des acts as a step: [`crate::robot`] ramps towards a target instead.
    fn set_tuning(&mut self, tuning: &Tuning) -> Result<()> {
        let _ = tuning;
        Err(ControlError::Unsupported { what: "online tuning", controller: self.name().to_string() })
    }
}
