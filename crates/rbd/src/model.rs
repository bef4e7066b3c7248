//! The immutable robot description: bodies, joints, frames, limits and gravity.
//!
//! A [`Model`] is built once (from URDF, see [`crate::urdf`]) and never changes while algorithms
//! run; all state and scratch live in a [`crate::Workspace`]. Body `i` is the rigid body moved by
//! movable joint `i`, so joint, body and velocity index coincide (`nq = nv = nbodies`, every
//! joint has one degree of freedom). Bodies are numbered depth first from the root in URDF order,
//! so `parent(i) < i`. The root link is the world (index "none"): the base is fixed.

use std::fmt;

use nalgebra::{DVector, Matrix3, Vector3};

use crate::error::{RbdError, Result};
use crate::spatial::{Inertia, Motion, Se3};

/// The kind of a movable joint (fixed joints are merged into their parent body).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis`, with position limits.
    Revolute,
    /// Rotation about `axis` without position limits (one coordinate, the angle: nq = nv = 1).
    Continuous,
    /// Translation along `axis`.
    Prismatic,
}

/// Limits of one movable joint. A limit the URDF does not give is ±∞.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit \[rad or m\] (−∞ for continuous joints).
    pub lower: f64,
    /// Upper position limit \[rad or m\] (+∞ for continuous joints).
    pub upper: f64,
    /// Velocity limit (absolute) \[rad/s or m/s\]; +∞ when not given.
    pub velocity: f64,
    /// Effort limit (absolute) \[Nm or N\]; +∞ when not given.
    pub effort: f64,
}

/// A movable joint: its kind, its unit axis in the joint (= child body) frame and its limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Joint name from the URDF.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
}

impl Joint {
    /// The joint transform `X_J(q)`: placement of the child body frame in the joint frame.
    #[inline]
    pub fn transform(&self, q: f64) -> Se3 {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => {
                // Rodrigues: R = I + sin q [a]× + (1 − cos q)[a]×²
                let (s, c) = q.sin_cos();
                let a = &self.axis;
                let k = crate::spatial::skew(a);
                Se3 {
                    rotation: Matrix3::identity() + k * s + k * k * (1.0 - c),
                    translation: Vector3::zeros(),
                }
            }
            JointKind::Prismatic => Se3 { rotation: Matrix3::identity(), translation: self.axis * q },
        }
    }

    /// `x_tree X_J(q)`: the placement of the child body in the parent body, composed without
    /// forming X_J (the hot path of every algorithm). Revolute joints about a coordinate axis
    /// (the common case) rotate two columns of R_T by (cos q, sin q); other axes use the closed
    /// form R_J = c I + s \[a\]× + (1 − c) a aᵀ.
    #[inline]
    pub fn placement_in_parent(&self, x_tree: &Se3, q: f64) -> Se3 {
        let r = &x_tree.rotation;
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => {
                let (s, c) = q.sin_cos();
                let a = &self.axis;
                // a rotation about ±e_k mixes the two other columns of R_T
                let aligned = |k: usize| a[k].abs() == 1.0 && a[(k + 1) % 3] == 0.0 && a[(k + 2) % 3] == 0.0;
                for k in 0..3 {
                    if aligned(k) {
                        let s = s * a[k];
                        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                        let (ci, cj) = (r.column(i).into_owned(), r.column(j).into_owned());
                        let mut rot = *r;
                        rot.set_column(i, &(ci * c + cj * s));
                        rot.set_column(j, &(cj * c - ci * s));
                        return Se3 { rotation: rot, translation: x_tree.translation };
                    }
                }
                let k = crate::spatial::skew(a);
                let rj = Matrix3::identity() * c + k * s + a * a.transpose() * (1.0 - c);
                Se3 { rotation: r * rj, translation: x_tree.translation }
            }
            JointKind::Prismatic => {
                Se3 { rotation: *r, translation: x_tree.translation + r * (self.axis * q) }
            }
        }
    }

    /// The motion subspace `S` (a unit twist in the child body frame, RBDA Table 4.1).
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Motion::new(Vector3::zeros(), self.axis),
            JointKind::Prismatic => Motion::new(self.axis, Vector3::zeros()),
        }
    }
}

/// One rigid body: the links rigidly attached to one movable joint, merged.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name of the URDF link the joint moves (the body frame is this link's frame).
    pub link: String,
    /// The joint that moves this body.
    pub joint: Joint,
    /// Parent body, `None` for a body attached to the (fixed) root.
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent body frame (Featherstone's `X_T`).
    pub x_tree: Se3,
    /// Spatial inertia in the body frame, including every link merged by fixed joints.
    pub inertia: Inertia,
}

/// What a frame was made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link.
    Link,
    /// A URDF joint (placed at its child link's frame).
    Joint,
    /// Added with [`Model::add_frame`].
    User,
}

/// A named frame rigidly attached to a body (or to the fixed root).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Unique name.
    pub name: String,
    /// Body the frame moves with; `None` for the fixed root (world).
    pub body: Option<usize>,
    /// Placement of the frame in the body frame (in the world frame when `body` is `None`).
    pub placement: Se3,
    /// Link, joint or user frame.
    pub kind: FrameKind,
}

/// Index of a frame in [`Model::frames`], obtained from [`Model::frame_id`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// Something in the URDF that loads but deserves attention. Nothing is accepted silently:
/// each is listed by [`Model::warnings`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ModelWarning {
    /// Principal moments violate I1 + I2 ≥ I3 (physically impossible, accepted as Pinocchio
    /// does; [`LoadOptions::strict`] turns this into an error).
    TriangleInequality {
        /// Link name.
        link: String,
        /// Principal moments, ascending \[kg m²\].
        moments: [f64; 3],
    },
    /// A link moved by a joint has zero mass and inertia (URDF without `<inertial>`: urdf-rs
    /// reads mass 0). Harmless unless a whole subtree is massless, which makes M singular.
    Massless {
        /// Link name.
        link: String,
    },
    /// A `<mimic>` joint loaded as an independent joint ([`LoadOptions::mimic_as_independent`]).
    MimicIgnored {
        /// The mimic joint.
        joint: String,
        /// The joint it mimics in the URDF.
        of: String,
    },
    /// A revolute/prismatic joint without usable limits (missing `<limit>` reads as all zeros).
    MissingLimit {
        /// Joint name.
        joint: String,
        /// Which limit ("position", "velocity", "effort").
        which: &'static str,
    },
}

impl fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TriangleInequality { link, moments } => write!(
                f,
                "link '{link}': principal moments {} kg m² violate the triangle inequality (accepted; physically inconsistent)",
                crate::error::Num3(*moments)
            ),
            Self::Massless { link } => {
                write!(f, "link '{link}' has zero mass and inertia (no <inertial> in the URDF?)")
            }
            Self::MimicIgnored { joint, of } => {
                write!(f, "joint '{joint}' mimics '{of}' in the URDF; loaded as an independent joint")
            }
            Self::MissingLimit { joint, which } => {
                write!(f, "joint '{joint}' has no {which} limit (taken as unlimited)")
            }
        }
    }
}

/// Options for URDF loading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Turn triangle-inequality violations of link inertias into [`RbdError::TriangleInequality`]
    /// instead of a [`ModelWarning`].
    pub strict: bool,
    /// Load `<mimic>` joints as independent joints (what Pinocchio's `buildModelFromUrdf` does),
    /// listed as [`ModelWarning::MimicIgnored`]. By default a mimic joint is
    /// [`RbdError::Unsupported`].
    pub mimic_as_independent: bool,
}

/// Names for an error message: the first 20, comma separated, then "… and N more".
fn name_list<'a>(names: impl ExactSizeIterator<Item = &'a str>) -> String {
    const SHOWN: usize = 20;
    let total = names.len();
    let mut s = names.take(SHOWN).collect::<Vec<_>>().join(", ");
    if total > SHOWN {
        s.push_str(&format!(", … and {} more", total - SHOWN));
    }
    s
}

/// A frame added by the user, kept so that [`Model::reduced`] can re-create it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct UserFrame {
    pub(crate) name: String,
    pub(crate) parent_frame: String,
    pub(crate) offset: Se3,
}

/// The immutable kinematic and dynamic description of a fixed-base robot (Pinocchio's Model).
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) root_link: String,
    pub(crate) bodies: Vec<Body>,
    /// `parents[i]` = parent body of i, `usize::MAX` for the root (a flat copy for the loops).
    pub(crate) parents: Vec<usize>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) warnings: Vec<ModelWarning>,
    pub(crate) lower: DVector<f64>,
    pub(crate) upper: DVector<f64>,
    pub(crate) velocity: DVector<f64>,
    pub(crate) effort: DVector<f64>,
    pub(crate) tree: crate::urdf::TreeDesc,
    pub(crate) options: LoadOptions,
    pub(crate) user_frames: Vec<UserFrame>,
    /// Joint armature a (one entry per joint, ≥ 0), added to the diagonal of M; zeros unless
    /// set with [`Model::with_armature`].
    pub(crate) armature: DVector<f64>,
}

impl Model {
    /// Load a model from a URDF file (see [`crate::urdf`] for what is supported).
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        Self::from_urdf_file_with(path, LoadOptions::default())
    }

    /// Load a model from a URDF file with options. A file larger than
    /// [`crate::limits::MAX_URDF_BYTES`] is [`RbdError::UrdfTooLarge`] without being read whole.
    pub fn from_urdf_file_with(path: impl AsRef<std::path::Path>, options: LoadOptions) -> Result<Self> {
        use std::io::Read;
        let path = path.as_ref();
        let io = |source| RbdError::Io { path: path.display().to_string(), source };
        let limit = crate::limits::MAX_URDF_BYTES;
        let mut text = String::new();
        std::fs::File::open(path)
            .map_err(io)?
            .take(limit as u64 + 1)
            .read_to_string(&mut text)
            .map_err(io)?;
        if text.len() > limit {
            let bytes = std::fs::metadata(path)
                .map_or(text.len(), |m| usize::try_from(m.len()).unwrap_or(usize::MAX));
            return Err(RbdError::UrdfTooLarge { bytes, limit });
        }
        Self::from_urdf_str_with(&text, options)
    }

    /// Load a model from URDF text.
    pub fn from_urdf_str(urdf: &str) -> Result<Self> {
        Self::from_urdf_str_with(urdf, LoadOptions::default())
    }

    /// Load a model from URDF text with options.
    pub fn from_urdf_str_with(urdf: &str, options: LoadOptions) -> Result<Self> {
        let tree = crate::urdf::parse(urdf, options)?;
        crate::urdf::build(tree, options)
    }

    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Name of the root link (the fixed world frame).
    pub fn root_link(&self) -> &str {
        &self.root_link
    }

    /// Number of position coordinates (= [`Model::nv`]: all joints have one coordinate).
    pub fn nq(&self) -> usize {
        self.bodies.len()
    }

    /// Number of velocity coordinates (= number of movable joints = number of bodies).
    pub fn nv(&self) -> usize {
        self.bodies.len()
    }

    /// The bodies, in joint order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The frames: one per link, one per joint, and the user frames.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Movable joint names in joint (= velocity vector) order.
    pub fn joint_names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.bodies.iter().map(|b| b.joint.name.as_str())
    }

    /// Index of a movable joint by name.
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        self.bodies.iter().position(|b| b.joint.name == name).ok_or_else(|| RbdError::UnknownJoint {
            name: name.to_owned(),
            known: name_list(self.joint_names()),
        })
    }

    /// Id of a frame by name; [`RbdError::UnknownFrame`] lists the frames that exist (the first
    /// 20).
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| RbdError::UnknownFrame { name: name.to_owned(), known: self.known_frames() })
    }

    /// The frame names for an error message: the first 20, then how many more.
    fn known_frames(&self) -> String {
        name_list(self.frames.iter().map(|f| f.name.as_str()))
    }

    /// The frame with this id.
    pub fn frame(&self, id: FrameId) -> Result<&Frame> {
        self.frames.get(id.0).ok_or(RbdError::FrameIdOutOfRange { id: id.0, nframes: self.frames.len() })
    }

    /// Gravity acceleration in the world frame \[m/s²\]; (0, 0, −9.81) by default.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Set the gravity acceleration (world frame) \[m/s²\]. Each component must be finite and
    /// at most [`crate::limits::MAX_GRAVITY`] in magnitude ([`RbdError::OutOfRange`]).
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<()> {
        crate::validate::finite3("gravity", &gravity)?;
        crate::validate::bounded(
            "model",
            &self.name,
            "gravity [m/s²]",
            gravity.as_slice(),
            crate::limits::MAX_GRAVITY,
            "|g_i| <= 1e4 m/s²",
        )?;
        self.gravity = gravity;
        Ok(())
    }

    /// Lower position limits (−∞ where none).
    pub fn lower_position_limits(&self) -> &DVector<f64> {
        &self.lower
    }

    /// Upper position limits (+∞ where none).
    pub fn upper_position_limits(&self) -> &DVector<f64> {
        &self.upper
    }

    /// Velocity limits (+∞ where none).
    pub fn velocity_limits(&self) -> &DVector<f64> {
        &self.velocity
    }

    /// Effort limits (+∞ where none).
    pub fn effort_limits(&self) -> &DVector<f64> {
        &self.effort
    }

    /// The joint armature a \[kg m² for revolute, kg for prismatic joints\], one entry per
    /// joint in joint order; zeros unless set with [`Model::with_armature`].
    pub fn armature(&self) -> &DVector<f64> {
        &self.armature
    }

    /// A copy with the joint armature `a` (Pinocchio's `model.armature`): a rotor inertia
    /// that each joint carries on its own axis, e.g. the reflected motor inertia
    /// `a_i = B_i / (1 + K_T,i)` of a flexible joint with torque feedback (Albu-Schäffer, Ott &
    /// Hirzinger, IJRR 2007, the "reduced motor inertia"). It enters every algorithm as in
    /// Pinocchio: `M(q) = CRBA(q) + diag(a)`, RNEA `τ += a ∘ q̈`, ABA and both M⁻¹ recursions
    /// with the joint-space articulated inertia `D_i = S_iᵀ I^A_i S_i + a_i`, and the kinetic
    /// energy `T += ½ Σ a_i q̇_i²`. C(q, q̇) and g(q) are unchanged (a is constant), so
    /// Ṁ = C + Cᵀ still holds. Other settings (gravity, frames) carry over.
    ///
    /// `a` has one entry per joint ([`RbdError::DimensionMismatch`]), each finite
    /// ([`RbdError::NonFinite`]), `>= 0` and at most [`crate::limits::MAX_INERTIA`], not
    /// subnormal ([`RbdError::OutOfRange`] naming the joint).
    pub fn with_armature(&self, a: &[f64]) -> Result<Model> {
        if a.len() != self.nv() {
            return Err(RbdError::DimensionMismatch { what: "armature", expected: self.nv(), got: a.len() });
        }
        crate::validate::finite("armature", a.iter().copied())?;
        for (b, &x) in self.bodies.iter().zip(a) {
            if !(0.0..=crate::limits::MAX_INERTIA).contains(&x) {
                return Err(RbdError::OutOfRange {
                    element: "joint",
                    name: b.joint.name.clone(),
                    quantity: "armature [kg m²]",
                    value: x,
                    bound: "0 <= a <= 1e12",
                });
            }
            crate::validate::not_subnormal("joint", &b.joint.name, "armature [kg m²]", &[x])?;
        }
        let mut m = self.clone();
        m.armature = DVector::from_column_slice(a);
        Ok(m)
    }

    /// What loaded but deserves attention (see [`ModelWarning`]).
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
    }

    /// Total mass of the moving bodies \[kg\] (links merged into the fixed root are not counted).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Add a frame rigidly attached to the frame `parent_frame` at `offset` (placement of the new
    /// frame in the parent frame), e.g. a tool point on the flange. Build workspaces after adding
    /// frames: a workspace built before is rejected with [`RbdError::WorkspaceMismatch`].
    ///
    /// The offset must be finite with `|translation_i| <=` [`crate::limits::MAX_LENGTH`]
    /// ([`RbdError::OutOfRange`]) and a proper rotation within [`crate::limits::ROTATION_TOL`]
    /// ([`RbdError::NotARotation`]).
    pub fn add_frame(&mut self, name: &str, parent_frame: &str, offset: Se3) -> Result<FrameId> {
        crate::validate::finite3("frame offset translation", &offset.translation)?;
        crate::validate::bounded(
            "frame",
            name,
            "offset translation [m]",
            offset.translation.as_slice(),
            crate::limits::MAX_LENGTH,
            "|x| <= 1e6 m",
        )?;
        crate::validate::rotation("frame offset rotation", &offset.rotation)?;
        if self.frames.iter().any(|f| f.name == name) {
            return Err(RbdError::DuplicateFrame { name: name.to_owned() });
        }
        let parent = &self.frames[self.frame_id(parent_frame)?.0];
        let frame = Frame {
            name: name.to_owned(),
            body: parent.body,
            placement: parent.placement.compose(&offset),
            kind: FrameKind::User,
        };
        self.frames.push(frame);
        self.user_frames.push(UserFrame {
            name: name.to_owned(),
            parent_frame: parent_frame.to_owned(),
            offset,
        });
        Ok(FrameId(self.frames.len() - 1))
    }

    /// A copy with every link's mass, first moment and rotational inertia multiplied by
    /// `factor` (kinematics unchanged): the model a controller believes in when studying model
    /// errors (e.g. ±10 % mass). The joint armature ([`Model::armature`]) is not a link
    /// inertia and is kept as it is.
    ///
    /// `factor` must lie in \[[`crate::limits::MIN_INERTIA_SCALE`],
    /// [`crate::limits::MAX_INERTIA_SCALE`]\] and the scaled links must stay within the load
    /// limits of masses and inertias ([`RbdError::OutOfRange`]).
    pub fn with_inertia_scale(&self, factor: f64) -> Result<Model> {
        if !(crate::limits::MIN_INERTIA_SCALE..=crate::limits::MAX_INERTIA_SCALE).contains(&factor) {
            return Err(RbdError::OutOfRange {
                element: "model",
                name: self.name.clone(),
                quantity: "inertia scale",
                value: factor,
                bound: "1e-6 <= factor <= 1e6",
            });
        }
        let mut m = self.clone();
        let scale = |i: &mut Inertia| {
            i.mass *= factor;
            i.h *= factor;
            i.i_o *= factor;
        };
        m.bodies.iter_mut().for_each(|b| scale(&mut b.inertia));
        m.tree.links.iter_mut().for_each(|l| scale(&mut l.inertia));
        for l in &m.tree.links {
            let i = &l.inertia;
            crate::validate::bounded(
                "link",
                &l.name,
                "scaled mass [kg]",
                &[i.mass],
                crate::limits::MAX_MASS,
                "<= 1e9 kg",
            )?;
            crate::validate::bounded(
                "link",
                &l.name,
                "scaled inertia entry [kg m²]",
                i.i_o.as_slice(),
                crate::limits::MAX_INERTIA,
                "|I_ij| <= 1e12 kg m²",
            )?;
            crate::validate::not_subnormal("link", &l.name, "scaled mass [kg]", &[i.mass])?;
            crate::validate::not_subnormal(
                "link",
                &l.name,
                "scaled inertia entry [kg m²]",
                i.i_o.as_slice(),
            )?;
        }
        Ok(m)
    }

    /// A model with the named joints locked at the given positions and turned into fixed joints
    /// (their bodies merged into the parents), as Pinocchio's `buildReducedModel`. Gravity and
    /// user frames carry over; every link and joint keeps its frame; the remaining joints keep
    /// their armature (that of a locked joint is dropped). Locked values must be
    /// finite and at most [`crate::limits::MAX_LENGTH`] in magnitude.
    pub fn reduced(&self, joints: &[&str], values: &[f64]) -> Result<Model> {
        if joints.len() != values.len() {
            return Err(RbdError::DimensionMismatch {
                what: "locked joint values",
                expected: joints.len(),
                got: values.len(),
            });
        }
        crate::validate::finite("locked joint values", values.iter().copied())?;
        crate::validate::bounded(
            "model",
            &self.name,
            "locked joint value",
            values,
            crate::limits::MAX_LENGTH,
            "|q| <= 1e6",
        )?;
        let mut tree = self.tree.clone();
        for (name, &value) in joints.iter().zip(values) {
            self.joint_index(name)?;
            tree.lock(name, value);
        }
        let mut model = crate::urdf::build(tree, self.options)?;
        model.gravity = self.gravity;
        for (k, name) in model.bodies.iter().map(|b| b.joint.name.as_str()).enumerate() {
            model.armature[k] = self.armature[self.joint_index(name)?];
        }
        for uf in &self.user_frames {
            model.add_frame(&uf.name, &uf.parent_frame, uf.offset)?;
        }
        Ok(model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_in_parent_equals_the_composition() {
        let x_tree = Se3::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.7, 1.1]);
        let axes = [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
            Vector3::new(0.0, 0.6, 0.8),
        ];
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for axis in axes {
                let j = Joint {
                    name: "j".into(),
                    kind,
                    axis,
                    limits: JointLimits { lower: -1.0, upper: 1.0, velocity: 1.0, effort: 1.0 },
                };
                for q in [-2.0, 0.3, 1.7] {
                    let a = j.placement_in_parent(&x_tree, q);
                    let b = x_tree.compose(&j.transform(q));
                    assert!(
                        (a.rotation - b.rotation).amax() < 1e-15
                            && (a.translation - b.translation).amax() < 1e-15,
                        "{kind:?} {axis:?}"
                    );
                }
            }
        }
    }
}
