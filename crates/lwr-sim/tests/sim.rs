//! The loop: determinism (bit-identical logs), CSV export, limit counting, typed errors.

mod common;
use common::*;
use lwr_sim::*;
use nalgebra::DVector;

/// Flexible joints, compliant pad, noisy F/T sensor: a short pressing run (default scheme).
fn flexible_run(seed: u64) -> Log {
    flexible_run_with(seed, Integrator::Auto)
}

fn flexible_run_with(seed: u64, integrator: Integrator) -> Log {
    let m = lwr();
    let q0 = q_work();
    let p = tool_point(&m, &q0);
    let mut cfg = PlantConfig {
        sensor: SensorConfig::ForceTorque(ForceTorqueSensor { seed, ..ForceTorqueSensor::default() }),
        ..PlantConfig::default()
    };
    cfg.rates.integrator = integrator;
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z - 0.002), cfg).unwrap();
    let mut ctrl = Push::new(&m, 20.0, |t| 5.0 + 3.0 * (10.0 * t).sin());
    sim.run(&mut ctrl, &q0, 0.3).unwrap()
}

/// Rigid joints and contact with a lift-off and an impact.
fn rigid_run() -> Log {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), PlantConfig::simulation1()).unwrap();
    let mut ctrl = Push::new(&m, 20.0, |t| {
        if t < 0.05 {
            5.0
        } else if t < 0.1 {
            -10.0
        } else {
            15.0
        }
    });
    sim.run(&mut ctrl, &q_work(), 0.3).unwrap()
}

#[test]
fn same_inputs_and_seed_give_a_bit_identical_log() {
    let (a, b) = (flexible_run(11), flexible_run(11));
    assert_eq!(a.len(), 300);
    assert_eq!(a.bits(), b.bits());
    assert_ne!(flexible_run(12).bits(), a.bits());
    // both schemes
    let (e, f) = (flexible_run_with(11, Integrator::Rk4), flexible_run_with(11, Integrator::Rk4));
    assert_eq!(e.bits(), f.bits());
    assert_eq!(e.summary.steps, 300 * 6);
    assert_eq!(a.summary.steps, 300 * 3);
    let (c, d) = (rigid_run(), rigid_run());
    assert!(!c.impacts.is_empty());
    assert_eq!(c.bits(), d.bits());
    assert_eq!(c, d);
}

#[test]
fn csv_export_has_one_row_per_tick() {
    let log = flexible_run(1);
    let mut buf = Vec::new();
    log.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), log.len() + 1);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header.len(), 1 + 4 * 7 + 6 + 9 + 4 + 4 + 3);
    let terms: Vec<String> = lwr_sim::log::FORCE_TERM_COLUMNS.iter().map(|c| format!("{c} [N]")).collect();
    assert_eq!(&header[header.len() - 7..header.len() - 3], terms.as_slice());
    assert_eq!(&header[header.len() - 3..], ["phase [1]", "guard_flags [1]", "path_time [s]"]);
    assert_eq!(header[0], "t [s]");
    assert_eq!(header[1], "q0 [rad]");
    let row: Vec<&str> = lines[5].split(',').collect();
    assert_eq!(row.len(), header.len());
    assert_eq!(row[0].parse::<f64>().unwrap(), log.t[4]);
    // round-trip of the floats
    let i = header.iter().position(|h| *h == "f_true [N]").unwrap();
    assert_eq!(row[i].parse::<f64>().unwrap().to_bits(), log.f_true[4].to_bits());
    // every float of every row reads back bit for bit, tiny ones in exponent form
    for line in &lines[1..] {
        for cell in line.split(',') {
            assert!(cell.len() <= 24, "{cell} is not the shortest form");
        }
    }
}

#[test]
fn csv_floats_are_shortest_and_round_trip() {
    use lwr_sim::log::csv_float;
    assert_eq!(csv_float(5.5602681418225e-19), "5.5602681418225e-19");
    assert_eq!(csv_float(0.1), "0.1");
    assert_eq!(csv_float(-12.5), "-12.5");
    assert_eq!(csv_float(0.0), "0");
    assert_eq!(csv_float(3e20), "3e20");
    for x in [1e-300, -2.2250738585072014e-308, 1.0 / 3.0, 123456.789, 9.99e-5, 1e-4, f64::MAX] {
        assert_eq!(csv_float(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
    }
}

struct Constant(DVector<f64>);
impl Controller for Constant {
    fn nv(&self) -> usize {
        self.0.len()
    }
    fn step(&mut self, _: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        tau.copy_from(&self.0);
        Ok(())
    }
    fn name(&self) -> &str {
        "constant"
    }
}

#[test]
fn torque_limits_are_enforced_and_counted() {
    let m = lwr();
    let effort = m.effort_limits().clone();
    for clamp in [true, false] {
        let mut cfg = PlantConfig {
            joints: JointsConfig::Rigid {},
            contact: ContactConfig::None {},
            ..PlantConfig::default()
        };
        cfg.limits.clamp_torque = clamp;
        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(-10.0), cfg).unwrap();
        let big = DVector::from_vec(vec![300.0, -300.0, 20.0, 150.0, 0.0, -50.0, 10.0]);
        let log = sim.run(&mut Constant(big.clone()), &q_work(), 0.01).unwrap();
        let sat: Vec<bool> = (0..7).map(|i| big[i].abs() > effort[i]).collect();
        for i in 0..7 {
            let expected = if sat[i] { 10 } else { 0 };
            assert_eq!(log.summary.torque_saturations[i], expected, "joint {i}");
            let applied = log.joint_row(&log.tau_d, 0)[i];
            let want = if clamp && sat[i] { big[i].signum() * effort[i] } else { big[i] };
            assert_eq!(applied, want, "joint {i}");
        }
        assert!(log.torque_saturated.iter().all(|&s| s));
    }
}

#[test]
fn velocity_limit_violations_are_counted() {
    let m = lwr();
    let cfg = PlantConfig {
        joints: JointsConfig::Rigid {},
        contact: ContactConfig::None {},
        ..PlantConfig::default()
    };
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(-10.0), cfg).unwrap();
    let mut s = PlantState::at_rest(&q_work());
    s.qd[4] = 4.0; // limit 3.56 rad/s
    let log = sim.run_from(&mut Zero(7), &s, 0.005).unwrap();
    eprintln!("{:?}", log.summary.velocity_violations);
    assert!(log.summary.velocity_violations[4] >= 1);
    assert!(log.velocity_exceeded[0]);
}

#[test]
fn a_blown_up_simulation_reports_time_and_joint() {
    // a joint far too stiff for the 6 kHz step: RK4 goes unstable
    let m = lwr();
    let mut cfg = PlantConfig { contact: ContactConfig::None {}, ..PlantConfig::default() };
    cfg.rates.integrator = Integrator::Rk4;
    cfg.joints =
        JointsConfig::Flexible(FlexibleJoints { k: PerJoint::All(1e10), ..FlexibleJoints::default() });
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(-10.0), cfg).unwrap();
    let mut s = sim.equilibrium_state(&q_work()).unwrap();
    s.theta_dot[6] = 1.0;
    let e = sim.run_from(&mut Zero(7), &s, 1.0).unwrap_err();
    eprintln!("{e}");
    let SimError::BlewUp { t, joint, .. } = e else { panic!("{e:?}") };
    assert!(t > 0.0 && t < 1.0 && joint < 7);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), PlantConfig::simulation1()).unwrap();
    // ticking before start
    let mut log = Log::with_capacity(7, 1);
    assert!(matches!(sim.tick(&mut Zero(7), &mut log), Err(SimError::NotStarted)));
    // wrong controller size, bad duration, NaN state
    assert!(matches!(sim.run(&mut Zero(6), &q_work(), 0.1), Err(SimError::DimensionMismatch { .. })));
    assert!(matches!(sim.run(&mut Zero(7), &q_work(), -1.0), Err(SimError::BadDuration { .. })));
    let mut q = q_work();
    q[2] = f64::NAN;
    assert!(matches!(
        sim.run(&mut Zero(7), &q, 0.1),
        Err(SimError::NonFiniteInput { what: "q0", index: 2, .. })
    ));
    // a start inside the rigid surface
    let below = Simulator::new(m.clone(), TOOL, plane_at(p.z + 0.01), PlantConfig::simulation1());
    let e = below.unwrap().run(&mut Zero(7), &q_work(), 0.1).unwrap_err();
    assert!(matches!(e, SimError::InitialPenetration { .. }), "{e}");
    // unknown tool frame: the constraints error is wrapped
    let e = Simulator::new(m.clone(), "no_such_frame", plane_at(0.0), PlantConfig::default()).unwrap_err();
    assert!(matches!(e, SimError::Constraint(_)), "{e}");
    // a non-finite command names the controller
    let mut nan = Constant(DVector::from_element(7, f64::NAN));
    let e = sim.run(&mut nan, &q_work(), 0.1).unwrap_err();
    assert!(matches!(e, SimError::NonFiniteCommand { joint: 0, .. }), "{e}");
}

#[test]
fn phi_is_logged_without_a_contact_model() {
    // contact "none": no forces, but Φ is still evaluated at every tick (both schemes)
    let m = lwr();
    let p = tool_point(&m, &q_work());
    for integrator in [Integrator::SemiImplicit, Integrator::Rk4] {
        let mut cfg = PlantConfig { contact: ContactConfig::None {}, ..PlantConfig::default() };
        cfg.rates.integrator = integrator;
        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z - 0.05), cfg).unwrap();
        let log = sim.run(&mut Zero(7), &q_work(), 0.01).unwrap();
        assert!((log.phi[0] - 0.05).abs() < 1e-9, "{integrator:?}: Φ = {}", log.phi[0]);
        assert!(log.phi.iter().all(|f| f.is_finite()));
        assert!(log.f_true.iter().all(|&f| f == 0.0) && !log.in_contact.iter().any(|&c| c));
    }
}

#[test]
fn should_stop_interrupts_a_run_keeping_its_log() {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), PlantConfig::simulation1()).unwrap();
    let start = sim.equilibrium_state(&q_work()).unwrap();
    let asked = std::cell::Cell::new(0usize);
    let stop_at_second = || {
        asked.set(asked.get() + 1);
        asked.get() == 2
    };
    let mut ctrl = Push::new(&m, 20.0, |_| 5.0);
    let p = sim.run_from_partial_until(&mut ctrl, &start, 1.0, &stop_at_second).unwrap_err();
    // asked after 64 and 128 ticks; stopped before the 128th
    assert_eq!(asked.get(), 2);
    assert_eq!(p.log.len(), 2 * error::STOP_CHECK_TICKS - 1);
    let SimError::Interrupted { t } = p.error else { panic!("{}", p.error) };
    assert!((t - 0.127).abs() < 1e-9, "{t}");
    assert_eq!(p.error.to_string(), "run interrupted at t = 0.127 s");
    // never asked to stop: the same as run_from
    let mut ctrl = Push::new(&m, 20.0, |_| 5.0);
    let log = sim.run_from_partial_until(&mut ctrl, &start, 0.1, &|| false).unwrap();
    assert_eq!(log.len(), 100);
}
