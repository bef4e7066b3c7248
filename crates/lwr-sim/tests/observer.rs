//! The momentum observer converges to a known external torque as a first-order lag with time
//! constant 1/K_O, with rigid and with flexible joints, and maps a rigid contact force to F_Φ.

mod common;
use common::*;
use lwr_sim::*;
use nalgebra::DVector;

const GAIN: f64 = 50.0;

fn observer_cfg(joints: JointsConfig) -> PlantConfig {
    PlantConfig {
        joints,
        contact: ContactConfig::None {},
        sensor: SensorConfig::Observer(ObserverConfig { gain: GAIN, ..ObserverConfig::default() }),
        ..PlantConfig::default()
    }
}

/// max_k |r_k − τ_dist (1 − (1 + KΔt)^−k)| / |τ_dist|∞ and r(1/K)/τ_dist for each joint.
fn observer_response(joints: JointsConfig) -> (f64, f64, Vec<f64>) {
    let m = lwr();
    let n = m.nv();
    let q0 = q_work();
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(-10.0), observer_cfg(joints)).unwrap();
    let dist = DVector::from_vec(vec![3.0, -4.0, 2.0, 2.5, -1.0, 0.6, 0.3]);
    sim.set_disturbance(&dist).unwrap();
    // the joint PD lets the disturbance move the arm a little: the observer must not care
    let mut ctrl = JointPd::new(&m, &q0, 400.0, 40.0, 0.0);
    let s = sim.equilibrium_state(&q0).unwrap();
    let ticks = 200;
    let mut log = Log::with_capacity(n, ticks);
    sim.start(&mut ctrl, &s).unwrap();
    let dt = 1e-3;
    let pole = 1.0 / (1.0 + GAIN * dt);
    let (mut worst, mut worst_cont) = (0.0f64, 0.0f64);
    let mut at_tau = vec![0.0; n];
    let scale = dist.amax();
    for k in 1..=ticks {
        sim.tick(&mut ctrl, &mut log).unwrap();
        // the residual r_k is computed at the next tick; after k ticks it is r_(k−1)
        if k == 1 {
            continue;
        }
        let kk = (k - 1) as i32;
        let r = sim.observer_residual().unwrap();
        let expected = 1.0 - pole.powi(kk);
        let continuous = 1.0 - (-GAIN * kk as f64 * dt).exp();
        for i in 0..n {
            worst = worst.max((r[i] - dist[i] * expected).abs() / scale);
            worst_cont = worst_cont.max((r[i] - dist[i] * continuous).abs() / scale);
        }
        if kk == (1.0 / (GAIN * dt)).round() as i32 {
            at_tau = (0..n).map(|i| r[i] / dist[i]).collect();
        }
    }
    (worst, worst_cont, at_tau)
}

#[test]
fn observer_is_a_first_order_lag_of_the_external_torque() {
    for (name, joints) in [("rigid", JointsConfig::Rigid {}), ("flexible", JointsConfig::default())] {
        let (worst, worst_cont, at_tau) = observer_response(joints);
        eprintln!(
            "{name}: max deviation from the discrete lag {worst:e}, from 1 − e^(−Kt) {worst_cont:e}; r/τ at t = 1/K: {at_tau:?}"
        );
        assert!(worst < 5e-3, "{name}: {worst}");
        // the continuous response, up to the backward-Euler discretisation (KΔt = 0.05)
        assert!(worst_cont < 0.02, "{name}: {worst_cont}");
        for v in &at_tau {
            assert!((v - (1.0 - (-1.0f64).exp())).abs() < 0.02, "{name}: r/τ at 1/K = {v}");
        }
    }
}

#[test]
fn observer_maps_the_rigid_contact_force_to_the_constraint_direction() {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    for mapping in [ObserverMapping::DynamicallyConsistent, ObserverMapping::PseudoInverse] {
        let cfg = PlantConfig {
            sensor: SensorConfig::Observer(ObserverConfig { gain: GAIN, mapping }),
            ..PlantConfig::simulation1()
        };
        let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z), cfg).unwrap();
        let mut ctrl = Push::new(&m, 0.0, |_| 12.0);
        let log = sim.run(&mut ctrl, &q_work(), 0.3).unwrap();
        let k = log.len() - 1;
        eprintln!("{mapping:?}: F̂ at t = 1/K: {}, at the end {}", log.f_meas[21], log.f_meas[k]);
        // λ = 12 N from t = 1 ms on; the estimate follows the lag
        assert!((log.f_meas[k] - 12.0).abs() < 1e-4);
        assert!((log.f_meas[21] / 12.0 - (1.0 - (-1.0f64).exp())).abs() < 0.02);
    }
}
