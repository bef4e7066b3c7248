//! One run of a scenario's law on a Franka robot: connect, check, move to q0, run the law in the
//! 1 kHz torque callback, write the log and the report.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use control::{ControlInput, Controller};
use franka::{
    ControllerMode, FrankaError, JointPositions, MAX_CUTOFF_FREQUENCY, MAX_TORQUE_RATE, RealtimeConfig,
    Robot, RobotState, Torques,
};
use hfic_repro::scenario::{LawSpec, RobotSpec, Scenario};
use nalgebra::DVector;
use serde::Serialize;

use crate::checks;
use crate::error::{Result, RobotError};
use crate::estimator::ForceEstimator;
use crate::log::{self, N, RobotRow};

/// The FCI's control period \[s\].
pub const DT: f64 = 1e-3;

/// Contact and torque thresholds set before the run (`setCollisionBehavior`, lower = upper):
/// well above what pressing 10 N and a fast path need, so the reflex stops a collision, not the
/// task. The values libfranka's own force-control examples use (20 Nm, 20 N would stop the
/// fast path's inertial torques).
pub const COLLISION_TORQUE: [f64; 7] = [100.0, 100.0, 100.0, 100.0, 80.0, 60.0, 40.0];
/// See [`COLLISION_TORQUE`] \[N, Nm\].
pub const COLLISION_FORCE: [f64; 6] = [100.0, 100.0, 100.0, 100.0, 100.0, 100.0];

/// A blocking callback injected into the run (test harness): at run time `at` \[s\] the torque
/// callback blocks for `block` before it answers, as an overrunning controller would.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stall {
    /// Run time of the stall \[s\].
    pub at: f64,
    /// How long the callback blocks.
    pub block: Duration,
}

/// What a run does besides the scenario.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// The law to run (a `[[laws]] name`); the first law when `None`.
    pub law: Option<String>,
    /// Output folder (created): `robot_log.csv`, `summary.json`, `robot_model.urdf`.
    pub out: PathBuf,
    /// Inject a stall (test harness).
    pub stall: Option<Stall>,
}

/// The numbers of a run, written to `summary.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunReport {
    /// Scenario name.
    pub scenario: String,
    /// Law name.
    pub law: String,
    /// FCI version the robot speaks.
    pub fci_version: String,
    /// Torque callbacks run.
    pub ticks: usize,
    /// Robot time the run covered \[s\].
    pub duration: f64,
    /// Control cycles the robot ran without a callback of ours (gaps in the robot time).
    pub lost_cycles: u64,
    /// Largest gap of robot time between two callbacks \[s\].
    pub max_gap: f64,
    /// Lowest `control_command_success_rate` the robot reported (from the 100th callback on:
    /// the robot counts the last 100 cycles).
    pub min_success_rate: f64,
    /// Callback work time, median \[s\].
    pub tick_p50: f64,
    /// Callback work time, 99th percentile \[s\].
    pub tick_p99: f64,
    /// Callback work time, maximum \[s\].
    pub tick_max: f64,
    /// Callbacks whose work took longer than the 1 ms period.
    pub overruns: usize,
    /// Callbacks with a rate-limited command.
    pub rate_limited: usize,
    /// Φ at q0 \[m\] (the approach).
    pub phi_start: f64,
    /// Moves to q0 repeated after a reflex (at most one).
    pub move_retries: u32,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
}

/// The law of `scenario` named `name` (the first when `None`).
pub fn select_law<'a>(scenario: &'a Scenario, name: Option<&str>) -> Result<&'a LawSpec> {
    match name {
        None => scenario.laws.first(),
        Some(n) => scenario.laws.iter().find(|l| l.name == n),
    }
    .ok_or_else(|| RobotError::UnknownLaw {
        path: scenario.source.display().to_string(),
        name: name.unwrap_or("").to_owned(),
        available: scenario.laws.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
    })
}

/// The `[robot]` table of `scenario`.
pub fn robot_spec(scenario: &Scenario) -> Result<&RobotSpec> {
    scenario.robot.as_ref().ok_or_else(|| RobotError::NoRobot { path: scenario.source.display().to_string() })
}

/// Run `scenario` on its robot: connect (`RealtimeConfig::Ignore`: the loop runs at normal
/// priority, see the crate docs), check the models and the start pose, move to q0, run the law
/// for the scenario's duration, write the outputs to `opts.out`. A run that stops early writes
/// its outputs too and returns the reason.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> Result<RunReport> {
    let spec = robot_spec(scenario)?.clone();
    let law = select_law(scenario, opts.law.as_deref())?.clone();
    let built = scenario.build()?;
    let address = spec.address.clone();
    let fr = |source| RobotError::Robot { address: address.clone(), source };
    std::fs::create_dir_all(&opts.out).map_err(|source| RobotError::Io { path: opts.out.clone(), source })?;

    let robot = Robot::new(&spec.address, RealtimeConfig::Ignore).map_err(fr)?;
    let urdf = robot.robot_model().map_err(fr)?;
    write_file(&opts.out.join("robot_model.urdf"), urdf.as_bytes())?;
    let robot_model = checks::load_robot_model(scenario, &urdf)?;
    checks::check_models(&scenario.model.urdf, &built.plant_model, &robot_model)?;
    let rb = checks::robot_built(scenario, &built, robot_model)?;
    checks::check_start_limits(&rb.plant_model, &rb.q0, spec.limit_margin)?;
    let phi_start = checks::check_start_reach(
        &rb.plant_model,
        &rb.tool,
        &*scenario.make_surface(&rb)?,
        &rb.q0,
        spec.max_approach,
    )?;

    let mut move_retries = 0;
    let state = robot.read_once().map_err(fr)?;
    if state.current_errors.any() {
        return Err(RobotError::RobotInError { errors: state.current_errors.to_string() });
    }
    robot
        .set_collision_behavior_simple(COLLISION_TORQUE, COLLISION_TORQUE, COLLISION_FORCE, COLLISION_FORCE)
        .map_err(fr)?;
    if let Err(e) = move_to(&robot, &rb.q0, spec.move_speed) {
        // a reflex during the move (a lost cycle under load makes the robot's extrapolated
        // reference jump): recover and move once more, from where the arm stopped
        let FrankaError::Control(_) = e else { return Err(fr(e)) };
        robot.automatic_error_recovery().map_err(fr)?;
        move_to(&robot, &rb.q0, spec.move_speed).map_err(fr)?;
        move_retries = 1;
    }
    let state = robot.read_once().map_err(fr)?;
    let (mut worst, mut joint) = (0.0f64, 0usize);
    for i in 0..N {
        let e = (state.q[i] - rb.q0[i]).abs();
        if e > worst {
            (worst, joint) = (e, i);
        }
    }
    // the robot's joint impedance settles to well under a hundredth of a radian
    if worst > 0.01 {
        return Err(RobotError::StartNotReached {
            joint: rb.plant_model.bodies()[joint].joint.name.clone(),
            error: worst,
        });
    }

    let mut controller = hfic_repro::robot::robot_controller(scenario, &rb, &law)?;
    let estimator = ForceEstimator::new(
        Arc::clone(&rb.plant_model),
        &rb.tool,
        scenario.make_surface(&rb)?,
        spec.observer_gain,
        DT,
        spec.tau_j,
    )?;
    let mut cb = Callback::new(&spec, scenario.duration, &law.name, estimator, opts.stall);
    let result = robot.control_torques(|s, _| cb.step(s, &mut *controller), false, MAX_CUTOFF_FREQUENCY);

    let mut report = cb.report();
    report.scenario = scenario.name.clone();
    report.law = law.name.clone();
    report.fci_version = format!("{:?}", robot.fci_version());
    report.phi_start = phi_start;
    report.move_retries = move_retries;
    let failure = match (cb.failure.take(), result) {
        (Some(e), _) => Some(e),
        (None, Err(e)) => Some(RobotError::Aborted { t: cb.last_t, source: e }),
        (None, Ok(())) => None,
    };
    report.error = failure.as_ref().map(|e| e.to_string());
    log::write_csv(&opts.out.join("robot_log.csv"), &cb.rows)?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| RobotError::Io {
        path: opts.out.join("summary.json"),
        source: std::io::Error::other(e),
    })?;
    write_file(&opts.out.join("summary.json"), json.as_bytes())?;
    match failure {
        Some(e) => Err(e),
        None => Ok(report),
    }
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    hfic_io::write_atomic(path, bytes).map_err(|e| RobotError::Io { path: path.to_owned(), source: e.source })
}

/// Move to `q0` in joint position control (the robot's joint impedance): a quintic blend whose
/// peak joint speed is `speed` \[rad/s\], through the limits of `model`.
fn move_to(robot: &Robot, q0: &DVector<f64>, speed: f64) -> franka::FrankaResult<()> {
    let mut start: Option<[f64; 7]> = None;
    let mut time = 0.0;
    let mut duration = 0.0;
    robot.control_joint_positions(
        |state, period| {
            time += period.as_secs_f64();
            let s0 = *start.get_or_insert_with(|| {
                let dist = (0..N).map(|i| (q0[i] - state.q_d[i]).abs()).fold(0.0, f64::max);
                // quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ peaks at 15/8 of the mean speed
                duration = (1.875 * dist / speed).max(0.5);
                state.q_d
            });
            let tau = (time / duration).min(1.0);
            let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
            let mut q = s0;
            for i in 0..N {
                q[i] = s0[i] + s * (q0[i] - s0[i]);
            }
            let mut out = JointPositions::new(q);
            // half a second more to settle at q0
            out.motion_finished = time >= duration + 0.5;
            out
        },
        ControllerMode::JointImpedance,
        true,
        franka::DEFAULT_CUTOFF_FREQUENCY,
    )
}

/// The torque callback's state: every buffer is allocated before the run.
struct Callback {
    duration: f64,
    max_gap: f64,
    rate: [f64; N],
    law: String,
    estimator: ForceEstimator,
    stall: Option<Stall>,
    stalled: bool,
    q: DVector<f64>,
    qd: DVector<f64>,
    tau: DVector<f64>,
    prev_cmd: [f64; N],
    t0: Option<f64>,
    prev_time: f64,
    last_t: f64,
    lost: u64,
    max_seen_gap: f64,
    min_success: f64,
    rows: Vec<RobotRow>,
    failure: Option<RobotError>,
}

impl Callback {
    fn new(
        spec: &RobotSpec,
        duration: f64,
        law: &str,
        estimator: ForceEstimator,
        stall: Option<Stall>,
    ) -> Self {
        let mut rate = [0.0; N];
        for i in 0..N {
            rate[i] = spec.torque_rate_limit.min(MAX_TORQUE_RATE[i]) * DT;
        }
        Self {
            duration,
            max_gap: spec.max_gap,
            rate,
            law: law.to_owned(),
            estimator,
            stall,
            stalled: false,
            q: DVector::zeros(N),
            qd: DVector::zeros(N),
            tau: DVector::zeros(N),
            prev_cmd: [0.0; N],
            t0: None,
            prev_time: 0.0,
            last_t: 0.0,
            lost: 0,
            max_seen_gap: 0.0,
            min_success: 1.0,
            // the run's ticks and a second to spare: no allocation in the loop
            rows: Vec::with_capacity((duration / DT).ceil() as usize + 1000),
            failure: None,
        }
    }

    /// Stop: hold the last command and finish the motion.
    fn stop(&mut self, e: RobotError) -> Torques {
        self.failure = Some(e);
        franka::motion_finished(Torques::new(self.prev_cmd))
    }

    fn step(&mut self, state: &RobotState, controller: &mut dyn Controller) -> Torques {
        let start = Instant::now();
        let rt = state.time.as_secs_f64();
        let first = self.t0.is_none();
        let t0 = *self.t0.get_or_insert(rt);
        let t = rt - t0;
        self.last_t = t;
        let period = if first { DT } else { rt - self.prev_time };
        self.prev_time = rt;
        if !first {
            self.max_seen_gap = self.max_seen_gap.max(period);
            let cycles = (period / DT).round() as u64;
            self.lost += cycles.saturating_sub(1);
            if period > self.max_gap {
                return self.stop(RobotError::Stalled { t, gap: period, limit: self.max_gap });
            }
        }
        // the robot's success rate counts the last 100 cycles: meaningful from the 100th on
        if self.rows.len() >= 100 {
            self.min_success = self.min_success.min(state.control_command_success_rate);
        }
        if let Some(s) = self.stall
            && !self.stalled
            && t >= s.at
        {
            self.stalled = true;
            std::thread::sleep(s.block);
        }
        self.q.copy_from_slice(&state.q);
        self.qd.copy_from_slice(&state.dq);
        let est = match self.estimator.update(&self.q, &self.qd, &state.tau_J, period) {
            Ok(e) => e,
            Err(e) => return self.stop(e),
        };
        let input = ControlInput {
            f_phi_ext: Some(est.f_phi),
            tau_ext: Some(self.estimator.residual()),
            ..ControlInput::new(t, &self.q, &self.qd)
        };
        if let Err(source) = controller.step(&input, &mut self.tau) {
            let law = self.law.clone();
            return self.stop(RobotError::Controller { law, t, source });
        }
        let g = self.estimator.gravity();
        let mut cmd = [0.0; N];
        let mut limited = false;
        for i in 0..N {
            // the robot adds g(q) itself in torque mode
            let want = self.tau[i] - g[i];
            if !want.is_finite() {
                return self.stop(RobotError::NonFiniteCommand { joint: i, t });
            }
            let lo = self.prev_cmd[i] - self.rate[i];
            let hi = self.prev_cmd[i] + self.rate[i];
            cmd[i] = want.clamp(lo, hi);
            limited |= cmd[i] != want;
        }
        self.prev_cmd = cmd;
        let d = controller.diagnostics();
        let mut row = RobotRow {
            t,
            robot_time: rt,
            f_meas: est.f_phi,
            f_des: d.f_des,
            f_phi_ctrl: d.f_phi_ctrl,
            activation: d.activation,
            p_des: [d.p_des.x, d.p_des.y, d.p_des.z],
            tool_p: [est.tool_p.x, est.tool_p.y, est.tool_p.z],
            tool_v: [est.tool_v.x, est.tool_v.y, est.tool_v.z],
            phi: est.phi,
            f_phi_terms: [d.terms.coupling, d.terms.external, d.terms.velocity, d.terms.pi],
            rate_limited: limited,
            success_rate: state.control_command_success_rate,
            phase: d.robot.phase as u8,
            guard_flags: d.robot.flags.0,
            path_time: d.robot.path_time,
            ..RobotRow::default()
        };
        for i in 0..N {
            row.q[i] = state.q[i];
            row.qd[i] = state.dq[i];
            row.tau_d[i] = self.tau[i];
            row.tau_cmd[i] = cmd[i];
            row.tau_j[i] = state.tau_J[i];
        }
        let mut out = Torques::new(cmd);
        out.motion_finished = t + 0.5 * DT >= self.duration;
        row.tick = start.elapsed().as_secs_f64();
        if self.rows.len() < self.rows.capacity() {
            self.rows.push(row);
        }
        out
    }

    fn report(&self) -> RunReport {
        let mut ticks: Vec<f64> = self.rows.iter().map(|r| r.tick).collect();
        ticks.sort_by(f64::total_cmp);
        RunReport {
            ticks: self.rows.len(),
            duration: self.last_t,
            lost_cycles: self.lost,
            max_gap: self.max_seen_gap,
            min_success_rate: self.min_success,
            tick_p50: log::quantile(&ticks, 0.5),
            tick_p99: log::quantile(&ticks, 0.99),
            tick_max: ticks.last().copied().unwrap_or(f64::NAN),
            overruns: ticks.iter().filter(|&&x| x > DT).count(),
            rate_limited: self.rows.iter().filter(|r| r.rate_limited).count(),
            ..RunReport::default()
        }
    }
}
