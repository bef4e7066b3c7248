//! Tree description → [`Model`]: the depth-first traversal from the root that numbers the
//! bodies (so `parent(i) < i`), merges the links of fixed joints into their parent bodies and
//! names a frame for every link and joint; and [`Model::reduced`], which locks joints in the
//! kept tree and builds again. Independent of the file format the tree came from.

use std::collections::HashSet;

use nalgebra::{DVector, Vector3};

use crate::error::{RbdError, Result};
use crate::model::tree::{JointDescKind, TreeDesc};
use crate::model::{Body, Frame, FrameKind, Joint, JointLimits, LoadOptions, Model, ModelWarning};
use crate::spatial::{Inertia, Se3};

/// Build the model: depth-first traversal from the root, merging fixed joints.
pub(crate) fn build(tree: TreeDesc, options: LoadOptions) -> Result<Model> {
    let mut warnings = tree.warnings.clone();
    for (link, moments) in &tree.inertia_issues {
        if options.strict {
            return Err(RbdError::TriangleInequality { link: link.clone(), moments: *moments });
        }
        warnings.push(ModelWarning::TriangleInequality { link: link.clone(), moments: *moments });
    }

    // depth first over joints, bodies numbered in visiting order (so parent(i) < i)
    let mut bodies: Vec<Body> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let root = &tree.links[tree.root];
    frames.push(Frame {
        name: root.name.clone(),
        body: None,
        placement: Se3::identity(),
        kind: FrameKind::Link,
    });

    // stack entries: (joint index, parent body, placement of the joint's parent link in that body)
    let mut frame_names: HashSet<String> = HashSet::with_capacity(2 * tree.links.len());
    frame_names.insert(root.name.clone());
    let mut stack: Vec<(usize, Option<usize>, Se3)> =
        tree.children[tree.root].iter().rev().map(|&j| (j, None, Se3::identity())).collect();
    while let Some((ji, parent_body, x_parent_link)) = stack.pop() {
        let j = &tree.joints[ji];
        let child = &tree.links[j.child];
        let x_joint = x_parent_link.compose(&j.origin);
        // (body of the child link, placement of the child link in that body)
        let (body, x_child) = match j.kind {
            JointDescKind::Fixed => {
                if let Some(b) = parent_body {
                    bodies[b].inertia += x_joint.act_inertia(&child.inertia);
                }
                (parent_body, x_joint)
            }
            JointDescKind::Movable(kind) => {
                bodies.push(Body {
                    link: child.name.clone(),
                    joint: Joint { name: j.name.clone(), kind, axis: j.axis, limits: j.limits },
                    parent: parent_body,
                    x_tree: x_joint,
                    inertia: child.inertia,
                });
                (Some(bodies.len() - 1), Se3::identity())
            }
        };
        frames.push(Frame { name: child.name.clone(), body, placement: x_child, kind: FrameKind::Link });
        frame_names.insert(child.name.clone());
        if frame_names.insert(j.name.clone()) {
            frames.push(Frame { name: j.name.clone(), body, placement: x_child, kind: FrameKind::Joint });
        }
        stack.extend(tree.children[j.child].iter().rev().map(|&c| (c, body, x_child)));
    }

    for b in &bodies {
        if b.inertia.mass == 0.0 && b.inertia.i_o.norm() == 0.0 {
            warnings.push(ModelWarning::Massless { link: b.link.clone() });
        }
    }
    let n = bodies.len();
    let lim =
        |f: fn(&JointLimits) -> f64| DVector::from_iterator(n, bodies.iter().map(|b| f(&b.joint.limits)));
    let (lower, upper, velocity, effort) =
        (lim(|l| l.lower), lim(|l| l.upper), lim(|l| l.velocity), lim(|l| l.effort));
    Ok(Model {
        name: tree.name.clone(),
        root_link: root.name.clone(),
        parents: bodies.iter().map(|b| b.parent.unwrap_or(usize::MAX)).collect(),
        chain: bodies.iter().enumerate().all(|(i, b)| b.parent == i.checked_sub(1)),
        axes: bodies.iter().map(|b| crate::model::joint_axis::JointAxis::of(&b.joint)).collect(),
        bodies,
        frames,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        warnings,
        lower,
        upper,
        velocity,
        effort,
        options,
        tree,
        user_frames: Vec::new(),
        armature: DVector::zeros(n),
    })
}

impl Model {
    /// A model with the named joints locked at the given positions and turned into fixed joints
    /// (their bodies merged into the parents), as Pinocchio's `buildReducedModel`. Gravity and
    /// user frames carry over; every link and joint keeps its frame; the remaining joints keep
    /// their armature (that of a locked joint is dropped). Locked values must be
    /// finite and at most [`crate::limits::MAX_LENGTH`] in magnitude; a joint named twice is
    /// [`RbdError::InvalidValue`] naming it (which of its two values would hold is not defined).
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
        let mut seen = std::collections::HashMap::with_capacity(joints.len());
        for (k, name) in joints.iter().enumerate() {
            if let Some(&first) = seen.get(name) {
                return Err(RbdError::InvalidValue {
                    element: "joint",
                    name: (*name).to_owned(),
                    what: format!(
                        "locked twice (at {} and at {}): lock each joint once",
                        crate::error::Num(values[first]),
                        crate::error::Num(values[k])
                    ),
                });
            }
            seen.insert(name, k);
        }
        let mut tree = self.tree.clone();
        for (name, &value) in joints.iter().zip(values) {
            self.joint_index(name)?;
            tree.lock(name, value);
        }
        self.carry_over(tree)
    }

    /// The inertia of link `link` in its own frame, as the URDF gave it (before fixed links
    /// are merged into bodies; with any [`Model::with_inertia_scale`] or
    /// [`Model::with_link_inertia_error`] applied). [`RbdError::UnknownLink`] lists the links.
    pub fn link_inertia(&self, link: &str) -> Result<Inertia> {
        Ok(self.tree.links[self.link_index(link)?].inertia)
    }

    /// A copy whose link `link` has its mass and its rotational inertia about the centre of
    /// mass multiplied by `mass_scale` and its centre of mass moved by `com_offset` (in the
    /// link frame \[m\]); every other link, the kinematics, gravity, armature and user frames
    /// unchanged, the bodies merged again. The model a controller believes in when one link's
    /// inertial parameters are wrong: a tool heavier than identified (the tool's link, merged
    /// into the flange body by its fixed joint), a link's CoM off by a few millimetres.
    ///
    /// Scaling by a positive factor and moving the CoM keep a physical inertia physical (the
    /// inertia about the CoM keeps its eigenvalues' ratios, so positive semi-definiteness and
    /// the triangle inequality hold as they held). `mass_scale` in \[0,
    /// [`crate::limits::MAX_INERTIA_SCALE`]\] (0: the link is left out, e.g. a controller that
    /// ignores the tool) and `com_offset` finite with `|x_i| <=` [`crate::limits::MAX_LENGTH`]
    /// ([`RbdError::OutOfRange`], [`RbdError::NonFinite`]); a CoM offset on a massless link
    /// means nothing and is refused ([`RbdError::InvalidValue`] naming the link), as is an
    /// unknown link ([`RbdError::UnknownLink`]). A body left without mass makes M singular,
    /// which the algorithms report ([`RbdError::NotPositiveDefinite`]).
    pub fn with_link_inertia_error(
        &self,
        link: &str,
        mass_scale: f64,
        com_offset: Vector3<f64>,
    ) -> Result<Model> {
        let k = self.link_index(link)?;
        crate::validate::finite("link mass scale", [mass_scale])?;
        if !(0.0..=crate::limits::MAX_INERTIA_SCALE).contains(&mass_scale) {
            return Err(RbdError::OutOfRange {
                element: "link",
                name: link.to_owned(),
                quantity: "mass scale",
                value: mass_scale,
                bound: "0 <= factor <= 1e6",
            });
        }
        crate::validate::finite3("link CoM offset", &com_offset)?;
        crate::validate::bounded(
            "link",
            link,
            "CoM offset [m]",
            com_offset.as_slice(),
            crate::limits::MAX_LENGTH,
            "|x| <= 1e6 m",
        )?;
        let old = self.tree.links[k].inertia;
        if old.mass == 0.0 && com_offset != Vector3::zeros() {
            return Err(RbdError::InvalidValue {
                element: "link",
                name: link.to_owned(),
                what: "has no mass: a CoM offset moves nothing".into(),
            });
        }
        let mut tree = self.tree.clone();
        tree.links[k].inertia = Inertia::from_com(
            mass_scale * old.mass,
            old.com() + com_offset,
            mass_scale * old.inertia_about_com(),
        );
        crate::validate::link_inertia(link, &tree.links[k].inertia, ("mass [kg]", "inertia entry [kg m²]"))?;
        self.carry_over(tree)
    }

    /// Index of link `name` in the tree.
    fn link_index(&self, name: &str) -> Result<usize> {
        self.tree.links.iter().position(|l| l.name == name).ok_or_else(|| RbdError::UnknownLink {
            name: name.to_owned(),
            known: crate::model::name_list(self.tree.links.iter().map(|l| l.name.as_str())),
        })
    }

    /// `tree` built with this model's options, gravity, the armature of the joints it keeps and
    /// the user frames (`reduced`).
    fn carry_over(&self, tree: TreeDesc) -> Result<Model> {
        let mut model = build(tree, self.options)?;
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
