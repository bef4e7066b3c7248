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
    #[error("{what}[{index}] is not finite ({value})", value = num(*value))]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The simulation blew up: a state entry became non-finite.
    #[error(
        "simulation blew up at t = {} s: {} (the plant diverged: check the rates, gains and force \
         and path magnitudes)",
        num(*t), blew_up_detail(what, joint_name, *value)
    )]
    BlewUp {
        /// Simulation time \[s\].
        t: f64,
        /// Joint index.
        joint: usize,
        /// The joint's name in the model.
        joint_name: String,
        /// Which state ("q", "qd", "theta", "theta_dot", or an rbd argument name).
        what: &'static str,
        /// The value found.
        value: f64,
    },
    /// The rigid contact is singular: the tool cannot move along the surface normal
    /// (J_Φ M⁻¹ J_Φᵀ ≈ 0, e.g. the stretched arm pressing along its own axis), so the contact
    /// force λ = −Λ_Φ(…) with Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹ is undefined.
    #[error(
        "singular rigid contact at t = {} s: the tool cannot move along the surface normal \
         (J_Φ M⁻¹ J_Φᵀ = {} 1/kg, below {:e}) at q = {}; move q0 or the surface away from this \
         configuration (e.g. the stretched arm)",
        num(*t), num(*mobility), SINGULAR_MOBILITY, list(q)
    )]
    SingularContact {
        /// Simulation time \[s\].
        t: f64,
        /// J_Φ M⁻¹ J_Φᵀ \[1/kg\].
        mobility: f64,
        /// The configuration q \[rad\].
        q: Vec<f64>,
    },
    /// A run longer than the documented bounds ([`MAX_RUN_STEPS`], [`MAX_LOG_VALUES`]).
    #[error("{what} = {} exceeds the limit {} ({why})", num(*value), num(*limit))]
    TooLarge {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
        /// Which key to change.
        why: String,
    },
    /// The controller returned a non-finite torque.
    #[error("controller '{controller}' returned a non-finite torque at t = {t} s: tau[{joint}] = {value}", value = num(*value))]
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
    #[error(
        "initial configuration penetrates the surface: Φ(q0) = {} m (tolerance {} m)",
        num(*phi), num(*tolerance)
    )]
    InitialPenetration {
        /// Φ(q0) \[m\].
        phi: f64,
        /// The contact tolerance \[m\].
        tolerance: f64,
    },
    /// The initial configuration is deeper inside the surface than the compliant pad's range
    /// ([`CompliantContact::depth`](crate::config::CompliantContact::depth)).
    #[error(
        "initial configuration is {} m inside the surface (Φ(q0) = {} m), beyond the pad's range \
         contact.depth = {} m: start the tool on or above the surface",
        num(-*phi), num(*phi), num(*depth)
    )]
    PadPenetration {
        /// Φ(q0) \[m\].
        phi: f64,
        /// The pad's range \[m\].
        depth: f64,
    },
    /// The run duration is not a positive finite number.
    #[error("duration {} s must be positive and finite", num(*duration))]
    BadDuration {
        /// The duration given.
        duration: f64,
    },
    /// A tick was requested before [`crate::Simulator::start`].
    #[error("simulator not started: call start() (or run()) first")]
    NotStarted,
    /// A stepping call out of the tick's order `sense` → `apply` → (`record`) → `integrate`.
    #[error(
        "{call}() called out of order: the tick expects {expected}() next (a tick is sense → apply → record (optional) → integrate)"
    )]
    OutOfOrder {
        /// The call made.
        call: &'static str,
        /// The call the tick expects next.
        expected: &'static str,
    },
    /// The caller stopped the run (the `should_stop` of
    /// [`crate::Simulator::run_from_partial_until`] answered true).
    #[error("run interrupted at t = {} s", num(*t))]
    Interrupted {
        /// Simulation time \[s\].
        t: f64,
    },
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
    /// A file could not be written (the message names it and the cause).
    #[error(transparent)]
    Write(#[from] hfic_io::WriteError),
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

/// Below this J_Φ M⁻¹ J_Φᵀ \[1/kg\] (an effective mass along the normal above 10⁹ kg) the rigid
/// contact is reported as [`SimError::SingularContact`].
pub const SINGULAR_MOBILITY: f64 = 1e-9;

/// How often (in control ticks) [`crate::Simulator::run_from_partial_until`] asks whether to
/// stop.
pub const STOP_CHECK_TICKS: usize = 64;

/// Most integrator steps in one run (duration × integrator rate): 5·10⁷, minutes of wall time.
pub const MAX_RUN_STEPS: f64 = 5e7;

/// Most joint values in one log (control ticks × joints): 10⁷, ≈ 0.7 GB of log for 7 joints.
pub const MAX_LOG_VALUES: f64 = 1e7;

/// A number for a message: plain when of ordinary magnitude, else in scientific notation (so
/// that 1e300 is not printed with 300 digits).
pub fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// What blew up: a state entry that became non-finite, or (a dynamics term overflowed from a
/// finite state) the largest state entry, named as such rather than as the culprit.
fn blew_up_detail(what: &str, joint: &str, value: f64) -> String {
    if value.is_finite() {
        format!(
            "a dynamics term overflowed; the largest state entry was the {} of joint '{joint}', {}",
            quantity(what),
            num(value)
        )
    } else {
        format!("the {} of joint '{joint}' became {}", quantity(what), num(value))
    }
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.3}")).collect();
    format!("[{}]", items.join(", "))
}

fn quantity(what: &str) -> &str {
    match what {
        "q" => "position",
        "qd" => "velocity",
        "theta" => "motor position",
        "theta_dot" => "motor velocity",
        "tau" => "torque",
        other => other,
    }
}

impl SimError {
    /// The error with its simulation time set, for errors raised below the time-keeping layer
    /// (a singular contact found inside a step).
    pub(crate) fn at_time(mut self, time: f64) -> Self {
        if let SimError::SingularContact { t, .. } = &mut self
            && t.is_nan()
        {
            *t = time;
        }
        self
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
