//! Bumpless online changes of a supervised law: a requested [`Tuning`] is reached linearly over
//! `tuning.duration` (every gain, the force-feedback gains — k_I ∫F̃ kept continuous at each
//! step — and the F_des level), and the path speed factor moves at most `tuning.speed_rate`
//! per second.

use crate::error::{ControlError, Result};
use crate::gains::{ForceGains, ImpedanceGains};
use crate::law::ContactLaw;
use crate::robot::events::EventKind;
use crate::robot::supervisor::Supervisor;
use crate::tuning::Tuning;

/// A tuning being ramped in.
#[derive(Clone, Copy, Debug)]
pub(super) struct Ramp {
    pub(super) from: Tuning,
    pub(super) to: Tuning,
    pub(super) t0: f64,
}

impl Supervisor {
    /// Ramp towards `target` over `tuning.duration` from the next tick on (bumpless).
    pub fn request_tuning(&mut self, target: &Tuning) -> Result<()> {
        target.validate()?;
        let from = self.current_tuning();
        self.ramp = Some(Ramp { from, to: *target, t0: f64::NAN });
        self.events.push(self.last_t.unwrap_or(0.0), EventKind::RetuneStarted);
        Ok(())
    }

    /// Change the path speed factor (1: as written) at most `tuning.speed_rate` per second.
    pub fn request_speed(&mut self, factor: f64) -> Result<()> {
        if !(factor.is_finite() && (0.0..=10.0).contains(&factor)) {
            return Err(ControlError::InvalidParameter {
                what: "path speed factor",
                why: format!("{factor} must be in [0, 10]"),
            });
        }
        self.speed_target = factor;
        Ok(())
    }

    pub(super) fn ramp_tuning(&mut self, t: f64) {
        let Some(r) = self.ramp.as_mut() else { return };
        if r.t0.is_nan() {
            r.t0 = t;
        }
        let s = ((t - r.t0) / self.cfg.tuning.duration).clamp(0.0, 1.0);
        let now = lerp_tuning(&r.from, &r.to, s);
        self.imp.set_tuning(&now);
        if let Some(f) = self.force.as_mut() {
            f.set_tuning(&now);
        }
        if s >= 1.0 {
            self.ramp = None;
            self.events.push(t, EventKind::RetuneDone);
        }
    }
}

fn lerp_tuning(a: &Tuning, b: &Tuning, s: f64) -> Tuning {
    let l = |x: f64, y: f64| x + (y - x) * s;
    let (ia, ib) = (&a.impedance, &b.impedance);
    let (fa, fb) = (&a.force_feedback, &b.force_feedback);
    Tuning {
        impedance: ImpedanceGains {
            k_trans: l(ia.k_trans, ib.k_trans),
            k_rot: l(ia.k_rot, ib.k_rot),
            zeta: l(ia.zeta, ib.zeta),
            k_null: l(ia.k_null, ib.k_null),
            d_null: l(ia.d_null, ib.d_null),
        },
        force_feedback: ForceGains {
            kp: l(fa.kp, fb.kp),
            ki: l(fa.ki, fb.ki),
            kd: l(fa.kd, fb.kd),
            i_limit: l(fa.i_limit, fb.i_limit),
        },
        force_scale: l(a.force_scale, b.force_scale),
    }
}
