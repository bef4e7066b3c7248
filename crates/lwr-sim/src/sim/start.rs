//! Start states and the start of a run: rest in gravity equilibrium, pressed into the pad,
//! and [`Simulator::start`] with the consistent start of a closed rigid contact.

use constraints::Surface;
use control::Controller;
use nalgebra::{DVector, Vector3};

use super::{Phase, Simulator};
use crate::error::{Result, SimError, finite_input};
use crate::plant::{ContactParams, Mode, PlantState};

/// Fixed-point steps of [`Simulator::start`]'s consistent start (rigid contact): a law
/// without force feedback converges in one step; with a proportional force gain k_P the error
/// shrinks by k_P per step (k_P = 0.5: 1e-10 relative in ≈ 40 steps of ≈ 20 µs).
const START_ITERATIONS: usize = 200;
/// Convergence of the start's held torque, relative to its largest entry.
const START_TOLERANCE: f64 = 1e-10;
/// Newton steps of [`Simulator::pressed_state`] (the constraint is nearly linear over the
/// millimetres of a pad's compression: 2–3 steps reach 1e-12 m).
const PRESS_ITERATIONS: usize = 20;
/// Largest |Φ(q0)| \[m\] for which [`Simulator::pressed_state`] presses the tool into the pad.
const PRESS_MAX_GAP: f64 = 1e-3;

impl<S: Surface> Simulator<S> {
    /// The state at rest at `q0` in static equilibrium under gravity: q̇ = θ̇ = 0 and, for
    /// flexible joints, θ = q0 + K⁻¹ g(q0) (the springs carry the gravity torque).
    pub fn equilibrium_state(&mut self, q0: &DVector<f64>) -> Result<PlantState> {
        self.check_len("q0", q0)?;
        finite_input("q0", q0)?;
        let mut s = PlantState::at_rest(q0);
        if self.plant.params.flexible {
            let g = rbd::generalized_gravity(&self.plant.model, &mut self.plant.ws.rbd, q0)?;
            for i in 0..q0.len() {
                s.theta[i] += g[i] / self.plant.params.k[i];
            }
        }
        Ok(s)
    }

    /// The state at rest at `q0` pressed into the compliant pad with the force `force` \[N\]:
    /// q moves along the surface normal until the pad carries `force` (Newton on
    /// Φ(q) = −δ, δ = (force / k)^(1/n), minimum-norm steps Δq = −J_Φᵀ (Φ + δ) / (J_Φ J_Φᵀ)),
    /// and for flexible joints θ = q + K⁻¹ (g(q) − τ^ext), τ^ext = J_pᵀ f the pad's force on
    /// the tool: the springs carry gravity and the contact, so a law that presses with `force`
    /// from its first tick starts in equilibrium. Returns [`Simulator::equilibrium_state`]
    /// unchanged without a compliant contact, for `force` ≤ 0, or when the tool does not start
    /// on the surface (|Φ(q0)| > 1 mm).
    pub fn pressed_state(&mut self, q0: &DVector<f64>, force: f64) -> Result<PlantState> {
        let mut s = self.equilibrium_state(q0)?;
        let ContactParams::Compliant(c) = self.plant.params.contact else { return Ok(s) };
        if !(force.is_finite() && force > 0.0) {
            return Ok(s);
        }
        let (n, flexible) = (self.plant.params.n, self.plant.params.flexible);
        let delta = (force / c.stiffness).powf(1.0 / c.exponent);
        for k in 0..PRESS_ITERATIONS {
            s.pack(flexible, &mut self.x);
            if !self.contact_at_x()? {
                return Ok(s);
            }
            let phi = self.plant.ws.out.phi;
            if k == 0 && phi.abs() > PRESS_MAX_GAP {
                return Ok(s);
            }
            let err = phi + delta;
            if err.abs() <= 1e-12 {
                break;
            }
            let j = &self.plant.ws.j_phi;
            let jj: f64 = (0..n).map(|i| j[(0, i)] * j[(0, i)]).sum();
            for i in 0..n {
                s.q[i] -= j[(0, i)] * err / jj;
            }
        }
        s.pack(flexible, &mut self.x);
        self.contact_at_x()?;
        if flexible {
            let g = self.plant.ws.rbd.gravity_torques();
            for i in 0..n {
                s.theta[i] = s.q[i] + (g[i] - self.plant.ws.tau_c[i]) / self.plant.params.k[i];
            }
        }
        Ok(s)
    }

    /// One pass and the contact at the state `self.x`: false when the surface reports no contact.
    fn contact_at_x(&mut self) -> Result<bool> {
        self.plant.compute_terms(&self.x)?;
        let tool = self.plant.contact.tool_frame();
        rbd::get_frame_jacobian(&self.plant.model, &mut self.plant.ws.rbd, tool)?;
        let p = rbd::get_frame_placement(&self.plant.model, &mut self.plant.ws.rbd, tool)?.translation;
        self.plant.contact_at_terms(&p)
    }

    /// Prepare a run from `initial`: reset the controller, the torque loop, the sensors and the
    /// counters; close the rigid contact when |Φ| ≤ tolerance (projecting an approaching
    /// velocity as an impact). Errors if the state penetrates a rigid surface, or the compliant
    /// pad deeper than its range (`contact.depth`). With the rigid
    /// contact closed, the held torque before the first tick is the controller's first command
    /// with the contact force measured under it (see `consistent_start`), so the first
    /// measurement is not the arm's weight under τ = 0.
    pub fn start(&mut self, controller: &mut dyn Controller, initial: &PlantState) -> Result<()> {
        let n = self.plant.params.n;
        if controller.nv() != n {
            return Err(SimError::DimensionMismatch {
                what: "controller nv",
                expected: n,
                got: controller.nv(),
            });
        }
        for (what, v) in [
            ("q", &initial.q),
            ("qd", &initial.qd),
            ("theta", &initial.theta),
            ("theta_dot", &initial.theta_dot),
        ] {
            self.check_len(what, v)?;
            finite_input(what, v)?;
        }
        controller.reset();
        initial.pack(self.plant.params.flexible, &mut self.x);
        self.torque_loop.reset();
        self.input.fill(0.0);
        self.tau_d.fill(0.0);
        self.tau_int.fill(0.0);
        self.ticks = 0;
        self.summary.clear();
        self.impacts.clear();
        // contact mode at the start
        self.mode = Mode::Free;
        if let ContactParams::Compliant(c) = self.plant.params.contact
            && let Some(phi) = self.plant.phi(&self.x)?
            && phi < -c.depth
        {
            return Err(SimError::PadPenetration { phi, depth: c.depth });
        }
        if let ContactParams::Rigid { tolerance, .. } = self.plant.params.contact
            && let Some(phi) = self.plant.phi(&self.x)?
        {
            if phi < -tolerance {
                return Err(SimError::InitialPenetration { phi, tolerance });
            }
            if phi <= tolerance {
                self.plant.impact(&mut self.x).map_err(|e| e.at_time(0.0))?;
                self.mode = Mode::Constrained;
            }
        }
        // sensors
        self.state.unpack(self.plant.params.flexible, &self.x);
        // a run that starts at rest pressed on the pad: the observer starts at that contact's
        // residual (τ^ext = J_pᵀ f in ws.tau_c; the pass is left in the workspace)
        let observer = self.sensor.observer().is_some();
        let pressed = observer
            && matches!(self.plant.params.contact, ContactParams::Compliant(_))
            && self.state.qd.iter().all(|v| *v == 0.0)
            && self.contact_at_x()?;
        if observer && !pressed {
            self.plant.compute_terms(&self.x)?;
        }
        let ws = &mut self.plant.ws;
        let steady = if pressed { Some(&ws.tau_c) } else { None };
        self.sensor.start(&self.plant.model, &mut ws.rbd, &self.state.qd, steady)?;
        self.terms_at_x = false;
        self.last_normal = Vector3::z();
        if self.mode == Mode::Constrained && !self.plant.params.flexible {
            self.consistent_start(controller).map_err(|e| e.at_time(0.0))?;
        }
        self.delay.reset();
        let tj = self.plant.joint_torque_at(&self.x, &self.input);
        self.tau_j_prev.copy_from(tj);
        self.phase = Phase::Ready;
        Ok(())
    }

    /// A start consistent with the first command, for a closed rigid contact (rigid joints): the
    /// held torque is the controller's command at t = 0 with the contact force measured under
    /// that same torque (a fixed point: a law's τ depends on the measured force through its
    /// force feedback), instead of a measurement under τ = 0 that sees the arm's weight on the
    /// surface. The controller is reset after every trial step, so no integrator keeps what the
    /// iteration saw; the F/T filter is reset once it is done.
    fn consistent_start(&mut self, controller: &mut dyn Controller) -> Result<()> {
        let n = self.plant.params.n;
        let mut converged = false;
        for k in 0..START_ITERATIONS {
            // a static equilibrium: the delayed measurement is the current one
            self.delay.reset();
            self.sense_stage()?;
            self.step_controller(controller)?;
            controller.reset();
            let mut change: f64 = 0.0;
            for i in 0..n {
                let v = self.limited(i, self.tau_cmd[i]);
                change = change.max((v - self.input[i]).abs());
                self.input[i] = v;
            }
            if k == 0 {
                // the fallback: the first command (measured under τ = 0)
                self.tau_d.copy_from(&self.input);
            }
            if change <= START_TOLERANCE * (1.0 + self.input.amax()) {
                converged = true;
                break;
            }
        }
        if converged {
            self.tau_d.copy_from(&self.input);
        } else {
            // force feedback with a loop gain ≥ 1 has no convergent fixed point: start from the
            // first command
            self.input.copy_from(&self.tau_d);
        }
        self.sensor.reset_filter();
        self.terms_at_x = false;
        Ok(())
    }
}
