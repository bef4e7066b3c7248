//! What may change while a law runs: the impedance gains, the force-feedback gains and the
//! level of the desired force. A law applies a [`Tuning`] at once ([`crate::Controller::set_tuning`]);
//! [`crate::robot`] ramps towards a requested one at bounded rates, so a user can tune while the
//! robot runs without a bump in τ.

use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};
use crate::gains::{ForceGains, ImpedanceGains};

/// The online-changeable settings of a law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tuning {
    /// Impedance of the free directions and the null space (eq. 3–4, 16, footnote 5).
    pub impedance: ImpedanceGains,
    /// Force feedback on the measured contact force (eq. 6, eq. 20); ignored by the impedance.
    pub force_feedback: ForceGains,
    /// F_des(t) is the force profile times this factor (1: the profile as written;
    /// dimensionless, ≥ 0).
    pub force_scale: f64,
}

impl Tuning {
    /// Reject non-finite or negative values, naming the field.
    pub fn validate(&self) -> Result<()> {
        self.impedance.validate()?;
        self.force_feedback.validate()?;
        if !(self.force_scale.is_finite() && self.force_scale >= 0.0) {
            return Err(ControlError::InvalidParameter {
                what: "force_scale",
                why: format!("{} must be finite and ≥ 0", self.force_scale),
            });
        }
        Ok(())
    }
}
