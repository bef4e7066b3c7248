//! Allocation-free dense factorisations on nalgebra storage: SVD of a square matrix (faer; both
//! are column-major, so faer views the same memory), the inverses of a symmetric positive
//! definite and of a general square matrix. The products are [`crate::kernels`], σ_max for the
//! conditioning check is [`crate::conditioning`].
//!
//! faer's in-place kernels take their scratch as a `MemStack`; [`Dense`] owns a `MemBuffer`
//! sized once for the largest problem, so the per-step calls never allocate.

use faer::Par;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::svd::{self, ComputeSvdVectors};
use nalgebra::{DMatrix, DVector};

use crate::error::{NullspaceError, Result};
use crate::kernels::{view, view_mut};

/// A symmetric matrix whose smallest Cholesky pivot² is below this fraction of the largest is
/// treated as singular (its inverse would carry no correct digits beyond ~4).
pub const SPD_RTOL: f64 = 1e-12;

/// Scratch for SVDs of n × n and SPD inverses up to n × n.
pub struct Dense {
    n: usize,
    buf: MemBuffer,
    tmp: DMatrix<f64>,
    perm: Vec<usize>,
}

impl std::fmt::Debug for Dense {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dense").field("n", &self.n).finish_non_exhaustive()
    }
}

impl Dense {
    /// Scratch for matrices up to `n × n`.
    pub fn new(n: usize) -> Self {
        let req = StackReq::any_of(&[
            svd::svd_scratch::<f64>(
                n,
                n,
                ComputeSvdVectors::Full,
                ComputeSvdVectors::Full,
                Par::Seq,
                Default::default(),
            ),
            llt::factor::cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default()),
            llt::inverse::inverse_scratch::<f64>(n, Par::Seq),
        ]);
        Self { n, buf: MemBuffer::new(req), tmp: DMatrix::zeros(n, n), perm: vec![0; n] }
    }

    /// Full SVD `a = U diag(s) Vᵀ` of a square matrix, singular values descending.
    pub fn svd(
        &mut self,
        a: &DMatrix<f64>,
        s: &mut DVector<f64>,
        u: &mut DMatrix<f64>,
        v: &mut DMatrix<f64>,
    ) -> Result<()> {
        let n = a.nrows();
        debug_assert!(n <= self.n && a.ncols() == n && s.len() == n);
        let stack = MemStack::new(&mut self.buf);
        let sd = faer::diag::DiagMut::from_slice_mut(s.as_mut_slice());
        svd::svd(view(a), sd, Some(view_mut(u)), Some(view_mut(v)), Par::Seq, stack, Default::default())
            .map_err(|_| NullspaceError::NoConvergence { what: "SVD" })
    }

    /// Inverse of a symmetric positive definite `a` (k × k, k ≤ n) into `out`; a non-positive
    /// or relatively tiny pivot ([`SPD_RTOL`]) is [`NullspaceError::NotPositiveDefinite`] for
    /// `which`. Cholesky a = L Lᵀ (Golub & Van Loan, Alg. 4.2.1), L⁻¹ in place, then
    /// a⁻¹ = L⁻ᵀ L⁻¹; plain loops, which beat faer's dispatch at robot sizes (k ≤ 7 here).
    pub fn spd_inverse(
        &mut self,
        which: &'static str,
        a: &DMatrix<f64>,
        out: &mut DMatrix<f64>,
    ) -> Result<()> {
        let k = a.nrows();
        debug_assert!(k <= self.n && a.ncols() == k && out.shape() == (k, k));
        let l = &mut self.tmp.as_mut_slice()[..k * k];
        l.copy_from_slice(a.as_slice());
        let at = |i: usize, j: usize| j * k + i;
        // a = L Lᵀ, column by column (lower triangle; the upper one is ignored)
        let (mut lo, mut hi, mut lo_at) = (f64::INFINITY, 0.0_f64, 0);
        for j in 0..k {
            let mut d = l[at(j, j)];
            for p in 0..j {
                d -= l[at(j, p)] * l[at(j, p)];
            }
            if !(d > 0.0) {
                return Err(NullspaceError::NotPositiveDefinite { which, index: j });
            }
            let d = d.sqrt();
            l[at(j, j)] = d;
            if d < lo {
                (lo, lo_at) = (d, j);
            }
            hi = hi.max(d);
            for i in j + 1..k {
                let mut s = l[at(i, j)];
                for p in 0..j {
                    s -= l[at(i, p)] * l[at(j, p)];
                }
                l[at(i, j)] = s / d;
            }
        }
        // numerically singular: a pivot below SPD_RTOL of the largest (squared ratio)
        if lo * lo < SPD_RTOL * hi * hi {
            return Err(NullspaceError::NotPositiveDefinite { which, index: lo_at });
        }
        // L⁻¹ in place (lower triangular), by columns
        for j in 0..k {
            l[at(j, j)] = 1.0 / l[at(j, j)];
            for i in j + 1..k {
                let mut s = 0.0;
                for p in j..i {
                    s -= l[at(i, p)] * l[at(p, j)];
                }
                l[at(i, j)] = s / l[at(i, i)];
            }
        }
        // a⁻¹ = L⁻ᵀ L⁻¹: entry (i, j), i ≥ j, is Σ_{p ≥ i} L⁻¹[p, i] L⁻¹[p, j]
        for j in 0..k {
            for i in j..k {
                let mut s = 0.0;
                for p in i..k {
                    s += l[at(p, i)] * l[at(p, j)];
                }
                out[(i, j)] = s;
                out[(j, i)] = s;
            }
        }
        Ok(())
    }

    /// Inverse of a square `a` (n × n) into `out` by LU with partial pivoting (Golub & Van Loan,
    /// Matrix Computations, Alg. 3.4.1), then one forward and back substitution per column.
    /// Returns the smallest |pivot|; a zero or non-finite pivot is `None` (singular).
    pub fn lu_inverse(&mut self, a: &DMatrix<f64>, out: &mut DMatrix<f64>) -> Option<f64> {
        let n = a.nrows();
        debug_assert!(n <= self.n && a.ncols() == n && out.shape() == (n, n));
        let lu = &mut self.tmp.as_mut_slice()[..n * n];
        lu.copy_from_slice(a.as_slice());
        let mut min_pivot = f64::INFINITY;
        for k in 0..n {
            // pivot: the largest |entry| of column k at or below the diagonal
            let col_k = &lu[k * n..(k + 1) * n];
            let (mut p, mut best) = (k, col_k[k].abs());
            for (i, v) in col_k.iter().enumerate().skip(k + 1) {
                if v.abs() > best {
                    (p, best) = (i, v.abs());
                }
            }
            if !(best.is_finite() && best > 0.0) {
                return None;
            }
            min_pivot = min_pivot.min(best);
            self.perm[k] = p;
            if p != k {
                for col in lu.chunks_exact_mut(n) {
                    col.swap(k, p);
                }
            }
            // eliminate below the pivot: L multipliers in place, then the Schur complement
            let (left, right) = lu.split_at_mut((k + 1) * n);
            let col_k = &mut left[k * n..];
            let inv = 1.0 / col_k[k];
            col_k[k + 1..].iter_mut().for_each(|x| *x *= inv);
            let l_k = &col_k[k + 1..];
            for col_j in right.chunks_exact_mut(n) {
                let u_kj = col_j[k];
                if u_kj != 0.0 {
                    col_j[k + 1..].iter_mut().zip(l_k).for_each(|(x, l)| *x -= l * u_kj);
                }
            }
        }
        // out = P I, then L y = P e_j and U x = y for every column
        out.fill(0.0);
        for j in 0..n {
            out[(j, j)] = 1.0;
        }
        for k in 0..n {
            let p = self.perm[k];
            if p != k {
                out.swap_rows(k, p);
            }
        }
        let lu = &*lu;
        for col in out.as_mut_slice().chunks_exact_mut(n) {
            for k in 0..n {
                let y = col[k];
                if y != 0.0 {
                    let l_k = &lu[k * n + k + 1..(k + 1) * n];
                    col[k + 1..].iter_mut().zip(l_k).for_each(|(x, l)| *x -= l * y);
                }
            }
            for k in (0..n).rev() {
                col[k] /= lu[k * n + k];
                let x = col[k];
                let u_k = &lu[k * n..k * n + k];
                col[..k].iter_mut().zip(u_k).for_each(|(c, u)| *c -= u * x);
            }
        }
        Some(min_pivot)
    }
}
