//! Named dense products on nalgebra storage, allocation-free, on faer's matmul. Each reads like
//! its formula; either factor may be a transpose view [`tr`] (no copy):
//!
//! | call | formula |
//! |---|---|
//! | [`mul`]`(dst, a, b)` | dst = a b |
//! | [`mul_add`]`(dst, a, b)` | dst = dst + a b |
//! | [`mul_sub`]`(dst, a, b)` | dst = dst − a b |
//! | [`neg_mul`]`(dst, a, b)` | dst = −a b |
//! | [`gemm`]`(dst, α, a, b, β)` | dst = α a b + β dst |
//!
//! e.g. `mul(&mut m_bar, tr(&a), &m_a)` is M̄ = Aᵀ (M A) and `mul_sub(&mut d, &x, tr(&y))` is
//! d −= x yᵀ. `dst` must not alias a factor (the borrow checker sees to it).
//!
//! Why not nalgebra's own `mul_to`/`gemm`: for dynamic sizes they hand every product with all
//! dimensions above 5 to `matrixmultiply`, which allocates a packing buffer per call. A result
//! that is a single row or column is computed by plain dot products instead, cheaper than faer's
//! dispatch (J₂-sized tasks, c = 1 contacts). Plain loops for the other robot-sized products
//! (column axpys, n = 7) were measured at twice the time of faer's size-specialised
//! micro-kernels in the proposed law's tick, so those stay on faer.
//!
//! Shapes: with a factor `op(a)` of m × k and `op(b)` of k × n, `dst` is m × n; a mismatch
//! panics.

use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::DMatrix;

/// nalgebra's column-major storage as a faer view of the same memory.
pub(crate) fn view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

/// nalgebra's column-major storage as a mutable faer view of the same memory.
pub(crate) fn view_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = (m.nrows(), m.ncols());
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
}

/// How a matrix enters a product.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Orientation {
    /// As it is: m.
    AsIs,
    /// Transposed: mᵀ.
    Transposed,
}

/// A factor of a product: a matrix as it is (`&m` converts into one) or its transpose
/// ([`tr`]`(&m)`), without a copy.
#[derive(Clone, Copy, Debug)]
pub struct Operand<'a> {
    m: &'a DMatrix<f64>,
    orientation: Orientation,
}

impl<'a> From<&'a DMatrix<f64>> for Operand<'a> {
    /// The matrix as it is.
    #[inline]
    fn from(m: &'a DMatrix<f64>) -> Self {
        Operand { m, orientation: Orientation::AsIs }
    }
}

/// The transpose mᵀ of `m` as a factor of a product (a view, no copy).
#[inline]
pub fn tr(m: &DMatrix<f64>) -> Operand<'_> {
    Operand { m, orientation: Orientation::Transposed }
}

impl Operand<'_> {
    /// Rows and columns of the factor as it enters the product (of mᵀ for a transpose view).
    #[inline]
    pub fn shape(&self) -> (usize, usize) {
        match self.orientation {
            Orientation::AsIs => self.m.shape(),
            Orientation::Transposed => (self.m.ncols(), self.m.nrows()),
        }
    }

    /// Entry (i, j) of the factor as it enters the product.
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        match self.orientation {
            Orientation::AsIs => self.m[(i, j)],
            Orientation::Transposed => self.m[(j, i)],
        }
    }

    /// The factor as a faer view (transposed in place for a transpose view).
    #[inline]
    fn view(&self) -> MatRef<'_, f64> {
        match self.orientation {
            Orientation::AsIs => view(self.m),
            Orientation::Transposed => view(self.m).transpose(),
        }
    }
}

/// `dst = a b`.
#[inline]
pub fn mul<'a, 'b>(dst: &mut DMatrix<f64>, a: impl Into<Operand<'a>>, b: impl Into<Operand<'b>>) {
    product(dst, 0.0, a.into(), b.into(), 1.0);
}

/// `dst = dst + a b`.
#[inline]
pub fn mul_add<'a, 'b>(dst: &mut DMatrix<f64>, a: impl Into<Operand<'a>>, b: impl Into<Operand<'b>>) {
    product(dst, 1.0, a.into(), b.into(), 1.0);
}

/// `dst = dst − a b`.
#[inline]
pub fn mul_sub<'a, 'b>(dst: &mut DMatrix<f64>, a: impl Into<Operand<'a>>, b: impl Into<Operand<'b>>) {
    product(dst, 1.0, a.into(), b.into(), -1.0);
}

/// `dst = −a b`.
#[inline]
pub fn neg_mul<'a, 'b>(dst: &mut DMatrix<f64>, a: impl Into<Operand<'a>>, b: impl Into<Operand<'b>>) {
    product(dst, 0.0, a.into(), b.into(), -1.0);
}

/// `dst = α a b + β dst` (BLAS's gemm; nalgebra's argument order). `β = 0` overwrites `dst`
/// (its old entries, even NaN, do not enter); prefer the named products above where α = ±1 and
/// β ∈ {0, 1}.
#[inline]
pub fn gemm<'a, 'b>(
    dst: &mut DMatrix<f64>,
    alpha: f64,
    a: impl Into<Operand<'a>>,
    b: impl Into<Operand<'b>>,
    beta: f64,
) {
    product(dst, beta, a.into(), b.into(), alpha);
}

/// `dst = α a b + β dst` on faer's matmul, or by dot products for a single row or column.
fn product(dst: &mut DMatrix<f64>, beta: f64, a: Operand<'_>, b: Operand<'_>, alpha: f64) {
    let (m, n) = dst.shape();
    if m == 1 || n == 1 {
        vector_product(dst, beta, a, b, alpha);
        return;
    }
    let accum = if beta == 0.0 {
        Accum::Replace
    } else {
        if beta != 1.0 {
            dst.scale_mut(beta);
        }
        Accum::Add
    };
    faer::linalg::matmul::matmul(view_mut(dst), accum, a.view(), b.view(), alpha, Par::Seq);
}

/// x · y with four partial sums (independent add chains).
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (cx, cy) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = cx.remainder().iter().zip(cy.remainder()).map(|(a, b)| a * b).sum();
    for (a, b) in cx.zip(cy) {
        for l in 0..4 {
            acc[l] += a[l] * b[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// [`product`] when the result is a row or a column: plain dot products.
fn vector_product(dst: &mut DMatrix<f64>, beta: f64, a: Operand<'_>, b: Operand<'_>, alpha: f64) {
    let (m, n) = dst.shape();
    let k = a.shape().1;
    assert!(
        a.shape().0 == m && b.shape() == (k, n),
        "product shapes: dst {m}×{n}, a {:?}, b {:?}",
        a.shape(),
        b.shape()
    );
    for j in 0..n {
        for i in 0..m {
            let mut s = 0.0;
            for p in 0..k {
                s += a.at(i, p) * b.at(p, j);
            }
            dst[(i, j)] = if beta == 0.0 { alpha * s } else { beta * dst[(i, j)] + alpha * s };
        }
    }
}
