//! Damping design by double diagonalisation (Albu-Schäffer, Ott, Frese, Hirzinger, "Cartesian
//! impedance control of redundant robots: recent results with the DLR-light-weight-arms",
//! ICRA 2003; reference \[25\] of Iskandar et al., RA-L 2023, footnote 6).
//!
//! Given the task inertia Λ and stiffness K (both symmetric positive definite), find Q with
//! Λ = QᵀQ and K = Qᵀ K₀ Q (K₀ diagonal) and set D = 2 Qᵀ diag(ζ √k₀ᵢ) Q, so that every modal
//! coordinate of the linearised closed loop Λ ẍ + D ẋ + K x = 0 has damping ratio ζ for the
//! current configuration. With Λ = L Lᵀ and L⁻¹ K L⁻ᵀ = V K₀ Vᵀ: Q = Vᵀ Lᵀ and
//! D = 2 L V diag(ζ√k₀) Vᵀ Lᵀ. Fixed-size (stack) matrices: no allocation.

use nalgebra::{Matrix6, SMatrix};

use crate::error::{ControlError, Result};

macro_rules! modal_damping_fn {
    ($name:ident, $n:literal) => {
        /// Modal damping matrix D for inertia `lambda`, stiffness `k` and damping ratio `zeta`
        #[doc = concat!("(", stringify!($n), " × ", stringify!($n), ").")]
        pub fn $name(
            lambda: &SMatrix<f64, $n, $n>,
            k: &SMatrix<f64, $n, $n>,
            zeta: f64,
        ) -> Result<SMatrix<f64, $n, $n>> {
            let sym = |m: &SMatrix<f64, $n, $n>| (m + m.transpose()) * 0.5;
            let chol = sym(lambda).cholesky().ok_or_else(|| ControlError::InvalidParameter {
                what: "task inertia",
                why: "not positive definite (singular task)".into(),
            })?;
            let l = chol.l();
            let linv = l.try_inverse().ok_or_else(|| ControlError::InvalidParameter {
                what: "task inertia",
                why: "Cholesky factor not invertible".into(),
            })?;
            let a = sym(&(linv * k * linv.transpose()));
            let eig = a.symmetric_eigen();
            let mut d0 = SMatrix::<f64, $n, $n>::zeros();
            for i in 0..$n {
                let k0 = eig.eigenvalues[i];
                if k0.is_nan() || k0 < 0.0 {
                    return Err(ControlError::InvalidParameter {
                        what: "stiffness",
                        why: format!("not positive semi-definite (modal stiffness {k0})"),
                    });
                }
                d0[(i, i)] = 2.0 * zeta * k0.sqrt();
            }
            let lv = l * eig.eigenvectors;
            Ok(sym(&(lv * d0 * lv.transpose())))
        }
    };
}

modal_damping_fn!(modal_damping5, 5);
modal_damping_fn!(modal_damping6, 6);

/// Modal damping for the 6-D Cartesian impedance (alias of the 6 × 6 design).
pub fn modal_damping(lambda: &Matrix6<f64>, k: &Matrix6<f64>, zeta: f64) -> Result<Matrix6<f64>> {
    modal_damping6(lambda, k, zeta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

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
