//! The crate's error type.

/// Errors of the projector and extended-Jacobian computations.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NullspaceError {
    /// A matrix that must be invertible is (numerically) singular: the controller should react
    /// (leave the configuration, change the subordinate task, fall back to impedance).
    #[error("{which} is singular: smallest singular value {sigma_min:e} below the threshold {threshold:e}")]
    Singular {
        /// Which matrix ("J_bar", "J M^-1 J^T", …).
        which: &'static str,
        /// Its smallest singular value (or the failing pivot for a Cholesky factor).
        sigma_min: f64,
        /// The configured threshold.
        threshold: f64,
    },
    /// A matrix that must be symmetric positive definite is not, numerically (a Cholesky pivot
    /// ≤ 0 or below [`crate::dense::SPD_RTOL`] of the largest): e.g. a task Jacobian that lost rank.
    #[error("{which} is not (numerically) positive definite (pivot {index})")]
    NotPositiveDefinite {
        /// Which matrix.
        which: &'static str,
        /// Index of the failing pivot.
        index: usize,
    },
    /// Matrix sizes that do not fit together.
    #[error("{what}: expected {expected_rows} × {expected_cols}, got {rows} × {cols}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Rows required.
        expected_rows: usize,
        /// Columns required.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// A size beyond the documented bound (e.g. [`crate::extended::MAX_JOINTS`]).
    #[error("{what} = {value} exceeds the limit {limit}")]
    TooLarge {
        /// Which size.
        what: &'static str,
        /// The size given.
        value: usize,
        /// The limit.
        limit: usize,
    },
    /// A NaN or infinite entry.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Column-major index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A stage that reads the results of an earlier one ran without it (e.g.
    /// [`crate::ExtendedJacobian::compute_constrained_dynamics`] before a successful
    /// [`crate::ExtendedJacobian::update`] at the same state).
    #[error("{what} needs a successful {needs} at the same state first")]
    StageMissing {
        /// The stage called.
        what: &'static str,
        /// The stage it needs.
        needs: &'static str,
    },
    /// The numerical kernel failed to converge (faer's SVD).
    #[error("{what} did not converge")]
    NoConvergence {
        /// Which decomposition.
        what: &'static str,
    },
}

/// Shorthand for `Result<T, NullspaceError>`.
pub type Result<T> = std::result::Result<T, NullspaceError>;

/// `m` is `rows × cols` with finite entries.
pub(crate) fn check(what: &'static str, m: &nalgebra::DMatrix<f64>, rows: usize, cols: usize) -> Result<()> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(NullspaceError::DimensionMismatch {
            what,
            expected_rows: rows,
            expected_cols: cols,
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    if let Some((index, &value)) = m.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(NullspaceError::NonFinite { what, index, value });
    }
    Ok(())
}
