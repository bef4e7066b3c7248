//! Allocation-free dense kernels on faer behind one adapter: SVD of a square matrix and the
//! inverse of a symmetric positive definite one, on nalgebra storage (both are column-major,
//! so faer views the same memory).
//!
//! faer's in-place kernels take their scratch as a `MemStack`; [`Dense`] owns a `MemBuffer`
//! sized once for the largest problem, so the per-step calls never allocate.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};

use crate::error::{NullspaceError, Result};

/// A symmetric matrix whose smallest Cholesky pivot² is below this fraction of the largest is
/// treated as singular (its inverse would carry no correct digits beyond ~4).
pub const SPD_RTOL: f64 = 1e-12;

/// Scratch for SVDs of n × n and SPD inverses up to n × n.
pub struct Dense {
    n: usize,
    buf: MemBuffer,
    tmp: DMatrix<f64>,
}

fn view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

fn view_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = (m.nrows(), m.ncols());
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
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
        Self { n, buf: MemBuffer::new(req), tmp: DMatrix::zeros(n, n) }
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
    /// `which`.
    pub fn spd_inverse(
        &mut self,
        which: &'static str,
        a: &DMatrix<f64>,
        out: &mut DMatrix<f64>,
    ) -> Result<()> {
        let k = a.nrows();
        debug_assert!(k <= self.n && a.ncols() == k && out.shape() == (k, k));
        // factor a copy in the top-left k × k of the scratch matrix
        let mut l = view_mut(&mut self.tmp).submatrix_mut(0, 0, k, k);
        l.copy_from(view(a));
        let stack = MemStack::new(&mut self.buf);
        llt::factor::cholesky_in_place(l.as_mut(), Default::default(), Par::Seq, stack, Default::default())
            .map_err(|e| match e {
            llt::factor::LltError::NonPositivePivot { index } => {
                NullspaceError::NotPositiveDefinite { which, index }
            }
        })?;
        // numerically singular: a pivot below SPD_RTOL of the largest (squared ratio)
        let (mut lo, mut hi, mut at) = (f64::INFINITY, 0.0_f64, 0);
        for i in 0..k {
            let d = l[(i, i)];
            if d < lo {
                lo = d;
                at = i;
            }
            hi = hi.max(d);
        }
        if lo * lo < SPD_RTOL * hi * hi {
            return Err(NullspaceError::NotPositiveDefinite { which, index: at });
        }
        let stack = MemStack::new(&mut self.buf);
        llt::inverse::inverse(view_mut(out), l.as_ref(), Par::Seq, stack);
        // faer writes the lower triangle: mirror it
        for j in 0..k {
            for i in 0..j {
                out[(i, j)] = out[(j, i)];
            }
        }
        Ok(())
    }
}

/// `c = α op(a) op(b) + β c` with op the identity or the transpose (`ta`, `tb`), on faer's
/// matmul: nalgebra's dynamic-size `mul_to`/`gemm` hand products with every dimension above 5
/// to `matrixmultiply`, which allocates a packing buffer per call.
#[allow(clippy::too_many_arguments)]
pub fn gemm(
    c: &mut DMatrix<f64>,
    beta: f64,
    a: &DMatrix<f64>,
    ta: bool,
    b: &DMatrix<f64>,
    tb: bool,
    alpha: f64,
) {
    use faer::Accum;
    let (av, bv) = (view(a), view(b));
    let av = if ta { av.transpose() } else { av };
    let bv = if tb { bv.transpose() } else { bv };
    let accum = if beta == 0.0 {
        Accum::Replace
    } else {
        if beta != 1.0 {
            c.scale_mut(beta);
        }
        Accum::Add
    };
    faer::linalg::matmul::matmul(view_mut(c), accum, av, bv, alpha, Par::Seq);
}
