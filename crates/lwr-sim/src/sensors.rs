//! Sensor models: the true contact force, an F/T sensor (bias, seeded Gaussian noise,
//! first-order low-pass), the momentum observer (in [`crate::observer`]) and the joint torque
//! sensor τ_J.
//!
//! - **Joint torque sensor.** The strain-gauge sensor after the gear (sheet §3, P16) measures
//!   τ_J = K(θ − q) + D(θ̇ − q̇); for rigid joints τ_J is the applied τ. It is sampled noise-free
//!   by the torque loop and logged at each control tick.
//! - **F/T sensor.** Force channels of a wrist sensor whose frame is the tool frame. With f the
//!   force of the surface on the tool (world) and R the tool rotation, each control tick draws
//!   f_s = Rᵀf + b + w, w ~ N(0, σ²I) (ChaCha8 seeded), and low-passes it,
//!   y_k = y_{k−1} + a (f_s − y_{k−1}), a = 1 − exp(−2π f_c Δt) (exact discretisation of a
//!   first-order lag sampled with hold). The pressing force is F̂_Φ = nᵀ R y_k. Moments are not
//!   modelled (the controllers use the normal force only).

use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::config::ForceTorqueSensor;
use crate::error::{Result, SimError};

/// The F/T sensor model's state.
#[derive(Clone, Debug)]
pub struct ForceTorqueModel {
    bias: Vector3<f64>,
    noise: Normal<f64>,
    seed: u64,
    rng: ChaCha8Rng,
    alpha: f64,
    y: Vector3<f64>,
    started: bool,
}

impl ForceTorqueModel {
    /// A sensor sampled every `dt` \[s\] with the parameters of `cfg`.
    pub fn new(cfg: &ForceTorqueSensor, dt: f64) -> Result<Self> {
        let noise = Normal::new(0.0, cfg.noise)
            .map_err(|e| SimError::config("sensor.noise", format!("value {}: {e}", cfg.noise)))?;
        Ok(Self {
            bias: Vector3::from(cfg.bias),
            noise,
            seed: cfg.seed,
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            alpha: 1.0 - (-2.0 * std::f64::consts::PI * cfg.cutoff * dt).exp(),
            y: Vector3::zeros(),
            started: false,
        })
    }

    /// Restart: the noise sequence from the seed, the filter from the next sample.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.y = Vector3::zeros();
        self.started = false;
    }

    /// Low-pass coefficient a = 1 − exp(−2π f_c Δt).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// One sample of the force `f_world` of the surface on the tool (world axes) with the tool
    /// rotation `r_tool`; returns the filtered sensor-frame force y. The filter starts at the
    /// first sample (no start-up transient).
    pub fn sample(&mut self, f_world: &Vector3<f64>, r_tool: &Matrix3<f64>) -> Vector3<f64> {
        // sensor-frame force with bias and noise
        let mut f_s = r_tool.transpose() * f_world + self.bias;
        for i in 0..3 {
            f_s[i] += self.noise.sample(&mut self.rng);
        }
        // first-order low-pass
        if self.started {
            self.y += (f_s - self.y) * self.alpha;
        } else {
            self.y = f_s;
            self.started = true;
        }
        self.y
    }
}
