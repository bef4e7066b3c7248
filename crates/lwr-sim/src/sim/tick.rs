//! The four stages of a control tick as public calls (the stepping API): [`Simulator::sense`],
//! [`Simulator::apply`], [`Simulator::record`], [`Simulator::integrate`], and
//! [`Simulator::tick`], which runs them with a [`Controller`].

use constraints::Surface;
use control::{ControlInput, Controller, Diagnostics};
use nalgebra::{DVector, Vector3};

use super::{Phase, Simulator, blew_up};
use crate::config::Integrator;
use crate::error::{Result, SimError};
use crate::log::{Log, Row};
use crate::plant::{ContactParams, ContactSample, Mode, PlantState};
use crate::sensors::SensingPass;

/// The measurements of the sense stage at t_k.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sensed {
    pub(crate) t: f64,
    /// Contact quantities (true force) at x(t_k) with the held input.
    pub(crate) out: ContactSample,
    /// Tool position and linear velocity (world).
    pub(crate) tool_p: Vector3<f64>,
    pub(crate) tool_v: Vector3<f64>,
    /// Φ (+∞ when the surface reports no contact possible).
    pub(crate) phi: f64,
    pub(crate) in_contact: bool,
    /// The pressing force fed to the controller, and the 3-D force on the surface.
    pub(crate) f_meas: Option<f64>,
    pub(crate) f_tool: Option<Vector3<f64>>,
}

impl<S: Surface> Simulator<S> {
    /// Stage 1 of a tick (MuJoCo's `mj_step1`): measure everything at x(t_k) — one fused rbd
    /// pass for the tool pose and velocity, Φ and J_Φ, the true contact force with the held
    /// input, τ_J and the selected force measurement (after its delay). Then read
    /// [`Simulator::input`], compute τ with any controller and pass it to
    /// [`Simulator::apply`]. Errors with [`SimError::OutOfOrder`] unless the simulator is
    /// started and the previous tick was integrated.
    pub fn sense(&mut self) -> Result<()> {
        self.expect(Phase::Ready, "sense")?;
        let t = self.time();
        self.sense_stage().map_err(|e| blew_up(e, t, &self.plant.model, &self.x))?;
        self.phase = Phase::Sensed;
        Ok(())
    }

    /// What a controller reads at the sensed tick: t_k, q, q̇ and the force measurement of the
    /// selected sensor (the pressing force `f_phi_ext`, the tool force `f_tool_ext` where the
    /// sensor gives it, the observer's residual as `tau_ext`), as [`Simulator::tick`] passes it
    /// to its controller. Valid after [`Simulator::sense`].
    pub fn input(&self) -> ControlInput<'_> {
        control_input(&self.sensed, &self.state, self.sensor.observer().map(|_| self.delay.residual()))
    }

    /// Stage 2: apply the joint torque command τ (n) for this control period: checked for size
    /// and finiteness (a non-finite entry is [`SimError::NonFiniteCommand`], nothing reaches the
    /// plant), clamped to the URDF effort when `limits.clamp_torque` (clamps counted) → τ_d,
    /// held until the next tick; joint-velocity violations counted. Valid after
    /// [`Simulator::sense`].
    pub fn apply(&mut self, tau: &DVector<f64>) -> Result<()> {
        self.expect(Phase::Sensed, "apply")?;
        check_command(self.plant.params.n, self.sensed.t, "external command", tau)?;
        self.tau_cmd.copy_from(tau);
        self.command_stage();
        self.phase = Phase::Applied;
        Ok(())
    }

    /// Stage 3 (optional): the row of this tick into `log` — the sensed values, the applied
    /// τ_d and the controller's `diagnostics` (pass `Diagnostics::default()` for a controller
    /// without them). Valid after [`Simulator::apply`], before [`Simulator::integrate`].
    pub fn record(&mut self, log: &mut Log, diagnostics: &Diagnostics) -> Result<()> {
        self.expect(Phase::Applied, "record")?;
        self.log_row(diagnostics, log);
        Ok(())
    }

    /// Stage 4 (MuJoCo's `mj_step2`): integrate one control period with τ_d held and advance
    /// to t_{k+1}. Valid after [`Simulator::apply`]. Counters and impacts accumulate in the
    /// simulator; [`Simulator::finish`] copies them into a log.
    pub fn integrate(&mut self) -> Result<()> {
        self.expect(Phase::Applied, "integrate")?;
        self.integrate_stage()?;
        self.ticks += 1;
        self.state.unpack(self.plant.params.flexible, &self.x);
        self.phase = Phase::Ready;
        Ok(())
    }

    /// One control tick with `controller`: [`Simulator::sense`], the controller's step on
    /// [`Simulator::input`], [`Simulator::apply`], [`Simulator::record`] into `log` with the
    /// controller's diagnostics, [`Simulator::integrate`].
    pub fn tick(&mut self, controller: &mut dyn Controller, log: &mut Log) -> Result<()> {
        self.sense()?;
        self.step_controller(controller)?;
        self.command_stage();
        self.phase = Phase::Applied;
        self.log_row(&controller.diagnostics(), log);
        self.integrate()
    }

    /// [`SimError::OutOfOrder`] unless the tick is at `phase`.
    fn expect(&self, phase: Phase, call: &'static str) -> Result<()> {
        if self.phase == Phase::Idle {
            return Err(SimError::NotStarted);
        }
        if self.phase != phase {
            return Err(SimError::OutOfOrder { call, expected: self.phase.expects() });
        }
        Ok(())
    }

    /// The sense stage: everything measured at x(t_k), from one `rbd::compute_all_terms` at the tick's
    /// state: tool pose and velocity (`get_frame_motion`), Φ and J_Φ, the true contact force
    /// with the held input (pad force, or λ of the closed rigid contact), and the force fed to
    /// the controller (true, F/T model, or the momentum observer, whose M, C and g come from the
    /// same pass). Leaves the pass in the workspace for the first semi-implicit step.
    pub(crate) fn sense_stage(&mut self) -> Result<()> {
        let flexible = self.plant.params.flexible;
        let t = self.time();
        self.state.unpack(flexible, &self.x);
        // the one fused pass, then the tool frame (placement and J; J̇q̇ only for the closed
        // rigid contact) and the contact
        self.plant.compute_terms(&self.x)?;
        let tool = self.plant.contact.tool_frame();
        let (model, rws) = (&self.plant.model, &mut self.plant.ws.rbd);
        let rigid = self.mode == Mode::Constrained;
        let (placement, jdot_qd) = if rigid {
            let fm = rbd::get_frame_motion(model, rws, tool)?;
            (fm.placement, fm.jdot_qd)
        } else {
            rbd::get_frame_jacobian(model, rws, tool)?;
            (rbd::get_frame_placement(model, rws, tool)?, nalgebra::Vector6::zeros())
        };
        let valid = self.plant.contact_at_terms(&placement.translation)?;
        let tool_v = self.plant.ws.p_dot;
        if valid && rigid {
            // rigid contact: λ with the held input (τ_J = the input for rigid joints)
            self.plant.rigid_lambda_at_terms(&jdot_qd, &tool_v, &self.input, &self.tau_dist)?;
        }
        let out = self.plant.ws.out;
        let phi = if valid { out.phi } else { f64::INFINITY };
        if valid {
            self.last_normal = out.normal;
        }
        let in_contact = match self.plant.params.contact {
            ContactParams::None => false,
            ContactParams::Rigid { .. } => self.mode == Mode::Constrained,
            ContactParams::Compliant(_) => out.f_normal > 0.0,
        };
        // measured force fed to the controller: the pressing force and, where the sensor gives
        // it, the 3-D force the tool exerts on the surface (−force of the surface on the tool)
        let ws = &mut self.plant.ws;
        let (f_meas, f_tool) = self.sensor.measure(SensingPass {
            model: &self.plant.model,
            rbd: &mut ws.rbd,
            contact: &out,
            valid,
            j_phi: &ws.j_phi,
            tool_rotation: &placement.rotation,
            normal: &self.last_normal,
            qd: &self.state.qd,
            tau_integral: &self.tau_int,
            first: self.ticks == 0,
            scratch: &mut self.y,
        })?;
        // what reaches the controller: the measurement of `delay` ticks ago
        let residual = self.sensor.observer().map(|o| o.residual());
        let (f_meas, f_tool) = self.delay.push(f_meas, f_tool, residual);
        self.tau_int.fill(0.0);
        self.terms_at_x = true;
        self.sensed =
            Sensed { t, out, tool_p: placement.translation, tool_v, phi, in_contact, f_meas, f_tool };
        Ok(())
    }

    /// The command stage: the command in `tau_cmd` clamped to the URDF effort → τ_d (held for
    /// the period); torque clamps and joint-velocity violations counted.
    fn command_stage(&mut self) {
        let n = self.plant.params.n;
        self.saturated = false;
        for i in 0..n {
            if self.tau_cmd[i].abs() > self.plant.params.effort[i] {
                self.saturated = true;
                self.summary.torque_saturations[i] += 1;
            }
            self.tau_d[i] = self.limited(i, self.tau_cmd[i]);
        }
        self.vel_exceeded = false;
        for i in 0..n {
            if self.state.qd[i].abs() > self.plant.params.velocity[i] {
                self.vel_exceeded = true;
                self.summary.velocity_violations[i] += 1;
            }
        }
    }

    /// Joint `i`'s command as applied: clamped to the URDF effort when `limits.clamp_torque`.
    pub(crate) fn limited(&self, i: usize, v: f64) -> f64 {
        let lim = self.plant.params.effort[i];
        if self.cfg.limits.clamp_torque { v.clamp(-lim, lim) } else { v }
    }

    /// The controller's τ (`tau_cmd`) from the sensed state, checked for size and finiteness.
    pub(crate) fn step_controller(&mut self, controller: &mut dyn Controller) -> Result<()> {
        let t = self.sensed.t;
        let input =
            control_input(&self.sensed, &self.state, self.sensor.observer().map(|_| self.delay.residual()));
        controller.step(&input, &mut self.tau_cmd).map_err(|source| SimError::Control { t, source })?;
        check_command(self.plant.params.n, t, controller.name(), &self.tau_cmd)
    }

    /// The record stage: the row of tick k (sensed values, command, controller diagnostics),
    /// filled as the log's column table says ([`crate::log_columns`]).
    fn log_row(&mut self, diag: &Diagnostics, log: &mut Log) {
        let s = self.sensed;
        let tau_j = if self.plant.params.flexible {
            self.plant.joint_torque_at(&self.x, &self.input)
        } else {
            &self.tau_d
        };
        log.push_row(&Row {
            t: s.t,
            q: &self.state.q,
            qd: &self.state.qd,
            tau_d: &self.tau_d,
            tau_j,
            contact: &s.out,
            f_meas: s.f_meas,
            diag,
            phi: s.phi,
            tool_p: s.tool_p,
            tool_v: s.tool_v,
            in_contact: s.in_contact,
            torque_saturated: self.saturated,
            velocity_exceeded: self.vel_exceeded,
        });
    }

    /// The integrate stage: one control period: torque-loop ticks (τ_m held), each with `substeps`
    /// integrator steps of the selected scheme, and ∫τ_J dt for the observer.
    fn integrate_stage(&mut self) -> Result<()> {
        let n = self.plant.params.n;
        let flexible = self.plant.params.flexible;
        let h = self.h;
        let mut t_step = self.sensed.t;
        if flexible {
            self.torque_loop.command(&self.tau_d);
        }
        for _ in 0..self.cfg.rates.torque_ticks_per_control() {
            if flexible {
                let tau_m = self.torque_loop.update(&self.plant.params, &self.tau_d, &self.x);
                self.input.copy_from(tau_m);
            } else {
                self.input.copy_from(&self.tau_d);
            }
            for _ in 0..self.substeps {
                match self.scheme {
                    Integrator::SemiImplicit => self.semi_implicit(h, t_step),
                    _ => self.step(h, t_step),
                }
                .map_err(|e| blew_up(e, t_step, &self.plant.model, &self.x))?;
                t_step += h;
                self.summary.steps += 1;
                // ∫τ_J dt for the observer: exact for a held τ, trapezoid for the springs
                if flexible {
                    let tj = self.plant.joint_torque_at(&self.x, &self.input);
                    for i in 0..n {
                        self.tau_int[i] += 0.5 * h * (tj[i] + self.tau_j_prev[i]);
                        self.tau_j_prev[i] = tj[i];
                    }
                } else {
                    for i in 0..n {
                        self.tau_int[i] += h * self.input[i];
                    }
                }
            }
        }
        Ok(())
    }
}

/// The controller's input at the sensed tick: t_k, q, q̇ and the delayed measurement (`residual`:
/// the observer's r ≈ τ^ext, the generalized torque of all external forces, when it is the sensor).
fn control_input<'a>(
    sensed: &Sensed,
    state: &'a PlantState,
    residual: Option<&'a DVector<f64>>,
) -> ControlInput<'a> {
    ControlInput {
        f_phi_ext: sensed.f_meas,
        f_tool_ext: sensed.f_tool,
        tau_ext: residual,
        ..ControlInput::new(sensed.t, &state.q, &state.qd)
    }
}

/// A command of `n` finite entries at time `t`, or the error naming `controller` and the joint.
fn check_command(n: usize, t: f64, controller: &str, tau: &DVector<f64>) -> Result<()> {
    if tau.len() != n {
        return Err(SimError::DimensionMismatch { what: "controller tau", expected: n, got: tau.len() });
    }
    if let Some(i) = tau.iter().position(|v| !v.is_finite()) {
        return Err(SimError::NonFiniteCommand {
            controller: controller.to_string(),
            t,
            joint: i,
            value: tau[i],
        });
    }
    Ok(())
}
