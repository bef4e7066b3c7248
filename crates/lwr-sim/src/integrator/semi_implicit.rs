//! The semi-implicit (linearly implicit Euler) step of the plant: one fused rbd pass and one
//! tree Cholesky factor of M + diag(·) per step, stable on the joint springs at one step per
//! 3 kHz torque tick (the default scheme, see [`crate::config::Integrator`]).

use constraints::Surface;
use nalgebra::DVector;

use crate::error::Result;
use crate::plant::{ContactParams, Plant};

/// Whether the workspace already holds the fused pass and the contact at the step's start x.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassAtX {
    /// The sensing pass of the tick is at x: reuse it.
    Reuse,
    /// Compute the pass at x.
    Compute,
}

impl<S: Surface> Plant<S> {
    /// One linearly implicit (semi-implicit) Euler step of length `h` from x into `x1` with the
    /// input `tau` (rigid: τ_J; flexible: τ_m) and `tau_dist` held, in generalized velocities
    /// u = (q̇, θ̇), positions updated with the new velocities (q⁺ = q + h q̇⁺, θ⁺ = θ + h θ̇⁺).
    ///
    /// Implicit: the joint spring and damper τ_J = K(θ − q) + D(θ̇ − q̇) at the end of the step
    /// and the motor friction linearised at θ̇, τ_f(θ̇⁺) ≈ τ_f(θ̇) + τ_f'(θ̇) Δθ̇. Explicit (at
    /// the start of the step): M, C q̇ + g and the pad force. With e = h²K + hD,
    /// b = B + h τ_f', r = τ_J + hK(θ̇ − q̇) and the motor row
    /// (b + e) Δθ̇ = h(τ_m − τ_f − r) + e Δq̇ eliminated,
    /// (M + diag(e b/(b + e))) Δq̇ = h[r + τ_dist + τ^ext − C q̇ − g + e/(b + e)(τ_m − τ_f − r)],
    /// which keeps the tree sparsity of M (`rbd::cholesky::factor_shifted`). Rigid joints:
    /// M Δq̇ = h(τ + τ_dist + τ^ext − C q̇ − g).
    ///
    /// `pass`: whether the workspace already holds `Plant::compute_terms` and
    /// `Plant::contact_at_terms` at x (the sensing pass of the tick), so the step reuses them.
    pub(crate) fn semi_implicit_step(
        &mut self,
        x: &DVector<f64>,
        tau: &DVector<f64>,
        tau_dist: &DVector<f64>,
        h: f64,
        pass: PassAtX,
        x1: &mut DVector<f64>,
    ) -> Result<()> {
        let n = self.params.n;
        if pass == PassAtX::Compute {
            self.compute_terms(x)?;
            if !matches!(self.params.contact, ContactParams::None) {
                let tool = self.contact.tool_frame();
                rbd::get_frame_jacobian(&self.model, &mut self.ws.rbd, tool)?;
                let p = rbd::get_frame_placement(&self.model, &self.ws.rbd, tool)?.translation;
                self.contact_at_terms(&p)?;
            } else {
                self.ws.tau_c.fill(0.0);
            }
        }
        let p = &self.params;
        let l = p.layout();
        let nle = self.ws.rbd.nonlinear_effects();
        if p.flexible {
            let (q, qd, th, thd) = (l.q(x), l.qd(x), l.theta(x), l.theta_dot(x));
            for i in 0..n {
                let e = h * (h * p.k[i] + p.d[i]);
                let (tau_f, slope) = p.friction_and_slope(i, thd[i]);
                let b = p.b[i] + h * slope;
                let r = p.k[i] * (th[i] - q[i]) + p.d[i] * (thd[i] - qd[i]) + h * p.k[i] * (thd[i] - qd[i]);
                let motor = tau[i] - tau_f - r;
                self.ws.shift[i] = e * b / (b + e);
                self.ws.dv[i] = h * (r + tau_dist[i] + self.ws.tau_c[i] - nle[i] + e / (b + e) * motor);
                // keep h(τ_m − τ_f − r) and 1/(b + e) for the motor row
                self.ws.y[i] = h * motor;
                self.ws.inv_be[i] = 1.0 / (b + e);
            }
            rbd::cholesky::factor_shifted(&self.model, &mut self.ws.rbd, &self.ws.shift)?;
        } else {
            for i in 0..n {
                self.ws.dv[i] = h * (tau[i] + tau_dist[i] + self.ws.tau_c[i] - nle[i]);
            }
            rbd::cholesky::factor(&self.model, &mut self.ws.rbd)?;
        }
        rbd::cholesky::solve(&self.model, &self.ws.rbd, &mut self.ws.dv)?;
        // velocities, then positions with the new velocities
        x1.copy_from(x);
        let (q1, v1, th1, w1) = l.blocks_mut(x1);
        for i in 0..n {
            v1[i] += self.ws.dv[i];
            q1[i] += h * v1[i];
        }
        if p.flexible {
            for i in 0..n {
                // Δθ̇ = (h(τ_m − τ_f − r) + e Δq̇)/(b + e)
                let e = h * (h * p.k[i] + p.d[i]);
                w1[i] += (self.ws.y[i] + e * self.ws.dv[i]) * self.ws.inv_be[i];
                th1[i] += h * w1[i];
            }
        }
        Ok(())
    }
}
