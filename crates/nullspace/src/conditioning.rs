//! The largest singular value of a small square matrix, for the per-tick conditioning check of
//! J̄ (σ_min(J̄) = 1/σ_max(A), σ_max(J̄)): σ_max(a)² is the largest eigenvalue λ₁ of the Gram
//! matrix B = a aᵀ (the same eigenvalues as aᵀa), found by **repeated squaring** of B (each squaring doubles the power of a
//! power iteration: after s squarings B^(2^s) ∝ v₁v₁ᵀ up to (λ₂/λ₁)^(2^s)).
//!
//! The estimate is the weighted mean ρ = ⟨X, B⟩ = Σλᵢ^(m+1) / Σλᵢ^m of B's eigenvalues with X =
//! B^m / tr(B^m), so it is never above λ₁ (σ_min(J̄) = 1/√ρ(AᵀA) is approached from above, the
//! safe side for a singularity threshold) and converges at the rate (λ₂/λ₁)^m, m = 2^s: the
//! squaring stops when ρ changes by less than [`RTOL`] (relative), which leaves an error of
//! about RTOL² (1e-14), or at most λ₁ − λ₂ when the two largest eigenvalues nearly coincide. Why not the power iteration: its n-vector mat-vecs are a chain
//! of dependent dot products (latency-bound, 40 iterations per tick on random states, about a
//! third of the proposed law's tick); a squaring is n² independent axpys of length n
//! (vectorised), and five to eight of them converge. It needs no warm start, so the result depends on the
//! state only, not on the previous tick.
//!
//! Entries of X below [`FLUSH`] (X has trace 1, |Xᵢⱼ| ≤ 1) are set to zero: the components of
//! small eigenvalues would otherwise pass through subnormal numbers, which are slow, on the way
//! to zero. Allocation-free after [`SigmaMax::new`].

use nalgebra::DMatrix;

use crate::kernels::dot;

/// Relative change of ρ below which the squaring stops. The error of ρ roughly squares with
/// every squaring (e(2m) ≤ e(m)²/(n − 1) relative), and the change is about the error of the
/// previous ρ, so the returned ρ is accurate to about RTOL², rounding level, when λ₂/λ₁ is not
/// close to 1. When it is, ρ barely changes and the squaring stops early, with an error of at
/// most λ₁ − λ₂ (ρ is a weighted mean of eigenvalues that puts almost all weight on λ₁ and λ₂).
pub const RTOL: f64 = 1e-7;

/// Most squarings (2³⁰ power steps), a bound on the loop for any input.
pub const MAX_SQUARINGS: usize = 30;

/// Entries of the normalised power X below this magnitude are flushed to zero.
pub const FLUSH: f64 = 1e-150;

/// Scratch for σ_max of n × n matrices.
#[derive(Debug, Clone)]
pub struct SigmaMax {
    /// B = a aᵀ.
    gram: DMatrix<f64>,
    /// X = B^m / tr(B^m) and the next power.
    x: DMatrix<f64>,
    y: DMatrix<f64>,
    squarings: usize,
}

impl SigmaMax {
    /// Scratch for n × n matrices.
    pub fn new(n: usize) -> Self {
        Self { gram: DMatrix::zeros(n, n), x: DMatrix::zeros(n, n), y: DMatrix::zeros(n, n), squarings: 0 }
    }

    /// σ_max(a) of a square `a` (the size given to [`SigmaMax::new`]), from below; NaN when `a`
    /// has a non-finite entry, 0 for a = 0.
    pub fn compute(&mut self, a: &DMatrix<f64>) -> f64 {
        let n = self.gram.nrows();
        debug_assert_eq!(a.shape(), (n, n));
        self.squarings = 0;
        // B = a aᵀ, X = B / tr(B)
        gram(a.as_slice(), self.gram.as_mut_slice(), n);
        let trace_b = trace(self.gram.as_slice(), n);
        if !(trace_b.is_finite() && trace_b > 0.0) {
            return trace_b.sqrt();
        }
        self.x.copy_from(&self.gram);
        self.x.unscale_mut(trace_b);
        // ρ = ⟨X, B⟩ (the entries as one vector)
        let mut rho = dot(self.x.as_slice(), self.gram.as_slice());
        for _ in 0..MAX_SQUARINGS {
            // X ← X² / tr(X²)
            gram(self.x.as_slice(), self.y.as_mut_slice(), n);
            let t = trace(self.y.as_slice(), n);
            let inv_t = 1.0 / t;
            for v in self.y.as_mut_slice() {
                let s = *v * inv_t;
                *v = if s.abs() < FLUSH { 0.0 } else { s };
            }
            std::mem::swap(&mut self.x, &mut self.y);
            self.squarings += 1;
            let next = dot(self.x.as_slice(), self.gram.as_slice());
            let converged = (next - rho).abs() <= RTOL * next;
            rho = next;
            if converged || !rho.is_finite() {
                break;
            }
        }
        rho.max(0.0).sqrt()
    }
}

impl SigmaMax {
    /// Squarings of the last [`SigmaMax::compute`].
    pub fn squarings(&self) -> usize {
        self.squarings
    }
}

/// `out = a aᵀ` for a column-major n × n `a` (for a symmetric `a`, a²), as the sum of the
/// outer products of a's columns: out[:, j] += a[:, k] a[j, k]. Fixed-size code for the robot
/// sizes n = 6, 7, 8 (unrolled and vectorised by the compiler: a tenth of the instructions of
/// the run-time-size loop at n = 7, measured).
fn gram(a: &[f64], out: &mut [f64], n: usize) {
    match n {
        6 => gram_fixed::<6>(a, out),
        7 => gram_fixed::<7>(a, out),
        8 => gram_fixed::<8>(a, out),
        _ => gram_dyn(a, out, n),
    }
}

/// [`gram`] for n = N known at compile time, one output column at a time (it stays in
/// registers): out[:, j] = Σ_k a[:, k] a[j, k].
fn gram_fixed<const N: usize>(a: &[f64], out: &mut [f64]) {
    let (cols, _) = a.as_chunks::<N>();
    let (out_cols, _) = out.as_chunks_mut::<N>();
    let cols = &cols[..N];
    for (j, out_j) in out_cols[..N].iter_mut().enumerate() {
        let mut acc = [0.0; N];
        for col_k in cols {
            let a_jk = col_k[j];
            for (o, x) in acc.iter_mut().zip(col_k) {
                *o += x * a_jk;
            }
        }
        *out_j = acc;
    }
}

/// [`gram`] for any n.
fn gram_dyn(a: &[f64], out: &mut [f64], n: usize) {
    out.fill(0.0);
    for k in 0..n {
        let col_k = &a[k * n..(k + 1) * n];
        for (j, out_j) in out.chunks_exact_mut(n).enumerate() {
            let a_jk = col_k[j];
            for (o, x) in out_j.iter_mut().zip(col_k) {
                *o += x * a_jk;
            }
        }
    }
}

/// tr(a) of a column-major n × n `a`.
fn trace(a: &[f64], n: usize) -> f64 {
    (0..n).map(|i| a[i * n + i]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// σ_max by faer's SVD, the reference.
    fn svd_sigma_max(a: &DMatrix<f64>) -> f64 {
        a.clone().svd(false, false).singular_values.max()
    }

    #[test]
    fn equals_the_largest_singular_value() {
        let mut s = SigmaMax::new(7);
        // a few fixed matrices with spread singular values, a near-double σ₁, and a rank-1 one
        for k in 0..40 {
            let a = DMatrix::from_fn(7, 7, |i, j| {
                let x = ((i * 13 + j * 7 + k * 5) % 17) as f64 / 17.0 - 0.5;
                x + if i == j { (k % 5) as f64 * 0.3 } else { 0.0 }
            });
            let (got, want) = (s.compute(&a), svd_sigma_max(&a));
            assert!(got <= want * (1.0 + 1e-15), "{k}: {got} above σ_max {want}");
            assert!((got - want).abs() <= 1e-12 * want, "{k}: {got} vs {want}");
        }
        // a few squarings for a spread spectrum; the run-time-size path (n = 3, 9) the same
        assert!(s.squarings() <= 12, "{} squarings", s.squarings());
        for n in [3, 9] {
            let mut sn = SigmaMax::new(n);
            let a = DMatrix::from_fn(n, n, |i, j| ((i * 5 + j * 3) % 7) as f64 / 7.0 - 0.4);
            let (got, want) = (sn.compute(&a), svd_sigma_max(&a));
            assert!((got - want).abs() <= 1e-12 * want, "n = {n}: {got} vs {want}");
        }
        // σ₁ − σ₂ = 1e-9: ρ hardly changes, so the squaring stops early, between σ₂ and σ₁
        let mut a = DMatrix::<f64>::identity(7, 7);
        a[(0, 0)] = 1.0 + 1e-9;
        let got = s.compute(&a);
        assert!((1.0..=1.0 + 1e-9).contains(&got), "{got}");
        let u = DMatrix::from_fn(7, 1, |i, _| i as f64 - 3.0);
        let rank1 = &u * u.transpose();
        assert!((s.compute(&rank1) - svd_sigma_max(&rank1)).abs() < 1e-12 * svd_sigma_max(&rank1));
    }

    #[test]
    fn zero_and_non_finite() {
        let mut s = SigmaMax::new(3);
        assert_eq!(s.compute(&DMatrix::zeros(3, 3)), 0.0);
        let mut a = DMatrix::<f64>::identity(3, 3);
        a[(1, 2)] = f64::NAN;
        assert!(s.compute(&a).is_nan());
        a[(1, 2)] = f64::INFINITY;
        assert!(!(s.compute(&a) < f64::INFINITY));
    }
}
