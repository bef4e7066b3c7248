//! The laws without a simulator: the contact force that eq. 14 predicts under each law's τ, with
//! an ideal rigid constraint and the exact model, against F_des; activation smoothness; errors.

use constraints::{ConstraintWorkspace, ContactConstraint, Cylinder, Plane, Surface};
use control::reference::{ForceProfile, Path, SurfaceTrajectory, TimeScaling};
use control::{
    Activated, ActivationConfig, ContactTask, ControlError, ControlInput, Controller, ConventionalController,
    ForceGains, HybridController, HybridOptions, ImpedanceController, ImpedanceGains,
};
use nalgebra::{DVector, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::{LoadOptions, Model, Se3, Workspace};

fn repo(p: &str) -> String {
    format!("{}/../../{p}", env!("CARGO_MANIFEST_DIR"))
}

struct Robot {
    model: Model,
    tool: &'static str,
    null: Vec<usize>,
    q0: DVector<f64>,
}

fn robots() -> Vec<Robot> {
    let opts = LoadOptions { mimic_as_independent: true, ..Default::default() };
    vec![
        Robot {
            model: Model::from_urdf_file(repo("models/lwr4plus.urdf")).unwrap(),
            tool: "lwr_tool_tip",
            null: vec![2],
            q0: DVector::from_vec(vec![0.1, 0.7, 0.1, -1.3, 0.1, 1.0, 0.2]),
        },
        Robot {
            model: Model::from_urdf_file_with(repo("tests/data/panda.urdf"), opts).unwrap(),
            tool: "panda_hand_tcp",
            null: vec![2, 7, 8],
            q0: DVector::from_vec(vec![0.1, 0.3, 0.1, -2.0, 0.1, 2.2, 0.5, 0.02, 0.02]),
        },
    ]
}

fn surfaces_at(r: &Robot) -> Vec<Box<dyn Surface>> {
    let mut ws = Workspace::new(&r.model);
    let x = rbd::frame_placement(&r.model, &mut ws, &r.q0, r.model.frame_id(r.tool).unwrap()).unwrap();
    let p = x.translation;
    // surfaces whose outward normal at the tool point is −z_tool (the tool presses along its axis)
    let n = -x.rotation.column(2).into_owned();
    let xt = x.rotation.column(0).into_owned();
    let plane = Plane::new(Se3::new(Matrix3::from_columns(&[xt, n.cross(&xt), n]), p));
    // a cylinder through the tool point with its axis (local +Y) along −y_tool and the tool on
    // the local +X side: e_ρ = n and e_β = a × n = x_tool there (zero orientation error)
    let ya = -x.rotation.column(1).into_owned();
    let rot = Matrix3::from_columns(&[n, ya, n.cross(&ya)]);
    let cyl = Cylinder::new(0.2, 0.6, Se3::new(rot, p - n * 0.2)).unwrap();
    vec![Box::new(plane), Box::new(cyl)]
}

/// A circle through the tool point's surface coordinates at q0 (x̃ = 0 at t = 0).
fn trajectory(s: &dyn Surface, r: &Robot) -> SurfaceTrajectory {
    let mut ws = Workspace::new(&r.model);
    let p = rbd::frame_placement(&r.model, &mut ws, &r.q0, r.model.frame_id(r.tool).unwrap())
        .unwrap()
        .translation;
    let mut sp = constraints::SurfacePoint::default();
    s.query(&p, &mut sp).unwrap();
    let sc = s.coordinate_scale();
    let (u, v) = (sp.uv.x * sc[0], sp.uv.y * sc[1]);
    let radius = 0.03;
    SurfaceTrajectory {
        path: Path::Circle { center: [u - radius, v], radius, phase: 0.0 },
        timing: TimeScaling::Cruise { t0: 0.0, ramp: 0.3, rate: 4.0 },
    }
}

/// Eq. 14: the pressing force predicted for torque τ at (q, q̇), with an ideal rigid constraint
/// and the exact model: F̂_Φ = Λ_Φ (J_Φ M⁻¹ (τ − g − C q̇) + J̇_Φ q̇) − Λ_Φ J_Φ M⁻¹ J_ẋᵀ F_ẋ^ext is
/// the force along J_Φ = nᵀJ_p (outward), so the pressing force is −F̂_Φ.
fn predicted_force(
    r: &Robot,
    s: &dyn Surface,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
    f_x_ext: Option<&DVector<f64>>,
) -> f64 {
    let m = &r.model;
    let mut ws = Workspace::new(m);
    let minv = rbd::cholesky::mass_matrix_inverse(m, &mut ws, q).unwrap().clone();
    let c = rbd::coriolis_matrix(m, &mut ws, q, qd).unwrap().clone();
    let g = rbd::generalized_gravity(m, &mut ws, q).unwrap().clone();
    // the constraint of the same surface (a fresh copy through the public API)
    let contact = ContactConstraint::new(m, r.tool, BoxRef(s)).unwrap();
    let mut cws = ConstraintWorkspace::new(m);
    contact.update(m, &mut ws, &mut cws, q, qd).unwrap();
    let jphi = cws.j_phi().row(0).transpose();
    let w = &minv * &jphi;
    let lam = 1.0 / jphi.dot(&w);
    let mut rhs = tau - &g - &c * qd;
    if let Some(fx) = f_x_ext {
        rhs -= cws.j_x().transpose() * fx;
    }
    -lam * (w.dot(&rhs) + cws.j_phi_dot_qd()[0])
}

/// A borrowed surface as a Surface (for the reference computation).
#[derive(Debug)]
struct BoxRef<'a>(&'a dyn Surface);
impl Surface for BoxRef<'_> {
    fn query(&self, p: &Vector3<f64>, out: &mut constraints::SurfacePoint) -> constraints::Result<()> {
        self.0.query(p, out)
    }
    fn coordinate_scale(&self) -> [f64; 2] {
        self.0.coordinate_scale()
    }
    fn kind(&self) -> &'static str {
        self.0.kind()
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Law {
    Hybrid,
    Ablated,
    Conventional,
}

fn make(law: Law, r: &Robot, s: Box<dyn Surface>) -> Box<dyn Controller> {
    let traj = trajectory(s.as_ref(), r);
    let task = ContactTask::new(&r.model, r.tool, s, &r.null).unwrap();
    let gains = ImpedanceGains::paper_simulation();
    let f = ForceProfile::constant(10.0);
    match law {
        Law::Hybrid => {
            Box::new(HybridController::new(task, gains, traj, f, HybridOptions::default()).unwrap())
        }
        Law::Ablated => {
            let o = HybridOptions { ablate_velocity_term: true, ..Default::default() };
            Box::new(HybridController::new(task, gains, traj, f, o).unwrap())
        }
        Law::Conventional => {
            Box::new(ConventionalController::new(task, gains, traj, f, ForceGains::none()).unwrap())
        }
    }
}

fn random_near(r: &Robot, rng: &mut ChaCha8Rng) -> DVector<f64> {
    DVector::from_fn(r.model.nv(), |i, _| r.q0[i] + rng.random_range(-0.05..0.05))
}

#[test]
fn proposed_law_tracks_the_desired_force_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for r in robots() {
        for s in surfaces_at(&r) {
            let kind = s.kind();
            let s2: Vec<Box<dyn Surface>> =
                surfaces_at(&r).into_iter().filter(|x| x.kind() == kind).collect();
            let mut law = make(Law::Hybrid, &r, s);
            let n = r.model.nv();
            let mut tau = DVector::zeros(n);
            for k in 0..20 {
                let q = random_near(&r, &mut rng);
                let qd = DVector::from_fn(n, |_, _| rng.random_range(-1.5..1.5));
                let fx = DVector::from_fn(5, |_, _| rng.random_range(-3.0..3.0));
                let with_ext = k % 2 == 1;
                let inp = ControlInput {
                    f_x_ext: with_ext.then_some(&fx),
                    ..ControlInput::new(0.01 * k as f64, &q, &qd)
                };
                law.step(&inp, &mut tau).unwrap();
                let f_hat = predicted_force(&r, s2[0].as_ref(), &q, &qd, &tau, with_ext.then_some(&fx));
                assert!((f_hat - 10.0).abs() < 1e-9, "{kind} n={n}: eq. 14 predicts {f_hat} N, F_des = 10 N");
            }
        }
    }
}

/// The signed error (N) of the pressing force that eq. 14 predicts under `law`'s τ at (q, q̇)
/// and t = 0, on surface `si` of [`surfaces_at`] (0: plane, 1: cylinder), against F_des = 10 N.
fn force_error(law: Law, r: &Robot, si: usize, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    let mut ctrl = make(law, r, surfaces_at(r).remove(si));
    let s_ref = surfaces_at(r).remove(si);
    let mut tau = DVector::zeros(r.model.nv());
    ctrl.step(&ControlInput::new(0.0, q, qd), &mut tau).unwrap();
    predicted_force(r, s_ref.as_ref(), q, qd, &tau, None) - 10.0
}

#[test]
fn velocity_term_errors_are_quadratic_in_qd() {
    // the errors are exact polynomials in q̇ (measured ratios 4 and 2 to ≈ 1e-12)
    const RTOL: f64 = 1e-6;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for r in robots() {
        let n = r.model.nv();
        for si in 0..2 {
            for _ in 0..3 {
                let q = random_near(&r, &mut rng);
                let qd = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
                let err = |law: Law, s: f64| force_error(law, &r, si, &q, &(&qd * s));
                let ctx = format!("n={n} surface {si} q̇={:.3?}", qd.as_slice());
                // the proposed law is exact at every speed
                for s in [0.0, 1.0, 2.0, 4.0] {
                    let e = err(Law::Hybrid, s);
                    assert!(e.abs() < 1e-9, "{ctx}: proposed law at {s} q̇: {e} N");
                }
                // the ablation drops Λ_Φ (J_Φ M⁻¹ C − J̇_Φ) q̇ (eq. 19), quadratic in q̇: its error
                // is zero at rest and four times larger when q̇ doubles
                let (a0, a1, a2) = (err(Law::Ablated, 0.0), err(Law::Ablated, 1.0), err(Law::Ablated, 2.0));
                assert!(a0.abs() < 1e-9, "{ctx}: ablated law at rest: {a0} N");
                assert!(a1.abs() > 1e-3, "{ctx}: the velocity term must matter: {a1} N");
                assert!(
                    (a2 - 4.0 * a1).abs() < RTOL * (4.0 * a1).abs(),
                    "{ctx}: ablated err(2q̇) {a2} vs 4 err(q̇) {a1}"
                );
                // the conventional law lacks the coupling too, so its error has a q̇-free part (x̃)
                // and a linear part (D x̃̇ through J_Φ M⁻¹ J_ẋᵀ); the even part in q̇ is the
                // quadratic one: ×4 when q̇ doubles, and the same velocity term the ablation drops
                let c0 = err(Law::Conventional, 0.0);
                let even = |s: f64| err(Law::Conventional, s) + err(Law::Conventional, -s) - 2.0 * c0;
                let odd = |s: f64| err(Law::Conventional, s) - err(Law::Conventional, -s);
                let (e1, e2) = (even(1.0), even(2.0));
                assert!(
                    (e2 - 4.0 * e1).abs() < RTOL * (4.0 * e1).abs(),
                    "{ctx}: conventional even part {e2} vs 4 × {e1}"
                );
                assert!(
                    (0.5 * e1 - a1).abs() < RTOL * a1.abs(),
                    "{ctx}: conventional quadratic part {} vs ablated {a1}",
                    0.5 * e1
                );
                let (o1, o2) = (odd(1.0), odd(2.0));
                assert!(
                    (o2 - 2.0 * o1).abs() < RTOL * (2.0 * o1).abs() + 1e-9,
                    "{ctx}: conventional odd part {o2} vs 2 × {o1}"
                );
            }
        }
    }
}

#[test]
fn activation_keeps_the_torque_continuous() {
    let r = robots().remove(0);
    let n = r.model.nv();
    let traj = trajectory(surfaces_at(&r).remove(0).as_ref(), &r);
    let imp_task = ContactTask::new(&r.model, r.tool, surfaces_at(&r).remove(0), &r.null).unwrap();
    let imp = ImpedanceController::new(imp_task, ImpedanceGains::paper_simulation(), traj, -0.002).unwrap();
    let hyb_task = ContactTask::new(&r.model, r.tool, surfaces_at(&r).remove(0), &r.null).unwrap();
    let hyb = HybridController::new(
        hyb_task,
        ImpedanceGains::paper_simulation(),
        traj,
        ForceProfile::constant(10.0),
        HybridOptions::default(),
    )
    .unwrap();
    let cfg = ActivationConfig { phi_on: -1.0, phi_off: -1.0, ..Default::default() }; // force-triggered only
    let mut ctrl = Activated::new(imp, hyb, cfg).unwrap();
    let (mut tau, mut last) = (DVector::zeros(n), DVector::zeros(n));
    let mut max_jump: f64 = 0.0;
    let mut saw_full = false;
    let dt = 1e-3;
    for k in 0..700 {
        let t = k as f64 * dt;
        // a slow joint motion and a measured force that rises at t = 0.1 s and drops at t = 0.4 s
        let q = DVector::from_fn(n, |i, _| r.q0[i] + 0.01 * (t * (1.0 + i as f64)).sin());
        let qd = DVector::from_fn(n, |i, _| 0.01 * (1.0 + i as f64) * (t * (1.0 + i as f64)).cos());
        let f = if (0.1..0.4).contains(&t) { 10.0 } else { 0.0 };
        ctrl.step(&ControlInput::new(t, &q, &qd).with_f_phi_ext(f), &mut tau).unwrap();
        if k > 0 {
            max_jump = max_jump.max((&tau - &last).amax());
        }
        saw_full |= ctrl.diagnostics().activation == 1.0;
        last.copy_from(&tau);
    }
    assert!(saw_full, "the activation must reach 1");
    assert!(ctrl.activation() == 0.0, "and return to 0 after release");
    // the two laws differ by O(10 Nm) here; over 200 ticks the blend moves by ≤ 1.875/200 per tick
    assert!(max_jump < 0.5, "per-tick torque change {max_jump} Nm");
}

#[test]
fn singular_extended_jacobian_and_bad_inputs_are_typed_errors() {
    let r = robots().remove(0);
    let n = r.model.nv();
    // A3 (joint 4) never moves in the LWR's self-motion: J̄ with J₂ = e₄ᵀ is singular
    let traj = trajectory(surfaces_at(&r).remove(0).as_ref(), &r);
    let task = ContactTask::new(&r.model, r.tool, surfaces_at(&r).remove(0), &[3]).unwrap();
    let mut law = HybridController::new(
        task,
        ImpedanceGains::paper_simulation(),
        traj,
        ForceProfile::constant(10.0),
        HybridOptions::default(),
    )
    .unwrap();
    let (q, qd, mut tau) = (r.q0.clone(), DVector::zeros(n), DVector::zeros(n));
    let e = law.step(&ControlInput::new(0.0, &q, &qd), &mut tau).unwrap_err();
    // the projector layer's singular J̄ in the user's terms, at the tick's t and q
    assert!(
        matches!(e, ControlError::SingularConfiguration { what: "extended Jacobian J̄", t: 0.0, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("null-space joints"), "{e}");
    let mut law = make(Law::Hybrid, &r, surfaces_at(&r).remove(0));
    let mut bad = q.clone();
    bad[1] = f64::NAN;
    let e = law.step(&ControlInput::new(0.0, &bad, &qd), &mut tau).unwrap_err();
    assert!(matches!(e, ControlError::NonFinite { what: "q", index: 1, .. }), "{e}");
    let e = law.step(&ControlInput::new(0.0, &q, &qd).with_f_phi_ext(f64::INFINITY), &mut tau).unwrap_err();
    assert!(matches!(e, ControlError::NonFinite { what: "f_phi_ext", .. }), "{e}");
    let short = DVector::zeros(3);
    let e = law.step(&ControlInput::new(0.0, &q, &short), &mut tau).unwrap_err();
    assert!(matches!(e, ControlError::DimensionMismatch { what: "qd", .. }), "{e}");
    assert!(ContactTask::new(&r.model, r.tool, surfaces_at(&r).remove(0), &[2, 3]).is_err());
    assert!(ImpedanceGains { k_trans: -1.0, ..ImpedanceGains::paper_simulation() }.validate().is_err());
}

#[test]
fn a_measured_tool_force_enters_eq_19_like_its_generalized_forces() {
    // f_tool_ext is mapped to F̄ = Aᵀ J_pᵀ f; giving its x and v parts explicitly must give the same τ
    let r = robots().remove(0);
    let n = r.model.nv();
    let mk = || {
        let s = surfaces_at(&r).remove(1);
        let traj = trajectory(s.as_ref(), &r);
        let task = ContactTask::new(&r.model, r.tool, s, &r.null).unwrap();
        HybridController::new(
            task,
            ImpedanceGains::paper_simulation(),
            traj,
            ForceProfile::constant(10.0),
            HybridOptions::default(),
        )
        .unwrap()
    };
    let (mut a, mut b) = (mk(), mk());
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let q = random_near(&r, &mut rng);
    let qd = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
    let f = Vector3::new(2.0, -1.5, -9.0);
    let (mut ta, mut tb) = (DVector::zeros(n), DVector::zeros(n));
    a.step(&ControlInput::new(0.1, &q, &qd).with_f_tool_ext(f), &mut ta).unwrap();
    // the same quantities from the task of the first law
    let ext = a.task().extended();
    let mut ws = Workspace::new(&r.model);
    let j = rbd::frame_jacobian(&r.model, &mut ws, &q, r.model.frame_id(r.tool).unwrap()).unwrap().clone();
    let jpt_f = DVector::from_fn(n, |k, _| j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z);
    let fbar = ext.a_mat().transpose() * jpt_f;
    let fx = DVector::from_fn(5, |i, _| fbar[1 + i]);
    let fv = DVector::from_fn(n - 6, |i, _| fbar[6 + i]);
    b.step(&ControlInput::new(0.1, &q, &qd).with_f_x_ext(&fx).with_f_v_ext(&fv), &mut tb).unwrap();
    assert!((&ta - &tb).amax() < 1e-9 * (1.0 + ta.amax()), "{ta} vs {tb}");
    // an estimated external joint torque τ^ext = −J_pᵀ f (e.g. from the momentum observer) too
    let tau_ext = DVector::from_fn(n, |k, _| -(j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z));
    let mut d = mk();
    let mut td = DVector::zeros(n);
    d.step(&ControlInput::new(0.1, &q, &qd).with_tau_ext(&tau_ext), &mut td).unwrap();
    assert!((&ta - &td).amax() < 1e-9 * (1.0 + ta.amax()), "{ta} vs {td}");
    // and it matters: without it the torque differs
    let mut c = mk();
    let mut tc = DVector::zeros(n);
    c.step(&ControlInput::new(0.1, &q, &qd), &mut tc).unwrap();
    assert!((&ta - &tc).amax() > 1e-3);
}
