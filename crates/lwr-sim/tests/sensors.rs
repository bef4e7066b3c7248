//! Sensors: the F/T model's bias, seeded noise and low-pass; the joint torque sensor in the
//! torque loop (its feedback scales the motor inertia by 1/(1 + K_T)).

mod common;
use common::*;
use lwr_sim::*;
use nalgebra::DVector;

fn ft_run(seed: u64) -> (Log, Vec<f64>) {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    let ft = ForceTorqueSensor { noise: 0.5, bias: [0.2, -0.1, 0.3], cutoff: 50.0, seed };
    let cfg = PlantConfig { sensor: SensorConfig::ForceTorque(ft), ..PlantConfig::simulation1() };
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), cfg).unwrap();
    let mut ctrl = Push::new(&m, 0.0, |_| 10.0);
    let log = sim.run(&mut ctrl, &q_work(), 3.0).unwrap();
    // bias along the pressing direction: nᵀ R b with the (static) tool rotation
    let mut ws = rbd::Workspace::new(&m);
    let r = rbd::frame_placement(&m, &mut ws, &q_work(), m.frame_id(TOOL).unwrap()).unwrap().rotation;
    let b_n = (r * nalgebra::Vector3::new(0.2, -0.1, 0.3)).z;
    (log, vec![b_n])
}

#[test]
fn force_torque_model_has_bias_filtered_seeded_noise() {
    let (log, b) = ft_run(3);
    let x: Vec<f64> = log.f_meas[100..].to_vec();
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let std = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
    // first-order lag of white noise: var = a σ² / (2 − a), a = 1 − exp(−2π f_c Δt)
    let a = 1.0 - (-2.0 * std::f64::consts::PI * 50.0 * 1e-3f64).exp();
    let expected_std = 0.5 * (a / (2.0 - a)).sqrt();
    eprintln!("mean {mean} (F + bias {}), std {std} (expected {expected_std})", 10.0 + b[0]);
    assert!((mean - (10.0 + b[0])).abs() < 0.03, "mean {mean}");
    assert!((std / expected_std - 1.0).abs() < 0.1, "std {std} vs {expected_std}");
    // the true force is noise-free
    assert!(log.f_true[1..].iter().all(|f| (f - 10.0).abs() < 1e-9));
    // same seed, same noise; another seed, other noise
    let (again, _) = ft_run(3);
    assert_eq!(again.bits(), log.bits());
    let (other, _) = ft_run(4);
    assert_ne!(other.f_meas, log.f_meas);
}

/// One vertical joint with a huge link inertia (the link barely moves): the motor rings
/// against the spring at ω = √((1 + K_T) K / B) after a torque step.
const LOCKED_LINK: &str = r#"<robot name="locked">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 0"/><mass value="1"/>
    <inertia ixx="1" iyy="1" izz="10000" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>"#;

struct Step(f64);
impl Controller for Step {
    fn nv(&self) -> usize {
        1
    }
    fn step(&mut self, _: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        tau[0] = self.0;
        Ok(())
    }
    fn name(&self) -> &str {
        "step"
    }
}

/// The locked link on one undamped flexible joint (K = 1e4 Nm/rad, B = 1 kg·m²), no friction,
/// no contact, the torque-loop gain `k_t`.
fn locked_link(k_t: f64) -> (rbd::Model, PlantConfig) {
    let m = rbd::Model::from_urdf_str(LOCKED_LINK).unwrap();
    let mut cfg = PlantConfig { contact: ContactConfig::None {}, ..PlantConfig::default() };
    cfg.joints = JointsConfig::Flexible(FlexibleJoints {
        k: PerJoint::All(1e4),
        d: PerJoint::All(0.0),
        b: PerJoint::All(1.0),
    });
    cfg.friction.enabled = false;
    cfg.torque_loop.k_t = PerJoint::All(k_t);
    (m, cfg)
}

/// Ringing frequency of τ_J − τ_d after a 10 Nm step, from zero crossings of the 1 kHz log.
fn ringing(k_t: f64) -> f64 {
    let (m, mut cfg) = locked_link(k_t);
    cfg.torque_loop.k_s = Some(PerJoint::All(0.0));
    let plane =
        constraints::Plane::from_point_normal(nalgebra::Vector3::new(0.0, 0.0, -1.0), nalgebra::Vector3::z())
            .unwrap();
    let mut sim = Simulator::new(m, "tip", plane, cfg).unwrap();
    let log = sim.run(&mut Step(10.0), &DVector::zeros(1), 0.5).unwrap();
    let e: Vec<f64> = (0..log.len()).map(|k| log.tau_j[k] - log.tau_d[k]).collect();
    let crossings: Vec<f64> = (1..e.len())
        .filter(|&k| e[k - 1].signum() != e[k].signum() && e[k - 1] != 0.0)
        .map(|k| log.t[k - 1] + 1e-3 * e[k - 1].abs() / (e[k - 1].abs() + e[k].abs()))
        .collect();
    let half_periods = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    std::f64::consts::PI / half_periods
}

#[test]
fn torque_feedback_scales_the_motor_inertia() {
    let w0 = ringing(0.0);
    let w3 = ringing(3.0);
    eprintln!("ringing ω: K_T = 0: {w0} rad/s (√(K/B) = 100), K_T = 3: {w3} rad/s (√(4K/B) = 200)");
    assert!((w0 / 100.0 - 1.0).abs() < 0.01, "{w0}");
    // the 3 kHz sampling of τ_J adds a small phase lag
    assert!((w3 / 200.0 - 1.0).abs() < 0.02, "{w3}");
}

#[test]
fn a_measurement_delay_shifts_what_the_controller_sees_by_whole_ticks() {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    let run = |delay: f64| {
        let cfg = PlantConfig { measurement_delay: delay, ..PlantConfig::simulation1() };
        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), cfg).unwrap();
        // a law that ignores the measurement: the same motion with and without the delay
        let mut ctrl = Push::new(&m, 0.0, |t| 5.0 + 10.0 * t);
        sim.run(&mut ctrl, &q_work(), 0.5).unwrap()
    };
    let (now, late) = (run(0.0), run(0.0054));
    assert_eq!(now.f_true, late.f_true);
    let d = 5; // 5.4 ms at 1 kHz: 5 ticks
    for k in 0..now.len() {
        let expected = now.f_meas[k.saturating_sub(d)];
        assert_eq!(late.f_meas[k], expected, "tick {k}");
    }
    assert_ne!(now.f_meas, late.f_meas);
    // out of range: a typed error naming the key
    let bad = PlantConfig { measurement_delay: -0.001, ..PlantConfig::simulation1() };
    match Simulator::new(m.clone(), TOOL, plane_at(p.z), bad) {
        Err(e) => assert!(e.to_string().contains("measurement_delay"), "{e}"),
        Ok(_) => panic!("accepted a negative delay"),
    }
}

#[test]
fn a_pressed_start_is_in_equilibrium_with_the_pad_and_the_observer() {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    // the default plant: flexible joints, the compliant pad; the momentum observer measures
    let cfg =
        PlantConfig { sensor: SensorConfig::Observer(ObserverConfig::default()), ..PlantConfig::default() };
    let run = |pressed: bool| {
        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), cfg.clone()).unwrap();
        let mut ctrl = Push::new(&m, 5.0, |_| 10.0);
        let start = if pressed {
            sim.pressed_state(&q_work(), 10.0).unwrap()
        } else {
            sim.equilibrium_state(&q_work()).unwrap()
        };
        sim.run_from(&mut ctrl, &start, 0.1).unwrap()
    };
    let (pressed, loose) = (run(true), run(false));
    // the pad carries the commanded force from the first tick and the observer measures it
    assert!((pressed.f_true[0] - 10.0).abs() < 1e-6, "{}", pressed.f_true[0]);
    assert!((pressed.f_meas[0] - 10.0).abs() < 0.05, "{}", pressed.f_meas[0]);
    let worst = pressed.f_true.iter().map(|f| (f - 10.0).abs()).fold(0.0, f64::max);
    assert!(worst < 0.5, "start transient {worst} N");
    // from the uncompressed pad and a zero residual the same command overshoots
    assert!(loose.f_true[0].abs() < 1e-9 && loose.f_meas[0].abs() < 1e-9);
    let overshoot = loose.f_true.iter().map(|f| (f - 10.0).abs()).fold(0.0, f64::max);
    assert!(overshoot > 4.0 * worst, "loose start {overshoot} N vs pressed {worst} N");
    // no compliant contact (or no force): the gravity equilibrium, unchanged
    let rigid = PlantConfig::simulation1();
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), rigid).unwrap();
    assert_eq!(sim.pressed_state(&q_work(), 10.0).unwrap().q, sim.equilibrium_state(&q_work()).unwrap().q);
}

struct Sine(f64);
impl Controller for Sine {
    fn nv(&self) -> usize {
        1
    }
    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        tau[0] = 10.0 * (2.0 * std::f64::consts::PI * self.0 * input.t).sin();
        Ok(())
    }
    fn name(&self) -> &str {
        "sine"
    }
}

/// Largest |τ_J − u| over the last half second of a 10 Nm sine command at `hz` on the locked
/// link (K_T = 5, ζ = 0.7: ω = √(6K/B) ≈ 245 rad/s).
fn tracking_error(hz: f64, feedforward: bool) -> f64 {
    let (m, mut cfg) = locked_link(5.0);
    cfg.torque_loop.command_rate_feedforward = feedforward;
    let plane =
        constraints::Plane::from_point_normal(nalgebra::Vector3::new(0.0, 0.0, -1.0), nalgebra::Vector3::z())
            .unwrap();
    let mut sim = Simulator::new(m, "tip", plane, cfg).unwrap();
    let log = sim.run(&mut Sine(hz), &DVector::zeros(1), 1.0).unwrap();
    (log.len() / 2..log.len()).map(|k| (log.tau_j[k] - log.tau_d[k]).abs()).fold(0.0, f64::max)
}

#[test]
fn the_command_rate_feedforward_cuts_the_torque_loop_lag() {
    for hz in [2.0, 5.0, 10.0] {
        let (plain, ff) = (tracking_error(hz, false), tracking_error(hz, true));
        eprintln!("{hz} Hz: |τ_J − u| {plain:.4} Nm plain, {ff:.4} Nm with u̇ fed forward");
        // lag 2ζν/ω of the plain loop: 10 Nm × 2·0.7·2π·hz/245 ≈ 0.36 Nm per Hz
        assert!(plain > 0.25 * hz, "{hz} Hz: {plain}");
        assert!(ff < 0.35 * plain, "{hz} Hz: {ff} vs {plain}");
    }
}
