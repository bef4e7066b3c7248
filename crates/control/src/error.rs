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
    /// The configuration is singular for the law's task: a matrix the law inverts lost rank.
    /// Produced at the law boundary ([`ControlError::at_state`]) from the projector layer's
    /// pivots, with the physical cause, the time and the configuration.
    #[error("singular {what} at t = {t} s, q = {q} [rad]: {cause}")]
    SingularConfiguration {
        /// The matrix in the task's terms ("contact", "task", "extended Jacobian J̄").
        what: &'static str,
        /// What it means physically.
        cause: &'static str,
        /// Time of the tick \[s\].
        t: f64,
        /// The joint positions, three decimals.
        q: String,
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

impl ControlError {
    /// This error in the user's terms at the tick (t, q): a singular matrix of the projector
    /// layer (a Cholesky pivot, a small singular value) becomes
    /// [`ControlError::SingularConfiguration`] naming the physical cause; other errors pass.
    pub fn at_state(self, t: f64, q: &[f64]) -> Self {
        use nullspace::NullspaceError as N;
        let which = match &self {
            ControlError::Nullspace(N::NotPositiveDefinite { which, .. } | N::Singular { which, .. }) => {
                *which
            }
            ControlError::InvalidParameter { what: "free-direction inertia", .. } => "J_x M^-1 J_x^T",
            _ => return self,
        };
        let (what, cause) = match which {
            "J_phi M^-1 J_phi^T" => (
                "contact",
                "the tool cannot move along the surface normal (J_Φ M⁻¹ J_Φᵀ ≈ 0, e.g. the stretched arm)",
            ),
            "J_bar" => (
                "extended Jacobian J̄",
                "the task and null-space coordinates are not independent here (a kinematic singularity, \
                 or null-space joints that do not move in the self-motion)",
            ),
            "J_x M^-1 J_x^T" => {
                ("free task", "the tool cannot move in every free direction (a kinematic singularity)")
            }
            _ => {
                ("task", "the tool cannot move in every contact and free direction (a kinematic singularity)")
            }
        };
        let items: Vec<String> = q.iter().map(|x| format!("{x:.3}")).collect();
        ControlError::SingularConfiguration { what, cause, t, q: format!("[{}]", items.join(", ")) }
    }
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
