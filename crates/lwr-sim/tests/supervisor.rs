//! The supervised laws (`control::robot::Supervisor`) on the simulated LWR, by fault
//! injection: the nominal task (tare, approach, blend, track, lift-off, retreat), sensor
//! dropouts and spikes, a NaN or stale measurement, missed ticks, the workpiece ending under
//! the tool, an unexpected obstacle, and a retune while tracking. Every run is judged by the
//! plant: no joint leaves its position or velocity limits, no command exceeds the torque
//! limits, the command's rate stays under the bound (1000 Nm/s) on every tick after the first,
//! and every transition shows in the log's `phase` and `guard_flags` columns.

mod common;
use common::*;
use constraints::{Plane, Surface, SurfacePoint};
use control::reference::{ForceProfile, Path, SurfaceTrajectory, TimeScaling};
use control::robot::{EventKind, Fault, GuardFlags, Phase, Supervisor, SupervisorConfig};
use control::{
    ContactTask, ControlInput, Controller, ConventionalController, HybridController, HybridOptions,
    ImpedanceController, ImpedanceGains,
};
use lwr_sim::*;
use nalgebra::{DVector, Vector3};

/// The plant's part: the plane, ending beyond `edge` (no material: Φ = 1 m) and raised by
/// `step` beyond `step_at` (an obstacle the controller's model does not know), in world x.
#[derive(Debug, Clone)]
struct Part {
    plane: Plane,
    edge: f64,
    step_at: f64,
    step: f64,
}

impl Surface for Part {
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> constraints::Result<()> {
        self.plane.query(p, out)?;
        if p.x > self.edge {
            out.phi = 1.0;
        } else if p.x > self.step_at {
            out.phi -= self.step;
        }
        Ok(())
    }
    fn coordinate_scale(&self) -> [f64; 2] {
        self.plane.coordinate_scale()
    }
    fn kind(&self) -> &'static str {
        "part"
    }
}

/// Height of the table: 1 cm under the tool at `q_work`.
fn table_z() -> f64 {
    tool_point(&lwr(), &q_work()).z - 0.01
}

fn table() -> Plane {
    plane_at(table_z())
}

fn part() -> Part {
    Part { plane: table(), edge: f64::INFINITY, step_at: f64::INFINITY, step: 0.0 }
}

/// A line along +x from the tool's foot point: 0.1 m at 0.1 m/s (ramped), then held.
fn line(s: &dyn Surface) -> SurfaceTrajectory {
    let mut sp = SurfacePoint::default();
    s.query(&tool_point(&lwr(), &q_work()), &mut sp).unwrap();
    let (u, v) = (sp.uv.x, sp.uv.y);
    let du = sp.duv_dp * Vector3::x();
    SurfaceTrajectory {
        path: Path::Line { from: [u, v], to: [u + 0.1 * du.x, v + 0.1 * du.y] },
        timing: TimeScaling::Quintic { t0: 0.0, duration: 1.5, s0: 0.0, s1: 1.0 },
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Law {
    Proposed,
    Conventional,
}

/// The yaw that makes the desired tool orientation the tool's at `q_work` (x axis in the plane).
fn start_yaw(s: &dyn Surface) -> f64 {
    let m = lwr();
    let mut ws = rbd::Workspace::new(&m);
    let x = rbd::frame_placement(&m, &mut ws, &q_work(), m.frame_id(TOOL).unwrap()).unwrap();
    let mut sp = SurfacePoint::default();
    s.query(&x.translation, &mut sp).unwrap();
    let xt = x.rotation.column(0).into_owned();
    xt.dot(&sp.tangent_v).atan2(xt.dot(&sp.tangent_u))
}

fn supervised(law: Law, cfg: SupervisorConfig) -> Supervisor {
    let m = std::sync::Arc::new(lwr());
    let plane = table();
    let traj = line(&plane);
    let yaw = start_yaw(&plane);
    let task = || ContactTask::new(m.clone(), TOOL, Box::new(plane.clone()), &[2]).unwrap().with_yaw(yaw);
    let g = ImpedanceGains::paper_experiments();
    let imp = ImpedanceController::new(task(), g, traj.clone(), 0.0).unwrap();
    let f = ForceProfile::constant(10.0);
    match law {
        Law::Proposed => {
            let h = HybridController::new(task(), g, traj, f, HybridOptions::default()).unwrap();
            Supervisor::with_force_law(imp, h, cfg).unwrap()
        }
        Law::Conventional => {
            let c = ConventionalController::new(task(), g, traj, f, control::ForceGains::none()).unwrap();
            Supervisor::with_force_law(imp, c, cfg).unwrap()
        }
    }
}

fn config() -> SupervisorConfig {
    let mut c = SupervisorConfig::default();
    c.phases.track_duration = Some(1.5);
    c
}

/// The plant: flexible joints, the pad, the F/T sensor with noise and a 1.5 N bias.
fn plant() -> PlantConfig {
    PlantConfig {
        sensor: SensorConfig::ForceTorque(ForceTorqueSensor {
            bias: [1.0, -0.5, 1.5],
            seed: 7,
            ..Default::default()
        }),
        ..PlantConfig::default()
    }
}

/// What a test may do to one tick: change the input, or skip the controller (the last
/// command is held, as by a stalled loop).
#[derive(Default)]
struct Inject {
    skip: bool,
    f_tool: Option<Option<Vector3<f64>>>,
    t_shift: f64,
    q_nan: bool,
    /// A call on the supervisor before this tick (a user's online change).
    act: Option<fn(&mut Supervisor)>,
}

struct Run {
    log: Log,
    /// The supervisor's pressing force after its F/T pipeline (tared, filtered), per tick.
    f_pipeline: Vec<f64>,
    events: Vec<control::robot::Event>,
    max_rate: f64,
}

/// Run `ctrl` for `duration` s with the injections of `inject(t)` and check the plant's limits
/// on every tick.
fn run(
    mut ctrl: Supervisor,
    surface: Part,
    cfg: PlantConfig,
    duration: f64,
    inject: impl Fn(f64) -> Inject,
) -> Run {
    let m = lwr();
    let n = m.nv();
    let mut sim = Simulator::new(m.clone(), TOOL, surface, cfg).unwrap();
    let initial = sim.equilibrium_state(&q_work()).unwrap();
    sim.start(&mut ctrl, &initial).unwrap();
    let ticks = sim.ticks_for(duration).unwrap();
    let mut log = Log::with_capacity(n, ticks);
    let mut tau = DVector::zeros(n);
    let mut last: Option<DVector<f64>> = None;
    let (mut max_rate, mut events, mut f_pipeline) = (0.0_f64, Vec::new(), Vec::with_capacity(ticks));
    let (lo, hi) = (m.lower_position_limits().clone(), m.upper_position_limits().clone());
    for _ in 0..ticks {
        sim.sense().unwrap();
        let t = sim.time();
        let inj = inject(t);
        if !inj.skip {
            let base = sim.input();
            let mut q = base.q.clone();
            if inj.q_nan {
                q[3] = f64::NAN;
            }
            let mut inp = ControlInput { q: &q, t: base.t + inj.t_shift, ..base };
            match inj.f_tool {
                // no sample at all: neither the force vector nor the normal force
                Some(None) => (inp.f_tool_ext, inp.f_phi_ext) = (None, None),
                Some(f) => inp.f_tool_ext = f,
                None => {}
            }
            if let Some(act) = inj.act {
                act(&mut ctrl);
            }
            ctrl.step(&inp, &mut tau).unwrap();
            events.extend_from_slice(ctrl.events());
            f_pipeline.push(ctrl.ft().output().f_phi);
            ctrl.clear_events();
        }
        assert!(tau.iter().all(|v| v.is_finite()), "t = {t}: τ not finite: {tau}");
        for i in 0..n {
            assert!(tau[i].abs() <= m.effort_limits()[i] + 1e-9, "t = {t}: τ{i} = {} over its limit", tau[i]);
        }
        if let Some(prev) = &last {
            if !inj.skip {
                max_rate = max_rate.max((&tau - prev).amax() / 1e-3);
            }
        }
        last = Some(tau.clone());
        sim.apply(&tau).unwrap();
        sim.record(&mut log, &ctrl.diagnostics()).unwrap();
        sim.integrate().unwrap();
        let s = sim.state();
        for i in 0..n {
            assert!(s.q[i] > lo[i] && s.q[i] < hi[i], "t = {t}: joint {i} at {} outside its limits", s.q[i]);
            assert!(
                s.qd[i].abs() < m.velocity_limits()[i],
                "t = {t}: joint {i} at {} rad/s over its limit",
                s.qd[i]
            );
        }
    }
    sim.finish(&mut log);
    assert!(max_rate <= 1000.0 + 1e-6, "torque rate {max_rate} Nm/s over the bound");
    Run { log, f_pipeline, events, max_rate }
}

fn phases(log: &Log) -> Vec<u8> {
    let mut out: Vec<u8> = Vec::new();
    for p in &log.phase {
        let p = *p as u8;
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    out
}

fn code(p: Phase) -> u8 {
    p as u8
}

fn nominal_sequence() -> Vec<u8> {
    [Phase::Approach, Phase::Blend, Phase::Track, Phase::LiftOff, Phase::Retreat, Phase::Done]
        .map(code)
        .to_vec()
}

/// Mean |f_true − 10 N| over the track phase, and the number of track ticks.
fn track_error(log: &Log) -> (f64, usize) {
    let idx: Vec<usize> = (0..log.len()).filter(|&k| log.phase[k] as u8 == code(Phase::Track)).collect();
    let e = idx.iter().map(|&k| (log.f_true[k] - 10.0).abs()).sum::<f64>() / idx.len().max(1) as f64;
    (e, idx.len())
}

fn flags(log: &Log) -> GuardFlags {
    GuardFlags(log.guard_flags.iter().fold(0, |a, f| a | *f as u32))
}

#[test]
fn nominal_task_tares_approaches_tracks_and_retreats_with_both_laws() {
    for law in [Law::Proposed, Law::Conventional] {
        let r = run(supervised(law, config()), part(), plant(), 4.2, |_| Inject::default());
        assert_eq!(phases(&r.log), nominal_sequence());
        let (err, ticks) = track_error(&r.log);
        assert!(ticks > 1400, "tracked {ticks} ticks");
        assert!(err < 1.5, "mean force error {err} N while tracking");
        assert!(
            r.events.iter().any(|e| matches!(e.kind, EventKind::Tared { samples: 100 })),
            "{:?}",
            r.events
        );
        assert!(!r.events.iter().any(|e| matches!(e.kind, EventKind::Fault { .. })), "{:?}", r.events);
        // the tare removed the sensor's bias: before contact the measured force is ≈ 0
        // the tare removed the sensor's bias: 50 ms before the contact the raw measurement still
        // carries it (about 1.5 N along the normal) while the pipeline's force is about 0
        let k = r.log.phase.iter().position(|p| *p as u8 == code(Phase::Blend)).unwrap() - 50;
        assert_eq!(r.log.f_true[k], 0.0, "in contact 50 ms before the blend");
        assert!(r.log.f_meas[k].abs() > 1.0, "the raw measurement {} N shows no bias", r.log.f_meas[k]);
        assert!(
            r.f_pipeline[k].abs() < 0.3,
            "after the tare the pipeline reads {} N in free space",
            r.f_pipeline[k]
        );
        // retreated: 5 cm above the table, at rest
        let z_end = r.log.tool_p.last().unwrap()[2];
        assert!((z_end - table_z() - 0.05).abs() < 0.01, "ended at z = {z_end}");
        assert!(r.max_rate > 0.0);
    }
}

#[test]
fn the_observer_estimate_goes_through_the_same_pipeline() {
    // flexible joints, the momentum observer on τ_J: the supervisor maps the tared τ^ext
    let cfg =
        PlantConfig { sensor: SensorConfig::Observer(ObserverConfig::default()), ..PlantConfig::default() };
    let r = run(supervised(Law::Proposed, config()), part(), cfg, 4.2, |_| Inject::default());
    assert_eq!(phases(&r.log), nominal_sequence());
    let (err, _) = track_error(&r.log);
    assert!(err < 1.5, "mean force error {err} N with the observer");
    assert!(r.events.iter().any(|e| matches!(e.kind, EventKind::Tared { .. })));
}

#[test]
fn short_dropouts_and_nan_samples_are_held_a_long_dropout_retreats() {
    // 3 ms without a sample and one NaN sample: held, flagged, the task goes on
    let r = run(supervised(Law::Proposed, config()), part(), plant(), 4.2, |t| Inject {
        f_tool: if (1.5..1.503).contains(&t) {
            Some(None)
        } else if (1.8..1.801).contains(&t) {
            Some(Some(Vector3::new(f64::NAN, 0.0, 0.0)))
        } else {
            None
        },
        ..Default::default()
    });
    assert_eq!(phases(&r.log), nominal_sequence());
    assert!(flags(&r.log).contains(GuardFlags::DROPOUT));
    // 20 ms without a sample: the sensor is lost, the robot retreats
    let r = run(supervised(Law::Proposed, config()), part(), plant(), 3.0, |t| Inject {
        f_tool: (1.5..1.52).contains(&t).then_some(None),
        ..Default::default()
    });
    let seq = phases(&r.log);
    assert_eq!(&seq[seq.len() - 3..], &[code(Phase::Track), code(Phase::Retreat), code(Phase::Done)]);
    assert!(flags(&r.log).contains(GuardFlags::SENSOR_LOST));
    assert!(r.events.iter().any(|e| matches!(e.kind, EventKind::Fault { fault: Fault::SensorLost { .. } })));
}

#[test]
fn force_spikes_are_rejected_without_a_fault() {
    let r = run(supervised(Law::Proposed, config()), part(), plant(), 4.2, |t| {
        let spike = t > 1.0 && ((t * 1000.0).round() as i64) % 100 == 0;
        Inject { f_tool: spike.then_some(Some(Vector3::new(0.0, 0.0, -500.0))), ..Default::default() }
    });
    assert_eq!(phases(&r.log), nominal_sequence());
    assert!(flags(&r.log).contains(GuardFlags::SPIKE));
    let (err, _) = track_error(&r.log);
    assert!(err < 1.5, "mean force error {err} N with spikes");
}

#[test]
fn a_nan_state_a_stale_input_and_missed_ticks_give_the_safe_command() {
    for (what, inject) in [
        (
            "NaN q",
            Box::new(|t: f64| Inject { q_nan: (1.5..1.501).contains(&t), ..Default::default() })
                as Box<dyn Fn(f64) -> Inject>,
        ),
        (
            "time not advancing",
            Box::new(|t: f64| Inject {
                t_shift: if (1.5..1.501).contains(&t) { -1e-3 } else { 0.0 },
                ..Default::default()
            }),
        ),
        (
            "20 missed ticks",
            Box::new(|t: f64| Inject { skip: (1.5..1.52).contains(&t), ..Default::default() }),
        ),
    ] {
        let r = run(supervised(Law::Proposed, config()), part(), plant(), 2.5, inject);
        let seq = phases(&r.log);
        assert_eq!(seq.last(), Some(&code(Phase::Fault)), "{what}: {seq:?}");
        let f = flags(&r.log);
        assert!(f.contains(GuardFlags::NON_FINITE) || f.contains(GuardFlags::STALE), "{what}: {f:?}");
        // held safely: the tool does not fall or fly off (gravity and damping)
        let k = r.log.len() - 1;
        let dz = (r.log.tool_p[k][2] - r.log.tool_p[r.log.len() / 2][2]).abs();
        assert!(dz < 0.05, "{what}: the tool moved {dz} m while held");
    }
}

#[test]
fn the_workpiece_ending_under_the_tool_reapproaches_then_gives_up() {
    let x_edge = tool_point(&lwr(), &q_work()).x + 0.05;
    let r = run(supervised(Law::Proposed, config()), Part { edge: x_edge, ..part() }, plant(), 4.0, |_| {
        Inject::default()
    });
    let seq = phases(&r.log);
    assert!(
        seq.windows(2).any(|w| w == [code(Phase::Track), code(Phase::Approach)]),
        "no re-approach: {seq:?}"
    );
    assert!(
        r.events.iter().any(|e| matches!(e.kind, EventKind::Fault { fault: Fault::NoContact })),
        "{:?}",
        r.events
    );
    assert_eq!(seq.last(), Some(&code(Phase::Done)), "{seq:?}");
    // never pushed into the air: the tool stays within the approach depth of the table plane
    let z_min = r.log.tool_p.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
    assert!(z_min > table_z() - 0.012, "the tool went {} m below the table", table_z() - z_min);
}

#[test]
fn an_unexpected_obstacle_trips_the_force_limit_and_retreats() {
    let x_step = tool_point(&lwr(), &q_work()).x + 0.04;
    let r = run(
        supervised(Law::Proposed, config()),
        Part { step_at: x_step, step: 0.02, ..part() },
        plant(),
        4.0,
        |_| Inject::default(),
    );
    assert!(flags(&r.log).contains(GuardFlags::FORCE_LIMIT));
    assert_eq!(phases(&r.log).last(), Some(&code(Phase::Done)));
}

#[test]
fn a_retune_while_tracking_is_bumpless() {
    fn retune(s: &mut Supervisor) {
        let mut t = s.tuning().unwrap();
        t.impedance.k_trans = 3000.0;
        t.force_scale = 1.5;
        s.request_tuning(&t).unwrap();
    }
    // requested while tracking: it ramps in over 0.5 s
    let r = run(supervised(Law::Proposed, config()), part(), plant(), 4.2, |t| Inject {
        act: (1.2..1.201).contains(&t).then_some(retune as fn(&mut Supervisor)),
        ..Default::default()
    });
    assert_eq!(phases(&r.log), nominal_sequence());
    assert!(r.events.iter().any(|e| e.kind == EventKind::RetuneDone));
    let after: Vec<usize> = (0..r.log.len())
        .filter(|&k| r.log.phase[k] as u8 == code(Phase::Track) && r.log.t[k] > 1.9)
        .collect();
    let mean = after.iter().map(|&k| r.log.f_true[k]).sum::<f64>() / after.len() as f64;
    assert!(after.len() > 500 && (mean - 15.0).abs() < 1.0, "tracked {mean} N after F_des × 1.5");
    // bumpless: through the ramp the law's own command never needs the torque-rate guard
    let ramp = (0..r.log.len()).filter(|&k| (1.2..1.8).contains(&r.log.t[k]));
    let rate_limited =
        ramp.filter(|&k| GuardFlags(r.log.guard_flags[k] as u32).contains(GuardFlags::TORQUE_RATE)).count();
    assert_eq!(rate_limited, 0, "the retune was rate-limited on {rate_limited} ticks");
}
