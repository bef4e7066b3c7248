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
    prev_qd: DVector<f64>,
    prev_dt: f64,
    has_prev: bool,
}

impl Guards {
    /// Guards for a robot with `limits`.
    pub fn new(cfg: &GuardConfig, limits: JointLimits) -> Self {
        let n = limits.effort.len();
        Self {
            cfg: cfg.clone(),
            limits,
            last: DVector::zeros(n),
            has_last: false,
            prev_qd: DVector::zeros(n),
            prev_dt: 0.0,
            has_prev: false,
        }
    }

    /// The limits enforced.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Forget the last command: the next one is not rate-limited (a take-over; call
    /// [`Guards::set_last`] with the torque the robot applies then to limit it too).
    pub fn reset(&mut self) {
        self.has_last = false;
        self.has_prev = false;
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

    /// Braking before the position limits and above the velocity threshold, with the time the
    /// torque-rate limit needs to take the command's push away, t_r = |τ_i − g_i| / rate:
    /// - inside the zone of a limit, `position_margin` + (`brake_horizon` + t_r) × the speed
    ///   towards it, the command may push no further towards the limit than gravity does
    ///   (τ_i ≤ g_i), and a spring-damper wall acts, k (zone − distance) + d q̇, away from it;
    /// - above `velocity_fraction` of the velocity limit, now or t_r ahead at the acceleration
    ///   since the last call, the command may not accelerate the joint further, and the excess
    ///   is damped.
    ///
    /// `dt` is the time since the last call (0: the acceleration estimate is not updated).
    pub fn brake(
        &mut self,
        g: &DVector<f64>,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        dt: f64,
        tau: &mut DVector<f64>,
        flags: &mut GuardFlags,
    ) {
        let c = &self.cfg;
        let l = &self.limits;
        for i in 0..tau.len() {
            let t_removal = (tau[i] - g[i]).abs() / c.torque_rate;
            let (to_lo, to_hi) = (q[i] - l.lower[i], l.upper[i] - q[i]);
            let lead = c.brake_horizon + t_removal;
            let zone_hi = c.position_margin + lead * qd[i].max(0.0);
            let zone_lo = c.position_margin + lead * (-qd[i]).max(0.0);
            if to_hi < zone_hi {
                tau[i] = tau[i].min(g[i])
                    - c.position_stiffness * (zone_hi - to_hi)
                    - c.brake_damping * qd[i].max(0.0);
                flags.insert(GuardFlags::POSITION_LIMIT);
            }
            if to_lo < zone_lo {
                tau[i] = tau[i].max(g[i]) + c.position_stiffness * (zone_lo - to_lo)
                    - c.brake_damping * qd[i].min(0.0);
                flags.insert(GuardFlags::POSITION_LIMIT);
            }
            let accel = if self.has_prev { (qd[i] - self.prev_qd[i]) / self.prev_dt.max(1e-6) } else { 0.0 };
            let ahead = qd[i] + t_removal * accel;
            let excess = qd[i].abs().max(if ahead * qd[i] > 0.0 { ahead.abs() } else { 0.0 })
                - c.velocity_fraction * l.velocity[i];
            if excess > 0.0 {
                tau[i] = if qd[i] > 0.0 { tau[i].min(g[i]) } else { tau[i].max(g[i]) };
                tau[i] -= c.brake_damping * excess * qd[i].signum();
                flags.insert(GuardFlags::VELOCITY_LIMIT);
            }
        }
        if dt > 0.0 {
            self.prev_qd.copy_from(qd);
            self.prev_dt = dt;
            self.has_prev = true;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One joint of inertia 0.5 kg m² pushed towards its upper limit by a constant command,
    /// integrated at 1 kHz through the guards: it stops inside the limit and its speed stays
    /// under the velocity limit.
    #[test]
    fn a_joint_pushed_into_its_limit_is_braked_before_it() {
        let limits = JointLimits {
            lower: DVector::from_element(1, -1.0),
            upper: DVector::from_element(1, 1.0),
            velocity: DVector::from_element(1, 2.0),
            effort: DVector::from_element(1, 100.0),
        };
        for push in [2.0, 10.0, 30.0] {
            let mut g = Guards::new(&GuardConfig::default(), limits.clone());
            let (mut q, mut qd, inertia, dt) = (DVector::from_element(1, 0.0), DVector::zeros(1), 0.5, 1e-3);
            let zero = DVector::zeros(1);
            let (mut q_max, mut v_max, mut flags) = (f64::MIN, 0.0_f64, GuardFlags::default());
            g.set_last(&zero);
            for _ in 0..5000 {
                let mut tau = DVector::from_element(1, push);
                g.brake(&zero, &q, &qd, dt, &mut tau, &mut flags);
                g.limit(dt, &mut tau, &mut flags);
                qd[0] += tau[0] / inertia * dt;
                q[0] += qd[0] * dt;
                q_max = q_max.max(q[0]);
                v_max = v_max.max(qd[0].abs());
            }
            assert!(q_max < 1.0, "push {push} Nm: the joint reached {q_max} rad (limit 1)");
            assert!(v_max < 2.0, "push {push} Nm: {v_max} rad/s (limit 2)");
            assert!(flags.contains(GuardFlags::POSITION_LIMIT) && flags.contains(GuardFlags::VELOCITY_LIMIT));
            assert!(q[0] > 0.85, "push {push} Nm: held at {} rad, far from the limit", q[0]);
        }
    }
}
