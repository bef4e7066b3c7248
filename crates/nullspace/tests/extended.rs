//! Properties of the projectors and of the extended Jacobian on seeded random states of the
//! LWR IV+ (n = 7, p = 1) and the Panda with fingers (n = 9, p = 3).

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use nullspace::{
    ExtendedJacobian, NullspaceError, PriorityProjectors, TaskJacobians, TaskProjector, joint_selection,
    static_projector,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::{FrameId, Model};

fn random_state(m: &Model, rng: &mut ChaCha8Rng) -> (DVector<f64>, DVector<f64>) {
    let (lo, hi) = (m.lower_position_limits(), m.upper_position_limits());
    let q = DVector::from_fn(m.nv(), |i, _| {
        let (a, b) = (lo[i], hi[i]);
        rng.random_range(a + 0.15 * (b - a)..b - 0.15 * (b - a))
    });
    let qd = DVector::from_fn(m.nv(), |_, _| rng.random_range(-1.0..1.0));
    (q, qd)
}

/// Subordinate task: E1 on the LWR, joint 1 and both fingers on the Panda.
fn j2_for(m: &Model) -> DMatrix<f64> {
    if m.nv() == 7 { joint_selection(7, &[2]) } else { joint_selection(9, &[0, 7, 8]) }
}

fn cases() -> Vec<(Model, FrameId)> {
    vec![lwr(), panda()]
}

/// Both stages: the per-tick update and the on-demand constrained dynamics.
fn update(e: &mut ExtendedJacobian, t: &Tasks, j2: &DMatrix<f64>) -> Result<(), NullspaceError> {
    let z = j2 * 0.0;
    let tj = TaskJacobians {
        j_phi: &t.j_phi,
        j_phi_dot: &t.j_phi_dot,
        j_x: &t.j_x,
        j_x_dot: &t.j_x_dot,
        j2,
        j2_dot: &z,
    };
    e.update(&t.m, &t.minv, &t.c, &tj)?;
    e.compute_constrained_dynamics(&t.m, &t.minv, &t.c, &tj)
}

#[test]
fn task_projector_identities() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (m, tool) in cases() {
        let n = m.nv();
        let mut p = TaskProjector::new(n, 6);
        for _ in 0..10 {
            let (q, qd) = random_state(&m, &mut rng);
            let t = tasks(&m, tool, &q, &qd);
            p.update(&t.j6, &t.minv).unwrap();
            let nv = p.null_space_velocity();
            // the projectors lose digits with κ = cond(J M⁻¹ Jᵀ) (measured: error ≈ 1e-18 κ;
            // κ reaches 4e7 on these random states), so the tolerance scales with κ
            let kappa = {
                let s = (&t.j6 * &t.minv * t.j6.transpose()).symmetric_eigenvalues();
                s.max() / s.min()
            };
            let tol = 1e-16 * kappa + 1e-12;
            let err = rel((nv * nv).as_slice(), nv.as_slice());
            assert!(err < tol, "N² = N: {err:e} (κ {kappa:e})");
            let jn = (&t.j6 * nv).amax();
            assert!(jn < tol, "J N = 0: {jn:e}");
            let jminv = &t.j6 * &t.minv;
            assert!((&jminv * p.null_space_torque()).amax() < tol * jminv.amax(), "J M⁻¹ Nᵀ = 0");
            // the torque form's defining properties on a random τ₀ and task force F: Nᵀ τ₀
            // causes no task acceleration, task forces Jᵀ F are removed, Nᵀ is a projection,
            // and M⁻¹ Nᵀ = N M⁻¹ (the dynamically consistent pair of N)
            let nt = p.null_space_torque();
            let tau0 = DVector::from_fn(n, |_, _| rng.random_range(-10.0..10.0));
            let f = DVector::from_fn(6, |_, _| rng.random_range(-10.0..10.0));
            let acc = &jminv * (nt * &tau0);
            assert!(acc.amax() < tol * jminv.amax() * tau0.amax(), "J M⁻¹ Nᵀ τ₀ = {:e}", acc.amax());
            let jtf = t.j6.transpose() * &f;
            let left = nt * &jtf;
            assert!(left.amax() < tol * jtf.amax(), "Nᵀ Jᵀ F = {:e} (κ {kappa:e})", left.amax());
            let t0 = nt * &tau0;
            assert!(rel((nt * &t0).as_slice(), t0.as_slice()) < tol, "Nᵀ (Nᵀ τ₀) = Nᵀ τ₀");
            let (a, b) = (&t.minv * nt, nv * &t.minv);
            let err = rel(a.as_slice(), b.as_slice());
            assert!(err < tol, "M⁻¹ Nᵀ = N M⁻¹: {err:e} (κ {kappa:e})");
            // and Nᵀ = I − Jᵀ Λ J M⁻¹ with Λ from nalgebra's general inverse
            let lam = (&jminv * t.j6.transpose()).try_inverse().unwrap();
            let nt_ref = DMatrix::<f64>::identity(n, n) - t.j6.transpose() * lam * &jminv;
            let err = rel(nt.as_slice(), nt_ref.as_slice());
            // two computations that each lose κ·ε (measured: err ≤ 6e-16 κ on these states)
            assert!(err < 1e-14 * kappa + 1e-12, "Nᵀ = I − Jᵀ Λ J M⁻¹: {err:e} (κ {kappa:e})");
            let jj = &t.j6 * p.dyn_consistent_inverse();
            let err = rel(jj.as_slice(), DMatrix::<f64>::identity(6, 6).as_slice());
            assert!(err < tol, "J J^M+ = I: {err:e}");
            let lam_ref = (&t.j6 * &t.minv * t.j6.transpose()).try_inverse().unwrap();
            // both inverses carry κ ε of round-off (measured 1.2e-10 at κ = 4.5e7): the same
            // κ-scaled tolerance as the projector identities above
            let err = rel(p.lambda().as_slice(), lam_ref.as_slice());
            assert!(err < tol, "Λ: {err:e} (κ {kappa:e})");
            // static projector: annihilates J, idempotent, symmetric, but not dynamically consistent
            let mut ps = DMatrix::zeros(n, n);
            static_projector(&t.j6, &mut ps).unwrap();
            // its round-off scales with κ_s = cond(J Jᵀ), as above
            let kappa_s = {
                let s = (&t.j6 * t.j6.transpose()).symmetric_eigenvalues();
                s.max() / s.min()
            };
            let tol_s = 1e-16 * kappa_s + 1e-12;
            assert!(
                (&t.j6 * &ps).amax() < tol_s && rel((&ps * &ps).as_slice(), ps.as_slice()) < tol_s,
                "κ_s {kappa_s:e}"
            );
            assert!(rel(ps.as_slice(), ps.transpose().as_slice()) < tol_s, "symmetric (κ_s {kappa_s:e})");
            assert!((&t.j6 * &t.minv * ps.transpose()).amax() > 1e-3, "static projector couples inertially");
        }
    }
}

#[test]
fn priority_projectors_keep_higher_tasks_unaccelerated() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (m, tool) = panda();
    let n = m.nv();
    let mut pp = PriorityProjectors::new(n, &[3, 3, 2]);
    for _ in 0..10 {
        let (q, qd) = random_state(&m, &mut rng);
        let t = tasks(&m, tool, &q, &qd);
        let j1 = t.j6.rows(0, 3).clone_owned();
        let j2 = t.j6.rows(3, 3).clone_owned();
        let j3 = joint_selection(n, &[7, 8]);
        pp.update(&[&j1, &j2, &j3], &t.minv).unwrap();
        let n2t = pp.torque_projector(1).unwrap();
        let n3t = pp.torque_projector(2).unwrap();
        // a torque of level k accelerates no task above it
        let (a1, a2) = (&j1 * &t.minv, &j2 * &t.minv);
        assert!((&a1 * n2t).amax() < 1e-12 * a1.amax());
        assert!((&a1 * n3t).amax() < 1e-12 * a1.amax() && (&a2 * n3t).amax() < 1e-12 * a2.amax());
        assert!(pp.torque_projector(0).is_none() && pp.torque_projector(3).is_none());
        let n3 = pp.velocity_projector(2).unwrap();
        assert!(rel((n3 * n3).as_slice(), n3.as_slice()) < 1e-12);
    }
}

#[test]
fn extended_jacobian_identities() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (m, tool) in cases() {
        let n = m.nv();
        let j2 = j2_for(&m);
        let p = j2.nrows();
        let mut e = ExtendedJacobian::new(n, 1, 5).unwrap();
        assert_eq!(e.dims(), (n, 1, 5, p));
        for _ in 0..10 {
            let (q, qd) = random_state(&m, &mut rng);
            let t = tasks(&m, tool, &q, &qd);
            update(&mut e, &t, &j2).unwrap();
            // J̄ A = I to rounding times the conditioning of J M⁻¹ Jᵀ (A is formed from
            // J^{M+} = M⁻¹JᵀΛ, not by an LU of J̄, whose residual would be smaller by design)
            let eye = DMatrix::<f64>::identity(n, n);
            let jt = DMatrix::from_fn(6, n, |r, k| e.j_bar()[(r, k)]);
            let ev = (&jt * &t.minv * jt.transpose()).symmetric_eigenvalues();
            let kappa = ev.max() / ev.min();
            let err = rel((e.j_bar() * e.a_mat()).as_slice(), eye.as_slice());
            assert!(err < 1e-12 + 1e-15 * kappa, "J̄ A = I: {err:e} (κ(J M⁻¹ Jᵀ) = {kappa:e})");
            // J M⁻¹ J_vᵀ = 0: the null space is dynamically decoupled from the task
            let jminv = &jt * &t.minv;
            let cross = &jminv * e.j_v().transpose();
            assert!(cross.amax() < 1e-12 * jminv.amax() * e.j_v().amax(), "J M⁻¹ J_vᵀ = {}", cross.amax());
            // M̄ block-diagonal between task (6) and null space (p); task block = Λ of [J_Φ; J_x]
            let mb = e.m_bar().unwrap();
            let off = mb.view((0, 6), (6, p)).amax().max(mb.view((6, 0), (p, 6)).amax());
            assert!(off < 1e-12 * mb.amax(), "M̄ coupling {off:e} vs {}", mb.amax());
            let lam = e.task_projector().lambda();
            assert!(
                rel(mb.view((0, 0), (6, 6)).clone_owned().as_slice(), lam.as_slice()) < 1e-10,
                "M̄ task block = Λ"
            );
            // Λ_Φ = 1/(J_Φ M⁻¹ J_Φᵀ)
            let s = (&t.j_phi * &t.minv * t.j_phi.transpose())[(0, 0)];
            assert!((e.lambda_phi()[(0, 0)] * s - 1.0).abs() < 1e-12);
            // free columns: q̇ = A S (ẋ, v) keeps Φ̇ = 0
            assert!((&t.j_phi * e.a_free()).amax() < 1e-12);
            assert!(e.sigma_min() > 1e-3 && e.compute_condition_number() >= 1.0);
            let sv = e.compute_singular_values().unwrap().clone();
            assert!(
                (e.sigma_min() - sv[n - 1]).abs() < 1e-12 * sv[n - 1],
                "σ_min {} vs SVD {}",
                e.sigma_min(),
                sv[n - 1]
            );
            assert!((e.compute_condition_number() - sv[0] / sv[n - 1]).abs() < 1e-10 * sv[0] / sv[n - 1]);
            assert_eq!(
                (e.m_x().shape(), e.m_v().shape(), e.c_xv().unwrap().shape()),
                ((5, 5), (p, p), (5, p))
            );
            // the per-tick blocks (from the dynamically consistent structure) equal the blocks of
            // the full M̄ = AᵀMA and C̄ = AᵀMȦ + AᵀCA
            let (mb, cb) = (e.m_bar().unwrap(), e.c_bar().unwrap());
            let block = |x: &DMatrix<f64>, at: usize, k: usize| x.view((at, at), (k, k)).clone_owned();
            assert!(rel(e.m_x().clone_owned().as_slice(), block(mb, 1, 5).as_slice()) < 1e-10, "M_x");
            assert!(rel(e.m_v().clone_owned().as_slice(), block(mb, 6, p).as_slice()) < 1e-10, "M_v");
            assert!(rel(e.c_x().clone_owned().as_slice(), block(cb, 1, 5).as_slice()) < 1e-10, "C_x");
        }
    }
}

#[test]
fn a_dot_and_m_bar_dot_against_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (m, tool) in cases() {
        let n = m.nv();
        let j2 = j2_for(&m);
        let (mut e0, mut ep, mut em) = (
            ExtendedJacobian::new(n, 1, 5).unwrap(),
            ExtendedJacobian::new(n, 1, 5).unwrap(),
            ExtendedJacobian::new(n, 1, 5).unwrap(),
        );
        for _ in 0..8 {
            let (q, qd) = random_state(&m, &mut rng);
            let h = 1e-6;
            update(&mut e0, &tasks(&m, tool, &q, &qd), &j2).unwrap();
            update(&mut ep, &tasks(&m, tool, &(&q + &qd * h), &qd), &j2).unwrap();
            update(&mut em, &tasks(&m, tool, &(&q - &qd * h), &qd), &j2).unwrap();
            let a_fd = (ep.a_mat() - em.a_mat()) / (2.0 * h);
            let err = rel(e0.a_dot().unwrap().as_slice(), a_fd.as_slice());
            assert!(err < 1e-6, "Ȧ vs FD: {err:e}");
            let jd_fd = (ep.j_bar() - em.j_bar()) / (2.0 * h);
            let err = rel(e0.j_bar_dot().unwrap().as_slice(), jd_fd.as_slice());
            assert!(err < 1e-6, "J̄̇ vs FD: {err:e}");
            let mb_fd = (ep.m_bar().unwrap() - em.m_bar().unwrap()) / (2.0 * h);
            let cc = e0.c_bar().unwrap() + e0.c_bar().unwrap().transpose();
            let err = rel(cc.as_slice(), mb_fd.as_slice());
            assert!(err < 1e-6, "dM̄/dt vs C̄ + C̄ᵀ: {err:e}");
        }
    }
}

#[test]
fn singular_subordinate_task_is_a_typed_error() {
    let (m, tool) = lwr();
    let q = DVector::from_vec(vec![0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0]);
    let t = tasks(&m, tool, &q, &DVector::from_element(7, 0.2));
    let mut e = ExtendedJacobian::new(7, 1, 5).unwrap();
    // A3 (elbow pitch) never moves in the self-motion; A2 and A5 not when the arm is planar
    for k in [1, 3, 5] {
        let err = update(&mut e, &t, &joint_selection(7, &[k])).unwrap_err();
        assert!(
            matches!(err, NullspaceError::Singular { which: "J_bar", sigma_min, .. } if sigma_min < 1e-12),
            "e{}: {err}",
            k + 1
        );
    }
    // E1 (the default) and A1, A4, A6 are fine there
    for k in [0, 2, 4, 6] {
        update(&mut e, &t, &joint_selection(7, &[k])).unwrap();
        assert!(e.sigma_min() > 0.05, "e{}: σ_min {}", k + 1, e.sigma_min());
    }
    // the threshold is configurable
    let mut strict = ExtendedJacobian::new(7, 1, 5).unwrap().with_sigma_threshold(0.5);
    assert!(
        matches!(update(&mut strict, &t, &joint_selection(7, &[2])).unwrap_err(), NullspaceError::Singular { threshold, .. } if threshold == 0.5)
    );
}

#[test]
fn bad_inputs_are_typed_errors() {
    let (m, tool) = lwr();
    let q = DVector::from_vec(vec![0.1, 0.5, 0.2, -1.2, 0.1, 0.6, 0.0]);
    let mut t = tasks(&m, tool, &q, &DVector::zeros(7));
    let mut e = ExtendedJacobian::new(7, 1, 5).unwrap();
    let err = update(&mut e, &t, &joint_selection(7, &[2, 4])).unwrap_err();
    assert!(
        matches!(err, NullspaceError::DimensionMismatch { what: "J2", expected_rows: 1, rows: 2, .. }),
        "{err}"
    );
    t.c[(3, 3)] = f64::NAN;
    let err = update(&mut e, &t, &joint_selection(7, &[2])).unwrap_err();
    assert!(matches!(err, NullspaceError::NonFinite { what: "C", .. }), "{err}");
    assert!(ExtendedJacobian::new(7, 0, 5).is_err() && ExtendedJacobian::new(7, 2, 6).is_err());
    // a rank-deficient task: two identical rows
    let mut p = TaskProjector::new(7, 2);
    let j = DMatrix::from_fn(2, 7, |_, k| t.j6[(0, k)]);
    assert!(matches!(p.update(&j, &t.minv).unwrap_err(), NullspaceError::NotPositiveDefinite { .. }));
}

#[test]
fn constrained_dynamics_need_an_update_at_the_state() {
    let (m, tool) = lwr();
    let q = DVector::from_vec(vec![0.1, 0.5, 0.2, -1.2, 0.1, 0.6, 0.0]);
    let t = tasks(&m, tool, &q, &DVector::from_element(7, 0.3));
    let (j2, z) = (joint_selection(7, &[2]), DMatrix::zeros(1, 7));
    let tj = |j2_dot| TaskJacobians {
        j_phi: &t.j_phi,
        j_phi_dot: &t.j_phi_dot,
        j_x: &t.j_x,
        j_x_dot: &t.j_x_dot,
        j2: &j2,
        j2_dot,
    };
    let mut e = ExtendedJacobian::new(7, 1, 5).unwrap();
    let err = e.compute_constrained_dynamics(&t.m, &t.minv, &t.c, &tj(&z)).unwrap_err();
    assert!(matches!(err, NullspaceError::StageMissing { .. }), "{err}");
    assert!(e.m_bar().is_none() && e.a_dot().is_none());
    e.update(&t.m, &t.minv, &t.c, &tj(&z)).unwrap();
    assert!(e.c_bar().is_none(), "C̄ before the on-demand stage");
    e.compute_constrained_dynamics(&t.m, &t.minv, &t.c, &tj(&z)).unwrap();
    assert!(e.c_bar().is_some());
    // a new update (even a failed one) invalidates them
    let mut bad = t.c.clone();
    bad[(0, 0)] = f64::NAN;
    assert!(e.update(&t.m, &t.minv, &bad, &tj(&z)).is_err());
    assert!(e.c_bar().is_none());
    assert!(e.compute_constrained_dynamics(&t.m, &t.minv, &t.c, &tj(&z)).is_err());
}
