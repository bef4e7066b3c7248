//! The crate's error type: a control step never returns NaN or panics.

/// Errors of a control step or of a controller's set-up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A non-finite input (state, measured force, reference).
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A vector of the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A gain or parameter out of range.
    #[error("invalid parameter {what}: {why}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// Why.
        why: String,
    },
    /// The computed torque is not finite (should not happen after validation; reported, not sent).
    #[error(
        "computed torque is not finite at joint '{joint}' (index {index}): {cause} overflowed \
         (check the gains and the force and path magnitudes)"
    )]
    NonFiniteTorque {
        /// Joint index.
        index: usize,
        /// The joint's name in the model.
        joint: String,
        /// The term that was not finite first ("the pressing force F_Φ", "gravity", …).
        cause: &'static str,
    },
    /// The controller does not offer this operation (e.g. online tuning of a custom law).
    #[error("{controller}: {what} is not supported")]
    Unsupported {
        /// The operation.
        what: &'static str,
        /// The controller's name.
        controller: String,
    },
    /// An error of the dynamics layer.
    #[error(transparent)]
    Rbd(#[from] rbd::RbdError),
    /// An error of the contact geometry.
    #[error(transparent)]
    Constraint(#[from] constraints::ConstraintError),
    /// An error of the projector layer (e.g. a singular extended Jacobian J̄).
    #[error(transparent)]
    Nullspace(#[from] nullspace::NullspaceError),
}

/// Shorthand for `Result<T, ControlError>`.
pub type Result<T> = std::result::Result<T, ControlError>;

pub(crate) fn finite(what: &'static str, v: &[f64]) -> Result<()> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(ControlError::NonFinite { what, index, value });
        }
    }
    Ok(())
}
