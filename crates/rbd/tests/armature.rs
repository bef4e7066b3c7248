//! The joint armature (`Model::with_armature`) in every algorithm, on seeded random states with
//! a random nonzero armature: RNEA = M q̈ + C q̇ + g, M − CRBA without armature = diag(a), ABA
//! inverts RNEA, both M⁻¹ equal inv(M), Ṁ = C + Cᵀ, T = ½ q̇ᵀ M q̇ and dE/dt = q̇ᵀ τ, the fused
//! pass equals the single algorithms, and the validation errors. Pinocchio's own armature is
//! the root test `tests/armature_fixture.rs`.

mod common;

use common::{States, models, rel};
use nalgebra::{DMatrix, DVector};
use rbd::{Model, RbdError, Workspace};

const N_STATES: usize = 8;

/// Every sweep model with a random armature in (0.01, 0.5) per joint, its armature-free twin
/// and a state generator.
fn sweep(mut f: impl FnMut(&str, &Model, &Model, &mut Workspace, &mut States)) {
    for (k, (name, plain)) in models().into_iter().enumerate() {
        let mut st = States::new(2000 + k as u64);
        let a: Vec<f64> = st.v(plain.nv(), 1.0).iter().map(|x| 0.01 + 0.245 * (x + 1.0)).collect();
        let m = plain.with_armature(&a).unwrap();
        assert_eq!(m.armature().as_slice(), &a[..]);
        let mut ws = Workspace::new(&m);
        for _ in 0..N_STATES {
            f(name, &m, &plain, &mut ws, &mut st);
        }
    }
}

#[test]
fn mass_matrix_is_crba_plus_diag_armature() {
    sweep(|name, m, plain, ws, st| {
        let q = st.q(m);
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        let mut wp = Workspace::new(plain);
        let mp = rbd::crba(plain, &mut wp, &q).unwrap();
        let diff = &mm - mp;
        let want = DMatrix::from_diagonal(m.armature());
        assert!(rel(diff.as_slice(), want.as_slice()) < 1e-14, "{name}: M − M_plain vs diag(a)");
        // the fused pass gives the same M, C q̇ + g and g
        let qd = st.v(m.nv(), 2.0);
        let nle = rbd::nonlinear_effects(m, ws, &q, &qd).unwrap().clone();
        let g = rbd::generalized_gravity(m, ws, &q).unwrap().clone();
        rbd::compute_all_terms(m, ws, &q, &qd).unwrap();
        assert!(rel(ws.mass_matrix().as_slice(), mm.as_slice()) < 1e-13, "{name}: terms M");
        assert!(rel(ws.nonlinear_effects().as_slice(), nle.as_slice()) < 1e-13, "{name}: terms nle");
        assert!(rel(ws.gravity_torques().as_slice(), g.as_slice()) < 1e-13, "{name}: terms g");
        // C and g do not depend on a constant armature
        let c = rbd::coriolis_matrix(m, ws, &q, &qd).unwrap().clone();
        let cp = rbd::coriolis_matrix(plain, &mut wp, &q, &qd).unwrap();
        assert!(rel(c.as_slice(), cp.as_slice()) < 1e-15, "{name}: C unchanged");
        let gp = rbd::generalized_gravity(plain, &mut wp, &q).unwrap();
        assert!(rel(g.as_slice(), gp.as_slice()) < 1e-15, "{name}: g unchanged");
    });
}

#[test]
fn rnea_equals_m_qdd_plus_c_qd_plus_g() {
    sweep(|name, m, _, ws, st| {
        let (q, qd, qdd) = (st.q(m), st.v(m.nv(), 2.0), st.v(m.nv(), 5.0));
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        let c = rbd::coriolis_matrix(m, ws, &q, &qd).unwrap().clone();
        let g = rbd::generalized_gravity(m, ws, &q).unwrap().clone();
        let tau = rbd::rnea(m, ws, &q, &qd, &qdd).unwrap().clone();
        let e = rel(tau.as_slice(), (&mm * &qdd + &c * &qd + &g).as_slice());
        assert!(e < 1e-12, "{name}: RNEA vs M qdd + C qd + g: {e:e}");
        // with external wrenches too: the armature term is the same
        let zero = vec![rbd::Force::zero(); m.nv()];
        let te = rbd::rnea_with_external_forces(m, ws, &q, &qd, &qdd, &zero).unwrap();
        assert!(rel(te.as_slice(), tau.as_slice()) < 1e-15, "{name}: RNEA with f_ext = 0");
        // columns of M from RNEA
        for i in 0..m.nv() {
            let ei = DVector::from_fn(m.nv(), |k, _| if k == i { 1.0 } else { 0.0 });
            let col = rbd::rnea(m, ws, &q, &DVector::zeros(m.nv()), &ei).unwrap() - &g;
            let e = rel(col.as_slice(), mm.column(i).clone_owned().as_slice());
            assert!(e < 1e-12, "{name}: M column {i} vs RNEA: {e:e}");
        }
    });
}

#[test]
fn aba_inverts_rnea_and_equals_cholesky() {
    sweep(|name, m, plain, ws, st| {
        let (q, qd, tau) = (st.q(m), st.v(m.nv(), 2.0), st.v(m.nv(), 20.0));
        let qdd = rbd::aba(m, ws, &q, &qd, &tau).unwrap().clone();
        let back = rbd::rnea(m, ws, &q, &qd, &qdd).unwrap();
        assert!(rel(back.as_slice(), tau.as_slice()) < 1e-10, "{name}: RNEA(ABA(τ)) = τ");
        let qdd_chol = rbd::cholesky::forward_dynamics(m, ws, &q, &qd, &tau).unwrap();
        assert!(rel(qdd_chol.as_slice(), qdd.as_slice()) < 1e-10, "{name}: ABA vs LTL");
        // the armature must matter: the armature-free model accelerates differently
        let mut wp = Workspace::new(plain);
        let qdd_plain = rbd::aba(plain, &mut wp, &q, &qd, &tau).unwrap();
        assert!(rel(qdd_plain.as_slice(), qdd.as_slice()) > 1e-3, "{name}: armature has no effect");
    });
}

#[test]
fn both_inverses_equal_inv_m() {
    sweep(|name, m, _, ws, st| {
        let q = st.q(m);
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        let dense = mm.clone().cholesky().expect("M positive definite").inverse();
        let aba_inv = rbd::mass_matrix_inverse(m, ws, &q).unwrap().clone();
        assert!(rel(aba_inv.as_slice(), dense.as_slice()) < 1e-10, "{name}: ABA M⁻¹ vs inv(M)");
        let chol_inv = rbd::cholesky::mass_matrix_inverse(m, ws, &q).unwrap().clone();
        assert!(rel(chol_inv.as_slice(), dense.as_slice()) < 1e-10, "{name}: LTL M⁻¹ vs inv(M)");
        // the factor after compute_all_terms and its getter
        let qd = st.v(m.nv(), 1.0);
        rbd::compute_all_terms(m, ws, &q, &qd).unwrap();
        rbd::cholesky::factor(m, ws).unwrap();
        let got = rbd::get_mass_matrix_inverse(m, ws).unwrap();
        assert!(rel(got.as_slice(), dense.as_slice()) < 1e-10, "{name}: terms M⁻¹ vs inv(M)");
    });
}

#[test]
fn mdot_equals_c_plus_ct() {
    sweep(|name, m, _, ws, st| {
        let (q, qd) = (st.q(m), st.v(m.nv(), 2.0));
        let h = 1e-6;
        let mp = rbd::crba(m, ws, &(&q + &qd * h)).unwrap().clone();
        let mm = rbd::crba(m, ws, &(&q - &qd * h)).unwrap().clone();
        let mdot = (mp - mm) / (2.0 * h);
        let c = rbd::coriolis_matrix(m, ws, &q, &qd).unwrap();
        let e = rel((c + c.transpose()).as_slice(), mdot.as_slice());
        assert!(e < 1e-7, "{name}: Mdot vs C + C^T: {e:e}");
    });
}

#[test]
fn kinetic_energy_and_power_balance() {
    sweep(|name, m, _, ws, st| {
        let (q, qd, tau) = (st.q(m), st.v(m.nv(), 1.5), st.v(m.nv(), 10.0));
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        let t = rbd::kinetic_energy(m, ws, &q, &qd).unwrap();
        assert!((t - 0.5 * qd.dot(&(&mm * &qd))).abs() < 1e-12 * (1.0 + t), "{name}: T = ½ q̇ᵀ M q̇");
        let qdd = rbd::aba(m, ws, &q, &qd, &tau).unwrap().clone();
        let mut energy = |s: f64| {
            let qs = &q + &qd * s + &qdd * (0.5 * s * s);
            let qds = &qd + &qdd * s;
            rbd::kinetic_energy(m, ws, &qs, &qds).unwrap() + rbd::potential_energy(m, ws, &qs).unwrap()
        };
        let mut d = |h: f64| (energy(h) - energy(-h)) / (2.0 * h);
        let h = 1e-4;
        let de = (4.0 * d(h / 2.0) - d(h)) / 3.0;
        let p = qd.dot(&tau);
        assert!((de - p).abs() < 1e-6 * (1.0 + p.abs()), "{name}: dE/dt {de} vs qd·τ {p}");
    });
}

#[test]
fn armature_makes_a_massless_joint_invertible() {
    // a joint whose subtree has no inertia about its axis is singular without armature
    let urdf = r#"<robot name="r"><link name="base"/>
      <link name="l"><inertial><mass value="1"/><origin xyz="0 0 0"/>
        <inertia ixx="0.1" iyy="0.1" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="l"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let plain = Model::from_urdf_str(urdf).unwrap();
    let (q, z) = (DVector::zeros(1), DVector::zeros(1));
    let mut ws = Workspace::new(&plain);
    assert!(matches!(rbd::aba(&plain, &mut ws, &q, &z, &z), Err(RbdError::NotPositiveDefinite { .. })));
    let m = plain.with_armature(&[0.5]).unwrap();
    let qdd = rbd::aba(&m, &mut ws, &q, &z, &DVector::from_element(1, 1.0)).unwrap();
    assert!((qdd[0] - 2.0).abs() < 1e-15);
    assert!((rbd::mass_matrix_inverse(&m, &mut ws, &q).unwrap()[(0, 0)] - 2.0).abs() < 1e-15);
}

#[test]
fn armature_is_validated_and_carried_over() {
    let m = Model::from_urdf_file(common::repo("models/lwr4plus.urdf")).unwrap();
    assert!(m.armature().iter().all(|&x| x == 0.0) && m.armature().len() == 7);
    let e = m.with_armature(&[0.1; 6]).unwrap_err();
    assert!(matches!(e, RbdError::DimensionMismatch { what: "armature", expected: 7, got: 6 }), "{e}");
    let mut a = [0.1; 7];
    a[3] = f64::NAN;
    let e = m.with_armature(&a).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { what: "armature", index: 3, .. }), "{e}");
    a[3] = -0.01;
    let e = m.with_armature(&a).unwrap_err();
    assert!(matches!(e, RbdError::OutOfRange { ref name, .. } if name == "lwr_a3_joint"), "{e}");
    assert!(e.to_string().contains("armature"), "{e}");
    a[3] = 1e-310;
    assert!(matches!(m.with_armature(&a), Err(RbdError::OutOfRange { .. })));
    a[3] = 1e13;
    assert!(matches!(m.with_armature(&a), Err(RbdError::OutOfRange { .. })));
    // inertia scaling keeps the armature; a reduced model keeps that of the remaining joints
    let a = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];
    let ma = m.with_armature(&a).unwrap();
    assert_eq!(ma.with_inertia_scale(1.1).unwrap().armature().as_slice(), &a[..]);
    let r = ma.reduced(&["lwr_e1_joint"], &[0.2]).unwrap();
    assert_eq!(r.armature().as_slice(), &[0.1, 0.2, 0.4, 0.5, 0.6, 0.7][..]);
    // a zero armature is the plain model
    let z = m.with_armature(&[0.0; 7]).unwrap();
    let mut st = States::new(5);
    let (q, qd, qdd) = (st.q(&m), st.v(7, 1.0), st.v(7, 3.0));
    let (mut w1, mut w2) = (Workspace::new(&m), Workspace::new(&z));
    let t1 = rbd::rnea(&m, &mut w1, &q, &qd, &qdd).unwrap();
    let t2 = rbd::rnea(&z, &mut w2, &q, &qd, &qdd).unwrap();
    assert_eq!(t1, t2);
}
