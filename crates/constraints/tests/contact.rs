//! Finite-difference checks of Φ, J_Φ, J̇_Φ q̇ and the free coordinates along random smooth joint
//! trajectories on the LWR IV+ and the Panda, for the plane, the cylinder and the sphere.

use constraints::{
    ConstraintError, ConstraintWorkspace, ContactConstraint, Cylinder, Plane, Sphere, Surface, SurfacePoint,
};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::{LoadOptions, Model, Se3, Workspace};

fn repo(p: &str) -> String {
    format!("{}/../../{p}", env!("CARGO_MANIFEST_DIR"))
}

fn robots() -> Vec<(Model, &'static str)> {
    let opts = LoadOptions { mimic_as_independent: true, ..Default::default() };
    vec![
        (Model::from_urdf_file(repo("models/lwr4plus.urdf")).unwrap(), "lwr_tool_tip"),
        (Model::from_urdf_file_with(repo("tests/data/panda.urdf"), opts).unwrap(), "panda_hand_tcp"),
    ]
}

/// q(t) = q0 + a ∘ sin(w t + φ): smooth, with analytic q̇ and q̈.
struct Trajectory {
    q0: DVector<f64>,
    a: DVector<f64>,
    w: DVector<f64>,
    ph: DVector<f64>,
}

impl Trajectory {
    fn random(m: &Model, rng: &mut ChaCha8Rng) -> Self {
        let n = m.nv();
        let (lo, hi) = (m.lower_position_limits(), m.upper_position_limits());
        let q0 = DVector::from_fn(n, |i, _| {
            let (a, b) = if lo[i].is_finite() { (lo[i], hi[i]) } else { (-2.0, 2.0) };
            rng.random_range(a + 0.2 * (b - a)..b - 0.2 * (b - a))
        });
        Self {
            q0,
            a: DVector::from_fn(n, |_, _| rng.random_range(0.05..0.3)),
            w: DVector::from_fn(n, |_, _| rng.random_range(1.0..6.0)),
            ph: DVector::from_fn(n, |_, _| rng.random_range(0.0..std::f64::consts::TAU)),
        }
    }
    fn at(&self, t: f64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let n = self.q0.len();
        let q = DVector::from_fn(n, |i, _| self.q0[i] + self.a[i] * (self.w[i] * t + self.ph[i]).sin());
        let qd = DVector::from_fn(n, |i, _| self.a[i] * self.w[i] * (self.w[i] * t + self.ph[i]).cos());
        let qdd = DVector::from_fn(n, |i, _| {
            -self.a[i] * self.w[i] * self.w[i] * (self.w[i] * t + self.ph[i]).sin()
        });
        (q, qd, qdd)
    }
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let e = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    e / (1e-3 + b.iter().map(|y| y.abs()).fold(0.0, f64::max))
}

fn vee_rate(rp: &Matrix3<f64>, rm: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    // ω from R(t+h) R(t−h)ᵀ ≈ exp(2h[ω]×)
    let d = rp * rm.transpose();
    let s = (d - d.transpose()) * 0.5;
    Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)]) / (2.0 * h)
}

/// Snapshot of everything checked, at one time.
struct Snap {
    phi: f64,
    j_phi: DMatrix<f64>,
    j_phi_dot: DMatrix<f64>,
    jdqd_phi: f64,
    x_t: [f64; 2],
    j_x: DMatrix<f64>,
    jdqd_x: DVector<f64>,
    r: Matrix3<f64>,
    r_des: Matrix3<f64>,
    omega_des: Vector3<f64>,
    qd: DVector<f64>,
    qdd: DVector<f64>,
}

fn snap<S: Surface>(c: &ContactConstraint<S>, m: &Model, tr: &Trajectory, t: f64) -> Snap {
    let mut rws = Workspace::new(m);
    let mut ws = ConstraintWorkspace::new(m);
    let (q, qd, qdd) = tr.at(t);
    c.update(m, &mut rws, &mut ws, &q, &qd).unwrap();
    Snap {
        phi: ws.phi()[0],
        j_phi: ws.j_phi().clone(),
        j_phi_dot: ws.j_phi_dot().clone(),
        jdqd_phi: ws.j_phi_dot_qd()[0],
        x_t: [ws.x_tangential().x, ws.x_tangential().y],
        j_x: ws.j_x().clone(),
        jdqd_x: ws.j_x_dot_qd().clone(),
        r: ws.tool_pose().rotation,
        r_des: *ws.r_des(),
        omega_des: *ws.omega_des(),
        qd,
        qdd,
    }
}

fn check_along<S: Surface>(label: &str, c: &ContactConstraint<S>, m: &Model, tr: &Trajectory) {
    let h = 1e-5;
    let (s0, sp, sm) = (snap(c, m, tr, 0.0), snap(c, m, tr, h), snap(c, m, tr, -h));
    let tol = 1e-6;
    // Φ̇ = J_Φ q̇
    let phid = (sp.phi - sm.phi) / (2.0 * h);
    let e = rel(&[(&s0.j_phi * &s0.qd)[0]], &[phid]);
    assert!(e < tol, "{label}: Φ̇ vs J_Φ q̇: {e:e}");
    // d/dt(J_Φ q̇) − J_Φ q̈ = J̇_Φ q̇, and J̇_Φ against the difference of J_Φ
    let dd = ((&sp.j_phi * &sp.qd)[0] - (&sm.j_phi * &sm.qd)[0]) / (2.0 * h) - (&s0.j_phi * &s0.qdd)[0];
    let e = rel(&[s0.jdqd_phi], &[dd]);
    assert!(e < tol, "{label}: J̇_Φ q̇ {} vs FD {dd}: {e:e}", s0.jdqd_phi);
    let jd_fd = (&sp.j_phi - &sm.j_phi) / (2.0 * h);
    let e = rel(s0.j_phi_dot.as_slice(), jd_fd.as_slice());
    assert!(e < tol, "{label}: J̇_Φ vs FD: {e:e}");
    assert!(((&s0.j_phi_dot * &s0.qd)[0] - s0.jdqd_phi).abs() < 1e-12 * (1.0 + s0.jdqd_phi.abs()));
    // tangential coordinates: ẋ_t = J_t q̇, J̇_t q̇
    let xd: Vec<f64> = (0..2).map(|i| (sp.x_t[i] - sm.x_t[i]) / (2.0 * h)).collect();
    let jxqd = &s0.j_x * &s0.qd;
    let e = rel(&jxqd.as_slice()[0..2], &xd);
    assert!(e < tol, "{label}: ẋ_t vs J_t q̇: {e:e}");
    // rotational rows: J_ω q̇ = ω
    let w_fd = vee_rate(&sp.r, &sm.r, h);
    let e = rel(&jxqd.as_slice()[2..5], w_fd.as_slice());
    assert!(e < tol, "{label}: J_ω q̇ vs FD of R: {e:e}");
    // J̇_x q̇ (all five rows)
    let dd = (&sp.j_x * &sp.qd - &sm.j_x * &sm.qd) / (2.0 * h) - &s0.j_x * &s0.qdd;
    let e = rel(s0.jdqd_x.as_slice(), dd.as_slice());
    assert!(e < tol, "{label}: J̇_x q̇ vs FD: {e:e}\n{}\n{}", s0.jdqd_x, dd);
    // desired orientation turns at ω_des = W ṗ
    let wd_fd = vee_rate(&sp.r_des, &sm.r_des, h);
    let e = rel(s0.omega_des.as_slice(), wd_fd.as_slice());
    assert!(e < tol, "{label}: ω_des vs FD of R_des: {e:e}");
}

fn surfaces_near(p: Vector3<f64>, rng: &mut ChaCha8Rng) -> (Plane, Cylinder, Sphere) {
    let tilt = Rotation3::from_euler_angles(
        rng.random_range(-0.4..0.4),
        rng.random_range(-0.4..0.4),
        rng.random_range(-3.0..3.0),
    );
    let n = tilt * Vector3::z();
    let plane = Plane::from_point_normal(p - n * 0.03, n).unwrap();
    // cylinder: axis (local +Y) horizontal-ish, surface 2 cm below the tool, tool at β ≈ 0.3
    let r = 0.15;
    let rot = *tilt.matrix() * *Rotation3::from_euler_angles(0.0, 0.3, 0.0).matrix();
    let e_rho = rot * Vector3::new(1.0, 0.0, 0.0);
    let cyl = Cylinder::new(r, 1.0, Se3::new(rot, p - e_rho * (r + 0.02))).unwrap();
    let sph =
        Sphere::new(0.2, Se3::new(*tilt.matrix(), p - (tilt * Vector3::new(0.6, 0.0, 0.8)) * 0.21)).unwrap();
    (plane, cyl, sph)
}

#[test]
fn derivatives_match_finite_differences_on_every_surface() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for (m, tool) in robots() {
        for _ in 0..6 {
            let tr = Trajectory::random(&m, &mut rng);
            let mut ws = Workspace::new(&m);
            let p = rbd::frame_placement(&m, &mut ws, &tr.q0, m.frame_id(tool).unwrap()).unwrap().translation;
            let (plane, cyl, sph) = surfaces_near(p, &mut rng);
            let yaw = rng.random_range(-1.0..1.0);
            check_along("plane", &ContactConstraint::new(&m, tool, plane).unwrap().with_yaw(yaw), &m, &tr);
            check_along("cylinder", &ContactConstraint::new(&m, tool, cyl).unwrap().with_yaw(yaw), &m, &tr);
            check_along("sphere", &ContactConstraint::new(&m, tool, sph).unwrap().with_yaw(yaw), &m, &tr);
        }
    }
}

/// Surface derivatives alone: ∇φ = n, ∇²φ, ∇(u, v) and their Hessians against central differences.
fn check_surface_derivatives(s: &dyn Surface, p: Vector3<f64>) {
    let mut sp = SurfacePoint::default();
    s.query(&p, &mut sp).unwrap();
    let h = 1e-6;
    for k in 0..3 {
        let mut dp = Vector3::zeros();
        dp[k] = h;
        let (mut a, mut b) = (SurfacePoint::default(), SurfacePoint::default());
        s.query(&(p + dp), &mut a).unwrap();
        s.query(&(p - dp), &mut b).unwrap();
        let g = (a.phi - b.phi) / (2.0 * h);
        assert!((g - sp.normal[k]).abs() < 1e-7, "{}: ∂φ/∂p{k}", s.kind());
        let dn = (a.normal - b.normal) / (2.0 * h);
        assert!((dn - sp.hessian.column(k)).amax() < 1e-6, "{}: ∂n/∂p{k} vs ∇²φ", s.kind());
        let duv = (a.uv - b.uv) / (2.0 * h);
        assert!((duv - sp.duv_dp.column(k)).amax() < 1e-6, "{}: ∂uv/∂p{k}", s.kind());
        for c in 0..2 {
            let dg = (a.duv_dp.row(c) - b.duv_dp.row(c)).transpose() / (2.0 * h);
            assert!((dg - sp.d2uv_dp2[c].column(k)).amax() < 1e-5, "{}: ∂²uv[{c}]/∂p{k}", s.kind());
        }
    }
    // unit, orthonormal, right-handed frame; closest point on the normal line
    assert!((sp.normal.norm() - 1.0).abs() < 1e-12);
    assert!((sp.tangent_u.cross(&sp.tangent_v) - sp.normal).amax() < 1e-12, "{}: frame", s.kind());
    assert!((sp.closest + sp.normal * sp.phi - p).amax() < 1e-12, "{}: p = c + φ n", s.kind());
}

#[test]
fn surface_derivatives_and_curvatures() {
    let pose = Se3::from_xyz_rpy([0.3, -0.1, 0.5], [0.2, -0.5, 1.0]);
    let cyl = Cylinder::new(0.25, 0.5, pose).unwrap();
    let sph = Sphere::new(0.3, pose).unwrap();
    let plane = Plane::new(pose);
    let p = pose.transform_point(&Vector3::new(0.2, 0.1, -0.22));
    check_surface_derivatives(&cyl, p);
    check_surface_derivatives(&sph, p);
    check_surface_derivatives(&plane, p);
    // cylinder: curvature 1/r across the axis, 0 along it, on the surface
    let (on, n) = cyl.point_at(0.7, 0.1);
    let mut sp = SurfacePoint::default();
    cyl.query(&on, &mut sp).unwrap();
    assert!(sp.phi.abs() < 1e-12 && (sp.normal - n).amax() < 1e-12);
    let ev = sp.hessian.symmetric_eigenvalues();
    let mut ev: Vec<f64> = ev.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    assert!(ev[0].abs() < 1e-12 && ev[1].abs() < 1e-12 && (ev[2] - 4.0).abs() < 1e-12, "{ev:?}");
    assert!((sp.uv.x - 0.7).abs() < 1e-12 && (sp.uv.y - 0.1).abs() < 1e-12);
    // plane: ∇²φ = 0
    plane.query(&p, &mut sp).unwrap();
    assert_eq!(sp.hessian, Matrix3::zeros());
    // sphere: both curvatures 1/r on the surface
    let on = pose.transform_point(&(Vector3::new(0.3, 0.4, 0.5).normalize() * 0.3));
    sph.query(&on, &mut sp).unwrap();
    assert!((sp.hessian.trace() - 2.0 / 0.3).abs() < 1e-12);
}

#[test]
fn degenerate_points_are_typed_errors() {
    let pose = Se3::identity();
    let mut sp = SurfacePoint::default();
    let cyl = Cylinder::new(0.2, 0.5, pose).unwrap();
    let e = cyl.query(&Vector3::new(0.0, 0.1, 0.0), &mut sp).unwrap_err();
    assert!(matches!(e, ConstraintError::NormalUndefined { feature: "axis", .. }), "{e}");
    let e = cyl.query(&Vector3::new(0.3, 0.9, 0.0), &mut sp).unwrap_err();
    assert!(matches!(e, ConstraintError::OutsideSurface { .. }) && e.to_string().contains("0.9"), "{e}");
    let far = Cylinder::new(0.2, 0.5, pose).unwrap().with_max_distance(0.1);
    let e = far.query(&Vector3::new(0.5, 0.0, 0.0), &mut sp).unwrap_err();
    assert!(matches!(e, ConstraintError::TooFar { distance, .. } if (distance - 0.3).abs() < 1e-12), "{e}");
    let sph = Sphere::new(0.2, pose).unwrap();
    let e = sph.query(&Vector3::zeros(), &mut sp).unwrap_err();
    assert!(matches!(e, ConstraintError::NormalUndefined { feature: "centre", .. }), "{e}");
    let e = sph.query(&Vector3::new(0.0, 0.0, 0.3), &mut sp).unwrap_err();
    assert!(matches!(e, ConstraintError::CoordinateSingular { feature: "pole", .. }), "{e}");
    let e = Plane::new(pose).query(&Vector3::new(f64::NAN, 0.0, 0.0), &mut sp).unwrap_err();
    assert!(matches!(e, ConstraintError::NonFinite { what: "p", index: 0, .. }), "{e}");
    assert!(matches!(Cylinder::new(-1.0, 0.5, pose).unwrap_err(), ConstraintError::InvalidGeometry { .. }));
    assert!(matches!(Sphere::new(0.0, pose).unwrap_err(), ConstraintError::InvalidGeometry { .. }));
    assert!(matches!(
        Plane::from_point_normal(Vector3::zeros(), Vector3::zeros()).unwrap_err(),
        ConstraintError::InvalidGeometry { .. }
    ));
    // through the contact: non-finite joint state, unknown tool frame, wrong workspace
    let (m, tool) = robots().remove(0);
    let c = ContactConstraint::new(&m, tool, Plane::new(pose)).unwrap();
    let (mut rws, mut ws) = (Workspace::new(&m), ConstraintWorkspace::new(&m));
    let mut q = DVector::zeros(m.nv());
    q[2] = f64::NAN;
    let e = c.update(&m, &mut rws, &mut ws, &q, &DVector::zeros(m.nv())).unwrap_err();
    assert!(matches!(e, ConstraintError::Rbd(rbd::RbdError::NonFinite { what: "q", index: 2, .. })), "{e}");
    assert!(ContactConstraint::new(&m, "no_tool", Plane::new(pose)).is_err());
    let other = robots().remove(1).0;
    let mut ws_other = ConstraintWorkspace::new(&other);
    let e =
        c.update(&m, &mut rws, &mut ws_other, &DVector::zeros(m.nv()), &DVector::zeros(m.nv())).unwrap_err();
    assert!(matches!(e, ConstraintError::WorkspaceMismatch { .. }), "{e}");
}

#[test]
fn pressing_pose_has_zero_orientation_error() {
    // the tool exactly along −n with yaw 0 gives e_o = 0, and Φ is the tool height above the plane
    let (m, tool) = robots().remove(0);
    let mut rws = Workspace::new(&m);
    let q = DVector::from_vec(vec![0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0]);
    let x = rbd::frame_placement(&m, &mut rws, &q, m.frame_id(tool).unwrap()).unwrap();
    // a plane whose outward normal is −z_tool and whose u axis is x_tool, 1 cm below the tool point
    let z = x.rotation.column(2).into_owned();
    let xt = x.rotation.column(0).into_owned();
    let rot = Matrix3::from_columns(&[xt, (-z).cross(&xt), -z]);
    let plane = Plane::new(Se3::new(rot, x.translation + z * 0.01));
    let c = ContactConstraint::new(&m, tool, plane).unwrap();
    let mut ws = ConstraintWorkspace::new(&m);
    c.update(&m, &mut rws, &mut ws, &q, &DVector::zeros(7)).unwrap();
    assert!((ws.phi()[0] - 0.01).abs() < 1e-12, "Φ = {}", ws.phi()[0]);
    assert!(ws.orientation_error().amax() < 1e-12, "{}", ws.orientation_error());
}

#[test]
fn point_at_inverts_the_chart() {
    let pose = Se3::from_xyz_rpy([0.3, -0.1, 0.5], [0.2, -0.5, 1.0]);
    let surfaces: Vec<Box<dyn Surface>> = vec![
        Box::new(Plane::new(pose)),
        Box::new(Cylinder::new(0.25, 0.5, pose).unwrap()),
        Box::new(Sphere::new(0.3, pose).unwrap()),
    ];
    let mut sp = SurfacePoint::default();
    for s in &surfaces {
        let uv = nalgebra::Vector2::new(0.4, 0.2);
        let p = s.point_at(&uv).unwrap();
        s.query(&p, &mut sp).unwrap();
        assert!(sp.phi.abs() < 1e-12 && (sp.uv - uv).amax() < 1e-12, "{}: {:?}", s.kind(), sp.uv);
    }
}
