//! Generalized-momentum observer of the external joint torque (sheet §6; De Luca et al., IROS
//! 2006 (P12)), discrete form as on a real LWR 4+ (P4):
//!
//! r(t) = K_O [p(t) − p(0) − ∫₀ᵗ (τ_J + Cᵀ(q, q̇) q̇ − g(q) + r) ds],   p = M(q) q̇.
//!
//! Since Ṁ = C + Cᵀ, ṗ = τ_J + Cᵀq̇ − g + τ^ext, hence ṙ = K_O(τ^ext − r): each r_i is a
//! first-order low-pass of τ^ext_i with time constant 1/k_i; no acceleration is needed. On the
//! elastic-joint robot τ_J is the torque-sensor signal, so motor friction (before the sensor)
//! does not enter r.
//!
//! Discrete update at the sample period Δt (the control period here), r implicit as in P4:
//! S_k = S_{k−1} + ∫τ_J + ½Δt (f_k + f_{k−1}) with f = Cᵀq̇ − g (the torque integral comes from
//! the plant, exact for a held τ), r_k = (I + K_O Δt)⁻¹ K_O (p_k − p_0 − S_k − R_{k−1}),
//! R_k = R_{k−1} + r_k Δt. For a constant τ^ext this is the backward-Euler filter
//! r_k = (r_{k−1} + K_OΔt τ^ext)/(1 + K_OΔt), i.e. r_k = τ^ext (1 − (1 + K_OΔt)^−k).
//!
//! The estimate in the constraint direction (c = 1) is either dynamically consistent,
//! F̂_Φ = Λ_Φ J_Φ M⁻¹ r (the structure of eq. 14: the normal force that produces the same Φ̈),
//! or least squares, F̂_Φ = (J_Φᵀ)⁺ r = J_Φ r / (J_Φ J_Φᵀ). With τ^ext = J_Φᵀ λ alone both give
//! λ; with tangential friction the first ignores the part of r that does not accelerate Φ. The
//! sign follows τ^ext = J_Φᵀ F_Φ for the outward J_Φ = nᵀJ_p (F_Φ > 0 pressing).

//!
//! The simulator (`lwr-sim`, which re-exports this module as `lwr_sim::observer`) feeds it the
//! exact torque integral of its plant; a robot adapter feeds the measured joint torque τ_J held
//! over the period (`∫τ_J dt ≈ τ_J Δt`).

use nalgebra::{DMatrix, DVector};
use rbd::Model;
use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};

/// How the observer's external joint torque r is mapped to F_Φ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverMapping {
    /// F̂_Φ = Λ_Φ J_Φ M⁻¹ r (dynamically consistent, the structure of eq. 14).
    DynamicallyConsistent,
    /// F̂_Φ = (J_Φᵀ)⁺ r = J_Φ r / (J_Φ J_Φᵀ) (least squares).
    PseudoInverse,
}

/// The momentum observer's state.
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    gain: DVector<f64>,
    dt: f64,
    p0: DVector<f64>,
    s: DVector<f64>,
    r_sum: DVector<f64>,
    r: DVector<f64>,
    f_prev: DVector<f64>,
    p: DVector<f64>,
    f: DVector<f64>,
    started: bool,
}

impl MomentumObserver {
    /// An observer for `n` joints with gain K_O = `gain`·I \[1/s\], sampled every `dt` \[s\].
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] when the gain or the period is not positive and finite.
    pub fn new(n: usize, gain: f64, dt: f64) -> Result<Self> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(ControlError::InvalidParameter {
                what: "observer gain",
                why: format!("value {gain} must be positive and finite"),
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ControlError::InvalidParameter {
                what: "observer sample period",
                why: format!("sample period {dt} s must be positive"),
            });
        }
        let z = || DVector::zeros(n);
        Ok(Self {
            gain: DVector::from_element(n, gain),
            dt,
            p0: z(),
            s: z(),
            r_sum: z(),
            r: z(),
            f_prev: z(),
            p: z(),
            f: z(),
            started: false,
        })
    }

    /// The residual r ≈ τ^ext (low-passed) of the last update \[Nm\].
    pub fn residual(&self) -> &DVector<f64> {
        &self.r
    }

    /// p = M q̇ and f = Cᵀq̇ − g from the `rbd::compute_all_terms` already in `ws` at (q, q̇):
    /// M and g are read, C is one more backward pass over the same data.
    fn model_terms_from_pass(
        &mut self,
        model: &Model,
        ws: &mut rbd::Workspace,
        qd: &DVector<f64>,
    ) -> Result<()> {
        let n = qd.len();
        // p = M q̇
        self.p.gemv(1.0, ws.mass_matrix(), qd, 0.0);
        // f = Cᵀ q̇ − g
        let c = rbd::compute_coriolis(model, ws)?;
        self.f.gemv_tr(1.0, c, qd, 0.0);
        let g = ws.gravity_torques();
        for i in 0..n {
            self.f[i] -= g[i];
        }
        Ok(())
    }

    /// Start at (q, q̇): p(0) = M q̇, sums and r zero. One fused rbd pass, then
    /// [`MomentumObserver::reset_from_pass`].
    pub fn reset(
        &mut self,
        model: &Model,
        ws: &mut rbd::Workspace,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<()> {
        rbd::compute_all_terms(model, ws, q, qd)?;
        self.reset_from_pass(model, ws, qd)
    }

    /// [`MomentumObserver::reset`] from the `rbd::compute_all_terms` already in `ws` at (q, q̇).
    pub fn reset_from_pass(
        &mut self,
        model: &Model,
        ws: &mut rbd::Workspace,
        qd: &DVector<f64>,
    ) -> Result<()> {
        self.model_terms_from_pass(model, ws, qd)?;
        self.start_sums();
        Ok(())
    }

    /// Start (after a reset at rest) as if the external torque `tau_ext` had acted for long:
    /// r = τ^ext from the first sample on, and it stays there while τ^ext does (the offsets of
    /// the discrete update chosen accordingly: R₀ = −τ^ext / K_O). A run that starts pressed
    /// on a surface then measures the force it starts with, not a lag from zero.
    pub fn assume_steady(&mut self, tau_ext: &DVector<f64>) {
        for i in 0..self.r.len() {
            self.r[i] = tau_ext[i];
            self.r_sum[i] = -tau_ext[i] / self.gain[i];
        }
    }

    fn start_sums(&mut self) {
        self.p0.copy_from(&self.p);
        self.f_prev.copy_from(&self.f);
        self.s.fill(0.0);
        self.r_sum.fill(0.0);
        self.r.fill(0.0);
        self.started = true;
    }

    /// [`MomentumObserver::update`] from the `rbd::compute_all_terms` already in `ws` at
    /// (q, q̇) (the simulator's sensing pass): no tree pass besides the Coriolis matrix.
    pub fn update_from_pass(
        &mut self,
        model: &Model,
        ws: &mut rbd::Workspace,
        qd: &DVector<f64>,
        tau_integral: &DVector<f64>,
    ) -> Result<&DVector<f64>> {
        if !self.started {
            self.reset_from_pass(model, ws, qd)?;
            return Ok(&self.r);
        }
        self.model_terms_from_pass(model, ws, qd)?;
        self.advance(tau_integral);
        Ok(&self.r)
    }

    fn advance(&mut self, tau_integral: &DVector<f64>) {
        for i in 0..self.r.len() {
            // S_k = S_{k−1} + ∫τ + ½Δt (f_k + f_{k−1})
            self.s[i] += tau_integral[i] + 0.5 * self.dt * (self.f[i] + self.f_prev[i]);
            // r_k = K/(1 + KΔt) (p − p0 − S − R_{k−1}),  R_k = R_{k−1} + r_k Δt
            let k = self.gain[i];
            self.r[i] = k / (1.0 + k * self.dt) * (self.p[i] - self.p0[i] - self.s[i] - self.r_sum[i]);
            self.r_sum[i] += self.r[i] * self.dt;
            self.f_prev[i] = self.f[i];
        }
    }

    /// One sample at (q, q̇) with `tau_integral` = ∫τ_J dt over the last period; returns r.
    /// One fused rbd pass, then [`MomentumObserver::update_from_pass`].
    pub fn update(
        &mut self,
        model: &Model,
        ws: &mut rbd::Workspace,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau_integral: &DVector<f64>,
    ) -> Result<&DVector<f64>> {
        rbd::compute_all_terms(model, ws, q, qd)?;
        self.update_from_pass(model, ws, qd, tau_integral)
    }
}

/// Map an external joint torque `r` to the constraint direction (c = 1), F̂_Φ (positive
/// pressing), with J_Φ at `q`. The dynamically consistent mapping computes M(q) and its factor
/// in `rbd_ws`; `y` is scratch of length n.
pub fn constraint_force(
    mapping: ObserverMapping,
    model: &Model,
    rbd_ws: &mut rbd::Workspace,
    q: &DVector<f64>,
    j_phi: &DMatrix<f64>,
    r: &DVector<f64>,
    y: &mut DVector<f64>,
) -> Result<f64> {
    if mapping == ObserverMapping::DynamicallyConsistent {
        rbd::crba(model, rbd_ws, q)?;
    }
    constraint_force_from_pass(mapping, model, rbd_ws, j_phi, r, y)
}

/// [`constraint_force`] with M(q) already in `rbd_ws` (`rbd::crba` or
/// `rbd::compute_all_terms`); the dynamically consistent mapping factors it in place.
pub fn constraint_force_from_pass(
    mapping: ObserverMapping,
    model: &Model,
    rbd_ws: &mut rbd::Workspace,
    j_phi: &DMatrix<f64>,
    r: &DVector<f64>,
    y: &mut DVector<f64>,
) -> Result<f64> {
    let n = r.len();
    match mapping {
        ObserverMapping::PseudoInverse => {
            // (J_Φᵀ)⁺ r = J_Φ r / (J_Φ J_Φᵀ)
            let (mut jr, mut jj) = (0.0, 0.0);
            for k in 0..n {
                jr += j_phi[(0, k)] * r[k];
                jj += j_phi[(0, k)] * j_phi[(0, k)];
            }
            Ok(if jj > 0.0 { jr / jj } else { 0.0 })
        }
        ObserverMapping::DynamicallyConsistent => {
            // Λ_Φ J_Φ M⁻¹ r = (yᵀ r) / (J_Φ y), y = M⁻¹J_Φᵀ
            rbd::cholesky::factor(model, rbd_ws)?;
            // y = J_Φᵀ, then solve M y = J_Φᵀ in place
            for k in 0..n {
                y[k] = j_phi[(0, k)];
            }
            rbd::cholesky::solve(model, rbd_ws, y)?;
            let mut inv_lambda = 0.0;
            for k in 0..n {
                inv_lambda += j_phi[(0, k)] * y[k];
            }
            let yr: f64 = (0..n).map(|k| y[k] * r[k]).sum();
            Ok(if inv_lambda > 0.0 { yr / inv_lambda } else { 0.0 })
        }
    }
}
