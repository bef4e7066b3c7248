//! Damping design by double diagonalisation (Albu-Schäffer, Ott, Frese, Hirzinger, "Cartesian
//! impedance control of redundant robots: recent results with the DLR-light-weight-arms",
//! ICRA 2003; reference \[25\] of Iskandar et al., RA-L 2023, footnote 6).
//!
//! Given the task inertia Λ and stiffness K (both symmetric positive definite), find Q with
//! Λ = QᵀQ and K = Qᵀ K₀ Q (K₀ diagonal) and set D = 2 Qᵀ diag(ζ √k₀ᵢ) Q, so that every modal
//! coordinate of the linearised closed loop Λ ẍ + D ẋ + K x = 0 has damping ratio ζ for the
//! current configuration. With Λ = L Lᵀ and L⁻¹ K L⁻ᵀ = V K₀ Vᵀ: Q = Vᵀ Lᵀ and
//! D = 2 L V diag(ζ√k₀) Vᵀ Lᵀ, with diag(√k₀) the square root of the swept, nearly diagonal
//! Vᵀ (L⁻¹ K L⁻ᵀ) V to first order. Fixed-size (stack) matrices: no allocation. The laws keep a
//! [`ModalDamping`] per design so each tick's eigensolve starts from the last tick's V.

use nalgebra::{Matrix6, SMatrix};

use crate::error::{ControlError, Result};

/// The modal damping design with a warm-started eigensolver: the eigenvectors V of the last
/// call start the Jacobi iteration (round-robin ordered) of the next (Golub & Van Loan, Matrix Computations,
/// §8.5), so at 1 kHz, where Λ changes little from tick to tick, one or two sweeps converge.
/// V is re-orthonormalised (modified Gram–Schmidt) before each use. Stack matrices only.
#[derive(Clone, Copy, Debug)]
pub struct ModalDamping<const N: usize> {
    v: SMatrix<f64, N, N>,
}

impl<const N: usize> Default for ModalDamping<N> {
    fn default() -> Self {
        Self { v: SMatrix::identity() }
    }
}

impl<const N: usize> ModalDamping<N> {
    /// Most Jacobi sweeps per call (a cold start converges in about six at N ≤ 6).
    const MAX_SWEEPS: usize = 30;
    /// The sweeps stop when the off-diagonal norm of B = Vᵀ A V is below this fraction of ‖A‖;
    /// the first-order term of B^{1/2} leaves an error of its square (τ within 1.3e-13 of the
    /// design swept to 1e-15 on the benchmark's random states, often a sweep fewer).
    const OFF_RTOL: f64 = 1e-10;

    /// Modal damping matrix D for inertia `lambda`, stiffness `k` and damping ratio `zeta`.
    pub fn compute(
        &mut self,
        lambda: &SMatrix<f64, N, N>,
        k: &SMatrix<f64, N, N>,
        zeta: f64,
    ) -> Result<SMatrix<f64, N, N>> {
        let sym = |m: &SMatrix<f64, N, N>| (m + m.transpose()) * 0.5;
        let chol = sym(lambda).cholesky().ok_or_else(|| ControlError::InvalidParameter {
            what: "task inertia",
            why: "not positive definite (singular task)".into(),
        })?;
        let l = chol.l();
        // L⁻¹ by forward substitution (L is lower triangular: no pivoting LU)
        let linv =
            l.solve_lower_triangular(&SMatrix::identity()).ok_or_else(|| ControlError::InvalidParameter {
                what: "task inertia",
                why: "Cholesky factor not invertible".into(),
            })?;
        let a = sym(&(linv * k * linv.transpose()));
        if !a.iter().all(|x| x.is_finite()) {
            return Err(ControlError::InvalidParameter {
                what: "stiffness",
                why: "L⁻¹ K L⁻ᵀ is not finite".into(),
            });
        }
        // A = V K₀ Vᵀ by cyclic Jacobi from the last V, until B = Vᵀ A V is diagonal to OFF_RTOL
        self.orthonormalize();
        let mut b = self.v.transpose() * a * self.v;
        let scale = a.norm().max(f64::MIN_POSITIVE);
        for _ in 0..Self::MAX_SWEEPS {
            let off: f64 =
                (0..N).flat_map(|i| (0..i).map(move |j| (i, j))).map(|(i, j)| b[(i, j)].powi(2)).sum();
            if off.sqrt() <= Self::OFF_RTOL * scale {
                break;
            }
            self.sweep(&mut b);
        }
        // B^{1/2}: diag(√k₀ᵢ) and, for the off-diagonal rest ε of B, the first-order term
        // εᵢⱼ / (√k₀ᵢ + √k₀ⱼ) (from (diag + E)² = B), exact to O(ε²)
        let mut root = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let k0 = b[(i, i)];
            if k0.is_nan() || k0 < -1e-12 * scale {
                return Err(ControlError::InvalidParameter {
                    what: "stiffness",
                    why: format!("not positive semi-definite (modal stiffness {k0})"),
                });
            }
            root[(i, i)] = k0.max(0.0).sqrt();
        }
        for i in 0..N {
            for j in 0..i {
                let sum = root[(i, i)] + root[(j, j)];
                let e = if sum > 0.0 { 0.5 * (b[(i, j)] + b[(j, i)]) / sum } else { 0.0 };
                root[(i, j)] = e;
                root[(j, i)] = e;
            }
        }
        // D = 2ζ L V B^{1/2} Vᵀ Lᵀ
        let lv = l * self.v;
        Ok(sym(&(lv * root * lv.transpose())) * (2.0 * zeta))
    }

    /// One sweep over every pair (p, q), p < q, in round-robin order (Golub & Van Loan §8.5.4,
    /// the parallel ordering): the pairs of a round are disjoint, so their rotations (sym.schur2)
    /// are all computed from b before any is applied, which is what applying them one by one
    /// would compute. The square roots and divisions of a round then overlap instead of forming
    /// one dependency chain per pair (they were most of the design's time).
    fn sweep(&mut self, b: &mut SMatrix<f64, N, N>) {
        // players 0..m (m even; N itself is a bye when N is odd), m − 1 rounds of m / 2 pairs
        let m = N + N % 2;
        for round in 0..m - 1 {
            let mut rotations = [(0, 0, 1.0, 0.0); N];
            let mut count = 0;
            for k in 0..m / 2 {
                let (p, q) = round_robin_pair(m, round, k);
                if q < N {
                    if let Some((c, s)) = Self::rotation(b, p, q) {
                        rotations[count] = (p, q, c, s);
                        count += 1;
                    }
                }
            }
            for &(p, q, c, s) in &rotations[..count] {
                self.rotate(b, p, q, c, s);
            }
        }
    }

    /// The Jacobi rotation (c, s) zeroing b[p][q] (sym.schur2), none when it is already zero.
    fn rotation(b: &SMatrix<f64, N, N>, p: usize, q: usize) -> Option<(f64, f64)> {
        let bpq = b[(p, q)];
        if bpq == 0.0 {
            return None;
        }
        let tau = (b[(q, q)] - b[(p, p)]) / (2.0 * bpq);
        let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
        let c = 1.0 / (1.0 + t * t).sqrt();
        Some((c, t * c))
    }

    /// Apply the rotation (c, s) in the (p, q) plane to b and accumulate it into V.
    fn rotate(&mut self, b: &mut SMatrix<f64, N, N>, p: usize, q: usize, c: f64, s: f64) {
        // b ← Jᵀ b J, J the rotation in the (p, q) plane
        for r in 0..N {
            let (brp, brq) = (b[(r, p)], b[(r, q)]);
            b[(r, p)] = c * brp - s * brq;
            b[(r, q)] = s * brp + c * brq;
        }
        for r in 0..N {
            let (bpr, bqr) = (b[(p, r)], b[(q, r)]);
            b[(p, r)] = c * bpr - s * bqr;
            b[(q, r)] = s * bpr + c * bqr;
        }
        for r in 0..N {
            let (vrp, vrq) = (self.v[(r, p)], self.v[(r, q)]);
            self.v[(r, p)] = c * vrp - s * vrq;
            self.v[(r, q)] = s * vrp + c * vrq;
        }
    }

    /// Modified Gram–Schmidt on the columns of V (rounding accumulates over many warm starts).
    fn orthonormalize(&mut self) {
        for j in 0..N {
            for i in 0..j {
                let d = self.v.column(i).dot(&self.v.column(j));
                let ci = self.v.column(i).into_owned();
                let mut cj = self.v.column_mut(j);
                cj -= ci * d;
            }
            let nrm = self.v.column(j).norm();
            if nrm.is_finite() && nrm > 1e-8 {
                self.v.column_mut(j).unscale_mut(nrm);
            } else {
                *self = Self::default();
                return;
            }
        }
    }
}

/// Pair k (p < q) of round `round` of the round-robin schedule of `m` (even) players (the circle
/// method: player m − 1 fixed, the others rotating): m − 1 rounds of m / 2 disjoint pairs meet
/// every pair once.
fn round_robin_pair(m: usize, round: usize, k: usize) -> (usize, usize) {
    let (x, y) = if k == 0 { (round, m - 1) } else { ((round + k) % (m - 1), (round + m - 1 - k) % (m - 1)) };
    (x.min(y), x.max(y))
}

/// Modal damping matrix D for inertia `lambda`, stiffness `k` and damping ratio `zeta` (5 × 5),
/// from a cold start ([`ModalDamping`] keeps the eigenvectors between calls).
pub fn modal_damping5(
    lambda: &SMatrix<f64, 5, 5>,
    k: &SMatrix<f64, 5, 5>,
    zeta: f64,
) -> Result<SMatrix<f64, 5, 5>> {
    ModalDamping::<5>::default().compute(lambda, k, zeta)
}

/// Modal damping matrix D (6 × 6), from a cold start.
pub fn modal_damping6(lambda: &Matrix6<f64>, k: &Matrix6<f64>, zeta: f64) -> Result<Matrix6<f64>> {
    ModalDamping::<6>::default().compute(lambda, k, zeta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn a_sweep_meets_every_pair_once_in_disjoint_rounds() {
        for n in [2usize, 5, 6, 7] {
            let m = n + n % 2;
            let mut seen = std::collections::BTreeMap::new();
            for round in 0..m - 1 {
                let pairs: Vec<_> = (0..m / 2).map(|k| round_robin_pair(m, round, k)).collect();
                let mut used: Vec<usize> = pairs.iter().flat_map(|&(p, q)| [p, q]).collect();
                used.sort_unstable();
                used.dedup();
                assert_eq!(used.len(), m, "n = {n}, round {round}: pairs not disjoint {pairs:?}");
                for (p, q) in pairs.into_iter().filter(|&(_, q)| q < n) {
                    *seen.entry((p, q)).or_insert(0) += 1;
                }
            }
            assert_eq!(seen.len(), n * (n - 1) / 2, "n = {n}");
            assert!(seen.values().all(|&c| c == 1), "n = {n}: {seen:?}");
        }
    }

    #[test]
    fn every_mode_gets_the_damping_ratio() {
        // Λ and K random SPD; in the modal coordinates the damping ratio is ζ for each mode
        let b = SMatrix::<f64, 5, 5>::from_fn(|i, j| {
            ((i * 7 + j * 3) % 5) as f64 * 0.1 + if i == j { 1.0 } else { 0.0 }
        });
        let lambda = b * b.transpose();
        let k =
            SMatrix::<f64, 5, 5>::from_diagonal(&nalgebra::Vector5::new(1500.0, 1500.0, 300.0, 300.0, 300.0));
        let d = modal_damping5(&lambda, &k, 0.7).unwrap();
        // generalized eigenproblem K v = ω² Λ v: vᵀ D v = 2 ζ ω vᵀ Λ v
        let l = lambda.cholesky().unwrap().l();
        let li = l.try_inverse().unwrap();
        let eig = (li * k * li.transpose()).symmetric_eigen();
        for i in 0..5 {
            let v = li.transpose() * eig.eigenvectors.column(i);
            let w = eig.eigenvalues[i].sqrt();
            let ratio = (v.transpose() * d * v)[0] / (2.0 * w * (v.transpose() * lambda * v)[0]);
            assert!((ratio - 0.7).abs() < 1e-10, "mode {i}: ζ = {ratio}");
        }
        // for Λ = m I, K = k I: D = 2 ζ √(k m) I
        let d = modal_damping5(&(SMatrix::identity() * 2.0), &(SMatrix::identity() * 800.0), 1.0).unwrap();
        assert!((d - SMatrix::<f64, 5, 5>::identity() * 80.0).amax() < 1e-9);
    }
}
