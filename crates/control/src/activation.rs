//! Smooth activation between free-space impedance and a force law (end of Sec. III of
//! Iskandar et al., RA-L 2023, after Lee, Mansard, Park, "Intermediate desired value approach for
//! task transition of robots in kinematic control", IEEE T-RO 2012, reference \[34\]).
//!
//! An activation a ∈ [0, 1] moves at a bounded rate towards 1 while contact is detected and
//! towards 0 otherwise; the torque is τ = (1 − σ(a)) τ_imp + σ(a) τ_force with σ the C²
//! smoothstep, so τ is continuous through the transition and its per-tick change is bounded by
//! the change of the two laws plus 1.875 |τ_force − τ_imp| Δt / T.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::controller::{ControlInput, Controller, Diagnostics};
use crate::error::{ControlError, Result};
use crate::impedance::ImpedanceController;
use crate::reference::smoothstep;

/// When the force law takes over, and how fast.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivationConfig {
    /// Contact is detected when the measured force exceeds this \[N\] …
    pub f_on: f64,
    /// … or the tool is within this distance of the surface, Φ ≤ φ_on \[m\].
    pub phi_on: f64,
    /// Contact is considered lost below this measured force \[N\] and beyond φ_off \[m\].
    pub f_off: f64,
    /// See `f_off` \[m\].
    pub phi_off: f64,
    /// Duration of a full 0 → 1 transition \[s\].
    pub duration: f64,
}

impl Default for ActivationConfig {
    fn default() -> Self {
        Self { f_on: 1.0, phi_on: 0.0005, f_off: 0.2, phi_off: 0.003, duration: 0.2 }
    }
}

/// Impedance during approach, a force law once in contact, blended smoothly.
#[derive(Debug)]
pub struct Activated<F: Controller> {
    imp: ImpedanceController,
    force: F,
    cfg: ActivationConfig,
    a: f64,
    in_contact: bool,
    last_t: Option<f64>,
    tau_imp: DVector<f64>,
    tau_force: DVector<f64>,
    diag: Diagnostics,
    name: String,
}

impl<F: Controller> Activated<F> {
    /// Blend `imp` (approach) and `force` (in contact).
    pub fn new(imp: ImpedanceController, force: F, cfg: ActivationConfig) -> Result<Self> {
        if !(cfg.duration > 0.0 && cfg.duration.is_finite()) {
            return Err(ControlError::InvalidParameter {
                what: "activation duration",
                why: format!("{} must be positive", cfg.duration),
            });
        }
        if imp.nv() != force.nv() {
            return Err(ControlError::DimensionMismatch {
                what: "controllers' nv",
                expected: imp.nv(),
                got: force.nv(),
            });
        }
        let n = force.nv();
        let name = format!("{} (activated)", force.name());
        Ok(Self {
            imp,
            force,
            cfg,
            a: 0.0,
            in_contact: false,
            last_t: None,
            tau_imp: DVector::zeros(n),
            tau_force: DVector::zeros(n),
            diag: Diagnostics::default(),
            name,
        })
    }

    /// The current activation a (before the smoothstep).
    pub fn activation(&self) -> f64 {
        self.a
    }
}

impl<F: Controller> Controller for Activated<F> {
    fn nv(&self) -> usize {
        self.force.nv()
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self) {
        self.a = 0.0;
        self.in_contact = false;
        self.last_t = None;
        self.force.reset();
        self.imp.reset();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn step(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        self.imp.step(inp, &mut self.tau_imp)?;
        let phi = self.imp.diagnostics().phi;
        // contact detection with hysteresis
        let f = inp.f_phi_ext.unwrap_or(0.0);
        if !self.in_contact && (f > self.cfg.f_on || phi <= self.cfg.phi_on) {
            self.in_contact = true;
        } else if self.in_contact && f < self.cfg.f_off && phi > self.cfg.phi_off {
            self.in_contact = false;
        }
        // rate-limited activation
        let dt = self.last_t.map_or(0.0, |t0| (inp.t - t0).max(0.0));
        self.last_t = Some(inp.t);
        let target = if self.in_contact { 1.0 } else { 0.0 };
        let step = dt / self.cfg.duration;
        self.a = if target > self.a { (self.a + step).min(1.0) } else { (self.a - step).max(0.0) };
        let s = smoothstep(self.a).x;
        // the force law only matters once active; in free space its errors are not fatal
        let force_ok = match self.force.step(inp, &mut self.tau_force) {
            Ok(()) => true,
            Err(e) if s > 0.0 => return Err(e),
            Err(_) => false,
        };
        for k in 0..tau.len() {
            tau[k] =
                if force_ok { (1.0 - s) * self.tau_imp[k] + s * self.tau_force[k] } else { self.tau_imp[k] };
        }
        let di = self.imp.diagnostics();
        let df = if force_ok { self.force.diagnostics() } else { di };
        self.diag = Diagnostics {
            f_des: df.f_des,
            f_phi_ctrl: (1.0 - s) * di.f_phi_ctrl + s * df.f_phi_ctrl,
            p_des: df.p_des,
            phi,
            activation: s,
            sigma_min: df.sigma_min,
        };
        Ok(())
    }
}
