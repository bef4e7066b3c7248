//! Integrator invariants: energy conservation of the rigid and flexible plants with control and
//! damping off, and the observed convergence orders of RK4 and of the semi-implicit scheme.

mod common;
use common::*;
use lwr_sim::*;
use nalgebra::DVector;

/// Rigid joints, no contact, no control.
fn rigid_free() -> PlantConfig {
    let mut c = PlantConfig {
        joints: JointsConfig::Rigid {},
        contact: ContactConfig::None {},
        ..PlantConfig::default()
    };
    c.rates.integrator = Integrator::Rk4;
    c
}

/// Flexible joints without damping, friction or torque loop (τ_m = τ_d = 0), no contact.
fn flexible_free() -> PlantConfig {
    let mut c = PlantConfig { contact: ContactConfig::None {}, ..PlantConfig::default() };
    if let JointsConfig::Flexible(f) = &mut c.joints {
        f.d = PerJoint::All(0.0);
    }
    c.friction.enabled = false;
    c.torque_loop.enabled = false;
    c.rates.integrator = Integrator::Rk4;
    c
}

fn moving_state(sim: &mut Simulator<constraints::Plane>) -> PlantState {
    let mut s = sim.equilibrium_state(&q_work()).unwrap();
    s.qd = DVector::from_vec(vec![0.8, -0.6, 1.0, 0.7, -1.2, 1.5, 2.0]);
    s.theta_dot = s.qd.clone();
    s
}

/// Relative energy drift max_t |E(t) − E(0)| / |E(0)| over `ticks` control ticks.
fn energy_drift(cfg: PlantConfig, ticks: usize) -> (f64, f64) {
    let m = lwr();
    let n = m.nv();
    let mut sim = Simulator::new(m, TOOL, plane_at(-10.0), cfg).unwrap();
    let s = moving_state(&mut sim);
    let mut ctrl = Zero(n);
    let mut log = Log::with_capacity(n, ticks);
    sim.start(&mut ctrl, &s).unwrap();
    let e0 = sim.energy().unwrap().total();
    let mut drift: f64 = 0.0;
    for _ in 0..ticks {
        sim.tick(&mut ctrl, &mut log).unwrap();
        drift = drift.max((sim.energy().unwrap().total() - e0).abs() / e0.abs());
    }
    (drift, e0)
}

#[test]
fn rigid_energy_drift_below_1e_minus_6_over_one_second() {
    let (drift, e0) = energy_drift(rigid_free(), 1000);
    eprintln!("rigid: E0 = {e0} J, relative drift over 1 s = {drift:e}");
    assert!(drift < 1e-6, "relative energy drift {drift:e}");
}

#[test]
fn flexible_energy_stays_bounded() {
    let (drift, e0) = energy_drift(flexible_free(), 1000);
    eprintln!("flexible: E0 = {e0} J, relative drift over 1 s = {drift:e}");
    assert!(drift < 1e-4, "relative energy drift {drift:e}");
}

/// Final state after `ticks` control ticks at integrator rate `hz`.
fn final_state(cfg: &PlantConfig, hz: u32, ticks: usize) -> DVector<f64> {
    let m = lwr();
    let n = m.nv();
    let mut cfg = cfg.clone();
    cfg.rates.integrator_hz = Some(hz);
    let mut sim = Simulator::new(m, TOOL, plane_at(-10.0), cfg).unwrap();
    let s = moving_state(&mut sim);
    let mut ctrl = Zero(n);
    let mut log = Log::with_capacity(n, ticks);
    sim.start(&mut ctrl, &s).unwrap();
    for _ in 0..ticks {
        sim.tick(&mut ctrl, &mut log).unwrap();
    }
    let st = sim.state();
    let mut v: Vec<f64> = st.q.iter().chain(st.qd.iter()).copied().collect();
    if sim.params().flexible {
        v.extend(st.theta.iter().chain(st.theta_dot.iter()));
    }
    DVector::from_vec(v)
}

/// Errors of `cfg` at `base_hz` × each of `factors` against `reference` at 32 × `base_hz` (all
/// states, and q only), and the observed orders between successive factors.
fn orders_against(
    cfg: &PlantConfig,
    reference: &PlantConfig,
    base_hz: u32,
    factors: &[u32],
    ticks: usize,
) -> ([Vec<f64>; 2], [Vec<f64>; 2]) {
    let reference = final_state(reference, base_hz * 32, ticks);
    let diffs: Vec<DVector<f64>> =
        factors.iter().map(|&f| final_state(cfg, base_hz * f, ticks) - &reference).collect();
    let all: Vec<f64> = diffs.iter().map(|d| d.amax()).collect();
    let q_only: Vec<f64> = diffs.iter().map(|d| d.rows(0, 7).amax()).collect();
    let order = |e: &Vec<f64>| e.windows(2).map(|w| (w[0] / w[1]).log2()).collect::<Vec<f64>>();
    let orders = [order(&all), order(&q_only)];
    ([all, q_only], orders)
}

/// Errors of `cfg` (RK4) at `base_hz` × 1, 2, 4 against itself at 32 × `base_hz`, and the orders.
fn observed_orders(cfg: &PlantConfig, base_hz: u32, ticks: usize) -> ([Vec<f64>; 2], [Vec<f64>; 2]) {
    orders_against(cfg, cfg, base_hz, &[1, 2, 4], ticks)
}

#[test]
fn rk4_converges_at_fourth_order() {
    // rigid plant: smooth, so large steps keep the errors above round-off (control and torque
    // ticks lowered to 100 Hz, no control); 1 s from 400 Hz
    let mut rigid = rigid_free();
    rigid.rates = RatesConfig {
        control_hz: 100,
        torque_loop_hz: 100,
        integrator_hz: Some(400),
        integrator: Integrator::Rk4,
    };
    let (errs, orders) = observed_orders(&rigid, 400, 100);
    eprintln!("rigid 400-1600 Hz: errors {:?}, observed orders {:?}", errs[0], orders[0]);
    for p in &orders[0] {
        assert!((*p - 4.0).abs() < 0.2, "rigid observed order {p}");
    }
    // flexible plant at the default 6 kHz: the undamped J7 link mode (3.8e3 rad/s, h·ω = 0.63)
    // is pre-asymptotic in q̇, the configuration q converges at order 4
    let (errs, orders) = observed_orders(&flexible_free(), 6000, 50);
    eprintln!(
        "flexible 6-24 kHz: errors {:?} (q only {:?}), orders {:?} (q only {:?})",
        errs[0], errs[1], orders[0], orders[1]
    );
    for p in &orders[1] {
        assert!((*p - 4.0).abs() < 0.3, "flexible (q) observed order {p}");
    }
    // flexible plant from 24 kHz: every state converges at order 4
    let (errs, orders) = observed_orders(&flexible_free(), 24000, 20);
    eprintln!("flexible 24-96 kHz: errors {:?}, observed orders {:?}", errs[0], orders[0]);
    for p in &orders[0] {
        assert!((*p - 4.0).abs() < 0.2, "flexible observed order {p}");
    }
}

// ---- the semi-implicit scheme ----

fn semi(mut c: PlantConfig) -> PlantConfig {
    c.rates.integrator = Integrator::SemiImplicit;
    c.rates.integrator_hz = None;
    c
}

#[test]
fn semi_implicit_energy_drift_over_one_second() {
    // rigid joints: symplectic Euler in (q, q̇) with M and C q̇ + g explicit (6 kHz default):
    // the energy error oscillates, it does not grow
    let (drift, e0) = energy_drift(semi(rigid_free()), 1000);
    eprintln!("semi-implicit rigid (6 kHz): E0 = {e0} J, relative drift over 1 s = {drift:e}");
    assert!(drift < 2e-2, "relative energy drift {drift:e}");
    // flexible joints without damping: the implicit springs dissipate the modes that one 3 kHz
    // step does not resolve (J7's link mode, h·ω ≈ 1.2), so the energy decays a little
    let (drift, e0) = energy_drift(semi(flexible_free()), 1000);
    eprintln!("semi-implicit flexible (3 kHz): E0 = {e0} J, relative drift over 1 s = {drift:e}");
    assert!(drift < 2e-3, "relative energy drift {drift:e}");
}

/// Errors of the semi-implicit scheme at `base_hz` × 1, 2, 4, 8 against RK4 at 32 × `base_hz`
/// (all states, and q only), and the observed orders.
fn semi_orders(cfg: &PlantConfig, base_hz: u32, ticks: usize) -> ([Vec<f64>; 2], [Vec<f64>; 2]) {
    let mut rk = cfg.clone();
    rk.rates.integrator = Integrator::Rk4;
    orders_against(&semi(cfg.clone()), &rk, base_hz, &[1, 2, 4, 8], ticks)
}

#[test]
fn semi_implicit_converges_at_first_order() {
    // rigid plant, 1 kHz control and torque ticks (no control), 0.1 s from 6 kHz (the free
    // 7-link pendulum is chaotic: over 1 s a first-order error is amplified out of the
    // asymptotic range)
    let mut rigid = rigid_free();
    rigid.rates = RatesConfig {
        control_hz: 1000,
        torque_loop_hz: 1000,
        integrator_hz: None,
        integrator: Integrator::SemiImplicit,
    };
    let (errs, orders) = semi_orders(&rigid, 6000, 100);
    eprintln!("semi-implicit rigid 6-48 kHz: errors {:?}, observed orders {:?}", errs[0], orders[0]);
    for p in &orders[0] {
        assert!((*p - 1.0).abs() < 0.15, "rigid observed order {p}");
    }
    // flexible plant from the default 3 kHz, 50 ms
    let (errs, orders) = semi_orders(&flexible_free(), 3000, 50);
    eprintln!(
        "semi-implicit flexible 3-24 kHz: errors {:?} (q only {:?}), orders {:?} (q only {:?})",
        errs[0], errs[1], orders[0], orders[1]
    );
    for p in &orders[1] {
        assert!((*p - 1.0).abs() < 0.3, "flexible (q) observed order {p}");
    }
}
