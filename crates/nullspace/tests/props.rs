//! Property tests (proptest): the task projector near regular poses of the LWR IV+ and the
//! Panda, and the dense kernels (the products of `kernels`, SPD and LU inverses) against nalgebra.

mod common;

use std::sync::LazyLock;

use common::*;
use nalgebra::{DMatrix, DVector};
use nullspace::TaskProjector;
use nullspace::dense::Dense;
use nullspace::kernels::{self, Operand, gemm, tr};
use proptest::prelude::*;
use rbd::{FrameId, Model};

/// (model, tool frame, a regular pose), loaded once.
static ROBOTS: LazyLock<Vec<(Model, FrameId, DVector<f64>)>> = LazyLock::new(|| {
    let (l, lt) = lwr();
    let (p, pt) = panda();
    vec![
        (l, lt, DVector::from_vec(vec![0.1, 0.7, 0.1, -1.3, 0.1, 1.0, 0.2])),
        (p, pt, DVector::from_vec(vec![0.1, 0.3, 0.1, -2.0, 0.1, 2.2, 0.5, 0.02, 0.02])),
    ]
});

/// Largest matrix side of the dense-kernel properties.
const K: usize = 12;

fn entries() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0..1.0f64, K * K)
}

fn mat(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(r, c, &v[..r * c])
}

/// `m` as a factor, transposed when `transposed`.
fn factor(m: &DMatrix<f64>, transposed: bool) -> Operand<'_> {
    if transposed { tr(m) } else { m.into() }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// J N = 0, N² = N, J J^{M+} = I, J M⁻¹ Nᵀ = 0, M⁻¹ Nᵀ = N M⁻¹, Λ symmetric positive definite and equal to
    /// (J M⁻¹ Jᵀ)⁻¹ by nalgebra's general inverse, for the 6-D tool task.
    #[test]
    fn task_projector_properties(dq in prop::collection::vec(-0.3..0.3f64, 9)) {
        for (m, tool, q0) in ROBOTS.iter() {
            let n = m.nv();
            // arm joints ±0.3 rad about the pose; the Panda's fingers (7, 8) within their range
            let q = DVector::from_fn(n, |i, _| q0[i] + if i < 7 { dq[i] } else { dq[i] / 30.0 });
            let t = tasks(m, *tool, &q, &DVector::zeros(n));
            let mut p = TaskProjector::new(n, 6);
            p.update(&t.j6, &t.minv).unwrap();
            let jmj = &t.j6 * &t.minv * t.j6.transpose();
            let ev = jmj.clone().symmetric_eigenvalues();
            let kappa = ev.max() / ev.min();
            let tol = 1e-16 * kappa + 1e-12;
            let (nv, nt) = (p.null_space_velocity(), p.null_space_torque());
            let jn = (&t.j6 * nv).amax();
            prop_assert!(jn < tol, "J N = {:e} (κ {:e})", jn, kappa);
            let e = rel((nv * nv).as_slice(), nv.as_slice());
            prop_assert!(e < tol, "N² − N: {:e}", e);
            let e = rel((&t.j6 * p.dyn_consistent_inverse()).as_slice(), DMatrix::<f64>::identity(6, 6).as_slice());
            prop_assert!(e < tol, "J J^M+ − I: {:e}", e);
            let jminv = &t.j6 * &t.minv;
            let acc = (&jminv * nt).amax();
            prop_assert!(acc < tol * jminv.amax(), "J M⁻¹ Nᵀ = {:e}", acc);
            // Nᵀ is the torque form of this N: M⁻¹ Nᵀ = N M⁻¹
            let e = rel((&t.minv * nt).as_slice(), (nv * &t.minv).as_slice());
            prop_assert!(e < tol, "M⁻¹ Nᵀ vs N M⁻¹: {:e}", e);
            let lam = p.lambda();
            let e = rel(lam.as_slice(), lam.transpose().as_slice());
            prop_assert!(e < 1e-14, "Λ asymmetric: {:e}", e);
            prop_assert!(lam.clone().cholesky().is_some(), "Λ not positive definite");
            prop_assert!(lam.clone().symmetric_eigenvalues().min() > 0.0);
            let lam_ref = jmj.try_inverse().unwrap();
            let e = rel(lam.as_slice(), lam_ref.as_slice());
            prop_assert!(e < 1e-16 * kappa * kappa + 1e-12, "Λ vs (J M⁻¹ Jᵀ)⁻¹: {:e} (κ {:e})", e, kappa);
        }
    }

    /// gemm: c = α op(a) op(b) + β c for every transpose pair, shapes 1..12, β ∈ {0, 1, ½}.
    #[test]
    fn gemm_matches_nalgebra(
        r in 1..=K, k in 1..=K, c in 1..=K,
        ta in any::<bool>(), tb in any::<bool>(),
        beta in prop::sample::select(vec![0.0, 1.0, 0.5]),
        alpha in -2.0..2.0f64,
        va in entries(), vb in entries(), vc in entries(),
    ) {
        let a = if ta { mat(k, r, &va) } else { mat(r, k, &va) };
        let b = if tb { mat(c, k, &vb) } else { mat(k, c, &vb) };
        let c0 = mat(r, c, &vc);
        let (oa, ob) = (if ta { a.transpose() } else { a.clone() }, if tb { b.transpose() } else { b.clone() });
        let expect = alpha * oa * ob + beta * &c0;
        let mut out = c0.clone();
        gemm(&mut out, alpha, factor(&a, ta), factor(&b, tb), beta);
        let e = rel(out.as_slice(), expect.as_slice());
        prop_assert!(e < 1e-12, "gemm {}x{}x{} ta={} tb={} β={}: {:e}", r, k, c, ta, tb, beta, e);
    }

    /// The same above [`kernels::SMALL`] (faer's matmul).
    #[test]
    fn large_gemm_matches_nalgebra(
        r in 15..=20usize, k in 15..=20usize, c in 15..=20usize,
        ta in any::<bool>(), tb in any::<bool>(), alpha in -2.0..2.0f64,
    ) {
        let f = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.5;
        let a = if ta { DMatrix::from_fn(k, r, f) } else { DMatrix::from_fn(r, k, f) };
        let b = if tb { DMatrix::from_fn(c, k, f) } else { DMatrix::from_fn(k, c, f) };
        let c0 = DMatrix::from_fn(r, c, |i, j| f(j, i));
        let (oa, ob) = (if ta { a.transpose() } else { a.clone() }, if tb { b.transpose() } else { b.clone() });
        let expect = alpha * oa * ob + 0.5 * &c0;
        let mut out = c0.clone();
        gemm(&mut out, alpha, factor(&a, ta), factor(&b, tb), 0.5);
        let e = rel(out.as_slice(), expect.as_slice());
        prop_assert!(e < 1e-12, "gemm {}x{}x{} ta={} tb={}: {:e}", r, k, c, ta, tb, e);
    }

    /// The named products are gemm with their coefficients, to the bit: mul (α = 1, β = 0),
    /// mul_add (1, 1), mul_sub (−1, 1), neg_mul (−1, 0), for every transpose pair.
    #[test]
    fn named_products_are_gemm(
        r in 1..=K, k in 1..=K, c in 1..=K,
        ta in any::<bool>(), tb in any::<bool>(),
        va in entries(), vb in entries(), vc in entries(),
    ) {
        let a = if ta { mat(k, r, &va) } else { mat(r, k, &va) };
        let b = if tb { mat(c, k, &vb) } else { mat(k, c, &vb) };
        let c0 = mat(r, c, &vc);
        type Named = fn(&mut DMatrix<f64>, Operand<'_>, Operand<'_>);
        let named: [(&str, Named, f64, f64); 4] = [
            ("mul", |d, a, b| kernels::mul(d, a, b), 1.0, 0.0),
            ("mul_add", |d, a, b| kernels::mul_add(d, a, b), 1.0, 1.0),
            ("mul_sub", |d, a, b| kernels::mul_sub(d, a, b), -1.0, 1.0),
            ("neg_mul", |d, a, b| kernels::neg_mul(d, a, b), -1.0, 0.0),
        ];
        for (name, f, alpha, beta) in named {
            let (mut got, mut want) = (c0.clone(), c0.clone());
            f(&mut got, factor(&a, ta), factor(&b, tb));
            gemm(&mut want, alpha, factor(&a, ta), factor(&b, tb), beta);
            let same = got.iter().zip(want.iter()).all(|(x, y)| x.to_bits() == y.to_bits());
            prop_assert!(same, "{} {}x{}x{} ta={} tb={}", name, r, k, c, ta, tb);
        }
    }

    /// spd_inverse of B Bᵀ + k I (well conditioned) equals nalgebra's inverse.
    #[test]
    fn spd_inverse_matches_nalgebra(k in 1..=K, vb in entries()) {
        let b = mat(k, k, &vb);
        let a = &b * b.transpose() + DMatrix::<f64>::identity(k, k) * k as f64;
        let mut out = DMatrix::zeros(k, k);
        Dense::new(K).spd_inverse("test", &a, &mut out).unwrap();
        let expect = a.clone().try_inverse().unwrap();
        let e = rel(out.as_slice(), expect.as_slice());
        prop_assert!(e < 1e-12, "spd_inverse k={}: {:e}", k, e);
    }

    /// lu_inverse of a row-permuted B + k I (pivoting needed, well conditioned) equals
    /// nalgebra's inverse; the returned smallest pivot is positive.
    #[test]
    fn lu_inverse_matches_nalgebra(
        (k, perm) in (1..=K).prop_flat_map(|k| (Just(k), Just((0..k).collect::<Vec<_>>()).prop_shuffle())),
        vb in entries(),
    ) {
        let b = mat(k, k, &vb) + DMatrix::<f64>::identity(k, k) * (k as f64 + 1.0);
        let a = DMatrix::from_fn(k, k, |i, j| b[(perm[i], j)]);
        let mut out = DMatrix::zeros(k, k);
        let pivot = Dense::new(K).lu_inverse(&a, &mut out);
        prop_assert!(pivot.is_some_and(|p| p > 0.0), "pivot {:?}", pivot);
        let expect = a.clone().try_inverse().unwrap();
        let e = rel(out.as_slice(), expect.as_slice());
        prop_assert!(e < 1e-12, "lu_inverse k={}: {:e}", k, e);
    }
}
