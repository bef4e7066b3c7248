//! Contact: static rigid contact gives the statically expected force, lift-off and re-contact
//! with an inelastic impact that conserves the expected impulse, compliant pad equilibrium with
//! rigid and flexible joints.

mod common;
use common::*;
use constraints::{ConstraintWorkspace, ContactConstraint};
use lwr_sim::*;
use nalgebra::DVector;

/// Simulation #1 plant on a plane through the tool point at q_work.
fn rigid_sim() -> Simulator<constraints::Plane> {
    let m = lwr();
    let p = tool_point(&m, &q_work());
    Simulator::new(m, TOOL, plane_at(p.z), PlantConfig::simulation1()).unwrap()
}

#[test]
fn static_rigid_contact_gives_the_pushing_force() {
    let mut sim = rigid_sim();
    let mut ctrl = Push::new(sim.model(), 0.0, |_| 10.0);
    let log = sim.run(&mut ctrl, &q_work(), 0.5).unwrap();
    // from the second tick on, τ = g − J_Φᵀ F is held and λ = F (statics: q̈ = M⁻¹J_Φᵀ(λ − F) = 0)
    let worst = (1..log.len()).map(|k| (log.f_true[k] - 10.0).abs()).fold(0.0, f64::max);
    let phi = log.phi.iter().map(|p| p.abs()).fold(0.0, f64::max);
    let qd = log.qd.iter().map(|v| v.abs()).fold(0.0, f64::max);
    eprintln!("max |λ − F| = {worst:e} N, max |Φ| = {phi:e} m, max |q̇| = {qd:e}");
    assert!(worst < 1e-8, "λ deviates from F by {worst}");
    assert!(phi < 1e-9 && qd < 1e-8);
    assert!(log.in_contact.iter().all(|&c| c));
    assert!(log.impacts.is_empty() && log.summary.liftoffs.is_empty());
}

#[test]
fn lift_off_and_re_contact_conserve_the_impulse() {
    let mut sim = rigid_sim();
    // press, pull off for 60 ms, then push back hard
    let mut ctrl = Push::new(sim.model(), 20.0, |t| {
        if t < 0.1 {
            10.0
        } else if t < 0.16 {
            -15.0
        } else {
            20.0
        }
    });
    let log = sim.run(&mut ctrl, &q_work(), 0.6).unwrap();
    assert!(log.q.iter().chain(&log.qd).all(|v| v.is_finite()));
    eprintln!("lift-offs at {:?}", log.summary.liftoffs);
    assert!(!log.summary.liftoffs.is_empty(), "no lift-off");
    assert!((log.summary.liftoffs[0] - 0.1).abs() < 2e-3, "lift-off at {}", log.summary.liftoffs[0]);
    assert!(!log.impacts.is_empty(), "no re-contact impact");
    let gap = log.phi.iter().fold(0.0, |a: f64, &p| a.max(p));
    eprintln!("max gap {gap:e} m, {} impacts", log.impacts.len());
    assert!(gap > 1e-4, "the tool never left the surface ({gap})");

    // check each impact independently with rbd + constraints at its configuration
    let m = lwr();
    let p = tool_point(&m, &q_work());
    let c = ContactConstraint::new(&m, TOOL, plane_at(p.z)).unwrap();
    let mut rws = rbd::Workspace::new(&m);
    let mut cws = ConstraintWorkspace::new(&m);
    for e in &log.impacts {
        let q = DVector::from_vec(e.q.clone());
        let (qm, qp) = (DVector::from_vec(e.qd_before.clone()), DVector::from_vec(e.qd_after.clone()));
        c.update(&m, &mut rws, &mut cws, &q, &qm).unwrap();
        let j = cws.j_phi().clone();
        assert!(cws.phi()[0].abs() < 1e-10, "impact not at the surface: Φ = {}", cws.phi()[0]);
        let mm = rbd::crba(&m, &mut rws, &q).unwrap().clone();
        // momentum change along the constraint equals the impulse: M Δq̇ = J_Φᵀ P
        let dp = &mm * (&qp - &qm);
        let expected = j.transpose() * e.impulse;
        let err = (&dp - &expected).amax();
        // inelastic: J_Φ q̇⁺ = 0, and Λ_Φ (Φ̇⁺ − Φ̇⁻) = P
        let phid_after = (&j * &qp)[0];
        let phid_before = (&j * &qm)[0];
        let lambda = 1.0 / (&j * mm.clone().try_inverse().unwrap() * j.transpose())[(0, 0)];
        eprintln!(
            "impact t = {:.5} s: P = {:.6} N·s, Φ̇⁻ = {phid_before:.5}, Φ̇⁺ = {phid_after:e}, |MΔq̇ − J_ΦᵀP| = {err:e}",
            e.t, e.impulse
        );
        assert!(e.impulse > 0.0 && phid_before < 0.0);
        assert!(err < 1e-10 * e.impulse.max(1.0), "momentum change {dp} vs J_Φᵀ P {expected}");
        assert!(phid_after.abs() < 1e-12, "Φ̇⁺ = {phid_after}");
        assert!((lambda * (phid_after - phid_before) - e.impulse).abs() < 1e-10 * e.impulse.max(1.0));
    }
    // back in contact and pressing with 20 N at the end
    let k = log.len() - 1;
    assert!(log.in_contact[k], "not in contact at the end");
    assert!((log.f_true[k] - 20.0).abs() < 0.5, "final force {}", log.f_true[k]);
}

/// Static pad equilibrium: the springs of the pad carry the pushing force.
fn compliant_equilibrium(joints: JointsConfig) -> f64 {
    let m = lwr();
    let q0 = q_work();
    let p = tool_point(&m, &q0);
    let cfg = PlantConfig { joints, ..PlantConfig::default() };
    let mut sim = Simulator::new(m.clone(), TOOL, plane_at(p.z - 0.001), cfg).unwrap();
    let mut ctrl = Push::new(&m, 20.0, |_| 8.0);
    let log = sim.run(&mut ctrl, &q0, 1.5).unwrap();
    let k = log.len() - 1;
    eprintln!("final f_n = {} N, Φ = {} m, |f_t| = {}", log.f_true[k], log.phi[k], log.f_tangential[k]);
    assert!(log.in_contact[k]);
    log.f_true[k]
}

#[test]
fn compliant_pad_carries_the_pushing_force_with_rigid_and_flexible_joints() {
    let f_rigid = compliant_equilibrium(JointsConfig::Rigid {});
    assert!((f_rigid - 8.0).abs() < 0.05, "rigid joints: {f_rigid}");
    let f_flex = compliant_equilibrium(JointsConfig::default());
    assert!((f_flex - 8.0).abs() < 0.1, "flexible joints: {f_flex}");
}

#[test]
fn lift_off_from_a_convex_surface_is_located_inside_the_step() {
    // rigid contact on top of a cylinder (axis along x); a tangential push along +y speeds the
    // tool up until the surface would have to pull (λ < 0) and the tool flies off
    let m = lwr();
    let top = tool_point(&m, &q_work());
    let cfg = PlantConfig::simulation1();
    let dt = cfg.rates.dt();
    let mut sim = Simulator::new(m.clone(), TOOL, cylinder_under(top, 0.1), cfg).unwrap();
    let mut ctrl = ToolForce::new(&m, nalgebra::Vector3::new(0.0, 40.0, -3.0), 2.0);
    let log = sim.run(&mut ctrl, &q_work(), 0.5).unwrap();
    let t_off = *log.summary.liftoffs.first().expect("no lift-off");
    let k_off = (t_off * 1000.0).ceil() as usize;
    let frac = (t_off / dt).fract();
    eprintln!("lift-off at t = {t_off} s ({frac:.3} of a step), Φ after: {:e} m", log.phi[log.len() - 1]);
    assert!(frac > 1e-6 && frac < 1.0 - 1e-6, "lift-off on a step boundary");
    assert!(log.in_contact[..k_off].iter().all(|&c| c));
    assert!(!log.in_contact[log.len() - 1] && log.phi[log.len() - 1] > 1e-3);
    // in contact, λ ≥ 0 and the constraint holds
    for k in 1..k_off {
        assert!(
            log.f_true[k] >= 0.0 && log.phi[k].abs() < 1e-8,
            "tick {k}: λ {} Φ {}",
            log.f_true[k],
            log.phi[k]
        );
    }
}

#[test]
fn compliant_contact_works_on_a_curved_surface_behind_a_box() {
    // any constraints::Surface, here a cylinder behind Box<dyn Surface>, flexible joints
    let m = lwr();
    let top = tool_point(&m, &q_work());
    let surface: Box<dyn constraints::Surface> =
        Box::new(cylinder_under(top - nalgebra::Vector3::new(0.0, 0.0, 0.002), 0.15));
    let mut sim = Simulator::new(m.clone(), TOOL, surface, PlantConfig::default()).unwrap();
    let mut ctrl = Push::new(&m, 20.0, |_| 6.0);
    let log = sim.run(&mut ctrl, &q_work(), 1.0).unwrap();
    let k = log.len() - 1;
    eprintln!("cylinder pad: f_n = {} N, Φ = {} m", log.f_true[k], log.phi[k]);
    assert!(log.in_contact[k] && (log.f_true[k] - 6.0).abs() < 0.2);
}
