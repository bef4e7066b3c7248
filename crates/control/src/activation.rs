//! Smooth activation between free-space impedance and a force law (end of Sec. III of
//! Iskandar et al., RA-L 2023, after Lee, Mansard, Park, "Intermediate desired value approach for
//! task transition of robots in kinematic control", IEEE T-RO 2012, reference \[34\]).
//!
//! An activation a ∈ [0, 1] moves at a bounded rate towards 1 while contact is detected and
//! towards 0 otherwise; the torque is τ = (1 − σ(a)) τ_imp + σ(a) τ_force with σ the C²
//! smoothstep, so τ is continuous through the transition and its per-tick change is bounded by
//! the change of the two laws plus 1.875 |τ_force − τ_imp| Δt / T.
//!
//! Both laws read one [`ContactTask`] per tick, and a law whose weight is zero is not
//! evaluated (the impedance at σ = 1, the force law at σ = 0); the force law is reset when its
//! weight leaves zero, so its force integrator starts at the contact, not during the approach.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::controller::{ControlInput, Controller, Diagnostics, ForceTerms};
use crate::error::{ControlError, Result};
use crate::impedance::{ImpedanceController, ImpedanceLaw};
use crate::law::{ContactLaw, TaskController};
use crate::reference::smoothstep;
use crate::task::ContactTask;
use crate::tuning::Tuning;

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

/// Impedance during approach, a force law once in contact, blended smoothly, on one task.
#[derive(Debug)]
pub struct Activated<L: ContactLaw> {
    task: ContactTask,
    imp: ImpedanceLaw,
    force: L,
    cfg: ActivationConfig,
    a: f64,
    in_contact: bool,
    last_t: Option<f64>,
    tau_imp: DVector<f64>,
    tau_force: DVector<f64>,
    diag: Diagnostics,
    name: String,
}

impl<L: ContactLaw> Activated<L> {
    /// Blend `imp` (approach) and `force` (in contact). Both must be built for the same robot
    /// and tool frame; the force law's task is kept and shared.
    pub fn new(imp: ImpedanceController, force: TaskController<L>, cfg: ActivationConfig) -> Result<Self> {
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
        if imp.task().contact.tool_frame() != force.task().contact.tool_frame() {
            return Err(ControlError::InvalidParameter {
                what: "activation",
                why: "the impedance and the force law act on different tool frames".into(),
            });
        }
        let n = force.nv();
        let name = format!("{} (activated)", force.name());
        let (_, imp) = imp.into_parts();
        let (task, force) = force.into_parts();
        Ok(Self {
            task,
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

    /// The shared task of the last tick.
    pub fn task(&self) -> &ContactTask {
        &self.task
    }
}

impl<L: ContactLaw> Controller for Activated<L> {
    fn nv(&self) -> usize {
        self.task.model.nv()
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

    fn tuning(&self) -> Option<Tuning> {
        Some(self.force.tuning())
    }

    /// Both laws take the new gains and force level (the approach impedance too).
    fn set_tuning(&mut self, tuning: &Tuning) -> Result<()> {
        tuning.validate()?;
        self.force.set_tuning(tuning);
        self.imp.set_tuning(tuning);
        Ok(())
    }

    fn step(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        self.step_activated(inp, tau).map_err(|e| e.at_state(inp.t, inp.q.as_slice()))
    }
}

impl<L: ContactLaw> Activated<L> {
    fn step_activated(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        self.task.update(inp)?;
        let phi = self.task.constraint().phi()[0];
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
        let a_before = self.a;
        self.a = if target > self.a { (self.a + step).min(1.0) } else { (self.a - step).max(0.0) };
        let s = smoothstep(self.a).x;
        // evaluate only the laws with a weight; the force law starts afresh when it enters
        if s < 1.0 {
            self.imp.compute(&mut self.task, inp, &mut self.tau_imp)?;
        }
        if s > 0.0 {
            if a_before == 0.0 {
                self.force.reset();
            }
            self.force.compute(&mut self.task, inp, &mut self.tau_force)?;
        }
        for k in 0..tau.len() {
            tau[k] = match (s > 0.0, s < 1.0) {
                (true, true) => (1.0 - s) * self.tau_imp[k] + s * self.tau_force[k],
                (true, false) => self.tau_force[k],
                _ => self.tau_imp[k],
            };
        }
        let (di, df) = (self.imp.diagnostics(), self.force.diagnostics());
        let (wi, wf) = (if s < 1.0 { 1.0 - s } else { 0.0 }, if s > 0.0 { s } else { 0.0 });
        let active = if s > 0.0 { df } else { di };
        self.diag = Diagnostics {
            f_des: active.f_des,
            f_phi_ctrl: wi * di.f_phi_ctrl + wf * df.f_phi_ctrl,
            terms: ForceTerms::blend(&ForceTerms::default(), &df.terms, wf),
            p_des: active.p_des,
            phi,
            activation: s,
            sigma_min: if s > 0.0 { df.sigma_min } else { 0.0 },
            robot: Default::default(),
        };
        Ok(())
    }
}
