//! [`Check`]: one validation per quantity (speed factor, length, radius, force, time …), shared
//! by the scenario files, the command line, the library and the Python package.

use super::{ScenarioError, limits, num};

/// The range check of every quantity a user gives, one method per quantity: the same bounds
/// ([`limits`]) whether the value comes from a scenario file, the command line, the library or
/// Python. `source` names where the value came from (a file, `--speeds`, `hfic.Scenario.run`)
/// and every error names the key.
#[derive(Clone, Copy, Debug)]
pub struct Check<'a> {
    path: &'a str,
}

impl<'a> Check<'a> {
    /// Checks of values that come from `source` (a file, an option, a function).
    pub fn new(source: &'a str) -> Self {
        Self { path: source }
    }

    /// Where the values come from (the `source` of [`Check::new`]).
    pub fn source(&self) -> &'a str {
        self.path
    }

    /// An [`ScenarioError::Invalid`] for `key` with the reason `why`.
    pub fn invalid(&self, key: &str, why: String) -> Result<(), ScenarioError> {
        Err(ScenarioError::Invalid { path: self.path.into(), key: key.into(), why })
    }

    /// `x` is finite.
    pub fn finite(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() { Ok(()) } else { self.invalid(key, format!("{x} is not finite")) }
    }

    /// `x` is finite and > 0.
    pub fn positive(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            self.invalid(key, format!("{} must be positive and finite", num(x)))
        }
    }

    /// `x` is finite and at most `limit` (else [`ScenarioError::TooLarge`]; `why` names the unit).
    pub fn at_most(&self, key: &str, x: f64, limit: f64, why: &str) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x > limit {
            return Err(ScenarioError::TooLarge {
                path: self.path.into(),
                key: key.into(),
                value: x,
                limit,
                why: why.into(),
            });
        }
        Ok(())
    }

    /// `x` is finite and |x| at most `limit`.
    pub fn abs_at_most(&self, key: &str, x: f64, limit: f64, why: &str) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        self.at_most(key, x.abs(), limit, why)
    }

    /// A count of entries at most `limit`.
    pub fn count(&self, key: &str, n: usize, limit: usize) -> Result<(), ScenarioError> {
        self.at_most(key, n as f64, limit as f64, "entries")
    }

    /// A length or position \[m\]: finite, |x| at most [`limits::MAX_LENGTH`].
    pub fn length(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.abs_at_most(key, x, limits::MAX_LENGTH, "m")
    }

    /// A radius or size \[m\]: positive, finite, at most [`limits::MAX_LENGTH`].
    pub fn positive_length(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.positive(key, x)?;
        self.length(key, x)
    }

    /// The radius of a surface (cylinder, sphere) \[m\]: a [`Check::positive_length`] of at
    /// least [`limits::MIN_RADIUS`].
    pub fn radius(&self, key: &str, r: f64) -> Result<(), ScenarioError> {
        self.positive_length(key, r)?;
        if r < limits::MIN_RADIUS {
            return self.invalid(
                key,
                format!("{} m is below the smallest radius {} m", num(r), num(limits::MIN_RADIUS)),
            );
        }
        Ok(())
    }

    /// An angle \[rad\]: finite, |x| at most [`limits::MAX_ANGLE`].
    pub fn angle(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.abs_at_most(key, x, limits::MAX_ANGLE, "rad")
    }

    /// A force \[N\]: finite, |x| at most [`limits::MAX_FORCE`].
    pub fn force(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.abs_at_most(key, x, limits::MAX_FORCE, "N")
    }

    /// A time or duration: finite, ≥ 0, at most [`limits::MAX_DURATION`].
    pub fn time(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x < 0.0 {
            return self.invalid(key, format!("{} s must not be negative", num(x)));
        }
        self.at_most(key, x, limits::MAX_DURATION, "s")
    }

    /// A path-speed factor of a sweep or a map: positive, finite, at most
    /// [`limits::MAX_SPEED_FACTOR`].
    pub fn speed_factor(&self, key: &str, f: f64) -> Result<(), ScenarioError> {
        if !(f.is_finite() && f > 0.0) {
            return self.invalid(key, format!("speed factor {} must be positive and finite", num(f)));
        }
        self.at_most(key, f, limits::MAX_SPEED_FACTOR, "times the scenario's path speed")
    }

    /// A plant configuration (`[plant]` or a map's), its errors under `key`.
    pub fn plant(&self, key: &str, p: &lwr_sim::PlantConfig) -> Result<(), ScenarioError> {
        match p.validate() {
            Ok(()) => Ok(()),
            Err(e) => {
                let key = e.key().map_or_else(|| key.to_string(), |k| format!("{key}.{k}"));
                let why = match e {
                    lwr_sim::SimError::Config { message, .. } => message,
                    e => e.to_string(),
                };
                self.invalid(&key, why)
            }
        }
    }
}
