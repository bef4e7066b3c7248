//! The plant's parameters, resolved for one model from the configuration.

use nalgebra::DVector;
use rbd::Model;

use super::StateLayout;
use crate::config::{CompliantContact, ContactConfig, JointsConfig, PlantConfig};
use crate::error::Result;

/// The contact model with resolved parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactParams {
    /// No contact forces.
    None,
    /// Rigid unilateral contact with Baumgarte frequency ω \[rad/s\] and initial tolerance \[m\].
    Rigid {
        /// Baumgarte natural frequency ω_B \[rad/s\].
        omega: f64,
        /// Initial-contact tolerance \[m\].
        tolerance: f64,
    },
    /// Compliant pad.
    Compliant(CompliantContact),
}

/// Plant parameters resolved for one model (per-joint vectors of length n).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantParams {
    /// Number of joints n.
    pub n: usize,
    /// Elastic joints with motor states.
    pub flexible: bool,
    /// Joint stiffness K \[Nm/rad\] (zero for rigid joints).
    pub k: DVector<f64>,
    /// Joint damping D \[Nm·s/rad\] (zero for rigid joints).
    pub d: DVector<f64>,
    /// Reflected rotor inertia B \[kg·m²\] (zero for rigid joints).
    pub b: DVector<f64>,
    /// Friction on (flexible joints with `friction.enabled`).
    pub friction: bool,
    /// Coulomb friction F_S \[Nm\] (zero when friction is off).
    pub coulomb: DVector<f64>,
    /// Viscous friction F_V \[Nm·s/rad\] (zero when friction is off).
    pub viscous: DVector<f64>,
    /// Friction regularisation velocity \[rad/s\].
    pub v_s: f64,
    /// Joint torque limits \[Nm\] (URDF effort; +∞ where the URDF gives none).
    pub effort: DVector<f64>,
    /// Joint velocity limits \[rad/s\] (URDF velocity; +∞ where the URDF gives none).
    pub velocity: DVector<f64>,
    /// Contact model.
    pub contact: ContactParams,
}

fn limit_or_inf(v: f64) -> f64 {
    if v.is_finite() && v > 0.0 { v } else { f64::INFINITY }
}

impl PlantParams {
    /// Resolve `cfg` (validated first) for `model`.
    pub fn new(model: &Model, cfg: &PlantConfig) -> Result<Self> {
        cfg.validate()?;
        let n = model.nv();
        let z = DVector::zeros(n);
        let (flexible, k, d, b) = match &cfg.joints {
            JointsConfig::Rigid {} => (false, z.clone(), z.clone(), z.clone()),
            JointsConfig::Flexible(f) => {
                (true, f.k.resolve(n, "joints.k")?, f.d.resolve(n, "joints.d")?, f.b.resolve(n, "joints.b")?)
            }
        };
        let contact = match &cfg.contact {
            ContactConfig::None {} => ContactParams::None,
            ContactConfig::Rigid(r) => ContactParams::Rigid { omega: r.baumgarte, tolerance: r.tolerance },
            ContactConfig::Compliant(c) => ContactParams::Compliant(*c),
        };
        // friction lists are resolved only where they are used
        let friction = flexible && cfg.friction.enabled;
        let (coulomb, viscous) = if friction {
            (
                cfg.friction.coulomb.resolve(n, "friction.coulomb")?,
                cfg.friction.viscous.resolve(n, "friction.viscous")?,
            )
        } else {
            (z.clone(), z.clone())
        };
        Ok(Self {
            n,
            flexible,
            k,
            d,
            b,
            friction,
            coulomb,
            viscous,
            v_s: cfg.friction.v_s,
            effort: model.effort_limits().map(limit_or_inf),
            velocity: model.velocity_limits().map(limit_or_inf),
            contact,
        })
    }

    /// Dimension of the state vector: 2n (rigid) or 4n (flexible).
    pub fn state_dim(&self) -> usize {
        if self.flexible { 4 * self.n } else { 2 * self.n }
    }

    /// Motor friction τ_f(θ̇_i) = F_V θ̇ + F_S tanh(θ̇/v_s) of joint i (0 when friction is off).
    pub fn friction_torque(&self, i: usize, theta_dot: f64) -> f64 {
        if !self.friction {
            return 0.0;
        }
        self.viscous[i] * theta_dot + self.coulomb[i] * (theta_dot / self.v_s).tanh()
    }

    /// Slope ∂τ_f/∂θ̇ = F_V + F_S/v_s (1 − tanh²(θ̇/v_s)) of joint i (0 when friction is off).
    pub fn friction_slope(&self, i: usize, theta_dot: f64) -> f64 {
        if !self.friction {
            return 0.0;
        }
        let t = (theta_dot / self.v_s).tanh();
        self.viscous[i] + self.coulomb[i] / self.v_s * (1.0 - t * t)
    }

    /// (τ_f, ∂τ_f/∂θ̇) of joint i at θ̇ with one tanh (0, 0 when friction is off).
    pub fn friction_and_slope(&self, i: usize, theta_dot: f64) -> (f64, f64) {
        if !self.friction {
            return (0.0, 0.0);
        }
        let t = (theta_dot / self.v_s).tanh();
        (
            self.viscous[i] * theta_dot + self.coulomb[i] * t,
            self.viscous[i] + self.coulomb[i] / self.v_s * (1.0 - t * t),
        )
    }

    /// The layout of this plant's state vector.
    pub fn layout(&self) -> StateLayout {
        StateLayout { n: self.n, flexible: self.flexible }
    }
}
