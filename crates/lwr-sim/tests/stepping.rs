//! The stepping API (`sense` → `input` → the caller's τ → `apply` → `record` → `integrate`):
//! a loop that computes τ outside the simulator reproduces `Simulator::run` bit for bit, and
//! calls out of order are typed errors.

mod common;
use common::*;
use lwr_sim::*;
use nalgebra::DVector;

/// A simulator of each contact kind with a pressing controller, and the start state.
fn cases() -> Vec<(&'static str, PlantConfig, f64, Push)> {
    let m = lwr();
    let push = || {
        Push::new(&m, 20.0, |t| {
            if t < 0.05 {
                5.0
            } else if t < 0.1 {
                -10.0
            } else {
                15.0
            }
        })
    };
    let p = tool_point(&m, &q_work());
    let observer =
        PlantConfig { sensor: SensorConfig::Observer(ObserverConfig::default()), ..PlantConfig::default() };
    let mut rk4 = PlantConfig {
        sensor: SensorConfig::ForceTorque(ForceTorqueSensor { seed: 3, ..ForceTorqueSensor::default() }),
        ..PlantConfig::default()
    };
    rk4.rates.integrator = Integrator::Rk4;
    vec![
        // rigid joints and contact: a lift-off and an impact (RK4 with events)
        ("rigid contact", PlantConfig::simulation1(), p.z, push()),
        // flexible joints, pad, observer (semi-implicit)
        ("pad + observer", observer, p.z - 0.002, push()),
        // flexible joints, pad, noisy F/T sensor, RK4
        ("pad + F/T, RK4", rk4, p.z - 0.002, push()),
    ]
}

#[test]
fn a_loop_outside_the_simulator_reproduces_run_bit_for_bit() {
    let m = lwr();
    for (what, cfg, z, mut ctrl) in cases() {
        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(z), cfg.clone()).unwrap();
        let reference = sim.run(&mut ctrl, &q_work(), 0.3).unwrap();

        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(z), cfg).unwrap();
        let initial = sim.equilibrium_state(&q_work()).unwrap();
        sim.start(&mut ctrl, &initial).unwrap();
        let ticks = sim.ticks_for(0.3).unwrap();
        let mut log = Log::with_capacity(m.nv(), ticks);
        log.joint_names = m.joint_names().map(str::to_string).collect();
        log.controller = ctrl.name().to_string();
        let mut tau = DVector::zeros(m.nv());
        for _ in 0..ticks {
            sim.sense().unwrap();
            ctrl.step(&sim.input(), &mut tau).unwrap();
            sim.apply(&tau).unwrap();
            sim.record(&mut log, &ctrl.diagnostics()).unwrap();
            sim.integrate().unwrap();
        }
        sim.finish(&mut log);
        assert_eq!(log.len(), reference.len(), "{what}");
        assert_eq!(log.bits(), reference.bits(), "{what}: logs differ");
        assert_eq!(log, reference, "{what}: counters or impacts differ");
        if what == "rigid contact" {
            assert!(!log.impacts.is_empty() && !log.summary.liftoffs.is_empty(), "{what}: no events");
        }
    }
}

#[test]
fn stepping_calls_out_of_order_are_typed_errors() {
    let m = lwr();
    let (_, cfg, z, mut ctrl) = cases().remove(1);
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(z), cfg).unwrap();
    let tau = DVector::zeros(m.nv());
    assert!(matches!(sim.sense(), Err(SimError::NotStarted)));
    let initial = sim.equilibrium_state(&q_work()).unwrap();
    sim.start(&mut ctrl, &initial).unwrap();
    let out_of_order = |r: Result<()>, call: &str, next: &str| match r {
        Err(SimError::OutOfOrder { call: c, expected }) => {
            assert_eq!((c, expected), (call, next));
        }
        other => panic!("{call}: {other:?}"),
    };
    out_of_order(sim.apply(&tau), "apply", "sense");
    out_of_order(sim.integrate(), "integrate", "sense");
    sim.sense().unwrap();
    out_of_order(sim.sense(), "sense", "apply");
    out_of_order(sim.integrate(), "integrate", "apply");
    // a bad command is refused and the tick stays where it was
    let mut bad = tau.clone();
    bad[3] = f64::NAN;
    let e = sim.apply(&bad).unwrap_err();
    assert!(matches!(e, SimError::NonFiniteCommand { joint: 3, .. }), "{e}");
    assert!(e.to_string().contains("tau[3]"), "{e}");
    assert!(matches!(sim.apply(&DVector::zeros(3)), Err(SimError::DimensionMismatch { .. })));
    sim.apply(&tau).unwrap();
    out_of_order(sim.apply(&tau), "apply", "integrate");
    sim.integrate().unwrap();
    assert!((sim.time() - 1e-3).abs() < 1e-15);
    sim.sense().unwrap();
    assert_eq!(sim.input().t, sim.time());
}
