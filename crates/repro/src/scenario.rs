//! Scenarios: one TOML file describes a case of the reproduction — robot model, start
//! configuration, surface and its placement, reference path and force profile, the laws to
//! compare with their gains, and the plant (`lwr_sim::PlantConfig`). `scenarios/*.toml` holds
//! the paper's cases; `scenarios/README.md` documents every key with a commented example.
//!
//! Unknown keys, missing fields and out-of-range values are errors that name the key.

use std::path::{Path, PathBuf};

use constraints::mesh::file::{DEFAULT_WELD_TOLERANCE, MeshFileOptions};
use constraints::{AnySurface, Cylinder, Mesh, Plane, Sphere, Surface};
use control::reference::{ForceProfile, SurfaceTrajectory};
use control::{
    Activated, ActivationConfig, ContactTask, Controller, ConventionalController, ForceGains,
    HybridController, HybridOptions, ImpedanceController, ImpedanceGains,
};
use nalgebra::{DVector, Matrix3, Vector2};
use rbd::{LoadOptions, Model, Se3};
use serde::{Deserialize, Serialize};

/// Errors of loading or building a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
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
    /// The robot model failed to load or to accept the set-up.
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

/// A joint locked at a value (`Model::reduced`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LockedJoint {
    /// Joint name.
    pub name: String,
    /// Position \[rad or m\].
    pub value: f64,
}

/// The robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// URDF path, relative to the scenario file's folder (or absolute).
    pub urdf: String,
    /// Frame of the tool point.
    pub tool_frame: String,
    /// Offset of the contact point from `tool_frame`, in its axes \[m\] (a user frame is added).
    #[serde(default)]
    pub tool_offset: [f64; 3],
    /// Joints locked (e.g. gripper fingers).
    #[serde(default)]
    pub locked: Vec<LockedJoint>,
    /// Null-space joints of the subordinate task (p = n − 6 names; footnote 5).
    pub null_joints: Vec<String>,
    /// Load `<mimic>` joints as independent joints (as Pinocchio does).
    #[serde(default)]
    pub mimic_as_independent: bool,
    /// Scale of every inertia in the controller's model (1 = exact; 1.1 = +10 % mass error).
    #[serde(default = "one")]
    pub controller_inertia_scale: f64,
    /// Joint armature of the controller's model only (`rbd::Model::with_armature`: M + diag(a)
    /// in every law's M, C stays the link model's); none when absent. `"reflected_motor"` is the
    /// flexible-joint plant's motor inertia as the torque loop leaves it at the link,
    /// a_i = B_i / (1 + K_T,i) (the "reduced motor inertia" of the DLR flexible-joint
    /// controllers, paper refs. \[25\], \[26\]; B_i without the torque loop), from `[plant]`
    /// `joints.b` and `torque_loop.k_t` when the case is built, so a map over
    /// `torque_loop_gain` re-evaluates it at every K_T; it needs flexible joints. A list gives
    /// a_i per joint \[kg·m²\] (≥ 0, in the model's joint order).
    #[serde(default)]
    pub controller_armature: Option<ControllerArmature>,
}

fn one() -> f64 {
    1.0
}

/// The joint armature of the controller's model ([`ModelSpec::controller_armature`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ControllerArmature {
    /// A named source; only `"reflected_motor"`: a_i = B_i / (1 + K_T,i) of the plant.
    Named(String),
    /// One value per joint \[kg·m²\].
    Each(Vec<f64>),
}

/// The one name [`ControllerArmature::Named`] accepts.
pub const REFLECTED_MOTOR: &str = "reflected_motor";

/// Where a surface is placed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Relative to the tool at the start configuration: the surface passes through the tool
    /// point with its outward normal against the tool z axis and its first coordinate along the
    /// tool x axis, so that the tool starts on the surface at (u, v) = (0, 0) with zero
    /// orientation error; `origin`/`rpy` then move it in that frame (x = tool x, z = normal).
    #[default]
    ToolStart,
    /// `origin`/`rpy` are the surface frame's world placement (plane: normal = local z;
    /// cylinder and sphere: centre, cylinder axis = local y; mesh: the file's frame).
    World,
}

/// The surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SurfaceSpec {
    /// An infinite plane.
    Plane {
        /// Placement mode.
        #[serde(default)]
        placement: Placement,
        /// Translation \[m\].
        #[serde(default)]
        origin: [f64; 3],
        /// Roll-pitch-yaw \[rad\].
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A cylinder (axis local +Y); with `tool_start` the tool starts on its top line, the axis
    /// along the tool's −y axis, so that β grows along the tool's x axis.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Half length along the axis \[m\].
        half_height: f64,
        /// Placement mode.
        #[serde(default)]
        placement: Placement,
        /// Translation \[m\].
        #[serde(default)]
        origin: [f64; 3],
        /// Roll-pitch-yaw \[rad\].
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A sphere (polar axis local +Z); with `tool_start` the tool starts on its equator with
    /// the azimuth (the first coordinate) along the tool x axis.
    Sphere {
        /// Radius \[m\].
        radius: f64,
        /// Placement mode.
        #[serde(default)]
        placement: Placement,
        /// Translation \[m\].
        #[serde(default)]
        origin: [f64; 3],
        /// Roll-pitch-yaw \[rad\].
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A triangle mesh read from an OBJ or STL file ([`constraints::Mesh::from_file`]), with
    /// its smooth normals and curvature estimate; coordinates (u, v) = the file frame's local
    /// (x, y). With `tool_start` the tool starts on the part's point above the file frame's
    /// origin (the first hit of a ray down local −z through local (0, 0)), the part's normal
    /// there against the tool z axis and its u direction (local +X projected on the tangent
    /// plane) along the tool x axis; `origin`/`rpy` then move the part in that frame.
    Mesh {
        /// OBJ or STL file, relative to the scenario file's folder (or absolute).
        file: String,
        /// Factor from the file's length unit to metres (1e-3 for a file in mm).
        #[serde(default = "one")]
        scale: f64,
        /// Vertices closer than this are welded into one \[m, after scaling\].
        #[serde(default = "default_weld_tolerance")]
        weld_tolerance: f64,
        /// Placement mode.
        #[serde(default)]
        placement: Placement,
        /// Translation \[m\].
        #[serde(default)]
        origin: [f64; 3],
        /// Roll-pitch-yaw \[rad\].
        #[serde(default)]
        rpy: [f64; 3],
    },
}

fn default_weld_tolerance() -> f64 {
    DEFAULT_WELD_TOLERANCE
}

/// Gains: a Table I preset or explicit values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GainsSpec {
    /// `"paper_simulation"` or `"paper_experiments"`.
    Preset(String),
    /// Explicit values.
    Explicit(ImpedanceGains),
}

impl Default for GainsSpec {
    fn default() -> Self {
        GainsSpec::Preset("paper_experiments".into())
    }
}

/// Which law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// The proposed law (eq. 14–19).
    Hybrid,
    /// The proposed law with q̇ = 0 in the last term of eq. 19.
    HybridAblated,
    /// The conventional law (eq. 5–6).
    Conventional,
    /// Cartesian impedance only (eq. 3–4), set point `impedance_offset` along the normal.
    Impedance,
}

/// One law to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSpec {
    /// Label in plots and tables.
    pub name: String,
    /// Which law.
    pub kind: LawKind,
    /// Impedance gains.
    #[serde(default)]
    pub gains: GainsSpec,
    /// Force feedback (eq. 6 for the conventional law, eq. 20 for the proposed one).
    #[serde(default)]
    pub force_feedback: ForceGains,
    /// Blend in from free-space impedance when contact is detected.
    #[serde(default)]
    pub activation: Option<ActivationConfig>,
    /// Impedance set point along the outward normal \[m\] (impedance law and approach phase).
    #[serde(default)]
    pub impedance_offset: f64,
}

/// The desired motion and force.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Tangential path and timing in surface coordinates \[m\] (see `control::reference`).
    pub trajectory: SurfaceTrajectory,
    /// Desired contact force F_des(t).
    pub force: ForceProfile,
    /// Desired tool yaw about the normal \[rad\].
    #[serde(default)]
    pub yaw: f64,
}

/// How the metrics are taken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    /// Start of the intended contact phase evaluated by the metrics \[s\].
    #[serde(default)]
    pub from: f64,
}

impl Default for MetricsSpec {
    fn default() -> Self {
        Self { from: 0.0 }
    }
}

/// Speed factors of a sweep.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Path-speed factors (1 = the scenario's speed).
    #[serde(default)]
    pub speeds: Vec<f64>,
}

/// What a robustness map varies (beyond the paper: where each law holds contact).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapParameter {
    /// The torque-loop gain K_T of every joint \[-\] (flexible joints).
    TorqueLoopGain,
    /// The controller model's inertia scale \[-\] (1 = exact; 0.9, 1.1 = ±10 % mass error).
    ControllerMass,
    /// The compliant pad's stiffness \[N/m\] (compliant contact).
    PadStiffness,
    /// The force-feedback gains (k_P, k_I) of every law that has them, times the value \[-\]
    /// (0 = no force feedback): a ray through the (k_P, k_I) plane along the scenario's ratio.
    ForceFeedbackScale,
    /// The delay of the force measurement fed to the controller \[s\] (`plant.measurement_delay`).
    MeasurementDelay,
    /// The proportional force-feedback gain k_P \[-\] of every law that has force feedback.
    ForceFeedbackKp,
    /// The integral force-feedback gain k_I \[1/s\] of every law that has force feedback.
    ForceFeedbackKi,
}

impl MapParameter {
    /// Axis label with unit.
    pub fn label(self) -> &'static str {
        match self {
            MapParameter::TorqueLoopGain => "torque-loop gain K_T [-]",
            MapParameter::ControllerMass => "controller model mass × [-]",
            MapParameter::PadStiffness => "pad stiffness [N/m]",
            MapParameter::ForceFeedbackScale => "force-feedback gains × [-]",
            MapParameter::MeasurementDelay => "force-measurement delay [s]",
            MapParameter::ForceFeedbackKp => "force-feedback gain k_P [-]",
            MapParameter::ForceFeedbackKi => "force-feedback gain k_I [1/s]",
        }
    }
    /// Whether the values span decades (log axis).
    pub fn logarithmic(self) -> bool {
        matches!(self, MapParameter::TorqueLoopGain | MapParameter::PadStiffness)
    }
}

/// A robustness map: every value of `parameter` × every path-speed factor of `speeds`, for the
/// laws named in `laws` (all when empty).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// What is varied.
    pub parameter: MapParameter,
    /// Its values.
    pub values: Vec<f64>,
    /// Path-speed factors.
    pub speeds: Vec<f64>,
    /// Laws to run (names of `[[laws]]`); all when empty.
    #[serde(default)]
    pub laws: Vec<String>,
    /// The plant of this map's runs, replacing the scenario's `[plant]` (e.g. a torque-loop
    /// option); the scenario's when absent.
    #[serde(default)]
    pub plant: Option<lwr_sim::PlantConfig>,
    /// The robot of this map's runs, replacing the scenario's `[model]` (e.g. a controller
    /// model with `controller_armature`); the scenario's when absent. Built at every map
    /// point, so a `"reflected_motor"` armature follows a map's K_T.
    #[serde(default)]
    pub model: Option<ModelSpec>,
    /// A label that tells this map from another over the same parameter (titles, file names).
    #[serde(default)]
    pub label: String,
}

/// A complete case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (file names, figures).
    pub name: String,
    /// What the case reproduces.
    #[serde(default)]
    pub description: String,
    /// Simulated time \[s\].
    pub duration: f64,
    /// The robot.
    pub model: ModelSpec,
    /// Start configuration q₀ \[rad\] (q̇₀ = 0), in the (reduced) model's joint order.
    pub q0: Vec<f64>,
    /// The surface.
    pub surface: SurfaceSpec,
    /// Desired motion and force.
    pub reference: ReferenceSpec,
    /// Laws to compare.
    pub laws: Vec<LawSpec>,
    /// The simulated plant.
    #[serde(default)]
    pub plant: lwr_sim::PlantConfig,
    /// Metrics.
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// Speed sweep (`hfic reproduce`, `hfic run --sweep`, `hfic sweep speed`): path-speed factors to run.
    #[serde(default)]
    pub sweep: SweepSpec,
    /// Robustness maps (`hfic reproduce`, `hfic run --sweep`).
    #[serde(default)]
    pub maps: Vec<MapSpec>,
    /// Where the file was read from (set by [`Scenario::load`]).
    #[serde(skip)]
    pub source: PathBuf,
}

/// Everything built from a scenario for one run.
#[derive(Debug)]
pub struct Built {
    /// The plant's model (exact).
    pub plant_model: Model,
    /// The controller's model (possibly with scaled inertias and a joint armature).
    pub controller_model: Model,
    /// Tool frame name in both models.
    pub tool: String,
    /// q₀.
    pub q0: DVector<f64>,
    /// World placement of the surface frame.
    pub surface_pose: Se3,
    /// The mesh of a `kind = "mesh"` surface, read once and placed at `surface_pose`
    /// ([`Scenario::make_surface`] gives copies of it).
    pub surface_mesh: Option<Mesh>,
}

impl Scenario {
    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let p = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|source| ScenarioError::Io { path: p.clone(), source })?;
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
        let s: Scenario = toml::from_str(text)
            .map_err(|e| ScenarioError::Parse { path: origin.into(), message: e.to_string() })?;
        s.validate(origin)?;
        Ok(s)
    }

    fn validate(&self, path: &str) -> Result<(), ScenarioError> {
        let bad =
            |key: &str, why: String| Err(ScenarioError::Invalid { path: path.into(), key: key.into(), why });
        let v = Check { path };
        // quantities that size memory and time
        v.positive("duration", self.duration)?;
        v.at_most("duration", self.duration, limits::MAX_DURATION, "s of simulated time per run")?;
        v.count("laws", self.laws.len(), limits::MAX_LAWS)?;
        v.count("sweep.speeds", self.sweep.speeds.len(), limits::MAX_SWEEP_POINTS)?;
        for (i, &f) in self.sweep.speeds.iter().enumerate() {
            let key = format!("sweep.speeds[{i}]");
            if !(f.is_finite() && f > 0.0) {
                return bad(&key, format!("speed factor {} must be positive and finite", num(f)));
            }
            v.at_most(&key, f, limits::MAX_SPEED_FACTOR, "times the scenario's path speed")?;
        }
        if let Err(e) = self.plant.validate() {
            let key = e.key().map_or_else(|| "plant".to_string(), |k| format!("plant.{k}"));
            let why = match e {
                lwr_sim::SimError::Config { message, .. } => message,
                e => e.to_string(),
            };
            return bad(&key, why);
        }
        // the run's ticks, steps and log size (joints counted from q0; the model checks its length)
        if let Err(e) = lwr_sim::run_ticks(&self.plant, self.q0.len(), self.duration) {
            return match e {
                lwr_sim::SimError::TooLarge { what, value, limit, why } => Err(ScenarioError::TooLarge {
                    path: path.into(),
                    key: "duration".into(),
                    value,
                    limit,
                    why: format!("{what}: {why}"),
                }),
                lwr_sim::SimError::Config { message, .. } => bad("duration", message),
                e => bad("duration", e.to_string()),
            };
        }
        if self.laws.is_empty() {
            return bad("laws", "at least one law".into());
        }
        // the controller armature on this case's plant (before the maps, which vary it)
        self.controller_armature(self.q0.len(), path)?;
        for (m, map) in self.maps.iter().enumerate() {
            v.count(&format!("maps[{m}].values"), map.values.len(), limits::MAX_SWEEP_POINTS)?;
            v.count(&format!("maps[{m}].speeds"), map.speeds.len(), limits::MAX_SWEEP_POINTS)?;
            if map.values.is_empty() || map.speeds.is_empty() {
                return bad(&format!("maps[{m}]"), "needs at least one value and one speed".into());
            }
            for (i, &f) in map.speeds.iter().enumerate() {
                let key = format!("maps[{m}].speeds[{i}]");
                if !(f.is_finite() && f > 0.0) {
                    return bad(&key, format!("speed factor {} must be positive and finite", num(f)));
                }
                v.at_most(&key, f, limits::MAX_SPEED_FACTOR, "times the scenario's path speed")?;
            }
            for l in &map.laws {
                if !self.laws.iter().any(|x| &x.name == l) {
                    let names: Vec<&str> = self.laws.iter().map(|x| x.name.as_str()).collect();
                    return bad(
                        &format!("maps[{m}].laws"),
                        format!("no law named `{l}` (laws: {})", names.join(", ")),
                    );
                }
            }
            let mut base = self.clone();
            if let Some(p) = &map.plant {
                if let Err(e) = p.validate() {
                    let key = e
                        .key()
                        .map_or_else(|| format!("maps[{m}].plant"), |k| format!("maps[{m}].plant.{k}"));
                    let why = match e {
                        lwr_sim::SimError::Config { message, .. } => message,
                        e => e.to_string(),
                    };
                    return bad(&key, why);
                }
                base.plant = p.clone();
            }
            if let Some(mm) = &map.model {
                base.model = mm.clone();
                // the whole case with this robot (and plant), its errors under maps[m]
                let mut one = base.clone();
                one.maps.clear();
                one.validate(path).map_err(|e| match e {
                    ScenarioError::Invalid { path, key, why } => {
                        ScenarioError::Invalid { path, key: format!("maps[{m}].{key}"), why }
                    }
                    ScenarioError::TooLarge { path, key, value, limit, why } => {
                        ScenarioError::TooLarge { path, key: format!("maps[{m}].{key}"), value, limit, why }
                    }
                    e => e,
                })?;
            }
            if !map.laws.is_empty() {
                base.laws.retain(|l| map.laws.contains(&l.name));
            }
            for &x in &map.values {
                let point = base.with_parameter(map.parameter, x).map_err(|e| match e {
                    ScenarioError::Invalid { why, .. } => {
                        ScenarioError::Invalid { path: path.into(), key: format!("maps[{m}].values"), why }
                    }
                    e => e,
                })?;
                // the controller armature at this point (e.g. B / (1 + K_T) at the map's K_T)
                point.controller_armature(self.q0.len(), path).map_err(|e| match e {
                    ScenarioError::Invalid { key, why, .. } => ScenarioError::Invalid {
                        path: path.into(),
                        key: format!("maps[{m}].{key}"),
                        why: format!("{why} (at value {})", num(x)),
                    },
                    e => e,
                })?;
            }
        }
        // the whole scenario: every law at 1×, at every sweep speed and every map point
        let map_runs: usize = self
            .maps
            .iter()
            .map(|m| {
                m.values.len()
                    * m.speeds.len()
                    * if m.laws.is_empty() { self.laws.len() } else { m.laws.len() }
            })
            .sum();
        let runs = (self.laws.len() * (1 + self.sweep.speeds.len()) + map_runs) as f64;
        let total = runs * self.duration * f64::from(self.plant.integrator_hz());
        if total > limits::MAX_TOTAL_STEPS {
            return Err(ScenarioError::TooLarge {
                path: path.into(),
                key: "duration".into(),
                value: total,
                limit: limits::MAX_TOTAL_STEPS,
                why: format!(
                    "integrator steps of the whole scenario ({runs} runs: laws × (1 + sweep.speeds) + maps); \
                     shorten the duration, the sweep or the maps"
                ),
            });
        }
        let scale = self.model.controller_inertia_scale;
        if !(scale.is_finite() && scale > 0.0) {
            return bad("model.controller_inertia_scale", format!("{} must be positive", num(scale)));
        }
        v.at_most(
            "model.controller_inertia_scale",
            scale,
            limits::MAX_INERTIA_SCALE,
            "a model error factor",
        )?;
        if let Some(i) = self.q0.iter().position(|v| !v.is_finite()) {
            return bad(&format!("q0[{i}]"), "not finite".into());
        }
        for (i, &q) in self.q0.iter().enumerate() {
            v.abs_at_most(&format!("q0[{i}]"), q, limits::MAX_ANGLE, "rad")?;
        }
        for (i, &x) in self.model.tool_offset.iter().enumerate() {
            v.length(&format!("model.tool_offset[{i}]"), x)?;
        }
        for (i, l) in self.model.locked.iter().enumerate() {
            v.abs_at_most(&format!("model.locked[{i}].value"), l.value, limits::MAX_ANGLE, "rad or m")?;
        }
        self.validate_values(&v)?;
        for (i, l) in self.laws.iter().enumerate() {
            if let GainsSpec::Preset(p) = &l.gains
                && p != "paper_simulation"
                && p != "paper_experiments"
            {
                return bad(
                    &format!("laws[{i}].gains"),
                    format!("unknown preset '{p}' (paper_simulation, paper_experiments)"),
                );
            }
            let g = self.gains(l);
            if let Err(e) = g.validate() {
                return bad(&format!("laws[{i}].gains"), e.to_string());
            }
            if let Err(e) = l.force_feedback.validate() {
                return bad(&format!("laws[{i}].force_feedback"), e.to_string());
            }
            let gk = |k: &str| format!("laws[{i}].gains.{k}");
            for (k, x) in
                [("k_trans", g.k_trans), ("k_rot", g.k_rot), ("k_null", g.k_null), ("d_null", g.d_null)]
            {
                v.at_most(&gk(k), x, limits::MAX_GAIN, "SI units")?;
            }
            v.at_most(&gk("zeta"), g.zeta, limits::MAX_DAMPING_RATIO, "damping ratio")?;
            let f = &l.force_feedback;
            let fk = |k: &str| format!("laws[{i}].force_feedback.{k}");
            for (k, x) in [("kp", f.kp), ("ki", f.ki), ("kd", f.kd)] {
                v.at_most(&fk(k), x, limits::MAX_GAIN, "SI units")?;
            }
            if f.i_limit.is_finite() {
                v.at_most(&fk("i_limit"), f.i_limit, limits::MAX_FORCE, "N")?;
            }
            v.length(&format!("laws[{i}].impedance_offset"), l.impedance_offset)?;
            if let Some(a) = &l.activation {
                let ak = |k: &str| format!("laws[{i}].activation.{k}");
                v.force(&ak("f_on"), a.f_on)?;
                v.force(&ak("f_off"), a.f_off)?;
                v.length(&ak("phi_on"), a.phi_on)?;
                v.length(&ak("phi_off"), a.phi_off)?;
                v.positive(&ak("duration"), a.duration)?;
                v.at_most(&ak("duration"), a.duration, limits::MAX_DURATION, "s")?;
            }
        }
        if let Err(e) = self.reference.force.validate() {
            return bad("reference.force", e.to_string());
        }
        Ok(())
    }

    /// Every physical value finite and within its documented range (see [`limits`]), each
    /// error naming its key.
    fn validate_values(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        use control::reference::{Path as P, TimeScaling as T};
        // surface
        let (origin, rpy) = match &self.surface {
            SurfaceSpec::Plane { origin, rpy, .. } => (origin, rpy),
            SurfaceSpec::Cylinder { radius, half_height, origin, rpy, .. } => {
                v.positive_length("surface.radius", *radius)?;
                v.positive_length("surface.half_height", *half_height)?;
                (origin, rpy)
            }
            SurfaceSpec::Sphere { radius, origin, rpy, .. } => {
                v.positive_length("surface.radius", *radius)?;
                (origin, rpy)
            }
            SurfaceSpec::Mesh { file, scale, weld_tolerance, origin, rpy, .. } => {
                if file.trim().is_empty() {
                    return v.invalid("surface.file", "an OBJ or STL file is needed".into());
                }
                v.positive("surface.scale", *scale)?;
                v.at_most("surface.scale", *scale, limits::MAX_MESH_SCALE, "from file units to m")?;
                v.finite("surface.weld_tolerance", *weld_tolerance)?;
                if *weld_tolerance < 0.0 {
                    return v.invalid(
                        "surface.weld_tolerance",
                        format!(
                            "{} m must not be negative (0 welds only equal vertices)",
                            num(*weld_tolerance)
                        ),
                    );
                }
                v.length("surface.weld_tolerance", *weld_tolerance)?;
                (origin, rpy)
            }
        };
        for i in 0..3 {
            v.length(&format!("surface.origin[{i}]"), origin[i])?;
            v.abs_at_most(&format!("surface.rpy[{i}]"), rpy[i], limits::MAX_ANGLE, "rad")?;
        }
        // reference: path, timing, force, yaw
        let r = &self.reference;
        v.abs_at_most("reference.yaw", r.yaw, limits::MAX_ANGLE, "rad")?;
        let pk = |k: &str| format!("reference.trajectory.path.{k}");
        let centre = |c: &[f64; 2], k: &str| -> Result<(), ScenarioError> {
            v.length(&pk(&format!("{k}[0]")), c[0])?;
            v.length(&pk(&format!("{k}[1]")), c[1])
        };
        match &r.trajectory.path {
            P::Circle { center, radius, phase } | P::Arc { center, radius, phase } => {
                centre(center, "center")?;
                v.positive_length(&pk("radius"), *radius)?;
                v.abs_at_most(&pk("phase"), *phase, limits::MAX_ANGLE, "rad")?;
            }
            P::Eight { center, a, b } => {
                centre(center, "center")?;
                v.length(&pk("a"), *a)?;
                v.length(&pk("b"), *b)?;
            }
            P::Lissajous { center, a, b, ratio, phase } => {
                centre(center, "center")?;
                v.length(&pk("a"), *a)?;
                v.length(&pk("b"), *b)?;
                v.abs_at_most(&pk("ratio"), *ratio, limits::MAX_RATE, "")?;
                v.abs_at_most(&pk("phase"), *phase, limits::MAX_ANGLE, "rad")?;
            }
            P::Line { from, to } => {
                centre(from, "from")?;
                centre(to, "to")?;
            }
        }
        let tk = |k: &str| format!("reference.trajectory.timing.{k}");
        match &r.trajectory.timing {
            T::Quintic { t0, duration, s0, s1 } => {
                v.time(&tk("t0"), *t0)?;
                v.positive(&tk("duration"), *duration)?;
                v.time(&tk("duration"), *duration)?;
                v.abs_at_most(&tk("s0"), *s0, limits::MAX_PATH_PARAMETER, "")?;
                v.abs_at_most(&tk("s1"), *s1, limits::MAX_PATH_PARAMETER, "")?;
            }
            T::Cruise { t0, ramp, rate } => {
                v.time(&tk("t0"), *t0)?;
                v.time(&tk("ramp"), *ramp)?;
                v.abs_at_most(&tk("rate"), *rate, limits::MAX_RATE, "1/s")?;
            }
            T::Oscillate { t0, ramp, amplitude, period } => {
                v.time(&tk("t0"), *t0)?;
                v.time(&tk("ramp"), *ramp)?;
                v.abs_at_most(&tk("amplitude"), *amplitude, limits::MAX_PATH_PARAMETER, "")?;
                v.positive(&tk("period"), *period)?;
                v.time(&tk("period"), *period)?;
            }
        }
        let fk = |k: &str| format!("reference.force.{k}");
        match &r.force {
            ForceProfile::Constant { value } => v.force(&fk("value"), *value)?,
            ForceProfile::Ramp { t0, duration, from, to } => {
                v.time(&fk("t0"), *t0)?;
                v.time(&fk("duration"), *duration)?;
                v.force(&fk("from"), *from)?;
                v.force(&fk("to"), *to)?;
            }
            ForceProfile::Steps { times, levels, transition } => {
                v.count(&fk("times"), times.len(), limits::MAX_FORCE_STEPS)?;
                for (i, t) in times.iter().enumerate() {
                    v.abs_at_most(&fk(&format!("times[{i}]")), *t, limits::MAX_DURATION, "s")?;
                }
                for (i, f) in levels.iter().enumerate() {
                    v.force(&fk(&format!("levels[{i}]")), *f)?;
                }
                v.time(&fk("transition"), *transition)?;
            }
            ForceProfile::Sine { mean, amplitude, period } => {
                v.force(&fk("mean"), *mean)?;
                v.force(&fk("amplitude"), *amplitude)?;
                v.force(&fk("mean + amplitude"), mean.abs() + amplitude.abs())?;
                v.positive(&fk("period"), *period)?;
                v.time(&fk("period"), *period)?;
            }
        }
        // metrics
        let from = self.metrics.from;
        if !(from.is_finite() && from >= 0.0 && from < self.duration) {
            return Err(ScenarioError::Invalid {
                path: v.path.into(),
                key: "metrics.from".into(),
                why: format!("{} s must be in [0, duration = {} s)", num(from), num(self.duration)),
            });
        }
        Ok(())
    }

    /// The controller model's joint armature for `n` joints ([`ModelSpec::controller_armature`]):
    /// `None` without one; `"reflected_motor"` is B / (1 + K_T) per joint from this case's
    /// `[plant]` (B without the torque loop). Errors name `model.controller_armature` (rigid
    /// joints, an unknown name, a wrong length, a negative, non-finite or too large value) or
    /// the plant key whose list does not fit `n` joints.
    pub fn controller_armature(&self, n: usize, path: &str) -> Result<Option<Vec<f64>>, ScenarioError> {
        const KEY: &str = "model.controller_armature";
        let bad = |key: &str, why: String| ScenarioError::Invalid { path: path.into(), key: key.into(), why };
        let a = match &self.model.controller_armature {
            None => return Ok(None),
            Some(ControllerArmature::Named(name)) if name == REFLECTED_MOTOR => {
                let lwr_sim::config::JointsConfig::Flexible(f) = &self.plant.joints else {
                    return Err(bad(
                        KEY,
                        format!("\"{REFLECTED_MOTOR}\" needs flexible joints (plant.joints is rigid)"),
                    ));
                };
                let sim = |e: lwr_sim::SimError| match e {
                    lwr_sim::SimError::Config { key, message } => bad(&format!("plant.{key}"), message),
                    e => bad("plant", e.to_string()),
                };
                let b = f.b.resolve(n, "joints.b").map_err(sim)?;
                let k_t = if self.plant.torque_loop.enabled {
                    self.plant.torque_loop.k_t.resolve(n, "torque_loop.k_t").map_err(sim)?
                } else {
                    DVector::zeros(n)
                };
                b.iter().zip(k_t.iter()).map(|(b, k)| b / (1.0 + k)).collect::<Vec<f64>>()
            }
            Some(ControllerArmature::Named(name)) => {
                return Err(bad(
                    KEY,
                    format!("unknown armature \"{name}\" (\"{REFLECTED_MOTOR}\" or a list)"),
                ));
            }
            Some(ControllerArmature::Each(v)) => {
                if v.len() != n {
                    return Err(bad(KEY, format!("{} values for a {n}-joint model", v.len())));
                }
                v.clone()
            }
        };
        for (i, &x) in a.iter().enumerate() {
            if !(x.is_finite() && x >= 0.0) {
                return Err(bad(&format!("{KEY}[{i}]"), format!("{} kg·m² must be ≥ 0 and finite", num(x))));
            }
            Check { path }.at_most(&format!("{KEY}[{i}]"), x, limits::MAX_ARMATURE, "kg·m²")?;
        }
        Ok(Some(a))
    }

    /// The impedance gains of a law.
    pub fn gains(&self, l: &LawSpec) -> ImpedanceGains {
        match &l.gains {
            GainsSpec::Preset(p) if p == "paper_simulation" => ImpedanceGains::paper_simulation(),
            GainsSpec::Preset(_) => ImpedanceGains::paper_experiments(),
            GainsSpec::Explicit(g) => *g,
        }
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

    /// Load the models, check q₀, place the surface.
    pub fn build(&self) -> Result<Built, ScenarioError> {
        let path = self.path();
        let me = |source| ScenarioError::Model { path: path.clone(), source };
        let opts =
            LoadOptions { mimic_as_independent: self.model.mimic_as_independent, ..Default::default() };
        let mut model = Model::from_urdf_file_with(self.resolve(&self.model.urdf), opts).map_err(me)?;
        if !self.model.locked.is_empty() {
            let names: Vec<&str> = self.model.locked.iter().map(|l| l.name.as_str()).collect();
            let vals: Vec<f64> = self.model.locked.iter().map(|l| l.value).collect();
            model = model.reduced(&names, &vals).map_err(me)?;
        }
        let tool = if self.model.tool_offset == [0.0; 3] {
            self.model.tool_frame.clone()
        } else {
            let name = format!("{}_contact", self.model.tool_frame);
            model
                .add_frame(&name, &self.model.tool_frame, Se3::from_xyz_rpy(self.model.tool_offset, [0.0; 3]))
                .map_err(me)?;
            name
        };
        if self.q0.len() != model.nv() {
            return Err(ScenarioError::Invalid {
                path,
                key: "q0".into(),
                why: format!("{} values for a {}-joint model", self.q0.len(), model.nv()),
            });
        }
        let q0 = DVector::from_column_slice(&self.q0);
        let mut controller_model =
            model.with_inertia_scale(self.model.controller_inertia_scale).map_err(me)?;
        // the armature from this case's plant as it is now (a map point's K_T included)
        if let Some(a) = self.controller_armature(model.nv(), &path)? {
            controller_model = controller_model.with_armature(&a).map_err(me)?;
        }
        let mut ws = rbd::Workspace::new(&model);
        let x0 =
            rbd::frame_placement(&model, &mut ws, &q0, model.frame_id(&tool).map_err(me)?).map_err(me)?;
        // the tool-start frame: x = tool x, z = −tool z (the outward normal), origin at the tool point
        let xt = x0.rotation.column(0).into_owned();
        let n = -x0.rotation.column(2).into_owned();
        let f0 = Se3::new(Matrix3::from_columns(&[xt, n.cross(&xt), n]), x0.translation);
        let offset = |origin: &[f64; 3], rpy: &[f64; 3]| Se3::from_xyz_rpy(*origin, *rpy);
        let curved = |y: nalgebra::Vector3<f64>, radius: f64| {
            Se3::new(Matrix3::from_columns(&[n, y, n.cross(&y)]), x0.translation - n * radius)
        };
        // a mesh is read once, in its file frame, and placed below
        let surface_mesh = match &self.surface {
            SurfaceSpec::Mesh { file, scale, weld_tolerance, .. } => {
                let options = MeshFileOptions { scale: *scale, weld_tolerance: *weld_tolerance };
                let mesh = Mesh::from_file_with(self.resolve(file), Se3::identity(), &options)
                    .map_err(|e| self.mesh_error(e.to_string()))?;
                Some(mesh)
            }
            _ => None,
        };
        let surface_pose = match &self.surface {
            SurfaceSpec::Plane { placement, origin, rpy } => match placement {
                Placement::ToolStart => f0.compose(&offset(origin, rpy)),
                Placement::World => offset(origin, rpy),
            },
            // cylinder and sphere at the tool start: local X = the normal at the tool, the
            // centre `radius` below the tool point, local Y as given, local Z = X × Y
            SurfaceSpec::Cylinder { radius, placement: Placement::ToolStart, origin, rpy, .. } => {
                // Y (the axis) = tool-start y, so Z = −tool x and β grows along the tool x axis
                curved(f0.rotation.column(1).into_owned(), *radius).compose(&offset(origin, rpy))
            }
            SurfaceSpec::Sphere { radius, placement: Placement::ToolStart, origin, rpy } => {
                // the tool on the equator, the azimuth growing along the tool x axis (Y = tool
                // x), the polar axis Z = n × x
                curved(f0.rotation.column(0).into_owned(), *radius).compose(&offset(origin, rpy))
            }
            SurfaceSpec::Cylinder { placement: Placement::World, origin, rpy, .. }
            | SurfaceSpec::Sphere { placement: Placement::World, origin, rpy, .. }
            | SurfaceSpec::Mesh { placement: Placement::World, origin, rpy, .. } => offset(origin, rpy),
            SurfaceSpec::Mesh { placement: Placement::ToolStart, origin, rpy, .. } => {
                // the part's frame at its start point: (t_u, t_v, n) at the point above the
                // file frame's origin, which the tool-start frame then carries to the tool
                let mesh = surface_mesh.as_ref().ok_or_else(|| self.mesh_error("mesh not loaded".into()))?;
                let start = mesh_start_frame(mesh).map_err(|e| self.mesh_error(e))?;
                f0.compose(&offset(origin, rpy)).compose(&start.inverse())
            }
        };
        let surface_mesh = match surface_mesh {
            Some(m) => Some(m.with_pose(surface_pose).map_err(|e| self.mesh_error(e.to_string()))?),
            None => None,
        };
        Ok(Built { plant_model: model, controller_model, tool, q0, surface_pose, surface_mesh })
    }

    /// A `ScenarioError::Build` of the mesh surface.
    fn mesh_error(&self, message: String) -> ScenarioError {
        ScenarioError::Build { path: self.path(), what: "surface.file".into(), message }
    }

    /// This case with the values at dotted keys replaced, as if the file had said so:
    /// `("plant.sensor", {"kind": "true"})`, `("reference.force.value", 5.0)`,
    /// `("laws.0.force_feedback", {"kp": 1.0, "ki": 10.0})` (a number indexes a list). A key
    /// may name a table that the file left to its defaults. The result is validated like a
    /// loaded file; relative paths still resolve against the original file's folder. Errors
    /// name the key: [`ScenarioError::Invalid`] for a path that does not exist,
    /// [`ScenarioError::Parse`] for a value of the wrong type or an unknown field.
    pub fn with_values(&self, edits: &[(&str, serde_json::Value)]) -> Result<Scenario, ScenarioError> {
        let path = self.path();
        let bad =
            |key: &str, why: String| ScenarioError::Invalid { path: path.clone(), key: key.into(), why };
        let mut doc = serde_json::to_value(self)
            .map_err(|e| ScenarioError::Parse { path: path.clone(), message: e.to_string() })?;
        for (key, value) in edits {
            let parts: Vec<&str> = key.split('.').collect();
            if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
                return Err(bad(key, "a dotted key such as `plant.sensor` is needed".into()));
            }
            let mut node = &mut doc;
            for (i, part) in parts.iter().enumerate() {
                let last = i + 1 == parts.len();
                let here = parts[..i].join(".");
                node = match node {
                    serde_json::Value::Object(map) => {
                        if last {
                            map.insert((*part).to_owned(), value.clone());
                            break;
                        }
                        map.entry((*part).to_owned())
                            .or_insert_with(|| serde_json::Value::Object(Default::default()))
                    }
                    serde_json::Value::Array(list) => {
                        let k: usize = part.parse().map_err(|_| {
                            bad(key, format!("`{here}` is a list: index it with a number, not `{part}`"))
                        })?;
                        let len = list.len();
                        let Some(item) = list.get_mut(k) else {
                            return Err(bad(key, format!("`{here}` has {len} entries, no index {k}")));
                        };
                        if last {
                            *item = value.clone();
                            break;
                        }
                        item
                    }
                    _ => return Err(bad(key, format!("`{here}` is a value, not a table"))),
                };
            }
        }
        let mut x: Scenario = serde_json::from_value(doc).map_err(|e| ScenarioError::Parse {
            path: path.clone(),
            message: format!(
                "after setting {}: {e}",
                edits.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(", ")
            ),
        })?;
        x.source = self.source.clone();
        x.validate(&path)?;
        Ok(x)
    }

    /// This case with `parameter` set to `value` (a point of a robustness map, [`MapSpec`]).
    /// Fails with [`ScenarioError::Invalid`] when the case has no such parameter (K_T with rigid
    /// joints, a pad stiffness without the compliant contact) or the value is out of range.
    pub fn with_parameter(&self, parameter: MapParameter, value: f64) -> Result<Scenario, ScenarioError> {
        let bad = |key: &str, why: String| ScenarioError::Invalid { path: self.path(), key: key.into(), why };
        let positive = |key: &str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(bad(key, format!("{} must be positive and finite", num(value))))
            }
        };
        let mut x = self.clone();
        match parameter {
            MapParameter::TorqueLoopGain => {
                if !matches!(x.plant.joints, lwr_sim::config::JointsConfig::Flexible(_)) {
                    return Err(bad("plant.joints", "a torque-loop gain needs flexible joints".into()));
                }
                if !(value.is_finite() && value >= 0.0) {
                    return Err(bad(
                        "plant.torque_loop.k_t",
                        format!("{} must be ≥ 0 and finite", num(value)),
                    ));
                }
                x.plant.torque_loop.k_t = lwr_sim::config::PerJoint::All(value);
            }
            MapParameter::ControllerMass => {
                positive("model.controller_inertia_scale")?;
                x.model.controller_inertia_scale = value;
            }
            MapParameter::PadStiffness => {
                positive("plant.contact.stiffness")?;
                match &mut x.plant.contact {
                    lwr_sim::config::ContactConfig::Compliant(c) => c.stiffness = value,
                    _ => {
                        return Err(bad(
                            "plant.contact",
                            "a pad stiffness needs the compliant contact".into(),
                        ));
                    }
                }
            }
            MapParameter::MeasurementDelay => {
                if !(value.is_finite() && (0.0..=lwr_sim::config::MAX_MEASUREMENT_DELAY).contains(&value)) {
                    return Err(bad(
                        "plant.measurement_delay",
                        format!(
                            "{} s must be between 0 and {} s",
                            num(value),
                            lwr_sim::config::MAX_MEASUREMENT_DELAY
                        ),
                    ));
                }
                x.plant.measurement_delay = value;
            }
            MapParameter::ForceFeedbackKp | MapParameter::ForceFeedbackKi => {
                let key = if parameter == MapParameter::ForceFeedbackKp {
                    "force_feedback.kp"
                } else {
                    "force_feedback.ki"
                };
                if !(value.is_finite() && (0.0..=limits::MAX_GAIN).contains(&value)) {
                    return Err(bad(key, format!("{} must be in [0, {}]", num(value), limits::MAX_GAIN)));
                }
                let mut any = false;
                for l in x.laws.iter_mut().filter(|l| l.force_feedback.active()) {
                    any = true;
                    if parameter == MapParameter::ForceFeedbackKp {
                        l.force_feedback.kp = value;
                    } else {
                        l.force_feedback.ki = value;
                    }
                }
                if !any {
                    return Err(bad(
                        key,
                        "no law of the map has force feedback (set `force_feedback` on one)".into(),
                    ));
                }
            }
            MapParameter::ForceFeedbackScale => {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(bad(
                        "force_feedback",
                        format!("scale {} must be ≥ 0 and finite", num(value)),
                    ));
                }
                for l in &mut x.laws {
                    l.force_feedback.kp *= value;
                    l.force_feedback.ki *= value;
                }
            }
        }
        Ok(x)
    }

    /// The surface (a fresh instance: one for the plant, one per controller).
    pub fn make_surface(&self, b: &Built) -> Result<Box<dyn Surface>, ScenarioError> {
        Ok(Box::new(self.surface_shape(b)?))
    }

    /// The surface with its concrete type (its parameters can be read back), placed.
    pub fn surface_shape(&self, b: &Built) -> Result<AnySurface, ScenarioError> {
        let err = |e: constraints::ConstraintError| ScenarioError::Build {
            path: self.path(),
            what: "surface".into(),
            message: e.to_string(),
        };
        Ok(match &self.surface {
            SurfaceSpec::Plane { .. } => AnySurface::Plane(Plane::new(b.surface_pose)),
            SurfaceSpec::Cylinder { radius, half_height, .. } => {
                AnySurface::Cylinder(Cylinder::new(*radius, *half_height, b.surface_pose).map_err(err)?)
            }
            SurfaceSpec::Sphere { radius, .. } => {
                AnySurface::Sphere(Sphere::new(*radius, b.surface_pose).map_err(err)?)
            }
            SurfaceSpec::Mesh { .. } => match &b.surface_mesh {
                Some(m) => AnySurface::Mesh(m.clone()),
                None => {
                    return Err(self.mesh_error("the built scenario holds no mesh (build it again)".into()));
                }
            },
        })
    }

    /// The controller of law `l` with the path speed scaled by `speed` (1 = as written).
    pub fn make_controller(
        &self,
        b: &Built,
        l: &LawSpec,
        speed: f64,
    ) -> Result<Box<dyn Controller>, ScenarioError> {
        let err = |what: &str| {
            let path = self.path();
            let what = what.to_owned();
            move |e: control::ControlError| ScenarioError::Build { path, what, message: e.to_string() }
        };
        let m = &b.controller_model;
        let null: Vec<usize> = self
            .model
            .null_joints
            .iter()
            .map(|n| m.joint_index(n))
            .collect::<Result<_, _>>()
            .map_err(|source| ScenarioError::Model { path: self.path(), source })?;
        let task = || -> Result<ContactTask, ScenarioError> {
            Ok(ContactTask::new(m, &b.tool, self.make_surface(b)?, &null)
                .map_err(err("task"))?
                .with_yaw(self.reference.yaw))
        };
        let traj = scale_speed(&self.reference.trajectory, speed);
        let gains = self.gains(l);
        let force = self.reference.force.clone();
        let imp = |t: ContactTask| {
            ImpedanceController::new(t, gains, traj, l.impedance_offset)
                .map(|c| c.with_reported_force(force.clone()))
        };
        let ctrl: Box<dyn Controller> = match l.kind {
            LawKind::Impedance => Box::new(imp(task()?).map_err(err("impedance"))?),
            LawKind::Hybrid | LawKind::HybridAblated => {
                let opts = HybridOptions {
                    force_feedback: l.force_feedback,
                    ablate_velocity_term: l.kind == LawKind::HybridAblated,
                    ignore_free_forces: false,
                };
                let h = HybridController::new(task()?, gains, traj, force.clone(), opts)
                    .map_err(err("hybrid law"))?;
                match l.activation {
                    Some(cfg) => Box::new(
                        Activated::new(imp(task()?).map_err(err("impedance"))?, h, cfg)
                            .map_err(err("activation"))?,
                    ),
                    None => Box::new(h),
                }
            }
            LawKind::Conventional => {
                let c = ConventionalController::new(task()?, gains, traj, force.clone(), l.force_feedback)
                    .map_err(err("conventional law"))?;
                match l.activation {
                    Some(cfg) => Box::new(
                        Activated::new(imp(task()?).map_err(err("impedance"))?, c, cfg)
                            .map_err(err("activation"))?,
                    ),
                    None => Box::new(c),
                }
            }
        };
        Ok(ctrl)
    }
}

/// The frame (t_u, t_v, n) of a mesh (in its own frame) at its point above the frame's origin.
fn mesh_start_frame(mesh: &Mesh) -> Result<Se3, String> {
    let c0 = mesh.point_at(&Vector2::zeros()).map_err(|e| {
        format!(
            "{e}: with placement = \"tool_start\" the tool starts on the part above the file \
             frame's origin (local x = y = 0); move the part in its file, or use placement = \"world\""
        )
    })?;
    let mut sp = constraints::SurfacePoint::default();
    mesh.query(&c0, &mut sp).map_err(|e| e.to_string())?;
    let r = Matrix3::from_columns(&[sp.tangent_u, sp.tangent_v, sp.normal]);
    Ok(Se3::new(r, sp.closest))
}

/// The trajectory with its timing `speed` times faster (path unchanged).
pub fn scale_speed(t: &SurfaceTrajectory, speed: f64) -> SurfaceTrajectory {
    use control::reference::TimeScaling;
    let timing = match t.timing {
        TimeScaling::Quintic { t0, duration, s0, s1 } => {
            TimeScaling::Quintic { t0, duration: duration / speed, s0, s1 }
        }
        TimeScaling::Cruise { t0, ramp, rate } => TimeScaling::Cruise { t0, ramp, rate: rate * speed },
        TimeScaling::Oscillate { t0, ramp, amplitude, period } => {
            TimeScaling::Oscillate { t0, ramp, amplitude, period: period / speed }
        }
    };
    SurfaceTrajectory { path: t.path, timing }
}

/// A number for a message: plain at ordinary magnitudes, scientific otherwise (1e300 is not
/// printed with 300 digits).
pub fn num(v: f64) -> String {
    lwr_sim::error::num(v)
}

/// The documented bounds of scenario values (docs/errors-and-limits-scenarios.md). A value
/// beyond one is a [`ScenarioError::TooLarge`] naming its key; a non-finite or wrongly signed
/// value a [`ScenarioError::Invalid`].
pub mod limits {
    /// Longest `duration` \[s\].
    pub const MAX_DURATION: f64 = 3600.0;
    /// Most `[[laws]]` of one scenario.
    pub const MAX_LAWS: usize = 32;
    /// Most `sweep.speeds`.
    pub const MAX_SWEEP_POINTS: usize = 64;
    /// Most integrator steps of a whole scenario (every law, once and at every sweep speed).
    pub const MAX_TOTAL_STEPS: f64 = 5e8;
    /// Largest `sweep.speeds` factor.
    pub const MAX_SPEED_FACTOR: f64 = 100.0;
    /// Largest |force| of `reference.force` and the activation thresholds \[N\].
    pub const MAX_FORCE: f64 = 1e4;
    /// Largest |length| of positions, radii, offsets and path sizes \[m\].
    pub const MAX_LENGTH: f64 = 100.0;
    /// Largest |angle| of `q0`, `rpy`, `yaw`, phases \[rad\].
    pub const MAX_ANGLE: f64 = 1e3;
    /// Largest |rate| of a cruise timing \[1/s\] and |ratio| of a Lissajous path.
    pub const MAX_RATE: f64 = 1e3;
    /// Largest |s| of a quintic or oscillating timing.
    pub const MAX_PATH_PARAMETER: f64 = 1e6;
    /// Most steps of a `steps` force profile.
    pub const MAX_FORCE_STEPS: usize = 10_000;
    /// Largest impedance or force-feedback gain (SI units).
    pub const MAX_GAIN: f64 = 1e7;
    /// Largest damping ratio `zeta`.
    pub const MAX_DAMPING_RATIO: f64 = 100.0;
    /// Largest `model.controller_inertia_scale`.
    pub const MAX_INERTIA_SCALE: f64 = 10.0;
    /// Largest entry of `model.controller_armature` \[kg·m²\].
    pub const MAX_ARMATURE: f64 = 1e3;
    /// Largest `surface.scale` of a mesh file (file units to m).
    pub const MAX_MESH_SCALE: f64 = 1e3;
}

/// Range checks of scenario values; every error names the key.
struct Check<'a> {
    path: &'a str,
}

impl Check<'_> {
    fn invalid(&self, key: &str, why: String) -> Result<(), ScenarioError> {
        Err(ScenarioError::Invalid { path: self.path.into(), key: key.into(), why })
    }

    fn finite(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() { Ok(()) } else { self.invalid(key, format!("{x} is not finite")) }
    }

    fn positive(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            self.invalid(key, format!("{} must be positive and finite", num(x)))
        }
    }

    fn at_most(&self, key: &str, x: f64, limit: f64, why: &str) -> Result<(), ScenarioError> {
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

    fn abs_at_most(&self, key: &str, x: f64, limit: f64, why: &str) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        self.at_most(key, x.abs(), limit, why)
    }

    fn count(&self, key: &str, n: usize, limit: usize) -> Result<(), ScenarioError> {
        self.at_most(key, n as f64, limit as f64, "entries")
    }

    fn length(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.abs_at_most(key, x, limits::MAX_LENGTH, "m")
    }

    fn positive_length(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.positive(key, x)?;
        self.length(key, x)
    }

    fn force(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.abs_at_most(key, x, limits::MAX_FORCE, "N")
    }

    /// A time or duration: finite, ≥ 0, at most [`limits::MAX_DURATION`].
    fn time(&self, key: &str, x: f64) -> Result<(), ScenarioError> {
        self.finite(key, x)?;
        if x < 0.0 {
            return self.invalid(key, format!("{} s must not be negative", num(x)));
        }
        self.at_most(key, x, limits::MAX_DURATION, "s")
    }
}
