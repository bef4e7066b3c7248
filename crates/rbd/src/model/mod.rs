//! The immutable robot description: bodies, joints, frames, limits and gravity.
//!
//! A [`Model`] is built once (from URDF, see [`crate::urdf`]) and never changes while algorithms
//! run; all state and scratch live in a [`crate::Workspace`]. Body `i` is the rigid body moved by
//! movable joint `i`, so joint, body and velocity index coincide (`nq = nv = nbodies`, every
//! joint has one degree of freedom). Bodies are numbered depth first from the root in URDF order,
//! so `parent(i) < i`. The root link is the world (index "none"): the base is fixed.
//!
//! The model does not know the URDF format: [`crate::urdf`] parses text into a validated tree
//! description, which the model keeps so that [`Model::reduced`] can lock joints and build
//! again; the build itself lives beside the parser, not here.

use nalgebra::{DVector, Vector3};

use crate::error::{RbdError, Result};
use crate::spatial::{Inertia, Se3};

mod frame;
mod joint;
pub(crate) mod joint_axis;
mod load;
pub(crate) mod tree;

use frame::UserFrame;
pub use frame::{Frame, FrameId, FrameKind};
pub use joint::{Joint, JointKind, JointLimits};
use joint_axis::JointAxis;
pub use load::{LoadOptions, ModelWarning};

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

/// Names for an error message: the first 20, comma separated, then "… and N more".
pub(crate) fn name_list<'a>(names: impl ExactSizeIterator<Item = &'a str>) -> String {
    const SHOWN: usize = 20;
    let total = names.len();
    let mut s = names.take(SHOWN).collect::<Vec<_>>().join(", ");
    if total > SHOWN {
        s.push_str(&format!(", … and {} more", total - SHOWN));
    }
    s
}

/// The immutable kinematic and dynamic description of a fixed-base robot (Pinocchio's Model).
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) root_link: String,
    pub(crate) bodies: Vec<Body>,
    /// `parents[i]` = parent body of i, `usize::MAX` for the root (a flat copy for the loops).
    pub(crate) parents: Vec<usize>,
    /// `axes[i]`: the joint axis of body i classified for the hot loops (from `bodies[i].joint`).
    pub(crate) axes: Vec<JointAxis>,
    /// Whether the tree is a chain, `parents[i] = i − 1` (the loops over ancestors are ranges).
    pub(crate) chain: bool,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) warnings: Vec<ModelWarning>,
    pub(crate) lower: DVector<f64>,
    pub(crate) upper: DVector<f64>,
    pub(crate) velocity: DVector<f64>,
    pub(crate) effort: DVector<f64>,
    pub(crate) tree: tree::TreeDesc,
    pub(crate) options: LoadOptions,
    pub(crate) user_frames: Vec<UserFrame>,
    /// Joint armature a (one entry per joint, ≥ 0), added to the diagonal of M; zeros unless
    /// set with [`Model::with_armature`].
    pub(crate) armature: DVector<f64>,
}

impl Model {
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
            crate::validate::link_inertia(
                &l.name,
                &l.inertia,
                ("scaled mass [kg]", "scaled inertia entry [kg m²]"),
            )?;
        }
        Ok(m)
    }
}
