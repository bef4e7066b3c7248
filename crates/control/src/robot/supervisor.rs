//! [`Supervisor`]: a law made fit for a robot. It owns the impedance (approach, retreat, hold)
//! and a force law on one [`ContactTask`], runs the task phases, passes the force signal
//! through the F/T pipeline and every command through the guards, and ramps online changes.
//!
//! One tick, in order: the input checks (a fault → the safe command), the task at (q, q̇), the
//! force pipeline, the force limit and the sensor timeout (a fault → retreat), the phase
//! machine, the ramps, the phase's law(s), the guards. Every phase change and fault is an
//! [`Event`]; [`Diagnostics::robot`] carries the phase and the guard bits of the tick (the log's
//! `phase` and `guard_flags` columns).
//!
//! The path runs on its own clock: frozen at the path start during the approach and the blend,
//! advancing at the (ramped) speed factor while tracking, frozen again after a lost contact
//! until it is found again. The laws see that clock as their time (their force-feedback
//! integrator too).

use nalgebra::DVector;

use crate::controller::{ControlInput, Controller, Diagnostics, RobotStatus};
use crate::error::{ControlError, Result};
use crate::impedance::{ImpedanceController, ImpedanceLaw};
use crate::law::{ContactLaw, TaskController};
use crate::reference::smoothstep;
use crate::robot::config::SupervisorConfig;
use crate::robot::events::{Event, EventKind, EventLog, Fault, GuardFlags, Phase};
use crate::robot::ft::{FtFrame, FtPipeline, FtSource};
use crate::robot::guards::{Guards, JointLimits};
use crate::robot::ramp::Ramp;
use crate::task::ContactTask;
use crate::tuning::Tuning;

/// Events kept between two drains ([`Supervisor::clear_events`]).
const EVENT_CAPACITY: usize = 256;

/// A law with the phases, the force pipeline and the guards a robot needs (module docs).
#[derive(Debug)]
pub struct Supervisor {
    pub(super) task: ContactTask,
    pub(super) imp: ImpedanceLaw,
    pub(super) force: Option<Box<dyn ContactLaw>>,
    pub(super) cfg: SupervisorConfig,
    pub(super) ft: FtPipeline,
    pub(super) guards: Guards,
    pub(super) phase: Phase,
    pub(super) fault: Option<Fault>,
    pub(super) latched: GuardFlags,
    pub(super) last_flags: GuardFlags,
    pub(super) last_t: Option<f64>,
    /// The shortest tick seen \[s\]: the torque rate is limited per tick of this length, so a
    /// late tick (missed ticks) does not allow a larger step.
    pub(super) period: f64,
    /// Path time \[s\].
    pub(super) clock: f64,
    pub(super) speed: f64,
    pub(super) speed_target: f64,
    /// The impedance's set point along the outward normal \[m\].
    pub(super) offset: f64,
    /// The impedance's own set point (its law's), where an impedance-only task presses.
    pub(super) track_offset: f64,
    /// Activation a ∈ [0, 1] of the force law.
    pub(super) blend: f64,
    pub(super) low_since: Option<f64>,
    pub(super) reapproaches: u32,
    pub(super) ramp: Option<Ramp>,
    pub(super) stop: bool,
    pub(super) started: bool,
    pub(super) g_last: DVector<f64>,
    pub(super) w: DVector<f64>,
    pub(super) tau_ext: DVector<f64>,
    pub(super) tau_imp: DVector<f64>,
    pub(super) tau_force: DVector<f64>,
    pub(super) diag: Diagnostics,
    pub(super) events: EventLog,
    pub(super) name: String,
}

impl Supervisor {
    /// The impedance alone, supervised (approach, hold on the path, retreat).
    pub fn impedance(imp: ImpedanceController, cfg: SupervisorConfig) -> Result<Self> {
        let (task, imp) = imp.into_parts();
        Self::build(task, imp, None, cfg)
    }

    /// The force law `force` with the impedance `imp` for the free-space phases; both must be
    /// built for the same robot and tool frame (the force law's task is kept).
    pub fn with_force_law<L: ContactLaw + 'static>(
        imp: ImpedanceController,
        force: TaskController<L>,
        cfg: SupervisorConfig,
    ) -> Result<Self> {
        if imp.task().contact.tool_frame() != force.task().contact.tool_frame() || imp.nv() != force.nv() {
            return Err(ControlError::InvalidParameter {
                what: "supervisor",
                why: "the impedance and the force law act on different robots or tool frames".into(),
            });
        }
        let (_, imp) = imp.into_parts();
        let (task, force) = force.into_parts();
        Self::build(task, imp, Some(Box::new(force)), cfg)
    }

    fn build(
        task: ContactTask,
        imp: ImpedanceLaw,
        force: Option<Box<dyn ContactLaw>>,
        cfg: SupervisorConfig,
    ) -> Result<Self> {
        cfg.validate()?;
        let n = task.model.nv();
        let track_offset = imp.offset;
        let name = format!("{} (supervised)", force.as_ref().map_or("impedance", |f| f.name()));
        Ok(Self {
            ft: FtPipeline::new(&cfg.ft, n),
            guards: Guards::new(&cfg.guards, JointLimits::of(&task.model)),
            task,
            imp,
            force,
            cfg,
            phase: Phase::Approach,
            fault: None,
            latched: GuardFlags::default(),
            last_flags: GuardFlags::default(),
            last_t: None,
            period: f64::INFINITY,
            clock: 0.0,
            speed: 1.0,
            speed_target: 1.0,
            offset: 0.0,
            track_offset,
            blend: 0.0,
            low_since: None,
            reapproaches: 0,
            ramp: None,
            stop: false,
            started: false,
            g_last: DVector::zeros(n),
            w: DVector::zeros(n),
            tau_ext: DVector::zeros(n),
            tau_imp: DVector::zeros(n),
            tau_force: DVector::zeros(n),
            diag: Diagnostics::default(),
            events: EventLog::with_capacity(EVENT_CAPACITY),
            name,
        })
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The fault raised, if any (latched until [`Supervisor::clear_fault`] or a reset).
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Path time \[s\].
    pub fn clock(&self) -> f64 {
        self.clock
    }

    /// The events since the last [`Supervisor::clear_events`].
    pub fn events(&self) -> &[Event] {
        self.events.events()
    }

    /// Forget the events read (no allocation).
    pub fn clear_events(&mut self) {
        self.events.clear();
    }

    /// The force pipeline (its output, source and bias state).
    pub fn ft(&self) -> &FtPipeline {
        &self.ft
    }

    /// The guards (limits, and [`Guards::set_last`] for a take-over at a known torque).
    pub fn guards_mut(&mut self) -> &mut Guards {
        &mut self.guards
    }

    /// The task of the last tick.
    pub fn task(&self) -> &ContactTask {
        &self.task
    }

    /// Tare the force signal now: the next `ft.tare_samples` samples give the bias. Refused
    /// (an event, [`EventKind::TareSkipped`]) when the tool is within `ft.tare_clearance` of
    /// the surface: a tare in contact would cancel the contact force.
    pub fn tare(&mut self) {
        let phi = self.task.cws.phi()[0];
        if self.started && phi >= self.cfg.ft.tare_clearance {
            self.ft.start_tare();
        } else {
            self.events.push(self.last_t.unwrap_or(0.0), EventKind::TareSkipped);
        }
    }

    /// End the task: lift off and retreat (from the approach: retreat at once).
    pub fn stop(&mut self) {
        self.stop = true;
    }

    /// Leave the fault phase: approach again from where the tool is. Refused while the input
    /// that raised the fault would raise it again on the next tick (that tick raises it anew).
    pub fn clear_fault(&mut self) {
        if self.phase == Phase::Fault || self.fault.is_some() {
            self.fault = None;
            self.latched = GuardFlags::default();
            self.reapproaches = 0;
            let t = self.last_t.unwrap_or(0.0);
            self.offset = self.task.cws.phi()[0].max(0.0);
            self.blend = 0.0;
            self.set_phase(t, Phase::Approach);
        }
    }

    pub(super) fn current_tuning(&self) -> Tuning {
        self.force.as_ref().map_or_else(|| self.imp.tuning(), |f| f.tuning())
    }

    pub(super) fn set_phase(&mut self, t: f64, to: Phase) {
        if to != self.phase {
            self.events.push(t, EventKind::Phase { from: self.phase, to });
            self.phase = to;
            self.low_since = None;
        }
    }

    pub(super) fn raise(&mut self, t: f64, fault: Fault) {
        if self.fault.is_none() {
            self.events.push(t, EventKind::Fault { fault });
            self.fault = Some(fault);
        }
        self.latched.insert(fault.flag());
        if fault.retreats() {
            if !matches!(self.phase, Phase::Retreat | Phase::Done | Phase::Fault) {
                self.offset = self.task.cws.phi()[0].max(0.0);
                self.blend = 0.0;
                self.set_phase(t, Phase::Retreat);
            }
        } else {
            self.set_phase(t, Phase::Fault);
        }
    }

    /// The time since the last tick, or the fault the input raises.
    fn check_input(&self, inp: &ControlInput<'_>) -> std::result::Result<f64, Fault> {
        let finite = |v: &DVector<f64>| v.iter().all(|x| x.is_finite());
        if !(inp.t.is_finite() && finite(inp.q) && finite(inp.qd)) {
            return Err(Fault::NonFiniteState);
        }
        match self.last_t {
            None => Ok(0.0),
            Some(t0) => {
                let gap = inp.t - t0;
                if gap <= 0.0 || gap > self.cfg.guards.stale_after {
                    Err(Fault::StaleInput { gap })
                } else {
                    Ok(gap)
                }
            }
        }
    }
}

impl Controller for Supervisor {
    fn nv(&self) -> usize {
        self.task.model.nv()
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn reset(&mut self) {
        let cfg = self.cfg.clone();
        self.ft = FtPipeline::new(&cfg.ft, self.nv());
        self.guards.reset();
        self.imp.reset();
        if let Some(f) = self.force.as_mut() {
            f.reset();
        }
        self.phase = Phase::Approach;
        self.fault = None;
        self.latched = GuardFlags::default();
        self.last_flags = GuardFlags::default();
        self.last_t = None;
        self.period = f64::INFINITY;
        self.clock = 0.0;
        self.speed = 1.0;
        self.speed_target = 1.0;
        self.blend = 0.0;
        self.low_since = None;
        self.reapproaches = 0;
        self.ramp = None;
        self.stop = false;
        self.started = false;
        self.events.clear();
    }

    fn tuning(&self) -> Option<Tuning> {
        Some(self.current_tuning())
    }

    /// Supervised, a new tuning is ramped in over `tuning.duration` ([`Supervisor::request_tuning`]).
    fn set_tuning(&mut self, tuning: &Tuning) -> Result<()> {
        self.request_tuning(tuning)
    }

    fn step(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        let n = self.nv();
        for (what, len) in [("tau", tau.len()), ("q", inp.q.len()), ("qd", inp.qd.len())] {
            if len != n {
                return Err(ControlError::DimensionMismatch { what, expected: n, got: len });
            }
        }
        let mut flags = GuardFlags::default();
        let t_event = if inp.t.is_finite() { inp.t } else { self.last_t.unwrap_or(0.0) };
        let dt = match self.check_input(inp) {
            Ok(dt) => dt,
            Err(f) => {
                self.raise(t_event, f);
                if let Fault::StaleInput { gap } = f
                    && gap > 0.0
                {
                    self.last_t = Some(inp.t);
                }
                let dt = if let Fault::StaleInput { gap } = f { gap.max(0.0).min(self.period) } else { 0.0 };
                return self.safe(inp, dt, tau, flags);
            }
        };
        self.last_t = Some(inp.t);
        if dt > 0.0 {
            self.period = self.period.min(dt);
        }
        let dt_rate = dt.min(self.period);
        if self.phase == Phase::Fault {
            return self.safe(inp, dt_rate, tau, flags);
        }
        // the task at (q, q̇) on the path clock
        if self.task.update(&ControlInput::new(self.clock, inp.q, inp.qd)).is_err() {
            self.raise(inp.t, Fault::LawError);
            return self.safe(inp, dt_rate, tau, flags);
        }
        self.g_last.copy_from(self.task.g());
        let phi = self.task.cws.phi()[0];
        if !self.started {
            self.started = true;
            self.offset = phi;
            // take over from gravity compensation (what a torque-controlled robot applies
            // before the first command) unless the caller set the torque it applies
            if self.guards.last().is_none() {
                self.guards.set_last(&self.g_last);
            }
            if self.cfg.ft.tare_at_start && phi >= self.cfg.ft.tare_clearance {
                self.ft.start_tare();
            } else if self.cfg.ft.tare_at_start {
                self.events.push(inp.t, EventKind::TareSkipped);
            }
        }
        // the force pipeline
        self.sense(inp, &mut flags);
        let out = *self.ft.output();
        let measured = out.valid.then_some(out.f_phi);
        if self.ft.source() != FtSource::None && out.missing_for > self.cfg.ft.timeout {
            self.raise(inp.t, Fault::SensorLost { duration: out.missing_for });
        }
        let magnitude = if matches!(self.ft.source(), FtSource::Raw | FtSource::Tool) {
            out.f_tool.norm()
        } else {
            out.f_phi
        };
        if out.valid && magnitude > self.cfg.guards.f_max {
            self.raise(inp.t, Fault::ForceLimit { force: magnitude });
        }
        self.advance(inp.t, dt, phi, measured);
        self.ramp_tuning(inp.t);
        // the phase's law(s) on the path clock, with the processed measurement (τ^ext held
        // outside `self` for the call, without allocating)
        self.tau_ext.copy_from(self.ft.tau_ext());
        let tau_ext = std::mem::take(&mut self.tau_ext);
        let law_in = ControlInput {
            t: self.clock,
            q: inp.q,
            qd: inp.qd,
            f_phi_ext: measured,
            f_x_ext: inp.f_x_ext,
            f_v_ext: inp.f_v_ext,
            f_tool_ext: (out.valid && matches!(self.ft.source(), FtSource::Raw | FtSource::Tool))
                .then_some(out.f_tool),
            tau_ext: (self.ft.source() == FtSource::Joint).then_some(&tau_ext),
            ft_raw: None,
        };
        let commanded = self.command(&law_in, tau);
        self.tau_ext = tau_ext;
        if commanded.is_err() {
            self.raise(inp.t, Fault::LawError);
            return self.safe(inp, dt_rate, tau, flags);
        }
        self.guards.brake(&self.g_last, inp.q, inp.qd, dt, tau, &mut flags);
        self.guards.limit(dt_rate, tau, &mut flags);
        self.finish(inp.t, flags);
        Ok(())
    }
}

impl Supervisor {
    /// The F/T pipeline at this tick (needs the updated task).
    fn sense(&mut self, inp: &ControlInput<'_>, flags: &mut GuardFlags) {
        let minv = self.task.minv();
        let j_phi = self.task.cws.j_phi();
        let n = self.w.len();
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += minv[(i, k)] * j_phi[(0, k)];
            }
            self.w[i] = s;
        }
        let mut jw = 0.0;
        for k in 0..n {
            jw += j_phi[(0, k)] * self.w[k];
        }
        let frame = FtFrame {
            r_tool: &self.task.cws.tool_pose().rotation,
            normal: self.task.cws.surface_point().normal,
            w: &self.w,
            lambda_phi: 1.0 / jw,
            gravity: self.task.model.gravity(),
        };
        if let Some(samples) = self.ft.process(inp.t, inp, &frame, flags) {
            self.events.push(inp.t, EventKind::Tared { samples });
        }
    }

    /// The phase's command before the guards.
    fn command(&mut self, inp: &ControlInput<'_>, tau: &mut DVector<f64>) -> Result<()> {
        self.imp.offset = self.offset;
        let s = match (self.phase, self.force.is_some()) {
            (Phase::Blend | Phase::Track | Phase::LiftOff, true) => smoothstep(self.blend).x,
            _ => 0.0,
        };
        if s < 1.0 {
            self.imp.compute(&mut self.task, inp, &mut self.tau_imp)?;
        }
        if s > 0.0
            && let Some(f) = self.force.as_mut()
        {
            f.compute(&mut self.task, inp, &mut self.tau_force)?;
        }
        for k in 0..tau.len() {
            tau[k] = if s >= 1.0 {
                self.tau_force[k]
            } else if s > 0.0 {
                (1.0 - s) * self.tau_imp[k] + s * self.tau_force[k]
            } else {
                self.tau_imp[k]
            };
        }
        let di = self.imp.diagnostics();
        let df = self.force.as_ref().map(|f| f.diagnostics()).unwrap_or(di);
        let active = if s > 0.0 { df } else { di };
        self.diag = Diagnostics {
            f_phi_ctrl: (1.0 - s) * di.f_phi_ctrl + s * df.f_phi_ctrl,
            terms: crate::ForceTerms::blend(&crate::ForceTerms::default(), &df.terms, s),
            activation: s,
            sigma_min: if s > 0.0 { df.sigma_min } else { 0.0 },
            ..active
        };
        Ok(())
    }

    /// The safe command (gravity and damping) through the guards.
    fn safe(
        &mut self,
        inp: &ControlInput<'_>,
        dt: f64,
        tau: &mut DVector<f64>,
        mut flags: GuardFlags,
    ) -> Result<()> {
        let state_ok = inp.q.iter().chain(inp.qd.iter()).all(|v| v.is_finite());
        if state_ok && self.task.update(&ControlInput::new(self.clock, inp.q, inp.qd)).is_ok() {
            self.g_last.copy_from(self.task.g());
        }
        self.guards.safe_command(&self.g_last, inp.qd, tau);
        if state_ok {
            self.guards.brake(&self.g_last, inp.q, inp.qd, dt, tau, &mut flags);
        }
        self.guards.limit(dt, tau, &mut flags);
        self.diag = Diagnostics { activation: 0.0, ..Diagnostics::default() };
        self.finish(if inp.t.is_finite() { inp.t } else { self.last_t.unwrap_or(0.0) }, flags);
        Ok(())
    }

    fn finish(&mut self, t: f64, flags: GuardFlags) {
        let fresh = flags.0 & !self.last_flags.0 & GuardFlags::TICK_MASK;
        for bit in 0..8 {
            if fresh & (1 << bit) != 0 {
                self.events.push(t, EventKind::GuardOn { guard: GuardFlags(1 << bit) });
            }
        }
        self.last_flags = flags;
        self.diag.robot = RobotStatus {
            phase: self.phase,
            flags: GuardFlags(flags.0 | self.latched.0),
            path_time: self.clock,
        };
    }
}
