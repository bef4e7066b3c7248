//! Property tests (proptest) of the dynamics on the LWR IV+ (a chain, n = 7) and Baxter (a
//! tree, n = 19): arbitrary q within the limits and q̇ in ±3 rad/s.

mod common;

use std::sync::LazyLock;

use common::{rel, repo};
use nalgebra::DVector;
use proptest::prelude::*;
use rbd::{FrameId, LoadOptions, Model, Workspace};

/// The two models, loaded once for all cases.
static MODELS: LazyLock<Vec<(&'static str, Model)>> = LazyLock::new(|| {
    let opts = LoadOptions { strict: false, mimic_as_independent: true };
    ["models/lwr4plus.urdf", "tests/data/baxter.urdf"]
        .into_iter()
        .map(|p| (p, Model::from_urdf_file_with(repo(p), opts).unwrap_or_else(|e| panic!("{p}: {e}"))))
        .collect()
});

/// Enough coordinates for the larger model; each model reads its first nv.
const MAX_NV: usize = 19;

fn config() -> ProptestConfig {
    ProptestConfig { cases: 96, ..ProptestConfig::default() }
}

/// q from fractions of the joint range (±π where unlimited).
fn q_from(m: &Model, frac: &[f64]) -> DVector<f64> {
    let (lo, hi) = (m.lower_position_limits(), m.upper_position_limits());
    DVector::from_fn(m.nv(), |i, _| {
        let (a, b) = if lo[i].is_finite() && hi[i].is_finite() {
            (lo[i], hi[i])
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        };
        a + frac[i] * (b - a)
    })
}

fn vec_from(n: usize, v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(&v[..n])
}

fn fractions() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..=1.0f64, MAX_NV)
}

fn speeds(s: f64) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-s..=s, MAX_NV)
}

proptest! {
    #![proptest_config(config())]

    /// M is symmetric positive definite (Cholesky succeeds, λ_min > 0) and q̇ᵀ M q̇ = 2 T with
    /// T from the body twists (`kinetic_energy`, a different code path).
    #[test]
    fn mass_matrix_spd_and_twice_kinetic_energy(frac in fractions(), v in speeds(3.0)) {
        for (name, m) in MODELS.iter() {
            let mut ws = Workspace::new(m);
            let (q, qd) = (q_from(m, &frac), vec_from(m.nv(), &v));
            let mm = rbd::crba(m, &mut ws, &q).unwrap().clone();
            prop_assert!(mm.clone().cholesky().is_some(), "{}: Cholesky of M fails", name);
            let sym = (&mm + mm.transpose()) * 0.5;
            let lmin = sym.symmetric_eigenvalues().min();
            prop_assert!(lmin > 0.0, "{}: λ_min(M) = {:e}", name, lmin);
            let t = rbd::kinetic_energy(m, &mut ws, &q, &qd).unwrap();
            let quad = qd.dot(&(&mm * &qd));
            prop_assert!((quad - 2.0 * t).abs() <= 1e-12 * (1.0 + quad.abs()), "{}: q̇ᵀMq̇ {} vs 2T {}", name, quad, 2.0 * t);
        }
    }

    /// Ṁ = C + Cᵀ, Ṁ by central differences of M along q̇ (h = 1e-6).
    #[test]
    fn mdot_is_c_plus_c_transpose(frac in fractions(), v in speeds(3.0)) {
        for (name, m) in MODELS.iter() {
            let mut ws = Workspace::new(m);
            let (q, qd) = (q_from(m, &frac), vec_from(m.nv(), &v));
            let h = 1e-6;
            let mp = rbd::crba(m, &mut ws, &(&q + &qd * h)).unwrap().clone();
            let mm = rbd::crba(m, &mut ws, &(&q - &qd * h)).unwrap().clone();
            let mdot = (mp - mm) / (2.0 * h);
            let c = rbd::coriolis_matrix(m, &mut ws, &q, &qd).unwrap();
            let e = rel((c + c.transpose()).as_slice(), mdot.as_slice());
            prop_assert!(e < 1e-6, "{}: Ṁ vs C + Cᵀ: {:e}", name, e);
        }
    }

    /// RNEA(q, q̇, q̈) = M q̈ + C q̇ + g.
    #[test]
    fn rnea_is_m_qdd_plus_c_qd_plus_g(frac in fractions(), v in speeds(3.0), a in speeds(10.0)) {
        for (name, m) in MODELS.iter() {
            let mut ws = Workspace::new(m);
            let (q, qd, qdd) = (q_from(m, &frac), vec_from(m.nv(), &v), vec_from(m.nv(), &a));
            let mm = rbd::crba(m, &mut ws, &q).unwrap().clone();
            let c = rbd::coriolis_matrix(m, &mut ws, &q, &qd).unwrap().clone();
            let g = rbd::generalized_gravity(m, &mut ws, &q).unwrap().clone();
            let tau = rbd::rnea(m, &mut ws, &q, &qd, &qdd).unwrap();
            let e = rel(tau.as_slice(), (&mm * &qdd + &c * &qd + &g).as_slice());
            prop_assert!(e < 1e-12, "{}: RNEA vs M q̈ + C q̇ + g: {:e}", name, e);
        }
    }

    /// The fused pass and its getters equal the single algorithms (each on a fresh workspace).
    #[test]
    fn compute_all_terms_equals_the_single_algorithms(
        frac in fractions(),
        v in speeds(3.0),
        frame_pick in 0.0..1.0f64,
    ) {
        for (name, m) in MODELS.iter() {
            let (q, qd) = (q_from(m, &frac), vec_from(m.nv(), &v));
            let fid = FrameId(((frame_pick * m.frames().len() as f64) as usize).min(m.frames().len() - 1));
            let mut ws = Workspace::new(m);
            rbd::compute_all_terms(m, &mut ws, &q, &qd).unwrap();
            let (mf, nf, gf) =
                (ws.mass_matrix().clone(), ws.nonlinear_effects().clone(), ws.gravity_torques().clone());
            let cf = rbd::compute_coriolis(m, &mut ws).unwrap().clone();
            let fm = rbd::get_frame_motion(m, &mut ws, fid).unwrap();
            let (jf, jdf) = (ws.jacobian().clone(), ws.jacobian_dot().clone());

            let mut w1 = Workspace::new(m);
            let checks: [(&str, Vec<f64>, Vec<f64>); 4] = [
                ("M", mf.as_slice().to_vec(), rbd::crba(m, &mut w1, &q).unwrap().as_slice().to_vec()),
                ("C q̇ + g", nf.as_slice().to_vec(), rbd::nonlinear_effects(m, &mut w1, &q, &qd).unwrap().as_slice().to_vec()),
                ("g", gf.as_slice().to_vec(), rbd::generalized_gravity(m, &mut w1, &q).unwrap().as_slice().to_vec()),
                ("C", cf.as_slice().to_vec(), rbd::coriolis_matrix(m, &mut w1, &q, &qd).unwrap().as_slice().to_vec()),
            ];
            for (what, a, b) in &checks {
                let e = rel(a, b);
                prop_assert!(e < 1e-12, "{}: fused {} vs single: {:e}", name, what, e);
            }
            let fr = rbd::frame_motion(m, &mut w1, &q, &qd, fid).unwrap();
            let pairs: [(&str, &[f64], &[f64]); 6] = [
                ("placement translation", fm.placement.translation.as_slice(), fr.placement.translation.as_slice()),
                ("placement rotation", fm.placement.rotation.as_slice(), fr.placement.rotation.as_slice()),
                ("twist", &fm.velocity.to_vector().as_slice().to_vec(), &fr.velocity.to_vector().as_slice().to_vec()),
                ("J̇ q̇", fm.jdot_qd.as_slice(), fr.jdot_qd.as_slice()),
                ("J", jf.as_slice(), w1.jacobian().as_slice()),
                ("J̇", jdf.as_slice(), w1.jacobian_dot().as_slice()),
            ];
            for (what, a, b) in pairs {
                let e = rel(a, b);
                prop_assert!(e < 1e-12, "{}: frame {} fused {} vs frame_motion: {:e}", name, fid.0, what, e);
            }
        }
    }
}
