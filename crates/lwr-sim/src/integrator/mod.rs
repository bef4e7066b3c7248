//! Integration of the plant, in one place: fixed-step classical Runge–Kutta (RK4) for
//! ẋ = f(x), allocation-free (this file); the semi-implicit step (`semi_implicit`); one step
//! with the rigid contact's events located inside it (`events`).
//!
//! RK4 is fourth order (global error O(h⁴), verified by `tests/integrator.rs`), explicit (one
//! forward-dynamics evaluation per stage, no Jacobian of the contact or friction laws), and its
//! stability region reaches |hλ| ≈ 2.8 on both the imaginary and the real axis, which covers
//! the lightly damped spring modes and the friction/damper poles of the flexible plant at the
//! default 6 kHz step. The inputs (τ_d, τ_m) are held constant over a step (zero-order hold), so
//! a step never straddles a torque-loop tick. Because [`Rk4::step`] maps x₀ to x(h) without
//! touching x₀, RK4 with a shorter h is also a continuous extension of the step, used to locate
//! touch-down and lift-off inside a step.
//!
//! RK4 is the reference scheme (`rates.integrator = "rk4"`) and the one used with the rigid
//! contact. The default for the compliant pad is the semi-implicit step of
//! the semi-implicit step (see [`crate::config::Integrator`]): first order, one fused rbd
//! pass per step, stable on the joint springs at one step per 3 kHz torque tick.

use nalgebra::DVector;

use crate::error::Result;

mod events;
pub(crate) mod semi_implicit;

/// A first-order ODE ẋ = f(x) with a fixed dimension.
pub trait OdeSystem {
    /// Write f(x) into `xdot` (same length as `x`).
    fn derivative(&mut self, x: &DVector<f64>, xdot: &mut DVector<f64>) -> Result<()>;
}

/// Stage buffers of the classical RK4 method (Butcher tableau 0, ½, ½, 1 / ⅙, ⅓, ⅓, ⅙).
#[derive(Clone, Debug)]
pub struct Rk4 {
    k1: DVector<f64>,
    k2: DVector<f64>,
    k3: DVector<f64>,
    k4: DVector<f64>,
    tmp: DVector<f64>,
}

impl Rk4 {
    /// Buffers for states of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        let z = || DVector::zeros(dim);
        Self { k1: z(), k2: z(), k3: z(), k4: z(), tmp: z() }
    }

    /// Dimension of the states.
    pub fn dim(&self) -> usize {
        self.k1.len()
    }

    /// One step of size `h` from `x0` into `x1` (x0 is not modified).
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        h: f64,
        x0: &DVector<f64>,
        x1: &mut DVector<f64>,
    ) -> Result<()> {
        let n = x0.len();
        // k1 = f(x0)
        sys.derivative(x0, &mut self.k1)?;
        // k2 = f(x0 + h/2 k1)
        for i in 0..n {
            self.tmp[i] = x0[i] + 0.5 * h * self.k1[i];
        }
        sys.derivative(&self.tmp, &mut self.k2)?;
        // k3 = f(x0 + h/2 k2)
        for i in 0..n {
            self.tmp[i] = x0[i] + 0.5 * h * self.k2[i];
        }
        sys.derivative(&self.tmp, &mut self.k3)?;
        // k4 = f(x0 + h k3)
        for i in 0..n {
            self.tmp[i] = x0[i] + h * self.k3[i];
        }
        sys.derivative(&self.tmp, &mut self.k4)?;
        // x1 = x0 + h/6 (k1 + 2 k2 + 2 k3 + k4)
        for i in 0..n {
            x1[i] = x0[i] + h / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
        Ok(())
    }
}
