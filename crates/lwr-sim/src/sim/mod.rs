//! The simulator: a controller at the control rate with zero-order hold, the joint torque loop
//! at the torque-loop rate, the plant integrated by the semi-implicit Euler step or by RK4
//! (`rates.integrator`), rigid-contact events located inside the RK4 step, sensors and the
//! per-tick log.
//!
//! One control tick k (t_k = k / control_hz) runs four named stages, each a public call so that
//! a controller outside this crate (Python, C, a robot adapter) can drive the simulator the way
//! MuJoCo's `mj_step1` / `mj_step2` let any controller drive MuJoCo ([`Simulator::tick`] runs
//! them in order with a [`Controller`], bit-identically):
//! 1. [`Simulator::sense`]: one fused rbd pass (`rbd::compute_all_terms`) at x(t_k) gives
//!    the tool pose and velocity, Φ and J_Φ, the contact force (pad force, or λ of the rigid
//!    contact with the held input), τ_J and the selected force measurement (F/T model, or the
//!    momentum observer from the same pass); [`Simulator::input`] is what a controller reads;
//! 2. [`Simulator::apply`]: the caller's τ, clamped to the URDF effort (counted) → τ_d, held for
//!    the period; velocity-limit violations counted;
//! 3. [`Simulator::record`] (optional): the row of tick k into a [`Log`];
//! 4. [`Simulator::integrate`]: for each torque-loop tick, τ_m = torque loop(τ_d, x) (flexible
//!    joints; rigid: τ_J = τ_d), held; for each integrator step, the semi-implicit step (the
//!    first one reuses the sensing pass) or RK4 with touch-down / lift-off of the rigid contact
//!    located along the step and an inelastic impact at touch-down ([`crate::integrator`]).
//!
//! Files: this one holds the simulator, its construction, accessors and whole runs; `start`
//! the start states and [`Simulator::start`]; `tick` the four stages.
//!
//! Everything is allocated in [`Simulator::new`] and [`Log::with_capacity`]; a tick allocates
//! nothing (impact events, which store their states, are the exception). The run is
//! deterministic: the same inputs and seed give a bit-identical [`Log`].

use std::sync::Arc;

use constraints::{ContactConstraint, Surface};
use control::Controller;
use nalgebra::{DVector, Vector3};
use rbd::Model;

use crate::config::{Integrator, PlantConfig};
use crate::error::{MAX_LOG_VALUES, MAX_RUN_STEPS, Result, STOP_CHECK_TICKS, SimError, finite_input, num};
use crate::integrator::Rk4;
use crate::log::{ImpactEvent, Log, RunSummary};
use crate::plant::{ContactSample, Energy, Mode, Plant, PlantParams, PlantState};
use crate::sensors::{ForceSensor, MeasurementDelay};
use crate::torque_loop::TorqueLoop;

mod start;
mod tick;

pub(crate) use tick::Sensed;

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
    pub(crate) plant: Plant<S>,
    pub(crate) cfg: PlantConfig,
    pub(crate) torque_loop: TorqueLoop,
    pub(crate) sensor: ForceSensor,
    /// The measurement's delay to the controller.
    pub(crate) delay: MeasurementDelay,
    /// The resolved integration scheme, its step and steps per torque-loop tick.
    pub(crate) scheme: Integrator,
    pub(crate) h: f64,
    pub(crate) substeps: u32,
    pub(crate) rk4: Rk4,
    /// The workspace holds the sensing pass at x (reused by the first semi-implicit step).
    pub(crate) terms_at_x: bool,
    /// What the sense stage measured at t_k, read by command and log.
    pub(crate) sensed: Sensed,
    /// Counters of the command stage for the log row.
    pub(crate) saturated: bool,
    pub(crate) vel_exceeded: bool,
    // integration state and scratch
    pub(crate) x: DVector<f64>,
    pub(crate) x1: DVector<f64>,
    pub(crate) x_try: DVector<f64>,
    pub(crate) xdot: DVector<f64>,
    pub(crate) mode: Mode,
    // held input to the plant (rigid: τ_J; flexible: τ_m), command, disturbance
    pub(crate) input: DVector<f64>,
    pub(crate) tau_d: DVector<f64>,
    pub(crate) tau_cmd: DVector<f64>,
    pub(crate) tau_dist: DVector<f64>,
    // ∫τ_J dt over the current control period, and τ_J at the last step boundary
    pub(crate) tau_int: DVector<f64>,
    pub(crate) tau_j_prev: DVector<f64>,
    pub(crate) y: DVector<f64>,
    pub(crate) state: PlantState,
    pub(crate) last_normal: Vector3<f64>,
    /// Where the current tick is in its stages (the stepping API's order).
    pub(crate) phase: Phase,
    pub(crate) ticks: u64,
    /// The run's counters and impacts, copied into a log by [`Simulator::finish`].
    pub(crate) summary: RunSummary,
    pub(crate) impacts: Vec<ImpactEvent>,
}

/// The stage a tick has reached: `sense` → `apply` → (`record`) → `integrate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
    /// Not started.
    Idle,
    /// Started, or the last tick integrated: the next call is `sense`.
    Ready,
    /// Sensed: the next call is `apply`.
    Sensed,
    /// A command applied: `record` (optional), then `integrate`.
    Applied,
}

impl Phase {
    /// The stepping call this phase expects next.
    pub(crate) fn expects(self) -> &'static str {
        match self {
            Phase::Idle => "start",
            Phase::Ready => "sense",
            Phase::Sensed => "apply",
            Phase::Applied => "integrate",
        }
    }
}

impl<S: Surface> Simulator<S> {
    /// A simulator of `model` with the contact point at frame `tool_frame` on `surface`.
    /// Validates `config` (errors name the key) and allocates every buffer. `model`: a `Model`
    /// (moved in), an `Arc<Model>` (shared with the controllers' tasks, never copied) or a
    /// `&Model` (copied once).
    pub fn new(
        model: impl Into<Arc<Model>>,
        tool_frame: &str,
        surface: S,
        config: PlantConfig,
    ) -> Result<Self> {
        let model: Arc<Model> = model.into();
        let params = PlantParams::new(&model, &config)?;
        let contact = ContactConstraint::new(&model, tool_frame, surface)?;
        let torque_loop = TorqueLoop::new(&config, &params)?;
        let dt_ctrl = config.rates.control_period();
        let sensor = ForceSensor::new(&config.sensor, params.n, dt_ctrl)?;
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
            phase: Phase::Idle,
            ticks: 0,
            summary: RunSummary::for_joints(n),
            impacts: Vec::with_capacity(64),
        })
    }

    // ---- accessors ----

    /// The robot model.
    pub fn model(&self) -> &Model {
        &self.plant.model
    }

    /// The robot model as shared (to build controllers' tasks on the same one).
    pub fn shared_model(&self) -> &Arc<Model> {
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
        self.sensor.observer().map(|o| o.residual())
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
        self.run_from_partial_until(controller, initial, duration, &|| false)
    }

    /// [`Simulator::run_from_partial`] that asks `should_stop` every [`STOP_CHECK_TICKS`]
    /// control ticks and, when it answers true, ends the run with [`SimError::Interrupted`]
    /// (the log up to there kept): a caller's cancellation (Ctrl-C in Python) in a long run.
    pub fn run_from_partial_until(
        &mut self,
        controller: &mut dyn Controller,
        initial: &PlantState,
        duration: f64,
        should_stop: &dyn Fn() -> bool,
    ) -> std::result::Result<Log, Box<PartialRun>> {
        let fail = |error| Box::new(PartialRun { log: Log::with_capacity(0, 0), error });
        let ticks = self.ticks_for(duration).map_err(fail)?;
        let mut log = Log::with_capacity(self.plant.params.n, ticks);
        log.joint_names = self.plant.model.joint_names().map(str::to_string).collect();
        log.controller = controller.name().to_string();
        if let Err(error) = self.start(controller, initial) {
            return Err(Box::new(PartialRun { log, error }));
        }
        for k in 0..ticks {
            if k % STOP_CHECK_TICKS == STOP_CHECK_TICKS - 1 && should_stop() {
                self.finish(&mut log);
                let error = SimError::Interrupted { t: self.time() };
                return Err(Box::new(PartialRun { log, error }));
            }
            if let Err(error) = self.tick(controller, &mut log) {
                self.finish(&mut log);
                return Err(Box::new(PartialRun { log, error }));
            }
        }
        self.finish(&mut log);
        Ok(log)
    }

    /// Copy the run's counters (torque clamps, motor saturations, velocity violations,
    /// lift-offs, integration steps) and its impacts into `log` (`log.summary`, `log.impacts`).
    /// [`Simulator::run`] and its variants call it; a hand-driven loop calls it at the end.
    pub fn finish(&self, log: &mut Log) {
        log.summary.clone_from(&self.summary);
        log.summary.motor_saturations.clear();
        log.summary.motor_saturations.extend_from_slice(self.torque_loop.saturations());
        log.impacts.clone_from(&self.impacts);
    }
}
