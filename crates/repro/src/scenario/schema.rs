//! The scenario format: one serde type per table of a scenario file, every key documented
//! (and in `scenarios/README.md`). What a value may be is checked in `validate.rs`, in the same
//! order as the types here.

use std::path::PathBuf;

use constraints::mesh::file::DEFAULT_WELD_TOLERANCE;
use control::reference::{ForceProfile, SurfaceTrajectory};
use control::{ActivationConfig, ForceGains, ImpedanceGains};
use serde::{Deserialize, Serialize};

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
    /// The controller's surface shifted along the outward normal at the tool start \[m\]: a
    /// registration error of the part (> 0: the controller believes it further out). The
    /// plant's surface is the `[surface]` as written. Default 0.
    #[serde(default)]
    pub controller_surface_offset: f64,
    /// The controller's cylinder or sphere radius as a factor of the plant's \[-\]: a radius
    /// error. Placed at the tool start, the controller's surface touches the plant's at the
    /// tool (a curvature error only); placed in the world, it has the same centre. Default 1.
    #[serde(default = "one")]
    pub controller_surface_radius_scale: f64,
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
    /// Joint armature of the robot itself \[kg·m²\], one per joint: the drives' reflected rotor
    /// inertia that a link-only URDF leaves out (the FR3's franka_description), in the plant's
    /// and the controller's model alike (M + diag(a)); `controller_armature` cannot be given
    /// with it. Default none.
    #[serde(default)]
    pub armature: Option<Vec<f64>>,
    /// Inertial errors of single links in the controller's model
    /// (`rbd::Model::with_link_inertia_error`, after `controller_inertia_scale`): a tool
    /// heavier than identified, a link's CoM off. The plant keeps the URDF's values. Default
    /// none.
    #[serde(default)]
    pub controller_link_errors: Vec<LinkError>,
}

/// One link's inertial error in the controller's model ([`ModelSpec::controller_link_errors`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkError {
    /// The URDF link (merged into its body or not: the LWR's `lwr_tool_link` is the tool).
    pub link: String,
    /// The link's mass and its rotational inertia about the CoM, times this \[-\] (0: the
    /// controller leaves the link out). Default 1.
    #[serde(default = "one")]
    pub mass_scale: f64,
    /// The link's CoM moved by this, in the link frame \[m\]. Default 0.
    #[serde(default)]
    pub com_offset: [f64; 3],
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

/// Gains: a Table I preset or explicit values. In a file a preset is its name (a string), explicit
/// values a table; an unknown name is an error that lists the presets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "GainsInFile")]
pub enum GainsSpec {
    /// A Table I preset.
    Preset(GainPreset),
    /// Explicit values.
    Explicit(ImpedanceGains),
}

impl Default for GainsSpec {
    fn default() -> Self {
        GainsSpec::Preset(GainPreset::PaperExperiments)
    }
}

impl GainsSpec {
    /// The impedance gains these stand for.
    pub fn gains(&self) -> ImpedanceGains {
        match self {
            GainsSpec::Preset(p) => p.gains(),
            GainsSpec::Explicit(g) => *g,
        }
    }
}

/// The Table I presets of the impedance gains, named in a file as `"paper_simulation"` and
/// `"paper_experiments"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainPreset {
    /// [`ImpedanceGains::paper_simulation`].
    PaperSimulation,
    /// [`ImpedanceGains::paper_experiments`].
    PaperExperiments,
}

impl GainPreset {
    /// The gains of the preset.
    pub fn gains(self) -> ImpedanceGains {
        match self {
            GainPreset::PaperSimulation => ImpedanceGains::paper_simulation(),
            GainPreset::PaperExperiments => ImpedanceGains::paper_experiments(),
        }
    }
}

/// [`GainsSpec`] as a file writes it: a name is looked up among the [`GainPreset`]s only after
/// the string/table choice, so that an unknown name is answered with the valid ones (an
/// untagged enum would only say that nothing matched).
#[derive(Deserialize)]
#[serde(untagged)]
enum GainsInFile {
    Preset(String),
    Explicit(ImpedanceGains),
}

impl TryFrom<GainsInFile> for GainsSpec {
    type Error = String;

    fn try_from(g: GainsInFile) -> Result<Self, String> {
        use serde::de::{IntoDeserializer, value::Error};
        match g {
            GainsInFile::Preset(name) => GainPreset::deserialize(name.as_str().into_deserializer())
                .map(GainsSpec::Preset)
                .map_err(|e: Error| format!("gains preset: {e}")),
            GainsInFile::Explicit(g) => Ok(GainsSpec::Explicit(g)),
        }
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
    /// Khatib's operational-space hybrid motion/force control (IEEE J. Robotics and
    /// Automation 1987): [`control::OperationalSpaceController`].
    OperationalSpace,
}

impl LawKind {
    /// The name a file writes (`kind = "…"`).
    pub fn as_str(self) -> &'static str {
        match self {
            LawKind::Hybrid => "hybrid",
            LawKind::HybridAblated => "hybrid_ablated",
            LawKind::Conventional => "conventional",
            LawKind::Impedance => "impedance",
            LawKind::OperationalSpace => "operational_space",
        }
    }
}

/// A term of the proposed law's constraint command (eq. 19) that a `hybrid` law may drop (an
/// ablation; the term then reads 0 in the logs). Read from its name; an unknown name is
/// answered with the key and the valid names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
pub enum Eq19Term {
    /// The control coupling −Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ctrl + J_vᵀ F_v^ctrl).
    Coupling,
    /// The measured free forces Λ_Φ J_Φ M⁻¹ (J_ẋᵀ F_ẋ^ext + J_vᵀ F_v^ext).
    External,
    /// The velocity term Λ_Φ (J_Φ M⁻¹ C − J̇_Φ) q̇ (q̇ = 0 there: Simulation #1's ablation).
    Velocity,
}

impl Eq19Term {
    /// Every term, in eq. 19's order.
    pub const ALL: [Eq19Term; 3] = [Eq19Term::Coupling, Eq19Term::External, Eq19Term::Velocity];

    /// The name a file writes (`drop_terms = ["…"]`).
    pub fn as_str(self) -> &'static str {
        match self {
            Eq19Term::Coupling => "coupling",
            Eq19Term::External => "external",
            Eq19Term::Velocity => "velocity",
        }
    }
}

impl TryFrom<String> for Eq19Term {
    type Error = String;

    fn try_from(name: String) -> Result<Self, String> {
        Eq19Term::ALL.into_iter().find(|t| t.as_str() == name).ok_or_else(|| {
            let names: Vec<String> = Eq19Term::ALL.iter().map(|t| format!("`{}`", t.as_str())).collect();
            format!("drop_terms: unknown eq. 19 term `{name}`, expected one of {}", names.join(", "))
        })
    }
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
    /// Terms of eq. 19 the proposed law drops (`kind = "hybrid"` only, each at most once);
    /// `kind = "hybrid_ablated"` is `drop_terms = ["velocity"]`. Written only when not empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub drop_terms: Vec<Eq19Term>,
    /// Add eq. 16's feed-forward M_ẋ ẍ_des + C_ẋ ẋ_des to the free-direction impedance force
    /// (`kind = "conventional"` only): both laws then command the same free motion. Written
    /// only when set.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub feedforward: bool,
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
    /// How many F/T noise seeds the case's laws run with (`plant.sensor.seed`, + 1, …,
    /// + seeds − 1; the first is the case's own run): the report gives the mean and spread of
    /// the metrics over them and the per-tick band of F_true. 0 or 1: the case's seed only.
    /// Needs the `force_torque` sensor (the only noisy one).
    #[serde(default)]
    pub seeds: u64,
}

impl Default for MetricsSpec {
    fn default() -> Self {
        Self { from: 0.0, seeds: 0 }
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
    /// The controller's surface offset along the normal \[m\]
    /// (`model.controller_surface_offset`: a registration error).
    SurfaceOffset,
    /// The controller's surface radius as a factor of the plant's \[-\]
    /// (`model.controller_surface_radius_scale`; cylinder and sphere).
    SurfaceRadiusScale,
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
    /// The Coulomb coefficient μ of the plant's pad \[-\] (`plant.contact.mu`, compliant
    /// contact): the tangential friction the laws do not model.
    ContactFriction,
    /// The momentum observer's gain K_O \[1/s\] (`plant.sensor.gain`, the `observer` sensor):
    /// its bandwidth, the lag of the measured F_Φ^ext.
    ObserverGain,
    /// The controller model's mass (and rotational inertia about the CoM) of the map's `link`,
    /// times the value \[-\] ([`LinkError::mass_scale`]; the tool's mass on `lwr_tool_link`).
    LinkMass,
    /// The controller model's CoM of the map's `link` moved by the value \[m\] along the map's
    /// `com_direction` ([`LinkError::com_offset`]).
    LinkComOffset,
}

impl MapParameter {
    /// Axis label with unit.
    pub fn label(self) -> &'static str {
        match self {
            MapParameter::TorqueLoopGain => "torque-loop gain K_T [-]",
            MapParameter::ControllerMass => "controller model mass × [-]",
            MapParameter::SurfaceOffset => "controller surface offset [m]",
            MapParameter::SurfaceRadiusScale => "controller surface radius × [-]",
            MapParameter::PadStiffness => "pad stiffness [N/m]",
            MapParameter::ForceFeedbackScale => "force-feedback gains × [-]",
            MapParameter::MeasurementDelay => "force-measurement delay [s]",
            MapParameter::ForceFeedbackKp => "force-feedback gain k_P [-]",
            MapParameter::ForceFeedbackKi => "force-feedback gain k_I [1/s]",
            MapParameter::ContactFriction => "pad friction μ [-]",
            MapParameter::ObserverGain => "observer gain K_O [1/s]",
            MapParameter::LinkMass => "controller link mass × [-]",
            MapParameter::LinkComOffset => "controller link CoM moved [m]",
        }
    }
    /// The dotted scenario key it sets (the column of the table of runs); `laws.*.…` for
    /// every law that has force feedback, `laws.*.force_feedback.scale` for the factor on
    /// both gains.
    pub fn key(self) -> &'static str {
        match self {
            MapParameter::TorqueLoopGain => "plant.torque_loop.k_t",
            MapParameter::ControllerMass => "model.controller_inertia_scale",
            MapParameter::SurfaceOffset => "model.controller_surface_offset",
            MapParameter::SurfaceRadiusScale => "model.controller_surface_radius_scale",
            MapParameter::PadStiffness => "plant.contact.stiffness",
            MapParameter::ForceFeedbackScale => "laws.*.force_feedback.scale",
            MapParameter::MeasurementDelay => "plant.measurement_delay",
            MapParameter::ForceFeedbackKp => "laws.*.force_feedback.kp",
            MapParameter::ForceFeedbackKi => "laws.*.force_feedback.ki",
            MapParameter::ContactFriction => "plant.contact.mu",
            MapParameter::ObserverGain => "plant.sensor.gain",
            MapParameter::LinkMass => "model.controller_link_errors.mass_scale",
            MapParameter::LinkComOffset => "model.controller_link_errors.com_offset",
        }
    }

    /// Whether the values span decades (log axis).
    pub fn logarithmic(self) -> bool {
        matches!(self, MapParameter::TorqueLoopGain | MapParameter::PadStiffness | MapParameter::ObserverGain)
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
    /// The URDF link of a `link_mass` or `link_com_offset` map (only there).
    #[serde(default)]
    pub link: String,
    /// The direction a `link_com_offset` map moves the CoM along, in the link frame (only
    /// there; normalised). Default the link's z axis (the LWR links' length).
    #[serde(default)]
    pub com_direction: Option<[f64; 3]>,
}

impl MapSpec {
    /// The axis label with unit of this map's parameter ([`MapParameter::label`]; a link
    /// parameter names its link and, for a CoM shift, the direction).
    pub fn axis_label(&self) -> String {
        match self.parameter {
            MapParameter::LinkMass => format!("controller mass of {} × [-]", self.link),
            MapParameter::LinkComOffset => {
                let d = self.com_direction_unit();
                let along = match d {
                    [x, y, z] if x == 0.0 && y == 0.0 && z == 1.0 => "z".to_owned(),
                    [x, y, z] => format!("({x:.2}, {y:.2}, {z:.2})"),
                };
                format!("controller CoM of {} moved along {along} [m]", self.link)
            }
            p => p.label().to_owned(),
        }
    }

    /// [`MapSpec::com_direction`] as a unit vector (the z axis when absent; as given when its
    /// norm is not positive and finite, which validation refuses).
    pub fn com_direction_unit(&self) -> [f64; 3] {
        let d = self.com_direction.unwrap_or([0.0, 0.0, 1.0]);
        let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n.is_finite() && n > 0.0 { d.map(|x| x / n) } else { d }
    }
}

impl MapParameter {
    /// Whether the parameter changes one link (the map's `link`).
    pub fn of_a_link(self) -> bool {
        matches!(self, MapParameter::LinkMass | MapParameter::LinkComOffset)
    }
}

/// A closed-loop comparison of other laws on this case over path speeds (`[[ablations]]`):
/// the proposed law with terms of eq. 19 dropped, the conventional law with eq. 16's
/// feedforward, another approach. Each law runs on the case's plant, surface and reference as
/// the case's own laws do; the section tables, per law, where it keeps contact and what it
/// reaches there (`reproduce::ablation`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AblationSpec {
    /// Title of the section, and the stem of its files.
    pub label: String,
    /// Path-speed factors.
    pub speeds: Vec<f64>,
    /// The laws compared (as `[[laws]]`).
    pub laws: Vec<LawSpec>,
}

/// The same task-space path from other start configurations (`[configurations]`): the surface
/// is placed at the tool's start pose (`placement = "tool_start"`), so the path, its speed and
/// its acceleration on the surface are the same from every q₀ while the joint velocities are
/// not. Which of ‖q̇‖ and the task-space speed a law's lift-off follows is read from where the
/// lift-offs happen (the paper, Exp. 3: "contact lost … at ≈ 0.8 rad/s … even at similar
/// task-space velocity"; `reproduce::configurations`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigurationsSpec {
    /// The start configurations \[rad\], each as `q0`.
    pub q0: Vec<Vec<f64>>,
    /// Path-speed factors, fine enough to locate a lift-off.
    pub speeds: Vec<f64>,
    /// Laws to run (names of `[[laws]]`); all when empty.
    #[serde(default)]
    pub laws: Vec<String>,
}

/// A deterministic search for a law's best force-feedback gains (`[[tuning]]`): every
/// (k_P, k_I) of the grid at every speed; per speed the gains with the smallest maximum force
/// error among the runs that stayed physical and kept contact (the stable region), ties to
/// the earlier grid point (k_P first). The paper tuned its conventional law "to achieve the
/// best possible performance" (Sec. IV); this is that baseline (`reproduce::tuning`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningSpec {
    /// The law tuned (a name of `[[laws]]`); its `force_feedback` k_P and k_I are searched,
    /// its k_D kept.
    pub law: String,
    /// The law compared with at every speed (a name of `[[laws]]`, e.g. the proposed law
    /// without force feedback); none when empty.
    #[serde(default)]
    pub against: String,
    /// Proportional gains k_P \[-\] of the grid.
    pub kp: Vec<f64>,
    /// Integral gains k_I \[1/s\] of the grid.
    pub ki: Vec<f64>,
    /// Path-speed factors.
    pub speeds: Vec<f64>,
}

/// The kind of robot a scenario runs on (`[robot] kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotKind {
    /// A Franka Research 3 through the FCI (franka-rs): the real arm or `franka-sim`.
    Franka,
}

/// What the robot's measured joint torque τ_J contains (`[robot] tau_j`): the momentum observer
/// needs the whole link-side torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TauJContent {
    /// τ_J is the link-side torque sensors' signal, gravity load included (the FR3).
    #[default]
    WithGravity,
    /// τ_J holds the commanded torque without gravity (`franka-sim` 1.1.7 reports the command
    /// and compensates gravity inside the simulation): the observer adds g(q).
    WithoutGravity,
}

/// The robot target of a scenario (`hfic robot run`); the simulator ignores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The robot kind.
    pub kind: RobotKind,
    /// The FCI address (host name or IP) of the control box (or of `franka-sim`).
    pub address: String,
    /// What τ_J contains. Default `with_gravity` (the FR3).
    #[serde(default)]
    pub tau_j: TauJContent,
    /// Gain K_O of the momentum observer that estimates the contact force \[1/s\]. Default 100
    /// (as lwr-sim's observer).
    #[serde(default = "default_observer_gain")]
    pub observer_gain: f64,
    /// Largest change of the commanded torque per second \[Nm/s\], applied to every joint
    /// before sending. Default 1000, the FR3's limit (`franka::MAX_TORQUE_RATE`); at most that.
    #[serde(default = "default_torque_rate")]
    pub torque_rate_limit: f64,
    /// Joint speed of the move to q0 before the run (joint position control) \[rad/s\].
    /// Default 0.3.
    #[serde(default = "default_move_speed")]
    pub move_speed: f64,
    /// Distance from the joint limits q0 must keep \[rad\]. Default 0.05.
    #[serde(default = "default_limit_margin")]
    pub limit_margin: f64,
    /// Largest distance of the tool at q0 from the surface, outside it \[m\]: the approach the
    /// law makes. Default 0.05.
    #[serde(default = "default_max_approach")]
    pub max_approach: f64,
    /// Largest gap of robot time between two states before the run stops as stalled \[s\].
    /// Default 0.02 (20 lost cycles).
    #[serde(default = "default_max_gap")]
    pub max_gap: f64,
}

fn default_observer_gain() -> f64 {
    100.0
}
fn default_torque_rate() -> f64 {
    1000.0
}
fn default_move_speed() -> f64 {
    0.3
}
fn default_limit_margin() -> f64 {
    0.05
}
fn default_max_approach() -> f64 {
    0.05
}
fn default_max_gap() -> f64 {
    0.02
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
    /// Closed-loop comparisons of other laws (`hfic reproduce`, `hfic run --sweep`).
    #[serde(default)]
    pub ablations: Vec<AblationSpec>,
    /// The path from other start configurations (`hfic reproduce`, `hfic run --sweep`).
    #[serde(default)]
    pub configurations: Option<ConfigurationsSpec>,
    /// Searches for a law's best force-feedback gains (`hfic reproduce`, `hfic run --sweep`).
    #[serde(default)]
    pub tuning: Vec<TuningSpec>,
    /// Run every law supervised, as on a robot (`control::robot::Supervisor`: the F/T
    /// pipeline, the guards, the task phases from the approach to the retreat). Every value has
    /// a documented default: an empty `[supervisor]` table turns it on. The supervisor's blend
    /// replaces a law's `activation`.
    #[serde(default)]
    pub supervisor: Option<control::robot::SupervisorConfig>,
    /// The robot to run on (`hfic robot run`); none: simulation only.
    #[serde(default)]
    pub robot: Option<RobotSpec>,
    /// Where the file was read from (set by [`Scenario::load`]).
    #[serde(skip)]
    pub source: PathBuf,
}
