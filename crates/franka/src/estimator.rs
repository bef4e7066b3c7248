//! The contact force from the measured joint torque: the project's generalized-momentum
//! observer ([`control::observer`]) on τ_J, mapped to the constraint direction, as lwr-sim's
//! `observer` sensor does. The robot's own estimate (`O_F_ext_hat_K`) is not used: it is the
//! robot's model and filter, not the one the laws were tuned with (and `franka-sim` reports
//! none).

use std::sync::Arc;

use constraints::{ConstraintWorkspace, ContactConstraint, Surface};
use control::observer::{self, MomentumObserver, ObserverMapping};
use hfic_repro::scenario::TauJContent;
use nalgebra::{DVector, Vector3};
use rbd::Model;

use crate::error::Result;

/// Everything one tick estimates, read by the callback and the log.
#[derive(Clone, Debug, Default)]
pub struct Estimate {
    /// F̂_Φ, the pressing force along the constraint \[N\] (positive pressing).
    pub f_phi: f64,
    /// Φ at the tool point \[m\].
    pub phi: f64,
    /// Tool position (world) \[m\].
    pub tool_p: Vector3<f64>,
    /// Tool velocity (world) \[m/s\].
    pub tool_v: Vector3<f64>,
}

/// The observer, its model and surface, and every buffer of a tick (nothing allocates per
/// tick).
pub struct ForceEstimator {
    model: Arc<Model>,
    ws: rbd::Workspace,
    contact: ContactConstraint<Box<dyn Surface>>,
    cws: ConstraintWorkspace,
    observer: MomentumObserver,
    mapping: ObserverMapping,
    tau_j: TauJContent,
    /// The link-side torque held over the last period: τ_J (+ g(q) when τ_J excludes it).
    tau_prev: DVector<f64>,
    tau_integral: DVector<f64>,
    y: DVector<f64>,
    started: bool,
}

impl std::fmt::Debug for ForceEstimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ForceEstimator").field("mapping", &self.mapping).field("tau_j", &self.tau_j).finish()
    }
}

impl ForceEstimator {
    /// An estimator on `model` for the contact of `tool` with `surface`, observer gain `gain`
    /// \[1/s\] sampled every `dt` \[s\], τ_J as `tau_j` says.
    pub fn new(
        model: Arc<Model>,
        tool: &str,
        surface: Box<dyn Surface>,
        gain: f64,
        dt: f64,
        tau_j: TauJContent,
    ) -> Result<Self> {
        let n = model.nv();
        Ok(Self {
            ws: rbd::Workspace::new(&model),
            contact: ContactConstraint::new(&model, tool, surface)?,
            cws: ConstraintWorkspace::new(&model),
            observer: MomentumObserver::new(n, gain, dt)?,
            mapping: ObserverMapping::DynamicallyConsistent,
            tau_j,
            tau_prev: DVector::zeros(n),
            tau_integral: DVector::zeros(n),
            y: DVector::zeros(n),
            started: false,
            model,
        })
    }

    /// The observer's residual r ≈ τ^ext of the last update \[Nm\].
    pub fn residual(&self) -> &DVector<f64> {
        self.observer.residual()
    }

    /// One sample at (q, q̇) with the measured τ_J and `period` \[s\] of robot time since the
    /// last sample: the observer integrates the torque of the last sample held over the period
    /// (zero-order hold), then maps r to F̂_Φ. The first call starts the observer at rest from
    /// this state (r = 0: the run starts out of contact).
    pub fn update(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau_j: &[f64],
        period: f64,
    ) -> Result<Estimate> {
        let m = &*self.model;
        rbd::compute_all_terms(m, &mut self.ws, q, qd)?;
        self.contact.update_from_terms(m, &mut self.ws, &mut self.cws)?;
        if !self.started {
            self.observer.reset_from_pass(m, &mut self.ws, qd)?;
            self.started = true;
        } else {
            for i in 0..self.tau_integral.len() {
                self.tau_integral[i] = self.tau_prev[i] * period;
            }
            self.observer.update_from_pass(m, &mut self.ws, qd, &self.tau_integral)?;
        }
        let g = self.ws.gravity_torques();
        for i in 0..self.tau_prev.len() {
            self.tau_prev[i] = match self.tau_j {
                TauJContent::WithGravity => tau_j[i],
                TauJContent::WithoutGravity => tau_j[i] + g[i],
            };
        }
        let j_phi = self.cws.j_phi();
        let f_phi = observer::constraint_force_from_pass(
            self.mapping,
            m,
            &mut self.ws,
            j_phi,
            self.observer.residual(),
            &mut self.y,
        )?;
        Ok(Estimate {
            f_phi,
            phi: self.cws.phi()[0],
            tool_p: self.cws.tool_pose().translation,
            tool_v: *self.cws.tool_velocity(),
        })
    }

    /// g(q) of the last update \[Nm\] (what the robot compensates itself in torque mode).
    pub fn gravity(&self) -> &DVector<f64> {
        self.ws.gravity_torques()
    }
}
