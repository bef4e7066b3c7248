//! The DLR-type joint torque controller (sheet §3; Albu-Schäffer, Ott, Hirzinger, IJRR 2007
//! (P11); Ott et al., T-RO 2008 (P10)), sampled at the torque-loop rate with zero-order hold:
//!
//! τ_m = u + K_T (u − τ_J) − K_S τ̇_J + τ̂_f(θ̇),   u = τ_d (the 1 kHz command, held).
//!
//! With the link held, B θ̈ + τ_J = τ_m − τ_f becomes B/(1 + K_T) θ̈ + τ_J = u + (τ̂_f − τ_f)/(1 + K_T)
//! − K_S/(1 + K_T) τ̇_J: the motor inertia and any uncompensated friction are scaled by
//! 1/(1 + K_T), and K_S damps the torque loop. τ_J is the torque-sensor signal
//! K(θ − q) + D(θ̇ − q̇); τ̇_J is taken as K(θ̇ − q̇) from the motor and link velocities (no
//! numerical differentiation). An optional motor torque limit clamps τ_m (counted).
//!
//! With `command_rate_feedforward` the derivative term acts on the torque error,
//! K_S (u̇ − τ̇_J), u̇ = (u_k − u_{k−1}) / Δt_control held over the control period (zero at the
//! first command).

use nalgebra::DVector;

use crate::config::PlantConfig;
use crate::error::Result;
use crate::plant::PlantParams;

/// Resolved gains and the held output of the torque loop.
#[derive(Clone, Debug)]
pub struct TorqueLoop {
    enabled: bool,
    k_t: DVector<f64>,
    k_s: DVector<f64>,
    friction_compensation: bool,
    motor_limit: DVector<f64>,
    tau_m: DVector<f64>,
    saturations: Vec<u64>,
    feedforward: bool,
    dt_control: f64,
    u_prev: DVector<f64>,
    u_dot: DVector<f64>,
    commanded: bool,
}

impl TorqueLoop {
    /// Gains for the plant `params` from `cfg.torque_loop` and `cfg.limits.motor_torque`; K_S
    /// defaults to 2ζ√(B(1 + K_T)/K) per joint.
    pub fn new(cfg: &PlantConfig, params: &PlantParams) -> Result<Self> {
        let n = params.n;
        let t = &cfg.torque_loop;
        // gains are resolved only for flexible joints (rigid joints have no torque loop)
        let (k_t, k_s, motor_limit) = if params.flexible {
            let k_t = t.k_t.resolve(n, "torque_loop.k_t")?;
            let k_s = match &t.k_s {
                Some(ks) => ks.resolve(n, "torque_loop.k_s")?,
                None => DVector::from_fn(n, |i, _| {
                    2.0 * t.damping_ratio * (params.b[i] * (1.0 + k_t[i]) / params.k[i]).sqrt()
                }),
            };
            let motor_limit = match &cfg.limits.motor_torque {
                Some(m) => m.resolve(n, "limits.motor_torque")?,
                None => DVector::from_element(n, f64::INFINITY),
            };
            (k_t, k_s, motor_limit)
        } else {
            (DVector::zeros(n), DVector::zeros(n), DVector::from_element(n, f64::INFINITY))
        };
        Ok(Self {
            enabled: t.enabled,
            k_t,
            k_s,
            friction_compensation: t.friction_compensation && params.friction,
            motor_limit,
            tau_m: DVector::zeros(n),
            saturations: vec![0; n],
            feedforward: t.command_rate_feedforward,
            dt_control: cfg.rates.control_period(),
            u_prev: DVector::zeros(n),
            u_dot: DVector::zeros(n),
            commanded: false,
        })
    }

    /// Torque feedback gains K_T.
    pub fn k_t(&self) -> &DVector<f64> {
        &self.k_t
    }

    /// Torque-derivative gains K_S \[s\].
    pub fn k_s(&self) -> &DVector<f64> {
        &self.k_s
    }

    /// The held motor torque τ_m of the last tick.
    pub fn tau_m(&self) -> &DVector<f64> {
        &self.tau_m
    }

    /// Ticks at which τ_m was clamped, per joint.
    pub fn saturations(&self) -> &[u64] {
        &self.saturations
    }

    /// Clear the held torque, the command history and the counters.
    pub fn reset(&mut self) {
        self.tau_m.fill(0.0);
        self.saturations.iter_mut().for_each(|c| *c = 0);
        self.u_dot.fill(0.0);
        self.commanded = false;
    }

    /// A new control command `u` (once per control tick): its rate u̇ for the feedforward.
    pub fn command(&mut self, u: &DVector<f64>) {
        if self.commanded {
            for i in 0..u.len() {
                self.u_dot[i] = (u[i] - self.u_prev[i]) / self.dt_control;
            }
        }
        self.u_prev.copy_from(u);
        self.commanded = true;
    }

    /// One tick: τ_m from the command `u` = τ_d and the flexible state x = [q; q̇; θ; θ̇]; the
    /// result is held until the next tick.
    pub fn update(&mut self, params: &PlantParams, u: &DVector<f64>, x: &DVector<f64>) -> &DVector<f64> {
        let n = params.n;
        let l = params.layout();
        let (qv, qdv, thv, thdv) = (l.q(x), l.qd(x), l.theta(x), l.theta_dot(x));
        for i in 0..n {
            let (q, qd, th, thd) = (qv[i], qdv[i], thv[i], thdv[i]);
            let mut tau_m = if self.enabled {
                // sensor signals: τ_J and τ̇_J ≈ K(θ̇ − q̇)
                let tau_j = params.k[i] * (th - q) + params.d[i] * (thd - qd);
                let tau_j_dot = params.k[i] * (thd - qd);
                // τ_m = u + K_T (u − τ_J) + K_S (u̇ − τ̇_J) (+ τ̂_f), u̇ = 0 without feedforward
                let u_dot = if self.feedforward { self.u_dot[i] } else { 0.0 };
                let mut v = u[i] + self.k_t[i] * (u[i] - tau_j) + self.k_s[i] * (u_dot - tau_j_dot);
                if self.friction_compensation {
                    v += params.friction_torque(i, thd);
                }
                v
            } else {
                u[i]
            };
            // motor torque limit
            let lim = self.motor_limit[i];
            if tau_m.abs() > lim {
                tau_m = tau_m.clamp(-lim, lim);
                self.saturations[i] += 1;
            }
            self.tau_m[i] = tau_m;
        }
        &self.tau_m
    }
}
