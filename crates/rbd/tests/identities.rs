//! Identity tests on seeded random states: every algorithm checked against another one or
//! against finite differences (the pattern of Pinocchio's unittest/crba.cpp and rnea.cpp).

mod common;

use common::{States, models, rel};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};
use rbd::{Force, FrameId, Model, Se3, Workspace};

const N_STATES: usize = 12;

fn sweep(mut f: impl FnMut(&str, &Model, &mut Workspace, &mut States)) {
    for (k, (name, model)) in models().into_iter().enumerate() {
        let mut ws = Workspace::new(&model);
        let mut st = States::new(1000 + k as u64);
        for _ in 0..N_STATES {
            f(name, &model, &mut ws, &mut st);
        }
    }
}

fn tip(model: &Model) -> FrameId {
    FrameId(model.frames().len() - 1)
}

#[test]
fn mdot_equals_c_plus_ct() {
    sweep(|name, m, ws, st| {
        let (q, qd) = (st.q(m), st.v(m.nv(), 2.0));
        let h = 1e-6;
        let mp = rbd::crba(m, ws, &(&q + &qd * h)).unwrap().clone();
        let mm = rbd::crba(m, ws, &(&q - &qd * h)).unwrap().clone();
        let mdot = (mp - mm) / (2.0 * h);
        let c = rbd::coriolis_matrix(m, ws, &q, &qd).unwrap();
        let cct = c + c.transpose();
        let e = rel(cct.as_slice(), mdot.as_slice());
        assert!(e < 1e-7, "{name}: Mdot vs C + C^T: {e:e}");
    });
}

#[test]
fn rnea_equals_m_qdd_plus_c_qd_plus_g() {
    sweep(|name, m, ws, st| {
        let (q, qd, qdd) = (st.q(m), st.v(m.nv(), 2.0), st.v(m.nv(), 5.0));
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        let c = rbd::coriolis_matrix(m, ws, &q, &qd).unwrap().clone();
        let g = rbd::generalized_gravity(m, ws, &q).unwrap().clone();
        let tau = rbd::rnea(m, ws, &q, &qd, &qdd).unwrap();
        let e = rel(tau.as_slice(), (&mm * &qdd + &c * &qd + &g).as_slice());
        assert!(e < 1e-12, "{name}: RNEA vs Mqdd + Cqd + g: {e:e}");
        // C qd = RNEA(q, qd, 0) − g = nle − g
        let nle = rbd::nonlinear_effects(m, ws, &q, &qd).unwrap().clone();
        let e = rel((&c * &qd).as_slice(), (&nle - &g).as_slice());
        assert!(e < 1e-12, "{name}: C qd vs nle − g: {e:e}");
        // C(q, qd) qd with gravity off equals RNEA(q, qd, 0)
        let mut m0 = m.clone();
        m0.set_gravity(Vector3::zeros()).unwrap();
        let mut ws0 = Workspace::new(&m0);
        let bias = rbd::rnea(&m0, &mut ws0, &q, &qd, &DVector::zeros(m.nv())).unwrap();
        assert!(rel(bias.as_slice(), (&c * &qd).as_slice()) < 1e-12, "{name}: zero-gravity bias");
        assert!(rbd::generalized_gravity(&m0, &mut ws0, &q).unwrap().amax() == 0.0);
    });
}

#[test]
fn crba_columns_from_rnea() {
    sweep(|name, m, ws, st| {
        let q = st.q(m);
        let n = m.nv();
        let g = rbd::generalized_gravity(m, ws, &q).unwrap().clone();
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        for i in 0..n {
            let ei = DVector::from_fn(n, |k, _| if k == i { 1.0 } else { 0.0 });
            let col = rbd::rnea(m, ws, &q, &DVector::zeros(n), &ei).unwrap() - &g;
            let e = rel(col.as_slice(), mm.column(i).clone_owned().as_slice());
            assert!(e < 1e-12, "{name}: M column {i} vs RNEA: {e:e}");
        }
    });
}

#[test]
fn crba_equals_sum_of_body_jacobian_inertias() {
    sweep(|name, m, ws, st| {
        let q = st.q(m);
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        // M = Σ_k J_kᵀ I_k J_k, built from frame Jacobians and the body inertias (not CRBA's
        // composite inertias): catches a wrong entry in either triangle, symmetric or not
        let mj = mass_matrix_from_jacobians(m, ws, &q);
        let e = rel(mm.as_slice(), mj.as_slice());
        assert!(e < 1e-12, "{name}: M vs Σ J_kᵀ I_k J_k: {e:e}");
    });
}

/// M(q) = Σ_k J_kᵀ I_k J_k over the bodies: J_k the world-aligned Jacobian of body k's link
/// frame (twist [ṗ; ω] at the frame origin), I_k the body's spatial inertia rotated to world
/// axes about that origin, assembled here from (m, h, I_o) without the crate's transforms.
fn mass_matrix_from_jacobians(m: &Model, ws: &mut Workspace, q: &DVector<f64>) -> DMatrix<f64> {
    let n = m.nv();
    let mut out = DMatrix::zeros(n, n);
    for b in m.bodies() {
        let fid = m.frame_id(&b.link).unwrap();
        let r = rbd::frame_placement(m, ws, q, fid).unwrap().rotation;
        let j = rbd::frame_jacobian(m, ws, q, fid).unwrap().clone();
        let (mass, h, i_o) = (b.inertia.mass, r * b.inertia.h, r * b.inertia.i_o * r.transpose());
        let sh = rbd::spatial::skew(&h);
        let mut y = Matrix6::<f64>::zeros();
        y.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * mass));
        y.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sh));
        y.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh);
        y.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_o);
        out += j.transpose() * y * &j;
    }
    out
}

#[test]
fn aba_equals_cholesky_and_dense_solve() {
    sweep(|name, m, ws, st| {
        let (q, qd, tau) = (st.q(m), st.v(m.nv(), 2.0), st.v(m.nv(), 20.0));
        let qdd_aba = rbd::aba(m, ws, &q, &qd, &tau).unwrap().clone();
        let qdd_chol = rbd::cholesky::forward_dynamics(m, ws, &q, &qd, &tau).unwrap().clone();
        // an independent reference: nalgebra's dense Cholesky of M
        let mm = ws.mass_matrix().clone();
        let rhs = &tau - ws.nonlinear_effects();
        let qdd_dense = mm.clone().cholesky().expect("M positive definite").solve(&rhs);
        assert!(rel(qdd_aba.as_slice(), qdd_dense.as_slice()) < 1e-9, "{name}: ABA vs dense solve");
        assert!(rel(qdd_chol.as_slice(), qdd_dense.as_slice()) < 1e-9, "{name}: LTL vs dense solve");
        // the factor reproduces M and is tree-sparse lower triangular
        let l = ws.cholesky_factor();
        assert!(rel((l.transpose() * l).as_slice(), mm.as_slice()) < 1e-12, "{name}: LᵀL = M");
        // inverse dynamics of the ABA result gives back τ
        let tau2 = rbd::rnea(m, ws, &q, &qd, &qdd_aba).unwrap();
        assert!(rel(tau2.as_slice(), tau.as_slice()) < 1e-10, "{name}: RNEA(ABA(τ)) = τ");
    });
}

#[test]
fn cholesky_solve_inverts_m() {
    sweep(|name, m, ws, st| {
        let q = st.q(m);
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        rbd::cholesky::factor(m, ws).unwrap();
        let b = st.v(m.nv(), 1.0);
        let mut x = b.clone();
        rbd::cholesky::solve(m, ws, &mut x).unwrap();
        assert!(rel((&mm * &x).as_slice(), b.as_slice()) < 1e-10, "{name}: M (M⁻¹ b) = b");
        let minv = rbd::cholesky::mass_matrix_inverse(m, ws, &q).unwrap();
        let eye = nalgebra::DMatrix::<f64>::identity(m.nv(), m.nv());
        assert!(rel((&mm * minv).as_slice(), eye.as_slice()) < 1e-10, "{name}: M M⁻¹ = I");
    });
}

#[test]
fn power_balance_d_dt_energy_equals_qd_tau() {
    sweep(|name, m, ws, st| {
        let (q, qd, tau) = (st.q(m), st.v(m.nv(), 1.5), st.v(m.nv(), 10.0));
        let qdd = rbd::aba(m, ws, &q, &qd, &tau).unwrap().clone();
        // E along q(t) = q + t qd + t²/2 qdd, qd(t) = qd + t qdd: dE/dt(0) depends on q, qd, qdd only
        let mut energy = |t: f64| {
            let qt = &q + &qd * t + &qdd * (0.5 * t * t);
            let qdt = &qd + &qdd * t;
            rbd::kinetic_energy(m, ws, &qt, &qdt).unwrap() + rbd::potential_energy(m, ws, &qt).unwrap()
        };
        // light distal links give large q̈ and so a large third derivative of E:
        // Richardson-extrapolated central differences (error O(h⁴))
        let mut d = |h: f64| (energy(h) - energy(-h)) / (2.0 * h);
        let h = 1e-4;
        let de = (4.0 * d(h / 2.0) - d(h)) / 3.0;
        let p = qd.dot(&tau);
        assert!((de - p).abs() < 1e-6 * (1.0 + p.abs()), "{name}: dE/dt {de} vs qd·τ {p}");
        // T = ½ qdᵀ M qd, and ∂V/∂q = g by central differences
        let mm = rbd::crba(m, ws, &q).unwrap().clone();
        let t = rbd::kinetic_energy(m, ws, &q, &qd).unwrap();
        assert!((t - 0.5 * qd.dot(&(&mm * &qd))).abs() < 1e-12 * (1.0 + t));
        let g = rbd::generalized_gravity(m, ws, &q).unwrap().clone();
        for i in 0..m.nv() {
            let mut dq = DVector::zeros(m.nv());
            dq[i] = 1e-6;
            let dv = (rbd::potential_energy(m, ws, &(&q + &dq)).unwrap()
                - rbd::potential_energy(m, ws, &(&q - &dq)).unwrap())
                / 2e-6;
            assert!((dv - g[i]).abs() < 1e-6 * (1.0 + g.amax()), "{name}: dV/dq[{i}] {dv} vs g {}", g[i]);
        }
    });
}

/// Orientation difference as a rotation vector: log(R_a R_bᵀ).
/// For the small rotations of a finite difference, vee((R − Rᵀ)/2) (error O(θ³)); nalgebra's
/// `scaled_axis` goes through acos and loses half the digits near the identity.
fn rot_log(a: &Se3, b: &Se3) -> Vector3<f64> {
    let r = a.rotation * b.rotation.transpose();
    let s = (r - r.transpose()) * 0.5;
    Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)])
}

#[test]
fn jacobian_and_jdot_against_finite_differences() {
    sweep(|name, m, ws, st| {
        let (q, qd) = (st.q(m), st.v(m.nv(), 1.0));
        let f = tip(m);
        let h = 1e-6;
        let xp = rbd::frame_placement(m, ws, &(&q + &qd * h), f).unwrap();
        let xm = rbd::frame_placement(m, ws, &(&q - &qd * h), f).unwrap();
        let v_fd = (xp.translation - xm.translation) / (2.0 * h);
        let w_fd = rot_log(&xp, &xm) / (2.0 * h);
        let j = rbd::frame_jacobian(m, ws, &q, f).unwrap().clone();
        let twist = &j * &qd;
        let fd = [v_fd.as_slice(), w_fd.as_slice()].concat();
        let e = rel(twist.as_slice(), &fd);
        assert!(e < 1e-8, "{name}: J qd vs FD of the pose: {e:e} {twist} {fd:?}");
        let vel = rbd::frame_velocity(m, ws, &q, &qd, f).unwrap();
        assert!(rel(twist.as_slice(), vel.to_vector().as_slice()) < 1e-14, "{name}: frame_velocity = J qd");
        // J̇ against the central difference of J along qd
        let jp = rbd::frame_jacobian(m, ws, &(&q + &qd * h), f).unwrap().clone();
        let jm = rbd::frame_jacobian(m, ws, &(&q - &qd * h), f).unwrap().clone();
        let jdot_fd = (jp - jm) / (2.0 * h);
        let jdot = rbd::frame_jacobian_dot(m, ws, &q, &qd, f).unwrap().clone();
        assert!(rel(jdot.as_slice(), jdot_fd.as_slice()) < 1e-7, "{name}: J̇ vs FD");
        let jdqd = rbd::frame_jdot_qd(m, ws, &q, &qd, f).unwrap();
        assert!(rel(jdqd.as_slice(), (&jdot * &qd).as_slice()) < 1e-14);
        // body-frame variant: both parts rotated into the frame's axes
        let x = rbd::frame_placement(m, ws, &q, f).unwrap();
        let jl = rbd::frame_jacobian_local(m, ws, &q, f).unwrap().clone();
        let rt = x.rotation.transpose();
        let mut jr = j.clone();
        for mut col in jr.column_iter_mut() {
            let (l, a) = (rt * col.fixed_rows::<3>(0), rt * col.fixed_rows::<3>(3));
            col.fixed_rows_mut::<3>(0).copy_from(&l);
            col.fixed_rows_mut::<3>(3).copy_from(&a);
        }
        assert!(rel(jl.as_slice(), jr.as_slice()) < 1e-14, "{name}: LOCAL Jacobian");
    });
}

#[test]
fn external_wrenches_enter_as_minus_jt_f() {
    sweep(|name, m, ws, st| {
        let n = m.nv();
        let (q, qd, qdd) = (st.q(m), st.v(n, 1.0), st.v(n, 3.0));
        let tau0 = rbd::rnea(m, ws, &q, &qd, &qdd).unwrap().clone();
        let fe: Vec<Force> = (0..n)
            .map(|_| Force::from_vector(&nalgebra::Vector6::from_iterator(st.v(6, 5.0).iter().copied())))
            .collect();
        let tau = rbd::rnea_with_external_forces(m, ws, &q, &qd, &qdd, &fe).unwrap().clone();
        // reference: τ0 − Σ_i J_i,localᵀ f_i, J_i,local the body-frame Jacobian of body i's link frame
        let mut expect = tau0.clone();
        for (i, b) in m.bodies().iter().enumerate() {
            let fid = m.frame_id(&b.link).unwrap();
            let jl = rbd::frame_jacobian_local(m, ws, &q, fid).unwrap();
            expect -= jl.transpose() * fe[i].to_vector();
        }
        assert!(rel(tau.as_slice(), expect.as_slice()) < 1e-12, "{name}: RNEA with f_ext");
    });
}

#[test]
fn forward_kinematics_fills_every_frame() {
    sweep(|name, m, ws, st| {
        let q = st.q(m);
        rbd::forward_kinematics(m, ws, &q).unwrap();
        let all = ws.frame_placements().to_vec();
        for k in 0..m.frames().len() {
            let x = rbd::frame_placement(m, ws, &q, FrameId(k)).unwrap();
            assert!(
                rel(x.translation.as_slice(), all[k].translation.as_slice()) < 1e-15,
                "{name}: frame {k}"
            );
            assert!(rel(x.rotation.as_slice(), all[k].rotation.as_slice()) < 1e-15);
            let orth = x.rotation.transpose() * x.rotation - nalgebra::Matrix3::identity();
            assert!(orth.amax() < 1e-12, "{name}: rotation orthonormal");
        }
    });
}

#[test]
fn reduced_model_is_the_sub_block_of_the_full_model() {
    let (_, m) = models().into_iter().find(|(n, _)| n.contains("two_arm")).unwrap();
    let mut st = States::new(5);
    let locked = ["torso_yaw", "l_extend"];
    let values = [0.4, 0.07];
    let r = m.reduced(&locked, &values).unwrap();
    assert_eq!(r.nv(), m.nv() - 2);
    let keep: Vec<usize> = r.joint_names().map(|n| m.joint_index(n).unwrap()).collect();
    let li: Vec<usize> = locked.iter().map(|n| m.joint_index(n).unwrap()).collect();
    let (mut ws, mut wr) = (Workspace::new(&m), Workspace::new(&r));
    for _ in 0..N_STATES {
        let mut q = st.q(&m);
        q[li[0]] = values[0];
        q[li[1]] = values[1];
        let qr = DVector::from_iterator(keep.len(), keep.iter().map(|&i| q[i]));
        let mf = rbd::crba(&m, &mut ws, &q).unwrap().clone();
        let mr = rbd::crba(&r, &mut wr, &qr).unwrap().clone();
        let sub = DMatrix::from_fn(keep.len(), keep.len(), |a, b| mf[(keep[a], keep[b])]);
        assert!(rel(mr.as_slice(), sub.as_slice()) < 1e-12, "reduced M");
        let gf = rbd::generalized_gravity(&m, &mut ws, &q).unwrap().clone();
        let gr = rbd::generalized_gravity(&r, &mut wr, &qr).unwrap();
        let gsub: Vec<f64> = keep.iter().map(|&i| gf[i]).collect();
        assert!(rel(gr.as_slice(), &gsub) < 1e-12, "reduced g");
        // every frame keeps its world placement
        for name in ["l_tool", "r_tool", "chest", "l_slider", "torso_yaw"] {
            let a = rbd::frame_placement(&m, &mut ws, &q, m.frame_id(name).unwrap()).unwrap();
            let b = rbd::frame_placement(&r, &mut wr, &qr, r.frame_id(name).unwrap()).unwrap();
            assert!(rel(a.translation.as_slice(), b.translation.as_slice()) < 1e-14, "reduced frame {name}");
        }
    }
}

#[test]
fn continuous_joint_is_an_unlimited_revolute() {
    let path = common::repo("models/lwr4plus.urdf");
    let text = std::fs::read_to_string(path).unwrap();
    let cont = text.replacen(
        r#"name="lwr_a6_joint" type="revolute""#,
        r#"name="lwr_a6_joint" type="continuous""#,
        1,
    );
    assert_ne!(cont, text, "the replacement must hit");
    let (a, b) = (Model::from_urdf_str(&text).unwrap(), Model::from_urdf_str(&cont).unwrap());
    let k = b.joint_index("lwr_a6_joint").unwrap();
    assert_eq!(b.bodies()[k].joint.kind, rbd::JointKind::Continuous);
    assert!(
        b.lower_position_limits()[k] == f64::NEG_INFINITY && b.upper_position_limits()[k] == f64::INFINITY
    );
    assert_eq!(a.velocity_limits(), b.velocity_limits());
    let (mut wa, mut wb) = (Workspace::new(&a), Workspace::new(&b));
    let mut st = States::new(9);
    for _ in 0..N_STATES {
        let (mut q, qd, qdd) = (st.q(&a), st.v(7, 1.0), st.v(7, 1.0));
        q[k] = 7.5; // beyond ±π: a continuous joint has no wrap-around issue
        let ta = rbd::rnea(&a, &mut wa, &q, &qd, &qdd).unwrap().clone();
        let tb = rbd::rnea(&b, &mut wb, &q, &qd, &qdd).unwrap();
        assert!(rel(ta.as_slice(), tb.as_slice()) < 1e-15);
    }
}

#[test]
fn user_frames_follow_their_parent() {
    let mut m = Model::from_urdf_file(common::repo("models/lwr4plus.urdf")).unwrap();
    let offset = Se3::from_xyz_rpy([0.0, 0.0, 0.05], [0.0, 0.0, 0.3]);
    let id = m.add_frame("pad_center", "lwr_tool_tip", offset).unwrap();
    assert_eq!(m.frame(id).unwrap().kind, rbd::FrameKind::User);
    let mut ws = Workspace::new(&m);
    let mut st = States::new(3);
    let q = st.q(&m);
    let tipx = rbd::frame_placement(&m, &mut ws, &q, m.frame_id("lwr_tool_tip").unwrap()).unwrap();
    let x = rbd::frame_placement(&m, &mut ws, &q, id).unwrap();
    let expect = tipx.compose(&offset);
    assert!(rel(x.translation.as_slice(), expect.translation.as_slice()) < 1e-15);
    assert!(rel(x.rotation.as_slice(), expect.rotation.as_slice()) < 1e-15);
    // a reduced model keeps the user frame
    let r = m.reduced(&["lwr_a1_joint"], &[0.2]).unwrap();
    assert!(r.frame_id("pad_center").is_ok());
}

#[test]
fn lwr_model_facts() {
    let m = Model::from_urdf_file(common::repo("models/lwr4plus.urdf")).unwrap();
    assert_eq!(m.nv(), 7);
    assert!(m.warnings().is_empty(), "the shipped LWR model is consistent: {:?}", m.warnings());
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(
        names,
        [
            "lwr_a1_joint",
            "lwr_a2_joint",
            "lwr_e1_joint",
            "lwr_a3_joint",
            "lwr_a4_joint",
            "lwr_a5_joint",
            "lwr_a6_joint"
        ]
    );
    // flange height 1.1785 m at q = 0 (fact sheet §1), tool tip above it
    let mut ws = Workspace::new(&m);
    let q0 = DVector::zeros(7);
    let flange = rbd::frame_placement(&m, &mut ws, &q0, m.frame_id("lwr_link_7").unwrap()).unwrap();
    assert!((flange.translation - Vector3::new(0.0, 0.0, 1.1785)).norm() < 1e-12);
    // limits (fact sheet §1): A1 ±170°, 110°/s, 176 Nm
    assert!((m.upper_position_limits()[0] - 170f64.to_radians()).abs() < 1e-12);
    assert!((m.velocity_limits()[0] - 110f64.to_radians()).abs() < 1e-12);
    assert!((m.effort_limits()[0] - 176.0).abs() < 1e-12);
}

#[test]
fn inertia_scale_scales_the_dynamics() {
    let m = Model::from_urdf_file(common::repo("models/lwr4plus.urdf")).unwrap();
    let s = m.with_inertia_scale(1.1).unwrap();
    let (mut wa, mut wb) = (Workspace::new(&m), Workspace::new(&s));
    let mut st = States::new(21);
    let (q, qd, qdd) = (st.q(&m), st.v(7, 1.0), st.v(7, 2.0));
    let ta = rbd::rnea(&m, &mut wa, &q, &qd, &qdd).unwrap().clone();
    let tb = rbd::rnea(&s, &mut wb, &q, &qd, &qdd).unwrap();
    assert!(rel(tb.as_slice(), (&ta * 1.1).as_slice()) < 1e-14);
    assert!((s.total_mass() / m.total_mass() - 1.1).abs() < 1e-14);
    assert!(m.with_inertia_scale(0.0).is_err() && m.with_inertia_scale(f64::NAN).is_err());
}
