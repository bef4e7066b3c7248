//! The simulator: a controller at the control rate with zero-order hold, the joint torque loop
//! at the torque-loop rate, the plant integrated by the semi-implicit Euler step or by RK4
//! (`rates.integrator`), rigid-contact events located inside the RK4 step, sensors and the
//! per-tick log.
//!
//! One control tick k (t_k = k / control_hz) runs four named stages (as MuJoCo's `mj_step`):
//! 1. `sense`: one fused rbd pass (`rbd::compute_all_terms`) at x(t_k) gives
//!    the tool pose and velocity, Φ and J_Φ, the contact force (pad force, or λ of the rigid
//!    contact with the held input), τ_J and the selected force measurement (F/T model, or the
//!    momentum observer from the same pass);
//! 2. `command`: controller → τ, clamped to the URDF effort (counted) → τ_d, held for the
//!    period; velocity-limit violations counted;
//! 3. `log`: the row of tick k;
//! 4. `integrate`: for each torque-loop tick, τ_m = torque loop(τ_d, x) (flexible joints; rigid:
//!    τ_J = τ_d), held; for each integrator step, the semi-implicit step (the first one reuses
//!    the sensing pass) or RK4 with touch-down / lift-off of the rigid contact located by
//!    regula falsi on Φ or λ along the step and an inelastic impact at touch-down.
//!
//! Everything is allocated in [`Simulator::new`] and [`Log::with_capacity`]; a tick allocates
//! nothing (impact events, which store their states, are the exception). The run is
//! deterministic: the same inputs and seed give a bit-identical [`Log`].

use constraints::{ContactConstraint, Surface};
use control::{ControlInput, Controller};
use nalgebra::{DVector, Vector3};
use rbd::Model;

use crate::config::{Integrator, PlantConfig, SensorConfig};
use crate::error::{MAX_LOG_VALUES, MAX_RUN_STEPS, Result, SimError, finite_input, num};
use crate::integrator::{OdeSystem, Rk4};
use crate::log::{ImpactEvent, Log};
use crate::observer::{self, MomentumObserver};
use crate::plant::{ContactParams, ContactSample, Energy, Mode, Plant, PlantParams, PlantState};
use crate::sensors::{ForceTorqueModel, MeasurementDelay};
use crate::torque_loop::TorqueLoop;

/// Most contact events handled inside one integration step.
const MAX_EVENTS_PER_STEP: usize = 8;
/// Iterations of the regula falsi that locates an event.
const ROOT_ITERATIONS: usize = 60;

/// A non-finite value met inside a step (rbd refuses it) is the simulation blowing up; a
/// singular contact found inside the step gets the step's time.
fn blew_up(e: SimError, t: f64, model: &Model, x: &DVector<f64>) -> SimError {
    const STATES: [&str; 4] = ["q", "qd", "theta", "theta_dot"];
    match e {
        // an rbd result overflowed from a finite but diverging state: name the state entry
        // that grew the most (the joint that blew up)
        SimError::Rbd(rbd::RbdError::Overflow { .. })
        | SimError::Constraint(constraints::ConstraintError::Rbd(rbd::RbdError::Overflow { .. })) => {
            let n = model.nv().max(1);
            let (k, value) = x.iter().copied().enumerate().fold((0, 0.0_f64), |(kb, vb), (k, v)| {
                if !(v.abs() <= vb.abs()) { (k, v) } else { (kb, vb) }
            });
            let joint = k % n;
            let joint_name = model.joint_names().nth(joint).unwrap_or("?").to_string();
            SimError::BlewUp { t, joint, joint_name, what: STATES[(k / n).min(3)], value }
        }
        SimError::Rbd(rbd::RbdError::NonFinite { what, index, value })
        | SimError::Constraint(constraints::ConstraintError::Rbd(rbd::RbdError::NonFinite {
            what,
            index,
            value,
        })) => {
            let joint_name = model.joint_names().nth(index).unwrap_or("?").to_string();
            SimError::BlewUp { t, joint: index, joint_name, what, value }
        }
        e => e.at_time(t),
    }
}

/// A run that failed: the log up to the failure and the error.
#[derive(Debug)]
pub struct PartialRun {
    /// The rows logged before the failure (the failing tick's row is included when the error
    /// came after its log stage, i.e. in the integration).
    pub log: Log,
    /// Why the run stopped.
    pub error: SimError,
}

/// Control ticks of a run of `duration` seconds with `cfg`'s rates and `n` joints, checked
/// against the documented bounds (see [`Simulator::ticks_for`]).
pub fn run_ticks(cfg: &PlantConfig, n: usize, duration: f64) -> Result<usize> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimError::BadDuration { duration });
    }
    let hz = f64::from(cfg.rates.control_hz);
    let exact = duration * hz;
    let ticks = exact.round();
    if ticks < 1.0 || (exact - ticks).abs() > 1e-9 * exact.max(1.0) {
        return Err(SimError::config(
            "duration",
            format!(
                "{} s is not a whole number of control periods ({} s at rates.control_hz = {})",
                num(duration),
                num(1.0 / hz),
                cfg.rates.control_hz
            ),
        ));
    }
    let steps = duration * f64::from(cfg.integrator_hz());
    if steps > MAX_RUN_STEPS {
        return Err(SimError::TooLarge {
            what: "integrator steps (duration × integrator rate)",
            value: steps,
            limit: MAX_RUN_STEPS,
            why: "shorten the duration or lower rates.integrator_hz".into(),
        });
    }
    let values = ticks * n.max(1) as f64;
    if values > MAX_LOG_VALUES {
        return Err(SimError::TooLarge {
            what: "logged joint values (duration × rates.control_hz × joints)",
            value: values,
            limit: MAX_LOG_VALUES,
            why: "shorten the duration or lower rates.control_hz".into(),
        });
    }
    Ok(ticks as usize)
}

/// The force measurement with its state.
#[derive(Clone, Debug)]
enum ForceSensor {
    True,
    ForceTorque(ForceTorqueModel),
    Observer(MomentumObserver, crate::config::ObserverMapping),
    None,
}

/// Which function the event locator finds the zero of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Event {
    /// Φ (touch-down, free dynamics).
    TouchDown,
    /// λ (lift-off, constrained dynamics).
    LiftOff,
}

/// The plant as an ODE for one step: input held, contact mode fixed.
struct Step<'a, S: Surface> {
    plant: &'a mut Plant<S>,
    tau: &'a DVector<f64>,
    tau_dist: &'a DVector<f64>,
    mode: Mode,
}

impl<S: Surface> OdeSystem for Step<'_, S> {
    fn derivative(&mut self, x: &DVector<f64>, xdot: &mut DVector<f64>) -> Result<()> {
        self.plant.derivative(x, self.tau, self.tau_dist, self.mode, xdot)
    }
}

/// The measurements of the sense stage at t_k.
#[derive(Clone, Copy, Debug, Default)]
struct Sensed {
    t: f64,
    /// Contact quantities (true force) at x(t_k) with the held input.
    out: ContactSample,
    /// Tool position and linear velocity (world).
    tool_p: Vector3<f64>,
    tool_v: Vector3<f64>,
    /// Φ (+∞ when the surface reports no contact possible).
    phi: f64,
    in_contact: bool,
    /// The pressing force fed to the controller, and the 3-D force on the surface.
    f_meas: Option<f64>,
    f_tool: Option<Vector3<f64>>,
}

/// The LWR simulator: a model with a tool frame in contact with a surface, a plant
/// configuration, and the loop that runs a [`Controller`] on it.
///
/// ```no_run
/// # use lwr_sim::{PlantConfig, Simulator, constraints, nalgebra, rbd};
/// # fn demo(ctrl: &mut dyn lwr_sim::Controller) -> lwr_sim::Result<()> {
/// let model = rbd::Model::from_urdf_file("models/lwr4plus.urdf")?;
/// let plane = constraints::Plane::from_point_normal(
///     nalgebra::Vector3::new(0.0, 0.0, 0.3), nalgebra::Vector3::z())?;
/// let mut sim = Simulator::new(model, "lwr_tool_tip", plane, PlantConfig::default())?;
/// let q0 = nalgebra::DVector::from_vec(vec![0.0, 0.5, 0.0, -1.5, 0.0, 1.0, 0.0]);
/// let log = sim.run(ctrl, &q0, 2.0)?;
/// log.write_csv_file("run.csv")?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct Simulator<S: Surface> {
    plant: Plant<S>,
    cfg: PlantConfig,
    torque_loop: TorqueLoop,
    sensor: ForceSensor,
    /// The measurement's delay to the controller.
    delay: MeasurementDelay,
    /// The resolved integration scheme, its step and steps per torque-loop tick.
    scheme: Integrator,
    h: f64,
    substeps: u32,
    rk4: Rk4,
    /// The workspace holds the sensing pass at x (reused by the first semi-implicit step).
    terms_at_x: bool,
    /// What the sense stage measured at t_k, read by command and log.
    sensed: Sensed,
    /// Counters of the command stage for the log row.
    saturated: bool,
    vel_exceeded: bool,
    // integration state and scratch
    x: DVector<f64>,
    x1: DVector<f64>,
    x_try: DVector<f64>,
    xdot: DVector<f64>,
    mode: Mode,
    // held input to the plant (rigid: τ_J; flexible: τ_m), command, disturbance
    input: DVector<f64>,
    tau_d: DVector<f64>,
    tau_cmd: DVector<f64>,
    tau_dist: DVector<f64>,
    // ∫τ_J dt over the current control period, and τ_J at the last step boundary
    tau_int: DVector<f64>,
    tau_j_prev: DVector<f64>,
    y: DVector<f64>,
    state: PlantState,
    last_normal: Vector3<f64>,
    started: bool,
    ticks: u64,
}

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
    /// A simulator of `model` with the contact point at frame `tool_frame` on `surface`.
    /// Validates `config` (errors name the key) and allocates every buffer.
    pub fn new(model: Model, tool_frame: &str, surface: S, config: PlantConfig) -> Result<Self> {
        let params = PlantParams::new(&model, &config)?;
        let contact = ContactConstraint::new(&model, tool_frame, surface)?;
        let torque_loop = TorqueLoop::new(&config, &params)?;
        let dt_ctrl = config.rates.control_period();
        let sensor = match &config.sensor {
            SensorConfig::True {} => ForceSensor::True,
            SensorConfig::None {} => ForceSensor::None,
            SensorConfig::ForceTorque(f) => ForceSensor::ForceTorque(ForceTorqueModel::new(f, dt_ctrl)?),
            SensorConfig::Observer(o) => {
                ForceSensor::Observer(MomentumObserver::new(params.n, o.gain, dt_ctrl)?, o.mapping)
            }
        };
        let n = params.n;
        let delay = MeasurementDelay::new(config.rates.delay_ticks(config.measurement_delay), n);
        let dim = params.state_dim();
        let z = || DVector::zeros(n);
        let zx = || DVector::zeros(dim);
        let state = PlantState::at_rest(&z());
        let plant = Plant::new(model, contact, params);
        let scheme = config.integrator();
        Ok(Self {
            plant,
            torque_loop,
            sensor,
            delay,
            scheme,
            h: config.integrator_dt(),
            substeps: config.steps_per_torque_tick(),
            cfg: config,
            rk4: Rk4::new(dim),
            terms_at_x: false,
            sensed: Sensed::default(),
            saturated: false,
            vel_exceeded: false,
            x: zx(),
            x1: zx(),
            x_try: zx(),
            xdot: zx(),
            mode: Mode::Free,
            input: z(),
            tau_d: z(),
            tau_cmd: z(),
            tau_dist: z(),
            tau_int: z(),
            tau_j_prev: z(),
            y: z(),
            state,
            last_normal: Vector3::z(),
            started: false,
            ticks: 0,
        })
    }

    // ---- accessors ----

    /// The robot model.
    pub fn model(&self) -> &Model {
        &self.plant.model
    }

    /// The contact constraint (tool frame and surface).
    pub fn contact(&self) -> &ContactConstraint<S> {
        &self.plant.contact
    }

    /// The configuration.
    pub fn config(&self) -> &PlantConfig {
        &self.cfg
    }

    /// The resolved plant parameters.
    pub fn params(&self) -> &PlantParams {
        &self.plant.params
    }

    /// The integration scheme in use (`rates.integrator` with `auto` resolved) and its step \[s\].
    pub fn integrator(&self) -> (Integrator, f64) {
        (self.scheme, self.h)
    }

    /// The torque loop (gains, held τ_m).
    pub fn torque_loop(&self) -> &TorqueLoop {
        &self.torque_loop
    }

    /// Time of the next control tick \[s\].
    pub fn time(&self) -> f64 {
        self.ticks as f64 / f64::from(self.cfg.rates.control_hz)
    }

    /// The plant state at [`Simulator::time`].
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// The rigid contact is closed.
    pub fn rigid_contact_active(&self) -> bool {
        self.mode == Mode::Constrained
    }

    /// Contact quantities of the last plant evaluation.
    pub fn contact_sample(&self) -> &ContactSample {
        &self.plant.ws.out
    }

    /// The momentum observer's residual r ≈ τ^ext, if the observer is the selected sensor.
    pub fn observer_residual(&self) -> Option<&DVector<f64>> {
        match &self.sensor {
            ForceSensor::Observer(o, _) => Some(o.residual()),
            _ => None,
        }
    }

    /// Energy of the plant at the current state.
    pub fn energy(&mut self) -> Result<Energy> {
        self.plant.energy(&self.x)
    }

    /// A constant external joint torque τ_dist added to the link side (a known disturbance,
    /// e.g. to test the observer). Zero by default; kept across runs.
    pub fn set_disturbance(&mut self, tau: &DVector<f64>) -> Result<()> {
        self.check_len("tau_dist", tau)?;
        finite_input("tau_dist", tau)?;
        self.tau_dist.copy_from(tau);
        Ok(())
    }

    fn check_len(&self, what: &'static str, v: &DVector<f64>) -> Result<()> {
        let n = self.plant.params.n;
        if v.len() != n {
            return Err(SimError::DimensionMismatch { what, expected: n, got: v.len() });
        }
        Ok(())
    }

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

    // ---- runs ----

    /// Run `controller` for `duration` seconds from rest at `q0` in gravity equilibrium
    /// ([`Simulator::equilibrium_state`]); one log row per control tick.
    pub fn run(&mut self, controller: &mut dyn Controller, q0: &DVector<f64>, duration: f64) -> Result<Log> {
        let s = self.equilibrium_state(q0)?;
        self.run_from(controller, &s, duration)
    }

    /// Run `controller` for `duration` seconds from `initial`.
    pub fn run_from(
        &mut self,
        controller: &mut dyn Controller,
        initial: &PlantState,
        duration: f64,
    ) -> Result<Log> {
        self.run_from_partial(controller, initial, duration).map_err(|p| p.error)
    }

    /// [`Simulator::run`] that keeps the log up to a failure: on an error during the run the
    /// [`PartialRun`] holds the rows logged before it (empty when the set-up failed).
    pub fn run_partial(
        &mut self,
        controller: &mut dyn Controller,
        q0: &DVector<f64>,
        duration: f64,
    ) -> std::result::Result<Log, Box<PartialRun>> {
        let s = match self.equilibrium_state(q0) {
            Ok(s) => s,
            Err(error) => return Err(Box::new(PartialRun { log: Log::with_capacity(0, 0), error })),
        };
        self.run_from_partial(controller, &s, duration)
    }

    /// The number of control ticks of a run of `duration` seconds: checks that it is a positive,
    /// finite, whole number of control periods and within [`MAX_RUN_STEPS`] integrator steps
    /// and [`MAX_LOG_VALUES`] logged joint values.
    pub fn ticks_for(&self, duration: f64) -> Result<usize> {
        run_ticks(&self.cfg, self.plant.params.n, duration)
    }

    /// [`Simulator::run_from`] keeping the log up to a failure (see [`Simulator::run_partial`]).
    pub fn run_from_partial(
        &mut self,
        controller: &mut dyn Controller,
        initial: &PlantState,
        duration: f64,
    ) -> std::result::Result<Log, Box<PartialRun>> {
        let fail = |error| Box::new(PartialRun { log: Log::with_capacity(0, 0), error });
        let ticks = self.ticks_for(duration).map_err(fail)?;
        let mut log = Log::with_capacity(self.plant.params.n, ticks);
        log.joint_names = self.plant.model.joint_names().map(str::to_string).collect();
        log.controller = controller.name().to_string();
        if let Err(error) = self.start(controller, initial) {
            return Err(Box::new(PartialRun { log, error }));
        }
        for _ in 0..ticks {
            if let Err(error) = self.tick(controller, &mut log) {
                self.finish(&mut log);
                return Err(Box::new(PartialRun { log, error }));
            }
        }
        self.finish(&mut log);
        Ok(log)
    }

    /// Copy the run counters into `log.summary`.
    pub fn finish(&self, log: &mut Log) {
        log.summary.motor_saturations.clear();
        log.summary.motor_saturations.extend_from_slice(self.torque_loop.saturations());
    }

    /// Prepare a run from `initial`: reset the controller, the torque loop, the sensors and the
    /// counters; close the rigid contact when |Φ| ≤ tolerance (projecting an approaching
    /// velocity as an impact). Errors if the state penetrates a rigid surface. With the rigid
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
        // contact mode at the start
        self.mode = Mode::Free;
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
        let pressed = matches!(self.sensor, ForceSensor::Observer(..))
            && matches!(self.plant.params.contact, ContactParams::Compliant(_))
            && self.state.qd.iter().all(|v| *v == 0.0)
            && self.contact_at_x()?;
        match &mut self.sensor {
            ForceSensor::ForceTorque(f) => f.reset(),
            ForceSensor::Observer(o, _) => {
                if !pressed {
                    self.plant.compute_terms(&self.x)?;
                }
                o.reset_from_pass(&self.plant.model, &mut self.plant.ws.rbd, &self.state.qd)?;
                if pressed {
                    o.assume_steady(&self.plant.ws.tau_c);
                }
            }
            ForceSensor::True | ForceSensor::None => {}
        }
        self.terms_at_x = false;
        self.last_normal = Vector3::z();
        if self.mode == Mode::Constrained && !self.plant.params.flexible {
            self.consistent_start(controller).map_err(|e| e.at_time(0.0))?;
        }
        self.delay.reset();
        let tj = self.plant.joint_torque_at(&self.x, &self.input);
        self.tau_j_prev.copy_from(tj);
        self.started = true;
        Ok(())
    }

    /// One control tick in four stages: `sense` (one fused rbd pass at the tick's state: tool
    /// kinematics, contact force, force measurement), `command` (controller and limits), `log`
    /// (a row into `log`), `integrate` (one control period of the selected scheme).
    pub fn tick(&mut self, controller: &mut dyn Controller, log: &mut Log) -> Result<()> {
        if !self.started {
            return Err(SimError::NotStarted);
        }
        let t = self.time();
        self.sense().map_err(|e| blew_up(e, t, &self.plant.model, &self.x))?;
        self.command(controller, log)?;
        self.log_row(controller, log);
        self.integrate(log)?;
        self.ticks += 1;
        self.state.unpack(self.plant.params.flexible, &self.x);
        Ok(())
    }

    /// Stage 1: everything measured at x(t_k), from one `rbd::compute_all_terms` at the tick's
    /// state: tool pose and velocity (`get_frame_motion`), Φ and J_Φ, the true contact force
    /// with the held input (pad force, or λ of the closed rigid contact), and the force fed to
    /// the controller (true, F/T model, or the momentum observer, whose M, C and g come from the
    /// same pass). Leaves the pass in the workspace for the first semi-implicit step.
    fn sense(&mut self) -> Result<()> {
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
        let mut f_tool = None;
        let f_meas = match &mut self.sensor {
            ForceSensor::True => {
                f_tool = Some(-out.force);
                Some(out.f_normal)
            }
            ForceSensor::None => None,
            ForceSensor::ForceTorque(ft) => {
                let y = ft.sample(&out.force, &placement.rotation);
                let w = placement.rotation * y;
                f_tool = Some(-w);
                Some(self.last_normal.dot(&w))
            }
            ForceSensor::Observer(obs, mapping) => {
                let model = &self.plant.model;
                let rbd_ws = &mut self.plant.ws.rbd;
                if self.ticks > 0 {
                    obs.update_from_pass(model, rbd_ws, &self.state.qd, &self.tau_int)?;
                }
                if valid {
                    Some(observer::constraint_force_from_pass(
                        *mapping,
                        model,
                        rbd_ws,
                        &self.plant.ws.j_phi,
                        obs.residual(),
                        &mut self.y,
                    )?)
                } else {
                    Some(0.0)
                }
            }
        };
        // what reaches the controller: the measurement of `delay` ticks ago
        let residual = match &self.sensor {
            ForceSensor::Observer(o, _) => Some(o.residual()),
            _ => None,
        };
        let (f_meas, f_tool) = self.delay.push(f_meas, f_tool, residual);
        self.tau_int.fill(0.0);
        self.terms_at_x = true;
        self.sensed =
            Sensed { t, out, tool_p: placement.translation, tool_v, phi, in_contact, f_meas, f_tool };
        Ok(())
    }

    /// Stage 2: the controller's τ from the sensed state, clamped to the URDF effort → τ_d
    /// (held for the period); torque clamps and joint-velocity violations counted in `log`.
    fn command(&mut self, controller: &mut dyn Controller, log: &mut Log) -> Result<()> {
        let n = self.plant.params.n;
        self.step_controller(controller)?;
        self.saturated = false;
        for i in 0..n {
            if self.tau_cmd[i].abs() > self.plant.params.effort[i] {
                self.saturated = true;
                log.summary.torque_saturations[i] += 1;
            }
            self.tau_d[i] = self.limited(i, self.tau_cmd[i]);
        }
        self.vel_exceeded = false;
        for i in 0..n {
            if self.state.qd[i].abs() > self.plant.params.velocity[i] {
                self.vel_exceeded = true;
                log.summary.velocity_violations[i] += 1;
            }
        }
        Ok(())
    }

    /// Joint `i`'s command as applied: clamped to the URDF effort when `limits.clamp_torque`.
    fn limited(&self, i: usize, v: f64) -> f64 {
        let lim = self.plant.params.effort[i];
        if self.cfg.limits.clamp_torque { v.clamp(-lim, lim) } else { v }
    }

    /// The controller's τ (`tau_cmd`) from the sensed state, checked for size and finiteness.
    fn step_controller(&mut self, controller: &mut dyn Controller) -> Result<()> {
        let n = self.plant.params.n;
        let t = self.sensed.t;
        let input = ControlInput {
            f_phi_ext: self.sensed.f_meas,
            f_tool_ext: self.sensed.f_tool,
            // the observer's residual r ≈ τ^ext (generalized torque of all external forces)
            tau_ext: match &self.sensor {
                ForceSensor::Observer(..) => Some(self.delay.residual()),
                _ => None,
            },
            ..ControlInput::new(t, &self.state.q, &self.state.qd)
        };
        controller.step(&input, &mut self.tau_cmd).map_err(|source| SimError::Control { t, source })?;
        if self.tau_cmd.len() != n {
            return Err(SimError::DimensionMismatch {
                what: "controller tau",
                expected: n,
                got: self.tau_cmd.len(),
            });
        }
        if let Some(i) = self.tau_cmd.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFiniteCommand {
                controller: controller.name().to_string(),
                t,
                joint: i,
                value: self.tau_cmd[i],
            });
        }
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
            self.sense()?;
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
        if let ForceSensor::ForceTorque(f) = &mut self.sensor {
            f.reset();
        }
        self.terms_at_x = false;
        Ok(())
    }

    /// Stage 3: the row of tick k (sensed values, command, controller diagnostics).
    fn log_row(&mut self, controller: &dyn Controller, log: &mut Log) {
        let s = self.sensed;
        let diag = controller.diagnostics();
        log.t.push(s.t);
        log.q.extend(self.state.q.iter());
        log.qd.extend(self.state.qd.iter());
        log.tau_d.extend(self.tau_d.iter());
        if self.plant.params.flexible {
            let tj = self.plant.joint_torque_at(&self.x, &self.input);
            log.tau_j.extend(tj.iter());
        } else {
            log.tau_j.extend(self.tau_d.iter());
        }
        log.f_true.push(s.out.f_normal);
        log.f_tangential.push(s.out.f_tangential.norm());
        log.f_meas.push(s.f_meas.unwrap_or(f64::NAN));
        log.f_des.push(diag.f_des);
        log.f_phi_ctrl.push(diag.f_phi_ctrl);
        let terms = diag.terms;
        log.f_phi_terms.push([terms.coupling, terms.external, terms.velocity, terms.pi]);
        log.activation.push(diag.activation);
        log.p_des.push([diag.p_des.x, diag.p_des.y, diag.p_des.z]);
        log.phi.push(s.phi);
        let (p, v) = (s.tool_p, s.tool_v);
        log.tool_p.push([p.x, p.y, p.z]);
        log.tool_v.push([v.x, v.y, v.z]);
        log.in_contact.push(s.in_contact);
        log.torque_saturated.push(self.saturated);
        log.velocity_exceeded.push(self.vel_exceeded);
    }

    /// Stage 4: one control period: torque-loop ticks (τ_m held), each with `substeps`
    /// integrator steps of the selected scheme, and ∫τ_J dt for the observer.
    fn integrate(&mut self, log: &mut Log) -> Result<()> {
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
                    _ => self.step(h, t_step, log),
                }
                .map_err(|e| blew_up(e, t_step, &self.plant.model, &self.x))?;
                t_step += h;
                log.summary.steps += 1;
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

    /// One semi-implicit step of `h` from x (the first of a tick reuses the sensing pass).
    fn semi_implicit(&mut self, h: f64, t: f64) -> Result<()> {
        let fresh = std::mem::replace(&mut self.terms_at_x, false);
        self.plant.semi_implicit_step(&self.x, &self.input, &self.tau_dist, h, fresh, &mut self.x1)?;
        std::mem::swap(&mut self.x, &mut self.x1);
        self.plant.check_finite(&self.x, t + h)
    }

    // ---- integration with contact events ----

    /// RK4 step of `h` from x in `mode`, into x_try (`into_try`) or x1.
    fn rk4(&mut self, h: f64, mode: Mode, into_try: bool) -> Result<()> {
        let mut sys = Step { plant: &mut self.plant, tau: &self.input, tau_dist: &self.tau_dist, mode };
        let out = if into_try { &mut self.x_try } else { &mut self.x1 };
        self.rk4.step(&mut sys, h, &self.x, out)
    }

    /// The event function at `x_try`: Φ (touch-down) or λ (lift-off).
    fn event_value(&mut self, event: Event) -> Result<f64> {
        match event {
            Event::TouchDown => Ok(self.plant.phi(&self.x_try)?.unwrap_or(f64::INFINITY)),
            Event::LiftOff => {
                self.plant.derivative(
                    &self.x_try,
                    &self.input,
                    &self.tau_dist,
                    Mode::Constrained,
                    &mut self.xdot,
                )?;
                let o = self.plant.ws.out;
                Ok(if o.valid { o.f_normal } else { -1.0 })
            }
        }
    }

    /// Regula falsi (Illinois) for the step length s ∈ (0, h] at which the event function
    /// changes sign, given g(0) = g0 ≥ 0 > g(h) = g1; leaves x_try = RK4(x, s).
    fn locate(&mut self, event: Event, h: f64, g0: f64, g1: f64) -> Result<f64> {
        let mode = if event == Event::TouchDown { Mode::Free } else { Mode::Constrained };
        let (mut a, mut ga, mut b, mut gb) = (0.0, g0, h, g1);
        let mut side = 0;
        let mut s = h;
        for _ in 0..ROOT_ITERATIONS {
            s = if ga.is_finite() && gb.is_finite() && ga != gb {
                (a * gb - b * ga) / (gb - ga)
            } else {
                0.5 * (a + b)
            };
            if !(s > a && s < b) {
                s = 0.5 * (a + b);
            }
            self.rk4(s, mode, true)?;
            let gs = self.event_value(event)?;
            if gs.abs() < 1e-12 || (b - a) < 1e-12 * h {
                return Ok(s);
            }
            if gs >= 0.0 {
                a = s;
                ga = gs;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            } else {
                b = s;
                gb = gs;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            }
        }
        // not converged to tolerance: x_try holds the last iterate
        Ok(s)
    }

    /// One integration step of length h from time `t` (rigid-contact events inside the step).
    fn step(&mut self, h: f64, t: f64, log: &mut Log) -> Result<()> {
        if !matches!(self.plant.params.contact, ContactParams::Rigid { .. }) {
            self.rk4(h, Mode::Free, false)?;
            std::mem::swap(&mut self.x, &mut self.x1);
            return self.plant.check_finite(&self.x, t + h);
        }
        let mut remaining = h;
        let mut t_now = t;
        for _ in 0..MAX_EVENTS_PER_STEP {
            if remaining <= 1e-15 * h {
                break;
            }
            match self.mode {
                Mode::Constrained => {
                    // λ with the held input at the start: open when it would pull
                    self.plant.derivative(
                        &self.x,
                        &self.input,
                        &self.tau_dist,
                        Mode::Constrained,
                        &mut self.xdot,
                    )?;
                    let o = self.plant.ws.out;
                    if !o.valid || o.f_normal < 0.0 {
                        self.mode = Mode::Free;
                        log.summary.liftoffs.push(t_now);
                        continue;
                    }
                    let lambda0 = o.f_normal;
                    self.rk4(remaining, Mode::Constrained, false)?;
                    self.plant.derivative(
                        &self.x1,
                        &self.input,
                        &self.tau_dist,
                        Mode::Constrained,
                        &mut self.xdot,
                    )?;
                    let o1 = self.plant.ws.out;
                    let lambda1 = if o1.valid { o1.f_normal } else { -1.0 };
                    if lambda1 >= 0.0 {
                        std::mem::swap(&mut self.x, &mut self.x1);
                        remaining = 0.0;
                        continue;
                    }
                    // lift-off inside the step
                    let s = self.locate(Event::LiftOff, remaining, lambda0, lambda1)?;
                    std::mem::swap(&mut self.x, &mut self.x_try);
                    self.mode = Mode::Free;
                    remaining -= s;
                    t_now += s;
                    log.summary.liftoffs.push(t_now);
                }
                Mode::Free => {
                    self.rk4(remaining, Mode::Free, false)?;
                    let phi1 = self.plant.phi(&self.x1)?;
                    let phi0 = self.plant.phi(&self.x)?;
                    let (Some(p1), p0) = (phi1, phi0.unwrap_or(f64::INFINITY)) else {
                        std::mem::swap(&mut self.x, &mut self.x1);
                        remaining = 0.0;
                        continue;
                    };
                    if p1 >= 0.0 || (p0 <= 0.0 && p1 >= p0) {
                        std::mem::swap(&mut self.x, &mut self.x1);
                        remaining = 0.0;
                        continue;
                    }
                    // touch-down inside the step (or at its start when already at the surface)
                    let s = if p0 > 0.0 {
                        let s = self.locate(Event::TouchDown, remaining, p0, p1)?;
                        std::mem::swap(&mut self.x, &mut self.x_try);
                        s
                    } else {
                        0.0
                    };
                    remaining -= s;
                    t_now += s;
                    self.impact_at(t_now, log)?;
                    self.mode = Mode::Constrained;
                }
            }
        }
        // events exhausted: finish the step in the current mode
        if remaining > 1e-15 * h {
            self.rk4(remaining, self.mode, false)?;
            std::mem::swap(&mut self.x, &mut self.x1);
        }
        self.plant.check_finite(&self.x, t + h)
    }

    /// Apply the inelastic impact at x and record it.
    fn impact_at(&mut self, t: f64, log: &mut Log) -> Result<()> {
        let l = self.plant.params.layout();
        let before: Vec<f64> = l.qd(&self.x).iter().copied().collect();
        if let Some((impulse, phi_dot)) = self.plant.impact(&mut self.x)?
            && impulse > 0.0
        {
            log.impacts.push(ImpactEvent {
                t,
                impulse,
                phi_dot_before: phi_dot,
                q: l.q(&self.x).iter().copied().collect(),
                qd_before: before,
                qd_after: l.qd(&self.x).iter().copied().collect(),
            });
        }
        Ok(())
    }
}
