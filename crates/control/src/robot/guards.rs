//! The guards every command passes before it reaches the motors, in this order:
//! 1. braking before the joint position limits (a spring-damper wall inside `position_margin`)
//!    and above `velocity_fraction` of the velocity limits (damping of the excess);
//! 2. the torque limits (`torque_fraction` × the effort limits);
//! 3. the torque-rate limit (`torque_rate` × Δt per tick, against the last command sent).
//!
//! The last stage holds whatever came before, the safe command too, so the command's rate is
//! bounded on every tick. The safe command itself is gravity with joint damping,
//! τ = g(q) − d q̇ (the gravity of the last finite state when q is not finite, no damping when
//! q̇ is not).

use nalgebra::DVector;
use rbd::Model;

use crate::robot::config::GuardConfig;
use crate::robot::events::GuardFlags;

/// The limits of the robot that the guards enforce, read once from the model.
#[derive(Clone, Debug)]
pub struct JointLimits {
    /// Lower position limits \[rad or m\] (−∞: none).
    pub lower: DVector<f64>,
    /// Upper position limits.
    pub upper: DVector<f64>,
    /// Velocity limits \[rad/s or m/s\] (∞: none).
    pub velocity: DVector<f64>,
    /// Effort limits \[Nm or N\] (∞: none).
    pub effort: DVector<f64>,
}

impl JointLimits {
    /// The limits of `model` (its URDF's).
    pub fn of(model: &Model) -> Self {
        Self {
            lower: model.lower_position_limits().clone(),
            upper: model.upper_position_limits().clone(),
            velocity: model.velocity_limits().clone(),
            effort: model.effort_limits().clone(),
        }
    }
}

/// The guards' state: the last command sent.
#[derive(Clone, Debug)]
pub struct Guards {
    cfg: GuardConfig,
    limits: JointLimits,
    last: DVector<f64>,
    has_last: bool,
}

impl Guards {
    /// Guards for a robot with `limits`.
    pub fn new(cfg: &GuardConfig, limits: JointLimits) -> Self {
        let n = limits.effort.len();
        Self { cfg: cfg.clone(), limits, last: DVector::zeros(n), has_last: false }
    }

    /// The limits enforced.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Forget the last command: the next one is not rate-limited (a take-over; call
    /// [`Guards::set_last`] with the torque the robot applies then to limit it too).
    pub fn reset(&mut self) {
        self.has_last = false;
    }

    /// Start the rate limit from `tau` (e.g. the torque the robot applies when the
    /// supervisor takes over).
    pub fn set_last(&mut self, tau: &DVector<f64>) {
        self.last.copy_from(tau);
        self.has_last = true;
    }

    /// The last command sent, if any.
    pub fn last(&self) -> Option<&DVector<f64>> {
        self.has_last.then_some(&self.last)
    }

    /// The safe command τ = g − d q̇ into `tau` (q̇ ignored when not finite).
    pub fn safe_command(&self, g: &DVector<f64>, qd: &DVector<f64>, tau: &mut DVector<f64>) {
        let d = self.cfg.hold_damping;
        let qd_ok = qd.len() == tau.len() && qd.iter().all(|v| v.is_finite());
        for i in 0..tau.len() {
            tau[i] = g[i] - if qd_ok { d * qd[i] } else { 0.0 };
        }
    }

    /// Braking before the position limits and above the velocity threshold, added to `tau`.
    pub fn brake(&self, q: &DVector<f64>, qd: &DVector<f64>, tau: &mut DVector<f64>, flags: &mut GuardFlags) {
        let c = &self.cfg;
        let l = &self.limits;
        for i in 0..tau.len() {
            let (to_lo, to_hi) = (q[i] - l.lower[i], l.upper[i] - q[i]);
            if to_hi < c.position_margin {
                tau[i] -=
                    c.position_stiffness * (c.position_margin - to_hi) + c.brake_damping * qd[i].max(0.0);
                flags.insert(GuardFlags::POSITION_LIMIT);
            }
            if to_lo < c.position_margin {
                tau[i] +=
                    c.position_stiffness * (c.position_margin - to_lo) - c.brake_damping * qd[i].min(0.0);
                flags.insert(GuardFlags::POSITION_LIMIT);
            }
            let v_on = c.velocity_fraction * l.velocity[i];
            let excess = qd[i].abs() - v_on;
            if excess > 0.0 {
                tau[i] -= c.brake_damping * excess * qd[i].signum();
                flags.insert(GuardFlags::VELOCITY_LIMIT);
            }
        }
    }

    /// The torque and torque-rate limits on `tau` for a tick of length `dt` \[s\]; remembers the
    /// result as the last command. A non-finite entry (never expected here) is replaced by the
    /// last command's.
    pub fn limit(&mut self, dt: f64, tau: &mut DVector<f64>, flags: &mut GuardFlags) {
        let c = &self.cfg;
        for i in 0..tau.len() {
            let max = c.torque_fraction * self.limits.effort[i];
            if !tau[i].is_finite() {
                tau[i] = if self.has_last { self.last[i] } else { 0.0 };
            }
            if tau[i].abs() > max {
                tau[i] = tau[i].clamp(-max, max);
                flags.insert(GuardFlags::TORQUE_LIMIT);
            }
            if self.has_last {
                let step = c.torque_rate * dt;
                let d = tau[i] - self.last[i];
                if d.abs() > step {
                    tau[i] = self.last[i] + d.clamp(-step, step);
                    flags.insert(GuardFlags::TORQUE_RATE);
                }
            }
        }
        self.set_last(tau);
    }
}
