//! Gains in physical units, with presets that cite Table I of Iskandar et al., RA-L 2023.

use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};

/// Cartesian impedance of the free task directions: translational and rotational stiffness and
/// a damping ratio (the damping matrix follows from the modal design, [`crate::damping`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceGains {
    /// Translational stiffness \[N/m\].
    pub k_trans: f64,
    /// Rotational stiffness \[Nm/rad\].
    pub k_rot: f64,
    /// Damping ratio ζ (modal, footnote 6).
    pub zeta: f64,
    /// Null-space joint stiffness \[Nm/rad\] (footnote 5: F_v = −k (q_v − q_v,d) − d v).
    #[serde(default = "default_k_null")]
    pub k_null: f64,
    /// Null-space joint damping \[Nm s/rad\].
    #[serde(default = "default_d_null")]
    pub d_null: f64,
}

fn default_k_null() -> f64 {
    20.0
}
fn default_d_null() -> f64 {
    4.0
}

impl ImpedanceGains {
    /// Table I, simulation column: 5000 N/m, 500 Nm/rad, ζ = 0.7. The null-space gains are not
    /// in the paper: 20 Nm/rad and 4 Nm s/rad here (an assumption; a soft elbow).
    pub fn paper_simulation() -> Self {
        Self { k_trans: 5000.0, k_rot: 500.0, zeta: 0.7, k_null: default_k_null(), d_null: default_d_null() }
    }

    /// Table I, experiments column: 1500 N/m, 300 Nm/rad, ζ = 0.7 (null-space gains as in
    /// [`ImpedanceGains::paper_simulation`]).
    pub fn paper_experiments() -> Self {
        Self { k_trans: 1500.0, k_rot: 300.0, zeta: 0.7, k_null: default_k_null(), d_null: default_d_null() }
    }

    /// Reject non-finite or negative gains.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [
            ("k_trans", self.k_trans),
            ("k_rot", self.k_rot),
            ("zeta", self.zeta),
            ("k_null", self.k_null),
            ("d_null", self.d_null),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::InvalidParameter {
                    what,
                    why: format!("{v} must be finite and ≥ 0"),
                });
            }
        }
        Ok(())
    }
}

impl Default for ImpedanceGains {
    fn default() -> Self {
        Self::paper_experiments()
    }
}

/// K_ẋ = diag(k_t, k_t, k_r, k_r, k_r) of the five free coordinates (two tangential, three
/// rotational).
pub(crate) fn free_stiffness(g: &ImpedanceGains) -> nalgebra::SMatrix<f64, 5, 5> {
    let (kt, kr) = (g.k_trans, g.k_rot);
    nalgebra::SMatrix::from_diagonal(&nalgebra::Vector5::new(kt, kt, kr, kr, kr))
}

/// Force-feedback gains on the force error F̃ = F^ext − F_des: proportional, integral (with an
/// anti-windup clamp on the integral term) and derivative (eq. 6 and eq. 20).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceGains {
    /// Proportional gain k_P (dimensionless, N/N).
    #[serde(default)]
    pub kp: f64,
    /// Integral gain k_I \[1/s\].
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain k_D \[s\] (rarely used: force signals are noisy, footnote 3).
    #[serde(default)]
    pub kd: f64,
    /// Anti-windup: |k_I ∫F̃| is clamped to this \[N\].
    #[serde(default = "default_i_limit")]
    pub i_limit: f64,
}

fn default_i_limit() -> f64 {
    20.0
}

impl ForceGains {
    /// No force feedback (the pure feed-forward of eq. 5, or eq. 19 without eq. 20).
    pub fn none() -> Self {
        Self { kp: 0.0, ki: 0.0, kd: 0.0, i_limit: default_i_limit() }
    }

    /// A PI pair.
    pub fn pi(kp: f64, ki: f64) -> Self {
        Self { kp, ki, kd: 0.0, i_limit: default_i_limit() }
    }

    /// Reject non-finite or negative gains.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [("kp", self.kp), ("ki", self.ki), ("kd", self.kd), ("i_limit", self.i_limit)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::InvalidParameter {
                    what,
                    why: format!("{v} must be finite and ≥ 0"),
                });
            }
        }
        Ok(())
    }

    /// True when any feedback gain is non-zero.
    pub fn active(&self) -> bool {
        self.kp != 0.0 || self.ki != 0.0 || self.kd != 0.0
    }
}

/// The PI(D) state of a force loop: integral with anti-windup and the previous error.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceLoop {
    integral: f64,
    last_error: Option<(f64, f64)>,
}

impl ForceLoop {
    /// The feedback term −k_P F̃ − k_D dF̃/dt − k_I ∫F̃ for the error `err` = F^ext − F_des at
    /// time `t` (rectangular integration, backward-difference derivative).
    pub fn update(&mut self, g: &ForceGains, t: f64, err: f64) -> f64 {
        let (dt, derr) = match self.last_error {
            Some((t0, e0)) if t > t0 => (t - t0, (err - e0) / (t - t0)),
            _ => (0.0, 0.0),
        };
        self.last_error = Some((t, err));
        self.integral += err * dt;
        if g.ki > 0.0 {
            let lim = g.i_limit / g.ki;
            self.integral = self.integral.clamp(-lim, lim);
        }
        -g.kp * err - g.kd * derr - g.ki * self.integral
    }

    /// Keep the integral term k_I ∫F̃ continuous when the gains change from `old` to `new`
    /// (bumpless retuning): the stored ∫F̃ is rescaled by k_I,old / k_I,new; with k_I,new = 0 it
    /// is cleared.
    pub fn retune(&mut self, old: &ForceGains, new: &ForceGains) {
        self.integral = if new.ki > 0.0 { self.integral * old.ki / new.ki } else { 0.0 };
    }

    /// Forget the integral and the last error.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}
