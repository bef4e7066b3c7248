//! Scenarios: one TOML file describes a case of the reproduction — robot model, start
//! configuration, surface and its placement, reference path and force profile, the laws to
//! compare with their gains, and the plant (`lwr_sim::PlantConfig`). `scenarios/*.toml` holds
//! the paper's cases; `scenarios/README.md` documents every key with a commented example.
//!
//! Unknown keys, missing fields and out-of-range values are errors that name the key.
//!
//! One file per concept: `schema.rs` the types of the file format, `validate.rs` the checks of
//! their values (and [`limits`] their bounds), `build.rs` the models, surface and controllers
//! a case makes, `edit.rs` the changes of a loaded case (dotted keys, map points), `studies.rs` the cases
//! a study derives (ablations, configurations, tuning).

use std::path::{Path, PathBuf};

mod build;
mod check;
mod edit;
pub mod limits;
mod schema;
mod studies;
mod validate;

pub use build::{Built, scale_speed};
pub use check::Check;
pub use schema::{
    AblationSpec, ConfigurationsSpec, ControllerArmature, Eq19Term, GainPreset, GainsSpec, LawKind, LawSpec,
    LinkError, LockedJoint, MapParameter, MapSpec, MetricsSpec, ModelSpec, Placement, REFLECTED_MOTOR,
    ReferenceSpec, RobotKind, RobotSpec, Scenario, SurfaceSpec, SweepSpec, TauJContent, TuningSpec,
};

/// Errors of loading or building a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read: not a regular file, beyond [`hfic_io::Input::Scenario`]'s
    /// size limit, not UTF-8, or an I/O error (the message names the file).
    #[error(transparent)]
    Read(#[from] hfic_io::ReadError),
    /// TOML syntax, an unknown key, a missing field or a wrong type (the parser names the key).
    #[error("{path}: {message}")]
    Parse {
        /// File.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A value out of range.
    #[error("{path}: key `{key}`: {why}")]
    Invalid {
        /// File.
        path: String,
        /// The key.
        key: String,
        /// What is wrong.
        why: String,
    },
    /// A quantity that sizes memory or run time beyond its documented bound (see
    /// [`limits`]), or a physical value beyond its documented range.
    #[error("{path}: key `{key}`: {} exceeds the limit {} ({why})", num(*value), num(*limit))]
    TooLarge {
        /// File.
        path: String,
        /// The key.
        key: String,
        /// The value given (for lists: their length).
        value: f64,
        /// The bound.
        limit: f64,
        /// What the bound protects, or what to change.
        why: String,
    },
    /// The URDF file named by `model.urdf` could not be read or parsed.
    #[error("{path}: model.urdf = {urdf}: {source}")]
    Urdf {
        /// The scenario file.
        path: String,
        /// The URDF file, resolved against the scenario's folder.
        urdf: String,
        /// Cause (boxed: it keeps `ScenarioError` small).
        #[source]
        source: Box<rbd::RbdError>,
    },
    /// The robot model failed to accept the set-up (locked joints, frames, armature).
    #[error("{path}: model: {source}")]
    Model {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: rbd::RbdError,
    },
    /// The surface or a controller could not be built.
    #[error("{path}: {what}: {message}")]
    Build {
        /// File.
        path: String,
        /// What was being built.
        what: String,
        /// Cause.
        message: String,
    },
}

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = hfic_io::read_text(path, hfic_io::Input::Scenario)?;
        Self::parse(&text, path)
    }

    /// Parse and validate TOML text as if read from the file `path` (which need not exist):
    /// messages name it, and relative paths in the scenario resolve against its folder.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut s = Self::from_toml(text, &path.display().to_string())?;
        s.source = path.to_path_buf();
        Ok(s)
    }

    /// Parse and validate TOML text (`origin` names it in messages); relative paths in it
    /// resolve against the working directory (see [`Scenario::parse`] for a file's folder).
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = toml::from_str(text).map_err(|e| toml_error(text, origin, &e))?;
        s.validate(origin)?;
        Ok(s)
    }

    fn path(&self) -> String {
        self.source.display().to_string()
    }

    /// Resolve a path written in the scenario: relative to the folder of the scenario file
    /// ([`Scenario::source`]); for a scenario parsed from text ([`Scenario::from_toml`], no
    /// file) relative to the working directory. Absolute paths are taken as they are.
    pub fn resolve(&self, p: &str) -> PathBuf {
        let pb = PathBuf::from(p);
        if pb.is_absolute() {
            return pb;
        }
        match self.source.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir.join(pb),
            _ => pb,
        }
    }
}

/// A TOML error on one line: `file: line L, column C: message` (the parser's own message is
/// several lines with an excerpt of the text, which may be a whole deeply nested line).
fn toml_error(text: &str, origin: &str, e: &toml::de::Error) -> ScenarioError {
    let mut message = one_line(e.message(), 200);
    if let Some(span) = e.span() {
        let before = &text.as_bytes()[..span.start.min(text.len())];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let column = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
        message = format!("line {line}, column {column}: {message}");
    }
    ScenarioError::Parse { path: origin.into(), message }
}

/// `text` on one line (line breaks as `; `), cut to `max` characters with `…`.
pub(crate) fn one_line(text: &str, max: usize) -> String {
    let joined = text.split('\n').map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ");
    if joined.chars().count() <= max {
        return joined;
    }
    let cut: String = joined.chars().take(max).collect();
    format!("{cut}…")
}

/// A number for a message: plain at ordinary magnitudes, scientific otherwise (1e300 is not
/// printed with 300 digits).
pub fn num(v: f64) -> String {
    lwr_sim::error::num(v)
}
