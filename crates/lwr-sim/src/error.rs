//! The crate's error type: a bad configuration names its key, a blown-up simulation names the
//! time and the joint, and errors of the layers below are wrapped.

/// Errors of set-up and of a simulation run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A configuration value out of range or inconsistent; `key` is its path in
    /// [`crate::PlantConfig`] (e.g. `contact.stiffness`).
    #[error("invalid configuration `{key}`: {message}")]
    Config {
        /// Path of the key.
        key: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// A vector argument of the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A non-finite input given by the caller (initial state, disturbance).
    #[error("{what}[{index}] is not finite ({value})")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The simulation blew up: a state entry became non-finite.
    #[error("simulation blew up at t = {t} s: {what}[{joint}] = {value}")]
    BlewUp {
        /// Simulation time \[s\].
        t: f64,
        /// Joint index.
        joint: usize,
        /// Which state ("q", "qd", "theta", "theta_dot", or an rbd argument name).
        what: &'static str,
        /// The value found.
        value: f64,
    },
    /// The controller returned a non-finite torque.
    #[error("controller '{controller}' returned a non-finite torque at t = {t} s: tau[{joint}] = {value}")]
    NonFiniteCommand {
        /// The controller's name.
        controller: String,
        /// Simulation time \[s\].
        t: f64,
        /// Joint index.
        joint: usize,
        /// The value.
        value: f64,
    },
    /// The controller failed.
    #[error("controller failed at t = {t} s: {source}")]
    Control {
        /// Simulation time \[s\].
        t: f64,
        /// The controller's error.
        #[source]
        source: control::ControlError,
    },
    /// The initial configuration penetrates the rigid surface.
    #[error("initial configuration penetrates the surface: Φ(q0) = {phi} m (tolerance {tolerance} m)")]
    InitialPenetration {
        /// Φ(q0) \[m\].
        phi: f64,
        /// The contact tolerance \[m\].
        tolerance: f64,
    },
    /// The run duration is not a positive finite number.
    #[error("duration {duration} s must be positive and finite")]
    BadDuration {
        /// The duration given.
        duration: f64,
    },
    /// A tick was requested before [`crate::Simulator::start`].
    #[error("simulator not started: call start() (or run()) first")]
    NotStarted,
    /// An error of the rigid-body layer.
    #[error(transparent)]
    Rbd(#[from] rbd::RbdError),
    /// An error of the contact geometry.
    #[error(transparent)]
    Constraint(#[from] constraints::ConstraintError),
    /// A CSV write error.
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// An I/O error (CSV file).
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl SimError {
    /// A [`SimError::Config`] for `key`.
    pub fn config(key: &str, message: String) -> Self {
        SimError::Config { key: key.to_string(), message }
    }

    /// The configuration key this error names, if it is a configuration error.
    pub fn key(&self) -> Option<&str> {
        match self {
            SimError::Config { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// Shorthand for `Result<T, SimError>`.
pub type Result<T> = std::result::Result<T, SimError>;

/// The first non-finite entry of `v`, as a [`SimError::NonFiniteInput`].
pub(crate) fn finite_input(what: &'static str, v: &nalgebra::DVector<f64>) -> Result<()> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(SimError::NonFiniteInput { what, index, value }),
        None => Ok(()),
    }
}
